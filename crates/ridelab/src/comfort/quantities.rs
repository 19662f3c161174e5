//! ISO 2631-1:1997 §6 quantities of a weighted acceleration `a_w(t)` sampled at `f_s`:
//! r.m.s. (6.1), running r.m.s. with linear or exponential averaging and MTVV (6.3.1), VDV
//! (6.3.2), crest factor (6.2.1), MSDV (9.2.2), and the exact frequency-domain weighting and the
//! one-third-octave band method used for whole-record values.

use super::bands;
use crate::comfort::WeightingName;
use num_complex::Complex64;

/// Root mean square.
pub fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len().max(1) as f64).sqrt()
}

/// Largest absolute value.
pub fn peak(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// Vibration dose value `(∫ a_w⁴ dt)^¼`, m/s^1.75 (ISO 2631-1 eq. 8).
pub fn vdv(x: &[f64], fs_hz: f64) -> f64 {
    (x.iter().map(|v| v.powi(4)).sum::<f64>() / fs_hz).powf(0.25)
}

/// Motion sickness dose value `(∫ a_w² dt)^½` with Wf, m/s^1.5 (ISO 2631-1 eq. 9).
pub(crate) fn msdv(x: &[f64], fs_hz: f64) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / fs_hz).sqrt()
}

/// Running r.m.s. with linear averaging over the last `tau_s` (ISO 2631-1 eq. 6); the signal is
/// taken as zero before the record starts. Exact window sums are recomputed every window so that
/// rounding does not accumulate.
pub fn running_rms_linear(x: &[f64], fs_hz: f64, tau_s: f64) -> Vec<f64> {
    linear_mean_squares(x, fs_hz, tau_s).map(f64::sqrt).collect()
}

/// The MTVV, the peak of [`running_rms_linear`], without forming the series: `√` is monotone
/// and correctly rounded, so the root of the largest mean square is the largest root, bit for bit.
pub fn mtvv_linear(x: &[f64], fs_hz: f64, tau_s: f64) -> f64 {
    linear_mean_squares(x, fs_hz, tau_s).fold(0.0, f64::max).sqrt()
}

/// The mean squares of [`running_rms_linear`], in order.
fn linear_mean_squares(x: &[f64], fs_hz: f64, tau_s: f64) -> impl Iterator<Item = f64> + '_ {
    let mut window = LinearWindow::new(fs_hz, tau_s);
    x.iter().map(move |&v| window.push(v))
}

/// The linear running mean square of ISO 2631-1 eq. 6 fed sample by sample: the mean of the
/// last `m = round(τ·f_s)` squares (the signal zero before the record). The squares of the last
/// window are kept in a ring; every `m` samples the window's sum is recomputed from them in time
/// order, so that rounding does not accumulate, and in between it is updated by the sample
/// entering and the one leaving. One definition for the whole-record functions above and the
/// streamed evaluation (`comfort::stream`).
#[derive(Debug, Clone)]
pub(crate) struct LinearWindow {
    /// Samples in the window.
    m: usize,
    /// The last `m` squares (fewer until `m` have come: the ring grows as they do, so a window
    /// longer than the signal allocates only the signal); the next square goes to `ring[pos]`.
    ring: Vec<f64>,
    pos: usize,
    /// Samples pushed.
    k: usize,
    sum: f64,
}

impl LinearWindow {
    pub(crate) fn new(fs_hz: f64, tau_s: f64) -> Self {
        let m = ((tau_s * fs_hz).round() as usize).max(1);
        LinearWindow {
            m,
            ring: Vec::new(),
            pos: 0,
            k: 0,
            sum: 0.0,
        }
    }

    /// Samples in a full window.
    pub(crate) fn len(&self) -> usize {
        self.m
    }

    /// Adds sample `v` and gives the mean square of the window ending at it.
    #[inline]
    pub(crate) fn push(&mut self, v: f64) -> f64 {
        self.push_sum(v) / self.m as f64
    }

    /// Adds sample `v` and gives the sum of squares of the window ending at it (≥ 0): the mean
    /// square times the window's length, [`Self::push`] without its division.
    #[inline]
    pub(crate) fn push_sum(&mut self, v: f64) -> f64 {
        let m = self.m;
        let sq = v * v;
        let leaving = if self.ring.len() < m {
            self.ring.push(sq);
            0.0
        } else {
            std::mem::replace(&mut self.ring[self.pos], sq)
        };
        if self.pos == 0 {
            // The exact sum of the window ending here, oldest first: after the newest square
            // (at `pos`) come the oldest; before the first full window only `..=pos` is filled.
            let (newer, older) = self.ring.split_at(self.pos + 1);
            self.sum = if self.k + 1 >= m {
                older.iter().chain(newer).sum()
            } else {
                newer.iter().sum()
            };
        } else {
            self.sum += sq;
            if self.k >= m {
                self.sum -= leaving;
            }
        }
        self.pos = if self.pos + 1 == m { 0 } else { self.pos + 1 };
        self.k += 1;
        self.sum.max(0.0)
    }
}

/// Running r.m.s. with exponential averaging, time constant `tau_s` (ISO 2631-1 eq. 7, ISO 8041):
/// `ms_k = α·ms_{k−1} + (1 − α)·a_k²`, `α = e^{−1/(τ f_s)}`.
pub fn running_rms_exponential(x: &[f64], fs_hz: f64, tau_s: f64) -> Vec<f64> {
    exponential_mean_squares(x, fs_hz, tau_s).map(f64::sqrt).collect()
}

/// The peak of [`running_rms_exponential`] without forming the series (as [`mtvv_linear`]).
pub fn mtvv_exponential(x: &[f64], fs_hz: f64, tau_s: f64) -> f64 {
    exponential_mean_squares(x, fs_hz, tau_s).fold(0.0, f64::max).sqrt()
}

/// The mean squares of [`running_rms_exponential`], in order.
fn exponential_mean_squares(x: &[f64], fs_hz: f64, tau_s: f64) -> impl Iterator<Item = f64> + '_ {
    let mut average = ExponentialAverage::new(fs_hz, tau_s);
    x.iter().map(move |&v| average.push(v))
}

/// The exponential running mean square of ISO 2631-1 eq. 7 fed sample by sample (as
/// [`LinearWindow`], one definition for both uses).
#[derive(Debug, Clone)]
pub(crate) struct ExponentialAverage {
    alpha: f64,
    ms: f64,
}

impl ExponentialAverage {
    pub(crate) fn new(fs_hz: f64, tau_s: f64) -> Self {
        ExponentialAverage {
            alpha: (-1.0 / (tau_s * fs_hz)).exp(),
            ms: 0.0,
        }
    }

    /// Adds sample `v` and gives the mean square after it.
    #[inline]
    pub(crate) fn push(&mut self, v: f64) -> f64 {
        self.ms = self.alpha * self.ms + (1.0 - self.alpha) * v * v;
        self.ms
    }
}

/// Weights `x` exactly in the frequency domain: the zero-padded spectrum times the analog
/// response `W(j2πf)`, back to time, truncated to the record. The padding covers the decay of the
/// weighting's high-pass to e⁻¹⁶, so the circular convolution equals the linear one to that order.
pub fn weight_frequency_domain(x: &[f64], fs_hz: f64, w: WeightingName) -> Vec<f64> {
    let n = x.len();
    if n == 0 {
        return Vec::new();
    }
    let f1 = w.params().f1;
    let decay = (16.0 / (std::f64::consts::SQRT_2 * std::f64::consts::PI * f1) * fs_hz).ceil() as usize;
    let len = fft_size(n + decay);
    let fwd = crate::signal::fft::forward(len);
    let inv = crate::signal::fft::inverse(len);
    let mut buf = vec![0.0; len];
    buf[..n].copy_from_slice(x);
    let mut spec = fwd.make_output_vec();
    fwd.process(&mut buf, &mut spec).expect("buffer lengths match the plan");
    let last = spec.len() - 1;
    let h = weighting_response(w, fs_hz, len, spec.len());
    for (k, (c, h)) in spec.iter_mut().zip(h.iter()).enumerate() {
        *c *= h;
        if k == 0 || (k == last && len.is_multiple_of(2)) {
            *c = Complex64::new(c.re, 0.0);
        }
    }
    inv.process(&mut spec, &mut buf).expect("buffer lengths match the plan");
    buf.truncate(n);
    let scale = 1.0 / len as f64;
    buf.iter_mut().for_each(|v| *v *= scale);
    buf
}

type ResponseKey = (WeightingName, u64, usize);

thread_local! {
    /// Analog weighting responses on FFT grids, by weighting, sampling rate and length: batch
    /// studies weight thousands of signals of a few lengths.
    static RESPONSES: std::cell::RefCell<Vec<(ResponseKey, std::rc::Rc<Vec<Complex64>>)>> =
        const { std::cell::RefCell::new(Vec::new()) };
}

/// `W(j2πf)` of `w` on the `bins` frequencies `k·fs/len` (cached per thread, the last 16 grids).
fn weighting_response(w: WeightingName, fs_hz: f64, len: usize, bins: usize) -> std::rc::Rc<Vec<Complex64>> {
    let key = (w, fs_hz.to_bits(), len);
    if let Some(h) = RESPONSES.with(|c| c.borrow().iter().find(|e| e.0 == key).map(|e| e.1.clone())) {
        return h;
    }
    let sections = w.analog_sections();
    let dw = 2.0 * std::f64::consts::PI * fs_hz / len as f64;
    let h: std::rc::Rc<Vec<Complex64>> = std::rc::Rc::new(
        (0..bins)
            .map(|k| {
                let s = Complex64::new(0.0, k as f64 * dw);
                sections.iter().map(|b| b.eval(s)).product()
            })
            .collect(),
    );
    RESPONSES.with(|c| {
        let mut c = c.borrow_mut();
        if c.len() >= 16 {
            c.remove(0);
        }
        c.push((key, h.clone()));
    });
    h
}

/// The smallest even `2^a·3^b·5^c ≥ n`: a length the FFT handles fast without doubling the work
/// as the next power of two can.
fn fft_size(n: usize) -> usize {
    let mut best = n.next_power_of_two().max(2);
    let mut p5 = 1usize;
    while p5 < best {
        let mut p35 = p5;
        while p35 < best {
            let mut m = p35 * 2;
            while m < n {
                m *= 2;
            }
            best = best.min(m);
            p35 *= 3;
        }
        p5 *= 5;
    }
    best
}

/// One one-third-octave band of a signal (IEC 61260 base-ten bands).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[non_exhaustive]
pub struct Band {
    /// Exact centre frequency `10^(k/10)`, Hz.
    pub centre_hz: f64,
    /// Nominal centre frequency of ISO 266 (the column of the standards' tables), Hz.
    pub nominal_hz: f64,
    /// r.m.s. acceleration in the band, m/s².
    pub rms_m_s2: f64,
}

/// One-third-octave band r.m.s. values of `x` (ideal bands from its spectrum, Parseval-exact:
/// their squares sum to the mean square of the spectral content inside the bands).
/// Returns each band between `lo_hz` and `hi_hz` whose upper edge lies below the Nyquist
/// frequency.
pub fn band_rms(x: &[f64], fs_hz: f64, lo_hz: f64, hi_hz: f64) -> Vec<Band> {
    let n = x.len();
    if n < 2 {
        return Vec::new();
    }
    let fwd = crate::signal::fft::forward(n);
    let mut buf = x.to_vec();
    let mut spec = fwd.make_output_vec();
    fwd.process(&mut buf, &mut spec).expect("buffer lengths match the plan");
    let df = fs_hz / n as f64;
    let nyq_bin = if n.is_multiple_of(2) { Some(n / 2) } else { None };
    // one-sided power per bin, mean-square units
    let power = |k: usize| {
        let p = spec[k].norm_sqr() / (n as f64 * n as f64);
        if k == 0 || Some(k) == nyq_bin { p } else { 2.0 * p }
    };
    bands::centres_hz(lo_hz, hi_hz)
        .into_iter()
        .filter_map(|fc| {
            let (a, b) = bands::edges_hz(fc);
            if b > fs_hz / 2.0 {
                return None;
            }
            let k0 = (a / df).ceil() as usize;
            let k1 = ((b / df).ceil() as usize).min(spec.len());
            let ms: f64 = (k0..k1).map(power).sum();
            Some(Band {
                centre_hz: fc,
                nominal_hz: bands::nominal_hz(fc),
                rms_m_s2: ms.sqrt(),
            })
        })
        .collect()
}

/// Band-method weighted r.m.s. `√(Σ (W_i·a_i)²)` with the tabulated factors of ISO 2631-1
/// Tables 3–4 (the analog magnitude at the nominal frequency for untabulated weightings or bands).
pub fn band_weighted_rms(bands: &[Band], w: WeightingName) -> f64 {
    bands
        .iter()
        .map(|b| {
            let wi = super::tables::factor(w, b.nominal_hz).unwrap_or_else(|| w.magnitude(b.nominal_hz));
            (wi * b.rms_m_s2).powi(2)
        })
        .sum::<f64>()
        .sqrt()
}
