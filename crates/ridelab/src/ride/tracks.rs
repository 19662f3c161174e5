//! The contact-filtered wheel paths of one road, each computed once for every ride of that road
//! that needs it: a contact model's output depends on the wheel path, the model and the tyre
//! (`road::contact`: the moving average on its base, the tandem cams on the tyre's radius,
//! static load and stiffness), not on the speed, so a study's rides of one road at several
//! speeds share them. A batch job (one road, every speed × contact model) filters each wheel
//! path once per contact model and tyre instead of once per ride: of the 1600-road contact
//! study's CPU time, the contact filters were 9 %, two thirds of it repeated.

use super::tyre_context;
use crate::error::Error;
use crate::road::Profile;
use crate::road::contact::Contact;
use crate::vehicle::{Assembly, Vehicle};
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// Each wheel path of `road` through each contact model for each tyre, as computed for the
/// first ride that asked (module docs). Given to rides by [`super::Request::wheel_tracks`].
pub struct WheelTracks<'a> {
    road: &'a Profile,
    /// Keyed by the wheel path, the contact model and the tyre, in `Debug` form (exact: floats
    /// in their shortest round-trip digits).
    filtered: Mutex<HashMap<String, Arc<[f64]>>>,
}

/// The tracks' count, not their values (a request that holds them prints as a request).
impl std::fmt::Debug for WheelTracks<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let n = self.filtered.lock().map_or(0, |m| m.len());
        write!(f, "WheelTracks({n} filtered)")
    }
}

impl<'a> WheelTracks<'a> {
    /// None computed yet, for rides over `road`.
    pub fn new(road: &'a Profile) -> Self {
        WheelTracks {
            road,
            filtered: Mutex::new(HashMap::new()),
        }
    }

    /// The road they are of.
    pub fn road(&self) -> &'a Profile {
        self.road
    }

    /// Every wheel's input for `vehicle` (assembled as `asm`) through `contact`, computed on
    /// the first call for a wheel path, model and tyre, the same values afterwards.
    pub(super) fn of(&self, vehicle: &Vehicle, asm: &Assembly, contact: Contact) -> Result<Vec<Arc<[f64]>>, Error> {
        vehicle
            .wheels
            .iter()
            .enumerate()
            .map(|(wi, w)| {
                let tyre = tyre_context(vehicle, asm, wi);
                let key = format!("{:?}|{contact:?}|{tyre:?}", w.path);
                // A poisoned lock (a panic while inserting) holds only whole entries.
                let known = self
                    .filtered
                    .lock()
                    .unwrap_or_else(|p| p.into_inner())
                    .get(&key)
                    .cloned();
                if let Some(track) = known {
                    return Ok(track);
                }
                let track: Arc<[f64]> = filter(self.road, w, contact, &tyre)?.into();
                self.filtered
                    .lock()
                    .unwrap_or_else(|p| p.into_inner())
                    .insert(key, Arc::clone(&track));
                Ok(track)
            })
            .collect()
    }
}

/// Wheel `w`'s path of `road` through `contact` for its tyre.
pub(super) fn filter(
    road: &Profile,
    w: &crate::vehicle::model::Wheel,
    contact: Contact,
    tyre: &crate::road::contact::TyreContext,
) -> Result<Vec<f64>, Error> {
    contact
        .apply(&road.track(w.path), road.spacing_m, Some(tyre))
        .map_err(|e| Error::InvalidRequest(format!("wheel {}: {e}", w.name)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ride::{Request, run};
    use crate::road::synth::{RoadSpec, generate};
    use crate::vehicle::{SetChoice, load};

    /// Rides that share a road's wheel tracks are the rides that filter their own, to the byte
    /// of their JSON, at every speed and contact model; each wheel path is filtered once per
    /// contact model and tyre (the 12-DOF car's two tyres on one path: two per model, whatever
    /// the speeds); tracks of another road are refused.
    #[test]
    fn rides_sharing_wheel_tracks_are_the_rides_that_filter_their_own() {
        let v = load("planar-12dof-iso5982").unwrap().resolve(&SetChoice::Base).unwrap();
        let (road, _) = generate(&RoadSpec::class('C', 40.0, 0.025, 2, 3).unwrap()).unwrap();
        let tracks = WheelTracks::new(&road);
        let contacts = ["point", "average", "cams"].map(|c| Contact::parse(c).unwrap());
        for speed_kmh in [40.0, 90.0] {
            for contact in contacts {
                let own = run(&Request::new(&v, &road, speed_kmh).contact(contact)).unwrap();
                let shared = run(&Request::new(&v, &road, speed_kmh)
                    .contact(contact)
                    .wheel_tracks(&tracks))
                .unwrap();
                assert_eq!(
                    serde_json::to_string(&own).unwrap(),
                    serde_json::to_string(&shared).unwrap(),
                    "{contact:?} at {speed_kmh} km/h"
                );
            }
        }
        assert_eq!(tracks.filtered.lock().unwrap().len(), 2 * contacts.len());
        let (other, _) = generate(&RoadSpec::class('C', 40.0, 0.025, 2, 4).unwrap()).unwrap();
        let e = run(&Request::new(&v, &other, 60.0).wheel_tracks(&tracks))
            .unwrap_err()
            .to_string();
        assert!(e.contains("another road"), "{e}");
    }

    /// A plan over one profile gives its jobs the plan's tracks, and they ride as alone; a plan
    /// over an event has none (its road is laid out for each speed).
    #[test]
    fn a_plan_s_jobs_share_its_tracks_and_ride_as_alone() {
        use crate::ride::{Plan, Record, Road, SetRule};
        let doc = load("planar-12dof-iso5982").unwrap();
        let (road, _) = generate(&RoadSpec::class('C', 40.0, 0.025, 2, 5).unwrap()).unwrap();
        let road = Road::Profile(road);
        let contacts = ["point", "cams"].map(|c| Contact::parse(c).unwrap());
        let plan = Plan {
            model: &doc,
            set: SetRule::Base,
            road: &road,
            speeds_kmh: &[50.0, 80.0],
            contacts: &contacts,
            dt_s: 1e-3,
            segment_m: Some(10.0),
            record: Record::Summary,
            linear: false,
            aw_method: crate::comfort::AwMethod::Sections,
        };
        let (jobs, _) = plan.jobs().unwrap();
        let tracks = plan.wheel_tracks().unwrap();
        for job in &jobs {
            let alone = run(&plan.request(job, None)).unwrap();
            let shared = run(&plan.request(job, Some(&tracks))).unwrap();
            assert_eq!(
                serde_json::to_string(&alone).unwrap(),
                serde_json::to_string(&shared).unwrap()
            );
        }
        // Two tyres on each of the two wheel paths, through each model: filtered once each.
        assert_eq!(tracks.filtered.lock().unwrap().len(), 2 * contacts.len());
        let event = Road::Event(crate::road::Event::parse("half-sine:0.05,1.0").unwrap());
        assert!(Plan { road: &event, ..plan }.wheel_tracks().is_none());
    }
}
