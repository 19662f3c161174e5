//! `ridelab sweep`: a parameter grid × speeds × contact models, table and plots.

use super::args::{AwMethodArgs, ContactArgs, Format, FormatArgs, RoadArgs, SpeedArgs, StepArgs, VehicleArgs};
use super::study::{bar, check_speeds, road};
use crate::table::{num, render};
use ridelab::Error;
use ridelab::report::plot::{Panel, Series};
use ridelab::report::table::{Column, TableFormat};
use ridelab::ride::SetRule;
use ridelab::study::ParamRange;
use ridelab::study::metrics::pick;
use ridelab::vehicle;
use serde_json::json;

/// Arguments of `ridelab sweep`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub road: RoadArgs,
    /// NAME=LO:HI:STEP or NAME=V1,V2,… for a [parameters] entry; repeat for a grid.
    #[arg(long = "param", required = true, value_parser = super::args::param_range)]
    pub params: Vec<ParamRange>,
    #[command(flatten)]
    pub speeds: SpeedArgs,
    #[command(flatten)]
    pub contacts: ContactArgs,
    #[command(flatten)]
    pub vehicle: VehicleArgs,
    #[command(flatten)]
    pub step: StepArgs,
    #[command(flatten)]
    pub aw: AwMethodArgs,
    /// Metrics to print and plot, comma-separated (default: seat a_w and tyre force r.m.s.).
    #[arg(long, value_delimiter = ',')]
    pub metric: Vec<String>,
    /// Writes the whole table: .csv, .parquet or .json.
    #[arg(long)]
    pub out: Option<String>,
    /// Writes one SVG per metric into this folder.
    #[arg(long)]
    pub plot: Option<String>,
    #[command(flatten)]
    pub output: FormatArgs,
}

/// Runs a sweep.
pub fn sweep(a: &Args) -> anyhow::Result<()> {
    let (set_name, speeds_kmh) = (a.vehicle.set.as_str(), &a.speeds.speed[..]);
    check_speeds(speeds_kmh)?;
    let doc = vehicle::load(&a.vehicle.vehicle)?;
    let grid = &a.params;
    let set = SetRule::parse(set_name);
    ridelab::study::sweep::check_sweep(&doc, &set, grid, speeds_kmh)?;
    let contacts = a.contacts.models();
    let road = road(&a.road)?;
    let n_runs = ridelab::study::sweep::grid_points(grid).len() * speeds_kmh.len() * contacts.len();
    let progress = bar(n_runs, "runs");
    let started = std::time::Instant::now();
    let runs = ridelab::study::sweep::sweep_model(
        &doc,
        &set,
        &road,
        grid,
        speeds_kmh,
        contacts,
        a.step.dt_s(),
        a.aw.method(),
        &|| progress.inc(1),
    )?;
    progress.finish_and_clear();
    let elapsed = started.elapsed().as_secs_f64();
    let table = ridelab::study::sweep::sweep_table(grid, &runs);
    let chosen: Vec<String> = if a.metric.is_empty() {
        runs[0]
            .metrics
            .iter()
            .map(|m| m.0.clone())
            .filter(|m| m.ends_with(".aw_m_s2") || m.ends_with(".dynamic_force_std_n"))
            .collect()
    } else {
        for m in &a.metric {
            pick(&runs[0].metrics, m)?;
        }
        a.metric.clone()
    };
    if let Some(path) = a.out.as_deref() {
        let p = std::path::Path::new(path);
        match p.extension().and_then(|e| e.to_str()) {
            Some("csv") => table.write(p, TableFormat::Csv)?,
            Some("parquet") => table.write(p, TableFormat::Parquet)?,
            Some("json") => {
                let doc = table_json(&table);
                ridelab::report::write_output(p, serde_json::to_string_pretty(&doc)?.as_bytes())?;
            }
            _ => {
                return Err(Error::InvalidRequest(format!("--out {path}: use a .csv, .parquet or .json file")).into());
            }
        }
    }
    if let Some(dir) = a.plot.as_deref() {
        std::fs::create_dir_all(dir).map_err(|e| Error::InvalidRequest(format!("--plot {dir}: cannot create: {e}")))?;
        for m in &chosen {
            let panels: Vec<Panel> = (0..grid.len()).map(|gi| metric_panel(grid, &runs, gi, m)).collect();
            let svg = ridelab::report::plot::svg(&panels, 900, 360)?;
            let file = std::path::Path::new(dir).join(format!("{}.svg", m.replace(['/', '\\'], "_")));
            ridelab::report::write_output(&file, svg.as_bytes())?;
        }
    }
    match a.output.format {
        Format::Json => super::print_json(&json!({
            "vehicle": a.vehicle.vehicle, "runs_count": runs.len(), "elapsed_s": elapsed,
            "aw_method": a.aw.method().as_str(),
            "parameters": grid.iter().map(|g| &g.name).collect::<Vec<_>>(),
            "runs": runs.iter().map(|r| json!({
                "params": grid.iter().zip(&r.params).map(|(g, v)| (g.name.clone(), json!(v))).collect::<serde_json::Map<_, _>>(),
                "speed_kmh": r.speed_kmh, "contact": r.contact.name(), "set": r.set,
                "metrics": r.metrics.iter().map(|(k, v)| (k.clone(), json!(v))).collect::<serde_json::Map<_, _>>(),
            })).collect::<Vec<_>>(),
        })),
        Format::Table => {
            let mut head: Vec<String> = grid.iter().map(|g| g.name.clone()).collect();
            head.extend(["speed_kmh".to_string(), "contact".into()]);
            head.extend(chosen.iter().cloned());
            let rows: Vec<Vec<String>> = runs
                .iter()
                .map(|r| {
                    let mut row: Vec<String> = r.params.iter().map(|v| num(*v, 6)).collect();
                    row.push(num(r.speed_kmh, 4));
                    row.push(r.contact.name().into());
                    row.extend(
                        chosen
                            .iter()
                            .map(|m| pick(&r.metrics, m).map_or("-".into(), |v| num(v, 4))),
                    );
                    row
                })
                .collect();
            let head: Vec<&str> = head.iter().map(String::as_str).collect();
            if rows.len() > 40 {
                out!("{}", render(&head, &rows[..20]))?;
                outln!("… {} more rows", rows.len() - 20)?;
            } else {
                out!("{}", render(&head, &rows))?;
            }
            outln!("{} runs in {elapsed:.2} s", runs.len())?;
            Ok(())
        }
    }
}

fn table_json(t: &ridelab::report::table::Table) -> serde_json::Value {
    let n = t.rows().unwrap_or(0);
    let rows: Vec<serde_json::Value> = (0..n)
        .map(|k| {
            t.columns
                .iter()
                .map(|(name, c)| {
                    let v = match c {
                        Column::Number(v) => json!(v[k]),
                        Column::Text(v) => json!(v[k]),
                    };
                    (name.clone(), v)
                })
                .collect::<serde_json::Map<_, _>>()
                .into()
        })
        .collect();
    json!({ "rows": rows })
}

/// One panel: metric `m` against grid parameter `gi`, a line per combination of the other
/// keys (the other parameters, speed, contact), at most 12 lines.
fn metric_panel(grid: &[ParamRange], runs: &[ridelab::study::sweep::SweepRun], gi: usize, m: &str) -> Panel {
    let mut groups: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for r in runs {
        let mut key: Vec<String> = grid
            .iter()
            .zip(&r.params)
            .enumerate()
            .filter(|(i, _)| *i != gi)
            .map(|(_, (g, v))| format!("{}={v}", g.name))
            .collect();
        key.push(format!("{} km/h", r.speed_kmh));
        key.push(r.contact.name().into());
        let key = key.join(", ");
        let y = pick(&r.metrics, m).unwrap_or(f64::NAN);
        match groups.iter_mut().find(|g| g.0 == key) {
            Some(g) => g.1.push((r.params[gi], y)),
            None => groups.push((key, vec![(r.params[gi], y)])),
        }
    }
    Panel {
        title: format!("{m} against {}", grid[gi].name),
        x_label: grid[gi].name.clone(),
        y_label: m.into(),
        series: groups
            .into_iter()
            .take(12)
            .map(|(label, pts)| Series {
                label,
                x: pts.iter().map(|p| p.0).collect(),
                y: pts.iter().map(|p| p.1).collect(),
            })
            .collect(),
        ..Panel::default()
    }
}
