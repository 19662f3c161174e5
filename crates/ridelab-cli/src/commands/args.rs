//! The options several commands share, each declared once with its help text and flattened into
//! the commands' argument structs, and the value parsers that plug the library's parsers into
//! clap: a bad value is reported by clap against its option and exits with code 2.

use clap::{Arg, ArgAction, ArgGroup, ArgMatches, ValueEnum};
use ridelab::road::Event;
use ridelab::road::contact::Contact;
use ridelab::vehicle::format::WeightingName;

/// Output format.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// A tidy table for people.
    Table,
    /// One JSON document; keys carry their units.
    Json,
}

/// `--format`: how the results are printed.
#[derive(clap::Args, Clone)]
pub struct FormatArgs {
    /// How to print the results.
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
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

/// A parsed option value with the text the user gave, for messages and printouts that echo it.
#[derive(Clone, Debug)]
pub struct Spelled<T> {
    /// The option's value as given.
    pub text: String,
    /// Its parsed value.
    pub value: T,
}

/// The vehicle of a command that drives at a speed, and its parameter set.
#[derive(clap::Args, Clone)]
pub struct VehicleArgs {
    /// A built-in model name or a path to a model file.
    pub vehicle: String,
    /// Parameter set: a name, or `auto` to pick by speed.
    #[arg(long, default_value = "auto")]
    pub set: String,
}

/// The vehicle of a command without a speed, and its parameter set.
#[derive(clap::Args, Clone)]
pub struct ModelArgs {
    /// A built-in model name or a path to a model file.
    pub vehicle: String,
    /// Parameter set to apply (default: the model's base parameters).
    #[arg(long)]
    pub set: Option<String>,
}

/// How each seat's a_w is obtained, for a command that drives.
#[derive(clap::Args, Clone)]
pub struct AwMethodArgs {
    /// How each seat's a_w is obtained: `sections` weights the seat signals by the ISO 2631-1
    /// second-order sections as they are simulated and keeps nothing (memory independent of the
    /// road's length); `exact` keeps them for the exact frequency-domain weighting and the band
    /// method (calibrate: with --measured only; --signals fits time histories).
    #[arg(long, default_value = "sections", value_parser = ["sections", "exact"])]
    pub aw_method: String,
}

impl AwMethodArgs {
    /// The method.
    pub fn method(&self) -> ridelab::comfort::AwMethod {
        ridelab::comfort::AwMethod::parse(&self.aw_method).expect("clap accepts only the methods' names")
    }
}

/// The time step of a simulation.
#[derive(clap::Args, Clone)]
pub struct StepArgs {
    /// Simulation time step in ms.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub dt_ms: f64,
}

impl StepArgs {
    /// The time step, s.
    pub fn dt_s(&self) -> f64 {
        self.dt_ms / 1000.0
    }
}

/// The speeds of a command that drives at several.
#[derive(clap::Args, Clone)]
pub struct SpeedArgs {
    /// Speeds in km/h, comma-separated.
    #[arg(long, value_delimiter = ',', required = true, allow_negative_numbers = true)]
    pub speed: Vec<f64>,
}

/// The tyre contact models of a command that drives.
#[derive(clap::Args, Clone)]
pub struct ContactArgs {
    /// Tyre contact models, comma-separated: point, average (300 mm), average:BASE_M, cams
    /// (tandem elliptical cams, MF-Swift defaults) or cams:r0=…,shift=…,length=…,height=…,order=….
    #[arg(long, default_value = "point", value_parser = contact_list)]
    pub contact: Spelled<Vec<Contact>>,
}

impl ContactArgs {
    /// The contact models, in the order given.
    pub fn models(&self) -> &[Contact] {
        &self.contact.value
    }
}

/// What a command drives over: `--road SPEC` or `--bump EVENT`.
#[derive(Clone, Debug)]
pub enum RoadSource {
    /// `--road SPEC`: a road's text ([`ridelab::road::source`]).
    Road(String),
    /// `--bump EVENT`: one event on both wheel paths, with lead-in and settling road.
    Bump(Spelled<Event>),
}

impl RoadSource {
    /// The road or event as the user gave it.
    pub fn spec(&self) -> &str {
        match self {
            RoadSource::Road(spec) => spec,
            RoadSource::Bump(event) => &event.text,
        }
    }
}

/// The road options of the commands that drive: exactly one of `--road` (with the options that
/// read a profile file) or `--bump`.
#[derive(Clone)]
pub struct RoadArgs {
    /// The road or the event.
    pub source: RoadSource,
    /// How to read a profile file given as `--road`.
    pub read: super::road::ReadArgs,
}

const ROAD_HELP: &str = "The road: a profile file, a course file (.toml), class:C[,key=value…] or gd_n0:G[,…] \
                         (keys seed, length, spacing, tracks, track_width, waviness, n_min, n_max, method)";
const BUMP_HELP: &str = "An event instead of a road (m): half-sine:H,L, circular:R, trapezoid:H,BASE,TOP, \
                         sinusoid:A,WAVELENGTH,LENGTH, step:H, ramp:H,L or pothole:D,L";

// By hand rather than derived, so that the one-of-two choice clap enforces (an argument group)
// arrives as an enum, not as two options of which exactly one is set.
impl clap::Args for RoadArgs {
    fn augment_args(cmd: clap::Command) -> clap::Command {
        let cmd = cmd.arg(
            Arg::new("road")
                .long("road")
                .value_name("ROAD")
                .action(ArgAction::Set)
                .value_parser(clap::value_parser!(String))
                .help(ROAD_HELP),
        );
        <super::road::ReadArgs as clap::Args>::augment_args(cmd)
            .arg(
                Arg::new("bump")
                    .long("bump")
                    .value_name("BUMP")
                    .action(ArgAction::Set)
                    .value_parser(event)
                    .help(BUMP_HELP),
            )
            .group(ArgGroup::new("road_or_bump").args(["road", "bump"]).required(true))
    }

    fn augment_args_for_update(cmd: clap::Command) -> clap::Command {
        Self::augment_args(cmd)
    }
}

impl clap::FromArgMatches for RoadArgs {
    fn from_arg_matches(m: &ArgMatches) -> Result<Self, clap::Error> {
        Self::from_arg_matches_mut(&mut m.clone())
    }

    fn from_arg_matches_mut(m: &mut ArgMatches) -> Result<Self, clap::Error> {
        let read = <super::road::ReadArgs as clap::FromArgMatches>::from_arg_matches_mut(m)?;
        let source = match (m.remove_one::<Spelled<Event>>("bump"), m.remove_one::<String>("road")) {
            (Some(event), _) => RoadSource::Bump(event),
            (None, Some(road)) => RoadSource::Road(road),
            // The group above makes clap refuse this before it gets here.
            (None, None) => {
                return Err(clap::Error::raw(
                    clap::error::ErrorKind::MissingRequiredArgument,
                    "give --road or --bump\n",
                ));
            }
        };
        Ok(RoadArgs { source, read })
    }

    fn update_from_arg_matches(&mut self, m: &ArgMatches) -> Result<(), clap::Error> {
        *self = Self::from_arg_matches(m)?;
        Ok(())
    }
}

/// A library parser's result as a clap value parser's: its message without the
/// `--option 'VALUE': ` (or `event 'VALUE': `) that clap's own message already says.
fn library<T>(value: &str, parsed: Result<T, ridelab::Error>) -> Result<T, String> {
    parsed.map_err(|e| {
        let message = e.to_string();
        let echo = format!("'{value}': ");
        match message.find(&echo) {
            Some(i) if !message[..i].trim_end().contains(' ') => message[i + echo.len()..].to_string(),
            _ => message,
        }
    })
}

/// `--bump`: [`Event::parse`].
pub fn event(s: &str) -> Result<Spelled<Event>, String> {
    library(s, Event::parse(s)).map(|value| Spelled { text: s.into(), value })
}

/// `--contact` with a list: [`Contact::parse_list`].
pub fn contact_list(s: &str) -> Result<Spelled<Vec<Contact>>, String> {
    library(s, Contact::parse_list(s)).map(|value| Spelled { text: s.into(), value })
}

/// `--contact` with one model: [`Contact::parse`].
pub fn contact(s: &str) -> Result<Contact, String> {
    library(s, Contact::parse(s))
}

/// `--param NAME=LO:HI:STEP|NAME=V1,V2,…`: [`ridelab::study::ParamRange::parse`].
pub fn param_range(s: &str) -> Result<ridelab::study::ParamRange, String> {
    library(s, ridelab::study::ParamRange::parse(s))
}

/// `--param NAME=LO:HI`: [`ridelab::study::Bound::parse`].
pub fn bound(s: &str) -> Result<ridelab::study::Bound, String> {
    library(s, ridelab::study::Bound::parse(s))
}

/// `--constraint METRIC<=LIMIT`: [`ridelab::study::optimise::Constraint::parse`].
pub fn constraint(s: &str) -> Result<ridelab::study::optimise::Constraint, String> {
    library(s, ridelab::study::optimise::Constraint::parse(s))
}

/// `--units` of a profile file: [`ridelab::road::read::LengthUnit::from_option`].
pub fn elevation_unit(s: &str) -> Result<ridelab::road::read::LengthUnit, String> {
    length_unit("--units", s)
}

/// `--distance-units` of a profile file: [`ridelab::road::read::LengthUnit::from_option`].
pub fn distance_unit(s: &str) -> Result<ridelab::road::read::LengthUnit, String> {
    length_unit("--distance-units", s)
}

fn length_unit(option: &str, s: &str) -> Result<ridelab::road::read::LengthUnit, String> {
    let unit = library(s, ridelab::road::read::LengthUnit::from_option(option, Some(s)))?;
    unit.ok_or_else(|| format!("no unit in '{s}'"))
}

/// An ISO 2631 weighting name (`wk`, `Wk`, …): [`WeightingName::parse`].
pub fn weighting_name(s: &str) -> Result<WeightingName, String> {
    WeightingName::parse(s).ok_or_else(|| "use wk, wd, wf, wc, we, wj or wb".to_string())
}

/// The name a [`ValueEnum`] value is spelled by on the command line.
pub fn value_name<T: ValueEnum>(v: &T) -> String {
    v.to_possible_value()
        .map_or_else(String::new, |p| p.get_name().to_string())
}
