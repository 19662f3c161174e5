//! ISO 2631-1:1997 frequency weightings (Annex A; Wb from ISO 2631-4 / BS 6841) as analog
//! cascades `H = H_h·H_l·H_t·H_s` with `s = j2πf`, and their digital realisation as cascaded
//! second-order sections by the bilinear transform with each section pre-warped at its own
//! characteristic frequency.
//!
//! - band limiting `H_h = 1/(1 + √2·ω₁/s + (ω₁/s)²)`, `H_l = 1/(1 + √2·s/ω₂ + (s/ω₂)²)`;
//! - acceleration–velocity transition `H_t = K·(1 + s/ω₃)/(1 + s/(Q₄ω₄) + (s/ω₄)²)`;
//! - upward step `H_s = (1 + s/(Q₅ω₅) + (s/ω₅)²)/(1 + s/(Q₆ω₆) + (s/ω₆)²)·(ω₅/ω₆)²`;
//! - a corner at ∞ removes its factor.

use crate::comfort::WeightingName;
use num_complex::Complex64;
use std::f64::consts::{PI, SQRT_2};

/// Parameters of one weighting (ISO 2631-1:1997 Table A.2; Wb: ISO 2631-4:2001, BS 6841:1987).
/// Frequencies in Hz; `f64::INFINITY` marks an absent corner.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct WeightingParams {
    /// High-pass corner f₁.
    pub f1: f64,
    /// Low-pass corner f₂.
    pub f2: f64,
    /// Transition numerator corner f₃.
    pub f3: f64,
    /// Transition denominator corner f₄.
    pub f4: f64,
    /// Quality factor Q₄.
    pub q4: f64,
    /// Upward-step numerator corner f₅.
    pub f5: f64,
    /// Q₅.
    pub q5: f64,
    /// Upward-step denominator corner f₆.
    pub f6: f64,
    /// Q₆.
    pub q6: f64,
    /// Gain K.
    pub k: f64,
}

const INF: f64 = f64::INFINITY;

impl WeightingName {
    /// All weightings.
    pub const ALL: [WeightingName; 7] = [
        WeightingName::Wk,
        WeightingName::Wd,
        WeightingName::Wf,
        WeightingName::Wc,
        WeightingName::We,
        WeightingName::Wj,
        WeightingName::Wb,
    ];

    /// Parses `wk`, `Wk`, …
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|w| w.as_str().eq_ignore_ascii_case(s))
    }

    /// The weighting's parameters.
    pub fn params(self) -> WeightingParams {
        let p = |f1, f2, f3, f4, q4, f5, q5, f6, q6, k| WeightingParams {
            f1,
            f2,
            f3,
            f4,
            q4,
            f5,
            q5,
            f6,
            q6,
            k,
        };
        match self {
            WeightingName::Wk => p(0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91, 1.0),
            WeightingName::Wd => p(0.4, 100.0, 2.0, 2.0, 0.63, INF, 1.0, INF, 1.0, 1.0),
            WeightingName::Wf => p(0.08, 0.63, INF, 0.25, 0.86, 0.0625, 0.80, 0.10, 0.80, 1.0),
            WeightingName::Wc => p(0.4, 100.0, 8.0, 8.0, 0.63, INF, 1.0, INF, 1.0, 1.0),
            WeightingName::We => p(0.4, 100.0, 1.0, 1.0, 0.63, INF, 1.0, INF, 1.0, 1.0),
            WeightingName::Wj => p(0.4, 100.0, INF, INF, 1.0, 3.75, 0.91, 5.32, 0.91, 1.0),
            WeightingName::Wb => p(0.4, 100.0, 16.0, 16.0, 0.55, 2.5, 0.90, 4.0, 0.95, 1.024),
        }
    }

    /// Frequency range the weighting is evaluated over, Hz: 0.1–0.5 for Wf (motion sickness),
    /// 0.5–80 for the others (ISO 2631-1 §1).
    pub fn range_hz(self) -> (f64, f64) {
        match self {
            WeightingName::Wf => (0.1, 0.5),
            _ => (0.5, 80.0),
        }
    }

    /// The analog sections as biquads in `s`.
    pub(crate) fn analog_sections(self) -> Vec<AnalogBiquad> {
        let p = self.params();
        let w = |f: f64| 2.0 * PI * f;
        let mut out = Vec::with_capacity(4);
        if p.f1.is_finite() {
            let w1 = w(p.f1);
            out.push(AnalogBiquad {
                num: [1.0, 0.0, 0.0],
                den: [1.0, SQRT_2 * w1, w1 * w1],
                warp_rad_s: w1,
            });
        }
        if p.f2.is_finite() {
            let w2 = w(p.f2);
            out.push(AnalogBiquad {
                num: [0.0, 0.0, w2 * w2],
                den: [1.0, SQRT_2 * w2, w2 * w2],
                warp_rad_s: w2,
            });
        }
        if p.f4.is_finite() {
            let w4 = w(p.f4);
            let g = p.k * w4 * w4;
            let n1 = if p.f3.is_finite() { g / w(p.f3) } else { 0.0 };
            out.push(AnalogBiquad {
                num: [0.0, n1, g],
                den: [1.0, w4 / p.q4, w4 * w4],
                warp_rad_s: w4,
            });
        } else {
            out.push(AnalogBiquad {
                num: [0.0, 0.0, p.k],
                den: [0.0, 0.0, 1.0],
                warp_rad_s: 0.0,
            });
        }
        if p.f5.is_finite() && p.f6.is_finite() {
            let (w5, w6) = (w(p.f5), w(p.f6));
            out.push(AnalogBiquad {
                num: [1.0, w5 / p.q5, w5 * w5],
                den: [1.0, w6 / p.q6, w6 * w6],
                warp_rad_s: (w5 * w6).sqrt(),
            });
        }
        out
    }

    /// Exact (analog) complex response at `f_hz`.
    pub fn response(self, f_hz: f64) -> Complex64 {
        let s = Complex64::new(0.0, 2.0 * PI * f_hz);
        self.analog_sections().iter().map(|b| b.eval(s)).product()
    }

    /// Exact magnitude `|W(f)|` at `f_hz`.
    pub fn magnitude(self, f_hz: f64) -> f64 {
        self.response(f_hz).norm()
    }
}

/// `H(s) = (n₂s² + n₁s + n₀)/(d₂s² + d₁s + d₀)`, coefficients `[x₂, x₁, x₀]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct AnalogBiquad {
    /// Numerator `[n₂, n₁, n₀]`.
    pub num: [f64; 3],
    /// Denominator `[d₂, d₁, d₀]`.
    pub den: [f64; 3],
    /// Pre-warping frequency for the bilinear transform, rad/s (0: none).
    pub warp_rad_s: f64,
}

impl AnalogBiquad {
    /// Evaluates at complex `s`.
    pub(crate) fn eval(&self, s: Complex64) -> Complex64 {
        let p = |c: &[f64; 3]| (s * c[0] + c[1]) * s + c[2];
        p(&self.num) / p(&self.den)
    }

    /// Bilinear transform `s = c(1 − z⁻¹)/(1 + z⁻¹)` with `c = ω_p / tan(ω_p/(2f_s))`, so the
    /// digital response equals the analog one exactly at ω_p. Without a usable pre-warping
    /// frequency (none, or at or above 0.45·f_s) the plain bilinear `c = 2f_s` is used.
    pub(crate) fn bilinear(&self, fs_hz: f64) -> Biquad {
        let wp = self.warp_rad_s;
        let c = if wp > 0.0 && wp / (2.0 * PI) < 0.45 * fs_hz {
            wp / (wp / (2.0 * fs_hz)).tan()
        } else {
            2.0 * fs_hz
        };
        let z = |x: &[f64; 3]| {
            let (a, b, d) = (x[0] * c * c, x[1] * c, x[2]);
            [a + b + d, 2.0 * (d - a), a - b + d]
        };
        let b = z(&self.num);
        let a = z(&self.den);
        Biquad {
            b: [b[0] / a[0], b[1] / a[0], b[2] / a[0]],
            a: [a[1] / a[0], a[2] / a[0]],
        }
    }
}

/// A digital second-order section `(b₀ + b₁z⁻¹ + b₂z⁻²)/(1 + a₁z⁻¹ + a₂z⁻²)` (scipy's `sos` row
/// `[b0, b1, b2, 1, a1, a2]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Biquad {
    /// `[b₀, b₁, b₂]`.
    pub b: [f64; 3],
    /// `[a₁, a₂]`.
    pub a: [f64; 2],
}

impl Biquad {
    /// Response at `f_hz` for sampling rate `fs_hz`.
    pub fn response(&self, f_hz: f64, fs_hz: f64) -> Complex64 {
        let zi = Complex64::from_polar(1.0, -2.0 * PI * f_hz / fs_hz);
        (self.b[0] + zi * (self.b[1] + zi * self.b[2])) / (1.0 + zi * (self.a[0] + zi * self.a[1]))
    }
}

/// A weighting realised as cascaded second-order sections at one sampling rate.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct DigitalWeighting {
    /// Which weighting.
    pub weighting: WeightingName,
    /// Sampling rate, Hz.
    pub fs_hz: f64,
    /// The sections, applied in order.
    pub sections: Vec<Biquad>,
}

impl DigitalWeighting {
    /// Designs the cascade for sampling rate `fs_hz`.
    pub fn design(weighting: WeightingName, fs_hz: f64) -> Self {
        let sections = weighting.analog_sections().iter().map(|s| s.bilinear(fs_hz)).collect();
        DigitalWeighting {
            weighting,
            fs_hz,
            sections,
        }
    }

    /// Response of the cascade at `f_hz`.
    pub fn response(&self, f_hz: f64) -> Complex64 {
        self.sections.iter().map(|s| s.response(f_hz, self.fs_hz)).product()
    }

    /// Filters `x` (direct form II transposed, zero initial state).
    pub fn filter(&self, x: &[f64]) -> Vec<f64> {
        let mut filter = self.filter_state();
        x.iter().map(|&xi| filter.step(xi)).collect()
    }

    /// The cascade at rest, to filter a signal sample by sample ([`Self::filter`] over a slice).
    pub(crate) fn filter_state(&self) -> SectionsFilter {
        SectionsFilter {
            sections: self.sections.clone(),
            state: vec![[[0.0]; 2]; self.sections.len()],
        }
    }

    /// Largest deviation of the digital from the analog magnitude over the one-third-octave band
    /// centres (exact, `10^(n/10)` Hz) of the weighting's range that lie below the Nyquist
    /// frequency: `(deviation in dB, band centre in Hz)`.
    pub fn realisation_error_db(&self) -> (f64, f64) {
        let (lo, hi) = self.weighting.range_hz();
        super::bands::centres_hz(lo, hi)
            .into_iter()
            .filter(|f| *f < self.fs_hz / 2.0)
            .map(|f| {
                let d = self.response(f).norm() / self.weighting.magnitude(f);
                (20.0 * d.log10(), f)
            })
            .fold((0.0, f64::NAN), |acc, x| if x.0.abs() > acc.0.abs() { x } else { acc })
    }
}

/// Cascaded second-order sections with their state (direct form II transposed), for `L`
/// signals filtered together: lane `l` of the state is signal `l`'s, and each lane takes the
/// operations one signal's cascade takes, in the same order (the lanes' results are the
/// one-lane filter's bit for bit, in the vector lanes of the compiler's choice).
#[derive(Debug, Clone)]
pub(crate) struct SectionsFilter<const L: usize = 1> {
    sections: Vec<Biquad>,
    /// Per section `[z₀, z₁]`, each over the lanes.
    state: Vec<[[f64; L]; 2]>,
}

impl SectionsFilter {
    /// Filters one sample.
    #[inline]
    pub(crate) fn step(&mut self, x: f64) -> f64 {
        self.step_lanes([x])[0]
    }

    /// Whether `other` has the same sections (bit for bit): the same weighting at the same rate.
    pub(crate) fn same_sections(&self, other: &SectionsFilter) -> bool {
        let bits = |s: &Biquad| (s.b.map(f64::to_bits), s.a.map(f64::to_bits));
        self.sections.len() == other.sections.len()
            && self
                .sections
                .iter()
                .zip(&other.sections)
                .all(|(a, b)| bits(a) == bits(b))
    }

    /// Two filters of the same sections (`same_sections`) as the lanes of one, each lane in
    /// its filter's state.
    pub(crate) fn pair(a: &SectionsFilter, b: &SectionsFilter) -> SectionsFilter<2> {
        SectionsFilter {
            sections: a.sections.clone(),
            state: a
                .state
                .iter()
                .zip(&b.state)
                .map(|(za, zb)| [[za[0][0], zb[0][0]], [za[1][0], zb[1][0]]])
                .collect(),
        }
    }
}

impl<const L: usize> SectionsFilter<L> {
    /// Filters one sample of each lane.
    #[inline(always)]
    pub(crate) fn step_lanes(&mut self, x: [f64; L]) -> [f64; L] {
        let mut v = x;
        for (s, [z0, z1]) in self.sections.iter().zip(self.state.iter_mut()) {
            for l in 0..L {
                let y = s.b[0] * v[l] + z0[l];
                z0[l] = s.b[1] * v[l] - s.a[0] * y + z1[l];
                z1[l] = s.b[2] * v[l] - s.a[1] * y;
                v[l] = y;
            }
        }
        v
    }

    /// Lane `l` as a one-lane filter in its state.
    pub(crate) fn lane(&self, l: usize) -> SectionsFilter {
        SectionsFilter {
            sections: self.sections.clone(),
            state: self.state.iter().map(|[z0, z1]| [[z0[l]], [z1[l]]]).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_in_any_case() {
        assert_eq!(WeightingName::parse("wk"), Some(WeightingName::Wk));
        assert_eq!(WeightingName::parse("WD"), Some(WeightingName::Wd));
        assert_eq!(WeightingName::parse("Wb"), Some(WeightingName::Wb));
        assert_eq!(WeightingName::parse("wz"), None);
        assert_eq!(WeightingName::parse(""), None);
    }

    #[test]
    fn band_limits_are_second_order_butterworth() {
        // H_h(jω) with r = ω₁/ω has denominator 1 − r² − j√2·r, so |H_h|² = 1/((1 − r²)² + 2r²)
        // = 1/(1 + r⁴): −3 dB at the corner, −40 dB a decade below. Likewise |H_l|² = 1/(1 + (ω/ω₂)⁴).
        let s = WeightingName::Wd.analog_sections();
        let at = |b: &AnalogBiquad, f: f64| b.eval(Complex64::new(0.0, 2.0 * PI * f)).norm();
        let (f1, f2): (f64, f64) = (0.4, 100.0); // ISO 2631-1 Table A.2, Wd
        for f in [0.04f64, 0.2, 0.4, 0.8, 4.0, 40.0, 100.0, 1000.0] {
            let high = 1.0 / (1.0 + (f1 / f).powi(4)).sqrt();
            let low = 1.0 / (1.0 + (f / f2).powi(4)).sqrt();
            assert!((at(&s[0], f) - high).abs() < 1e-12, "H_h at {f} Hz");
            assert!((at(&s[1], f) - low).abs() < 1e-12, "H_l at {f} Hz");
        }
        assert!((at(&s[0], f1) - SQRT_2.recip()).abs() < 1e-12);
    }

    #[test]
    fn a_pre_warped_bilinear_section_is_exact_at_its_warping_frequency() {
        // s = c(1 − z⁻¹)/(1 + z⁻¹) with c = ω_p/tan(ω_p/2f_s) maps z = e^{jω_p/f_s} to s = jω_p.
        let fs = 400.0;
        for w in WeightingName::ALL {
            for sec in w.analog_sections().iter().filter(|s| s.warp_rad_s > 0.0) {
                let f = sec.warp_rad_s / (2.0 * PI);
                if f >= 0.45 * fs {
                    continue;
                }
                let analog = sec.eval(Complex64::new(0.0, sec.warp_rad_s));
                let digital = sec.bilinear(fs).response(f, fs);
                assert!((digital - analog).norm() < 1e-9 * analog.norm(), "{w:?} at {f} Hz");
            }
        }
    }
}
