//! Acceptance limits on fixed-interval roughness: the pass/fail of a smoothness report.
//!
//! A limit names an index of [`Roughness`] and a value. The IRI-type indices (IRI of each wheel
//! path, MRI, HRI; m/km) pass at or below their limit; the Ride Number (0–5, higher is smoother)
//! passes at or above it. An `iri` limit on a two-path profile holds for each path: the segment
//! fails when either path's IRI exceeds it. Agencies write their limits per 0.1 mi (160.9 m)
//! segment, in in/mi (1 m/km = 63.36 in/mi), e.g. MRI ≤ 95 in/mi for full pay; the project
//! sets none.

use super::iri::{IN_PER_MI_PER_M_PER_KM, Roughness};
use crate::error::Error;

/// A roughness value in m/km: a number, or a number with `m/km` or `in/mi` after it
/// (`160in/mi`, `2.5 m/km`); `None` when it is not one.
pub fn m_per_km(text: &str) -> Option<f64> {
    let t = text.trim();
    let (number, per) = match t.strip_suffix("in/mi") {
        Some(n) => (n, IN_PER_MI_PER_M_PER_KM),
        None => (t.strip_suffix("m/km").unwrap_or(t), 1.0),
    };
    number.trim().parse::<f64>().ok().map(|x| x / per)
}

/// The index a limit is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Index {
    /// IRI of every wheel path, m/km.
    Iri,
    /// Mean Roughness Index, m/km.
    Mri,
    /// Half-car Roughness Index, m/km.
    Hri,
    /// Ride Number, 0–5.
    Rn,
}

impl Index {
    /// The name in limits and reports.
    pub fn name(self) -> &'static str {
        match self {
            Index::Iri => "iri",
            Index::Mri => "mri",
            Index::Hri => "hri",
            Index::Rn => "rn",
        }
    }
}

/// One acceptance limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limit {
    /// The index.
    pub index: Index,
    /// The limit: m/km for the IRI-type indices, the Ride Number for `rn`.
    pub value: f64,
}

impl Limit {
    /// Parses `INDEX=VALUE`: `iri`, `mri` or `hri` with a value in m/km or with the unit
    /// (`mri=95in/mi`, `mri=1.5m/km`), or `rn=VALUE` (0–5).
    pub fn parse(text: &str) -> Result<Limit, Error> {
        let bad = |why: &str| Error::InvalidRequest(format!("limit '{text}': {why}"));
        let (name, value) = text
            .split_once('=')
            .ok_or_else(|| bad("give INDEX=VALUE, e.g. mri=95in/mi or rn=3.5"))?;
        let index = match name.trim().to_ascii_lowercase().as_str() {
            "iri" => Index::Iri,
            "mri" => Index::Mri,
            "hri" => Index::Hri,
            "rn" => Index::Rn,
            _ => return Err(bad("the index is one of iri, mri, hri, rn")),
        };
        let value = match index {
            Index::Rn => value.trim().parse().ok(),
            _ => m_per_km(value),
        }
        .ok_or_else(|| bad("the value is a number (m/km, or with in/mi or m/km after it; rn: 0–5)"))?;
        let ok = match index {
            Index::Rn => (0.0..=5.0).contains(&value),
            _ => value.is_finite() && value >= 0.0,
        };
        if !ok {
            return Err(bad(if index == Index::Rn {
                "a Ride Number limit is between 0 and 5"
            } else {
                "the limit must be finite and ≥ 0"
            }));
        }
        Ok(Limit { index, value })
    }

    /// The segment's value of the index that decides (for `iri`, the rougher path).
    pub fn value_of(&self, r: &Roughness) -> f64 {
        match self.index {
            Index::Iri => r
                .iri_left_m_per_km
                .max(r.iri_right_m_per_km.unwrap_or(f64::NEG_INFINITY)),
            Index::Mri => r.mri_m_per_km,
            Index::Hri => r.hri_m_per_km,
            Index::Rn => r.rn,
        }
    }

    /// True when the segment meets the limit (module docs).
    pub fn passes(&self, r: &Roughness) -> bool {
        let v = self.value_of(r);
        match self.index {
            Index::Rn => v >= self.value,
            _ => v <= self.value,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn segment(left: f64, right: Option<f64>, rn: f64) -> Roughness {
        Roughness {
            start_m: 0.0,
            end_m: 160.9,
            iri_left_m_per_km: left,
            iri_right_m_per_km: right,
            mri_m_per_km: right.map_or(left, |r| (left + r) / 2.0),
            hri_m_per_km: 0.9 * left,
            rn,
        }
    }

    #[test]
    fn limits_parse_in_both_units_and_judge_each_index_its_way() {
        let mri = Limit::parse("mri=95in/mi").unwrap();
        assert_eq!(mri.index, Index::Mri);
        assert!((mri.value - 95.0 / 63.36).abs() < 1e-15);
        assert_eq!(Limit::parse(" MRI = 1.5 m/km ").unwrap().value, 1.5);
        assert_eq!(Limit::parse("hri=2").unwrap().value, 2.0);
        // IRI holds for each path: the rougher decides. At the limit passes.
        let iri = Limit::parse("iri=2.0").unwrap();
        assert!(iri.passes(&segment(1.0, Some(2.0), 3.0)));
        assert!(!iri.passes(&segment(1.0, Some(2.1), 3.0)));
        assert!(iri.passes(&segment(2.0, None, 3.0)));
        // MRI of 1.0 and 2.1 is 1.55.
        assert!(!Limit::parse("mri=1.5").unwrap().passes(&segment(1.0, Some(2.1), 3.0)));
        // The Ride Number passes at or above.
        let rn = Limit::parse("rn=3.5").unwrap();
        assert!(rn.passes(&segment(1.0, None, 3.5)) && !rn.passes(&segment(1.0, None, 3.49)));
        for (text, part) in [
            ("mri", "give INDEX=VALUE"),
            ("pi=3", "one of iri, mri, hri, rn"),
            ("mri=fast", "the value is a number"),
            ("mri=-1", "finite and ≥ 0"),
            ("rn=6", "between 0 and 5"),
            ("rn=3in/mi", "the value is a number"),
        ] {
            let e = Limit::parse(text).unwrap_err().to_string();
            assert!(
                e.contains(&format!("limit '{text}'")) && e.contains(part),
                "{text}: {e}"
            );
        }
    }
}
