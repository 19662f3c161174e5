//! `ridelab ride`: a vehicle over a bump at one or more speeds.

use super::args::{
    AwMethodArgs, ContactArgs, Format, FormatArgs, OutFormat, RoadArgs, SpeedArgs, StepArgs, VehicleArgs,
};
use super::study::RoadInput;
use crate::table::render;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use ridelab::report::html::RideReport;
use ridelab::report::rows;
use ridelab::report::table::{Table, TableFormat, squared_unit_token, unit_token};
use ridelab::ride::{Plan, Record, Ride, SetRule};
use ridelab::vehicle;
use serde_json::json;

/// Reads or makes the road of `--road` ([`ridelab::road::source`]: `class:C[,…]`,
/// `gd_n0:G[,…]`, a course file or a profile file read with `read`), saying on stderr what the
/// reader did besides reading.
pub fn load_road(spec: &str, read: &ridelab::road::read::ReadOptions) -> anyhow::Result<ridelab::road::Profile> {
    let (profile, report) = ridelab::road::source::RoadSource::parse(spec)?.load(read)?;
    if let Some(report) = report {
        super::road::say_read(spec, &profile, &report)?;
    }
    Ok(profile)
}

/// One run's road profile, ride and (with `--report`) output time histories.
/// A run's road (the plan's, shared, or its speed's event) and its ride.
type Run<'a> = (std::borrow::Cow<'a, ridelab::road::Profile>, Ride);

/// Arguments of `ridelab ride`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub road: RoadArgs,
    #[command(flatten)]
    pub contacts: ContactArgs,
    #[command(flatten)]
    pub speeds: SpeedArgs,
    /// Per-segment table of seat a_w and tyre forces next to the road's IRI, segment length in m.
    #[arg(long, allow_negative_numbers = true)]
    pub segment: Option<f64>,
    /// Writes the self-contained HTML report to this file.
    #[arg(long)]
    pub report: Option<String>,
    #[command(flatten)]
    pub vehicle: VehicleArgs,
    #[command(flatten)]
    pub step: StepArgs,
    /// Writes every output's time history and PSD per speed (and contact model) into this folder.
    #[arg(long)]
    pub out: Option<String>,
    /// Run the linear model even when the vehicle has nonlinear elements (lift-off, stops,
    /// spring tables, bilinear dampers), which otherwise run the nonlinear solver.
    #[arg(long)]
    pub linear: bool,
    /// File format of the --out tables.
    #[arg(long, value_enum, default_value = "csv")]
    pub out_format: OutFormat,
    #[command(flatten)]
    pub aw: AwMethodArgs,
    #[command(flatten)]
    pub output: FormatArgs,
}

/// The file in an `--out` folder that lists what a finished run wrote; absent while a run writes
/// (or after one was interrupted), so a folder without it holds an incomplete set.
pub const OUT_MANIFEST: &str = "ridelab-outputs.json";

/// The file in an `--out` folder that holds the ride's results as `--format json` prints them,
/// with the command that made them ([`document`]); `ridelab report` reads it.
pub const SAVED_RIDE: &str = "ride.json";

/// A finished `ridelab ride`: the vehicle's model, the first run's road (for a bump, laid out
/// for its vehicle and speed), every run's ride (series recorded when `--out` or `--report` asked
/// for them), and the plan's warnings.
pub struct Done {
    pub doc: vehicle::ModelDoc,
    pub profile: ridelab::road::Profile,
    pub rides: Vec<Ride>,
    pub warnings: Vec<String>,
}

/// Runs `ridelab ride` and prints the results.
pub fn run(a: &Args) -> anyhow::Result<()> {
    let (vehicle, set, speeds_kmh) = (a.vehicle.vehicle.as_str(), a.vehicle.set.as_str(), &a.speeds.speed[..]);
    let road = a.road.source.spec();
    let done = execute(a)?;
    let rides = &done.rides;
    if let Some(path) = a.report.as_deref() {
        let first = done.doc.resolve(&super::speed_set(set, speeds_kmh[0]))?;
        let html = ridelab::report::html::ride_report(&RideReport {
            vehicle_name: vehicle,
            road_name: road,
            vehicle: &first,
            profile: &done.profile,
            runs: rides,
        })?;
        ridelab::report::write_output(crate::output_path(path), html.as_bytes())?;
    }
    for w in &done.warnings {
        errln!("warning: {w}");
    }
    report(vehicle, road, rides, &done.warnings, a.output.format)
}

/// The rides of `a` (each run's files under `--out` written as it finishes, the folder's listing
/// last), nothing printed but the notes.
pub fn execute(a: &Args) -> anyhow::Result<Done> {
    let bad = |m: String| -> anyhow::Error { ridelab::Error::InvalidRequest(m).into() };
    let (vehicle, set, speeds_kmh) = (a.vehicle.vehicle.as_str(), a.vehicle.set.as_str(), &a.speeds.speed[..]);
    let segment_m = a.segment;
    let out_format: TableFormat = a.out_format.into();
    let dt_ms = a.step.dt_ms;
    if !(dt_ms.is_finite() && dt_ms > 0.0) {
        return Err(bad(format!("--dt-ms {dt_ms} must be > 0")));
    }
    super::study::check_speeds(speeds_kmh)?;
    if let Some(seg) = segment_m
        && !(seg.is_finite() && seg > 0.0)
    {
        return Err(bad(format!("--segment {seg} m must be > 0")));
    }
    let dt_s = a.step.dt_s();
    let contacts = a.contacts.models();
    let doc = vehicle::load(vehicle)?;
    let road = a.road.source.spec();
    let input = RoadInput::from_args(&a.road)?;
    if let (Some(seg), RoadInput::Fixed(p)) = (segment_m, &input)
        && seg < p.spacing_m
    {
        return Err(bad(format!(
            "--segment {seg} m is shorter than the road's spacing {} m",
            p.spacing_m
        )));
    }
    let road_input = match input {
        RoadInput::Fixed(p) => ridelab::ride::Road::Profile(p),
        RoadInput::Bump(e) => ridelab::ride::Road::Event(e),
    };
    let record = if a.out.is_some() || a.report.is_some() {
        Record::Series
    } else {
        Record::Summary
    };
    let plan = Plan {
        model: &doc,
        set: SetRule::parse(set),
        road: &road_input,
        speeds_kmh,
        contacts,
        dt_s,
        segment_m,
        record,
        linear: a.linear,
        aw_method: a.aw.method(),
    };
    // Every job's vehicle and road, made before any run so that a bad request fails at once.
    let (jobs, warnings) = plan.jobs()?;
    // The report holds every run's series until it is written: bound their sum.
    if a.report.is_some() {
        let exact = plan.aw_method == ridelab::comfort::AwMethod::Exact;
        let total: f64 = jobs
            .iter()
            .map(|j| ridelab::ride::recorded_ride_bytes(&j.vehicle, &j.road, j.speed_kmh, dt_s, exact))
            .sum();
        ridelab::limits::ride_memory(total, &format!("--report over {} runs", jobs.len()))?;
    }
    let out_dir = a.out.as_deref().map(|d| super::output_folder("--out", d)).transpose()?;
    if let Some(dir) = out_dir {
        std::fs::create_dir_all(dir)
            .map_err(|e| ridelab::Error::io(format!("--out {}: cannot create", dir.display()), e))?;
        ridelab::report::output::clean_stale_temporaries(dir);
        // The listing and the saved ride of an earlier run go first: until this run writes them
        // again, the folder says it holds no finished set.
        for name in [OUT_MANIFEST, SAVED_RIDE] {
            match std::fs::remove_file(dir.join(name)) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                    return Err(ridelab::Error::io(dir.join(name).display(), e).into());
                }
                _ => {}
            }
        }
    }
    // Speeds and contact models run in parallel; the bar is drawn only on a terminal.
    let bar = ProgressBar::new(jobs.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} runs, {elapsed} elapsed, ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let tracks = plan.wheel_tracks();
    let results: Vec<anyhow::Result<(Run, Vec<String>)>> = jobs
        .par_iter()
        .map(|job| {
            let mut ride = ridelab::ride::run(&plan.request(job, tracks.as_ref()))?;
            // Each run's files are written as soon as it finishes; its series are kept only for
            // the report.
            let written = match (out_dir, &ride.series) {
                (Some(dir), Some(series)) => {
                    write_series(dir, vehicle, &ride, &series.outputs, contacts.len() > 1, out_format)?
                }
                _ => Vec::new(),
            };
            if a.report.is_none() {
                ride.series = None;
            }
            bar.inc(1);
            Ok(((job.road.clone(), ride), written))
        })
        .collect();
    bar.finish_and_clear();
    let mut runs: Vec<Run> = Vec::new();
    let mut written: Vec<String> = Vec::new();
    for r in results {
        let (run, files) = r?;
        runs.push(run);
        written.extend(files);
    }
    if let Some(dir) = out_dir {
        let rides: Vec<&Ride> = runs.iter().map(|(_, r)| r).collect();
        let saved = document(vehicle, road, &rides, &warnings);
        ridelab::report::write_output(&dir.join(SAVED_RIDE), serde_json::to_string_pretty(&saved)?.as_bytes())?;
        written.push(SAVED_RIDE.into());
        let listing = json!({
            "complete": true,
            "vehicle": vehicle, "road": road,
            "files": written,
        });
        ridelab::report::write_output(
            &dir.join(OUT_MANIFEST),
            serde_json::to_string_pretty(&listing)?.as_bytes(),
        )?;
        errln!(
            "note: wrote {} files to {} (listed in {OUT_MANIFEST})",
            written.len(),
            dir.display()
        );
    }
    let (profiles, rides): (Vec<_>, Vec<Ride>) = runs.into_iter().unzip();
    let profile = profiles.into_iter().next().map(std::borrow::Cow::into_owned);
    let profile = profile.ok_or_else(|| bad("no runs".into()))?;
    drop(plan);
    Ok(Done {
        doc,
        profile,
        rides,
        warnings,
    })
}

/// The rides as one JSON document: vehicle, road, warnings, the serialised [`Ride`]s, and what
/// `ridelab report` needs to draw them again — the command line that made them (`null` when
/// this process is not `ridelab ride`, or its arguments are not UTF-8), the working directory
/// its relative paths are relative to, and the ridelab version.
pub fn document(vehicle: &str, road: &str, runs: &[&Ride], warnings: &[String]) -> serde_json::Value {
    let args: Option<Vec<String>> = std::env::args_os().skip(1).map(|a| a.into_string().ok()).collect();
    let command = args.filter(|a| a.first().map(String::as_str) == Some("ride"));
    let working_dir = std::env::current_dir()
        .ok()
        .and_then(|d| d.into_os_string().into_string().ok());
    json!({
        "vehicle": vehicle, "road": road, "warnings": warnings, "runs": runs,
        "command": command, "working_dir": working_dir, "ridelab": env!("CARGO_PKG_VERSION"),
    })
}

/// Writes a run's time histories (`t_s` and every output, `NAME_UNIT`) and their Welch PSDs
/// (`NAME_psd_UNIT2_per_hz`) under `dir`: `<vehicle>_<speed>kmh[_<contact>]_time.<csv|parquet>` and
/// `…_psd.…`, each written atomically. Returns the file names written.
fn write_series(
    dir: &std::path::Path,
    vehicle: &str,
    ride: &Ride,
    series: &[Vec<f64>],
    name_contact: bool,
    format: TableFormat,
) -> anyhow::Result<Vec<String>> {
    let stem = std::path::Path::new(vehicle)
        .file_stem()
        .map_or("vehicle".into(), |s| s.to_string_lossy().into_owned());
    let base = if name_contact {
        format!("{stem}_{}kmh_{}", ride.speed_kmh, ride.contact.name())
    } else {
        format!("{stem}_{}kmh", ride.speed_kmh)
    };
    let n = series.first().map_or(0, Vec::len);
    let mut time = Table::default().number("t_s", (0..n).map(|k| k as f64 * ride.dt_s).collect());
    for (o, s) in ride.outputs.iter().zip(series) {
        time = time.number(&format!("{}_{}", o.name, unit_token(o.unit)), s.clone());
    }
    let ext = format.extension();
    let time_file = format!("{base}_time.{ext}");
    time.write(&dir.join(&time_file), format)?;
    drop(time);
    let nseg = (n / 8).max(16).next_power_of_two().min(1 << 14).min(n.max(2));
    let mut psd = Table::default();
    for (i, (o, s)) in ride.outputs.iter().zip(series).enumerate() {
        let (f, g) = ridelab::signal::welch(s, 1.0 / ride.dt_s, nseg);
        if i == 0 {
            psd = psd.number("frequency_hz", f);
        }
        psd = psd.number(&format!("{}_psd_{}_per_hz", o.name, squared_unit_token(o.unit)), g);
    }
    let psd_file = format!("{base}_psd.{ext}");
    psd.write(&dir.join(&psd_file), format)?;
    Ok(vec![time_file, psd_file])
}

/// Prints rides as one JSON document (the serialised [`Ride`]s) or as tables ([`rows`]).
pub fn report(vehicle: &str, road: &str, runs: &[Ride], warnings: &[String], format: Format) -> anyhow::Result<()> {
    for r in runs {
        for w in &r.warnings {
            errln!("warning: {} km/h, {}: {w}", r.speed_kmh, r.contact.name());
        }
        for s in &r.seats {
            for w in &s.comfort.warnings {
                errln!("warning: {} km/h, {}: {w}", r.speed_kmh, s.name);
            }
        }
    }
    if format == Format::Json {
        return super::print_json(&document(vehicle, road, &runs.iter().collect::<Vec<_>>(), warnings));
    }
    let print = |t: &rows::Rows| out!("{}", render(&t.names(), &t.rows));
    for r in runs {
        outln!(
            "{} over {road} ({:.1} m) at {} km/h, set {}, contact {}, {:.1} s",
            vehicle,
            r.road_length_m,
            rows::num(r.speed_kmh, 4),
            r.set.as_deref().unwrap_or("base"),
            r.contact.name(),
            r.duration_s
        )?;
        print(&rows::seats(r))?;
        print(&rows::tyres(r))?;
        for t in &r.tyres {
            if let Some(c) = t.cam {
                outln!(
                    "cams under {}: a_e {:.3} m, b_e {:.3} m, order {}, tandem base {:.1} mm",
                    t.wheel,
                    c.semi_length_m,
                    c.semi_height_m,
                    c.order,
                    c.tandem_base_m * 1000.0
                )?;
            }
        }
        if r.axles.iter().any(|a| a.wheels.len() > 1) {
            print(&rows::axles(r))?;
        }
        if !r.working_space.is_empty() {
            print(&rows::working_space(r))?;
        }
        for t in [rows::contacts(r), rows::stops(r), rows::dampers(r)] {
            if !t.rows.is_empty() {
                print(&t)?;
            }
        }
        if r.tyres.iter().any(|t| t.lost_contact && t.contact.is_none()) {
            outln!("note: a tyre would have to pull on the road; the linear model cannot represent the lift-off")?;
        }
        for t in &r.tyres {
            if let Some(c) = t.contact.as_ref().filter(|c| c.lift_offs > 0) {
                outln!(
                    "note: wheel {} left the road {} time(s): airborne {:.1} ms, longest flight {:.1} ms (lift_off)",
                    t.wheel,
                    c.lift_offs,
                    c.airborne_s * 1e3,
                    c.longest_flight_s * 1e3
                )?;
            }
        }
        if !r.segments.is_empty() {
            print(&rows::segments(r))?;
        }
        outln!()?;
    }
    Ok(())
}
