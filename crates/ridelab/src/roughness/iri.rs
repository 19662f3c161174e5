//! International Roughness Index after ASTM E1926 and M. W. Sayers, "On the calculation of
//! International Roughness Index from longitudinal road profile", TRR 1501 (1995): the Golden Car
//! quarter-car filter driven at 80 km/h by the profile slope, exactly discretised per sample
//! (`ST = e^{AΔt}`, `PR = A⁻¹(ST − I)B`), with the 250 mm moving average of the slope when the
//! spacing is shorter, the 11 m initialisation, and the rectified slope averaged per segment with
//! the filter state carried across segment boundaries. The Ride Number uses the same structure
//! with other constants and an r.m.s. (ASTM E1489; constants as in docs/methods.md §5, not
//! checked against the standard's text here).

use crate::error::Error;
use crate::road::Profile;
use nalgebra::{Matrix4, Vector4};

/// A quarter-car filter per unit sprung mass: `k1 = kt/ms`, `k2 = ks/ms`, `c = cs/ms`, `mu = mu/ms`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuarterCarFilter {
    /// Tyre stiffness per sprung mass, s⁻².
    pub k1: f64,
    /// Suspension stiffness per sprung mass, s⁻².
    pub k2: f64,
    /// Suspension damping per sprung mass, s⁻¹.
    pub c: f64,
    /// Unsprung per sprung mass.
    pub mu: f64,
    /// Simulated speed, m/s.
    pub speed_mps: f64,
}

impl QuarterCarFilter {
    /// The IRI Golden Car at 80 km/h (ASTM E1926).
    pub const GOLDEN_CAR: QuarterCarFilter = QuarterCarFilter {
        k1: 653.0,
        k2: 63.3,
        c: 6.0,
        mu: 0.15,
        speed_mps: 80.0 / 3.6,
    };
    /// The Ride Number filter (ASTM E1489; constants as in docs/methods.md §5, not checked against the standard's text).
    pub const RIDE_NUMBER: QuarterCarFilter = QuarterCarFilter {
        k1: 5120.0,
        k2: 390.0,
        c: 17.0,
        mu: 0.036,
        speed_mps: 80.0 / 3.6,
    };

    /// `A` and `B` of `ẋ = Ax + B·slope`, state `[zs, żs, zu, żu]` (Sayers' order).
    pub fn continuous(&self) -> (Matrix4<f64>, Vector4<f64>) {
        let (k1, k2, c, mu) = (self.k1, self.k2, self.c, self.mu);
        #[rustfmt::skip]
        let a = Matrix4::new(
            0.0, 1.0, 0.0, 0.0,
            -k2, -c, k2, c,
            0.0, 0.0, 0.0, 1.0,
            k2 / mu, c / mu, -(k1 + k2) / mu, -c / mu,
        );
        (a, Vector4::new(0.0, 0.0, 0.0, k1 / mu))
    }

    /// `ST` and `PR` for a sample spacing `dx_m`. Fails when `A` is singular (a filter with a
    /// zero mass, stiffness or damping), which has no `PR = A⁻¹(ST − I)B`.
    pub fn discrete(&self, dx_m: f64) -> Result<(Matrix4<f64>, Vector4<f64>), Error> {
        let (a, b) = self.continuous();
        let st = (a * (dx_m / self.speed_mps)).exp();
        let pr = a.lu().solve(&((st - Matrix4::identity()) * b)).ok_or_else(|| {
            Error::Numerical(format!(
                "the quarter-car filter's state matrix is singular (parameters {self:?}): no discrete form"
            ))
        })?;
        Ok((st, pr))
    }
}

/// The discrete quarter-car filter stepped in pairs of samples, shared by the whole-track
/// ([`SuspensionSlopes`]) and the streamed filters (`roughness/stream.rs`), so they agree bit
/// for bit. One step `x ← ST·x + PR·s` is a chain of dependent multiplies and adds from one
/// sample's state to the next, and the filter runs at that chain's latency, not at the
/// processor's throughput. Two steps at once,
/// `x_{k+2} = ST²·x_k + (ST·PR)·s_k + PR·s_{k+1}` next to `x_{k+1} = ST·x_k + PR·s_k`, put one
/// chain on every second sample; the intermediate state hangs off it. The pairs start at the
/// first slope, and an odd last slope takes one step. The results differ from single steps by
/// rounding only.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FilterStep {
    st: [[f64; 4]; 4],
    st2: [[f64; 4]; 4],
    pr: [f64; 4],
    st_pr: [f64; 4],
}

impl FilterStep {
    pub(crate) fn new(st: &Matrix4<f64>, pr: &Vector4<f64>) -> Self {
        let rows = |m: &Matrix4<f64>| std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]));
        let vec = |v: &Vector4<f64>| std::array::from_fn(|i| v[i]);
        FilterStep {
            st: rows(st),
            st2: rows(&(st * st)),
            pr: vec(pr),
            st_pr: vec(&(st * pr)),
        }
    }

    /// `x ← ST·x + PR·s` for the slope `s` (m/m).
    #[inline(always)]
    pub(crate) fn advance(&self, x: &mut [f64; 4], s: f64) {
        *x = Self::apply(&self.st, x, &self.pr, s, &[0.0; 4], 0.0);
    }

    /// Two steps, for slopes `s0` then `s1`: `x` becomes `x_{k+2}`; returns `x_{k+1}`.
    #[inline(always)]
    pub(crate) fn advance_two(&self, x: &mut [f64; 4], s0: f64, s1: f64) -> [f64; 4] {
        let first = Self::apply(&self.st, x, &self.pr, s0, &[0.0; 4], 0.0);
        *x = Self::apply(&self.st2, x, &self.st_pr, s0, &self.pr, s1);
        first
    }

    /// `M·x + p·s + q·t`, each row `((M₀x₀ + M₁x₁) + (M₂x₂ + M₃x₃)) + (pᵢs + qᵢt)`.
    #[inline(always)]
    fn apply(m: &[[f64; 4]; 4], x: &[f64; 4], p: &[f64; 4], s: f64, q: &[f64; 4], t: f64) -> [f64; 4] {
        std::array::from_fn(|i| {
            let r = &m[i];
            ((r[0] * x[0] + r[1] * x[1]) + (r[2] * x[2] + r[3] * x[3])) + (p[i] * s + q[i] * t)
        })
    }
}

/// Largest IRI a road plausibly has, m/km: the IRI scale of Sayers, Gillespie & Paterson (World
/// Bank Technical Paper 46, 1986) ends at about 20–25 m/km for rough unpaved roads with erosion
/// gullies; twice that is allowed. Above it, the elevations are most likely in another unit than
/// the one read.
pub(crate) const MAX_PLAUSIBLE_IRI_M_PER_KM: f64 = 50.0;

/// A warning when an IRI is implausibly high for a road (above 50 m/km), naming
/// the unit the elevations are probably in.
pub fn plausibility_warning(iri_m_per_km: f64) -> Option<String> {
    (iri_m_per_km > MAX_PLAUSIBLE_IRI_M_PER_KM).then(|| {
        let likely = if iri_m_per_km > 1000.0 { "mm" } else { "in or mm" };
        format!(
            "IRI {iri_m_per_km:.1} m/km is more than any road has (rough unpaved roads reach about 20): are the \
             elevations in {likely}? Give --units"
        )
    })
}

/// One segment's index value.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct SegmentIndex {
    /// Segment start, m.
    pub start_m: f64,
    /// Segment end, m.
    pub end_m: f64,
    /// Mean rectified slope (IRI filter) or r.m.s. slope (RN filter), m/km.
    pub value_m_per_km: f64,
}

/// The suspension slope `(ż_s − ż_u)/V` (m/m) of a quarter-car filter run over a track, one
/// value per input slope, computed as it streams (no allocation): rectified (`RECTIFIED`, the
/// IRI's integrand) or signed (the IRI-filtered profile that profiler cross-correlation compares).
pub(crate) struct SuspensionSlopes<'a, const RECTIFIED: bool> {
    pairs: std::iter::Zip<std::slice::Iter<'a, f64>, std::slice::Iter<'a, f64>>,
    total: usize,
    base_m: f64,
    step: FilterStep,
    x: [f64; 4],
    /// The second value of the last pair of steps, not yet yielded.
    pending: Option<f64>,
}

/// The rectified suspension slope `|ż_s − ż_u|/V` (m/m).
pub(crate) type RectifiedSlopes<'a> = SuspensionSlopes<'a, true>;

impl<'a, const RECTIFIED: bool> SuspensionSlopes<'a, RECTIFIED> {
    /// Starts the filter on track `y` (spacing `dx_m`): slopes point-to-point for Δx ≥ 0.25 m,
    /// else over a base of `k = round(0.25/Δx)` samples (the 250 mm moving average of
    /// ASTM E1926); the 11 m initialisation
    /// `x1 = x3 = (y(11 m) − y(0))/11 m`, `x2 = x4 = 0`.
    pub fn new(filter: &QuarterCarFilter, y: &'a [f64], dx_m: f64) -> Result<Self, Error> {
        let (st, pr) = filter.discrete(dx_m)?;
        let k = if dx_m < 0.25 {
            ((0.25 / dx_m).round() as usize).max(1)
        } else {
            1
        };
        let i11 = ((11.0 / dx_m).round() as usize).min(y.len().saturating_sub(1));
        let s0 = if y.is_empty() {
            0.0
        } else {
            (y[i11] - y[0]) / (i11.max(1) as f64 * dx_m)
        };
        let k = k.min(y.len());
        Ok(SuspensionSlopes {
            pairs: y.iter().zip(y[k..].iter()),
            total: y.len() - k,
            base_m: k as f64 * dx_m,
            step: FilterStep::new(&st, &pr),
            x: [s0, 0.0, s0, 0.0],
            pending: None,
        })
    }

    /// Number of values the iterator yields.
    pub(crate) fn count_total(&self) -> usize {
        self.total
    }
}

impl<const RECTIFIED: bool> Iterator for SuspensionSlopes<'_, RECTIFIED> {
    type Item = f64;
    #[inline]
    fn next(&mut self) -> Option<f64> {
        if let Some(v) = self.pending.take() {
            return Some(v);
        }
        let (a, b) = self.pairs.next()?;
        let s0 = (b - a) / self.base_m;
        let out = |x: &[f64; 4]| {
            let v = x[2] - x[0];
            if RECTIFIED { v.abs() } else { v }
        };
        match self.pairs.next() {
            Some((a, b)) => {
                let s1 = (b - a) / self.base_m;
                let first = self.step.advance_two(&mut self.x, s0, s1);
                self.pending = Some(out(&self.x));
                Some(out(&first))
            }
            None => {
                self.step.advance(&mut self.x, s0);
                Some(out(&self.x))
            }
        }
    }
}

/// Runs a quarter-car filter over a track and returns the signed suspension slope
/// `(ż_s − ż_u)/V` (m/m) for every input slope: the IRI-filtered profile (with the Golden Car),
/// whose mean absolute value is the IRI.
pub fn suspension_slope(filter: &QuarterCarFilter, y: &[f64], dx_m: f64) -> Result<Vec<f64>, Error> {
    Ok(SuspensionSlopes::<false>::new(filter, y, dx_m)?.collect())
}

/// Runs a quarter-car filter over a track and returns the rectified suspension slope
/// `|ż_s − ż_u|/V` (m/m) for every input slope.
pub fn rectified_slope(filter: &QuarterCarFilter, y: &[f64], dx_m: f64) -> Result<Vec<f64>, Error> {
    Ok(RectifiedSlopes::new(filter, y, dx_m)?.collect())
}

/// IRI (m/km) of a track per segment of `segment_m` (the last may be shorter), the filter state
/// carried across segments. Segments start at the profile's first distance.
pub fn iri_segments(y: &[f64], start_m: f64, dx_m: f64, segment_m: f64) -> Result<Vec<SegmentIndex>, Error> {
    let [(segments, _)] = segment_values(&QuarterCarFilter::GOLDEN_CAR, [y], start_m, dx_m, segment_m, false)?;
    Ok(segments)
}

/// [`iri_segments`] of two tracks of one profile (the left and right wheel paths), their filters
/// advanced together: each track's values are those of its own pass bit for bit, the two
/// independent chains of multiplies and adds interleaved in one loop.
pub fn iri_segments_of_two(
    left: &[f64],
    right: &[f64],
    start_m: f64,
    dx_m: f64,
    segment_m: f64,
) -> Result<[Vec<SegmentIndex>; 2], Error> {
    if left.len() != right.len() {
        return Err(Error::InvalidRequest(format!(
            "the two tracks have {} and {} points: an IRI of two tracks needs them of one profile",
            left.len(),
            right.len()
        )));
    }
    let [(l, _), (r, _)] = segment_values(
        &QuarterCarFilter::GOLDEN_CAR,
        [left, right],
        start_m,
        dx_m,
        segment_m,
        false,
    )?;
    Ok([l, r])
}

/// Checks a segment length for a profile of `n` points every `dx_m` and returns the samples per
/// segment.
pub(crate) fn check_segment(n: usize, dx_m: f64, segment_m: f64) -> Result<usize, Error> {
    if !(segment_m.is_finite() && segment_m > 0.0) {
        return Err(Error::InvalidRequest(format!(
            "segment length {segment_m} m must be > 0"
        )));
    }
    let length = n.saturating_sub(1) as f64 * dx_m;
    if length < segment_m.min(11.0) || n < 3 {
        return Err(Error::data(format!(
            "profile of {length:.2} m is too short for an index (needs ≥ 11 m for the filter's initialisation)"
        )));
    }
    if segment_m < dx_m {
        return Err(Error::InvalidRequest(format!(
            "segment length {segment_m} m is shorter than the profile spacing {dx_m} m: a segment holds at least one interval"
        )));
    }
    Ok(((segment_m / dx_m).round() as usize).max(1))
}

/// The index per segment and over the whole track, from one pass of the filter: the whole
/// track's sum runs next to the segments' (as `roughness/stream.rs` keeps it), the same
/// additions in the same order as a second pass with one segment would make. `N` tracks of
/// one length are filtered together (their chains interleave; each track's sums are its own
/// pass's).
fn segment_values<const N: usize>(
    filter: &QuarterCarFilter,
    tracks: [&[f64]; N],
    start_m: f64,
    dx_m: f64,
    segment_m: f64,
    rms: bool,
) -> Result<[(Vec<SegmentIndex>, SegmentIndex); N], Error> {
    let n = tracks.first().map_or(0, |y| y.len());
    if let Some(y) = tracks.iter().find(|y| y.len() != n) {
        return Err(Error::InvalidRequest(format!(
            "tracks of {n} and {} points: the tracks of one profile must have one length",
            y.len()
        )));
    }
    let per = check_segment(n, dx_m, segment_m)?;
    let length = (n - 1) as f64 * dx_m;
    let mut rs: [RectifiedSlopes; N] = {
        let mut made = Vec::with_capacity(N);
        for y in tracks {
            made.push(RectifiedSlopes::new(filter, y, dx_m)?);
        }
        made.try_into().ok().expect("N filters")
    };
    let total = rs[0].count_total();
    let index = |from: usize, len: usize, sum: f64| -> Result<SegmentIndex, Error> {
        let mean = sum / len as f64;
        if !mean.is_finite() {
            return Err(Error::Numerical(format!(
                "the index of the segment from {:.3} m is not finite: the elevations overflow the filter",
                start_m + from as f64 * dx_m
            )));
        }
        Ok(SegmentIndex {
            start_m: start_m + from as f64 * dx_m,
            end_m: start_m + ((from + len) as f64 * dx_m).min(length),
            value_m_per_km: 1000.0 * if rms { mean.sqrt() } else { mean },
        })
    };
    let mut out: [Vec<SegmentIndex>; N] = std::array::from_fn(|_| Vec::with_capacity(total.div_ceil(per)));
    let mut all = [0.0; N];
    let mut done = 0;
    while done < total {
        let len = per.min(total - done);
        let mut acc = [0.0; N];
        for _ in 0..len {
            for t in 0..N {
                // Every filter yields `total` values: `len` more are there.
                let r = rs[t].next().unwrap_or(f64::NAN);
                let v = if rms { r * r } else { r };
                acc[t] += v;
                all[t] += v;
            }
        }
        for t in 0..N {
            out[t].push(index(done, len, acc[t])?);
        }
        done += len;
    }
    let mut result = Vec::with_capacity(N);
    for (segments, sum) in out.into_iter().zip(all) {
        result.push((segments, index(0, total, sum)?));
    }
    Ok(result.try_into().expect("N tracks"))
}

/// Roughness of one segment of a profile.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Roughness {
    /// Segment start, m.
    pub start_m: f64,
    /// Segment end, m.
    pub end_m: f64,
    /// IRI of the left (or only) track, m/km.
    pub iri_left_m_per_km: f64,
    /// IRI of the right track, m/km.
    pub iri_right_m_per_km: Option<f64>,
    /// Mean Roughness Index: mean of the left and right IRI, m/km.
    pub mri_m_per_km: f64,
    /// Half-car Roughness Index: IRI of the point-by-point mean profile, m/km.
    pub hri_m_per_km: f64,
    /// Ride Number, 0–5: `5·e^(−160·PI)` with `PI = √((PI_L² + PI_R²)/2)` in m/m.
    pub rn: f64,
}

/// One segment's roughness from its indices: IRI left and right, HRI (the centre track's IRI) and
/// the Ride Number's r.m.s. slopes.
pub(crate) fn combine(
    l: &SegmentIndex,
    r: Option<&SegmentIndex>,
    h: &SegmentIndex,
    pl: &SegmentIndex,
    pr: Option<&SegmentIndex>,
) -> Roughness {
    let pi_l = pl.value_m_per_km / 1000.0;
    let pi = match pr {
        Some(p) => ((pi_l.powi(2) + (p.value_m_per_km / 1000.0).powi(2)) / 2.0).sqrt(),
        None => pi_l,
    };
    Roughness {
        start_m: l.start_m,
        end_m: l.end_m,
        iri_left_m_per_km: l.value_m_per_km,
        iri_right_m_per_km: r.map(|r| r.value_m_per_km),
        mri_m_per_km: r.map_or(l.value_m_per_km, |r| 0.5 * (l.value_m_per_km + r.value_m_per_km)),
        hri_m_per_km: h.value_m_per_km,
        rn: 5.0 * (-160.0 * pi).exp(),
    }
}

/// Conversion: 1 m/km = 63.36 in/mi.
pub const IN_PER_MI_PER_M_PER_KM: f64 = 63.36;

/// IRI per track, MRI, HRI and RN per segment, and for the whole profile (last element).
///
/// ```
/// use ridelab::road::Profile;
/// use ridelab::roughness::iri::roughness;
/// use std::f64::consts::PI;
///
/// // A 4 mm sine of wavelength λ = 5.13 m sampled every Δx = 0.25 m over 3 km. Its IRI has a
/// // closed form, the mean of the rectified filtered slope: (2/π)·|G(λ)|·(2πa/λ)·sinc²(πΔx/λ)
/// // (one sinc for the slope over Δx, one for its hold over Δx), with |G(5.13 m)| = 1.16483 the
/// // gain of the published Golden Car at 80 km/h: 3.6047 m/km.
/// let (a, lambda, dx) = (0.004, 5.13, 0.25);
/// let y: Vec<f64> = (0..12_000).map(|i| a * (2.0 * PI * i as f64 * dx / lambda).sin()).collect();
/// let (segments, all) = roughness(&Profile::single(0.0, dx, y)?, 1000.0)?;
/// assert_eq!(segments.len(), 3);
/// assert!((all.iri_left_m_per_km / 3.6047 - 1.0).abs() < 1e-3);
/// // One track: MRI and HRI are its IRI.
/// assert_eq!(all.iri_right_m_per_km, None);
/// assert!((all.mri_m_per_km - all.iri_left_m_per_km).abs() < 1e-12);
/// # Ok::<(), ridelab::Error>(())
/// ```
pub fn roughness(profile: &Profile, segment_m: f64) -> Result<(Vec<Roughness>, Roughness), Error> {
    let dx = profile.spacing_m;
    let x0 = profile.start_m;
    // The two wheel paths' filters advanced together (`segment_values`).
    let run = |f: &QuarterCarFilter, rms: bool| -> Result<_, Error> {
        Ok(match &profile.right_m {
            Some(r) => {
                let [left, right] = segment_values(f, [&profile.left_m, r], x0, dx, segment_m, rms)?;
                (left, Some(right))
            }
            None => {
                let [left] = segment_values(f, [&profile.left_m], x0, dx, segment_m, rms)?;
                (left, None)
            }
        })
    };
    let ((left, left_all), right) = run(&QuarterCarFilter::GOLDEN_CAR, false)?;
    let [(half, half_all)] = segment_values(
        &QuarterCarFilter::GOLDEN_CAR,
        [&profile.centre_m()],
        x0,
        dx,
        segment_m,
        false,
    )?;
    let ((rn_l, rn_l_all), rn_r) = run(&QuarterCarFilter::RIDE_NUMBER, true)?;
    let segments = (0..left.len())
        .map(|j| {
            combine(
                &left[j],
                right.as_ref().map(|r| &r.0[j]),
                &half[j],
                &rn_l[j],
                rn_r.as_ref().map(|r| &r.0[j]),
            )
        })
        .collect();
    let overall = combine(
        &left_all,
        right.as_ref().map(|r| &r.1),
        &half_all,
        &rn_l_all,
        rn_r.as_ref().map(|r| &r.1),
    );
    Ok((segments, overall))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paired steps against one step at a time, `x ← ST·x + PR·s` by nalgebra, over a
    /// rough random profile of odd and even lengths: the same slopes to rounding.
    #[test]
    fn paired_steps_equal_single_steps_to_rounding() {
        let mut state = 7u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let mut z = 0.0;
        let y: Vec<f64> = (0..20_001)
            .map(|_| {
                z += 0.002 * next();
                z
            })
            .collect();
        for (len, dx) in [(20_001, 0.25), (20_000, 0.25), (4_001, 0.025), (4_000, 0.05)] {
            let y = &y[..len];
            let filter = QuarterCarFilter::GOLDEN_CAR;
            let paired = suspension_slope(&filter, y, dx).unwrap();
            let (st, pr) = filter.discrete(dx).unwrap();
            let k = if dx < 0.25 { (0.25 / dx).round() as usize } else { 1 };
            let i11 = ((11.0 / dx).round() as usize).min(len - 1);
            let s0 = (y[i11] - y[0]) / (i11 as f64 * dx);
            let mut x = Vector4::new(s0, 0.0, s0, 0.0);
            let single: Vec<f64> = y
                .iter()
                .zip(&y[k..])
                .map(|(a, b)| {
                    x = st * x + pr * ((b - a) / (k as f64 * dx));
                    x[2] - x[0]
                })
                .collect();
            assert_eq!(paired.len(), single.len());
            let rms = (single.iter().map(|v| v * v).sum::<f64>() / single.len() as f64).sqrt();
            let worst = paired
                .iter()
                .zip(&single)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(
                worst <= 1e-12 * rms,
                "{len} points at {dx} m: {worst:e} against r.m.s. {rms:e}"
            );
        }
    }

    /// Two tracks filtered together give each track's own pass bit for bit (per segment and
    /// over the whole track, odd and even lengths, a last short segment); tracks of different
    /// lengths are refused.
    #[test]
    fn two_tracks_together_are_each_tracks_own_pass() {
        let mut state = 11u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let (mut a, mut b) = (0.0, 0.0);
        let (left, right): (Vec<f64>, Vec<f64>) = (0..8_001)
            .map(|_| {
                a += 0.003 * next();
                b += 0.002 * next();
                (a, b)
            })
            .unzip();
        for (len, dx, seg) in [(8_001, 0.025, 20.0), (8_000, 0.025, 33.3), (6_001, 0.05, 100.0)] {
            let (l, r) = (&left[..len], &right[..len]);
            let [tl, tr] = iri_segments_of_two(l, r, 5.0, dx, seg).unwrap();
            assert_eq!(tl, iri_segments(l, 5.0, dx, seg).unwrap());
            assert_eq!(tr, iri_segments(r, 5.0, dx, seg).unwrap());
            for rms in [false, true] {
                let [pl, pr] = segment_values(&QuarterCarFilter::RIDE_NUMBER, [l, r], 5.0, dx, seg, rms).unwrap();
                let [ol] = segment_values(&QuarterCarFilter::RIDE_NUMBER, [l], 5.0, dx, seg, rms).unwrap();
                let [or] = segment_values(&QuarterCarFilter::RIDE_NUMBER, [r], 5.0, dx, seg, rms).unwrap();
                assert_eq!((pl, pr), (ol, or));
            }
        }
        assert!(iri_segments_of_two(&left, &right[1..], 0.0, 0.025, 20.0).is_err());
        let filter = QuarterCarFilter::RIDE_NUMBER;
        assert!(segment_values(&filter, [&left[..], &right[1..]], 0.0, 0.025, 20.0, true).is_err());
    }
}
