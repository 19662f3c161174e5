//! Many rides of one model over one road: every speed with every contact model, each speed with
//! its parameter set ([`SetRule::BySpeed`] picks the set whose speed range holds it, as the
//! source studies calibrated one set per speed band) and, for a single event, its own road (the
//! lead-in and settling distance scale with the speed: [`super::event_profile`]). [`Plan::jobs`]
//! resolves and checks every job before any runs, so a bad request fails at once; each job is
//! then one [`super::Request`], run by [`super::run`] (one run per task: what the command line
//! spreads over threads and a Dask cluster over workers).

use super::grid::{RideSettings, check_event_steps, event_profile};
use super::request::{Record, Request};
use super::tracks::WheelTracks;
use crate::error::Error;
use crate::road::contact::Contact;
use crate::road::{Event, Profile};
use crate::vehicle::{ModelDoc, SetChoice, Vehicle};
use std::borrow::Cow;

/// What the rides of a plan drive over.
#[derive(Debug, Clone, PartialEq)]
pub enum Road {
    /// One profile for every run.
    Profile(Profile),
    /// One event on both wheel paths, laid out for each vehicle and speed.
    Event(Event),
}

impl Road {
    /// The profile a run of `vehicle` at `speed_kmh` drives over: the plan's own (borrowed, so
    /// that the jobs of a long survey share it) or the event laid out for the speed.
    pub fn profile_for(&self, vehicle: &Vehicle, speed_kmh: f64) -> Result<Cow<'_, Profile>, Error> {
        match self {
            Road::Profile(p) => Ok(Cow::Borrowed(p)),
            Road::Event(e) => event_profile(e, vehicle, &RideSettings::at_speed(speed_kmh)).map(Cow::Owned),
        }
    }
}

/// Which parameter set each speed gets.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SetRule {
    /// The model's base parameters.
    Base,
    /// One named set for every speed.
    Named(String),
    /// The set whose speed range holds the speed (the base values for a model without speed
    /// ranges).
    BySpeed,
}

impl SetRule {
    /// The command line's spelling: `auto` is [`SetRule::BySpeed`], anything else a set name.
    pub fn parse(s: &str) -> Self {
        match s {
            "auto" => SetRule::BySpeed,
            name => SetRule::Named(name.to_string()),
        }
    }

    /// The set for a run at `speed_kmh`.
    pub fn choice(&self, speed_kmh: f64) -> SetChoice {
        match self {
            SetRule::Base => SetChoice::Base,
            SetRule::Named(n) => SetChoice::Named(n.clone()),
            SetRule::BySpeed => SetChoice::Auto { speed_kmh },
        }
    }
}

/// Every speed with every contact model.
#[derive(Debug, Clone)]
pub struct Plan<'a> {
    /// The model and its parameter sets.
    pub model: &'a ModelDoc,
    /// Which set each speed gets.
    pub set: SetRule,
    /// The road.
    pub road: &'a Road,
    /// Speeds, km/h (each > 0, at least one).
    pub speeds_kmh: &'a [f64],
    /// Contact models (at least one).
    pub contacts: &'a [Contact],
    /// Simulation step, s.
    pub dt_s: f64,
    /// Segment length of the per-segment results, m.
    pub segment_m: Option<f64>,
    /// What each ride keeps.
    pub record: Record,
    /// Force the linear model of a vehicle with nonlinear elements.
    pub linear: bool,
    /// How each seat's a_w is obtained.
    pub aw_method: crate::comfort::AwMethod,
}

/// One ride of a plan: its speed, contact model, resolved vehicle and road.
#[derive(Debug, Clone)]
pub struct Job<'a> {
    /// Speed, km/h.
    pub speed_kmh: f64,
    /// Contact model.
    pub contact: Contact,
    /// The vehicle with the set of this speed.
    pub vehicle: Vehicle,
    /// The road of this run: the plan's profile, or its event laid out for this speed.
    pub road: Cow<'a, Profile>,
}

impl<'a> Plan<'a> {
    /// The jobs, contact models outer and speeds inner, each resolved and checked, and the
    /// warnings about the plan (an event crossed in few steps), before anything runs.
    pub fn jobs(&self) -> Result<(Vec<Job<'a>>, Vec<String>), Error> {
        if self.speeds_kmh.is_empty() {
            return Err(Error::InvalidRequest("give at least one speed".into()));
        }
        if let Some(s) = self.speeds_kmh.iter().find(|s| !(s.is_finite() && **s > 0.0)) {
            return Err(Error::InvalidRequest(format!("speed {s} km/h must be > 0")));
        }
        if self.contacts.is_empty() {
            return Err(Error::InvalidRequest("give at least one contact model".into()));
        }
        if !(self.dt_s.is_finite() && self.dt_s > 0.0) {
            return Err(Error::InvalidRequest(format!("time step {} s must be > 0", self.dt_s)));
        }
        if let Some(seg) = self.segment_m {
            if !(seg.is_finite() && seg > 0.0) {
                return Err(Error::InvalidRequest(format!("segment length {seg} m must be > 0")));
            }
            if let Road::Profile(p) = self.road
                && seg < p.spacing_m
            {
                return Err(Error::InvalidRequest(format!(
                    "segment length {seg} m is shorter than the road's spacing {} m",
                    p.spacing_m
                )));
            }
        }
        let mut warnings = Vec::new();
        if let Road::Event(e) = self.road {
            for &speed in self.speeds_kmh {
                warnings.extend(check_event_steps(e.length_m(), speed, self.dt_s)?);
            }
        }
        // One vehicle and road per speed, shared by its contact models.
        let per_speed = self
            .speeds_kmh
            .iter()
            .map(|&speed| {
                let vehicle = self.model.resolve(&self.set.choice(speed))?;
                let road = self.road.profile_for(&vehicle, speed)?;
                Ok((vehicle, road))
            })
            .collect::<Result<Vec<_>, Error>>()?;
        let jobs = self
            .contacts
            .iter()
            .flat_map(|&contact| {
                self.speeds_kmh
                    .iter()
                    .zip(&per_speed)
                    .map(move |(&speed_kmh, (vehicle, road))| Job {
                        speed_kmh,
                        contact,
                        vehicle: vehicle.clone(),
                        road: road.clone(),
                    })
            })
            .collect();
        Ok((jobs, warnings))
    }

    /// The wheel tracks the jobs of a plan over one profile share ([`super::WheelTracks`]: each
    /// wheel path through each contact model and tyre filtered once, whatever the speeds); none
    /// for an event, whose road is laid out for each speed.
    pub fn wheel_tracks(&self) -> Option<WheelTracks<'a>> {
        match self.road {
            Road::Profile(p) => Some(WheelTracks::new(p)),
            Road::Event(_) => None,
        }
    }

    /// The request of one job, sharing `tracks` ([`Self::wheel_tracks`]) when given.
    pub fn request<'j>(&self, job: &'j Job<'_>, tracks: Option<&'j WheelTracks<'j>>) -> Request<'j> {
        Request {
            vehicle: &job.vehicle,
            road: &job.road,
            speed_kmh: job.speed_kmh,
            contact: job.contact,
            dt_s: self.dt_s,
            segment_m: self.segment_m,
            record: self.record,
            linear: self.linear,
            aw_method: self.aw_method,
            wheel_tracks: tracks,
        }
    }
}
