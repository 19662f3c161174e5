//! `ridelab`: the command-line front end of the ridelab library. Each subcommand parses its
//! arguments, calls one library function and prints a table or, with `--format json`, one JSON
//! document on stdout. Errors go to stderr, and the exit code tells their kind (see [`exit_code`]).

/// `print!` of results: reports a failed write (a full disk, a closed descriptor) as an error
/// instead of panicking, and goes to standard error when a file output took standard output
/// ([`output_path`]).
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::print_results(format!($($arg)*).as_bytes())
    };
}

/// `println!` of results, as [`out!`].
macro_rules! outln {
    () => {
        $crate::print_results(b"\n")
    };
    ($($arg:tt)*) => {
        $crate::print_results(format!("{}\n", format_args!($($arg)*)).as_bytes())
    };
}

/// `eprintln!` that cannot panic: a note, warning or error that cannot be written (standard error
/// full or closed) is dropped, there being nowhere left to report it; the exit code still tells.
macro_rules! errln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr().lock(), $($arg)*);
    }};
}

/// Set when a file output (`-o -`, `--report -`, `--plot -`) takes standard output.
static STDOUT_TAKEN: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// The path of a file output; `-` (standard output) sends the printed results to standard error
/// instead, so that what is piped on is the file alone.
pub fn output_path(path: &str) -> &std::path::Path {
    if path == ridelab::report::output::STDOUT {
        STDOUT_TAKEN.store(true, std::sync::atomic::Ordering::SeqCst);
    }
    std::path::Path::new(path)
}

/// Prints results on standard output, or on standard error when a file output took it.
fn print_results(bytes: &[u8]) -> Result<(), ridelab::Error> {
    use std::io::Write;
    if STDOUT_TAKEN.load(std::sync::atomic::Ordering::SeqCst) {
        let mut err = std::io::stderr().lock();
        err.write_all(bytes)
            .map_err(|e| ridelab::Error::io("standard error", e))
    } else {
        ridelab::report::output::write_stdout(bytes)
    }
}

mod commands;
mod table;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Road vehicles over road profiles: ride comfort, tyre forces, modes.
#[derive(Parser)]
#[command(name = "ridelab", version, about, long_about = None)]
pub(crate) struct Cli {
    #[command(subcommand)]
    pub(crate) command: Command,
}

/// A batch that ran to the end with failed jobs: its tables hold the others (exit code 5).
#[derive(Debug, thiserror::Error)]
#[error("{failed} of {jobs} jobs failed (listed in {failures}); the tables hold the others, and a rerun retries them")]
pub struct JobsFailed {
    failed: usize,
    jobs: usize,
    failures: String,
}

/// Exit codes, by what went wrong. A documented part of the interface (README). A bad option
/// value is refused by clap, which also exits with [`exit_code::BAD_INPUT`].
mod exit_code {
    /// Anything else (a failure that is neither the input's nor the machine's).
    pub const OTHER: u8 = 1;
    /// Bad input: a model, file, option or path the user gave.
    pub const BAD_INPUT: u8 = 2;
    /// Reading or writing failed (a full disk, a failing device).
    pub const IO: u8 = 3;
    /// A numerical failure (an eigen-decomposition that did not converge, an overflow).
    pub const NUMERICAL: u8 = 4;
    /// A batch finished, but some of its jobs failed.
    pub const JOBS_FAILED: u8 = 5;
}

#[derive(Subcommand)]
pub(crate) enum Command {
    /// Runs the main job on built-in defaults (no files needed): the Sapienza car over its hump
    /// course against the measurements, the bus on a class C road, the 12-DOF car with the three
    /// contact models, and an HTML report.
    Demo(commands::demo::Args),
    /// Lists the built-in vehicle models.
    Models(commands::models::Args),
    /// Natural frequencies, damping ratios and mode shapes of a vehicle.
    Modes(commands::modes::Args),
    /// Drives a vehicle over a bump or a road and reports comfort, tyre forces and every output.
    Ride(commands::ride::Args),
    /// ISO 2631-1 evaluation of measured accelerations (CSV: header row, one column per channel).
    Comfort(commands::comfort::Args),
    /// An ISO 2631 weighting: analog and digital response per band, second-order sections.
    Weighting(commands::weighting::Args),
    /// Road profiles: information, roughness indices, ISO 8608 fit, synthetic roads.
    Road(commands::road::Args),
    /// Frequency-domain prediction on an ISO 8608 road: r.m.s. of every output, a_w of the seats.
    Response(commands::response::Args),
    /// Sweeps model parameters over a grid × speeds × contact models: one table row per run with
    /// every metric, plots of each metric against each parameter.
    Sweep(commands::sweep::Args),
    /// Chooses parameters within bounds to minimise a metric (mean over speeds and contact
    /// models) subject to upper limits on others (Nelder–Mead, argmin).
    Optimise(commands::optimise::Args),
    /// Fits model parameters to measured metrics at several speeds (Levenberg–Marquardt), with
    /// standard errors, correlations and the parameters the data cannot identify.
    Calibrate(commands::calibrate::Args),
    /// Runs (or resumes) a batch from a TOML manifest: profiles × vehicles × speeds × contact
    /// models → runs, segments and contact-model Δ tables in CSV and Parquet under --out.
    Batch(commands::batch::Args),
    /// Writes the HTML report of a saved result: a batch's results folder (distributions of a_w,
    /// a_w and the contact models' Δ against the road's MRI, the worst roads with their own ride
    /// pages, the tables) or a saved ride (ridelab ride --format json, or its --out folder),
    /// whose rides are driven again and must give the saved numbers.
    Report(commands::report::Args),
    /// Prints the continuous state-space matrices (A, B0, B1, C, D0, D1) of a vehicle as JSON.
    Ss(commands::ss::Args),
}

fn main() -> ExitCode {
    // Rust ignores SIGPIPE, which turns a closed pipe (`ridelab … | head`) into a panic on the
    // next print; the default action ends the process quietly, as command-line tools do.
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to the default before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    let result = run(cli.command);
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            errln!("error: {e}");
            let code = if e.downcast_ref::<JobsFailed>().is_some() {
                exit_code::JOBS_FAILED
            } else if e.downcast_ref::<ridelab::ModelError>().is_some() {
                exit_code::BAD_INPUT
            } else {
                match e.downcast_ref::<ridelab::Error>() {
                    Some(l) if l.is_bad_input() => exit_code::BAD_INPUT,
                    Some(ridelab::Error::Io { .. }) => exit_code::IO,
                    Some(ridelab::Error::Numerical(_)) => exit_code::NUMERICAL,
                    _ => exit_code::OTHER,
                }
            };
            ExitCode::from(code)
        }
    }
}

/// Runs one subcommand.
fn run(command: Command) -> anyhow::Result<()> {
    match command {
        Command::Demo(a) => commands::demo::run(&a),
        Command::Models(a) => commands::models::run(&a),
        Command::Modes(a) => commands::modes::run(&a),
        Command::Ride(a) => commands::ride::run(&a),
        Command::Comfort(a) => commands::comfort::run(&a),
        Command::Weighting(a) => commands::weighting::run(&a),
        Command::Road(a) => commands::road::run(&a),
        Command::Response(a) => commands::response::run(&a),
        Command::Sweep(a) => commands::sweep::sweep(&a),
        Command::Optimise(a) => commands::optimise::optimise(&a),
        Command::Calibrate(a) => commands::calibrate::calibrate(&a),
        Command::Batch(a) => commands::batch::batch(&a),
        Command::Report(a) => commands::report::run(&a),
        Command::Ss(a) => commands::ss::run(&a),
    }
}
