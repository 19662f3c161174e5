//! Studies over a model: parameter grids ([`sweep`]), optimisation within bounds under
//! constraints ([`optimise`]) and calibration against measurements ([`calibrate`]). A study
//! varies entries of the model's `[parameters]` table (after its parameter set) and reads
//! [`metrics`] of rides or of the spectral prediction.
//!
//! Each study is a plan (the model, its set rule, the [`crate::ride::Road`], speeds, contact
//! models, step) and one function that runs it ([`sweep::sweep_model`],
//! [`optimise::run_optimise`], [`calibrate::calibrate_measured`],
//! [`calibrate::calibrate_to_signals`]): what the command line and the Python package call, so
//! that both only convert their arguments and print or shape the result. At a parameter point the
//! optimiser and the calibration read every metric of every run ([`evaluate_runs`]).

pub mod batch;
#[cfg(feature = "studies")]
pub mod calibrate;
pub mod metrics;
#[cfg(feature = "studies")]
pub mod optimise;
pub mod sweep;

use crate::comfort::AwMethod;
use crate::error::Error;
#[cfg(not(feature = "rayon"))]
use crate::par::*;
use crate::ride::{Request, Road, SetRule};
use crate::road::contact::Contact;
use crate::vehicle::ModelDoc;
use metrics::{modal_metrics, ride_metrics};
#[cfg(feature = "rayon")]
use rayon::prelude::*;

/// A finite number from text (trimmed), or `None`.
fn finite(t: &str) -> Option<f64> {
    t.trim().parse::<f64>().ok().filter(|v| v.is_finite())
}

/// Opens a study's CSV input (manifest, measurements): header row, fields trimmed, `#` lines
/// comments; errors name the file.
pub(crate) fn open_csv(path: &std::path::Path) -> Result<(csv::Reader<std::fs::File>, csv::StringRecord), Error> {
    let err = |m: String| Error::data_in(path.display(), m);
    let mut r = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_path(path)
        .map_err(|e| err(format!("cannot read: {e}")))?;
    let headers = r.headers().map_err(|e| err(e.to_string()))?.clone();
    Ok((r, headers))
}

/// A parameter and the values a study gives it.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamRange {
    /// Name in the model's `[parameters]` table.
    pub name: String,
    /// Values, in order.
    pub values: Vec<f64>,
}

impl ParamRange {
    /// Parses `NAME=LO:HI:STEP` (LO, LO+STEP, … up to HI inclusive, within 1e-9 of a step) or
    /// `NAME=V1,V2,…`.
    pub fn parse(s: &str) -> Result<Self, Error> {
        let bad = |m: &str| Error::InvalidRequest(format!("--param '{s}': {m}"));
        let (name, spec) = s
            .split_once('=')
            .ok_or_else(|| bad("use NAME=LO:HI:STEP or NAME=V1,V2,…"))?;
        let num = |t: &str| finite(t).ok_or_else(|| bad(&format!("'{t}' is not a number")));
        let values = if spec.contains(':') {
            let parts: Vec<&str> = spec.split(':').collect();
            if parts.len() != 3 {
                return Err(bad("a range is LO:HI:STEP"));
            }
            let (lo, hi, step) = (num(parts[0])?, num(parts[1])?, num(parts[2])?);
            if step <= 0.0 || hi < lo {
                return Err(bad("a range needs LO ≤ HI and STEP > 0"));
            }
            // Counted in f64 before the cast: -1e308:1e308:1 would overflow a usize.
            let n = ((hi - lo) / step + 1e-9).floor() + 1.0;
            if n.is_nan() || n > 1e6 {
                return Err(bad(&if n.is_finite() {
                    format!("{n:.0} values: more than 10⁶")
                } else {
                    "more than 10⁶ values (HI − LO overflows)".to_string()
                }));
            }
            let values: Vec<f64> = (0..n as usize).map(|i| lo + i as f64 * step).collect();
            if values.iter().any(|v| !v.is_finite()) {
                return Err(bad("a value of the range overflows"));
            }
            values
        } else {
            spec.split(',').map(num).collect::<Result<Vec<_>, _>>()?
        };
        if name.trim().is_empty() || values.is_empty() {
            return Err(bad("no name or no values"));
        }
        Ok(ParamRange {
            name: name.trim().to_string(),
            values,
        })
    }
}

/// A parameter's bounds for optimisation and calibration.
#[derive(Debug, Clone, PartialEq)]
pub struct Bound {
    /// Name in the model's `[parameters]` table.
    pub name: String,
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

impl Bound {
    /// Parses `NAME=LO:HI` (LO < HI).
    pub fn parse(s: &str) -> Result<Self, Error> {
        let bad = |m: &str| Error::InvalidRequest(format!("--param '{s}': {m}"));
        let (name, spec) = s.split_once('=').ok_or_else(|| bad("use NAME=LO:HI"))?;
        let (lo, hi) = spec.split_once(':').ok_or_else(|| bad("use NAME=LO:HI"))?;
        let num = |t: &str| finite(t).ok_or_else(|| bad(&format!("'{t}' is not a number")));
        let (lo, hi) = (num(lo)?, num(hi)?);
        if lo >= hi {
            return Err(bad("LO must be < HI"));
        }
        Ok(Bound {
            name: name.trim().to_string(),
            lo,
            hi,
        })
    }
}

/// Refuses a parameter given twice (`--param k=… --param k=…`, or `a+b` next to `b`): only one
/// value could be used, and the table or the optimum would name the other.
pub fn check_distinct<'a>(names: impl IntoIterator<Item = &'a str>) -> Result<(), Error> {
    let mut seen: Vec<&str> = Vec::new();
    for name in names.into_iter().flat_map(|n| n.split('+')).map(str::trim) {
        if seen.contains(&name) {
            return Err(Error::InvalidRequest(format!(
                "--param: '{name}' is given twice; give each parameter once"
            )));
        }
        seen.push(name);
    }
    Ok(())
}

/// `(name, value)` overrides for [`crate::vehicle::ModelDoc::resolve_with`] from bounded
/// parameters and their values.
pub fn overrides(bounds: &[Bound], values: &[f64]) -> Vec<(String, f64)> {
    bounds.iter().zip(values).map(|(b, v)| (b.name.clone(), *v)).collect()
}

/// Start values of bounded parameters: the model's values (after the set of `choice`) clamped
/// into their bounds.
pub fn start_values(
    doc: &crate::vehicle::ModelDoc,
    choice: &crate::vehicle::SetChoice,
    bounds: &[Bound],
) -> Result<Vec<f64>, crate::ModelError> {
    bounds
        .iter()
        .map(|b| doc.parameter(choice, &b.name).map(|v| v.clamp(b.lo, b.hi)))
        .collect()
}

/// Refuses a speed that is not > 0 and an empty list of speeds.
pub fn check_speeds(speeds_kmh: &[f64]) -> Result<(), Error> {
    match speeds_kmh.iter().find(|s| !(s.is_finite() && **s > 0.0)) {
        Some(s) => Err(Error::InvalidRequest(format!("--speed {s} km/h must be > 0"))),
        None if speeds_kmh.is_empty() => Err(Error::InvalidRequest("--speed: give at least one speed".into())),
        None => Ok(()),
    }
}

/// Every metric of one run of [`evaluate_runs`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct RunMetrics {
    /// Speed, km/h.
    pub speed_kmh: f64,
    /// Contact model.
    pub contact: Contact,
    /// Every metric of the ride and the model's natural frequencies ([`metrics`]).
    pub metrics: Vec<(String, f64)>,
}

/// Every metric of the model with `overrides` (applied after the set `set` gives each speed)
/// over `road` at each speed with each contact model (speeds outer, contact models inner), the
/// runs in parallel, each seat's a_w by `aw_method`: what optimisation and calibration evaluate
/// at a parameter point.
#[allow(clippy::too_many_arguments)]
pub fn evaluate_runs(
    doc: &ModelDoc,
    set: &SetRule,
    overrides: &[(String, f64)],
    road: &Road,
    speeds_kmh: &[f64],
    contacts: &[Contact],
    dt_s: f64,
    aw_method: AwMethod,
) -> Result<Vec<RunMetrics>, Error> {
    let jobs: Vec<(f64, Contact)> = speeds_kmh
        .iter()
        .flat_map(|s| contacts.iter().map(move |c| (*s, *c)))
        .collect();
    jobs.par_iter()
        .map(|&(speed_kmh, contact)| {
            let v = doc.resolve_with(&set.choice(speed_kmh), overrides)?;
            let p = road.profile_for(&v, speed_kmh)?;
            let request = Request::new(&v, &p, speed_kmh)
                .contact(contact)
                .dt_s(dt_s)
                .aw_method(aw_method);
            let r = crate::ride::run(&request)?;
            let mut metrics = ride_metrics(&r);
            metrics.extend(modal_metrics(&v)?);
            Ok(RunMetrics {
                speed_kmh,
                contact,
                metrics,
            })
        })
        .collect()
}
