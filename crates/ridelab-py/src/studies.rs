//! The studies from Python: sweeps, optimisation, calibration and the spectral response. Each
//! function converts its arguments to the library's (parsed by the library's parsers, so bad
//! input gets the command line's messages), runs the library's study with the GIL released and
//! returns plain Python objects shaped as `ridelab sweep|optimise|calibrate|response --format
//! json` prints them (the sweep as the columns of `ridelab sweep --out`). The package
//! `python/ridelab/_studies.py` turns them into DataFrames.

use super::{RoadHandle, VehicleHandle, array_arg, bad, json_to_py, to_py};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use ridelab::Error;
use ridelab::comfort::record::{AccelUnit, Timing, parse_csv, read_csv};
use ridelab::dynamics::spectral::speed_responses;
use ridelab::report::table::Column;
use ridelab::ride::SetRule;
use ridelab::road::contact::Contact;
use ridelab::road::source::RoadSource;
use ridelab::road::synth::RoadSpec;
use ridelab::study::calibrate::{
    CalibratePlan, Calibration, Measurement, SpeedRange, calibrate_measured, calibrate_to_signals, read_measurements,
};
use ridelab::study::optimise::{Constraint, OptimiseOptions, OptimisePlan, run_optimise};
use ridelab::study::sweep::{sweep_model, sweep_table};
use ridelab::study::{Bound as ParamBound, ParamRange};
use serde_json::{Value, json};

/// The contact models of every string (each may list several: `"point,average"`).
fn contact_models(contacts: &[String]) -> PyResult<Vec<Contact>> {
    let mut models = Vec::new();
    for c in contacts {
        models.extend(Contact::parse_list(c).map_err(to_py)?);
    }
    Ok(models)
}

/// `(name, spec)` pairs as the command line's `--param NAME=SPEC`, with a non-string spec
/// formatted by `spec` (the library's parser then checks and names it).
fn param_text(
    name: &str,
    value: &Bound<'_, PyAny>,
    spec: impl Fn(&Bound<'_, PyAny>) -> PyResult<String>,
) -> PyResult<String> {
    Ok(match value.extract::<String>() {
        Ok(s) => format!("{name}={s}"),
        Err(_) => format!("{name}={}", spec(value)?),
    })
}

/// A sweep's grid: `NAME: "LO:HI:STEP"` / `"V1,V2,…"` (parsed by [`ParamRange::parse`]) or
/// `NAME: values` (1-D, finite).
fn grid(py: Python<'_>, params: &[(String, Bound<'_, PyAny>)]) -> PyResult<Vec<ParamRange>> {
    params
        .iter()
        .map(|(name, value)| match value.extract::<String>() {
            Ok(s) => ParamRange::parse(&format!("{name}={s}")).map_err(to_py),
            Err(_) => Ok(ParamRange {
                name: name.trim().to_string(),
                values: array_arg(py, value, &format!("params['{name}']"))?,
            }),
        })
        .collect()
}

/// Bounds: `NAME: (LO, HI)` or `NAME: "LO:HI"`, parsed by [`ParamBound::parse`].
fn bounds(params: &[(String, Bound<'_, PyAny>)]) -> PyResult<Vec<ParamBound>> {
    params
        .iter()
        .map(|(name, value)| {
            let text = param_text(name, value, |v| {
                let (lo, hi): (f64, f64) = v
                    .extract()
                    .map_err(|_| bad(format!("params['{name}']: give (LO, HI) or \"LO:HI\"")))?;
                Ok(format!("{lo}:{hi}"))
            })?;
            ParamBound::parse(&text).map_err(to_py)
        })
        .collect()
}

/// Constraints: `"METRIC<=LIMIT"` or `(METRIC, LIMIT)`, parsed by [`Constraint::parse`].
fn constraints(items: &[Bound<'_, PyAny>]) -> PyResult<Vec<Constraint>> {
    items
        .iter()
        .map(|c| {
            let text = match c.extract::<String>() {
                Ok(s) => s,
                Err(_) => {
                    let (m, v): (String, f64) = c
                        .extract()
                        .map_err(|_| bad("constraints: give \"METRIC<=LIMIT\" or {METRIC: LIMIT}"))?;
                    format!("{m}<={v}")
                }
            };
            Constraint::parse(&text).map_err(to_py)
        })
        .collect()
}

fn number_map<'a>(names: impl IntoIterator<Item = &'a String>, values: &[f64]) -> serde_json::Map<String, Value> {
    names
        .into_iter()
        .zip(values)
        .map(|(n, v)| (n.clone(), json!(v)))
        .collect()
}

/// Every run of a parameter grid × speeds × contact models ([`sweep_model`]): the columns of
/// [`sweep_table`] (parameters, `speed_kmh`, `contact`, `set`, every metric).
#[pyfunction]
#[pyo3(signature = (vehicle, road, params, speeds_kmh, contacts, set, dt_s, aw_method))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn sweep<'py>(
    py: Python<'py>,
    vehicle: &VehicleHandle,
    road: &RoadHandle,
    params: Vec<(String, Bound<'py, PyAny>)>,
    speeds_kmh: Vec<f64>,
    contacts: Vec<String>,
    set: &str,
    dt_s: f64,
    aw_method: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let aw_method = crate::aw_method(aw_method)?;
    let grid = grid(py, &params)?;
    let contacts = contact_models(&contacts)?;
    let set = SetRule::parse(set);
    let runs = py
        .detach(|| {
            sweep_model(
                &vehicle.doc,
                &set,
                &road.road,
                &grid,
                &speeds_kmh,
                &contacts,
                dt_s,
                aw_method,
                &|| {},
            )
        })
        .map_err(to_py)?;
    let d = PyDict::new(py);
    for (name, column) in sweep_table(&grid, &runs).columns {
        match column {
            Column::Number(v) => d.set_item(name, v)?,
            Column::Text(v) => d.set_item(name, v)?,
        }
    }
    Ok(d)
}

/// An optimisation ([`run_optimise`]), as `ridelab optimise --format json` prints it.
#[pyfunction]
#[pyo3(signature = (vehicle, road, params, objective, constraints, speeds_kmh, contacts, set, dt_s, max_iters, aw_method))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn optimise<'py>(
    py: Python<'py>,
    vehicle: &VehicleHandle,
    road: &RoadHandle,
    params: Vec<(String, Bound<'py, PyAny>)>,
    objective: &str,
    constraints: Vec<Bound<'py, PyAny>>,
    speeds_kmh: Vec<f64>,
    contacts: Vec<String>,
    set: &str,
    dt_s: f64,
    max_iters: u64,
    aw_method: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let aw_method = crate::aw_method(aw_method)?;
    let bounds = bounds(&params)?;
    let constraints = self::constraints(&constraints)?;
    let contacts = contact_models(&contacts)?;
    let plan = OptimisePlan {
        doc: &vehicle.doc,
        set: SetRule::parse(set),
        road: &road.road,
        speeds_kmh: &speeds_kmh,
        contacts: &contacts,
        dt_s,
        aw_method,
        bounds: &bounds,
        objective,
        constraints: &constraints,
        options: OptimiseOptions {
            max_iters,
            ..OptimiseOptions::default()
        },
    };
    let r = py.detach(|| run_optimise(&plan)).map_err(to_py)?;
    let (o, names) = (&r.optimum, bounds.iter().map(|b| &b.name));
    let v = json!({
        "parameters": bounds.iter().map(|b| &b.name).collect::<Vec<_>>(),
        "objective": objective, "objective_value": o.objective,
        "optimum": number_map(names.clone(), &o.params),
        "start": number_map(names, &r.start),
        "feasible": o.feasible, "active_constraints": o.active_constraints, "at_bounds": o.at_bounds,
        "evaluations": o.evaluations,
        "path": o.path,
        "metrics": o.metrics.iter().map(|(k, v)| (k.clone(), json!(v))).collect::<serde_json::Map<_, _>>(),
    });
    json_to_py(py, &v)
}

/// The parameters of a calibration as `ridelab calibrate --format json` lists them.
fn parameters_json(c: &Calibration, start: &[f64], bounds: &[ParamBound]) -> Value {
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

/// Measurements from columns (`speed_kmh`, `metric`, `value`, optionally `sigma`), each checked
/// by [`Measurement::new`].
fn measurements_of(py: Python<'_>, columns: &Bound<'_, PyDict>) -> PyResult<Vec<Measurement>> {
    let column = |name: &str| -> PyResult<Option<Bound<'_, PyAny>>> { columns.get_item(name) };
    let (Some(s), Some(m), Some(v)) = (column("speed_kmh")?, column("metric")?, column("value")?) else {
        return Err(bad(
            "measured: needs the columns speed_kmh, metric, value (and optionally sigma)",
        ));
    };
    let speeds = array_arg(py, &s, "measured speed_kmh")?;
    let metrics: Vec<String> = m
        .extract()
        .map_err(|_| bad("measured metric: give the metric names as strings"))?;
    let values = array_arg(py, &v, "measured value")?;
    let sigma = column("sigma")?
        .map(|x| array_arg(py, &x, "measured sigma"))
        .transpose()?;
    let n = speeds.len();
    if metrics.len() != n || values.len() != n || sigma.as_ref().is_some_and(|x| x.len() != n) {
        return Err(bad("measured: every column needs one entry per measurement"));
    }
    (0..n)
        .map(|i| Measurement::new(speeds[i], &metrics[i], values[i], sigma.as_ref().map(|x| x[i])).map_err(to_py))
        .collect()
}

/// A calibration ([`calibrate_measured`] or [`calibrate_to_signals`]), with the fields of
/// `ridelab calibrate --format json` and, for signals too, the correlation and the singular
/// values.
#[pyfunction]
#[pyo3(signature = (vehicle, road, params, measured_path, measured_columns, signals_path, signals_text, speed_kmh, max_lag_s, speed_range, contact, set, dt_s, aw_method))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn calibrate<'py>(
    py: Python<'py>,
    vehicle: &VehicleHandle,
    road: &RoadHandle,
    params: Vec<(String, Bound<'py, PyAny>)>,
    measured_path: Option<String>,
    measured_columns: Option<Bound<'py, PyDict>>,
    signals_path: Option<String>,
    signals_text: Option<String>,
    speed_kmh: Option<f64>,
    max_lag_s: f64,
    speed_range: Option<(f64, f64)>,
    contact: &str,
    set: &str,
    dt_s: f64,
    aw_method: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let aw_method = crate::aw_method(aw_method)?;
    let bounds = bounds(&params)?;
    let contact = Contact::parse(contact).map_err(to_py)?;
    let plan = CalibratePlan {
        doc: &vehicle.doc,
        set: SetRule::parse(set),
        road: &road.road,
        contact,
        dt_s,
        aw_method,
        bounds: &bounds,
    };
    let correlation = |c: &Calibration| -> Value {
        c.correlation
            .iter()
            .map(|r| {
                r.iter()
                    .map(|v| if v.is_finite() { json!(v) } else { json!(null) })
                    .collect::<Vec<_>>()
            })
            .collect()
    };
    let v = if signals_path.is_some() || signals_text.is_some() {
        let speed = speed_kmh.ok_or_else(|| bad("signals need speed_kmh (the measured run's speed, km/h)"))?;
        let (record, origin) = py
            .detach(|| match (&signals_path, &signals_text) {
                (Some(path), _) => {
                    read_csv(path, &Timing::Detect, AccelUnit::MetresPerSecond2).map(|r| (r, path.clone()))
                }
                (None, Some(text)) => parse_csv(text, "signals", &Timing::Detect, AccelUnit::MetresPerSecond2)
                    .map(|r| (r, "signals".to_string())),
                (None, None) => Err(Error::InvalidRequest("no signals".into())),
            })
            .map_err(to_py)?;
        let name = vehicle.doc.name().to_string();
        let f = py
            .detach(|| calibrate_to_signals(&plan, &record, speed, max_lag_s, &origin, &name))
            .map_err(to_py)?;
        let c = &f.calibration;
        json!({
            "signals": origin, "speed_kmh": speed, "lag_s": f.lag_s,
            "channels": record.channels.iter().map(|c| &c.name).collect::<Vec<_>>(),
            "termination": c.termination, "evaluations": c.evaluations, "rss": c.rss,
            "parameters": parameters_json(c, &f.start, &bounds),
            "correlation": correlation(c), "singular_values": c.singular_values,
        })
    } else {
        let mut meas = match (&measured_path, &measured_columns) {
            (Some(path), _) => py.detach(|| read_measurements(path)).map_err(to_py)?,
            (None, Some(columns)) => measurements_of(py, columns)?,
            (None, None) => return Err(bad("give measured (a CSV file or a DataFrame) or signals")),
        };
        let range = speed_range
            .map(|(lo, hi)| SpeedRange::new(lo, hi))
            .transpose()
            .map_err(to_py)?;
        let f = py
            .detach(|| -> Result<_, Error> {
                if let Some(range) = &range {
                    range.select(&mut meas)?;
                }
                calibrate_measured(&plan, &meas)
            })
            .map_err(to_py)?;
        let c = &f.calibration;
        json!({
            "measured": measured_path, "termination": c.termination, "evaluations": c.evaluations,
            "rss": c.rss,
            "parameters": parameters_json(c, &f.start, &bounds),
            "correlation": correlation(c), "singular_values": c.singular_values,
            "measurements": meas.iter().enumerate().map(|(i, m)| json!({
                "speed_kmh": m.speed_kmh, "metric": m.metric, "measured": m.value,
                "predicted_start": f.predicted_start[i], "predicted_fitted": f.predicted_fitted[i],
                "residual": c.residuals[i],
            })).collect::<Vec<_>>(),
        })
    };
    json_to_py(py, &v)
}

/// The spectral response over a road spectrum (a class letter or a road's text that is a
/// spectrum, [`RoadSource::spectrum`]) at each speed ([`speed_responses`]), as
/// `ridelab response --format json` prints it.
#[pyfunction]
#[pyo3(signature = (vehicle, road, speeds_kmh, set))]
pub(crate) fn response<'py>(
    py: Python<'py>,
    vehicle: &VehicleHandle,
    road: &str,
    speeds_kmh: Vec<f64>,
    set: &str,
) -> PyResult<Bound<'py, PyAny>> {
    // A bare class letter is the class road; anything else is a road's text.
    let text = match RoadSpec::class_of(road) {
        Some(class) => format!("class:{class}"),
        None if road.starts_with("class:") || road.starts_with("gd_n0:") => road.to_string(),
        None => {
            return Err(bad(format!(
                "road_class '{road}': give one of A … H, or a road spectrum class:C[,…] or gd_n0:G[,…]"
            )));
        }
    };
    let source = RoadSource::parse(&text).map_err(to_py)?;
    let spec = source.spectrum().map_err(to_py)?;
    ridelab::study::check_speeds(&speeds_kmh).map_err(to_py)?;
    let runs = py
        .detach(|| speed_responses(&vehicle.doc, &SetRule::parse(set), spec, &speeds_kmh))
        .map_err(to_py)?;
    let v = json!({
        "road": text, "gd_n0_m3": spec.gd_n0_m3, "waviness": spec.waviness,
        "band_cycles_per_m": [spec.band.0, spec.band.1], "track_width_m": spec.track_width_m,
        "runs": runs.iter().map(|r| {
            let (v, s) = (&r.vehicle, &r.response);
            json!({
                "speed_kmh": r.speed_kmh, "set": v.set,
                "linearised": v.linearisation().into_iter()
                    .map(|(element, held)| json!({"element": element, "held": held}))
                    .collect::<Vec<_>>(),
                "outputs": v.outputs.iter().enumerate().map(|(i, o)| json!({
                    "name": o.name, "unit": o.unit(v), "rms": s.rms[i], "aw_m_s2": s.aw_m_s2[i],
                })).collect::<Vec<_>>(),
            })
        }).collect::<Vec<_>>(),
    });
    json_to_py(py, &v)
}
