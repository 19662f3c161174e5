//! `ridelab batch`: resumable runs over many profiles.

use super::args::{Format, FormatArgs, Spelled};
use super::study::bar;
use ridelab::road::contact::Contact;
use serde_json::json;

/// Arguments of `ridelab batch`.
#[derive(clap::Args)]
pub struct Args {
    /// A TOML manifest (vehicles, speeds_kmh, contacts, segment_m, profiles, profile_dirs,
    /// [[synthetic]] sets), a CSV manifest (columns profile[, vehicle]) or a folder of profiles.
    pub manifest: String,
    /// Output folder (job results in runs/, tables at the top).
    #[arg(long)]
    pub out: String,
    /// Vehicles for a CSV manifest or a folder, comma-separated.
    #[arg(long, value_delimiter = ',')]
    pub vehicle: Vec<String>,
    /// Speeds for a CSV manifest or a folder, km/h, comma-separated.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub speed: Vec<f64>,
    /// Contact models for a CSV manifest or a folder, comma-separated [default: point].
    #[arg(long, value_parser = super::args::contact_list)]
    pub contact: Option<Spelled<Vec<Contact>>>,
    /// Segment length for a CSV manifest or a folder, m.
    #[arg(long, allow_negative_numbers = true)]
    pub segment: Option<f64>,
    #[command(flatten)]
    pub output: FormatArgs,
}

/// Runs or resumes `ridelab batch`.
pub fn batch(a: &Args) -> anyhow::Result<()> {
    use ridelab::study::batch::{Manifest, ManifestOptions, run_batch};
    let (out, format) = (a.out.as_str(), a.output.format);
    let given = ManifestOptions {
        vehicles: a.vehicle.clone(),
        speeds_kmh: a.speed.clone(),
        // The manifest takes the models as spelled; the parser has checked them.
        contacts: a
            .contact
            .as_ref()
            .map(|c| Contact::split_list(&c.text))
            .unwrap_or_default(),
        segment_m: a.segment,
    };
    let (m, base) = Manifest::open(std::path::Path::new(&a.manifest), given)?;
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
