//! Summaries of a ride's outputs: statistics of every output, dynamic tyre and axle forces as
//! standard deviations about their means, and suspension working space.

use super::result::{AxleResult, OutputStats, TyreResult, WorkingSpace};
use crate::dynamics::Summary;
use crate::error::Error;
use crate::road::cams::TandemCam;
use crate::vehicle::model::{Output, Quantity};
use crate::vehicle::{Target, Vehicle};
use std::borrow::Cow;

/// The vehicle with a tyre-force output on every wheel: the model's own outputs first, in their
/// order, then one for each wheel whose tyre the model declares no force output on (named
/// `<wheel> tyre force`, not part of [`super::Ride::outputs`]), so every wheel gets tyre results.
pub(super) fn with_tyre_outputs(vehicle: &Vehicle) -> Cow<'_, Vehicle> {
    let declared = |tyre: usize| {
        vehicle
            .outputs
            .iter()
            .any(|o| o.quantity == Quantity::Force && o.target == Target::Element(tyre))
    };
    if vehicle.wheels.iter().all(|w| declared(w.tyre)) {
        return Cow::Borrowed(vehicle);
    }
    let mut all = vehicle.clone();
    for w in vehicle.wheels.iter().filter(|w| !declared(w.tyre)) {
        all.outputs.push(Output {
            name: format!("{} tyre force", w.name),
            quantity: Quantity::Force,
            target: Target::Element(w.tyre),
            weighting: None,
        });
    }
    Cow::Owned(all)
}

/// The tyre-force output of every wheel that has one: `(wheel index, output index)`.
pub(super) fn tyre_outputs(vehicle: &Vehicle) -> Vec<(usize, usize)> {
    vehicle
        .wheels
        .iter()
        .enumerate()
        .filter_map(|(wi, w)| {
            let i = vehicle
                .outputs
                .iter()
                .position(|o| o.quantity == Quantity::Force && o.target == Target::Element(w.tyre))?;
            Some((wi, i))
        })
        .collect()
}

/// The dynamic tyre force of a wheel: its static load `static_n`, the standard deviation of its
/// tyre-force output `i` about the output's mean (`√(rms² − mean²)`), and the smallest total
/// force. Outputs from `declared` on are the ones [`with_tyre_outputs`] added: no output name.
pub(super) fn tyre_result(
    vehicle: &Vehicle,
    summary: &Summary,
    declared: usize,
    (wheel, i): (usize, usize),
    static_n: f64,
    cam: Option<TandemCam>,
) -> TyreResult {
    let std_n = (summary.rms(i).powi(2) - summary.mean(i).powi(2)).max(0.0).sqrt();
    let min_total_force_n = static_n + summary.min[i];
    TyreResult {
        wheel: vehicle.wheels[wheel].name.clone(),
        output: (i < declared).then(|| vehicle.outputs[i].name.clone()),
        static_force_n: static_n,
        dynamic_force_std_n: std_n,
        dynamic_load_coefficient: std_n / static_n,
        min_total_force_n,
        lost_contact: min_total_force_n < 0.0,
        cam,
        contact: None,
    }
}

/// r.m.s. and peak of the first `declared` outputs of `vehicle` (the model's own) from a run's
/// statistics.
pub(super) fn output_stats(vehicle: &Vehicle, summary: &Summary, declared: usize) -> Vec<OutputStats> {
    vehicle.outputs[..declared]
        .iter()
        .enumerate()
        .map(|(i, o)| OutputStats {
            name: o.name.clone(),
            unit: o.unit(vehicle),
            weighting: o.weighting,
            rms: summary.rms(i),
            peak: summary.peak(i),
        })
        .collect()
}

/// No NaN or infinity leaves as a result: an output whose statistics are not finite means the
/// inputs overflowed the arithmetic (elevations or parameters far outside physical values).
pub(super) fn check_finite(vehicle: &Vehicle, summary: &Summary) -> Result<(), Error> {
    for (i, o) in vehicle.outputs.iter().enumerate() {
        let stats = [summary.rms(i), summary.min[i], summary.max[i], summary.mean(i)];
        if stats.iter().any(|x| !x.is_finite()) {
            return Err(Error::Numerical(format!(
                "output '{}' is not finite (r.m.s. {}, range {} to {}): the road or the model's values overflow the arithmetic; check their units and magnitudes",
                o.name,
                summary.rms(i),
                summary.min[i],
                summary.max[i]
            )));
        }
    }
    Ok(())
}

/// Wheels grouped into axles by longitudinal position: static loads and the σ of the summed
/// tyre-force series `tyre_series` (wheel index, series).
pub(super) fn axle_results(vehicle: &Vehicle, static_n: &[f64], tyre_series: &[(usize, &Vec<f64>)]) -> Vec<AxleResult> {
    let mut axles: Vec<(AxleResult, Vec<&Vec<f64>>)> = Vec::new();
    for &(wi, series) in tyre_series {
        let w = &vehicle.wheels[wi];
        match axles.iter_mut().find(|a| (a.0.x_m - w.x_m).abs() < 1e-9) {
            Some((a, members)) => {
                a.wheels.push(w.name.clone());
                a.static_force_n += static_n[wi];
                members.push(series);
            }
            None => axles.push((
                AxleResult {
                    x_m: w.x_m,
                    wheels: vec![w.name.clone()],
                    static_force_n: static_n[wi],
                    dynamic_force_std_n: f64::NAN,
                    dynamic_load_coefficient: f64::NAN,
                },
                vec![series],
            )),
        }
    }
    axles
        .into_iter()
        .map(|(mut a, members)| {
            let n = members.first().map_or(0, |s| s.len());
            if n > 0 {
                let total: Vec<f64> = (0..n).map(|k| members.iter().map(|s| s[k]).sum()).collect();
                let mean = total.iter().sum::<f64>() / n as f64;
                let rms = (total.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64).sqrt();
                a.dynamic_force_std_n = rms;
                a.dynamic_load_coefficient = rms / a.static_force_n;
            }
            a
        })
        .collect()
}

/// Largest compression and extension of every deflection output over a run.
pub(super) fn working_space(vehicle: &Vehicle, summary: &Summary) -> Vec<WorkingSpace> {
    vehicle
        .outputs
        .iter()
        .enumerate()
        .filter(|(_, o)| o.quantity == Quantity::Deflection)
        .map(|(i, o)| WorkingSpace {
            output: o.name.clone(),
            max_m: summary.max[i],
            min_m: summary.min[i],
            travel_m: summary.max[i] - summary.min[i],
        })
        .collect()
}
