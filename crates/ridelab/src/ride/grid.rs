//! The time grid of a ride: per-wheel inputs on uniform steps (each wheel samples the road at its
//! own position, so the wheel-base delay is automatic) driving the exact recursion of
//! [`crate::dynamics::simulate`]; what a grid can represent (modes against the Nyquist frequency,
//! road points and events against the distance per step); and the road of a single-event ride.

use super::request::DEFAULT_DT_S;
use crate::dynamics::{InputSource, OutputSink, Recursion, StateSpace, Summary};
use crate::error::Error;
use crate::road::Event;
use crate::vehicle::Vehicle;

/// How a run is laid out in time.
#[derive(Debug, Clone, Copy)]
pub struct RideSettings {
    /// Speed, km/h (> 0).
    pub speed_kmh: f64,
    /// Simulation step, s.
    pub dt_s: f64,
    /// Flat road ahead of the front wheel before the event, m.
    pub lead_in_m: f64,
    /// Time simulated after the rear wheel leaves the event, s.
    pub settle_s: f64,
}

impl RideSettings {
    /// Defaults for a speed: 1 ms step, 5 m lead-in, 2 s settling.
    pub fn at_speed(speed_kmh: f64) -> Self {
        RideSettings {
            speed_kmh,
            dt_s: DEFAULT_DT_S,
            lead_in_m: 5.0,
            settle_s: 2.0,
        }
    }
}

/// Drives `vehicle` with its front-most wheel starting at road distance 0 for `duration_s` on the
/// steps of `rec` (its state space prepared by [`crate::dynamics::RecursionCache`]), feeding
/// every step's outputs to `sink`. `road(distance_m, wheel)` gives the elevation (m) under the
/// wheel with that index in `vehicle.wheels`.
pub fn drive<R, S>(
    vehicle: &Vehicle,
    rec: &Recursion,
    road: R,
    speed_mps: f64,
    duration_s: f64,
    sink: &mut S,
) -> Result<(), Error>
where
    R: Fn(f64, usize) -> f64,
    S: OutputSink + ?Sized,
{
    if !(speed_mps.is_finite() && speed_mps > 0.0) {
        return Err(Error::InvalidRequest(format!(
            "speed {} km/h must be > 0",
            speed_mps * 3.6
        )));
    }
    if !(duration_s.is_finite() && duration_s > 0.0) {
        return Err(Error::InvalidRequest(format!("duration {duration_s} s must be > 0")));
    }
    let dt_s = rec.dt_s();
    let n_steps = (duration_s / dt_s).ceil() as usize + 1;
    let mut input = RoadSteps::new(vehicle, road, speed_mps, dt_s, n_steps);
    rec.run(&mut input, sink);
    Ok(())
}

/// Steps computed at a time by [`RoadSteps`]: 4 kB of heights per block for two wheels.
const ROAD_BLOCK: usize = 256;

/// The road heights under the wheels at the steps of a ride: at step `k` the front-most wheel is
/// at `(v·Δt)·k` and each wheel its wheel-base offset behind. Computed a block of
/// `ROAD_BLOCK` (256) steps at a time, wheel by wheel (a tight loop the compiler inlines the road
/// into, instead of a call per wheel and step inside the recursion), the block before kept so a
/// reader a few steps behind (the nonlinear solver's outputs) reads each height once. The
/// heights are those of the per-step formula bit for bit.
pub struct RoadSteps<R> {
    road: R,
    offsets_m: Vec<f64>,
    step_m: f64,
    n_steps: usize,
    /// The current block and the one before: its steps `[first, first + len)` (none before
    /// the first is computed) and heights `[wheel][step]`.
    blocks: [(Option<Steps>, Vec<f64>); 2],
}

/// A block's steps: the first and how many.
type Steps = (usize, usize);

impl<R: Fn(f64, usize) -> f64> RoadSteps<R> {
    /// The heights of `n_steps` steps of `dt_s` at `speed_mps` for `vehicle`'s wheels on
    /// `road(distance_m, wheel)`, the front-most wheel starting at distance 0.
    pub fn new(vehicle: &Vehicle, road: R, speed_mps: f64, dt_s: f64, n_steps: usize) -> Self {
        let front = vehicle.wheels.iter().map(|w| w.x_m).fold(f64::NEG_INFINITY, f64::max);
        let offsets_m: Vec<f64> = vehicle.wheels.iter().map(|w| front - w.x_m).collect();
        let room = offsets_m.len() * ROAD_BLOCK;
        RoadSteps {
            road,
            offsets_m,
            step_m: speed_mps * dt_s,
            n_steps,
            blocks: [(None, vec![0.0; room]), (None, vec![0.0; room])],
        }
    }

    /// Computes the block holding step `k` into the older slot, which becomes the current one:
    /// the ride's steps only (the road is not asked beyond the last step, nor `k` refused).
    #[cold]
    fn compute(&mut self, k: usize) {
        let first = k - k % ROAD_BLOCK;
        let len = ROAD_BLOCK.min(self.n_steps.max(k + 1) - first);
        self.blocks.swap(0, 1);
        let (steps, heights) = &mut self.blocks[0];
        *steps = Some((first, len));
        for (wheel, (offset_m, out)) in self
            .offsets_m
            .iter()
            .zip(heights.chunks_exact_mut(ROAD_BLOCK))
            .enumerate()
        {
            for (i, h) in out[..len].iter_mut().enumerate() {
                let x_m = self.step_m * (first + i) as f64;
                *h = (self.road)(x_m - offset_m, wheel);
            }
        }
    }
}

impl<R: Fn(f64, usize) -> f64> InputSource for RoadSteps<R> {
    fn n_steps(&self) -> usize {
        self.n_steps
    }
    #[inline(always)]
    fn fill(&mut self, k: usize, u: &mut [f64]) {
        let block = match self
            .blocks
            .iter()
            .position(|(steps, _)| steps.is_some_and(|(first, len)| k.wrapping_sub(first) < len))
        {
            Some(b) => b,
            None => {
                self.compute(k);
                0
            }
        };
        let heights = &self.blocks[block].1;
        let i = k % ROAD_BLOCK;
        for (ui, wheel) in u.iter_mut().zip(heights.chunks_exact(ROAD_BLOCK)) {
            *ui = wheel[i];
        }
    }
}

/// Keeps the series of selected outputs, evaluates the seats as their samples arrive, sums the
/// outputs of groups (an axle's tyre forces), and keeps summary statistics of every output.
#[derive(Debug, Clone, Default)]
pub struct SelectiveRecorder {
    /// Indices of the outputs whose series are kept.
    pub keep: Vec<usize>,
    /// Kept series, in the order of `keep`.
    pub series: Vec<Vec<f64>>,
    /// Seat outputs evaluated per ISO 2631-1 as they arrive: each output and its evaluation.
    pub streams: crate::comfort::StreamSet,
    /// Groups of outputs summed at every step, with the statistics of their sum.
    pub totals: Vec<Total>,
    /// Statistics of every output.
    pub summary: Summary,
}

/// The sum of some outputs at every step (an axle: its wheels' tyre forces), summarised as
/// [`Summary`] summarises one output.
#[derive(Debug, Clone, Default)]
pub struct Total {
    /// The outputs summed.
    pub outputs: Vec<usize>,
    /// Steps seen.
    pub count: usize,
    /// Sum of the total over the steps.
    pub sum: f64,
    /// Sum of its squares.
    pub sum_sq: f64,
}

impl Total {
    /// The total's standard deviation about its mean (as a tyre force's).
    pub fn std(&self) -> f64 {
        super::summary::std_about_mean(self.sum, self.sum_sq, self.count)
    }
}

impl OutputSink for SelectiveRecorder {
    #[inline]
    fn record(&mut self, k: usize, y: &[f64]) {
        if self.series.len() != self.keep.len() {
            self.series = vec![Vec::new(); self.keep.len()];
        }
        for (s, &i) in self.series.iter_mut().zip(&self.keep) {
            s.push(y[i]);
        }
        self.streams.push(y);
        for t in &mut self.totals {
            let total: f64 = t.outputs.iter().map(|&i| y[i]).sum();
            t.count += 1;
            t.sum += total;
            t.sum_sq += total * total;
        }
        self.summary.record(k, y);
    }
}

/// Bytes a ride holds at its peak: the recorded series (`kept` outputs over `n_steps`), with
/// `exact_seats` the FFT weighting of one seat signal at a time (about six `f64` per step: the
/// padded real and complex spectra), and each wheel's contact-filtered track of `profile_points`.
pub fn memory_estimate_bytes(
    n_steps: f64,
    kept: usize,
    exact_seats: bool,
    wheels: usize,
    profile_points: usize,
) -> f64 {
    let fft = if exact_seats { 6.0 } else { 0.0 };
    8.0 * (n_steps * (kept as f64 + fft) + (wheels * profile_points) as f64)
}

/// Bytes a ride of `vehicle` over `profile` at `speed_kmh` with step `dt_s` holds at its peak
/// when it records its time histories ([`super::Record::Series`]: every output, each seat's
/// weighted signal, each wheel's tyre force), with `exact_seats` the exact weighting of the seats
/// ([`memory_estimate_bytes`]): what a caller holding several such rides at once bounds their
/// sum with (a report's runs, a batch job driven again).
pub fn recorded_ride_bytes(
    vehicle: &Vehicle,
    profile: &crate::road::Profile,
    speed_kmh: f64,
    dt_s: f64,
    exact_seats: bool,
) -> f64 {
    let steps = (profile.length_m() - vehicle.wheelbase_m()).max(0.0) / (speed_kmh / 3.6) / dt_s;
    let seats = vehicle.outputs.iter().filter(|o| o.weighting.is_some()).count();
    let wheels = vehicle.wheels.len();
    memory_estimate_bytes(
        steps,
        vehicle.outputs.len() + seats + wheels,
        exact_seats,
        wheels,
        profile.len(),
    )
}

/// Oscillating modes sampled by fewer than this many steps per period get a warning.
pub const MIN_STEPS_PER_PERIOD: f64 = 10.0;

/// What the time grid of a ride can represent. The recursion is exact for a road that is linear
/// between steps, but a mode faster than the Nyquist frequency `1/(2Δt)` is aliased into every
/// output it drives (a 25 kHz tyre mode at 1 kHz gives a dynamic load coefficient of 195):
/// refused, with the step that would do. A mode with fewer than [`MIN_STEPS_PER_PERIOD`] steps per
/// period, and a road whose points are more than two per step (features shorter than two steps
/// of travel are sampled, not seen: the road is aliased), give warnings naming the step that
/// would do. `fastest_mode_hz` is the highest damped frequency of `ss`
/// ([`crate::dynamics::Prepared::fastest_mode_hz`]).
pub fn sampling_warnings(
    asm: &crate::vehicle::Assembly,
    ss: &StateSpace,
    fastest_mode_hz: f64,
    road_spacing_m: f64,
    speed_kmh: f64,
    dt_s: f64,
) -> Result<Vec<String>, Error> {
    let mut warnings = Vec::new();
    // The eigenvalues alone (no vectors) come prepared with the recursion; the modes, to name the
    // one that is too fast, only when there is one.
    let too_fast = fastest_mode_hz * dt_s * MIN_STEPS_PER_PERIOD > 1.0;
    let modes = if too_fast {
        Some(crate::dynamics::modal_analysis(asm, ss)?)
    } else {
        None
    };
    let fastest = modes.as_ref().and_then(|m| {
        m.modes
            .iter()
            .filter_map(|m| m.damped_hz.map(|f| (f, m)))
            .max_by(|a, b| a.0.total_cmp(&b.0))
    });
    if let Some((f_hz, mode)) = fastest {
        let nyquist_hz = 0.5 / dt_s;
        let good_dt_ms = 1e3 / (MIN_STEPS_PER_PERIOD * f_hz);
        if f_hz >= nyquist_hz {
            return Err(Error::InvalidRequest(format!(
                "the mode at {f_hz:.4} Hz ({}) is above the Nyquist frequency {nyquist_hz:.4} Hz of the {} ms step: its response would be aliased into every output; use --dt-ms {} or less (or check the stiffness and mass values that make it)",
                mode.dominant_dof,
                dt_s * 1e3,
                shown_ms(good_dt_ms)
            )));
        }
        if f_hz * dt_s * MIN_STEPS_PER_PERIOD > 1.0 {
            warnings.push(format!(
                "the mode at {f_hz:.2} Hz ({}) has only {:.1} steps per period at {} ms: peaks are under-read; --dt-ms {} gives {MIN_STEPS_PER_PERIOD}",
                mode.dominant_dof,
                1.0 / (f_hz * dt_s),
                dt_s * 1e3,
                shown_ms(good_dt_ms)
            ));
        }
    }
    let step_m = speed_kmh / 3.6 * dt_s;
    if step_m > 2.0 * road_spacing_m {
        warnings.push(format!(
            "each {} ms step travels {step_m:.4} m at {speed_kmh} km/h, {:.1} road points of {} m: road features shorter than {:.4} m are sampled, not followed; --dt-ms {} follows every point",
            dt_s * 1e3,
            step_m / road_spacing_m,
            road_spacing_m,
            2.0 * step_m,
            shown_ms(road_spacing_m / (speed_kmh / 3.6) * 1e3)
        ));
    }
    Ok(warnings)
}

/// Steps across an event below which it is refused (it falls between steps).
pub const MIN_EVENT_STEPS: f64 = 2.0;
/// Steps across an event below which a warning says its shape is not followed.
pub const GOOD_EVENT_STEPS: f64 = 10.0;

/// Checks that a ride's steps see an event of `event_length_m`: refused when it is crossed in
/// fewer than [`MIN_EVENT_STEPS`] steps (a 0.2 m pothole at 100 km/h with a 10 ms step falls
/// between two steps and reads as a smooth road), a warning below [`GOOD_EVENT_STEPS`].
pub fn check_event_steps(event_length_m: f64, speed_kmh: f64, dt_s: f64) -> Result<Option<String>, Error> {
    // A step has no length: its edge is resolved by the road's spacing, not by the time step.
    if event_length_m <= 0.0 {
        return Ok(None);
    }
    let step_m = speed_kmh / 3.6 * dt_s;
    let steps = event_length_m / step_m;
    let good_dt_ms = event_length_m / GOOD_EVENT_STEPS / (speed_kmh / 3.6) * 1e3;
    if steps < MIN_EVENT_STEPS {
        return Err(Error::InvalidRequest(format!(
            "at {speed_kmh} km/h a {} ms step travels {step_m:.4} m: the {event_length_m} m event is crossed in {steps:.2} steps and would fall between them; use --dt-ms {} or less",
            dt_s * 1e3,
            shown_ms(good_dt_ms)
        )));
    }
    Ok((steps < GOOD_EVENT_STEPS).then(|| {
        format!(
            "at {speed_kmh} km/h the {event_length_m} m event is crossed in {steps:.1} steps of {} ms: its shape is followed coarsely; --dt-ms {} gives {GOOD_EVENT_STEPS}",
            dt_s * 1e3,
            shown_ms(good_dt_ms)
        )
    }))
}

/// A time step in ms with three significant digits.
fn shown_ms(ms: f64) -> String {
    // `Debug`: an exponent for tiny values (a step for 1e6 km/h), plain digits otherwise.
    format!("{:?}", format!("{ms:.3e}").parse::<f64>().unwrap_or(ms))
}

/// The road of a single-event ride as a profile for [`super::run`]: the event on both wheel
/// paths, `lead_in_m` ahead of the front wheel, and enough road after it that the run ends
/// `settle_s` after the rear wheel has left it. Spacing: 1/200 of the event's length, between
/// 1 and 10 mm.
pub fn event_profile(event: &Event, vehicle: &Vehicle, settings: &RideSettings) -> Result<crate::road::Profile, Error> {
    if !(settings.speed_kmh.is_finite() && settings.speed_kmh > 0.0) {
        return Err(Error::InvalidRequest(format!(
            "speed {} km/h must be > 0",
            settings.speed_kmh
        )));
    }
    let wb = vehicle.wheelbase_m();
    let start = wb + settings.lead_in_m;
    let length = start + event.length_m() + wb + settings.settle_s * settings.speed_kmh / 3.6;
    let dx = (event.length_m() / 200.0).clamp(0.001, 0.01);
    let n = crate::limits::profile_points(
        (length / dx).ceil() + 1.0,
        &format!("the road for the event at {} km/h", settings.speed_kmh),
    )?;
    let z: Vec<f64> = (0..n).map(|i| event.height_m(i as f64 * dx - start)).collect();
    crate::road::Profile::pair(0.0, dx, z.clone(), z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

    /// The heights of `RoadSteps` are the per-step formula's bit for bit, for a reader that reads
    /// in order, steps back within and across a block, jumps ahead, and reads the last step; the
    /// road is never asked beyond the ride's last step.
    #[test]
    fn road_steps_are_the_per_step_heights_and_stop_at_the_ride() {
        let v = crate::vehicle::load("planar-12dof-iso5982")
            .unwrap()
            .resolve(&crate::vehicle::SetChoice::Base)
            .unwrap();
        let (speed_mps, dt_s, n_steps) = (25.0, 1e-3, 700);
        let furthest = Cell::new(f64::NEG_INFINITY);
        let road = |x: f64, wheel: usize| {
            furthest.set(furthest.get().max(x));
            (0.7 * x).sin() + wheel as f64
        };
        let front = v.wheels.iter().map(|w| w.x_m).fold(f64::NEG_INFINITY, f64::max);
        let expected = |k: usize| -> Vec<f64> {
            let x = speed_mps * dt_s * k as f64;
            v.wheels
                .iter()
                .enumerate()
                .map(|(i, w)| road(x - (front - w.x_m), i))
                .collect()
        };
        let mut steps = RoadSteps::new(&v, road, speed_mps, dt_s, n_steps);
        let mut u = vec![0.0; v.wheels.len()];
        let order = (0..n_steps).chain([255, 256, 3, 511, 512, 699, 0, 600, 257, 699]);
        for k in order {
            steps.fill(k, &mut u);
            let want = expected(k);
            assert!(u.iter().zip(&want).all(|(a, b)| a.to_bits() == b.to_bits()), "step {k}");
        }
        assert_eq!(
            furthest.get(),
            speed_mps * dt_s * (n_steps - 1) as f64,
            "the road read to the last step only"
        );
    }
}
