//! The result tables of a ride, built once for every presentation: the command line prints them
//! as aligned text, the HTML report as `<table>`s. Each column has the quantity's name (the field
//! name of [`crate::ride::Ride`] and its JSON, units in the name) and a label for people; each
//! cell is text, numbers with the significant digits of [`num`] and `-` for a value that is not
//! available.

use crate::ride::Ride;

/// A column: the quantity's name and a label for people.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Column {
    /// Name, as in the JSON document (e.g. `dynamic_force_std_n`).
    pub name: String,
    /// Label, e.g. `σ_F, dynamic force std. dev. [N]`.
    pub label: String,
}

/// A table: its title, columns and rows of text cells.
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub struct Rows {
    /// What the table shows, e.g. `Tyres`.
    pub title: &'static str,
    /// Columns.
    pub columns: Vec<Column>,
    /// Rows, one cell per column.
    pub rows: Vec<Vec<String>>,
}

impl Rows {
    fn new(title: &'static str, columns: &[(&str, &str)]) -> Self {
        Rows {
            title,
            columns: columns
                .iter()
                .map(|(name, label)| Column {
                    name: name.to_string(),
                    label: label.to_string(),
                })
                .collect(),
            rows: Vec::new(),
        }
    }

    /// The column names.
    pub fn names(&self) -> Vec<&str> {
        self.columns.iter().map(|c| c.name.as_str()).collect()
    }

    /// The column labels.
    pub fn labels(&self) -> Vec<&str> {
        self.columns.iter().map(|c| c.label.as_str()).collect()
    }
}

/// Formats a number with `sig` significant digits, without exponent for ordinary magnitudes
/// (10⁻⁴ to 10⁹), `-` when it is not finite.
pub fn num(x: f64, sig: usize) -> String {
    if !x.is_finite() {
        return "-".to_string();
    }
    if x == 0.0 {
        return "0".to_string();
    }
    let mag = x.abs().log10().floor() as i32;
    if !(-4..=8).contains(&mag) {
        return format!("{:.*e}", sig.saturating_sub(1), x);
    }
    let decimals = (sig as i32 - 1 - mag).max(0) as usize;
    format!("{x:.decimals$}")
}

/// ISO 2631-1 values of every seat.
pub fn seats(r: &Ride) -> Rows {
    let mut t = Rows::new(
        "Seats",
        &[
            ("seat", "seat"),
            ("weighting", "weighting"),
            ("aw_m_s2", "a_w [m/s²]"),
            ("vdv_m_s175", "VDV [m/s^1.75]"),
            ("mtvv_m_s2", "MTVV [m/s²]"),
            ("peak_m_s2", "peak [m/s²]"),
            ("comfort_label", "ISO 2631-1 Annex C"),
        ],
    );
    t.rows = r
        .seats
        .iter()
        .map(|s| {
            let c = &s.comfort;
            vec![
                s.name.clone(),
                c.weighting.as_str().into(),
                num(c.aw_m_s2, 4),
                num(c.vdv_m_s175, 4),
                num(c.mtvv_m_s2, 4),
                num(c.peak_m_s2, 4),
                c.comfort_label.into(),
            ]
        })
        .collect();
    t
}

/// Dynamic tyre force of every wheel.
pub fn tyres(r: &Ride) -> Rows {
    let mut t = Rows::new(
        "Tyres",
        &[
            ("wheel", "wheel"),
            ("static_force_n", "static force [N]"),
            ("dynamic_force_std_n", "σ_F, dynamic force std. dev. [N]"),
            ("dynamic_load_coefficient", "dynamic load coefficient"),
            ("lost_contact", "contact"),
        ],
    );
    t.rows = r
        .tyres
        .iter()
        .map(|y| {
            vec![
                y.wheel.clone(),
                num(y.static_force_n, 5),
                num(y.dynamic_force_std_n, 4),
                num(y.dynamic_load_coefficient, 3),
                if y.lost_contact { "LOST" } else { "kept" }.into(),
            ]
        })
        .collect();
    t
}

/// How every tyre with `lift_off` kept to the road (nonlinear rides), times in ms.
pub fn contacts(r: &Ride) -> Rows {
    let mut t = Rows::new(
        "Tyre contact (lift-off)",
        &[
            ("wheel", "wheel"),
            ("lift_offs", "lift-offs"),
            ("airborne_ms", "airborne [ms]"),
            ("longest_flight_ms", "longest flight [ms]"),
        ],
    );
    t.rows = r
        .tyres
        .iter()
        .filter_map(|y| {
            let c = y.contact.as_ref()?;
            Some(vec![
                y.wheel.clone(),
                c.lift_offs.to_string(),
                num(c.airborne_s * 1e3, 4),
                num(c.longest_flight_s * 1e3, 4),
            ])
        })
        .collect();
    t
}

/// Every bump and rebound stop (nonlinear rides): engagements, time engaged (ms), peak force.
pub fn stops(r: &Ride) -> Rows {
    let mut t = Rows::new(
        "Stops",
        &[
            ("element", "element"),
            ("side", "side"),
            ("clearance_mm", "clearance [mm]"),
            ("engagements", "engagements"),
            ("engaged_ms", "engaged [ms]"),
            ("peak_force_n", "peak force [N]"),
        ],
    );
    t.rows = r
        .stops
        .iter()
        .map(|s| {
            vec![
                s.element.clone(),
                s.side.into(),
                num(s.clearance_m * 1e3, 4),
                s.engagements.to_string(),
                num(s.engaged_s * 1e3, 4),
                num(s.peak_force_n, 4),
            ]
        })
        .collect();
    t
}

/// Every bilinear or tabulated damper (nonlinear rides): peak force in compression and rebound.
pub fn dampers(r: &Ride) -> Rows {
    let mut t = Rows::new(
        "Dampers",
        &[
            ("element", "element"),
            ("peak_compression_force_n", "peak compression force [N]"),
            ("peak_rebound_force_n", "peak rebound force [N]"),
        ],
    );
    t.rows = r
        .dampers
        .iter()
        .map(|d| {
            vec![
                d.element.clone(),
                num(d.peak_compression_force_n, 4),
                num(d.peak_rebound_force_n, 4),
            ]
        })
        .collect();
    t
}

/// Dynamic force of every axle (wheels at one longitudinal position).
pub fn axles(r: &Ride) -> Rows {
    let mut t = Rows::new(
        "Axles",
        &[
            ("wheels", "axle"),
            ("static_force_n", "static force [N]"),
            ("dynamic_force_std_n", "σ_F, dynamic force std. dev. [N]"),
            ("dynamic_load_coefficient", "dynamic load coefficient"),
        ],
    );
    t.rows = r
        .axles
        .iter()
        .map(|a| {
            vec![
                a.wheels.join("+"),
                num(a.static_force_n, 5),
                num(a.dynamic_force_std_n, 4),
                num(a.dynamic_load_coefficient, 3),
            ]
        })
        .collect();
    t
}

/// Suspension working space of every deflection output, in mm.
pub fn working_space(r: &Ride) -> Rows {
    let mut t = Rows::new(
        "Suspension working space",
        &[
            ("output", "deflection"),
            ("max_mm", "max [mm]"),
            ("min_mm", "min [mm]"),
            ("travel_mm", "travel [mm]"),
        ],
    );
    t.rows = r
        .working_space
        .iter()
        .map(|w| {
            vec![
                w.output.clone(),
                num(w.max_m * 1000.0, 4),
                num(w.min_m * 1000.0, 4),
                num(w.travel_m * 1000.0, 4),
            ]
        })
        .collect();
    t
}

/// Every output's r.m.s. and peak.
pub fn outputs(r: &Ride) -> Rows {
    let mut t = Rows::new(
        "Every output",
        &[
            ("name", "output"),
            ("unit", "unit"),
            ("rms", "r.m.s."),
            ("peak", "peak"),
        ],
    );
    t.rows = r
        .outputs
        .iter()
        .map(|o| vec![o.name.clone(), o.unit.into(), num(o.rms, 5), num(o.peak, 5)])
        .collect();
    t
}

/// The ride per road segment next to the road's roughness: one column per seat
/// (`SEAT.aw_m_s2`) and per tyre (`WHEEL.dynamic_force_std_n`).
pub fn segments(r: &Ride) -> Rows {
    let mut t = Rows::new(
        "Segments",
        &[
            ("start_m", "start [m]"),
            ("end_m", "end [m]"),
            ("mri_m_per_km", "road MRI [m/km]"),
        ],
    );
    for s in &r.seats {
        t.columns.push(Column {
            name: format!("{}.aw_m_s2", s.name),
            label: format!("{} a_w [m/s²]", s.name),
        });
    }
    for y in &r.tyres {
        t.columns.push(Column {
            name: format!("{}.dynamic_force_std_n", y.wheel),
            label: format!("{} σ_F [N]", y.wheel),
        });
    }
    t.rows = r
        .segments
        .iter()
        .map(|s| {
            let mut row = vec![
                num(s.start_m, 6),
                num(s.end_m, 6),
                s.mri_m_per_km.map_or("-".into(), |v| num(v, 4)),
            ];
            row.extend(s.seats.iter().map(|v| num(v.aw_m_s2, 4)));
            row.extend(s.tyres.iter().map(|v| num(v.dynamic_force_std_n, 4)));
            row
        })
        .collect();
    t
}

#[cfg(test)]
mod tests {
    use super::num;

    #[test]
    fn significant_digits() {
        assert_eq!(num(1234.5678, 4), "1235");
        assert_eq!(num(0.012345, 3), "0.0123");
        assert_eq!(num(-2.5, 2), "-2.5");
        assert_eq!(num(0.0, 4), "0");
        assert_eq!(num(1.5e-7, 3), "1.50e-7");
        assert_eq!(num(f64::NAN, 3), "-");
    }
}
