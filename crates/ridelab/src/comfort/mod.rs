//! Human response to whole-body vibration after ISO 2631-1:1997: frequency weightings, their exact
//! and digital application, the quantities of §6 (a_w, running r.m.s., MTVV, VDV, crest factor,
//! MSDV), the band method, and the assessments of Annexes B and C and EU Directive 2002/44/EC.
//!
//! [`evaluate`] is the entry point the ride simulation and `ridelab comfort` call with a signal
//! and the weighting its output names.

pub mod assess;
pub mod bands;
pub mod quantities;
pub mod record;
pub mod stream;
pub mod tables;
pub mod weighting;

pub use assess::{Axis, Location, Posture, Zone};
pub use stream::{Stream, StreamSet};
pub use weighting::{DigitalWeighting, WeightingParams};

use crate::error::Error;
use serde::{Deserialize, Serialize};

/// ISO 2631 frequency weighting a seat output gets (ISO 2631-1:1997, ISO 2631-4 for `wb`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WeightingName {
    /// Vertical, seated/standing/recumbent (z).
    Wk,
    /// Horizontal (x, y).
    Wd,
    /// Motion sickness.
    Wf,
    /// Seat-back, x.
    Wc,
    /// Rotational.
    We,
    /// Recumbent, head.
    Wj,
    /// Rail vertical (ISO 2631-4, BS 6841).
    Wb,
}

impl WeightingName {
    /// Lower-case name.
    pub fn as_str(self) -> &'static str {
        match self {
            WeightingName::Wk => "wk",
            WeightingName::Wd => "wd",
            WeightingName::Wf => "wf",
            WeightingName::Wc => "wc",
            WeightingName::We => "we",
            WeightingName::Wj => "wj",
            WeightingName::Wb => "wb",
        }
    }
}

/// Largest deviation (dB) of the time-domain realisation from the analog weighting tolerated
/// before `evaluate` warns and the frequency-domain path is advised. ±1 dB is the ISO 8041
/// frequency-weighting tolerance in the nominal range as the project reads it.
pub const REALISATION_TOLERANCE_DB: f64 = 1.0;

/// How the weighted time signal for running r.m.s., MTVV, VDV and crest factor is made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum WeightingMethod {
    /// Cascaded second-order sections (bilinear, pre-warped): causal, streaming.
    Time,
    /// Zero-padded FFT times the analog response: exact at any sampling rate for the bands
    /// below the Nyquist frequency.
    Frequency,
}

/// Where a whole-record evaluation's a_w comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AwMethod {
    /// The record held whole ([`evaluate`]): a_w by the exact frequency-domain weighting, the
    /// band method beside it.
    Exact,
    /// The signal weighted by the second-order sections as it arrives and not kept
    /// ([`Stream`]): a_w is the sections' (`aw_time_m_s2`), within their realisation error of
    /// the exact one; the band method, which needs the whole record, is not computed.
    Sections,
}

impl AwMethod {
    /// Lower-case name.
    pub fn as_str(self) -> &'static str {
        match self {
            AwMethod::Exact => "exact",
            AwMethod::Sections => "sections",
        }
    }

    /// The name's method, in any case.
    pub fn parse(s: &str) -> Option<Self> {
        match s.to_ascii_lowercase().as_str() {
            "exact" => Some(AwMethod::Exact),
            "sections" => Some(AwMethod::Sections),
            _ => None,
        }
    }
}

/// Options of an evaluation.
#[derive(Debug, Clone)]
pub struct Options {
    /// The weighting.
    pub weighting: WeightingName,
    /// How to weight the signal for the time-dependent quantities.
    pub method: WeightingMethod,
    /// Running r.m.s. time constant, s (ISO 2631-1: 1 s).
    pub tau_s: f64,
    /// Band method range, Hz (ISO 2631-1 whole-body: 0.5–80 Hz).
    pub band_range_hz: (f64, f64),
    /// Daily exposure duration for the health and EU assessments, s (default: the record).
    pub exposure_s: Option<f64>,
    /// Axis factor for health and A(8) (1.4 for seated x and y, 1 for z).
    pub health_factor: Option<f64>,
}

impl Options {
    /// ISO 2631-1 defaults for a weighting: time-domain realisation, τ = 1 s, bands 0.5–80 Hz
    /// (0.1–0.5 Hz for Wf).
    pub fn new(weighting: WeightingName) -> Self {
        Options {
            weighting,
            method: WeightingMethod::Time,
            tau_s: 1.0,
            band_range_hz: weighting.range_hz(),
            exposure_s: None,
            health_factor: Some(1.0),
        }
    }
}

/// Results for one channel. Accelerations m/s², VDV m/s^1.75, MSDV m/s^1.5.
#[derive(Debug, Clone, Serialize)]
#[non_exhaustive]
pub struct Evaluation {
    /// Weighting applied.
    pub weighting: WeightingName,
    /// Sampling rate, Hz.
    pub fs_hz: f64,
    /// Record duration, s.
    pub duration_s: f64,
    /// How `aw_m_s2` was obtained.
    pub aw_method: AwMethod,
    /// Whole-record weighted r.m.s.: of the exact frequency-domain weighting
    /// ([`AwMethod::Exact`]), or of the second-order sections ([`AwMethod::Sections`]).
    pub aw_m_s2: f64,
    /// Whole-record weighted r.m.s. of the time-domain realisation.
    pub aw_time_m_s2: f64,
    /// Band-method weighted r.m.s. (tabulated factors); `None` for [`AwMethod::Sections`].
    pub aw_band_m_s2: Option<f64>,
    /// One-third-octave band r.m.s. values of the unweighted signal, m/s² (empty for
    /// [`AwMethod::Sections`]).
    pub bands: Vec<quantities::Band>,
    /// Vibration dose value.
    pub vdv_m_s175: f64,
    /// Maximum transient vibration value, linear running r.m.s. over τ.
    pub mtvv_m_s2: f64,
    /// Maximum of the exponentially averaged running r.m.s.
    pub mtvv_exp_m_s2: f64,
    /// Peak of the weighted signal.
    pub peak_m_s2: f64,
    /// Crest factor, peak over r.m.s. of the weighted signal.
    pub crest_factor: f64,
    /// MTVV / a_w (ISO 2631-1 eq. 11; additional methods advised above 1.5).
    pub mtvv_ratio: f64,
    /// VDV / (a_w·T^¼) (eq. 12; advised above 1.75).
    pub vdv_ratio: f64,
    /// True when the crest factor exceeds 9 or a ratio its bound: the basic method is not enough.
    pub additional_methods_advised: bool,
    /// Motion sickness dose value (Wf only).
    pub msdv_m_s15: Option<f64>,
    /// Every Annex C reaction that applies, and the most central one.
    pub comfort_labels: Vec<&'static str>,
    /// The reaction the value lies most centrally in.
    pub comfort_label: &'static str,
    /// Annex B caution zones for the exposure, and the daily VDV's zone.
    pub health_zone: Option<assess::HealthGuidance>,
    /// EU Directive 2002/44/EC values.
    pub eu_2002_44: Option<assess::EuExposure>,
    /// Largest deviation of the time-domain realisation from the analog weighting, dB.
    pub realisation_error_db: f64,
    /// Frequency of that deviation, Hz.
    pub realisation_error_at_hz: f64,
    /// Things the user must be told (sampling rate too low, short record, …).
    pub warnings: Vec<String>,
}

/// The weighted signal the time-dependent quantities of [`evaluate`] are computed from. A steady
/// offset above 0.01 m/s² is removed first.
pub fn weighted_signal(signal_m_s2: &[f64], fs_hz: f64, w: WeightingName, method: WeightingMethod) -> Vec<f64> {
    let (centred, _) = without_offset(signal_m_s2);
    match method {
        WeightingMethod::Time => DigitalWeighting::design(w, fs_hz).filter(&centred),
        WeightingMethod::Frequency => quantities::weight_frequency_domain(&centred, fs_hz, w),
    }
}

/// The signal less its mean when the mean exceeds [`OFFSET_M_S2`], and the mean removed (0 when
/// none was). Every ISO 2631-1 weighting has no response at 0 Hz (its band-limiting high pass),
/// but a steady offset — gravity left in a vertical record, a sensor offset — would start the
/// time-domain filter with a step and leak through the FFT's zero padding (a constant 9.81 m/s²
/// read as a_w 0.47 m/s²). A smaller mean is left. A ride's seat has no offset (its outputs
/// start in static equilibrium and exclude gravity), but on a short ride its mean `Δv/T` can
/// exceed the bound and is then removed here too; a streamed ride weights it as motion
/// (`comfort::Stream::finish_with_mean`).
pub(crate) fn without_offset(x: &[f64]) -> (std::borrow::Cow<'_, [f64]>, f64) {
    let mean = x.iter().sum::<f64>() / x.len().max(1) as f64;
    if mean.abs() > OFFSET_M_S2 {
        (x.iter().map(|v| v - mean).collect::<Vec<_>>().into(), mean)
    } else {
        (x.into(), 0.0)
    }
}

/// A steady offset above this is removed before weighting, and said, m/s².
pub(crate) const OFFSET_M_S2: f64 = 0.01;

/// Evaluates one acceleration signal (m/s², sampled at `fs_hz`) per ISO 2631-1.
///
/// ```
/// use ridelab::comfort::{Options, WeightingName, evaluate};
///
/// // A 4 Hz sine of unit r.m.s. (amplitude √2), 20 s at 1 kHz, weighted with Wk: its a_w is the
/// // Wk factor at 4 Hz, 0.967 in ISO 2631-1 Table 3.
/// let fs_hz = 1000.0;
/// let amplitude = 2f64.sqrt();
/// let x: Vec<f64> =
///     (0..20_000).map(|k| amplitude * (std::f64::consts::TAU * 4.0 * k as f64 / fs_hz).sin()).collect();
/// let e = evaluate(&x, fs_hz, &Options::new(WeightingName::Wk))?;
/// assert!((e.aw_m_s2 / 0.967 - 1.0).abs() < 0.01, "{}", e.aw_m_s2);
/// let band = e.aw_band_m_s2.expect("the whole-record evaluation has the band method");
/// assert!((band / 0.967 - 1.0).abs() < 0.01, "{band}");
/// # Ok::<(), ridelab::Error>(())
/// ```
pub fn evaluate(signal_m_s2: &[f64], fs_hz: f64, opt: &Options) -> Result<Evaluation, Error> {
    evaluate_weighted(signal_m_s2, fs_hz, opt).map(|(e, _)| e)
}

/// [`evaluate`], also giving the weighted signal its time-dependent quantities were computed
/// from (the [`weighted_signal`] of `opt.method`), so that callers that cut it into segments or
/// plot it do not weight the signal again.
pub fn evaluate_weighted(signal_m_s2: &[f64], fs_hz: f64, opt: &Options) -> Result<(Evaluation, Vec<f64>), Error> {
    let (digital, realisation_error) = rate_checks(fs_hz, opt)?;
    if let Some(i) = signal_m_s2.iter().position(|v| !v.is_finite()) {
        return Err(Error::data(format!("sample {i} is {} (not finite)", signal_m_s2[i])));
    }
    if signal_m_s2.len() < 2 {
        return Err(Error::data("fewer than two samples"));
    }
    let w = opt.weighting;
    let n = signal_m_s2.len();
    let mut warnings = record_warnings(fs_hz, n, opt, realisation_error);
    let largest = signal_m_s2.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let (centred, offset) = without_offset(signal_m_s2);
    if offset != 0.0 {
        warnings.push(format!(
            "a steady offset of {offset:.4} m/s² (gravity or a sensor offset?) was removed: the weightings have no \
             response at 0 Hz"
        ));
    }
    let signal_m_s2 = &*centred;
    let exact = quantities::weight_frequency_domain(signal_m_s2, fs_hz, w);
    let aw = quantities::rms(&exact);
    let timed = match opt.method {
        WeightingMethod::Time => digital.filter(signal_m_s2),
        WeightingMethod::Frequency => exact.clone(),
    };
    let (blo, bhi) = opt.band_range_hz;
    let bands = quantities::band_rms(signal_m_s2, fs_hz, blo, bhi);
    let measured = Measured {
        aw_method: AwMethod::Exact,
        aw_m_s2: aw,
        aw_time_m_s2: quantities::rms(&timed),
        aw_band_m_s2: Some(quantities::band_weighted_rms(&bands, w)),
        bands,
        vdv_m_s175: quantities::vdv(&timed, fs_hz),
        mtvv_m_s2: quantities::mtvv_linear(&timed, fs_hz, opt.tau_s),
        mtvv_exp_m_s2: quantities::mtvv_exponential(&timed, fs_hz, opt.tau_s),
        peak_m_s2: quantities::peak(&timed),
        msdv_m_s15: (w == WeightingName::Wf).then(|| quantities::msdv(&exact, fs_hz)),
    };
    let evaluation = assemble(fs_hz, n, opt, measured, realisation_error, largest, warnings)?;
    Ok((evaluation, timed))
}

/// What [`evaluate`] and [`Stream`] check of the options and the sampling rate alone: a running
/// r.m.s. time constant `> 0`, a rate `> 0` that can
/// represent some of the weighting's range, and sections that keep their precision when the
/// time-domain method needs them; the designed sections and their realisation error
/// (`(dB, Hz)`, [`DigitalWeighting::realisation_error_db`]).
fn rate_checks(fs_hz: f64, opt: &Options) -> Result<(DigitalWeighting, (f64, f64)), Error> {
    if !(fs_hz.is_finite() && fs_hz > 0.0) {
        return Err(Error::InvalidRequest(format!("sampling rate {fs_hz} Hz must be > 0")));
    }
    if !(opt.tau_s.is_finite() && opt.tau_s > 0.0) {
        return Err(Error::InvalidRequest(format!(
            "running r.m.s. time constant {} s must be finite and > 0",
            opt.tau_s
        )));
    }
    let w = opt.weighting;
    let (lo, _) = w.range_hz();
    if fs_hz / 2.0 <= lo {
        return Err(Error::InvalidRequest(format!(
            "sampling rate {fs_hz} Hz cannot represent {} at all: its range starts at {lo} Hz, above the Nyquist frequency",
            w.as_str()
        )));
    }
    let digital = DigitalWeighting::design(w, fs_hz);
    let realisation_error = digital.realisation_error_db();
    if !realisation_error.0.is_finite() && opt.method == WeightingMethod::Time {
        return Err(Error::InvalidRequest(format!(
            "at {fs_hz} Hz the second-order sections of {} lose all precision (their response is not finite): \
             resample the signal to a lower rate or use the frequency-domain method (--method frequency)",
            w.as_str()
        )));
    }
    Ok((digital, realisation_error))
}

/// What the user must be told about a record of `n` samples at `fs_hz`: bands above the Nyquist
/// frequency, a record short against the running r.m.s.'s time constant, sections that deviate
/// from the weighting by more than [`REALISATION_TOLERANCE_DB`].
fn record_warnings(fs_hz: f64, n: usize, opt: &Options, realisation_error: (f64, f64)) -> Vec<String> {
    let w = opt.weighting;
    let (lo, hi) = w.range_hz();
    let duration_s = n as f64 / fs_hz;
    let mut warnings = Vec::new();
    if fs_hz / 2.0 < hi * 10f64.powf(0.05) {
        warnings.push(format!(
            "sampling rate {fs_hz} Hz: bands above {:.1} Hz of the {}–{} Hz range of {} lie above the Nyquist frequency and are not in the signal",
            fs_hz / 2.0,
            lo,
            hi,
            w.as_str()
        ));
    }
    if duration_s < 2.0 * opt.tau_s {
        warnings.push(format!(
            "record of {duration_s:.2} s is short against the running r.m.s. time constant {} s",
            opt.tau_s
        ));
    }
    if realisation_error.0.abs() > REALISATION_TOLERANCE_DB && opt.method == WeightingMethod::Time {
        warnings.push(format!(
            "at {fs_hz} Hz the time-domain {} deviates from the standard's weighting by {:.2} dB at {:.1} Hz; \
             use the frequency-domain method (--method frequency) or a higher sampling rate",
            w.as_str(),
            realisation_error.0,
            realisation_error.1
        ));
    }
    warnings
}

/// The measured quantities of one record, by either evaluation ([`evaluate`], [`Stream`]).
struct Measured {
    aw_method: AwMethod,
    aw_m_s2: f64,
    aw_time_m_s2: f64,
    aw_band_m_s2: Option<f64>,
    bands: Vec<quantities::Band>,
    vdv_m_s175: f64,
    mtvv_m_s2: f64,
    mtvv_exp_m_s2: f64,
    peak_m_s2: f64,
    msdv_m_s15: Option<f64>,
}

/// The evaluation of a record of `n` samples from its measured quantities: the ratios, the
/// assessments of Annexes B and C and the EU directive; refuses a quantity that overflowed
/// (`largest`: the record's largest magnitude, for the message).
fn assemble(
    fs_hz: f64,
    n: usize,
    opt: &Options,
    m: Measured,
    realisation_error: (f64, f64),
    largest: f64,
    warnings: Vec<String>,
) -> Result<Evaluation, Error> {
    let w = opt.weighting;
    let duration_s = n as f64 / fs_hz;
    let aw = m.aw_m_s2;
    let vdv = m.vdv_m_s175;
    let crest = m.peak_m_s2 / m.aw_time_m_s2.max(f64::MIN_POSITIVE);
    let mtvv_ratio = m.mtvv_m_s2 / aw.max(f64::MIN_POSITIVE);
    let vdv_ratio = vdv / (aw * duration_s.powf(0.25)).max(f64::MIN_POSITIVE);
    // No NaN or infinity leaves as a result: values near the largest `f64` overflow when squared.
    let results = [
        ("a_w", aw),
        ("a_w (time domain)", m.aw_time_m_s2),
        ("a_w (band method)", m.aw_band_m_s2.unwrap_or(0.0)),
        ("VDV", vdv),
        ("MTVV", m.mtvv_m_s2),
        ("peak", m.peak_m_s2),
    ];
    if let Some((name, value)) = results.iter().find(|r| !r.1.is_finite()) {
        return Err(Error::data(format!(
            "{name} is {value}: the signal's values (up to {largest:e} m/s²) overflow the evaluation; check its units \
             and magnitudes"
        )));
    }
    let (labels, label) = assess::comfort_labels(aw);
    let exposure_s = opt.exposure_s.unwrap_or(duration_s);
    let (health_zone, eu_2002_44) = match opt.health_factor {
        Some(k) => {
            let vdv_day = k * vdv * (exposure_s / duration_s).powf(0.25);
            let guidance = assess::HealthGuidance {
                vdv: Some(assess::vdv_zone(vdv_day)),
                ..assess::health_guidance(k * aw, exposure_s)
            };
            (
                Some(guidance),
                Some(assess::eu_exposure(aw, vdv, k, exposure_s, duration_s)),
            )
        }
        None => (None, None),
    };
    Ok(Evaluation {
        weighting: w,
        fs_hz,
        duration_s,
        aw_method: m.aw_method,
        aw_m_s2: aw,
        aw_time_m_s2: m.aw_time_m_s2,
        aw_band_m_s2: m.aw_band_m_s2,
        bands: m.bands,
        vdv_m_s175: vdv,
        mtvv_m_s2: m.mtvv_m_s2,
        mtvv_exp_m_s2: m.mtvv_exp_m_s2,
        peak_m_s2: m.peak_m_s2,
        crest_factor: crest,
        mtvv_ratio,
        vdv_ratio,
        additional_methods_advised: crest > 9.0 || mtvv_ratio > 1.5 || vdv_ratio > 1.75,
        msdv_m_s15: m.msdv_m_s15,
        comfort_labels: labels,
        comfort_label: label,
        health_zone,
        eu_2002_44,
        realisation_error_db: realisation_error.0,
        realisation_error_at_hz: realisation_error.1,
        warnings,
    })
}
