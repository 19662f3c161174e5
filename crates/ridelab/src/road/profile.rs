//! Road profiles: one or two wheel paths of elevations (m) on a uniform grid of spacing Δx (m)
//! starting at a distance x₀ (m). Distances increase in the direction of travel.

use crate::error::Error;
use serde::{Deserialize, Serialize};

/// The wheel path a wheel runs in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WheelPath {
    /// Left wheel path of a two-track profile.
    Left,
    /// Right wheel path of a two-track profile.
    Right,
    /// The mean of the two wheel paths (pitch-plane models), or the single track of a one-track
    /// profile.
    Centre,
}

impl WheelPath {
    /// Lower-case name.
    pub fn as_str(self) -> &'static str {
        match self {
            WheelPath::Left => "left",
            WheelPath::Right => "right",
            WheelPath::Centre => "centre",
        }
    }
}

/// A uniformly sampled longitudinal profile: made by [`Profile::single`] or [`Profile::pair`],
/// which check it (at least two points, finite values, positive spacing); non-exhaustive, so that
/// no unchecked profile is built outside the crate.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Profile {
    /// Distance of the first sample, m.
    pub start_m: f64,
    /// Sample spacing, m.
    pub spacing_m: f64,
    /// Left wheel path (or the only track), m.
    pub left_m: Vec<f64>,
    /// Right wheel path, m, when the profile has two.
    pub right_m: Option<Vec<f64>>,
}

impl Profile {
    /// A one-track profile. Fails on a non-positive spacing, fewer than two points or a
    /// non-finite value (with its position).
    pub fn single(start_m: f64, spacing_m: f64, elevation_m: Vec<f64>) -> Result<Self, Error> {
        let p = Profile {
            start_m,
            spacing_m,
            left_m: elevation_m,
            right_m: None,
        };
        p.check()?;
        Ok(p)
    }

    /// A two-track profile (left, right of equal length).
    pub fn pair(start_m: f64, spacing_m: f64, left_m: Vec<f64>, right_m: Vec<f64>) -> Result<Self, Error> {
        let p = Profile {
            start_m,
            spacing_m,
            left_m,
            right_m: Some(right_m),
        };
        p.check()?;
        Ok(p)
    }

    fn check(&self) -> Result<(), Error> {
        if !(self.spacing_m.is_finite() && self.spacing_m > 0.0) {
            return Err(Error::data(format!("profile spacing {} m must be > 0", self.spacing_m)));
        }
        if !self.start_m.is_finite() {
            return Err(Error::data("profile start distance is not finite"));
        }
        if self.left_m.len() < 2 {
            return Err(Error::data("a profile needs at least two points"));
        }
        let end_m = self.distance_m(self.len() - 1);
        if !(end_m.is_finite() && self.length_m().is_finite()) {
            return Err(Error::data(format!(
                "{} points at a spacing of {} m from {} m end at a distance that is not finite",
                self.len(),
                self.spacing_m,
                self.start_m
            )));
        }
        for (name, t) in self.tracks() {
            if t.len() != self.left_m.len() {
                return Err(Error::data("left and right wheel paths differ in length"));
            }
            if let Some(i) = t.iter().position(|v| !v.is_finite()) {
                return Err(Error::data(format!(
                    "{name} wheel path: point {i} at {:.3} m is {} (not finite)",
                    self.distance_m(i),
                    t[i]
                )));
            }
            let max = super::read::MAX_ELEVATION_M;
            if let Some(i) = t.iter().position(|v| v.abs() > max) {
                return Err(Error::data(format!(
                    "{name} wheel path: point {i} at {:.3} m is {} m, more than {max} m from the datum: not a road elevation",
                    self.distance_m(i),
                    t[i]
                )));
            }
        }
        Ok(())
    }

    /// Number of points per track.
    pub fn len(&self) -> usize {
        self.left_m.len()
    }

    /// True when the profile has no points (never for a checked profile).
    pub fn is_empty(&self) -> bool {
        self.left_m.is_empty()
    }

    /// Distance of point `i`, m.
    pub fn distance_m(&self, i: usize) -> f64 {
        self.start_m + i as f64 * self.spacing_m
    }

    /// Length from the first to the last point, m.
    pub fn length_m(&self) -> f64 {
        self.len().saturating_sub(1) as f64 * self.spacing_m
    }

    /// The tracks with their names: `[("left", …)]` or `[("left", …), ("right", …)]`.
    pub fn tracks(&self) -> Vec<(&'static str, &[f64])> {
        let mut v = vec![("left", self.left_m.as_slice())];
        if let Some(r) = &self.right_m {
            v.push(("right", r.as_slice()));
        }
        v
    }

    /// The point-by-point mean of the two tracks (the only track of a one-track profile).
    pub(crate) fn centre_m(&self) -> Vec<f64> {
        match &self.right_m {
            Some(r) => self.left_m.iter().zip(r).map(|(a, b)| 0.5 * (a + b)).collect(),
            None => self.left_m.clone(),
        }
    }

    /// The track a wheel runs in: left, right (the only track of a one-track profile) or centre.
    pub fn track(&self, path: WheelPath) -> std::borrow::Cow<'_, [f64]> {
        match (path, &self.right_m) {
            (WheelPath::Right, Some(r)) => std::borrow::Cow::Borrowed(r.as_slice()),
            (WheelPath::Centre, Some(_)) => std::borrow::Cow::Owned(self.centre_m()),
            _ => std::borrow::Cow::Borrowed(self.left_m.as_slice()),
        }
    }

    /// The part of the profile from `from_m` to `to_m` (distances as in the profile, snapped to
    /// the nearest samples). Fails when the range holds fewer than two samples.
    pub fn cut(&self, from_m: f64, to_m: f64) -> Result<Profile, Error> {
        let last = self.len() - 1;
        let index = |x: f64| (((x - self.start_m) / self.spacing_m).round().max(0.0) as usize).min(last);
        let (a, b) = (index(from_m), index(to_m));
        if b <= a {
            return Err(Error::InvalidRequest(format!(
                "cut {from_m}–{to_m} m holds fewer than two points of the profile {}–{} m",
                self.start_m,
                self.distance_m(last)
            )));
        }
        Ok(Profile {
            start_m: self.distance_m(a),
            spacing_m: self.spacing_m,
            left_m: self.left_m[a..=b].to_vec(),
            right_m: self.right_m.as_ref().map(|r| r[a..=b].to_vec()),
        })
    }

    /// Consecutive segments of `segment_m` from the first distance (the last may be shorter;
    /// neighbours share their boundary sample).
    pub fn segments(&self, segment_m: f64) -> Result<Vec<Profile>, Error> {
        if !(segment_m.is_finite() && segment_m >= self.spacing_m) {
            return Err(Error::InvalidRequest(format!(
                "segment length {segment_m} m must be ≥ the spacing"
            )));
        }
        let end = self.distance_m(self.len() - 1);
        let mut out = Vec::new();
        let mut a = self.start_m;
        while a < end - 0.5 * self.spacing_m {
            out.push(self.cut(a, (a + segment_m).min(end))?);
            a += segment_m;
        }
        Ok(out)
    }

    /// Elevation of a track at distance `x_m` by linear interpolation; the end values outside.
    #[inline]
    pub(crate) fn elevation_at(track: &[f64], start_m: f64, spacing_m: f64, x_m: f64) -> f64 {
        let u = (x_m - start_m) / spacing_m;
        if u <= 0.0 {
            return track[0];
        }
        // `u > 0` here, so truncation is the floor (and needs no call to libm's `floor` on
        // targets without a rounding instruction); a NaN reads as 0 either way. Through `i64`:
        // one conversion instruction on x86-64 (to `u64` takes a branch for values past 2⁶³),
        // and the same index for every `u` (past 2⁶³ both saturate beyond the last point). On
        // a 32-bit target `i64 → usize` would wrap, so the conversion saturates there directly.
        #[cfg(target_pointer_width = "64")]
        let i = u as i64 as usize;
        #[cfg(not(target_pointer_width = "64"))]
        let i = u as usize;
        // `i ≥ len − 1`, not `i + 1 ≥ len`: a distance far beyond the end saturates `i`.
        if i >= track.len() - 1 {
            return track[track.len() - 1];
        }
        let f = u - i as f64;
        track[i] * (1.0 - f) + track[i + 1] * f
    }
}

/// Resamples irregularly spaced points `(x, z)` (x increasing) onto a uniform grid of
/// `spacing_m` from the first distance, by linear interpolation. Returns the values and the
/// number of grid points.
pub fn resample_linear(x: &[f64], z: &[f64], spacing_m: f64) -> Vec<f64> {
    let n = ((x[x.len() - 1] - x[0]) / spacing_m + 1e-9).floor() as usize + 1;
    let mut out = Vec::with_capacity(n);
    let mut j = 0;
    for i in 0..n {
        let xi = x[0] + i as f64 * spacing_m;
        while j + 2 < x.len() && x[j + 1] < xi {
            j += 1;
        }
        let f = ((xi - x[j]) / (x[j + 1] - x[j])).clamp(0.0, 1.0);
        out.push(z[j] * (1.0 - f) + z[j + 1] * f);
    }
    out
}
