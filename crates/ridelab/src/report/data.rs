//! What the ride report shows, computed before anything is drawn: the road's ISO 8608 fit and
//! IRI, the seats' weighted-acceleration spectra (Welch, from the weighted signals the rides
//! kept), and the transfer functions from each wheel's road input to each seat. Each analysis
//! that cannot be made is kept as the reason, which the report prints in its place
//! ("not available: …") instead of a figure of NaN or zeros. [`super::html`] only renders this.

use super::html::RideReport;
use crate::error::Error;
use crate::ride::Ride;
use crate::road::Profile;
use crate::roughness::iri::Roughness;
use crate::roughness::iso8608::Iso8608Fit;

/// Band of the weighted-acceleration spectra shown, Hz (the ISO 2631-1 whole-body range).
pub(crate) const SEAT_PSD_RANGE_HZ: (f64, f64) = (0.5, 80.0);
/// Frequencies of the transfer functions: 241 log-spaced points from 0.5 to 80 Hz.
pub(crate) const TRANSFER_POINTS: usize = 241;

/// A power spectral density.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Spectrum {
    /// Frequencies, Hz.
    pub frequency_hz: Vec<f64>,
    /// PSD of the weighted acceleration, (m/s²)²/Hz.
    pub psd_m2_s4_per_hz: Vec<f64>,
}

/// Transfer functions of the first run's vehicle: `|H|` from each wheel's road elevation to each
/// seat's acceleration.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct TransferFunctions {
    /// Parameter set of the vehicle.
    pub set: Option<String>,
    /// Frequencies, Hz.
    pub frequency_hz: Vec<f64>,
    /// Wheel names, in the order of the inner lists.
    pub wheels: Vec<String>,
    /// `gain[seat][wheel][k]`, (m/s²)/m, in the order of [`ReportData::seat_names`].
    pub gain: Vec<Vec<Vec<f64>>>,
}

/// Everything the report shows.
pub(crate) struct ReportData<'a> {
    /// Vehicle name as given.
    pub vehicle_name: &'a str,
    /// Road as given.
    pub road_name: &'a str,
    /// The road profile.
    pub profile: &'a Profile,
    /// The rides.
    pub runs: &'a [Ride],
    /// Wheel base of the vehicle, m (the seat figures are drawn against the position of the
    /// middle of the wheel base).
    pub wheelbase_m: f64,
    /// Each wheel's distance ahead of the rear-most wheel, m, in the order of the vehicle's
    /// wheels (the tyre figures are drawn against each wheel's own position on the road).
    pub wheel_ahead_m: Vec<f64>,
    /// Seat names (of the first run).
    pub seat_names: Vec<String>,
    /// Each seat's output index in the vehicle.
    pub seat_outputs: Vec<Option<usize>>,
    /// ISO 8608 fit of each wheel path, or why there is none.
    pub road_fits: Result<Vec<(&'static str, Iso8608Fit)>, String>,
    /// IRI of the whole road, or why there is none.
    pub road_roughness: Result<Roughness, String>,
    /// `seat_psds[seat][run]`: the spectrum of the seat's weighted acceleration in that run
    /// (`None` when the run kept no series).
    pub seat_psds: Vec<Vec<Option<Spectrum>>>,
    /// Transfer functions, or why there are none.
    pub transfer: Result<TransferFunctions, String>,
}

/// Computes what the report shows.
pub(crate) fn prepare<'a>(r: &RideReport<'a>) -> Result<ReportData<'a>, Error> {
    let p = r.profile;
    let seat_names: Vec<String> = r
        .runs
        .first()
        .map(|run| run.seats.iter().map(|s| s.name.clone()).collect())
        .unwrap_or_default();
    let seat_outputs: Vec<Option<usize>> = seat_names
        .iter()
        .map(|name| r.vehicle.outputs.iter().position(|o| &o.name == name))
        .collect();
    let seat_psds = (0..seat_names.len())
        .map(|si| r.runs.iter().map(|run| seat_spectrum(run, si)).collect())
        .collect();
    let road_roughness = crate::roughness::iri::roughness(p, p.length_m().max(1.0))
        .map(|(_, overall)| overall)
        .map_err(|e| e.to_string());
    Ok(ReportData {
        vehicle_name: r.vehicle_name,
        road_name: r.road_name,
        profile: p,
        runs: r.runs,
        wheelbase_m: r.vehicle.wheelbase_m(),
        wheel_ahead_m: {
            let rear = r.vehicle.wheels.iter().map(|w| w.x_m).fold(f64::INFINITY, f64::min);
            r.vehicle.wheels.iter().map(|w| w.x_m - rear).collect()
        },
        road_fits: crate::roughness::iso8608::fit_profile(p).map_err(|e| e.to_string()),
        road_roughness,
        seat_psds,
        transfer: transfer_functions(r.vehicle, &seat_outputs).map_err(|e| e.to_string()),
        seat_names,
        seat_outputs,
    })
}

/// Welch PSD of seat `si`'s weighted acceleration in `run` over [`SEAT_PSD_RANGE_HZ`]: segments
/// of an eighth of the record (16 to 8192 samples, a power of two).
fn seat_spectrum(run: &Ride, si: usize) -> Option<Spectrum> {
    let w = run.series.as_ref()?.weighted_seats_m_s2.get(si)?;
    let fs = 1.0 / run.dt_s;
    let nseg = (w.len() / 8).clamp(16, 1 << 13).next_power_of_two().min(w.len().max(2));
    let (f, g) = crate::signal::welch(w, fs, nseg);
    let (lo, hi) = SEAT_PSD_RANGE_HZ;
    let keep: Vec<usize> = (0..f.len()).filter(|&k| f[k] >= lo && f[k] <= hi).collect();
    Some(Spectrum {
        frequency_hz: keep.iter().map(|&k| f[k]).collect(),
        psd_m2_s4_per_hz: keep.iter().map(|&k| g[k]).collect(),
    })
}

/// `|H|` from each wheel to each seat output at [`TRANSFER_POINTS`] frequencies.
fn transfer_functions(
    vehicle: &crate::vehicle::Vehicle,
    seat_outputs: &[Option<usize>],
) -> Result<TransferFunctions, Error> {
    let asm = vehicle.assemble()?;
    let ss = crate::dynamics::StateSpace::from_assembly(&asm)?;
    let last = (TRANSFER_POINTS - 1) as f64;
    let frequency_hz: Vec<f64> = (0..TRANSFER_POINTS)
        .map(|k| 0.5 * 160f64.powf(k as f64 / last))
        .collect();
    let responses = frequency_hz
        .iter()
        .map(|&f| crate::dynamics::freqresp(&ss, f))
        .collect::<Result<Vec<_>, Error>>()?;
    let gain = seat_outputs
        .iter()
        .map(|oi| match oi {
            Some(oi) => (0..vehicle.wheels.len())
                .map(|wi| responses.iter().map(|h| h[(*oi, wi)].norm()).collect())
                .collect(),
            None => Vec::new(),
        })
        .collect();
    Ok(TransferFunctions {
        set: vehicle.set.clone(),
        frequency_hz,
        wheels: vehicle.wheels.iter().map(|w| w.name.clone()).collect(),
        gain,
    })
}
