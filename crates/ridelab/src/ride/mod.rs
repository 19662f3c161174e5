//! A vehicle driven at constant speed over a road profile.
//!
//! **The grid.** The rear-most wheel starts at the profile's first distance `x₀` and the ride
//! ends when the front-most wheel reaches its last, `x₀ + L`: with wheel base `b` and speed `v`
//! the ride lasts `T = (L − b)/v`, on steps `t_k = k·Δt`. Wheel `i`, `dᵢ` behind the front-most
//! one, is at `x₀ + b − dᵢ + v·t_k` at step `k`: each wheel samples its own wheel path at its
//! own position, so the wheel-base delay needs no special treatment. Between road points the
//! elevation is linear, and the exact first-order-hold recursion of
//! [`crate::dynamics::simulate`] then integrates the linear model without discretisation error
//! for that input ([`grid`] checks what the grid can represent: modes above the Nyquist
//! frequency are refused, coarse sampling is said).
//!
//! **Contact.** Each wheel path is first seen through the tyre contact model
//! ([`crate::road::contact`]): the raw profile, a moving average, or the tandem elliptical cams
//! dimensioned for that tyre's radius, static load and stiffness.
//!
//! **Results** ([`result`]). Seat outputs are evaluated per ISO 2631-1 with the weighting each
//! names, weighted once: as the ride runs by default ([`crate::comfort::Stream`], nothing kept
//! unless the segments or the series need the weighted signal), or from the kept signal with
//! [`crate::comfort::AwMethod::Exact`] ([`crate::comfort::evaluate_weighted`]); tyre-force
//! outputs give the standard deviation of the dynamic force, the dynamic load coefficient and
//! whether contact was lost; wheels at one longitudinal position form an axle whose summed force
//! is summarised the same way (summed as the ride goes); deflection outputs give the working
//! space used. With a segment length, the ride is also cut into road segments
//! (`ride/segments.rs`), each next to the road's IRI over it.
//!
//! One [`Request`] in, one [`Ride`] out: [`run`]. Many speeds and contact models of one model
//! over one road: a [`Plan`] of [`Job`]s, each one request.

pub mod grid;
mod nonlinear;
mod plan;
mod request;
pub mod result;
mod segments;
mod summary;
mod tracks;

pub use grid::{
    GOOD_EVENT_STEPS, MIN_EVENT_STEPS, MIN_STEPS_PER_PERIOD, RideSettings, check_event_steps, drive, event_profile,
    memory_estimate_bytes, recorded_ride_bytes, sampling_warnings,
};
pub use plan::{Job, Plan, Road, SetRule};
pub use request::{DEFAULT_DT_S, Record, Request};
pub use result::{
    AxleResult, ContactResult, DamperResult, OutputStats, Ride, SeatResult, SegmentResult, SegmentSeat, SegmentTyre,
    Series, StopResult, TyreResult, WorkingSpace,
};
pub use tracks::WheelTracks;

use crate::comfort::AwMethod;
use crate::dynamics::StateSpace;
use crate::error::Error;
use crate::road::contact::{Contact, TyreContext};
use crate::road::{Profile, WheelPath};
use crate::vehicle::{Assembly, Vehicle};
use grid::SelectiveRecorder;

/// Drives the request's vehicle over its road (module docs): checks the request, applies the
/// contact model to each wheel path, runs the exact recursion and summarises every output.
pub fn run(request: &Request) -> Result<Ride, Error> {
    let Request {
        vehicle,
        road: profile,
        speed_kmh,
        contact,
        dt_s,
        segment_m,
        record,
        linear,
        aw_method,
        wheel_tracks,
    } = *request;
    request.check()?;
    // Every wheel's tyre force is computed: outputs from `declared` on are the ones added for
    // wheels whose tyre the model declares no force output on (`summary::with_tyre_outputs`).
    let declared = vehicle.outputs.len();
    let vehicle = &*summary::with_tyre_outputs(vehicle);
    let v = speed_kmh / 3.6;
    let wheelbase = vehicle.wheelbase_m();
    let length = profile.length_m();
    let asm = vehicle.assemble()?;
    let ss = StateSpace::from_assembly(&asm)?;
    let nonlinear = vehicle.is_nonlinear() && !linear;
    // The linear recursion, prepared once per state space and step for all rides of a study (a
    // linear ride is one with it); a nonlinear ride has its own solver and needs only the fastest
    // mode.
    let prepared = if nonlinear {
        None
    } else {
        Some(crate::dynamics::RecursionCache::global().get(&ss, dt_s, crate::dynamics::Method::Auto)?)
    };
    let fastest_mode_hz = prepared
        .as_ref()
        .map_or_else(|| crate::dynamics::cache::fastest_mode_hz(&ss), |p| p.fastest_mode_hz);
    let mut warnings = sampling_warnings(&asm, &ss, fastest_mode_hz, profile.spacing_m, speed_kmh, dt_s)?;
    let sides = |p: WheelPath| vehicle.wheels.iter().any(|w| w.path == p);
    if profile.right_m.is_none() && sides(WheelPath::Left) && sides(WheelPath::Right) {
        warnings.push(
            "the road has one wheel path: both sides of the vehicle get the same profile, so there is no roll input"
                .to_string(),
        );
    }
    let tyre_context = |wi: usize| tyre_context(vehicle, &asm, wi);
    let tracks = match wheel_tracks {
        Some(t) if !std::ptr::eq(t.road(), profile) => {
            return Err(Error::InvalidRequest(
                "the ride's shared wheel tracks are of another road than its own".into(),
            ));
        }
        Some(t) => t.of(vehicle, &asm, contact)?,
        None => wheel_inputs(vehicle, &asm, profile, contact)?,
    };
    let duration_s = (length - wheelbase) / v;
    let tyre_outputs = summary::tyre_outputs(vehicle);
    let record_all = record == Record::Series;
    let streamed = aw_method == AwMethod::Sections;
    // Segments and recording need the seats' weighted signals and the tyre forces whole.
    let whole = record_all || segment_m.is_some();
    let seat = |i: usize| vehicle.outputs[i].weighting.is_some();
    let tyre = |i: usize| tyre_outputs.iter().any(|t| t.1 == i);
    // The series kept while driving: every output when recording, the seats for their exact
    // evaluation, the tyre forces for the segments. Streamed seats keep their weighted signal
    // when it is needed whole; axles are summed as the ride goes.
    let keep: Vec<usize> = (0..vehicle.outputs.len())
        .filter(|&i| record_all || (seat(i) && !streamed) || (tyre(i) && whole))
        .collect();
    let n_seats = (0..vehicle.outputs.len()).filter(|&i| seat(i)).count();
    let n_steps = (length - wheelbase) / v / dt_s + 2.0;
    let weighted_kept = if streamed && whole { n_seats } else { 0 };
    let what = format!(
        "ride of {:.1} m at {speed_kmh} km/h with a {} ms step ({n_steps:.3e} steps)",
        length - wheelbase,
        dt_s * 1e3
    );
    crate::limits::ride_steps(n_steps, &what)?;
    let exact_seats = !streamed && n_seats > 0;
    crate::limits::memory(
        memory_estimate_bytes(
            n_steps,
            keep.len() + weighted_kept,
            exact_seats,
            vehicle.wheels.len(),
            profile.len(),
        ),
        &what,
        &if exact_seats {
            format!(
                "use the sections a_w method (--aw-method sections: the exact one keeps every seat's signal); {}",
                crate::limits::RIDE_MEMORY_REMEDY
            )
        } else {
            crate::limits::RIDE_MEMORY_REMEDY.to_string()
        },
    )?;
    let fs = 1.0 / dt_s;
    let streams = if streamed {
        (0..vehicle.outputs.len())
            .filter_map(|i| vehicle.outputs[i].weighting.map(|w| (i, w)))
            .map(|(i, w)| {
                // A kept weighted signal reserved like the series below.
                let mut stream = crate::comfort::Stream::new(fs, &crate::comfort::Options::new(w), whole)?;
                stream.reserve(n_steps.ceil() as usize + 1);
                Ok((i, stream))
            })
            .collect::<Result<Vec<_>, Error>>()?
    } else {
        Vec::new()
    };
    let streams = crate::comfort::StreamSet::new(streams);
    let (axles, totals): (Vec<_>, Vec<_>) = summary::axles(vehicle, &asm.static_tyre_force_n, &tyre_outputs)
        .into_iter()
        .unzip();
    // Each kept series reserved for the whole ride at once (`n_steps` is within a step of the
    // recursion's count), so it is never copied as it grows.
    let mut sink = SelectiveRecorder {
        keep: keep.clone(),
        series: keep
            .iter()
            .map(|_| Vec::with_capacity(n_steps.ceil() as usize + 1))
            .collect(),
        streams,
        totals,
        ..SelectiveRecorder::default()
    };
    let (x0, dx) = (profile.start_m + wheelbase, profile.spacing_m);
    let elevation = |x: f64, wheel: usize| Profile::elevation_at(&tracks[wheel], profile.start_m, dx, x + x0);
    let outcome = if let Some(prepared) = &prepared {
        if vehicle.is_nonlinear() {
            warnings
                .push("the linear model ran (--linear): nonlinear elements are held at their static tangents".into());
        }
        drive(vehicle, &prepared.recursion, elevation, v, duration_s, &mut sink)?;
        None
    } else {
        let outcome = nonlinear::drive(
            vehicle, &asm, &ss, elevation, v, duration_s, dt_s, record_all, &mut sink,
        )?;
        warnings.push(format!(
            "the nonlinear model ran (lift-off, stops, spring tables, bilinear or tabulated dampers): {} events, {} of {} steps \
             active; --linear forces the linear one",
            outcome.stats.events.len(),
            outcome.stats.active_steps,
            sink.summary.count
        ));
        if outcome.stats.unresolved_steps > 0 {
            warnings.push(format!(
                "{} steps had more than {} contact events (chattering) and were not resolved: use a smaller step",
                outcome.stats.unresolved_steps,
                crate::dynamics::nonlinear::MAX_EVENTS_PER_STEP
            ));
        }
        Some(outcome)
    };
    summary::check_finite(vehicle, &sink.summary)?;
    // Each seat weighted once: its evaluation, its segments and its recorded series share the
    // weighted signal.
    let (seats, weighted) = if streamed {
        finish_seats(vehicle, std::mem::take(&mut sink.streams).into_streams())?
    } else {
        let series_of = |i: usize| keep.iter().position(|&k| k == i).map(|p| sink.series[p].as_slice());
        evaluate_seats(vehicle, fs, series_of)?
    };
    let summary = &sink.summary;
    let tyres: Vec<TyreResult> = tyre_outputs
        .iter()
        .map(|&(wi, i)| {
            let cam = contact.cam(&tyre_context(wi)).ok().flatten();
            let mut t = summary::tyre_result(vehicle, summary, declared, (wi, i), asm.static_tyre_force_n[wi], cam);
            t.contact = outcome.as_ref().and_then(|o| nonlinear::contact_result(o, wi));
            if let Some(c) = &t.contact {
                // A tyre that can lift off never pulls (its least total force is 0 up to
                // round-off): it lost contact exactly when it left the road.
                t.lost_contact = c.lift_offs > 0;
            }
            t
        })
        .collect();
    let tyre_series: Vec<(usize, &Vec<f64>)> = tyre_outputs
        .iter()
        .filter_map(|&(wi, oi)| keep.iter().position(|&k| k == oi).map(|p| (wi, &sink.series[p])))
        .collect();
    let axles = summary::axle_results(axles, &sink.totals);
    let working_space = summary::working_space(vehicle, summary);
    let (stops, dampers) = outcome
        .as_ref()
        .map(|o| nonlinear::element_results(vehicle, o))
        .unwrap_or_default();
    let segments = match segment_m {
        None => Vec::new(),
        Some(seg) => {
            let road = crate::roughness::iri::roughness(profile, seg)?.0;
            let seat_series: Vec<(&str, &[f64])> = seats
                .iter()
                .zip(&weighted)
                .map(|(s, w)| (s.name.as_str(), w.as_slice()))
                .collect();
            let force_series: Vec<(&str, &[f64])> = tyres
                .iter()
                .zip(&tyre_series)
                .map(|(t, (_, s))| (t.wheel.as_str(), s.as_slice()))
                .collect();
            let track = segments::Track {
                start_m: profile.start_m,
                length_m: length,
                // The middle of the wheel base is at start + b/2 + v·Δt·k.
                mid0_m: profile.start_m + wheelbase / 2.0,
                step_m: v * dt_s,
            };
            segments::cut(&track, seg, &seat_series, &force_series, &road)
        }
    };
    let outputs = summary::output_stats(vehicle, summary, declared);
    let series = if record_all {
        let tyre_forces_n = tyre_series.iter().map(|(_, s)| s.to_vec()).collect();
        let mut all = std::mem::take(&mut sink.series);
        // Recording keeps every output in order: the model's own come first.
        all.truncate(declared);
        Some(Series {
            dt_s,
            outputs: all,
            weighted_seats_m_s2: weighted,
            tyre_forces_n,
            stop_forces_n: outcome.map(|o| o.stop_forces_n).unwrap_or_default(),
        })
    } else {
        None
    };
    Ok(Ride {
        speed_kmh,
        set: vehicle.set.clone(),
        contact,
        road_length_m: length,
        duration_s,
        dt_s,
        nonlinear,
        warnings,
        seats,
        tyres,
        axles,
        working_space,
        outputs,
        segments,
        stops,
        dampers,
        series,
    })
}

impl Request<'_> {
    /// The checks of [`run`] that need no computation: a segment length, speed and step > 0, and
    /// a road longer than the wheel base plus ten steps.
    fn check(&self) -> Result<(), Error> {
        if let Some(seg) = self.segment_m
            && !(seg.is_finite() && seg > 0.0)
        {
            return Err(Error::InvalidRequest(format!("segment length {seg} m must be > 0")));
        }
        let speed_kmh = self.speed_kmh;
        if !(speed_kmh.is_finite() && speed_kmh > 0.0) {
            return Err(Error::InvalidRequest(format!("speed {speed_kmh} km/h must be > 0")));
        }
        let dt_s = self.dt_s;
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return Err(Error::InvalidRequest(format!("time step {dt_s} s must be > 0")));
        }
        let wheelbase = self.vehicle.wheelbase_m();
        let length = self.road.length_m();
        if length <= wheelbase + speed_kmh / 3.6 * dt_s * 10.0 {
            return Err(Error::InvalidRequest(format!(
                "road of {length:.2} m is shorter than the wheel base {wheelbase:.2} m plus ten steps: nothing to drive over"
            )));
        }
        Ok(())
    }
}

/// What the contact model needs to know about wheel `wi`'s tyre: its radius, static load and
/// stiffness.
fn tyre_context(vehicle: &Vehicle, asm: &Assembly, wi: usize) -> TyreContext {
    TyreContext {
        unloaded_radius_m: vehicle.wheels[wi].unloaded_radius_m,
        static_load_n: asm.static_tyre_force_n[wi],
        stiffness_n_m: vehicle.elements[vehicle.wheels[wi].tyre].stiffness_n_m,
    }
}

/// Each wheel's input: its wheel path of `profile` through the contact model, dimensioned for its
/// tyre, on the profile's spacing (m).
fn wheel_inputs(
    vehicle: &Vehicle,
    asm: &Assembly,
    profile: &Profile,
    contact: Contact,
) -> Result<Vec<std::sync::Arc<[f64]>>, Error> {
    vehicle
        .wheels
        .iter()
        .enumerate()
        .map(|(wi, w)| Ok(tracks::filter(profile, w, contact, &tyre_context(vehicle, asm, wi))?.into()))
        .collect()
}

/// The streamed ISO 2631-1 evaluation of every seat output, `streams` in the order of the
/// outputs, and each seat's weighted signal when it was kept (else empty). A ride's outputs start
/// in static equilibrium and exclude gravity: a seat's mean is its motion (`Δv/T`), not an
/// offset, and is weighted with the rest (`comfort::Stream::finish_with_mean`).
fn finish_seats(
    vehicle: &Vehicle,
    streams: Vec<(usize, crate::comfort::Stream)>,
) -> Result<(Vec<SeatResult>, Vec<Vec<f64>>), Error> {
    let mut seats = Vec::new();
    let mut weighted = Vec::new();
    for (i, stream) in streams {
        let (comfort, signal) = stream.finish_with_mean()?;
        seats.push(SeatResult {
            name: vehicle.outputs[i].name.clone(),
            comfort,
        });
        weighted.push(signal.unwrap_or_default());
    }
    Ok((seats, weighted))
}

/// ISO 2631-1 evaluation of every seat output (an output with a weighting) from its recorded
/// series (`series_of(output)`, m/s² at `fs_hz`), and each seat's weighted signal, weighted once.
fn evaluate_seats<'s>(
    vehicle: &Vehicle,
    fs_hz: f64,
    series_of: impl Fn(usize) -> Option<&'s [f64]>,
) -> Result<(Vec<SeatResult>, Vec<Vec<f64>>), Error> {
    let mut seats = Vec::new();
    let mut weighted = Vec::new();
    for (i, o) in vehicle.outputs.iter().enumerate() {
        let (Some(w), Some(s)) = (o.weighting, series_of(i)) else {
            continue;
        };
        let (comfort, signal) = crate::comfort::evaluate_weighted(s, fs_hz, &crate::comfort::Options::new(w))?;
        seats.push(SeatResult {
            name: o.name.clone(),
            comfort,
        });
        weighted.push(signal);
    }
    Ok((seats, weighted))
}
