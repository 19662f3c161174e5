//! `ridelab batch`: resumable runs over many profiles.

use super::study::bar;
use crate::Format;
use ridelab::Error;
use ridelab::road::contact::Contact;
use serde_json::json;

/// `ridelab batch` options.
pub struct BatchArgs<'a> {
    /// TOML manifest, CSV manifest or folder.
    pub manifest: &'a str,
    /// Output folder.
    pub out: &'a str,
    /// Vehicles (CSV manifest or folder).
    pub vehicles: &'a [String],
    /// Speeds (CSV manifest or folder).
    pub speeds_kmh: &'a [f64],
    /// Contact models (CSV manifest or folder).
    pub contact: &'a str,
    /// Segment length (CSV manifest or folder).
    pub segment_m: Option<f64>,
    /// Output format.
    pub format: Format,
}

/// Runs or resumes `ridelab batch`.
pub fn batch(a: &BatchArgs) -> anyhow::Result<()> {
    use ridelab::study::batch::{Manifest, run_batch};
    let (manifest, out, format) = (a.manifest, a.out, a.format);
    let path = std::path::Path::new(manifest);
    Contact::parse_list(a.contact)?;
    let contacts = Contact::split_list(a.contact);
    let (m, base) = if path.is_dir() || manifest.ends_with(".csv") {
        let (mut m, base) = if path.is_dir() {
            let m = Manifest::for_folder(manifest, a.vehicles.to_vec(), a.speeds_kmh.to_vec(), contacts);
            m.validate(path)?;
            (m, std::path::PathBuf::new())
        } else {
            Manifest::read_csv(path, a.vehicles.to_vec(), a.speeds_kmh.to_vec(), contacts)?
        };
        m.segment_m = a.segment_m;
        m.validate(path)?;
        (m, base)
    } else {
        if !a.vehicles.is_empty() || !a.speeds_kmh.is_empty() || a.segment_m.is_some() {
            return Err(Error::InvalidRequest(format!(
                "{manifest}: a TOML manifest gives vehicles, speeds and segments itself; drop --vehicle/--speed/--segment"
            ))
            .into());
        }
        Manifest::read(path)?
    };
    let progress = bar(0, "jobs");
    let started = std::time::Instant::now();
    let report = |done: usize, total: usize| {
        progress.set_length(total as u64);
        progress.set_position(done as u64);
    };
    let s = run_batch(&m, &base, super::output_folder("--out", out)?, &report)?;
    progress.finish_and_clear();
    let elapsed = started.elapsed().as_secs_f64();
    for (job, w) in &s.warnings {
        errln!("warning: {job}: {w}");
    }
    for (job, e) in &s.failed {
        errln!("failed: {job}: {e}");
    }
    let written: Vec<String> = s.written.iter().map(|p| p.display().to_string()).collect();
    match format {
        Format::Json => super::print_json(&json!({
            "jobs": s.jobs, "ran": s.ran, "skipped_finished": s.skipped, "failed": s.failed.len(),
            "runs": s.runs, "elapsed_s": elapsed, "runs_per_s": s.runs as f64 / elapsed.max(1e-9),
            "out": out, "written": written,
            "warnings": s.warnings.iter().map(|(job, w)| json!({"job": job, "warning": w})).collect::<Vec<_>>(),
        }))?,
        Format::Table => {
            outln!(
                "{} jobs ({} run now, {} finished before, {} failed), {} rides in {elapsed:.2} s; wrote {}",
                s.jobs,
                s.ran,
                s.skipped,
                s.failed.len(),
                s.runs,
                written.join(", ")
            )?;
        }
    }
    if s.failed.is_empty() {
        Ok(())
    } else {
        Err(crate::JobsFailed {
            failed: s.failed.len(),
            jobs: s.jobs,
            failures: format!("{out}/failures.csv"),
        }
        .into())
    }
}
