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

use clap::{Parser, Subcommand, ValueEnum};
use std::process::ExitCode;

/// Road vehicles over road profiles: ride comfort, tyre forces, modes.
#[derive(Parser)]
#[command(name = "ridelab", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// A batch that ran to the end with failed jobs: its tables hold the others (exit code 5).
#[derive(Debug, thiserror::Error)]
#[error("{failed} of {jobs} jobs failed (listed in {failures}); the tables hold the others, and a rerun retries them")]
pub struct JobsFailed {
    failed: usize,
    jobs: usize,
    failures: String,
}

/// Exit codes, by what went wrong. A documented part of the interface (README).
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

/// Output format.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// A tidy table for people.
    Table,
    /// One JSON document; keys carry their units.
    Json,
}

/// File format of written tables.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum OutFormat {
    /// Comma-separated text.
    Csv,
    /// Apache Parquet.
    Parquet,
}

impl From<OutFormat> for ridelab::report::table::TableFormat {
    fn from(f: OutFormat) -> Self {
        match f {
            OutFormat::Csv => Self::Csv,
            OutFormat::Parquet => Self::Parquet,
        }
    }
}

#[derive(Subcommand)]
enum Command {
    /// Runs the main job on built-in defaults (no files needed): the Sapienza car over its hump
    /// course against the measurements, the bus on a class C road, the 12-DOF car with the three
    /// contact models, and an HTML report.
    Demo {
        /// Where to write the HTML report.
        #[arg(long, default_value = "ridelab-demo.html")]
        report: String,
    },
    /// Lists the built-in vehicle models.
    Models {
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
    /// Natural frequencies, damping ratios and mode shapes of a vehicle.
    Modes {
        /// A built-in model name or a path to a model file.
        vehicle: String,
        /// Parameter set to apply (default: the model's base parameters).
        #[arg(long)]
        set: Option<String>,
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
    /// Drives a vehicle over a bump or a road and reports comfort, tyre forces and every output.
    Ride {
        /// A built-in model name or a path to a model file.
        vehicle: String,
        /// The event (m): half-sine:H,L, circular:R, trapezoid:H,BASE,TOP, sinusoid:A,WAVELENGTH,LENGTH, step:H, ramp:H,L or pothole:D,L.
        #[arg(long, required_unless_present = "road", conflicts_with = "road")]
        bump: Option<String>,
        /// The road: a profile file, a course file (.toml), or class:C[,seed=N,length=M,spacing=M].
        #[arg(long)]
        road: Option<String>,
        #[command(flatten)]
        read: commands::road::ReadArgs,
        /// Tyre contact models, comma-separated: point, average (300 mm), average:BASE_M, cams
        /// (tandem elliptical cams, MF-Swift defaults) or cams:r0=…,shift=…,length=…,height=…,order=….
        #[arg(long, default_value = "point")]
        contact: String,
        /// Speeds in km/h, comma-separated.
        #[arg(long, value_delimiter = ',', required = true, allow_negative_numbers = true)]
        speed: Vec<f64>,
        /// Per-segment table of seat a_w and tyre forces next to the road's IRI, segment length in m.
        #[arg(long, allow_negative_numbers = true)]
        segment: Option<f64>,
        /// Writes the self-contained HTML report to this file.
        #[arg(long)]
        report: Option<String>,
        /// Parameter set: a name, or `auto` to pick by speed (default: auto).
        #[arg(long, default_value = "auto")]
        set: String,
        /// Simulation time step in ms.
        #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
        dt_ms: f64,
        /// Writes every output's time history and PSD per speed (and contact model) into this folder.
        #[arg(long)]
        out: Option<String>,
        /// File format of the --out tables.
        #[arg(long, value_enum, default_value = "csv")]
        out_format: OutFormat,
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
    /// ISO 2631-1 evaluation of measured accelerations (CSV: header row, one column per channel).
    Comfort {
        /// CSV file with a header row.
        file: String,
        /// Column holding time in s (default: a column named t, time or time_s).
        #[arg(long, conflicts_with = "fs")]
        time_column: Option<String>,
        /// Sampling rate in Hz when the file has no time column (every column is a channel).
        #[arg(long, allow_negative_numbers = true)]
        fs: Option<f64>,
        /// Unit of the values: g or m/s2.
        #[arg(long, default_value = "m/s2")]
        units: String,
        /// Axis of the channels: x, y or z (sets the default weighting and health factor).
        #[arg(long, default_value = "z")]
        axis: String,
        /// Weighting: wk, wd, wf, wc, we, wj, wb (default: wk for z, wd for x and y).
        #[arg(long)]
        weighting: Option<String>,
        /// Posture: seated, standing or recumbent (health guidance is for seated persons).
        #[arg(long, default_value = "seated")]
        posture: String,
        /// Daily exposure for the health and EU assessments, e.g. 8h, 30min (default: the record).
        #[arg(long)]
        duration: Option<String>,
        /// Weighting for running r.m.s., MTVV and VDV: time (second-order sections) or frequency
        /// (exact, FFT). a_w is always computed exactly in the frequency domain.
        #[arg(long, default_value = "time")]
        method: String,
        /// Writes the weighted signal, running r.m.s. and one-third-octave spectrum to this SVG.
        #[arg(long)]
        plot: Option<String>,
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
    /// An ISO 2631 weighting: analog and digital response per band, second-order sections.
    Weighting {
        /// wk, wd, wf, wc, we, wj or wb.
        name: String,
        /// Sampling rate of the digital realisation, Hz.
        #[arg(long, default_value_t = 1000.0, allow_negative_numbers = true)]
        fs: f64,
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
    /// Road profiles: information, roughness indices, ISO 8608 fit, synthetic roads.
    Road {
        #[command(subcommand)]
        command: RoadCommand,
    },
    /// Frequency-domain prediction on an ISO 8608 road: r.m.s. of every output, a_w of the seats.
    Response {
        /// A built-in model name or a path to a model file.
        vehicle: String,
        /// The road: class:A … class:H (two wheel paths, isotropic coherence, 1.5 m track width).
        #[arg(long)]
        road: String,
        /// Speeds in km/h, comma-separated.
        #[arg(long, value_delimiter = ',', required = true, allow_negative_numbers = true)]
        speed: Vec<f64>,
        /// Parameter set: a name, or `auto` to pick by speed.
        #[arg(long, default_value = "auto")]
        set: String,
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
    /// Sweeps model parameters over a grid × speeds × contact models: one table row per run with
    /// every metric, plots of each metric against each parameter.
    Sweep {
        /// A built-in model name or a path to a model file.
        vehicle: String,
        /// The road: a profile file, a course file (.toml), or class:C[,seed=N,length=M,spacing=M].
        #[arg(long, required_unless_present = "bump", conflicts_with = "bump")]
        road: Option<String>,
        #[command(flatten)]
        read: commands::road::ReadArgs,
        /// An event instead of a road (as in `ride --bump`).
        #[arg(long)]
        bump: Option<String>,
        /// NAME=LO:HI:STEP or NAME=V1,V2,… for a [parameters] entry; repeat for a grid.
        #[arg(long = "param", required = true)]
        params: Vec<String>,
        /// Speeds in km/h, comma-separated.
        #[arg(long, value_delimiter = ',', required = true, allow_negative_numbers = true)]
        speed: Vec<f64>,
        /// Contact models, comma-separated (as in `ride`).
        #[arg(long, default_value = "point")]
        contact: String,
        /// Parameter set: a name, or `auto` to pick by speed.
        #[arg(long, default_value = "auto")]
        set: String,
        /// Simulation time step in ms.
        #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
        dt_ms: f64,
        /// Metrics to print and plot, comma-separated (default: seat a_w and tyre force r.m.s.).
        #[arg(long, value_delimiter = ',')]
        metric: Vec<String>,
        /// Writes the whole table: .csv, .parquet or .json.
        #[arg(long)]
        out: Option<String>,
        /// Writes one SVG per metric into this folder.
        #[arg(long)]
        plot: Option<String>,
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
    /// Chooses parameters within bounds to minimise a metric (mean over speeds and contact
    /// models) subject to upper limits on others (Nelder–Mead, argmin).
    Optimise {
        /// A built-in model name or a path to a model file.
        vehicle: String,
        /// The road (as in `ride`).
        #[arg(long, required_unless_present = "bump", conflicts_with = "bump")]
        road: Option<String>,
        #[command(flatten)]
        read: commands::road::ReadArgs,
        /// An event instead of a road.
        #[arg(long)]
        bump: Option<String>,
        /// NAME=LO:HI for each [parameters] entry to optimise.
        #[arg(long = "param", required = true)]
        params: Vec<String>,
        /// Speeds in km/h, comma-separated.
        #[arg(long, value_delimiter = ',', required = true, allow_negative_numbers = true)]
        speed: Vec<f64>,
        /// Contact models, comma-separated.
        #[arg(long, default_value = "point")]
        contact: String,
        /// Parameter set: a name, or `auto` to pick by speed.
        #[arg(long, default_value = "auto")]
        set: String,
        /// Simulation time step in ms.
        #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
        dt_ms: f64,
        /// The metric to minimise, e.g. driver_seat_acceleration.aw_m_s2.
        #[arg(long)]
        objective: String,
        /// METRIC<=LIMIT on the largest value over the runs; repeat for several.
        #[arg(long = "constraint")]
        constraints: Vec<String>,
        /// Iteration limit of the simplex.
        #[arg(long, default_value_t = 300, allow_negative_numbers = true)]
        max_iters: u64,
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
    /// Fits model parameters to measured metrics at several speeds (Levenberg–Marquardt), with
    /// standard errors, correlations and the parameters the data cannot identify.
    Calibrate {
        /// A built-in model name or a path to a model file.
        vehicle: String,
        /// The road (as in `ride`).
        #[arg(long, required_unless_present = "bump", conflicts_with = "bump")]
        road: Option<String>,
        #[command(flatten)]
        read: commands::road::ReadArgs,
        /// An event instead of a road.
        #[arg(long)]
        bump: Option<String>,
        /// NAME=LO:HI (LO > 0) for each [parameters] entry to fit.
        #[arg(long = "param", required = true)]
        params: Vec<String>,
        /// CSV with the columns speed_kmh, metric, value and optionally sigma.
        #[arg(long, required_unless_present = "signals", conflicts_with = "signals")]
        measured: Option<String>,
        /// Or: CSV of measured time histories (a time column, columns named as model outputs),
        /// fitted as signals after aligning them in time (needs --speed).
        #[arg(long)]
        signals: Option<String>,
        /// Speed of the --signals run, km/h.
        #[arg(long, allow_negative_numbers = true)]
        speed: Option<f64>,
        /// Largest time offset searched when aligning --signals, s.
        #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
        max_lag_s: f64,
        /// Fit only the measurements with LO ≤ speed ≤ HI (LO:HI, km/h): one fit per speed range.
        #[arg(long)]
        speed_range: Option<String>,
        /// Contact model.
        #[arg(long, default_value = "point")]
        contact: String,
        /// Parameter set: a name, or `auto` to pick by speed.
        #[arg(long, default_value = "auto")]
        set: String,
        /// Simulation time step in ms.
        #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
        dt_ms: f64,
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
    /// Runs (or resumes) a batch from a TOML manifest: profiles × vehicles × speeds × contact
    /// models → runs, segments and contact-model Δ tables in CSV and Parquet under --out.
    Batch {
        /// A TOML manifest (vehicles, speeds_kmh, contacts, segment_m, profiles, profile_dirs,
        /// [[synthetic]] sets), a CSV manifest (columns profile[, vehicle]) or a folder of profiles.
        manifest: String,
        /// Output folder (job results in runs/, tables at the top).
        #[arg(long)]
        out: String,
        /// Vehicles for a CSV manifest or a folder, comma-separated.
        #[arg(long, value_delimiter = ',')]
        vehicle: Vec<String>,
        /// Speeds for a CSV manifest or a folder, km/h, comma-separated.
        #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
        speed: Vec<f64>,
        /// Contact models for a CSV manifest or a folder, comma-separated.
        #[arg(long, default_value = "point")]
        contact: String,
        /// Segment length for a CSV manifest or a folder, m.
        #[arg(long, allow_negative_numbers = true)]
        segment: Option<f64>,
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
    /// Prints the continuous state-space matrices (A, B0, B1, C, D0, D1) of a vehicle as JSON.
    Ss {
        /// A built-in model name or a path to a model file.
        vehicle: String,
        /// Parameter set to apply.
        #[arg(long)]
        set: Option<String>,
    },
}

#[derive(Subcommand)]
enum RoadCommand {
    /// Length, spacing, wheel paths, gaps, elevation range.
    Info {
        #[command(flatten)]
        profile: commands::road::ProfileArgs,
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
    /// IRI per wheel path (ASTM E1926), MRI, HRI and RN, per segment and overall.
    Iri {
        #[command(flatten)]
        profile: commands::road::ProfileArgs,
        /// Segment length, m (segments start at the profile's first distance).
        #[arg(long, default_value_t = 100.0, allow_negative_numbers = true)]
        segment: f64,
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
    /// Welch PSD and ISO 8608 fit: Gd(n0), waviness, Gd(n0) at w = 2, class.
    Psd {
        #[command(flatten)]
        profile: commands::road::ProfileArgs,
        /// Writes the PSD with the class bounds to this SVG.
        #[arg(long)]
        plot: Option<String>,
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
    /// Synthetic ISO 8608 road (CSV).
    Generate(commands::road::GenerateArgs),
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
        Command::Demo { report } => commands::demo::run(&report),
        Command::Models { format } => commands::models::run(format),
        Command::Modes { vehicle, set, format } => commands::modes::run(&vehicle, set.as_deref(), format),
        Command::Ride {
            vehicle,
            bump,
            road,
            read,
            contact,
            speed,
            segment,
            report,
            set,
            dt_ms,
            out,
            out_format,
            format,
        } => {
            let source = match (&bump, &road) {
                (Some(b), _) => Some(commands::ride::RoadSource::Bump(b)),
                (None, Some(r)) => Some(commands::ride::RoadSource::Road(r)),
                (None, None) => None,
            };
            match source {
                Some(source) => commands::ride::run(&commands::ride::Request {
                    vehicle: &vehicle,
                    source,
                    read: read.options()?,
                    contact: &contact,
                    speeds_kmh: &speed,
                    set: &set,
                    dt_ms,
                    segment_m: segment,
                    out: out.as_deref(),
                    out_format: out_format.into(),
                    report: report.as_deref(),
                    format,
                }),
                None => Err(ridelab::Error::InvalidRequest("give --bump or --road".into()).into()),
            }
        }
        Command::Sweep {
            vehicle,
            road,
            read,
            bump,
            params,
            speed,
            contact,
            set,
            dt_ms,
            metric,
            out,
            plot,
            format,
        } => commands::sweep::sweep(&commands::sweep::SweepArgs {
            vehicle: &vehicle,
            road: commands::study::RoadArgs {
                road: road.as_deref(),
                bump: bump.as_deref(),
                read: read.options()?,
            },
            params: &params,
            speeds_kmh: &speed,
            contact: &contact,
            set: &set,
            dt_ms,
            metrics: &metric,
            out: out.as_deref(),
            plot: plot.as_deref(),
            format,
        }),
        Command::Optimise {
            vehicle,
            road,
            read,
            bump,
            params,
            speed,
            contact,
            set,
            dt_ms,
            objective,
            constraints,
            max_iters,
            format,
        } => commands::optimise::optimise(&commands::optimise::OptimiseArgs {
            vehicle: &vehicle,
            road: commands::study::RoadArgs {
                road: road.as_deref(),
                bump: bump.as_deref(),
                read: read.options()?,
            },
            params: &params,
            speeds_kmh: &speed,
            contact: &contact,
            set: &set,
            dt_ms,
            objective: &objective,
            constraints: &constraints,
            max_iters,
            format,
        }),
        Command::Calibrate {
            vehicle,
            road,
            read,
            bump,
            params,
            measured,
            signals,
            speed,
            max_lag_s,
            speed_range,
            contact,
            set,
            dt_ms,
            format,
        } => commands::calibrate::calibrate(&commands::calibrate::CalibrateArgs {
            vehicle: &vehicle,
            road: commands::study::RoadArgs {
                road: road.as_deref(),
                bump: bump.as_deref(),
                read: read.options()?,
            },
            params: &params,
            measured: measured.as_deref(),
            signals: signals.as_deref(),
            speed_kmh: speed,
            max_lag_s,
            speed_range: speed_range.as_deref(),
            contact: &contact,
            set: &set,
            dt_ms,
            format,
        }),
        Command::Batch {
            manifest,
            out,
            vehicle,
            speed,
            contact,
            segment,
            format,
        } => commands::batch::batch(&commands::batch::BatchArgs {
            manifest: &manifest,
            out: &out,
            vehicles: &vehicle,
            speeds_kmh: &speed,
            contact: &contact,
            segment_m: segment,
            format,
        }),
        Command::Ss { vehicle, set } => commands::ss::run(&vehicle, set.as_deref()),
        Command::Response {
            vehicle,
            road,
            speed,
            set,
            format,
        } => commands::response::run(&vehicle, &road, &speed, &set, format),
        Command::Comfort {
            file,
            time_column,
            fs,
            units,
            axis,
            weighting,
            posture,
            duration,
            method,
            plot,
            format,
        } => commands::comfort::run(&commands::comfort::Args {
            file: &file,
            time_column: time_column.as_deref(),
            fs_hz: fs,
            units: &units,
            axis: &axis,
            weighting: weighting.as_deref(),
            posture: &posture,
            duration: duration.as_deref(),
            method: &method,
            plot: plot.as_deref(),
            format,
        }),
        Command::Weighting { name, fs, format } => commands::weighting::run(&name, fs, format),
        Command::Road { command } => match command {
            RoadCommand::Info { profile, format } => commands::road::info(&profile, format),
            RoadCommand::Iri {
                profile,
                segment,
                format,
            } => commands::road::iri(&profile, segment, format),
            RoadCommand::Psd { profile, plot, format } => commands::road::psd(&profile, plot.as_deref(), format),
            RoadCommand::Generate(g) => commands::road::generate_road(&g),
        },
    }
}
