//! The nonlinear solver's linear path: while every element is in a linear regime (`Δf = 0`:
//! a tyre on the road, a stop free, a table on its segment through static equilibrium) the
//! model *is* its linear core `ṡ = As + B₀u + B₁u̇`, which the linear recursion
//! (`dynamics/simulate.rs`, exact for the first-order hold as the solver's steps are) advances at
//! a fraction of the solver's cost. So a ride starts on the recursion and checks at every grid
//! point what the solver checks there: each element's margin at the deflection and rate the step
//! reaching the point ends on (the rate at that step's road slope `(u_k − u_{k−1})/h`), then the
//! margins of the elements whose rate reads the road at the next step's slope
//! (`Solver::flagged_into`, `Solver::grid_point_switches_of`). At the first grid point where a
//! margin is spent, the recursion stops and the solver goes on from the grid point before, in
//! the state the recursion reached there ([`super::Solver::run_from`]): that step is the one in
//! which the solver itself locates the event. A ride in which nothing leaves its linear range
//! never leaves the recursion.
//!
//! **The margins as outputs.** In a fixed regime a margin is the smallest or the largest of a few
//! pieces affine in the deflection and its rate ([`super::Law::margin_pieces`]),
//! `a + b(δ₀ + e) + c δ̇` with `e = D s + E u` and `δ̇ = (DA) s + (DB₀) u + E u̇`; so each piece is
//! an output of the recursion, row `b[D | E | 0] + c[DA | DB₀ | E]` (state, road, road slope)
//! plus the constant `a + bδ₀`. Rows equal up to a factor (a strut's bump and rebound stops read
//! its deflection with opposite signs; a tyre's penetration is its force output over its
//! stiffness) are one output, scaled, and a model's own output is reused (to [`SAME_ROW`]): the
//! recursion carries as few extra outputs as the margins need, which is what an idle ride costs
//! over the linear one. Where a margin is the *largest* of its pieces (a free stop or a lifted
//! tyre: free while either its penetration or its force says so) the path reads only one piece,
//! the penetration — a lower bound of the margin — and ends where that is spent: a stop the
//! strut reaches but does not press ends the path a little early and the solver goes on from
//! there, exact as ever, never the other way round. The recursion's road slope is the
//! central difference; a piece at a one-sided slope `u̇±` adds `c E (u̇± − u̇_c)`. A margin that
//! would switch to a regime of the same deviation (the solver's silent switch) ends the path too:
//! the solver takes it from there.
//!
//! The recursion and the solver are exact for the same core and agree to rounding; a margin
//! evaluated in another order of the same sums can differ in its last digits. So the solver takes
//! over in the regimes the path held, not classifying them again: a margin the path found unspent
//! by a rounding is then spent at the solver's first step end, and the solver locates that event
//! (near the step's start) rather than starting in the other regime without one (tests: a ride
//! that turns active after a stretch of rest against the solver run from the start — every event
//! and output within 1e-9).
//!
//! Seen and left: at rest on a road whose first height is far from zero, the state holds that
//! height and a rate-bounded margin (a damper table's breakpoint at zero rate) reads rounding
//! noise of either sign, so the path ends at once and the solver chatters as it would from the
//! start; running both relative to the starting equilibrium would make rest exactly zero.

use super::{GridPoint, NonlinearSink, Pieces, RunStats, Solver};
use crate::dynamics::simulate::InputSource;
use crate::dynamics::statespace::StateSpace;
use crate::error::Error;
use crate::signal::{larger, smaller};
use nalgebra::{DMatrix, DVector};

/// One affine piece of an element's margin: `constant + scale·y[row]` at the central slope,
/// plus `rate·(u̇± − u̇_c)` at a one-sided one (`rate = cE`, empty when zero).
#[derive(Debug, Clone)]
struct Piece {
    row: usize,
    scale: f64,
    constant: f64,
    rate: Vec<f64>,
}

/// The linear core with the elements' margin pieces (and the rates asked for) as extra
/// outputs, for the regimes the ride starts in.
#[derive(Debug, Clone)]
pub struct LinearPath {
    /// The core: the model's outputs, then the rows the margins and rates read that are not
    /// among them.
    pub ss: StateSpace,
    /// The model's own outputs (the first rows).
    pub outputs: usize,
    /// Each element's margin: how its pieces combine, and the pieces.
    margins: Vec<(Pieces, Vec<Piece>)>,
    /// Each element's rate, when asked for: its output (none: the rate is zero) and factor.
    rate_row: Vec<Option<(Option<usize>, f64)>>,
}

impl LinearPath {
    /// Element `j`'s rate `δ̇` at the central road slope among the outputs `y` (asked for when
    /// the path was made).
    pub fn rate(&self, y: &[f64], j: usize) -> f64 {
        match self.rate_row[j] {
            None => f64::NAN,
            Some((None, _)) => 0.0,
            Some((Some(r), scale)) => scale * y[r],
        }
    }
}

/// `[state | road | road slope]` rows of the recursion's outputs, kept distinct up to a factor:
/// first the model's own outputs, then the rows the path adds.
struct Rows {
    /// Each row divided by its first non-zero entry (`None`: a zero row), and that entry: the
    /// recursion's output is the unit row for an added row, the row itself for a model's.
    units: Vec<Option<(Vec<f64>, f64)>>,
    /// How many of them are the model's own outputs.
    own: usize,
}

/// Rows equal to this relative difference (entry by entry, of rows scaled to a leading 1) are
/// one row: a margin read from a model's own output (a tyre's deflection from its force, `k`
/// times it) differs from the margin's own row by the roundings of that scaling, which the
/// path's handover to the solver absorbs as it absorbs the solver's own (module docs).
const SAME_ROW: f64 = 1e-12;

impl Rows {
    /// The model's outputs `[C | D₀ | D₁]` of `ss`, as rows the path's may reuse.
    fn of_outputs(ss: &StateSpace) -> Self {
        let units = (0..ss.n_outputs())
            .map(|o| {
                let row: Vec<f64> =
                    ss.c.row(o)
                        .iter()
                        .chain(ss.d0.row(o).iter())
                        .chain(ss.d1.row(o).iter())
                        .copied()
                        .collect();
                Self::unit(&row)
            })
            .collect();
        Rows {
            units,
            own: ss.n_outputs(),
        }
    }

    fn unit(row: &[f64]) -> Option<(Vec<f64>, f64)> {
        let &lead = row.iter().find(|x| **x != 0.0)?;
        Some((row.iter().map(|x| x / lead).collect(), lead))
    }

    /// The output holding `row` up to a factor, and the factor (output `None` for a zero row).
    fn place(&mut self, row: Vec<f64>) -> (Option<usize>, f64) {
        let Some((unit, lead)) = Self::unit(&row) else {
            return (None, 0.0);
        };
        let same = |r: &(Vec<f64>, f64)| {
            r.0.iter()
                .zip(&unit)
                .all(|(a, b)| (a - b).abs() <= SAME_ROW * a.abs().max(b.abs()).max(1.0))
        };
        match self.units.iter().position(|r| r.as_ref().is_some_and(same)) {
            Some(i) if i < self.own => (Some(i), lead / self.units[i].as_ref().map_or(1.0, |r| r.1)),
            Some(i) => (Some(i), lead),
            None => {
                self.units.push(Some((unit, 1.0)));
                (Some(self.units.len() - 1), lead)
            }
        }
    }

    /// `row` as an output of its own, as it is (not divided by its lead).
    fn add(&mut self, row: Vec<f64>) -> (Option<usize>, f64) {
        self.units.push(Some((row, 1.0)));
        (Some(self.units.len() - 1), 1.0)
    }

    /// The rows added to the model's outputs.
    fn added(&self) -> impl Iterator<Item = &Vec<f64>> {
        self.units[self.own..]
            .iter()
            .map(|r| &r.as_ref().expect("added rows are non-zero").0)
    }
}

impl Solver {
    /// The regimes the solver starts in from state `s0` on the road heights `u0`, `u1` of the
    /// first two samples (as [`Solver::run`] classifies them), and whether all are linear.
    pub fn start_regimes(&self, s0: &DVector<f64>, u0: &[f64], u1: &[f64]) -> (Vec<usize>, bool) {
        let ne = self.elements.len();
        let udot: Vec<f64> = u1.iter().zip(u0).map(|(b, a)| (b - a) / self.dt_s).collect();
        let (mut e, mut v) = (DVector::zeros(ne), DVector::zeros(ne));
        self.project(
            s0,
            &DVector::from_column_slice(u0),
            &DVector::from_column_slice(&udot),
            &mut e,
            &mut v,
        );
        let regimes: Vec<usize> = self
            .elements
            .iter()
            .enumerate()
            .map(|(j, el)| el.law.classify(el.static_deflection_m + e[j], v[j]))
            .collect();
        let linear = self.all_linear(&regimes);
        (regimes, linear)
    }

    /// The linear core `ss` of this solver with the margin pieces of every element in
    /// `regimes` appended to its outputs, and the rates of the elements `with_rate` (module
    /// docs).
    pub fn linear_path(&self, ss: &StateSpace, regimes: &[usize], with_rate: &[bool]) -> LinearPath {
        let (ns, nu) = (ss.n_states(), ss.n_inputs());
        let mut rows = Rows::of_outputs(ss);
        let row_of = |j: usize, b: f64, c: f64| -> Vec<f64> {
            let mut r = Vec::with_capacity(ns + 2 * nu);
            r.extend((0..ns).map(|i| b * self.d[(j, i)] + c * self.dv[(j, i)]));
            r.extend((0..nu).map(|i| b * self.e[(j, i)] + c * self.dvu[(j, i)]));
            r.extend((0..nu).map(|i| c * self.e[(j, i)]));
            r
        };
        let mut margins = Vec::new();
        for (j, el) in self.elements.iter().enumerate() {
            let (combine, mut pieces) = el.law.margin_pieces(regimes[j]);
            // The largest of several pieces is at least any one of them: the path reads one
            // (the first that does not read the rate: a free stop's or tyre's penetration), a
            // lower bound of the margin, and ends where it is spent (module docs).
            if combine == Pieces::Most && pieces.len() > 1 {
                let first = pieces.iter().position(|p| p.2 == 0.0).unwrap_or(0);
                pieces = vec![pieces[first]];
            }
            let mut out: Vec<Piece> = Vec::new();
            for (a, b, c) in pieces {
                let (row, scale) = rows.place(row_of(j, b, c));
                let rate: Vec<f64> = (0..nu).map(|i| c * self.e[(j, i)]).collect();
                let piece = Piece {
                    row: row.unwrap_or(usize::MAX),
                    scale,
                    constant: a + b * el.static_deflection_m,
                    rate: if rate.iter().any(|x| *x != 0.0) {
                        rate
                    } else {
                        Vec::new()
                    },
                };
                // Equal pieces (a tyre without damping: its penetration and its force) once.
                let equal = |p: &Piece| {
                    (p.row, p.scale.to_bits(), p.constant.to_bits())
                        == (piece.row, piece.scale.to_bits(), piece.constant.to_bits())
                        && p.rate == piece.rate
                };
                if !out.iter().any(equal) {
                    out.push(piece);
                }
            }
            margins.push(if out.len() > 1 {
                (combine, out)
            } else {
                (Pieces::Least, out)
            });
        }
        // Each rate asked for is an output row of its own, as it is (a damper's force on the
        // path is its damping times exactly this output, as before rows were shared).
        let rate_row: Vec<Option<(Option<usize>, f64)>> = (0..self.elements.len())
            .map(|j| {
                let asked = with_rate.get(j).copied().unwrap_or(false);
                asked.then(|| rows.add(row_of(j, 0.0, 1.0)))
            })
            .collect();
        let all: Vec<&Vec<f64>> = rows.added().collect();
        let ny = ss.n_outputs();
        let total = ny + all.len();
        let stack = |own: &DMatrix<f64>, from: usize, width: usize| {
            let mut m = DMatrix::zeros(total, width);
            m.rows_mut(0, ny).copy_from(own);
            for (i, r) in all.iter().enumerate() {
                for c in 0..width {
                    m[(ny + i, c)] = r[from + c];
                }
            }
            m
        };
        let mut ext = ss.clone();
        ext.c = stack(&ss.c, 0, ns);
        ext.d0 = stack(&ss.d0, ns, nu);
        ext.d1 = stack(&ss.d1, ns + nu, nu);
        ext.output_names
            .extend((0..all.len()).map(|i| format!("element row {i}")));
        LinearPath {
            ss: ext,
            outputs: ny,
            margins,
            rate_row,
        }
    }
}

/// The road around grid point `k`: heights at `k − 1`, `k`, `k + 1`, clamped to the ride (as
/// the recursion takes them), and whether the neighbours exist.
#[derive(Debug, Clone, Copy)]
pub struct Around<'a> {
    /// Heights at `k − 1` (none at the first point).
    pub before: Option<&'a [f64]>,
    /// Heights at `k`.
    pub at: &'a [f64],
    /// Heights at `k + 1` (none at the last point).
    pub after: Option<&'a [f64]>,
}

/// The solver's checks at each grid point of the linear path, on the pieces laid out flat.
#[derive(Debug, Clone)]
pub struct IdleCheck {
    /// Per piece: constant, scale and output row (`usize::MAX`: none).
    constant: Vec<f64>,
    scale: Vec<f64>,
    row: Vec<usize>,
    /// Per element: its pieces `[first, end)` and whether their largest is the margin.
    elements: Vec<(usize, usize, bool)>,
    /// The pieces whose value reads the road's slope, with `cE` (`nu` each), and the elements
    /// they belong to.
    rate_pieces: Vec<usize>,
    rate: Vec<f64>,
    rate_elements: Vec<usize>,
    /// Each piece's value at the central slope, then at a one-sided one; the central values of
    /// the pieces that read the slope.
    value: Vec<f64>,
    central: Vec<f64>,
    /// The road's slope change `u̇± − u̇_c` at each side.
    before: Vec<f64>,
    after: Vec<f64>,
    /// When every element's margin is one piece that does not read the slope (an idle ride's
    /// usual case): the bounds they put on the outputs, checked in one pass.
    single: Option<Bounds>,
}

/// Margins that are one piece each, `c + s·y[r] ≥ 0`, as the bounds `lo[r] ≤ y[r] ≤ hi[r]` on
/// the outputs they read, with the same verdict for every output value.
///
/// For `s > 0` the computed margin `fl(c + fl(s·y))` is non-decreasing in `y` (each rounding
/// is monotone), so the outputs where it is below zero are all those below one float: `lo`, the
/// least `y` at which the margin holds, found from `−c/s` by steps of one ulp. For `s < 0` it
/// is non-increasing and `hi` the largest. A constant margin (`s = 0`) that holds is left
/// out; a negative or NaN constant, or an infinite scale, has no bounds with its verdict (it is
/// spent at finite outputs and not at infinite ones): such margins are checked one by one.
/// Several margins on one output (a strut's two
/// stops) intersect; an output no margin reads is bounded by `±∞`. A NaN output is within its
/// bounds, as `c + s·NaN < 0` is false. A grid point is then checked by two comparisons per
/// output and no branch (the compiler's vector lanes along the outputs), where the margins
/// took a product, a sum and a comparison each, read through their outputs' indices.
#[derive(Debug, Clone)]
struct Bounds {
    lo: Vec<f64>,
    hi: Vec<f64>,
}

/// Ulps searched from `−c/s` for a margin's bound (the quotient is within a few ulps of it).
const BOUND_ULPS: usize = 64;

impl Bounds {
    /// The bounds of `margins` `(c, s, r)` on `outputs` outputs; `None` when a bound is not
    /// found within [`BOUND_ULPS`] of `−c/s` (a margin whose quotient overflows or vanishes:
    /// the margins are then checked one by one).
    fn new(margins: &[(f64, f64, usize)], outputs: usize) -> Option<Self> {
        let mut b = Bounds {
            lo: vec![f64::NEG_INFINITY; outputs],
            hi: vec![f64::INFINITY; outputs],
        };
        for &(c, s, r) in margins {
            let holds = |y: f64| c + s * y >= 0.0;
            if s == 0.0 {
                // A constant: never spent when `c ≥ 0` (`c + 0·(±∞)` is NaN, not below zero:
                // left out). A negative one is spent at every finite output but not at `±∞`,
                // which no bounds can say: checked one by one.
                if c < 0.0 || c.is_nan() {
                    return None;
                }
                continue;
            }
            if !s.is_finite() {
                // `∞·0` is NaN: the margin is not monotone in the output.
                return None;
            }
            // Towards the side where the margin holds: up for `s > 0`, down for `s < 0`.
            let step = |y: f64, up: bool| if up { y.next_up() } else { y.next_down() };
            let toward = |y: f64| step(y, s > 0.0);
            let away = |y: f64| step(y, s < 0.0);
            let mut y = -c / s;
            if !y.is_finite() {
                return None;
            }
            let mut steps = 0;
            while !holds(y) {
                y = toward(y);
                steps += 1;
                if steps > BOUND_ULPS {
                    return None;
                }
            }
            while holds(away(y)) {
                y = away(y);
                steps += 1;
                if steps > BOUND_ULPS {
                    return None;
                }
            }
            if s > 0.0 {
                b.lo[r] = b.lo[r].max(y);
            } else {
                b.hi[r] = b.hi[r].min(y);
            }
        }
        Some(b)
    }

    /// Whether an output is out of its bounds: a margin spent at the outputs `y`.
    #[inline(always)]
    fn spent(&self, y: &[f64]) -> bool {
        // Every output the bounds cover (fewer outputs: the caller's fault, never a margin
        // passed over).
        let y = &y[..self.lo.len()];
        let mut out = false;
        for ((y, lo), hi) in y.iter().zip(&self.lo).zip(&self.hi) {
            out |= (*y < *lo) | (*y > *hi);
        }
        out
    }
}

impl IdleCheck {
    /// The checks on the outputs of `path`.
    pub fn new(path: &LinearPath) -> Self {
        let nu = path.ss.n_inputs();
        let mut c = IdleCheck {
            constant: Vec::new(),
            scale: Vec::new(),
            row: Vec::new(),
            elements: Vec::new(),
            rate_pieces: Vec::new(),
            rate: Vec::new(),
            rate_elements: Vec::new(),
            value: Vec::new(),
            central: Vec::new(),
            before: vec![0.0; nu],
            after: vec![0.0; nu],
            single: None,
        };
        for (j, (combine, pieces)) in path.margins.iter().enumerate() {
            let first = c.constant.len();
            for p in pieces {
                if !p.rate.is_empty() {
                    c.rate_pieces.push(c.constant.len());
                    c.rate.extend_from_slice(&p.rate);
                    if c.rate_elements.last() != Some(&j) {
                        c.rate_elements.push(j);
                    }
                }
                c.constant.push(p.constant);
                c.scale.push(p.scale);
                c.row.push(p.row);
            }
            c.elements.push((first, c.constant.len(), *combine == Pieces::Most));
        }
        c.value = vec![0.0; c.constant.len()];
        let one_each = c.elements.iter().all(|&(first, end, _)| end - first <= 1);
        if one_each && c.rate_pieces.is_empty() {
            let margins: Vec<(f64, f64, usize)> = c
                .elements
                .iter()
                .filter(|&&(first, end, _)| end > first)
                .filter(|&&(first, _, _)| c.row[first] != usize::MAX || c.constant[first] < 0.0)
                .map(|&(first, _, _)| match c.row[first] {
                    // A constant piece: its sign, read from any output.
                    usize::MAX => (c.constant[first], 0.0, 0),
                    r => (c.constant[first], c.scale[first], r),
                })
                .collect();
            c.single = Bounds::new(&margins, path.ss.n_outputs());
        }
        c.central = vec![0.0; c.rate_pieces.len()];
        c
    }

    /// Element `j`'s margin from the pieces' values.
    #[inline(always)]
    fn margin(&self, j: usize) -> f64 {
        let (first, end, most) = self.elements[j];
        let v = &self.value[first..end];
        // As `f64::max`/`min` (a NaN piece is passed over) without their NaN test.
        if most {
            v.iter().fold(f64::NEG_INFINITY, |m, x| larger(m, *x))
        } else {
            v.iter().fold(f64::INFINITY, |m, x| smaller(m, *x))
        }
    }

    /// The values of the pieces that read the road's slope at the slope change after the grid
    /// point (`after`) or before it, from their central values.
    #[inline(always)]
    fn at_slope(&mut self, after: bool) {
        let nu = self.before.len();
        let change = if after { &self.after } else { &self.before };
        for (i, &p) in self.rate_pieces.iter().enumerate() {
            let mut x = self.central[i];
            for (r, d) in self.rate[i * nu..(i + 1) * nu].iter().zip(change) {
                x += r * d;
            }
            self.value[p] = x;
        }
    }

    /// Whether grid point `k ≥ 1` of the linear path is also the solver's: no margin spent at
    /// the outputs `y` of `path.ss` there. False ends the path: the solver goes on from grid
    /// point `k − 1`.
    #[inline]
    pub fn holds(&mut self, y: &[f64], road: Around<'_>, dt_s: f64) -> bool {
        if let Some(single) = &self.single {
            // Every margin one piece at the central slope: its bounds, the same verdict.
            return !single.spent(y);
        }
        // The slopes' changes only for pieces that read them (three divisions a wheel).
        if !self.rate_pieces.is_empty() {
            let prev = road.before.unwrap_or(road.at);
            let next = road.after.unwrap_or(road.at);
            for i in 0..self.before.len() {
                let central = (next[i] - prev[i]) / (2.0 * dt_s);
                self.before[i] = (road.at[i] - prev[i]) / dt_s - central;
                self.after[i] = (next[i] - road.at[i]) / dt_s - central;
            }
        }
        for (((v, c), s), &r) in self
            .value
            .iter_mut()
            .zip(&self.constant)
            .zip(&self.scale)
            .zip(&self.row)
        {
            *v = if r == usize::MAX { *c } else { c + s * y[r] };
        }
        if !self.rate_pieces.is_empty() {
            for (c, &p) in self.central.iter_mut().zip(&self.rate_pieces) {
                *c = self.value[p];
            }
            // The end of the step reaching the point, at that step's slope.
            self.at_slope(false);
        }
        if (0..self.elements.len()).any(|j| self.margin(j) < 0.0) {
            return false;
        }
        // The next step's slope, for the elements whose rate reads the road.
        if road.after.is_some() && !self.rate_pieces.is_empty() {
            self.at_slope(true);
            if self.rate_elements.iter().any(|&j| self.margin(j) < 0.0) {
                return false;
            }
        }
        true
    }
}

/// The steps of an input from step `k0` on.
struct From<'a, I: ?Sized> {
    k0: usize,
    inner: &'a mut I,
}

impl<I: InputSource + ?Sized> InputSource for From<'_, I> {
    fn n_steps(&self) -> usize {
        self.inner.n_steps().saturating_sub(self.k0)
    }
    fn fill(&mut self, k: usize, u: &mut [f64]) {
        self.inner.fill(self.k0 + k, u)
    }
}

/// A sink that receives a run from grid point `k0` as steps `k0 + 1 …` (grid point `k0` was
/// recorded before).
struct After<'a, S: ?Sized> {
    k0: usize,
    inner: &'a mut S,
}

impl<S: NonlinearSink + ?Sized> NonlinearSink for After<'_, S> {
    #[inline(always)]
    fn record(&mut self, k: usize, at: &GridPoint<'_>) {
        if k > 0 {
            self.inner.record(self.k0 + k, at);
        }
    }
}

impl Solver {
    /// Goes on from grid point `k0` in the physical state `s`, the elements in `regimes` (those
    /// the linear path held, not classified again: a margin the path found unspent by a
    /// rounding is then the solver's event to locate, not lost), over the input's steps from
    /// `k0`: the sink receives steps `k0 + 1 …` (not `k0`), the events carry their times from the
    /// input's start.
    pub fn run_from<I: InputSource + ?Sized, S: NonlinearSink + ?Sized>(
        &self,
        k0: usize,
        s: &DVector<f64>,
        regimes: &[usize],
        input: &mut I,
        sink: &mut S,
    ) -> Result<RunStats, Error> {
        let mut stats = self.run_in(
            s,
            Some(regimes),
            &mut From { k0, inner: input },
            &mut After { k0, inner: sink },
        )?;
        let t0 = k0 as f64 * self.dt_s;
        for e in &mut stats.events {
            e.time_s += t0;
        }
        Ok(stats)
    }
}

/// The 12-DOF car of the nonlinear tests: tyres that lift off (damped, 300 N·s/m, or not) and
/// bump and rebound stops 15 mm from static equilibrium (2e5 N/m, 500 N·s/m) on both struts.
#[cfg(test)]
pub(crate) fn planar12_with_lift_off_and_stops(damped_tyres: bool) -> crate::vehicle::Vehicle {
    let tyre_damping = if damped_tyres { "damping_n_s_m = 300.0\n" } else { "" };
    let mut text = crate::vehicle::BUILT_IN
        .iter()
        .find(|(n, _)| *n == "planar-12dof-iso5982")
        .expect("a built-in model")
        .1
        .replace(
            "stiffness_n_m = \"tyre_k\"\n",
            &format!("stiffness_n_m = \"tyre_k\"\n{tyre_damping}lift_off = true\n"),
        );
    for axle in ["front", "rear"] {
        text = text.replace(
            &format!("damping_n_s_m = \"{axle}_c\"\n"),
            &format!(
                "damping_n_s_m = \"{axle}_c\"\nstops = {{ compression_m = 0.015, rebound_m = 0.015, stiffness_n_m = 2e5, damping_n_s_m = 500.0 }}\n"
            ),
        );
    }
    crate::vehicle::ModelDoc::parse(&text, crate::error::Origin::Text)
        .expect("the model parses")
        .resolve(&crate::vehicle::SetChoice::Base)
        .expect("the model resolves")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::nonlinear::from_vehicle;

    /// The bounds give the margins' own verdict `c + s·y < 0` at every output value tried: on
    /// both sides of each bound by up to 40 ulps, at ±0, ±∞, NaN and spread values, for scales
    /// and constants of both signs over 24 decades, alone and two on one output (a strut's
    /// stops); a negative constant spends at every finite output.
    #[test]
    fn the_bounds_are_the_margins_verdict_at_every_output() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut tried = 0;
        for _ in 0..2000 {
            let sign = |x: f64| if x < 0.5 { -1.0 } else { 1.0 };
            let (sc, ss) = (sign(next()), sign(next()));
            let c = sc * 10f64.powf(24.0 * next() - 12.0);
            let s = ss * 10f64.powf(24.0 * next() - 12.0);
            let (c2, s2) = (0.3 * c.abs() + next(), -(0.7 + next()) * ss * s);
            let pairs = [vec![(c, s, 1)], vec![(c, s, 1), (c2, s2, 1)]];
            for margins in pairs {
                let bounds = Bounds::new(&margins, 3).expect("a bound within the ulps searched");
                let mut ys = vec![0.0, -0.0, f64::INFINITY, f64::NEG_INFINITY, f64::NAN, 1e300, -1e300];
                for &(c, s, _) in &margins {
                    let mut up = -c / s;
                    let mut down = up;
                    for _ in 0..40 {
                        ys.extend([up, down]);
                        (up, down) = (up.next_up(), down.next_down());
                    }
                    ys.push((-c / s) * (1.0 + 1e-3 * (next() - 0.5)));
                }
                for y in ys {
                    let spent = margins.iter().any(|&(c, s, _)| c + s * y < 0.0);
                    // The other outputs at values that would spend a margin there: never read.
                    let out = [-1e308, y, f64::NEG_INFINITY];
                    assert_eq!(bounds.spent(&out), spent, "{margins:?} at {y:e}");
                    tried += 1;
                }
            }
        }
        assert!(tried > 300_000);
        // A constant margin that holds is never spent (`c + 0·(±∞)` is NaN); one that does
        // not, and an infinite scale (`∞·0` is NaN), have no bounds of their verdict.
        let holding = Bounds::new(&[(0.5, 0.0, 0)], 1).unwrap();
        for y in [0.0, 1e300, -1e300, f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
            assert_eq!(holding.spent(&[y]), 0.5 + 0.0 * y < 0.0, "{y}");
        }
        for margin in [
            (-0.5, 0.0, 0),
            (f64::NAN, 0.0, 0),
            (1.0, f64::INFINITY, 0),
            (1.0, f64::NEG_INFINITY, 0),
        ] {
            assert!(Bounds::new(&[margin], 1).is_none(), "{margin:?}");
        }
        assert!(
            Bounds::new(&[(0.5, 1e-320, 0)], 1).is_none(),
            "a quotient that overflows"
        );
    }

    /// The margins the linear path reads from its outputs against each law's own
    /// ([`super::super::Law::margin`] at the deflection and rate the solver projects): equal
    /// (to 1e-12 of the margin's scale) where the margin is the least of its pieces, a lower
    /// bound where it is the largest (a free stop: its penetration alone), for states around
    /// and beyond every boundary, on the 12-DOF car with damped lift-off tyres (whose
    /// penetration the path reads from the model's tyre-force outputs, a reused row) and damped
    /// stops 15 mm away, and with undamped tyres (every margin one piece: the check's single
    /// pass, whose verdict must be the general one's).
    #[test]
    fn the_paths_margins_are_the_laws_or_a_lower_bound_of_a_free_stops() {
        margins_against_the_laws(true);
        margins_against_the_laws(false);
    }

    fn margins_against_the_laws(damped_tyres: bool) {
        let v = planar12_with_lift_off_and_stops(damped_tyres);
        let asm = v.assemble().unwrap();
        let ss = StateSpace::from_assembly(&asm).unwrap();
        let (elements, _) = from_vehicle(&v, &asm);
        let solver = Solver::new(&ss, elements, 1e-3).unwrap();
        let (ns, nu, ne) = (ss.n_states(), ss.n_inputs(), solver.elements.len());
        let regimes = solver
            .start_regimes(&DVector::zeros(ns), &vec![0.0; nu], &vec![0.0; nu])
            .0;
        let path = solver.linear_path(&ss, &regimes, &vec![true; ne]);
        // The tyres' penetrations are read from the tyre-force outputs: two added rows (the
        // struts' deflections) and the tyres' two rows with their rate, no more.
        // (and each rate asked for, a row of its own).
        let added = path.ss.n_outputs() - ss.n_outputs() - ne;
        assert!(added <= 4, "{added} margin rows added to {} outputs", ss.n_outputs());
        let mut check = IdleCheck::new(&path);
        assert_eq!(
            check.single.is_some(),
            !damped_tyres,
            "the single pass exactly when no margin reads the slope"
        );
        // A deterministic spread of states: each of 400 a sum of the modes' shapes scaled to
        // reach deflections of tens of millimetres, and road heights and slopes.
        let mut seed = 0x9e3779b97f4a7c15u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let (mut least, mut bounded, mut held) = (0, 0, 0);
        for _ in 0..400 {
            let s = DVector::from_fn(ns, |_, _| 0.05 * next());
            let u = DVector::from_fn(nu, |_, _| 0.02 * next());
            let udot = DVector::from_fn(nu, |_, _| 0.5 * next());
            let y = &path.ss.c * &s + &path.ss.d0 * &u + &path.ss.d1 * &udot;
            let (mut e, mut rate) = (DVector::zeros(ne), DVector::zeros(ne));
            solver.project(&s, &u, &udot, &mut e, &mut rate);
            for (value, ((c, sc), r)) in check
                .value
                .iter_mut()
                .zip(check.constant.iter().zip(&check.scale).zip(&check.row))
            {
                *value = if *r == usize::MAX { *c } else { c + sc * y[*r] };
            }
            let mut all_hold = true;
            for (j, el) in solver.elements.iter().enumerate() {
                let r = path.rate(y.as_slice(), j);
                assert!(
                    (r - rate[j]).abs() <= 1e-12 * (1.0 + rate[j].abs()),
                    "element {j}'s rate {r} against {}",
                    rate[j]
                );
                let spent = check.margin(j) < 0.0;
                all_hold &= !spent;
                let law = el.law.margin(regimes[j], el.static_deflection_m + e[j], rate[j]);
                let path_margin = check.margin(j);
                let scale = 1.0 + law.abs();
                let (combine, _) = el.law.margin_pieces(regimes[j]);
                if combine == Pieces::Most {
                    assert!(
                        path_margin <= law + 1e-12 * scale,
                        "element {j}: {path_margin} above {law}"
                    );
                    bounded += 1;
                } else {
                    assert!(
                        (path_margin - law).abs() <= 1e-12 * scale,
                        "element {j}: {path_margin} against {law}"
                    );
                    least += 1;
                }
            }
            // On a straight road (each side's slope the central one) the verdict is the margins'.
            let (prev, next): (Vec<f64>, Vec<f64>) =
                (0..nu).map(|i| (u[i] - 1e-3 * udot[i], u[i] + 1e-3 * udot[i])).unzip();
            let road = Around {
                before: Some(&prev),
                at: u.as_slice(),
                after: Some(&next),
            };
            assert_eq!(check.holds(y.as_slice(), road, 1e-3), all_hold);
            held += usize::from(all_hold);
        }
        assert!(least > 0 && bounded > 0, "{least} exact, {bounded} bounded");
        assert!(held > 0 && held < 400, "{held} of 400 states hold");
    }
}
