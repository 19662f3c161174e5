//! A ride of a vehicle with nonlinear elements (`dynamics::nonlinear`): the same grid and road
//! input as [`super::grid::drive`], the states from the nonlinear solver, the outputs from them.
//!
//! **Outputs.** The linear output equation is `y = C s + D₀ u + D₁ u̇` with `C`, `D₀`, `D₁` from
//! the output map `y = Cx x + Cv ẋ + Ca ẍ + Du u + Dv u̇` (`StateSpace::from_assembly`), in which
//! `ẍ` is the linear model's acceleration. With the element laws the acceleration is
//! `ẍ = M⁻¹(−Kx − Cẋ + F₀u + F₁u̇) + Σⱼ Gⱼ,ẋ Δfⱼ` (`Gⱼ,ẋ = −M⁻¹dⱼ`, the lower half of the force
//! column), and an element's force is its linear force plus the deviations of its own laws, so
//! `y = C s + D₀ u + D₁ u̇ + H Δf` with `H = Ca G_ẋ + F`, where `F[o, j] = 1` when output `o` is
//! the force of the element that law `j` belongs to. Displacements, velocities and deflections
//! read the state only (`H` = 0 there). `u̇` is the central difference, as in the linear
//! recursion, so a model whose laws stay linear gives the linear outputs.

use super::grid::RoadSteps;
use super::result::{ContactResult, DamperResult, StopResult};
use crate::dynamics::nonlinear::{
    Around, GridPoint, IdleCheck, Law, LinearPath, NonlinearSink, Origin, Role, RunStats, Solver, StateMap, StopSide,
    from_vehicle,
};
use crate::dynamics::{FnInput, InputSource, Method, OutputSink, StateSpace};
use crate::error::Error;
use crate::vehicle::model::Quantity;
use crate::vehicle::{Assembly, Target, Vehicle};
use nalgebra::{DMatrix, DVector, DVectorView};
use std::cell::{OnceCell, RefCell};

/// What a nonlinear ride found beyond its outputs.
pub(super) struct Outcome {
    /// The solver's statistics.
    pub stats: RunStats,
    /// Where each solver element comes from.
    pub origins: Vec<Origin>,
    /// Duration of the run, s (last sample's time).
    pub duration_s: f64,
    /// Each solver element's law, for the results.
    pub laws: Vec<Law>,
    /// Each solver element's largest and smallest force on the grid, N: a stop's force (its
    /// deviation: the linear model has no stop), a damper's held force plus its deviation.
    pub force_range_n: Vec<(f64, f64)>,
    /// Every stop's force on the grid (a magnitude, ≥ 0), in the order of the stops among the
    /// solver elements, when asked for; else empty.
    pub stop_forces_n: Vec<Vec<f64>>,
}

/// Drives `vehicle` over `road(x, wheel)` as [`super::grid::drive`] does, with its nonlinear
/// elements, feeding every step's outputs to `sink` and, with `record_stops`, keeping every
/// stop's force. Starts from equilibrium on the first sample's road heights, on the linear
/// recursion while nothing is active (`dynamics/nonlinear/idle.rs`).
#[allow(clippy::too_many_arguments)]
pub(super) fn drive<R, S>(
    vehicle: &Vehicle,
    asm: &Assembly,
    ss: &StateSpace,
    road: R,
    speed_mps: f64,
    duration_s: f64,
    dt_s: f64,
    record_stops: bool,
    sink: &mut S,
) -> Result<Outcome, Error>
where
    R: Fn(f64, usize) -> f64,
    S: OutputSink + ?Sized,
{
    drive_by(
        vehicle,
        asm,
        ss,
        road,
        speed_mps,
        duration_s,
        dt_s,
        record_stops,
        true,
        sink,
    )
}

/// [`drive`], on the linear path first or (`linear_path = false`, the reference the tests
/// compare it with) on the solver from the start.
#[allow(clippy::too_many_arguments)]
fn drive_by<R, S>(
    vehicle: &Vehicle,
    asm: &Assembly,
    ss: &StateSpace,
    road: R,
    speed_mps: f64,
    duration_s: f64,
    dt_s: f64,
    record_stops: bool,
    linear_path: bool,
    sink: &mut S,
) -> Result<Outcome, Error>
where
    R: Fn(f64, usize) -> f64,
    S: OutputSink + ?Sized,
{
    let (elements, origins) = from_vehicle(vehicle, asm);
    let n = asm.mass.len();
    let ny = ss.n_outputs();
    let mut h = DMatrix::zeros(ny, elements.len());
    for (j, (el, o)) in elements.iter().zip(&origins).enumerate() {
        let g = el.force_column.rows(n, n);
        for (i, out) in vehicle.outputs.iter().enumerate() {
            h[(i, j)] = asm.outputs.on_acceleration.row(i).dot(&g.transpose());
            if out.quantity == Quantity::Force && out.target == Target::Element(o.element) {
                h[(i, j)] += 1.0;
            }
        }
    }
    // A damper's rate δ̇ = (DA)s + (DB₀)u + E u̇ and held damping, to report its force.
    let rates: Vec<Option<Rate>> = elements
        .iter()
        .zip(&origins)
        .map(|(el, o)| {
            (o.role == Role::Damper).then(|| Rate {
                per_input: ss.b0.tr_mul(&el.deflection_per_state),
                per_input_rate: el.deflection_per_input.clone(),
                held_n_s_m: el.held.damping_n_s_m,
            })
        })
        .collect();
    // The rows of the state the outputs read: `C`, then each damper's `(DA)` row.
    let damper_rows: Vec<DVector<f64>> = elements
        .iter()
        .zip(&origins)
        .filter(|(_, o)| o.role == Role::Damper)
        .map(|(el, _)| ss.a.tr_mul(&el.deflection_per_state))
        .collect();
    let mut state_rows = DMatrix::zeros(ny + damper_rows.len(), ss.n_states());
    state_rows.rows_mut(0, ny).copy_from(&ss.c);
    for (r, row) in damper_rows.iter().enumerate() {
        state_rows.set_row(ny + r, &row.transpose());
    }
    let laws: Vec<Law> = elements.iter().map(|e| e.law.clone()).collect();
    let solver = Solver::new(ss, elements, dt_s)?;
    let n_steps = (duration_s / dt_s).ceil() as usize + 1;
    // The solver reads sample k + 1 just after the outputs of sample k read it for the road's
    // central-difference velocity: the block before is kept, so each sample is computed once.
    let steps = RefCell::new(RoadSteps::new(vehicle, &road, speed_mps, dt_s, n_steps));
    let input_at = |k: usize, u: &mut [f64]| steps.borrow_mut().fill(k, u);
    let nu = ss.n_inputs();
    let mut u0 = vec![0.0; nu];
    input_at(0, &mut u0);
    let s0 = ss.equilibrium_state(&u0);
    let mut input = FnInput { n_steps, f: &input_at };
    let mut adapter = Outputs {
        ss,
        h,
        input_at: &input_at,
        n_steps,
        dt_s,
        u: vec![0.0; nu],
        u_prev: vec![0.0; nu],
        u_next: vec![0.0; nu],
        udot: vec![0.0; nu],
        last: None,
        y: DVector::zeros(ny),
        read: vec![0.0; state_rows.nrows()],
        solver: &solver,
        state_rows,
        state_map: OnceCell::new(),
        force_range_n: vec![(f64::NEG_INFINITY, f64::INFINITY); rates.len()],
        stop_sides: origins
            .iter()
            .map(|o| match o.role {
                Role::Stop(side) if record_stops => Some(side),
                _ => None,
            })
            .collect(),
        // One series per kept stop, in the order of `stop_sides`.
        stop_forces_n: origins
            .iter()
            .filter(|o| record_stops && matches!(o.role, Role::Stop(_)))
            .map(|_| Vec::with_capacity(n_steps))
            .collect(),
        rates,
        sink,
    };
    // The linear path first (`dynamics/nonlinear/idle.rs`): the recursion while nothing is
    // active, the solver from the grid point before the first one where something is.
    let mut u1 = vec![0.0; nu];
    input_at(1.min(n_steps - 1), &mut u1);
    let (regimes, idle) = solver.start_regimes(&s0, &u0, &u1);
    let stats = if idle && linear_path {
        let with_rate: Vec<bool> = adapter.rates.iter().map(Option::is_some).collect();
        let path = solver.linear_path(ss, &regimes, &with_rate);
        // Prepared once per core, regimes and step for all the rides that start alike (a
        // study's), as the linear rides' recursions are.
        let prepared = crate::dynamics::RecursionCache::global().get(&path.ss, dt_s, Method::Auto)?;
        let recursion = &prepared.recursion;
        let rated = adapter.rates.iter().any(Option::is_some);
        let mut idle = Idle {
            check: IdleCheck::new(&path),
            path: &path,
            out: &mut adapter,
            finished: false,
            inputs: nu,
            rated,
        };
        // The recursion reads the road itself (each sample once); the solver's blocks are for
        // the solver, should it take over.
        let mut direct = RoadSteps::new(vehicle, &road, speed_mps, dt_s, n_steps);
        match recursion.run_until(&mut direct, &mut idle) {
            None => RunStats::default(),
            Some((0, _)) => solver.run(&s0, &mut input, &mut adapter)?,
            Some((k, s)) => solver.run_from(k - 1, &s, &regimes, &mut input, &mut adapter)?,
        }
    } else {
        solver.run(&s0, &mut input, &mut adapter)?
    };
    Ok(Outcome {
        stats,
        origins,
        duration_s: (n_steps - 1) as f64 * dt_s,
        laws,
        force_range_n: adapter.force_range_n,
        stop_forces_n: adapter.stop_forces_n,
    })
}

/// The linear path's sink: each grid point checked as the solver would check it, then its
/// outputs given on as [`Outputs`] gives the solver's (nothing active: no deviation force, each
/// damper at its held damping times its rate).
struct Idle<'a, 'b, F: Fn(usize, &mut [f64]), S: OutputSink + ?Sized> {
    check: IdleCheck,
    path: &'a LinearPath,
    out: &'a mut Outputs<'b, F, S>,
    finished: bool,
    /// Road heights per sample (wheels).
    inputs: usize,
    /// Whether an element's force on the path is its damping times its rate (else all are 0).
    rated: bool,
}

impl<F: Fn(usize, &mut [f64]), S: OutputSink + ?Sized> OutputSink for Idle<'_, '_, F, S> {
    /// Not what the recursion calls ([`Self::record_on_road`]): the road read again.
    fn record(&mut self, k: usize, y: &[f64]) {
        let (n, input_at) = (self.out.n_steps, self.out.input_at);
        let mut road = [vec![0.0; self.inputs], vec![0.0; self.inputs], vec![0.0; self.inputs]];
        for (r, i) in road.iter_mut().zip([k.saturating_sub(1), k, (k + 1).min(n - 1)]) {
            input_at(i, r);
        }
        self.record_on_road(k, y, [&road[0], &road[1], &road[2]]);
    }

    #[inline]
    fn record_on_road(&mut self, k: usize, y: &[f64], [before, at, after]: [&[f64]; 3]) {
        if self.finished {
            return;
        }
        let out = &mut *self.out;
        let n = out.n_steps;
        // The solver classified the start itself (`Solver::start_regimes`).
        if k > 0 {
            let road = Around {
                before: Some(before),
                at,
                after: (k + 1 < n).then_some(after),
            };
            if !self.check.holds(y, road, out.dt_s) {
                self.finished = true;
                return;
            }
        }
        out.sink.record(k, &y[..self.path.outputs]);
        if k == 0 || self.rated {
            for (j, (rate, range)) in out.rates.iter().zip(&mut out.force_range_n).enumerate() {
                // An element without a rate has no force on the path: its 0 taken once.
                let f = match rate {
                    Some(r) => r.held_n_s_m * self.path.rate(y, j),
                    None if k == 0 => 0.0,
                    None => continue,
                };
                *range = (range.0.max(f), range.1.min(f));
            }
        }
        // A free stop's force, as `Outputs` writes it (a rebound stop's negated: −0).
        let sides = out.stop_sides.iter().flatten();
        for (series, side) in out.stop_forces_n.iter_mut().zip(sides) {
            series.push(match side {
                StopSide::Compression => 0.0,
                StopSide::Rebound => -0.0,
            });
        }
    }

    fn finished(&self) -> bool {
        self.finished
    }
}

/// The deflection rate of a damper law, `δ̇ = (DA)s + (DB₀)u + E u̇`, and its held damping.
struct Rate {
    per_input: DVector<f64>,
    per_input_rate: DVector<f64>,
    held_n_s_m: f64,
}

/// `y = C s + D₀ u + D₁ u̇ + H Δf` at every grid point (module docs), to an output sink, and the
/// range of every element's force.
struct Outputs<'a, F: Fn(usize, &mut [f64]), S: OutputSink + ?Sized> {
    ss: &'a StateSpace,
    h: DMatrix<f64>,
    input_at: &'a F,
    n_steps: usize,
    dt_s: f64,
    u: Vec<f64>,
    u_prev: Vec<f64>,
    u_next: Vec<f64>,
    udot: Vec<f64>,
    /// The step of the last call to `record`.
    last: Option<usize>,
    y: DVector<f64>,
    /// `C` and the dampers' `(DA)` rows, their map for the solver's state (made when the
    /// solver first records: a ride on the linear path to its end needs none) and what they
    /// read at the current point.
    solver: &'a Solver,
    state_rows: DMatrix<f64>,
    state_map: OnceCell<StateMap>,
    read: Vec<f64>,
    rates: Vec<Option<Rate>>,
    force_range_n: Vec<(f64, f64)>,
    /// The side of every solver element that is a stop whose force is kept.
    stop_sides: Vec<Option<StopSide>>,
    stop_forces_n: Vec<Vec<f64>>,
    sink: &'a mut S,
}

impl<F: Fn(usize, &mut [f64]), S: OutputSink + ?Sized> Outputs<'_, F, S> {
    /// The road under the wheels at samples `k − 1`, `k` and `k + 1` (clamped to the ride) in
    /// `u_prev`, `u`, `u_next`, and the central-difference `u̇` in `udot`: shifted by one sample
    /// when `k` follows the last call's, as the solver records in order.
    fn road_around(&mut self, k: usize) {
        let next = (k + 1).min(self.n_steps - 1);
        if k > 0 && self.last == Some(k - 1) {
            std::mem::swap(&mut self.u_prev, &mut self.u);
            std::mem::swap(&mut self.u, &mut self.u_next);
        } else {
            (self.input_at)(k.saturating_sub(1), &mut self.u_prev);
            (self.input_at)(k, &mut self.u);
        }
        (self.input_at)(next, &mut self.u_next);
        self.last = Some(k);
        for ((d, a), b) in self.udot.iter_mut().zip(&self.u_next).zip(&self.u_prev) {
            *d = (a - b) / (2.0 * self.dt_s);
        }
    }
}

impl<F: Fn(usize, &mut [f64]), S: OutputSink + ?Sized> NonlinearSink for Outputs<'_, F, S> {
    #[inline(always)]
    fn record(&mut self, k: usize, at: &GridPoint<'_>) {
        self.road_around(k);
        let deviation_n = at.deviation_n;
        let map = self
            .state_map
            .get_or_init(|| self.solver.state_map(self.state_rows.clone()));
        at.apply(map, &mut self.read);
        let ny = self.y.len();
        self.y.copy_from_slice(&self.read[..ny]);
        let u = DVectorView::from_slice(&self.u, self.u.len());
        let udot = DVectorView::from_slice(&self.udot, self.udot.len());
        // y += D₀u + D₁u̇ + HΔf, column by column (column-major storage), zero forces skipped.
        let y = self.y.as_mut_slice();
        fn column(m: &DMatrix<f64>, i: usize) -> &[f64] {
            &m.as_slice()[i * m.nrows()..(i + 1) * m.nrows()]
        }
        for (i, (&ui, &di)) in self.u.iter().zip(&self.udot).enumerate() {
            for ((yo, a), b) in y.iter_mut().zip(column(&self.ss.d0, i)).zip(column(&self.ss.d1, i)) {
                *yo += a * ui + b * di;
            }
        }
        for (j, &f) in deviation_n.iter().enumerate() {
            if f != 0.0 {
                for (yo, a) in y.iter_mut().zip(column(&self.h, j)) {
                    *yo += a * f;
                }
            }
        }
        self.sink.record(k, y);
        let mut damper = ny;
        for (j, (rate, range)) in self.rates.iter().zip(&mut self.force_range_n).enumerate() {
            let f = match rate {
                Some(r) => {
                    let v = self.read[damper] + r.per_input.dot(&u) + r.per_input_rate.dot(&udot);
                    damper += 1;
                    r.held_n_s_m * v + deviation_n[j]
                }
                None => deviation_n[j],
            };
            *range = (range.0.max(f), range.1.min(f));
        }
        let stops = self
            .stop_sides
            .iter()
            .enumerate()
            .filter_map(|(j, s)| s.map(|s| (j, s)));
        for ((j, side), series) in stops.zip(&mut self.stop_forces_n) {
            // A stop's force is its whole deviation (the linear model has no stop); a rebound
            // stop pulls (negative force), kept as a magnitude.
            series.push(match side {
                StopSide::Compression => deviation_n[j],
                StopSide::Rebound => -deviation_n[j],
            });
        }
    }
}

/// Visits of solver element `j` to `regime` from the located events: `(entries, total time s,
/// longest visit s)`; a visit still on at the end lasts to the end. Elements start in regime 0
/// only when `starts_in` says so (a stop starts free, a tyre on the road).
fn visits(outcome: &Outcome, j: usize, regime: usize, starts_in: bool) -> (usize, f64, f64) {
    let (mut entries, mut total, mut longest) = (0, 0.0f64, 0.0f64);
    let mut since = starts_in.then_some(0.0);
    let mut close = |since: &mut Option<f64>, t: f64| {
        if let Some(t0) = since.take() {
            total += t - t0;
            longest = longest.max(t - t0);
        }
    };
    for e in outcome.stats.events.iter().filter(|e| e.element == j) {
        if e.to == regime && e.from != regime {
            entries += 1;
            since = Some(e.time_s);
        } else if e.from == regime && e.to != regime {
            close(&mut since, e.time_s);
        }
    }
    close(&mut since, outcome.duration_s);
    (entries, total, longest)
}

/// Airborne time, lift-offs and longest flight of wheel `wheel`'s contact, if it has one, from the
/// located events (a flight still on at the end lasts to the end).
pub(super) fn contact_result(outcome: &Outcome, wheel: usize) -> Option<ContactResult> {
    let j = outcome.origins.iter().position(|o| o.role == Role::Contact { wheel })?;
    // Regime 0 of a contact is free (airborne).
    let (lift_offs, airborne_s, longest_flight_s) = visits(outcome, j, 0, false);
    Some(ContactResult {
        airborne_s,
        lift_offs,
        longest_flight_s,
    })
}

/// Every stop's engagements, time engaged and peak force, and every nonlinear damper's peak
/// forces, in the order of the vehicle's elements.
pub(super) fn element_results(vehicle: &Vehicle, outcome: &Outcome) -> (Vec<StopResult>, Vec<DamperResult>) {
    let mut stops = Vec::new();
    let mut dampers = Vec::new();
    for (j, o) in outcome.origins.iter().enumerate() {
        let element = vehicle.elements[o.element].name.clone();
        let (largest, smallest) = outcome.force_range_n[j];
        match (o.role, &outcome.laws[j]) {
            (Role::Stop(side), Law::Stop { clearance_m, .. }) => {
                // Regime 1 of a stop is engaged; a stop is free at static equilibrium.
                let (engagements, engaged_s, _) = visits(outcome, j, 1, false);
                // A rebound stop's force is negative (it pulls the ends together).
                let peak = match side {
                    StopSide::Compression => largest,
                    StopSide::Rebound => -smallest,
                };
                stops.push(StopResult {
                    element,
                    side: match side {
                        StopSide::Compression => "compression",
                        StopSide::Rebound => "rebound",
                    },
                    clearance_m: *clearance_m,
                    engagements,
                    engaged_s,
                    peak_force_n: peak.max(0.0),
                });
            }
            (Role::Damper, _) => dampers.push(DamperResult {
                element,
                peak_compression_force_n: largest.max(0.0),
                peak_rebound_force_n: (-smallest).max(0.0),
            }),
            _ => {}
        }
    }
    (stops, dampers)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::Recorder;

    /// The 12-DOF car with damped tyres (their margins read the road's slope) that lift off and
    /// stops 15 mm away, over 40 m of flat road and then a class D road: at rest on the linear
    /// path, then active on the solver. Its outputs, stop forces and events against the solver
    /// run from the start.
    #[test]
    fn the_linear_path_hands_over_to_the_solver_as_the_solver_would_have_gone_on() {
        let v = crate::dynamics::nonlinear::planar12_with_lift_off_and_stops(true);
        let asm = v.assemble().unwrap();
        let ss = StateSpace::from_assembly(&asm).unwrap();
        let spec = crate::road::synth::RoadSpec::class('D', 200.0, 0.05, 1, 3).unwrap();
        let rough = crate::road::synth::generate(&spec).unwrap().0;
        // Linear interpolation of the rough road, 40 m on.
        let road = |x: f64, _wheel: usize| {
            let t = (x - 40.0) / rough.spacing_m;
            if t <= 0.0 {
                return 0.0;
            }
            let i = (t.floor() as usize).min(rough.left_m.len() - 2);
            let f = t - i as f64;
            rough.left_m[i] * (1.0 - f) + rough.left_m[i + 1] * f
        };
        let (speed, duration, dt) = (25.0, 6.0, 1e-3);
        let run = |linear_path: bool| {
            let mut rec = Recorder::default();
            let outcome = drive_by(&v, &asm, &ss, road, speed, duration, dt, true, linear_path, &mut rec).unwrap();
            (rec.values, outcome)
        };
        let ((a, path), (b, solver)) = (run(true), run(false));
        assert!(!solver.stats.events.is_empty(), "the ride turns active");
        let first = solver.stats.events[0].time_s;
        assert!(first > 1.0, "at rest for the first 40 m: first event at {first} s");
        assert_eq!(path.stats.events.len(), solver.stats.events.len());
        for (p, q) in path.stats.events.iter().zip(&solver.stats.events) {
            assert_eq!((p.element, p.from, p.to), (q.element, q.from, q.to));
            assert!((p.time_s - q.time_s).abs() < 1e-9, "{} against {}", p.time_s, q.time_s);
        }
        for (x, y) in a.iter().zip(&b) {
            let scale = y.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-12);
            let worst = x.iter().zip(y).fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
            assert!(worst / scale < 1e-9, "{worst:e} of {scale:e}");
        }
        for (x, y) in path.stop_forces_n.iter().zip(&solver.stop_forces_n) {
            assert_eq!(x.len(), y.len());
            let worst = x.iter().zip(y).fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
            assert!(worst < 1e-6, "stop force {worst} N");
        }
        assert!(path.stats.active_steps <= solver.stats.active_steps);
    }
}
