//! Signal processing written for ridelab: Welch spectral estimates (the FFT itself is realfft's,
//! with plans cached per thread in `signal::fft`).

pub(crate) mod fft;
pub mod welch;

pub use welch::{CrossSpectrum, welch, welch_cross};

/// The larger of a running extreme `acc` (never NaN) and a sample `x`: `acc.max(x)` for every
/// `x` (a NaN sample leaves `acc`; of a tie of −0 and +0 it keeps `acc`, which `f64::max` may
/// not on every target), in one compare and select where `f64::max` adds a NaN test to each
/// sample (the extremes of a ride's outputs are taken at every step).
#[inline(always)]
pub(crate) fn larger(acc: f64, x: f64) -> f64 {
    if x > acc { x } else { acc }
}

/// The smaller of a running extreme `acc` (never NaN) and a sample `x`, as [`larger`].
#[inline(always)]
pub(crate) fn smaller(acc: f64, x: f64) -> f64 {
    if x < acc { x } else { acc }
}
