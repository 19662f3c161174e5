//! What a ride is asked to do: one vehicle over one road at one speed with one contact model.

use super::WheelTracks;
use crate::comfort::AwMethod;
use crate::road::Profile;
use crate::road::contact::Contact;
use crate::vehicle::Vehicle;

/// Default simulation step: 1 ms (1 kHz), enough to represent the ISO 2631-1 weightings up to
/// their 80 Hz band later applied to seat outputs.
pub const DEFAULT_DT_S: f64 = 1e-3;

/// What a ride keeps beyond its summary statistics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Record {
    /// Statistics, comfort, tyre forces and segments only.
    #[default]
    Summary,
    /// Also the time history of every output and each seat's weighted signal
    /// ([`super::Ride::series`]), for writing them out or plotting them.
    Series,
}

/// One ride: `vehicle` over `road` at `speed_kmh`, each wheel's path seen through `contact`,
/// on a time grid of `dt_s`. Build it with [`Request::new`] and the setters:
///
/// ```
/// use ridelab::ride::{self, Record, Request};
/// use ridelab::road::{Event, contact::Contact};
/// use ridelab::vehicle::{SetChoice, load};
///
/// let car = load("golden-car")?.resolve(&SetChoice::Base)?;
/// let road = ride::event_profile(&Event::parse("half-sine:0.02,1.0")?, &car, &ride::RideSettings::at_speed(30.0))?;
/// let result = ride::run(&Request::new(&car, &road, 30.0).contact(Contact::MovingAverage { base_m: 0.25 }).record(Record::Series))?;
/// assert_eq!(result.series.as_ref().map(|s| s.outputs.len()), Some(car.outputs.len()));
/// # Ok::<(), ridelab::Error>(())
/// ```
#[derive(Debug, Clone, Copy)]
pub struct Request<'a> {
    /// The vehicle, with its parameter set applied.
    pub vehicle: &'a Vehicle,
    /// The road: both wheel paths (or one, used for both sides).
    pub road: &'a Profile,
    /// Speed, km/h (> 0).
    pub speed_kmh: f64,
    /// Tyre contact model.
    pub contact: Contact,
    /// Simulation step, s (> 0).
    pub dt_s: f64,
    /// Cut the results into road segments of this length, m.
    pub segment_m: Option<f64>,
    /// What to keep beyond the summary.
    pub record: Record,
    /// Force the linear model for a vehicle with nonlinear elements (default false: a vehicle
    /// with any nonlinear element runs the nonlinear solver).
    pub linear: bool,
    /// How each seat's a_w is obtained (default [`AwMethod::Sections`]: weighted as simulated,
    /// nothing kept; [`AwMethod::Exact`] keeps the seat signals for the exact weighting and
    /// the band method).
    pub aw_method: AwMethod,
    /// The road's contact-filtered wheel paths shared with the other rides of the road (default
    /// none: this ride filters its own); they must be of this request's road.
    pub wheel_tracks: Option<&'a WheelTracks<'a>>,
}

impl<'a> Request<'a> {
    /// A ride with point contact, the [`DEFAULT_DT_S`] step, no segments and the summary only.
    pub fn new(vehicle: &'a Vehicle, road: &'a Profile, speed_kmh: f64) -> Self {
        Request {
            vehicle,
            road,
            speed_kmh,
            contact: Contact::Point,
            dt_s: DEFAULT_DT_S,
            segment_m: None,
            record: Record::Summary,
            linear: false,
            aw_method: AwMethod::Sections,
            wheel_tracks: None,
        }
    }

    /// With this contact model.
    pub fn contact(self, contact: Contact) -> Self {
        Request { contact, ..self }
    }

    /// With this time step, s.
    pub fn dt_s(self, dt_s: f64) -> Self {
        Request { dt_s, ..self }
    }

    /// With results per road segment of `segment_m`.
    pub fn segments(self, segment_m: f64) -> Self {
        Request {
            segment_m: Some(segment_m),
            ..self
        }
    }

    /// Keeping what `record` says.
    pub fn record(self, record: Record) -> Self {
        Request { record, ..self }
    }

    /// With `linear = true`, a vehicle with nonlinear elements runs its linear model.
    pub fn linear(self, linear: bool) -> Self {
        Request { linear, ..self }
    }

    /// With each seat's a_w obtained by `aw_method`.
    pub fn aw_method(self, aw_method: AwMethod) -> Self {
        Request { aw_method, ..self }
    }

    /// Taking its wheels' contact-filtered paths from `tracks` (of this request's road), which
    /// keeps those it filters for the road's other rides.
    pub fn wheel_tracks(self, tracks: &'a WheelTracks<'a>) -> Self {
        Request {
            wheel_tracks: Some(tracks),
            ..self
        }
    }
}
