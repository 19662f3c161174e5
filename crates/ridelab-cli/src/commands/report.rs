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
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| a.results.join("report.html").display().to_string());
    // The links to the job files: relative when the page lands in the results folder, else by
    // the folder's absolute path.
    let folder = std::fs::canonicalize(&a.results)?;
    let beside = out != ridelab::report::output::STDOUT
        && std::path::Path::new(&out)
            .parent()
            .map(|p| {
                if p.as_os_str().is_empty() {
                    std::path::Path::new(".")
                } else {
                    p
                }
            })
            .and_then(|p| std::fs::canonicalize(p).ok())
            .is_some_and(|p| p == folder);
    let links_to = if beside {
        String::new()
    } else {
        format!("{}/", folder.display())
    };
    let html = ridelab::report::batch::batch_report(&results, &links_to)?;
    ridelab::report::write_output(crate::output_path(&out), html.as_bytes())?;
    if out != ridelab::report::output::STDOUT {
        errln!("wrote {out} ({} runs)", results.runs.rows.len());
    }
    Ok(())
}
