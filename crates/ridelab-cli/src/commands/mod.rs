//! One module per subcommand, each with its clap argument struct next to the code that runs it;
//! the options several commands share are in [`args`].

pub mod args;
pub mod batch;
pub mod calibrate;
pub mod comfort;
pub mod demo;
pub mod models;
pub mod modes;
pub mod optimise;
pub mod report;
pub mod response;
pub mod ride;
pub mod road;
pub mod ss;
pub mod study;
pub mod sweep;
pub mod weighting;

use ridelab::vehicle::{self, SetChoice, Vehicle};

/// Loads a built-in or file model and applies a parameter set.
pub fn load_vehicle(reference: &str, set: &SetChoice) -> anyhow::Result<Vehicle> {
    let doc = vehicle::load(reference)?;
    Ok(doc.resolve(set)?)
}

/// `--set NAME` or none → a set choice for commands without a speed.
pub fn fixed_set(set: Option<&str>) -> SetChoice {
    set.map_or(SetChoice::Base, |s| SetChoice::Named(s.to_string()))
}

/// `--set NAME|auto` at a speed → a set choice (`auto` picks the set whose speed range holds it).
pub fn speed_set(set: &str, speed_kmh: f64) -> SetChoice {
    if set == "auto" {
        SetChoice::Auto { speed_kmh }
    } else {
        SetChoice::Named(set.to_string())
    }
}

/// Prints a JSON value on stdout.
pub fn print_json(value: &serde_json::Value) -> anyhow::Result<()> {
    outln!("{}", serde_json::to_string_pretty(value)?)?;
    Ok(())
}

/// How the linear model holds each nonlinear element of `v` ([`ridelab::vehicle::Vehicle::linearisation`]),
/// as the JSON `linearised` array.
pub fn linearised_json(v: &ridelab::vehicle::Vehicle) -> serde_json::Value {
    v.linearisation()
        .into_iter()
        .map(|(element, held)| serde_json::json!({"element": element, "held": held}))
        .collect()
}

/// Prints `note: {what}; …held at their static tangents:` and one line per nonlinear element of
/// `v`, when it has any.
pub fn print_linearisation(v: &ridelab::vehicle::Vehicle, what: &str) -> anyhow::Result<()> {
    let held = v.linearisation();
    if !held.is_empty() {
        outln!("note: {what}; the model's nonlinear elements are held at their static tangents:")?;
        for (element, how) in held {
            outln!("  {element}: {how}")?;
        }
    }
    Ok(())
}

/// The folder of a folder output (`ride --out`, `batch --out`): `-` and an empty path are
/// refused (a folder of files cannot go to standard output, and an empty name would write into
/// the current folder).
pub fn output_folder<'a>(option: &str, path: &'a str) -> anyhow::Result<&'a std::path::Path> {
    if path.trim().is_empty() || path == "-" {
        return Err(ridelab::Error::InvalidRequest(format!(
            "{option} '{path}': name a folder (it receives several files)"
        ))
        .into());
    }
    Ok(std::path::Path::new(path))
}
