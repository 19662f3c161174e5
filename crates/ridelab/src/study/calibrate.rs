//! Calibration: fit chosen model parameters to measured values by least squares with the
//! Levenberg–Marquardt solver of the `levenberg-marquardt` crate (MINPACK's algorithm).
//!
//! The fit runs in the logarithms of the parameters (stiffness, damping, mass and inertia are
//! positive and span decades), so the Jacobian's columns are sensitivities per relative change.
//! Parameters are held inside their bounds by projection. The Jacobian is taken by central
//! differences (the model is a simulation). At the solution the report gives the residuals, the
//! standard errors and the correlation matrix from `s²·(JᵀJ)⁻¹` (s² = RSS/(m − n), the linearised
//! covariance of non-linear least squares), and the parameters the data cannot identify:
//! those with a large share in a right singular vector of J whose singular value is below
//! 10⁻⁶ of the largest (or all of them beyond the number of measurements), and those whose
//! standard error exceeds their value. A value on a bound is reported as such.
//!
//! A model is calibrated against measured metrics at several speeds with
//! [`calibrate_measured`] (each measurement predicted by the run at its speed, optionally only
//! those of a [`SpeedRange`]: one fit per speed band, as the source studies calibrated one
//! parameter set per band), or against measured time histories with [`calibrate_to_signals`]
//! (each column matched to a model output by [`match_channels`]).

use super::Bound;
use super::metrics::pick;
use crate::comfort::AwMethod;
use crate::comfort::record::Record as MeasuredRecord;
use crate::error::Error;
use crate::ride::{Record, Request, Road, SetRule};
use crate::road::contact::Contact;
use crate::vehicle::{ModelDoc, Output, Vehicle};
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Dyn, Owned};
use std::cell::RefCell;

/// The model's predictions of the measured values at a parameter point.
pub type Predict<'a> = dyn Fn(&[f64]) -> Result<Vec<f64>, Error> + 'a;

/// The result of a calibration.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct Calibration {
    /// Parameter names.
    pub names: Vec<String>,
    /// Fitted values.
    pub params: Vec<f64>,
    /// Residuals (prediction − measurement), per measurement.
    pub residuals: Vec<f64>,
    /// Sum of squared (weighted) residuals.
    pub rss: f64,
    /// Standard errors of the fitted values (`None` without degrees of freedom or for an
    /// unidentifiable parameter).
    pub std_errors: Vec<Option<f64>>,
    /// Correlation matrix of the parameters (NaN where undefined).
    pub correlation: Vec<Vec<f64>>,
    /// Singular values of the Jacobian in log-parameters.
    pub singular_values: Vec<f64>,
    /// Whether each parameter is identifiable from the data.
    pub identifiable: Vec<bool>,
    /// Whether each fitted value sits on a bound (its standard error is then not meaningful).
    pub at_bound: Vec<bool>,
    /// Model evaluations used.
    pub evaluations: usize,
    /// The solver's termination reason.
    pub termination: String,
}

struct Fit<'a> {
    bounds: &'a [Bound],
    predict: &'a Predict<'a>,
    measured: &'a [f64],
    weights: &'a [f64],
    x: DVector<f64>,
    evaluations: RefCell<usize>,
    failure: RefCell<Option<Error>>,
}

impl Fit<'_> {
    fn params_of(&self, x: &DVector<f64>) -> Vec<f64> {
        x.iter()
            .zip(self.bounds)
            .map(|(v, b)| v.exp().clamp(b.lo, b.hi))
            .collect()
    }

    fn residuals_at(&self, x: &DVector<f64>) -> Option<DVector<f64>> {
        *self.evaluations.borrow_mut() += 1;
        match (self.predict)(&self.params_of(x)) {
            Ok(p) if p.len() == self.measured.len() => Some(DVector::from_iterator(
                p.len(),
                p.iter()
                    .zip(self.measured)
                    .zip(self.weights)
                    .map(|((p, m), w)| (p - m) * w),
            )),
            Ok(p) => {
                self.failure.borrow_mut().get_or_insert(Error::Numerical(format!(
                    "calibrate: the model predicted {} values for {} measurements",
                    p.len(),
                    self.measured.len()
                )));
                None
            }
            Err(e) => {
                self.failure.borrow_mut().get_or_insert(e);
                None
            }
        }
    }

    fn jacobian_at(&self, x: &DVector<f64>) -> Option<DMatrix<f64>> {
        let n = x.len();
        let mut j = DMatrix::zeros(self.measured.len(), n);
        for k in 0..n {
            let h = 1e-4;
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[k] += h;
            xm[k] -= h;
            let (rp, rm) = (self.residuals_at(&xp)?, self.residuals_at(&xm)?);
            j.set_column(k, &((rp - rm) / (2.0 * h)));
        }
        Some(j)
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Fit<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        // Project onto the bounds (in log space).
        self.x = DVector::from_iterator(
            x.len(),
            x.iter().zip(self.bounds).map(|(v, b)| v.clamp(b.lo.ln(), b.hi.ln())),
        );
    }

    fn params(&self) -> DVector<f64> {
        self.x.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        self.residuals_at(&self.x)
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        self.jacobian_at(&self.x)
    }
}

/// Fits the parameters of `bounds` (all > 0), starting from `start`, so that `predict` matches
/// `measured`; `sigma` gives each measurement's standard deviation (weights 1/σ), or `None` for
/// equal weights.
pub fn calibrate(
    bounds: &[Bound],
    start: &[f64],
    predict: &Predict,
    measured: &[f64],
    sigma: Option<&[f64]>,
) -> Result<Calibration, Error> {
    if bounds.is_empty() || start.len() != bounds.len() {
        return Err(Error::InvalidRequest(
            "calibrate: give one start value per parameter".into(),
        ));
    }
    for (b, s) in bounds.iter().zip(start) {
        if b.lo <= 0.0 {
            return Err(Error::InvalidRequest(format!(
                "calibrate: bounds of '{}' must be > 0 (the fit runs in logarithms)",
                b.name
            )));
        }
        if !(b.lo..=b.hi).contains(s) {
            return Err(Error::InvalidRequest(format!(
                "calibrate: start value {s} of '{}' is outside its bounds {}:{}",
                b.name, b.lo, b.hi
            )));
        }
    }
    if measured.is_empty() {
        return Err(Error::InvalidRequest("calibrate: no measurements".into()));
    }
    let weights: Vec<f64> = match sigma {
        Some(s) if s.len() == measured.len() && s.iter().all(|v| *v > 0.0 && v.is_finite()) => {
            s.iter().map(|v| 1.0 / v).collect()
        }
        Some(_) => {
            return Err(Error::InvalidRequest(
                "calibrate: one standard deviation > 0 per measurement".into(),
            ));
        }
        None => vec![1.0; measured.len()],
    };
    let fit = Fit {
        bounds,
        predict,
        measured,
        weights: &weights,
        x: DVector::from_iterator(start.len(), start.iter().map(|v| v.ln())),
        evaluations: RefCell::new(0),
        failure: RefCell::new(None),
    };
    let (fit, report) = LevenbergMarquardt::new()
        .with_patience(200)
        .with_stepbound(0.1)
        .minimize(fit);
    if let Some(e) = fit.failure.borrow_mut().take() {
        return Err(e);
    }
    let x = fit.x.clone();
    let params = fit.params_of(&x);
    let r = fit
        .residuals_at(&x)
        .ok_or_else(|| Error::Numerical("calibrate: no residuals at the solution".into()))?;
    let j = fit
        .jacobian_at(&x)
        .ok_or_else(|| Error::Numerical("calibrate: no Jacobian at the solution".into()))?;
    let (m, n) = (measured.len(), bounds.len());
    let rss = r.norm_squared();
    let svd = j.clone().svd(false, true);
    let v_t = svd
        .v_t
        .clone()
        .ok_or_else(|| Error::Numerical("calibrate: SVD failed".into()))?;
    let sv: Vec<f64> = svd.singular_values.iter().copied().collect();
    let smax = sv.iter().copied().fold(0.0, f64::max);
    let mut identifiable = vec![true; n];
    for (i, s) in sv.iter().enumerate() {
        if *s <= 1e-6 * smax || smax == 0.0 {
            for (k, id) in identifiable.iter_mut().enumerate() {
                if v_t[(i, k)].abs() > 0.3 {
                    *id = false;
                }
            }
        }
    }
    if m < n {
        // Fewer measurements than parameters: the right singular vectors beyond m have zero
        // singular value (nalgebra's thin SVD does not return them): flag the weakest columns.
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|a, b| j.column(*a).norm().total_cmp(&j.column(*b).norm()));
        for k in order.into_iter().take(n - m) {
            identifiable[k] = false;
        }
    }
    // Linearised covariance in log space: s²·(JᵀJ)⁺.
    let s2 = if m > n { Some(rss / (m - n) as f64) } else { None };
    let jtj = j.transpose() * &j;
    let cov = jtj.pseudo_inverse(1e-12 * smax * smax).ok();
    let at_bound: Vec<bool> = x
        .iter()
        .zip(bounds)
        .map(|(v, b)| (v - b.lo.ln()).abs() < 1e-6 || (b.hi.ln() - v).abs() < 1e-6)
        .collect();
    let mut std_errors = vec![None; n];
    let mut correlation = vec![vec![f64::NAN; n]; n];
    if let (Some(s2), Some(cov)) = (s2, cov) {
        for k in 0..n {
            if identifiable[k] {
                let se = params[k] * (s2 * cov[(k, k)]).sqrt();
                std_errors[k] = Some(se);
                // A standard error larger than the value: the data do not determine it.
                if se > params[k] {
                    identifiable[k] = false;
                }
            }
            for l in 0..n {
                if identifiable[k] && identifiable[l] {
                    correlation[k][l] = cov[(k, l)] / (cov[(k, k)] * cov[(l, l)]).sqrt();
                }
            }
        }
    }
    let evaluations = *fit.evaluations.borrow();
    Ok(Calibration {
        names: bounds.iter().map(|b| b.name.clone()).collect(),
        params,
        residuals: r.iter().zip(&weights).map(|(v, w)| v / w).collect(),
        rss,
        std_errors,
        correlation,
        singular_values: sv,
        identifiable,
        at_bound,
        evaluations,
        termination: format!("{:?}", report.termination),
    })
}

/// Measured time histories of some model outputs, uniformly sampled.
#[derive(Debug, Clone)]
pub struct Signals {
    /// Sampling rate, Hz.
    pub fs_hz: f64,
    /// One series per fitted channel.
    pub channels: Vec<Vec<f64>>,
}

/// The model's time histories of the fitted channels at a parameter point, sampled every
/// `dt_s` from the start of the simulation.
pub type Simulate<'a> = dyn Fn(&[f64]) -> Result<(Vec<Vec<f64>>, f64), Error> + 'a;

/// Value of `x` (step `dt`) at time `t` by linear interpolation; 0 outside the record.
fn at_time(x: &[f64], dt: f64, t: f64) -> f64 {
    let pos = t / dt;
    if pos < 0.0 || pos > (x.len() - 1) as f64 {
        return 0.0;
    }
    let i = (pos.floor() as usize).min(x.len().saturating_sub(2));
    let f = pos - i as f64;
    if x.len() == 1 {
        x[0]
    } else {
        x[i] + f * (x[i + 1] - x[i])
    }
}

/// The lag (s, a multiple of the measured step, |lag| ≤ `max_lag_s`) that best aligns the
/// simulation with the measurement: the largest sum over channels of the normalised
/// cross-correlation of `measured[k]` with `simulated(k/fs + lag)`.
pub(crate) fn best_lag(simulated: &[Vec<f64>], dt_s: f64, measured: &Signals, max_lag_s: f64) -> f64 {
    let fs = measured.fs_hz;
    let max_k = (max_lag_s * fs).round() as i64;
    let mut best = (f64::NEG_INFINITY, 0.0);
    for l in -max_k..=max_k {
        let lag = l as f64 / fs;
        let mut score = 0.0;
        for (sim, meas) in simulated.iter().zip(&measured.channels) {
            let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
            for (k, y) in meas.iter().enumerate() {
                let x = at_time(sim, dt_s, k as f64 / fs + lag);
                sxy += x * y;
                sxx += x * x;
                syy += y * y;
            }
            if sxx > 0.0 && syy > 0.0 {
                score += sxy / (sxx * syy).sqrt();
            }
        }
        if score > best.0 {
            best = (score, lag);
        }
    }
    best.1
}

/// Fits parameters to measured time histories (issue 6, calibration (b)): least squares on the
/// signals, each channel weighted by the inverse of its measured r.m.s., after aligning the
/// simulation in time by cross-correlation (`best_lag`); the alignment is found at the start
/// values and again at the fit, which is repeated once if the lag moved. Returns the
/// calibration and the lag in s (measured time `t` corresponds to simulated time `t + lag`).
pub fn calibrate_signals(
    bounds: &[Bound],
    start: &[f64],
    simulate: &Simulate,
    measured: &Signals,
    max_lag_s: f64,
) -> Result<(Calibration, f64), Error> {
    if measured.channels.is_empty() || measured.channels.iter().any(|c| c.len() < 2) {
        return Err(Error::InvalidRequest("calibrate: no measured signal".into()));
    }
    // The lag search costs (2·max_lag·fs + 1) correlations of the whole record: bounded by the
    // record's own duration, beyond which no part of it would overlap the simulation anyway.
    let duration_s = measured.channels[0].len() as f64 / measured.fs_hz;
    if !(max_lag_s.is_finite() && (0.0..=duration_s).contains(&max_lag_s)) {
        return Err(Error::InvalidRequest(format!(
            "--max-lag-s {max_lag_s}: give a lag from 0 to the measured record's duration, {duration_s:.3} s"
        )));
    }
    if !(measured.fs_hz.is_finite() && measured.fs_hz > 0.0) {
        return Err(Error::InvalidRequest(format!(
            "calibrate: sampling rate {} Hz must be > 0",
            measured.fs_hz
        )));
    }
    let flat: Vec<f64> = measured.channels.iter().flatten().copied().collect();
    let sigma: Vec<f64> = measured
        .channels
        .iter()
        .flat_map(|c| {
            let rms = (c.iter().map(|v| v * v).sum::<f64>() / c.len() as f64)
                .sqrt()
                .max(1e-300);
            std::iter::repeat_n(rms, c.len())
        })
        .collect();
    let fit_with_lag = |start: &[f64], lag: f64| {
        let predict = |p: &[f64]| -> Result<Vec<f64>, Error> {
            let (sim, dt) = simulate(p)?;
            Ok(sim
                .iter()
                .zip(&measured.channels)
                .flat_map(|(s, m)| (0..m.len()).map(move |k| at_time(s, dt, k as f64 / measured.fs_hz + lag)))
                .collect())
        };
        calibrate(bounds, start, &predict, &flat, Some(&sigma))
    };
    let (sim0, dt0) = simulate(start)?;
    let mut lag = best_lag(&sim0, dt0, measured, max_lag_s);
    let mut c = fit_with_lag(start, lag)?;
    let (sim1, dt1) = simulate(&c.params)?;
    let lag1 = best_lag(&sim1, dt1, measured, max_lag_s);
    if (lag1 - lag).abs() > 0.5 / measured.fs_hz {
        lag = lag1;
        let params = c.params.clone();
        c = fit_with_lag(&params, lag)?;
    }
    Ok((c, lag))
}

/// One measured metric at a speed.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Measurement {
    /// Speed of the run, km/h.
    pub speed_kmh: f64,
    /// Metric name (see [`super::metrics`]).
    pub metric: String,
    /// Measured value.
    pub value: f64,
    /// Its standard deviation, if known.
    pub sigma: Option<f64>,
}

impl Measurement {
    /// A measurement; refuses a value, speed or standard deviation that is not finite.
    pub fn new(speed_kmh: f64, metric: &str, value: f64, sigma: Option<f64>) -> Result<Self, Error> {
        for (what, v) in [("speed_kmh", Some(speed_kmh)), ("value", Some(value)), ("sigma", sigma)] {
            if let Some(v) = v.filter(|v| !v.is_finite()) {
                return Err(Error::InvalidRequest(format!(
                    "measurement of '{metric}' at {speed_kmh} km/h: {what} {v} is not finite"
                )));
            }
        }
        Ok(Measurement {
            speed_kmh,
            metric: metric.to_string(),
            value,
            sigma,
        })
    }
}

/// Reads measured metrics: CSV with the columns `speed_kmh`, `metric`, `value` and optionally
/// `sigma` (other columns ignored, `#` lines are comments). Errors name the file, line and column.
pub fn read_measurements(path: &str) -> Result<Vec<Measurement>, Error> {
    let err = |m: String| Error::data_in(path, m.to_string());
    let (mut r, headers) = super::open_csv(std::path::Path::new(path))?;
    let col = |name: &str| headers.iter().position(|h| h == name);
    let (s, m, v) = match (col("speed_kmh"), col("metric"), col("value")) {
        (Some(s), Some(m), Some(v)) => (s, m, v),
        _ => {
            return Err(err(
                "needs the columns speed_kmh, metric, value (and optionally sigma)".into()
            ));
        }
    };
    let sig = col("sigma");
    let mut out = Vec::new();
    for rec in r.records() {
        let rec = rec.map_err(|e| err(e.to_string()))?;
        let line = rec.position().map_or(0, |p| p.line());
        let number = |c: usize, what: &str| -> Result<f64, Error> {
            rec.get(c)
                .and_then(|t| t.parse::<f64>().ok())
                .filter(|x| x.is_finite())
                .ok_or_else(|| err(format!("line {line}, column {}: {what} is not a number", c + 1)))
        };
        out.push(Measurement {
            speed_kmh: number(s, "speed_kmh")?,
            metric: rec.get(m).unwrap_or_default().to_string(),
            value: number(v, "value")?,
            sigma: sig.map(|c| number(c, "sigma")).transpose()?,
        });
    }
    if out.is_empty() {
        return Err(err("no measurements".into()));
    }
    Ok(out)
}

/// The speeds a calibration fits: `LO ≤ speed ≤ HI`, km/h.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedRange {
    /// Lowest speed, km/h.
    pub lo_kmh: f64,
    /// Highest speed, km/h.
    pub hi_kmh: f64,
    /// The range as the user spelled it, for messages.
    text: String,
}

impl SpeedRange {
    /// The range from `lo_kmh` to `hi_kmh` (LO ≤ HI).
    pub fn new(lo_kmh: f64, hi_kmh: f64) -> Result<Self, Error> {
        if lo_kmh <= hi_kmh {
            Ok(SpeedRange {
                lo_kmh,
                hi_kmh,
                text: format!("{lo_kmh}:{hi_kmh}"),
            })
        } else {
            Err(Error::InvalidRequest(format!(
                "--speed-range {lo_kmh}:{hi_kmh}: use LO:HI in km/h, LO ≤ HI"
            )))
        }
    }

    /// Parses `LO:HI`, km/h.
    pub fn parse(s: &str) -> Result<Self, Error> {
        let bad = || Error::InvalidRequest(format!("--speed-range '{s}': use LO:HI in km/h, LO ≤ HI"));
        let (lo, hi) = s.split_once(':').ok_or_else(bad)?;
        match (lo.trim().parse::<f64>(), hi.trim().parse::<f64>()) {
            (Ok(lo), Ok(hi)) if lo <= hi => Ok(SpeedRange {
                lo_kmh: lo,
                hi_kmh: hi,
                text: s.to_string(),
            }),
            _ => Err(bad()),
        }
    }

    /// Keeps the measurements in the range; refuses a range without any.
    pub fn select(&self, measurements: &mut Vec<Measurement>) -> Result<(), Error> {
        measurements.retain(|m| m.speed_kmh >= self.lo_kmh && m.speed_kmh <= self.hi_kmh);
        if measurements.is_empty() {
            return Err(Error::InvalidRequest(format!(
                "--speed-range {}: no measurement in it",
                self.text
            )));
        }
        Ok(())
    }
}

/// What a calibration drives: the model, its sets, the road, one contact model and the step,
/// and the parameters fitted.
#[derive(Debug, Clone)]
pub struct CalibratePlan<'a> {
    /// The model.
    pub doc: &'a ModelDoc,
    /// Which parameter set each speed gets.
    pub set: SetRule,
    /// The road.
    pub road: &'a Road,
    /// Contact model.
    pub contact: Contact,
    /// Simulation step, s.
    pub dt_s: f64,
    /// How each seat's a_w is obtained, for measured a_w values (a signal fit refuses the exact
    /// method: it compares time histories).
    pub aw_method: AwMethod,
    /// The parameters fitted and their bounds (LO > 0).
    pub bounds: &'a [Bound],
}

/// The result of [`calibrate_measured`].
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct MeasuredFit {
    /// Start values: the model's values (after the set of the first measured speed) clamped
    /// into the bounds.
    pub start: Vec<f64>,
    /// The fit.
    pub calibration: Calibration,
    /// The model's prediction of each measurement at the start values.
    pub predicted_start: Vec<f64>,
    /// Its prediction at the fitted values.
    pub predicted_fitted: Vec<f64>,
}

/// Fits the plan's parameters to measured metrics (weights 1/σ when every measurement has a
/// `sigma`): each measurement is predicted by the run at its speed; the speeds are those
/// measured, in order of first appearance. Filter the measurements with [`SpeedRange::select`]
/// first to fit one speed band.
pub fn calibrate_measured(plan: &CalibratePlan, measurements: &[Measurement]) -> Result<MeasuredFit, Error> {
    super::check_distinct(plan.bounds.iter().map(|b| b.name.as_str()))?;
    let mut speeds: Vec<f64> = Vec::new();
    for m in measurements {
        if !speeds.contains(&m.speed_kmh) {
            speeds.push(m.speed_kmh);
        }
    }
    super::check_speeds(&speeds)?;
    let start = super::start_values(plan.doc, &plan.set.choice(speeds[0]), plan.bounds)?;
    let predict = |p: &[f64]| -> Result<Vec<f64>, Error> {
        let overrides = super::overrides(plan.bounds, p);
        let runs = super::evaluate_runs(
            plan.doc,
            &plan.set,
            &overrides,
            plan.road,
            &speeds,
            &[plan.contact],
            plan.dt_s,
            plan.aw_method,
        )?;
        measurements
            .iter()
            .map(|m| {
                let run = runs.iter().find(|r| r.speed_kmh == m.speed_kmh).map(|r| &r.metrics);
                pick(run.map_or(&[][..], |r| r.as_slice()), &m.metric)
            })
            .collect()
    };
    let measured: Vec<f64> = measurements.iter().map(|m| m.value).collect();
    let sigma: Option<Vec<f64>> = measurements.iter().map(|m| m.sigma).collect();
    let predicted_start = predict(&start)?;
    let calibration = calibrate(plan.bounds, &start, &predict, &measured, sigma.as_deref())?;
    let predicted_fitted = predict(&calibration.params)?;
    Ok(MeasuredFit {
        start,
        calibration,
        predicted_start,
        predicted_fitted,
    })
}

/// The model output each measured channel is: the output of that name, or of that name with the
/// unit suffix of `ride --out` tables (`NAME_UNIT`, e.g. `body_acceleration_m_s2`). An unknown
/// column is refused naming `origin` (the record), `vehicle_name` and the outputs.
pub fn match_channels<'n>(
    vehicle: &Vehicle,
    channels: impl IntoIterator<Item = &'n str>,
    origin: &str,
    vehicle_name: &str,
) -> Result<Vec<usize>, Error> {
    channels
        .into_iter()
        .map(|c| {
            let matches = |o: &Output| {
                o.name == c || c == format!("{}_{}", o.name, crate::report::table::unit_token(o.unit(vehicle)))
            };
            vehicle.outputs.iter().position(matches).ok_or_else(|| {
                let known: Vec<&str> = vehicle.outputs.iter().map(|o| o.name.as_str()).collect();
                Error::data_in(
                    origin,
                    format!(
                        "column '{c}' is not an output of {vehicle_name}; outputs: {}",
                        known.join(", ")
                    ),
                )
            })
        })
        .collect()
}

/// The result of [`calibrate_to_signals`].
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct SignalsFit {
    /// Start values: the model's values (after the set of the speed) clamped into the bounds.
    pub start: Vec<f64>,
    /// The fit.
    pub calibration: Calibration,
    /// The alignment, s: measured time `t` is simulated time `t + lag_s`.
    pub lag_s: f64,
}

/// Fits the plan's parameters to time histories measured at `speed_kmh` ([`calibrate_signals`]):
/// each channel of `record` is matched to a model output ([`match_channels`]; `origin` and
/// `vehicle_name` name the record and the model in messages) and simulated from the start of
/// the road, aligned within `max_lag_s`. Refuses the plan's exact a_w method, which a fit of
/// time histories has no use for (it would be ignored).
pub fn calibrate_to_signals(
    plan: &CalibratePlan,
    record: &MeasuredRecord,
    speed_kmh: f64,
    max_lag_s: f64,
    origin: &str,
    vehicle_name: &str,
) -> Result<SignalsFit, Error> {
    super::check_speeds(&[speed_kmh])?;
    super::check_distinct(plan.bounds.iter().map(|b| b.name.as_str()))?;
    if plan.aw_method == AwMethod::Exact {
        return Err(Error::InvalidRequest(
            "the exact a_w method is for a fit to measured a_w values; a fit to measured signals compares \
             time histories, not a_w (use the default sections method)"
                .into(),
        ));
    }
    let choice = plan.set.choice(speed_kmh);
    let base = plan.doc.resolve(&choice)?;
    let outputs = match_channels(
        &base,
        record.channels.iter().map(|c| c.name.as_str()),
        origin,
        vehicle_name,
    )?;
    let start = super::start_values(plan.doc, &choice, plan.bounds)?;
    let simulate = |p: &[f64]| -> Result<(Vec<Vec<f64>>, f64), Error> {
        let overrides = super::overrides(plan.bounds, p);
        let v = plan.doc.resolve_with(&choice, &overrides)?;
        let profile = plan.road.profile_for(&v, speed_kmh)?;
        let request = Request::new(&v, &profile, speed_kmh)
            .contact(plan.contact)
            .dt_s(plan.dt_s);
        let ride = crate::ride::run(&request.record(Record::Series))?;
        let series = ride.series.map(|s| s.outputs).unwrap_or_default();
        Ok((outputs.iter().map(|&i| series[i].clone()).collect(), plan.dt_s))
    };
    let measured = Signals {
        fs_hz: record.fs_hz,
        channels: record.channels.iter().map(|c| c.values_m_s2.clone()).collect(),
    };
    let (calibration, lag_s) = calibrate_signals(plan.bounds, &start, &simulate, &measured, max_lag_s)?;
    Ok(SignalsFit {
        start,
        calibration,
        lag_s,
    })
}
