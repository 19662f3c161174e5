//! `ridelab report`: the HTML report of a batch's results (`ridelab::report::batch`).

use std::path::PathBuf;

/// Arguments of `ridelab report`.
#[derive(clap::Args)]
pub struct Args {
    /// The folder `ridelab batch --out` wrote (runs.csv, deltas.csv, runs/)
    pub results: PathBuf,
    /// The HTML file to write (- for standard output) [default: RESULTS/report.html]
    #[arg(long, short = 'o')]
    pub out: Option<String>,
}

pub fn run(a: &Args) -> anyhow::Result<()> {
    if a.results.is_file() {
        return Err(ridelab::Error::InvalidRequest(format!(
            "{}: a file; `ridelab report` reads a batch's results folder (ridelab batch --out); a ride's report is \
             written by `ridelab ride … --report FILE`",
            a.results.display()
        ))
        .into());
    }
    let results = ridelab::report::batch::read_batch(&a.results)?;
    let html = ridelab::report::batch::batch_report(&results)?;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| a.results.join("report.html").display().to_string());
    ridelab::report::write_output(crate::output_path(&out), html.as_bytes())?;
    if out != ridelab::report::output::STDOUT {
        errln!("wrote {out} ({} runs)", results.runs.rows.len());
    }
    Ok(())
}
