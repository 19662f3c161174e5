//! `ridelab calibrate`: fit parameters to measured metrics or time histories.

use super::args::{AwMethodArgs, Format, FormatArgs, RoadArgs, StepArgs, VehicleArgs};
use super::study::{check_speeds, road};
use crate::table::{num, render};
use ridelab::Error;
use ridelab::ride::SetRule;
use ridelab::road::contact::Contact;
use ridelab::study::Bound;
use ridelab::study::calibrate::{
    CalibratePlan, Calibration, MeasuredFit, SignalsFit, SpeedRange, calibrate_measured, calibrate_to_signals,
};
use ridelab::vehicle;
use serde_json::json;

/// Arguments of `ridelab calibrate`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub road: RoadArgs,
    /// NAME=LO:HI (LO > 0) for each [parameters] entry to fit.
    #[arg(long = "param", required = true, value_parser = super::args::bound)]
    pub params: Vec<Bound>,
    #[command(flatten)]
    pub data: Data,
    /// Speed of the --signals run, km/h.
    #[arg(long, allow_negative_numbers = true)]
    pub speed: Option<f64>,
    /// Largest time offset searched when aligning --signals, s.
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    pub max_lag_s: f64,
    /// Fit only the measurements with LO ≤ speed ≤ HI (LO:HI, km/h): one fit per speed range.
    #[arg(long, value_parser = speed_range)]
    pub speed_range: Option<SpeedRange>,
    /// Contact model.
    #[arg(long, default_value = "point", value_parser = super::args::contact)]
    pub contact: Contact,
    #[command(flatten)]
    pub vehicle: VehicleArgs,
    #[command(flatten)]
    pub step: StepArgs,
    #[command(flatten)]
    pub aw: AwMethodArgs,
    #[command(flatten)]
    pub output: FormatArgs,
}

/// What the parameters are fitted to: exactly one of `--measured` or `--signals`.
#[derive(Clone)]
pub enum Data {
    /// `--measured`: CSV with `speed_kmh`, `metric`, `value` and optionally `sigma`.
    Measured(String),
    /// `--signals`: CSV of time histories (a time column and columns named as model outputs)
    /// measured at `--speed`, fitted as signals with time alignment.
    Signals(String),
}

// By hand rather than derived, so that the one-of-two choice clap enforces (an argument group)
// arrives as an enum.
impl clap::Args for Data {
    fn augment_args(cmd: clap::Command) -> clap::Command {
        use clap::{Arg, ArgAction, ArgGroup};
        cmd.arg(
            Arg::new("measured")
                .long("measured")
                .value_name("MEASURED")
                .action(ArgAction::Set)
                .value_parser(clap::value_parser!(String))
                .help("CSV with the columns speed_kmh, metric, value and optionally sigma"),
        )
        .arg(
            Arg::new("signals")
                .long("signals")
                .value_name("SIGNALS")
                .action(ArgAction::Set)
                .value_parser(clap::value_parser!(String))
                .help(
                    "Or: CSV of measured time histories (a time column, columns named as model outputs), \
                     fitted as signals after aligning them in time (needs --speed)",
                ),
        )
        .group(
            ArgGroup::new("measured_or_signals")
                .args(["measured", "signals"])
                .required(true),
        )
    }

    fn augment_args_for_update(cmd: clap::Command) -> clap::Command {
        Self::augment_args(cmd)
    }
}

impl clap::FromArgMatches for Data {
    fn from_arg_matches(m: &clap::ArgMatches) -> Result<Self, clap::Error> {
        Self::from_arg_matches_mut(&mut m.clone())
    }

    fn from_arg_matches_mut(m: &mut clap::ArgMatches) -> Result<Self, clap::Error> {
        match (m.remove_one::<String>("measured"), m.remove_one::<String>("signals")) {
            (Some(path), _) => Ok(Data::Measured(path)),
            (None, Some(path)) => Ok(Data::Signals(path)),
            // The group above makes clap refuse this before it gets here.
            (None, None) => Err(clap::Error::raw(
                clap::error::ErrorKind::MissingRequiredArgument,
                "give --measured or --signals\n",
            )),
        }
    }

    fn update_from_arg_matches(&mut self, m: &clap::ArgMatches) -> Result<(), clap::Error> {
        *self = Self::from_arg_matches(m)?;
        Ok(())
    }
}

/// `--speed-range LO:HI`, km/h: [`SpeedRange::parse`].
fn speed_range(s: &str) -> Result<SpeedRange, String> {
    // The message without the `--speed-range 'VALUE': ` that clap's own message already says.
    SpeedRange::parse(s).map_err(|e| {
        let message = e.to_string();
        let echo = format!("--speed-range '{s}': ");
        message.strip_prefix(&echo).map_or(message.clone(), str::to_string)
    })
}

/// Runs a calibration.
pub fn calibrate(a: &Args) -> anyhow::Result<()> {
    let measured_path = match &a.data {
        Data::Measured(path) => path.as_str(),
        Data::Signals(path) => return calibrate_signals(a, path),
    };
    let doc = vehicle::load(&a.vehicle.vehicle)?;
    let bounds = &a.params;
    ridelab::study::check_distinct(bounds.iter().map(|b| b.name.as_str()))?;
    let mut meas = ridelab::study::calibrate::read_measurements(measured_path)?;
    if let Some(range) = &a.speed_range {
        range.select(&mut meas)?;
    }
    let road = road(&a.road)?;
    let plan = CalibratePlan {
        doc: &doc,
        set: SetRule::parse(&a.vehicle.set),
        road: &road,
        contact: a.contact,
        dt_s: a.step.dt_s(),
        aw_method: a.aw.method(),
        bounds,
    };
    let MeasuredFit {
        start,
        calibration: c,
        predicted_start: before,
        predicted_fitted: after,
        ..
    } = calibrate_measured(&plan, &meas)?;
    match a.output.format {
        Format::Json => super::print_json(&json!({
            "vehicle": a.vehicle.vehicle, "measured": measured_path, "termination": c.termination, "evaluations": c.evaluations,
            "rss": c.rss, "aw_method": a.aw.method().as_str(),
            "parameters": parameters_json(&c, &start, bounds),
            "correlation": c.correlation.iter().map(|r| r.iter().map(|v| if v.is_finite() { json!(v) } else { json!(null) }).collect::<Vec<_>>()).collect::<Vec<_>>(),
            "singular_values": c.singular_values,
            "measurements": meas.iter().enumerate().map(|(i, m)| json!({
                "speed_kmh": m.speed_kmh, "metric": m.metric, "measured": m.value,
                "predicted_start": before[i], "predicted_fitted": after[i], "residual": c.residuals[i],
            })).collect::<Vec<_>>(),
        })),
        Format::Table => {
            print_parameters(&c, &start)?;
            let rows: Vec<Vec<String>> = meas
                .iter()
                .enumerate()
                .map(|(i, m)| {
                    vec![
                        num(m.speed_kmh, 4),
                        m.metric.clone(),
                        num(m.value, 4),
                        num(before[i], 4),
                        num(after[i], 4),
                    ]
                })
                .collect();
            out!(
                "{}",
                render(&["speed_kmh", "metric", "measured", "start", "fitted"], &rows)
            )?;
            outln!(
                "{} ({} evaluations), RSS {}",
                c.termination,
                c.evaluations,
                num(c.rss, 4)
            )?;
            Ok(())
        }
    }
}

/// `ridelab calibrate --signals`: least squares on measured time histories.
fn calibrate_signals(a: &Args, path: &str) -> anyhow::Result<()> {
    use ridelab::comfort::record::{AccelUnit, Timing, read_csv};
    let speed = a
        .speed
        .ok_or_else(|| Error::InvalidRequest("--signals needs --speed (the measured run's speed, km/h)".into()))?;
    check_speeds(&[speed])?;
    let doc = vehicle::load(&a.vehicle.vehicle)?;
    let bounds = &a.params;
    ridelab::study::check_distinct(bounds.iter().map(|b| b.name.as_str()))?;
    let record = read_csv(path, &Timing::Detect, AccelUnit::MetresPerSecond2)?;
    let road = road(&a.road)?;
    let plan = CalibratePlan {
        doc: &doc,
        set: SetRule::parse(&a.vehicle.set),
        road: &road,
        contact: a.contact,
        dt_s: a.step.dt_s(),
        aw_method: a.aw.method(),
        bounds,
    };
    let SignalsFit {
        start,
        calibration: c,
        lag_s: lag,
        ..
    } = calibrate_to_signals(&plan, &record, speed, a.max_lag_s, path, &a.vehicle.vehicle)?;
    match a.output.format {
        Format::Json => super::print_json(&json!({
            "vehicle": a.vehicle.vehicle, "signals": path, "speed_kmh": speed, "lag_s": lag,
            "channels": record.channels.iter().map(|c| &c.name).collect::<Vec<_>>(),
            "termination": c.termination, "evaluations": c.evaluations, "rss": c.rss,
            "parameters": parameters_json(&c, &start, bounds),
        })),
        Format::Table => {
            print_parameters(&c, &start)?;
            outln!(
                "signals aligned at +{:.3} s; {} ({} evaluations), RSS {}",
                lag,
                c.termination,
                c.evaluations,
                num(c.rss, 4)
            )?;
            Ok(())
        }
    }
}

fn parameters_json(c: &Calibration, start: &[f64], bounds: &[Bound]) -> serde_json::Value {
    c.names
        .iter()
        .enumerate()
        .map(|(k, n)| {
            json!({
                "name": n, "start": start[k], "fitted": c.params[k], "std_error": c.std_errors[k],
                "identifiable": c.identifiable[k], "at_bound": c.at_bound[k], "bounds": [bounds[k].lo, bounds[k].hi],
            })
        })
        .collect()
}

fn print_parameters(c: &Calibration, start: &[f64]) -> anyhow::Result<()> {
    let rows: Vec<Vec<String>> = (0..c.names.len())
        .map(|k| {
            vec![
                c.names[k].clone(),
                num(start[k], 6),
                num(c.params[k], 6),
                c.std_errors[k].map_or("-".into(), |s| num(s, 3)),
                if c.identifiable[k] { "yes".into() } else { "NO".into() },
                if c.at_bound[k] {
                    "at a bound".into()
                } else {
                    String::new()
                },
            ]
        })
        .collect();
    out!(
        "{}",
        render(
            &["parameter", "start", "fitted", "std_error", "identifiable", "note"],
            &rows
        )
    )?;
    Ok(())
}
