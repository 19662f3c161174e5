//! What a ride gives: comfort at every seat, dynamic tyre and axle forces, suspension working
//! space, statistics of every output, per-segment results and, when asked, the time histories.
//! Every type serialises (serde) to the JSON the command line prints: the names of the fields
//! are the names of the quantities everywhere (library, JSON, metrics, tables, report).
//!
//! Dynamic forces are reported as standard deviations about their mean over the ride
//! (`…_std_n`): the mean of a tyre's dynamic force over a ride is not zero when the road rises
//! or falls (a grade loads the wheels differently), and what loads the pavement and the
//! suspension is the variation about it.

use crate::comfort::{Evaluation, WeightingName};
use crate::road::cams::TandemCam;
use crate::road::contact::Contact;
use serde::Serialize;

/// The result of one ride ([`super::run`]).
#[derive(Debug, Clone, Serialize)]
pub struct Ride {
    /// Speed, km/h.
    pub speed_kmh: f64,
    /// Parameter set applied to the vehicle (`None`: its base parameters).
    pub set: Option<String>,
    /// Contact model.
    pub contact: Contact,
    /// Length of the road driven over, m.
    pub road_length_m: f64,
    /// Simulated duration, s.
    pub duration_s: f64,
    /// Step, s.
    pub dt_s: f64,
    /// The nonlinear model ran (the vehicle has nonlinear elements and the request did not ask
    /// for the linear one).
    pub nonlinear: bool,
    /// What the run could not represent well (see [`super::sampling_warnings`]); the results
    /// stand, but say these next to them.
    pub warnings: Vec<String>,
    /// Seat outputs with their weighting.
    pub seats: Vec<SeatResult>,
    /// Every wheel's tyre force, in the order of the vehicle's wheels (computed whether or not
    /// the model declares a force output on the tyre).
    pub tyres: Vec<TyreResult>,
    /// Axles (wheels grouped by longitudinal position).
    pub axles: Vec<AxleResult>,
    /// Working space of every deflection output.
    pub working_space: Vec<WorkingSpace>,
    /// Every output: r.m.s. and peak.
    pub outputs: Vec<OutputStats>,
    /// Per-segment results (empty unless segments were asked for).
    pub segments: Vec<SegmentResult>,
    /// Every bump and rebound stop, when the nonlinear model ran (absent in the JSON otherwise).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub stops: Vec<StopResult>,
    /// Every bilinear or tabulated damper, when the nonlinear model ran (absent otherwise).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub dampers: Vec<DamperResult>,
    /// Time histories ([`super::Record::Series`] only); not part of the JSON document (the
    /// command line writes them as tables).
    #[serde(skip)]
    pub series: Option<Series>,
}

/// Time histories of a ride on its grid `t = k·dt_s`.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Step, s.
    pub dt_s: f64,
    /// Every output's series, in the order of [`Ride::outputs`], in the output's unit.
    pub outputs: Vec<Vec<f64>>,
    /// Every seat's weighted acceleration (the signal its running r.m.s., MTVV and VDV come
    /// from), in the order of [`Ride::seats`], m/s².
    pub weighted_seats_m_s2: Vec<Vec<f64>>,
    /// Every wheel's dynamic tyre force (total force minus the static load), in the order of
    /// [`Ride::tyres`], N.
    pub tyre_forces_n: Vec<Vec<f64>>,
    /// Every stop's force (≥ 0 while engaged, else 0; a rebound stop's as a magnitude), in the
    /// order of [`Ride::stops`], N; empty when the linear model ran.
    pub stop_forces_n: Vec<Vec<f64>>,
}

/// Statistics of one output over a ride.
#[derive(Debug, Clone, Serialize)]
pub struct OutputStats {
    /// Output name.
    pub name: String,
    /// SI unit.
    pub unit: &'static str,
    /// ISO 2631 weighting of a seat output (applied by the comfort module, not here).
    pub weighting: Option<WeightingName>,
    /// Root mean square about static equilibrium over the whole ride, in `unit`.
    pub rms: f64,
    /// Largest absolute value, in `unit`.
    pub peak: f64,
}

/// ISO 2631-1 evaluation of one seat output over a ride.
#[derive(Debug, Clone, Serialize)]
pub struct SeatResult {
    /// Output name.
    pub name: String,
    /// The evaluation (a_w, VDV, MTVV, comfort labels, …).
    #[serde(flatten)]
    pub comfort: Evaluation,
}

/// Dynamic tyre force of one wheel over a ride.
#[derive(Debug, Clone, Serialize)]
pub struct TyreResult {
    /// Wheel name.
    pub wheel: String,
    /// Name of the model's force output on this tyre; `None` when the model declares none (the
    /// force is computed all the same).
    pub output: Option<String>,
    /// Static tyre force, N.
    pub static_force_n: f64,
    /// Standard deviation of the dynamic tyre force about its mean (σ_F), N.
    pub dynamic_force_std_n: f64,
    /// Dynamic load coefficient σ_F / F_static.
    pub dynamic_load_coefficient: f64,
    /// Smallest total force (static + dynamic), N.
    pub min_total_force_n: f64,
    /// `min_total_force_n < 0`: the tyre would have to pull on the road — it has lost contact,
    /// which the linear model cannot represent. For a tyre with `lift_off` in a nonlinear ride:
    /// it left the road (`contact.lift_offs > 0`).
    pub lost_contact: bool,
    /// The tandem cam used for this tyre (cam contact only).
    pub cam: Option<TandemCam>,
    /// Contact with the road of a tyre with `lift_off`, when the nonlinear model ran.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contact: Option<ContactResult>,
}

/// How a tyre with `lift_off` kept to the road during a nonlinear ride.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
#[non_exhaustive]
pub struct ContactResult {
    /// Total time off the road, s.
    pub airborne_s: f64,
    /// Number of lift-offs.
    pub lift_offs: usize,
    /// Longest single flight, s.
    pub longest_flight_s: f64,
}

/// What a bump or rebound stop did during a nonlinear ride.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
#[non_exhaustive]
pub struct StopResult {
    /// The model element the stop acts on.
    pub element: String,
    /// `compression` (bump stop) or `rebound`.
    pub side: &'static str,
    /// Clearance from static equilibrium, m.
    pub clearance_m: f64,
    /// Number of engagements (located contact events).
    pub engagements: usize,
    /// Total time engaged, s.
    pub engaged_s: f64,
    /// Largest stop force on the simulation grid, N (≥ 0).
    pub peak_force_n: f64,
}

/// The largest forces of a bilinear or tabulated damper during a nonlinear ride, on the
/// simulation grid.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
#[non_exhaustive]
pub struct DamperResult {
    /// The model element.
    pub element: String,
    /// Largest force while compressing, N (≥ 0).
    pub peak_compression_force_n: f64,
    /// Largest force while extending (rebound), N, as a magnitude (≥ 0).
    pub peak_rebound_force_n: f64,
}

/// Dynamic force of one axle: the sum of the tyre forces of the wheels at one longitudinal
/// position.
#[derive(Debug, Clone, Serialize)]
pub struct AxleResult {
    /// Longitudinal position in the vehicle frame, m.
    pub x_m: f64,
    /// Its wheels.
    pub wheels: Vec<String>,
    /// Static axle load, N.
    pub static_force_n: f64,
    /// Standard deviation of the dynamic axle force about its mean, N.
    pub dynamic_force_std_n: f64,
    /// Dynamic load coefficient of the axle.
    pub dynamic_load_coefficient: f64,
}

/// Suspension working space of one deflection output.
#[derive(Debug, Clone, Serialize)]
pub struct WorkingSpace {
    /// Output name.
    pub output: String,
    /// Largest deflection (compression positive) from static equilibrium, m.
    pub max_m: f64,
    /// Most negative deflection (largest extension), m.
    pub min_m: f64,
    /// Travel used, `max − min`, m.
    pub travel_m: f64,
}

/// Results over one road segment: the steps during which the middle of the wheel base was in
/// `[start_m, end_m)`, next to the road's roughness over the segment.
#[derive(Debug, Clone, Serialize)]
pub struct SegmentResult {
    /// Segment start on the road, m.
    pub start_m: f64,
    /// Segment end, m.
    pub end_m: f64,
    /// Length of the segment the middle of the wheel base travelled over, m (less than the
    /// segment at the road's ends, where half a wheel base is not covered).
    pub covered_m: f64,
    /// IRI of the left (or only) wheel path over the segment (ASTM E1926), m/km.
    pub iri_left_m_per_km: Option<f64>,
    /// IRI of the right wheel path, m/km.
    pub iri_right_m_per_km: Option<f64>,
    /// Mean Roughness Index (mean of the wheel paths' IRI), m/km.
    pub mri_m_per_km: Option<f64>,
    /// Each seat over the segment, in the order of [`Ride::seats`].
    pub seats: Vec<SegmentSeat>,
    /// Each tyre over the segment, in the order of [`Ride::tyres`].
    pub tyres: Vec<SegmentTyre>,
}

/// One seat over a road segment.
#[derive(Debug, Clone, Serialize)]
pub struct SegmentSeat {
    /// Seat output name.
    pub name: String,
    /// r.m.s. of the weighted acceleration over the segment (the weighting runs over the whole
    /// ride), m/s².
    pub aw_m_s2: f64,
}

/// One tyre over a road segment.
#[derive(Debug, Clone, Serialize)]
pub struct SegmentTyre {
    /// Wheel name.
    pub wheel: String,
    /// Standard deviation of the dynamic tyre force about its segment mean, N.
    pub dynamic_force_std_n: f64,
}
