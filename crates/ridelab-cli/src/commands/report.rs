//! `ridelab report`: the HTML report of a saved result — a batch's results folder
//! (`ridelab::report::batch`, with the worst roads' own ride pages), a saved ride
//! (`ridelab ride --format json`'s document, or the `ride.json` of a `ridelab ride --out` folder)
//! or one batch job file (`runs/NNNNNN.json`).
//!
//! A ride page needs every run's time histories and the vehicle's transfer functions, which a
//! saved result does not keep (a batch keeps each ride's numbers only). So a saved ride or job is
//! driven again from what made it — the ride's command line, the batch's `batch.json` — in the
//! working directory it ran in, and the page is drawn only when the rides give the saved numbers
//! again (every one within `ridelab::study::batch::RERUN_TOLERANCE`): a report cannot show rides
//! other than the saved ones.

use clap::Parser;
use ridelab::report::batch::{self, RidePage};
use ridelab::report::output::STDOUT;
use ridelab::study::batch::{Batch, first_difference};
use std::path::{Path, PathBuf};

/// Arguments of `ridelab report`.
#[derive(clap::Args)]
pub struct Args {
    /// A batch's results folder (ridelab batch --out), a saved ride (the JSON of ridelab ride
    /// --format json, or a ridelab ride --out folder) or a batch job file (runs/NNNNNN.json)
    pub results: PathBuf,
    /// The HTML file to write (- for standard output) [default: RESULTS/report.html for a folder,
    /// RESULTS with .html for a file]
    #[arg(long, short = 'o')]
    pub out: Option<String>,
    /// For a batch: no ride pages of the worst roads (they drive those jobs again).
    #[arg(long)]
    pub no_ride_pages: bool,
}

fn bad(m: String) -> anyhow::Error {
    ridelab::Error::InvalidRequest(m).into()
}

pub fn run(a: &Args) -> anyhow::Result<()> {
    let given = &a.results;
    let is_batch = given.join("runs.csv").is_file() || given.join("runs.parquet").is_file();
    let job = !given.is_dir() && is_job_file(given);
    let saved_ride = if given.is_dir() {
        given.join(super::ride::SAVED_RIDE)
    } else {
        given.clone()
    };
    let out = a.out.clone().unwrap_or_else(|| {
        if given.is_dir() {
            given.join("report.html").display().to_string()
        } else if job {
            // Where the batch report puts a job's ride page.
            let stem = given
                .file_stem()
                .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
            given
                .parent()
                .and_then(Path::parent)
                .map_or_else(
                    || given.with_extension("html"),
                    |f| f.join("rides").join(format!("{stem}.html")),
                )
                .display()
                .to_string()
        } else {
            given.with_extension("html").display().to_string()
        }
    });
    // The output's path, resolved before any change of the working directory and checked
    // before any ride runs.
    let out_path = if out == STDOUT {
        PathBuf::from(STDOUT)
    } else {
        if out.is_empty() {
            return Err(bad("--out: an empty path".into()));
        }
        let p = std::path::absolute(&out).map_err(|e| ridelab::Error::io(&out, e))?;
        check_output(&p, given, is_batch || job)?;
        p
    };
    if is_batch {
        return batch_page(given, &out, &out_path, !a.no_ride_pages);
    }
    if given.is_dir() && !given.join(super::ride::OUT_MANIFEST).is_file() {
        return Err(bad(format!(
            "{}: neither a batch's results folder (no runs.csv) nor a finished `ridelab ride --out` folder (no {}{})",
            given.display(),
            super::ride::OUT_MANIFEST,
            if saved_ride.is_file() {
                "; its ride.json may be of an interrupted or failed run"
            } else {
                ""
            }
        )));
    }
    if !saved_ride.is_file() {
        return Err(bad(format!(
            "{}: not a file; `ridelab report` reads a batch's results folder, a saved ride or a batch job file",
            saved_ride.display()
        )));
    }
    let bytes = std::fs::read(&saved_ride).map_err(|e| ridelab::Error::io(saved_ride.display(), e))?;
    let doc: serde_json::Value = serde_json::from_slice(&bytes)
        .map_err(|e| ridelab::Error::data_in(saved_ride.display(), format!("not JSON: {e}")))?;
    let html = if doc.get("key").is_some() {
        job_page(&saved_ride)?
    } else {
        ride_page(&saved_ride, &doc)?
    };
    write(&out, &out_path, &html)
}

/// A batch job file's name: `NNNNNN.json` in a `runs` folder.
fn is_job_file(path: &Path) -> bool {
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or_default();
    let in_runs = path.parent().and_then(Path::file_name).is_some_and(|n| n == "runs");
    in_runs && name.len() == 11 && name.ends_with(".json") && name[..6].bytes().all(|b| b.is_ascii_digit())
}

/// Refuses an output that is the input, or (for a batch's folder and its job files) any file
/// of the results folder but a page at its top or under `rides/`: the page would replace what
/// it is drawn from.
fn check_output(out: &Path, given: &Path, results_folder: bool) -> anyhow::Result<()> {
    let canonical = |p: &Path| {
        let parent = p.parent().unwrap_or(Path::new("."));
        let parent = if parent.as_os_str().is_empty() {
            Path::new(".")
        } else {
            parent
        };
        std::fs::canonicalize(parent)
            .ok()
            .map(|d| d.join(p.file_name().unwrap_or_default()))
    };
    let Some(out_c) = canonical(out) else {
        return Err(bad(format!("--out {}: its folder does not exist", out.display())));
    };
    if out_c.is_dir() {
        return Err(bad(format!("--out {}: a folder", out.display())));
    }
    let input = if given.is_dir() {
        std::fs::canonicalize(given).ok()
    } else {
        canonical(given)
    };
    if input.as_deref() == Some(out_c.as_path()) {
        return Err(bad(format!("--out {}: the input itself", out.display())));
    }
    let folder = if given.is_dir() {
        input.clone()
    } else if results_folder {
        // A job file's results folder: the folder above `runs/`.
        input
            .as_deref()
            .and_then(Path::parent)
            .and_then(Path::parent)
            .map(Path::to_path_buf)
    } else {
        None
    };
    if let Some(folder) = folder
        && let Ok(inside) = out_c.strip_prefix(&folder)
    {
        let parts: Vec<_> = inside.components().collect();
        let html = out_c.extension().is_some_and(|e| e.eq_ignore_ascii_case("html"));
        let allowed = html && (parts.len() == 1 || (parts.len() == 2 && inside.starts_with("rides")));
        if !allowed {
            return Err(bad(format!(
                "--out {}: a file of the results it is drawn from ({}); write the page at the folder's top, \
                 under rides/, or elsewhere",
                out.display(),
                folder.display()
            )));
        }
    }
    Ok(())
}

fn write(out: &str, path: &Path, html: &str) -> anyhow::Result<()> {
    ridelab::report::write_output(crate::output_path(&path.display().to_string()), html.as_bytes())?;
    if out != STDOUT {
        errln!("wrote {out}");
    }
    Ok(())
}

/// Changes to the working directory a saved result was made in, so that its relative paths
/// name the same files.
fn enter(working_dir: &Path, what: &Path) -> anyhow::Result<()> {
    std::env::set_current_dir(working_dir).map_err(|e| {
        ridelab::Error::io(
            format!(
                "{}: the folder it was made in, {} (its relative paths are relative to it)",
                what.display(),
                working_dir.display()
            ),
            e,
        )
        .into()
    })
}

/// A batch's page, with the worst roads' ride pages under `RESULTS/rides/`.
fn batch_page(folder: &Path, out: &str, out_path: &Path, ride_pages: bool) -> anyhow::Result<()> {
    let results = batch::read_batch(folder)?;
    let folder = std::fs::canonicalize(folder)?;
    // The links to the job files and ride pages: relative when the page lands in the results
    // folder, else by the folder's absolute path.
    let beside = out != STDOUT && out_path.parent().and_then(|p| std::fs::canonicalize(p).ok()) == Some(folder.clone());
    let links_to = if beside {
        String::new()
    } else {
        format!("{}/", folder.display())
    };
    let pages: Vec<RidePage> = if ride_pages {
        // A folder an older ridelab wrote has no batch.json: its page, without ride pages. The
        // manifest's relative paths are the batch's working directory's.
        let reopened = Batch::saved_working_dir(&folder)
            .map_err(anyhow::Error::from)
            .and_then(|working_dir| enter(working_dir.as_path(), &folder))
            .and_then(|()| Ok(Batch::reopen(&folder)?))
            .map_err(|e| e.to_string());
        let pages = batch::write_ride_pages(&folder, &results, reopened.as_ref().map_err(String::as_str))?;
        for p in &pages {
            if let Err(why) = &p.page {
                errln!("warning: no ride page for {}: {why}", p.job_file);
            }
        }
        pages
    } else {
        Vec::new()
    };
    let html = batch::batch_report(&results, &links_to, &pages)?;
    ridelab::report::write_output(crate::output_path(&out_path.display().to_string()), html.as_bytes())?;
    if out != STDOUT {
        let made = pages.iter().filter(|p| p.page.is_ok()).count();
        errln!(
            "wrote {out} ({} runs; {made} ride pages in {})",
            results.runs.rows.len(),
            folder.join("rides").display()
        );
    }
    Ok(())
}

/// One batch job's ride page: the job driven again from its batch's `batch.json`.
fn job_page(job_file: &Path) -> anyhow::Result<String> {
    let job_file = std::fs::canonicalize(job_file)?;
    let runs = job_file.parent().filter(|p| p.file_name().is_some_and(|n| n == "runs"));
    let index = job_file
        .file_stem()
        .and_then(|s| s.to_str())
        .and_then(|s| s.parse::<usize>().ok());
    let (Some(folder), Some(index)) = (runs.and_then(Path::parent), index) else {
        return Err(bad(format!(
            "{}: a batch job file is runs/NNNNNN.json inside a batch's results folder",
            job_file.display()
        )));
    };
    enter(&Batch::saved_working_dir(folder)?, folder)?;
    let b = Batch::reopen(folder)?;
    // The file given must be the job's own (not a copy under another name).
    if index >= b.jobs().len() || std::fs::canonicalize(b.job_file(index)).ok().as_deref() != Some(job_file.as_path()) {
        return Err(bad(format!(
            "{}: not one of the batch's job files (job {index} of {} is {})",
            job_file.display(),
            b.jobs().len(),
            b.job_file(index.min(b.jobs().len().saturating_sub(1))).display()
        )));
    }
    let done = b.rerun(index)?;
    let job = &b.jobs()[index];
    Ok(ridelab::report::html::ride_report(
        &ridelab::report::html::RideReport {
            vehicle_name: &job.vehicle,
            road_name: job.road.name(),
            vehicle: &done.vehicle,
            profile: &done.profile,
            runs: &done.rides,
        },
    )?)
}

/// A saved ride's page: its command line run again with the series recorded.
fn ride_page(path: &Path, doc: &serde_json::Value) -> anyhow::Result<String> {
    let command: Option<Vec<&str>> = doc
        .get("command")
        .and_then(|c| c.as_array())
        .and_then(|c| c.iter().map(|a| a.as_str()).collect());
    let (Some(command), Some(working_dir)) = (command, doc.get("working_dir").and_then(|d| d.as_str())) else {
        return Err(bad(format!(
            "{}: not a saved ride: no command line and working directory (a saved ride is what `ridelab ride \
             --format json` prints or the {} of `ridelab ride --out`)",
            path.display(),
            super::ride::SAVED_RIDE
        )));
    };
    let cli = crate::Cli::try_parse_from(std::iter::once("ridelab").chain(command.iter().copied()))
        .map_err(|e| bad(format!("{}: its command line no longer parses: {e}", path.display())))?;
    let crate::Command::Ride(mut args) = cli.command else {
        return Err(bad(format!(
            "{}: its command line is not a `ridelab ride`",
            path.display()
        )));
    };
    // Drawn here, so nothing is written where the saved ride wrote.
    args.out = None;
    args.report = Some(STDOUT.into());
    enter(Path::new(working_dir), path)?;
    let done = super::ride::execute(&args).map_err(|e| {
        let code = e.downcast_ref::<ridelab::Error>().map(ridelab::Error::is_bad_input);
        let m = format!(
            "{}: driving the saved ride again (in {working_dir}): {e}",
            path.display()
        );
        match code {
            Some(false) => anyhow::Error::msg(m),
            _ => bad(m),
        }
    })?;
    let again = serde_json::to_value(&done.rides)?;
    if let Some(d) = first_difference("runs", &doc["runs"], &again) {
        return Err(bad(format!(
            "{}: driven again, the ride does not give its saved numbers ({d}); its vehicle or road file changed \
             since, or another ridelab version made it",
            path.display()
        )));
    }
    let first = done
        .doc
        .resolve(&super::speed_set(&args.vehicle.set, args.speeds.speed[0]))?;
    Ok(ridelab::report::html::ride_report(
        &ridelab::report::html::RideReport {
            vehicle_name: &args.vehicle.vehicle,
            road_name: args.road.source.spec(),
            vehicle: &first,
            profile: &done.profile,
            runs: &done.rides,
        },
    )?)
}
