//! The metrics of a ride by name, as studies select, tabulate and optimise them:
//! `SEAT.aw_m_s2`, `SEAT.vdv_m_s175`, `SEAT.mtvv_m_s2`, `WHEEL.dynamic_force_std_n`,
//! `WHEEL.dynamic_load_coefficient`,
//! `OUTPUT.rms`, `OUTPUT.peak` (names as in the model), and the undamped natural frequencies
//! `mode1_hz`, `mode2_hz`, … of the model. A run of the nonlinear model adds, with the field
//! names of [`crate::ride::ContactResult`], [`crate::ride::StopResult`] and
//! [`crate::ride::DamperResult`]: `WHEEL.lift_offs`, `WHEEL.airborne_s`,
//! `WHEEL.longest_flight_s` for a tyre with `lift_off`; `ELEMENT.SIDE_stop.engagements`,
//! `….engaged_s`, `….peak_force_n` for a stop (`SIDE` `compression` or `rebound`); and
//! `ELEMENT.peak_compression_force_n`, `ELEMENT.peak_rebound_force_n` for a bilinear or tabulated
//! damper.

use crate::error::Error;
use crate::ride::Ride;

/// The metric suffix of a wheel's dynamic tyre force (standard deviation about its mean, N), the
/// field name of [`crate::ride::TyreResult`].
pub(crate) const DYNAMIC_FORCE_STD_N: &str = "dynamic_force_std_n";
/// The metric suffix of a wheel's dynamic load coefficient.
pub(crate) const DYNAMIC_LOAD_COEFFICIENT: &str = "dynamic_load_coefficient";

/// Metric names of earlier versions, and the names that replaced them.
const RENAMED: [(&str, &str); 2] = [
    ("tyre_force_rms_n", DYNAMIC_FORCE_STD_N),
    ("dlc", DYNAMIC_LOAD_COEFFICIENT),
];

/// Every metric of a ride, in a fixed order.
pub fn ride_metrics(r: &Ride) -> Vec<(String, f64)> {
    let mut m = Vec::new();
    for s in &r.seats {
        m.push((format!("{}.aw_m_s2", s.name), s.comfort.aw_m_s2));
        m.push((format!("{}.vdv_m_s175", s.name), s.comfort.vdv_m_s175));
        m.push((format!("{}.mtvv_m_s2", s.name), s.comfort.mtvv_m_s2));
    }
    for t in &r.tyres {
        m.push((format!("{}.{DYNAMIC_FORCE_STD_N}", t.wheel), t.dynamic_force_std_n));
        m.push((
            format!("{}.{DYNAMIC_LOAD_COEFFICIENT}", t.wheel),
            t.dynamic_load_coefficient,
        ));
    }
    for o in &r.outputs {
        m.push((format!("{}.rms", o.name), o.rms));
        m.push((format!("{}.peak", o.name), o.peak));
    }
    for (t, c) in r.tyres.iter().filter_map(|t| t.contact.as_ref().map(|c| (t, c))) {
        m.push((format!("{}.lift_offs", t.wheel), c.lift_offs as f64));
        m.push((format!("{}.airborne_s", t.wheel), c.airborne_s));
        m.push((format!("{}.longest_flight_s", t.wheel), c.longest_flight_s));
    }
    for s in &r.stops {
        let stop = format!("{}.{}_stop", s.element, s.side);
        m.push((format!("{stop}.engagements"), s.engagements as f64));
        m.push((format!("{stop}.engaged_s"), s.engaged_s));
        m.push((format!("{stop}.peak_force_n"), s.peak_force_n));
    }
    for d in &r.dampers {
        m.push((
            format!("{}.peak_compression_force_n", d.element),
            d.peak_compression_force_n,
        ));
        m.push((format!("{}.peak_rebound_force_n", d.element), d.peak_rebound_force_n));
    }
    m
}

/// Undamped natural frequencies as metrics `mode1_hz`, … (lowest first).
pub fn modal_metrics(v: &crate::vehicle::Vehicle) -> Result<Vec<(String, f64)>, Error> {
    let asm = v.assemble()?;
    let ss = crate::dynamics::StateSpace::from_assembly(&asm)?;
    let modal = crate::dynamics::modal_analysis(&asm, &ss)?;
    Ok(modal
        .modes
        .iter()
        .enumerate()
        .map(|(i, m)| (format!("mode{}_hz", i + 1), m.undamped_hz))
        .collect())
}

/// Looks a metric up by name, with the known names in the error.
pub fn pick(metrics: &[(String, f64)], name: &str) -> Result<f64, Error> {
    metrics.iter().find(|m| m.0 == name).map(|m| m.1).ok_or_else(|| {
        let known: Vec<&str> = metrics.iter().map(|m| m.0.as_str()).collect();
        let renamed = RENAMED.iter().find_map(|(old, new)| {
            let stem = name.strip_suffix(old)?.strip_suffix('.')?;
            Some(format!(" ('{stem}.{old}' is now called '{stem}.{new}')"))
        });
        Error::InvalidRequest(format!(
            "metric '{name}' is not one of: {}{}",
            known.join(", "),
            renamed.unwrap_or_default()
        ))
    })
}
