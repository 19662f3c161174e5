//! Nonlinear elements on the exact linear core: tyre lift-off, bump and rebound stops, asymmetric
//! dampers and progressive springs, solved as a force input to the first-order-hold recursion of
//! `Discretisation` (`dynamics/discretise.rs`).
//!
//! # The model
//!
//! The linear state space holds every element with a linear law (`held`, stiffness `k_h`,
//! damping `c_h`; zero for an element the linear model does not have, such as a stop). Each
//! nonlinear element `j` adds the deviation of its true force from that held law as an input:
//!
//! `ṡ = A s + B₀ u + B₁ u̇ + Σⱼ Gⱼ Δfⱼ`, `Δfⱼ = fⱼ(δⱼ, δ̇ⱼ) − f_static,ⱼ − k_h,ⱼ eⱼ − c_h,ⱼ δ̇ⱼ`,
//!
//! where the element's deflection (m, positive in compression) is read from the state and the
//! inputs by one row each, `δⱼ = δ₀,ⱼ + eⱼ`, `eⱼ = Dⱼ s + Eⱼ u` (`Dⱼ`: 1 × states, `Eⱼ`: 1 ×
//! inputs, `δ₀,ⱼ` the deflection in static equilibrium), and `Gⱼ` (states × 1) is `M⁻¹` times
//! the generalised-force direction of a positive (compressive, pushing-apart) force, i.e. how
//! one newton of `Δfⱼ` enters `ṡ`. `Dⱼ` must read positions only (`DⱼG = 0`, `DⱼB₁ = 0`: a
//! deflection is a distance), so its rate follows from the state without the force:
//! `δ̇ⱼ = (DⱼA) s + (DⱼB₀) u + Eⱼ u̇`. `f_static,ⱼ = fⱼ(δ₀,ⱼ, 0)` is balanced in the static
//! equilibrium about which `s` is measured, so `Δf = 0` at `s = 0, u = 0`.
//!
//! Every law here is piecewise affine in `(δ, δ̇)`: in each regime `r` (free or engaged,
//! compression or rebound, a table segment) `f = a_r + k_r δ + c_r δ̇`, hence
//! `Δf = α_r + β_r e + γ_r δ̇` with `α_r = a_r + k_r δ₀ − f_static`, `β_r = k_r − k_h`,
//! `γ_r = c_r − c_h`. A regime in which the law is the held one has `α = β = γ = 0` exactly (the
//! same floating-point expression on both sides), and is called *linear*.
//!
//! # One step
//!
//! Over a step (or sub-step) of length `L` the road input is the first-order-hold straight line
//! and `Δf` is taken linear in time too, so the step is the exact FOH step of the augmented
//! system (Franklin, Powell & Workman, *Digital Control of Dynamic Systems*, §6.3; Van Loan,
//! *Computing integrals involving the matrix exponential*, IEEE TAC 1978):
//!
//! `s_b = Φ s_a + Γ₀ᵘ u_a + Γ₁ᵘ u_b + Γ₀ᶠ Δf_a + Γ₁ᶠ Δf_b`, with `Γ₁ᶠ = Ψ₁G/L`,
//! `Γ₀ᶠ = Ψ₀G − Γ₁ᶠ` read from the same block exponential `[[A, B₀ B₁ G, 0], [0, 0, I], [0, 0, 0]]·L`.
//!
//! *Predictor*: `Δf_b = Δf_a` (the linear FOH step with the force held). *Corrector*: `Δf_b` must
//! equal the law at the end of the step, `Δf_b = F(e_b, δ̇_b)` with `e_b = e⁰ + P Δf_b`,
//! `δ̇_b = v⁰ + Q Δf_b`, `P = DΓ₁ᶠ`, `Q = (DA)Γ₁ᶠ` (elements × elements): a system in the
//! element forces only, solved by Newton with the Jacobian `I − diag(β)P − diag(γ)Q` until the
//! update is below `1e-12` relative to the largest term of the law ([`CORRECTOR_TOLERANCE`]).
//! This is the implicit trapezoidal rule (Hairer & Wanner, *Solving Ordinary Differential
//! Equations II: Stiff and Differential-Algebraic Problems*, ch. IV, on its A-stability) applied
//! to the nonlinear forcing only, while the linear part stays exact: it is A-stable, second order in
//! the nonlinear part (global error `∝ L²`, the convergence test shows the order) and exact for
//! the linear part. Within a regime the law is affine, so Newton converges in one iteration; the
//! second one confirms it. The regimes are frozen during a (sub-)step, each law extended
//! affinely beyond its regime, so the step map is smooth in time.
//!
//! *Events*: after the step each element's margin `g_r(δ, δ̇)` (positive inside its regime, zero
//! on the boundary: `min(p, p + (c/k)ṗ)` for a contact or stop of penetration `p`, `±δ̇` for a
//! bilinear damper, the distance to the nearer breakpoint for a table) is checked at the end. If
//! one has become negative and the neighbouring regime has a different law, the crossing time is
//! located on the step's interpolant — cubic Hermite polynomials of `δ` (from `δ`, `δ̇` at both
//! ends) and of `δ̇` (from `δ̇`, `δ̈`, with `δ̈ = (DA)ṡ + (DB₀)u̇`), local error `O(L⁴)` — by the
//! Illinois variant of regula falsi to a bracket of [`EVENT_TOLERANCE_S`] = 1e-12 s (event
//! location on a continuous extension, as the root finding of LSODAR in Hindmarsh's ODEPACK and
//! Shampine & Thompson, *Event location for ordinary differential equations*, Comput. Math.
//! Appl. 2000, describe it). The step is split
//! there: a sub-step of length `τ` with its own exact FOH matrices, the element's regime switches,
//! `Δf` restarts from the new regime's law (a touch-down of a damped contact makes it jump), and
//! the remainder `L − τ` is stepped the same way (further events in it are located in turn, at
//! most [`MAX_EVENTS_PER_STEP`]). Outputs stay on the simulation grid. A regime entered and left
//! again within one step (a graze shorter than a step) is not seen — the usual limit of event
//! location on sign changes at step ends; the step must resolve the shortest contact.
//!
//! When every element is in a linear regime at the start of a step and still is at its end,
//! `Δf ≡ 0` and the step is exactly `s_{k+1} = Φ s_k + Γ₀ u_k + Γ₁ u_{k+1}` with the matrices of
//! `Discretisation::first_order_hold`, bit for bit: a model whose elements stay in their linear
//! range runs the linear exact recursion.
//!
//! # Two implementations of the same solver
//!
//! What follows is the *dense* solver, with the physical state and the `n × n` matrices: the
//! reference. [`Solver::run`] runs the same predictor, corrector, regimes and event location in
//! the modal coordinates of the linear core (`nonlinear/modal.rs`, where the step is diagonal and
//! an event needs no matrix) whenever the modal form of the hold integrals is accepted (below);
//! [`Solver::reference`] runs the dense one, and the tests hold the two together.
//!
//! # Cost (of the dense solver; the modal one's is in `nonlinear/modal.rs`)
//!
//! With `n` states, `m` inputs and `q` elements, a step in which nothing is active costs the
//! linear step (`n² + 2nm` multiply-adds) plus the margins (`2qn`). An active step adds `2qn` for
//! the force columns, two `q × q` products and one `q × q` LU per Newton iteration (two
//! iterations), and `2qn` for the end projections. An event costs the interpolant (`ṡ` and `s̈`
//! at both ends: `4n²`), about ten interpolant evaluations (`O(q)` each) and two sets of
//! sub-step matrices, one for the sub-step to the event and one for the remainder. These come
//! from the modal form of the hold integrals (`dynamics/hold.rs`: `2n·modes·(n + 2(2m + q))`
//! multiply-adds and one complex exponential per mode, no factorisation), accepted at
//! construction when it reproduces the block exponential to 1e-10 at the full step and at a
//! thousandth of it; a model without an accurate eigenvector basis takes two block
//! exponentials of dimension `n + 2(2m + q)` per event instead (Padé with scaling and squaring,
//! ~`30·dim³` flops each, about 10⁷ at `dim = 72`). The full-step matrices are computed once, by
//! the block exponential.
//!
//! The solver is written for the element laws above; a smooth law (e.g. a tabulated damper with
//! rounded knees) fits the same corrector, which is a Newton iteration and takes the law's
//! derivatives.

use super::discretise::Discretisation;
use super::hold::{self, Hold, ModalHold};
use super::simulate::InputSource;
use super::statespace::StateSpace;
use crate::error::Error;
use crate::vehicle::{Assembly, Lower, Vehicle};
use nalgebra::{DMatrix, DVector, Dyn, LU};
use num_complex::Complex64;
use std::sync::OnceLock;

mod idle;
mod modal;

#[cfg(test)]
pub(crate) use idle::planar12_with_lift_off_and_stops;
pub use idle::{Around, IdleCheck, LinearPath};

/// Newton iterations of the corrector stop when the update is below this, relative to the
/// largest term of the element laws.
pub const CORRECTOR_TOLERANCE: f64 = 1e-12;
/// Events are located on the step's interpolant to a bracket of this width, s.
pub const EVENT_TOLERANCE_S: f64 = 1e-12;
/// Events located in one step beyond this many are not located: the regimes are taken from the
/// step's end and the step is counted in [`RunStats::unresolved_steps`] (a chattering contact).
pub const MAX_EVENTS_PER_STEP: usize = 16;
pub(crate) const MAX_CORRECTOR_ITERATIONS: usize = 20;

/// The side on which a stop acts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopSide {
    /// Engaged when the deflection exceeds `+clearance_m` (bump stop); pushes apart.
    Compression,
    /// Engaged when the deflection is below `−clearance_m` (rebound stop); pulls together.
    Rebound,
}

/// A nonlinear force law in the element's deflection `δ` (m, positive in compression) and its
/// rate `δ̇` (m/s). Forces are in newtons, positive when pushing the two points apart.
#[derive(Debug, Clone, PartialEq)]
pub enum Law {
    /// Unilateral contact (tyre with lift-off): `f = k δ + c δ̇` while `δ > 0` and that force is
    /// positive, else 0 — it pushes and never pulls. Regimes: 0 free, 1 engaged.
    Contact {
        /// Contact stiffness, N/m (> 0).
        stiffness_n_m: f64,
        /// Contact damping, N·s/m (≥ 0).
        damping_n_s_m: f64,
    },
    /// Bilinear damper: `f = c_compression δ̇` for `δ̇ ≥ 0`, `c_rebound δ̇` for `δ̇ < 0`.
    /// Regimes: 0 compression, 1 rebound.
    BilinearDamper {
        /// Damping in compression (`δ̇ ≥ 0`), N·s/m.
        compression_n_s_m: f64,
        /// Damping in rebound (`δ̇ < 0`), N·s/m.
        rebound_n_s_m: f64,
    },
    /// A stop: a contact at `clearance_m` beyond which it engages; penetration
    /// `p = δ − clearance` (compression) or `−δ − clearance` (rebound), force `k p + c ṗ` while
    /// `p > 0` and that force is positive, pushing the element back. Regimes: 0 free, 1 engaged.
    Stop {
        /// Which side.
        side: StopSide,
        /// Clearance, m (> 0), measured in the element's deflection.
        clearance_m: f64,
        /// Stiffness, N/m (> 0).
        stiffness_n_m: f64,
        /// Damping, N·s/m (≥ 0).
        damping_n_s_m: f64,
    },
    /// Tabulated damper: force of the deflection rate by linear interpolation in
    /// `[(velocity_m_s, force_n)]`, both strictly increasing and through zero, linear beyond the
    /// ends. Regime `i`: segment `i` (between points `i` and `i + 1`).
    DamperTable {
        /// `(velocity_m_s, force_n)` points, at least two.
        points: Vec<(f64, f64)>,
    },
    /// Progressive spring: force of the total deflection by linear interpolation in
    /// `[(deflection_m, force_n)]`, both strictly increasing, linear beyond the ends with the end
    /// segments' slopes. Regime `i`: segment `i` (between points `i` and `i + 1`).
    SpringTable {
        /// `(deflection_m, force_n)` points, at least two.
        points: Vec<(f64, f64)>,
    },
}

impl Law {
    /// Number of regimes.
    pub fn n_regimes(&self) -> usize {
        match self {
            Law::SpringTable { points } | Law::DamperTable { points } => points.len().saturating_sub(1).max(1),
            _ => 2,
        }
    }

    /// Name of regime `r`, for reports.
    pub fn regime_name(&self, r: usize) -> String {
        match self {
            Law::Contact { .. } | Law::Stop { .. } => if r == 0 { "free" } else { "engaged" }.into(),
            Law::BilinearDamper { .. } => if r == 0 { "compression" } else { "rebound" }.into(),
            Law::SpringTable { .. } | Law::DamperTable { .. } => format!("segment {r}"),
        }
    }

    /// `(sign, gap_m, k_n_m, c_n_s_m)` of a unilateral law: penetration `p = sign·δ − gap`.
    fn unilateral(&self) -> Option<(f64, f64, f64, f64)> {
        match *self {
            Law::Contact {
                stiffness_n_m,
                damping_n_s_m,
            } => Some((1.0, 0.0, stiffness_n_m, damping_n_s_m)),
            Law::Stop {
                side,
                clearance_m,
                stiffness_n_m,
                damping_n_s_m,
            } => {
                let sign = match side {
                    StopSide::Compression => 1.0,
                    StopSide::Rebound => -1.0,
                };
                Some((sign, clearance_m, stiffness_n_m, damping_n_s_m))
            }
            _ => None,
        }
    }

    /// `min(p, p + (c/k)ṗ)`: positive exactly when the unilateral law is engaged, in metres.
    fn engagement_m(sign: f64, gap_m: f64, k: f64, c: f64, d_m: f64, v_m_s: f64) -> f64 {
        let p = sign * d_m - gap_m;
        p.min(p + c / k * sign * v_m_s)
    }

    /// The affine law `(a_n, k_n_m, c_n_s_m)` of regime `r`: `f = a + k δ + c δ̇`.
    pub fn affine(&self, r: usize) -> (f64, f64, f64) {
        if let Some((sign, gap, k, c)) = self.unilateral() {
            // f = sign·(k p + c ṗ) = k δ − sign·k·gap + c δ̇.
            return if r == 0 {
                (0.0, 0.0, 0.0)
            } else {
                (-sign * k * gap, k, c)
            };
        }
        match self {
            Law::BilinearDamper {
                compression_n_s_m,
                rebound_n_s_m,
            } => (0.0, 0.0, if r == 0 { *compression_n_s_m } else { *rebound_n_s_m }),
            Law::SpringTable { points } => {
                let (x0, f0) = points[r];
                let (x1, f1) = points[r + 1];
                let k = (f1 - f0) / (x1 - x0);
                (f0 - k * x0, k, 0.0)
            }
            Law::DamperTable { points } => {
                let (v0, f0) = points[r];
                let (v1, f1) = points[r + 1];
                let c = (f1 - f0) / (v1 - v0);
                (f0 - c * v0, 0.0, c)
            }
            _ => unreachable!("unilateral laws handled above"),
        }
    }

    /// The regime of `(δ, δ̇)`.
    pub fn classify(&self, d_m: f64, v_m_s: f64) -> usize {
        if let Some((sign, gap, k, c)) = self.unilateral() {
            return usize::from(Self::engagement_m(sign, gap, k, c, d_m, v_m_s) > 0.0);
        }
        match self {
            Law::BilinearDamper { .. } => usize::from(v_m_s < 0.0),
            Law::SpringTable { points } => Self::table_segment(points, d_m),
            Law::DamperTable { points } => Self::table_segment(points, v_m_s),
            _ => unreachable!("unilateral laws handled above"),
        }
    }

    /// Margin of regime `r` at `(δ, δ̇)`: positive inside it, zero on its boundary, negative
    /// beyond (m, or m/s for a damper; infinite for a regime without boundary).
    pub fn margin(&self, r: usize, d_m: f64, v_m_s: f64) -> f64 {
        if let Some((sign, gap, k, c)) = self.unilateral() {
            let w = Self::engagement_m(sign, gap, k, c, d_m, v_m_s);
            return if r == 0 { -w } else { w };
        }
        match self {
            Law::BilinearDamper { .. } => {
                if r == 0 {
                    v_m_s
                } else {
                    -v_m_s
                }
            }
            Law::SpringTable { points } => {
                let (lower, upper) = Self::table_margins(points, r, d_m);
                lower.min(upper)
            }
            Law::DamperTable { points } => {
                let (lower, upper) = Self::table_margins(points, r, v_m_s);
                lower.min(upper)
            }
            _ => unreachable!("unilateral laws handled above"),
        }
    }

    /// [`Law::margin`] of regime `r` as pieces affine in `(δ, δ̇)`: the margin is the smallest
    /// of the pieces `a + b δ + c δ̇` (`Pieces::Least`) or the largest (`Pieces::Most`; a free
    /// unilateral law, inside its regime while either its penetration or its force says so),
    /// `+∞` when there is none. What the linear path computes as outputs of the recursion
    /// (`nonlinear/idle.rs`); tested against [`Law::margin`].
    pub fn margin_pieces(&self, r: usize) -> (Pieces, Vec<(f64, f64, f64)>) {
        if let Some((sign, gap, k, c)) = self.unilateral() {
            // Engagement min(p, p + (c/k)ṗ), p = sign·δ − gap; the margin of free is its negative.
            let pieces = vec![(-gap, sign, 0.0), (-gap, sign, c / k * sign)];
            return if r == 0 {
                (Pieces::Most, pieces.into_iter().map(|(a, b, c)| (-a, -b, -c)).collect())
            } else {
                (Pieces::Least, pieces)
            };
        }
        let table = |points: &[(f64, f64)], on_rate: bool| {
            let nseg = points.len() - 1;
            let piece = |a: f64, b: f64| if on_rate { (a, 0.0, b) } else { (a, b, 0.0) };
            let mut out = Vec::new();
            if r > 0 {
                out.push(piece(-points[r].0, 1.0));
            }
            if r + 1 < nseg {
                out.push(piece(points[r + 1].0, -1.0));
            }
            (Pieces::Least, out)
        };
        match self {
            Law::BilinearDamper { .. } => (Pieces::Least, vec![(0.0, 0.0, if r == 0 { 1.0 } else { -1.0 })]),
            Law::SpringTable { points } => table(points, false),
            Law::DamperTable { points } => table(points, true),
            _ => unreachable!("unilateral laws handled above"),
        }
    }

    /// The segment of a table holding `x` (below the first breakpoint: 0; beyond the last: the
    /// last).
    fn table_segment(points: &[(f64, f64)], x: f64) -> usize {
        let nseg = points.len() - 1;
        let mut i = 0;
        while i + 1 < nseg && x >= points[i + 1].0 {
            i += 1;
        }
        i
    }

    fn table_margins(points: &[(f64, f64)], r: usize, d_m: f64) -> (f64, f64) {
        let nseg = points.len() - 1;
        let lower = if r > 0 { d_m - points[r].0 } else { f64::INFINITY };
        let upper = if r + 1 < nseg {
            points[r + 1].0 - d_m
        } else {
            f64::INFINITY
        };
        (lower, upper)
    }

    /// The regime across the boundary of `r` nearest to `(δ, δ̇)`.
    fn across(&self, r: usize, d_m: f64, v_m_s: f64) -> usize {
        let nearer = |points: &[(f64, f64)], x: f64| {
            let (lower, upper) = Self::table_margins(points, r, x);
            if lower < upper { r - 1 } else { r + 1 }
        };
        match self {
            Law::SpringTable { points } => nearer(points, d_m),
            Law::DamperTable { points } => nearer(points, v_m_s),
            _ => 1 - r,
        }
    }

    /// The total force, N, at `(δ, δ̇)`.
    pub fn force_n(&self, d_m: f64, v_m_s: f64) -> f64 {
        let (a, k, c) = self.affine(self.classify(d_m, v_m_s));
        a + k * d_m + c * v_m_s
    }

    /// Checks the parameters; the message names the parameter and the rule.
    pub fn validate(&self) -> Result<(), String> {
        let positive = |name: &str, x: f64| {
            if x.is_finite() && x > 0.0 {
                Ok(())
            } else {
                Err(format!("{name} = {x} must be finite and > 0"))
            }
        };
        let non_negative = |name: &str, x: f64| {
            if x.is_finite() && x >= 0.0 {
                Ok(())
            } else {
                Err(format!("{name} = {x} must be finite and ≥ 0"))
            }
        };
        match self {
            Law::Contact {
                stiffness_n_m,
                damping_n_s_m,
            } => {
                positive("stiffness_n_m", *stiffness_n_m)?;
                non_negative("damping_n_s_m", *damping_n_s_m)
            }
            Law::BilinearDamper {
                compression_n_s_m,
                rebound_n_s_m,
            } => {
                non_negative("compression_n_s_m", *compression_n_s_m)?;
                non_negative("rebound_n_s_m", *rebound_n_s_m)
            }
            Law::Stop {
                clearance_m,
                stiffness_n_m,
                damping_n_s_m,
                ..
            } => {
                positive("clearance_m", *clearance_m)?;
                positive("stiffness_n_m", *stiffness_n_m)?;
                non_negative("damping_n_s_m", *damping_n_s_m)
            }
            Law::DamperTable { points } => {
                if points.len() < 2 {
                    return Err(format!(
                        "a damper table needs at least two points, not {}",
                        points.len()
                    ));
                }
                if let Some((v, f)) = points.iter().find(|(v, f)| !(v.is_finite() && f.is_finite())) {
                    return Err(format!("table point ({v} m/s, {f} N) is not finite"));
                }
                for w in points.windows(2) {
                    if w[1].0 <= w[0].0 || w[1].1 <= w[0].1 {
                        return Err(format!(
                            "table points ({} m/s, {} N) and ({} m/s, {} N): velocity and force must both \
                             increase strictly",
                            w[0].0, w[0].1, w[1].0, w[1].1
                        ));
                    }
                }
                Ok(())
            }
            Law::SpringTable { points } => {
                if points.len() < 2 {
                    return Err(format!(
                        "a spring table needs at least two points, not {}",
                        points.len()
                    ));
                }
                if let Some((d, f)) = points.iter().find(|(d, f)| !(d.is_finite() && f.is_finite())) {
                    return Err(format!("table point ({d} m, {f} N) is not finite"));
                }
                for w in points.windows(2) {
                    if w[1].0 <= w[0].0 || w[1].1 <= w[0].1 {
                        return Err(format!(
                            "table points ({} m, {} N) and ({} m, {} N): deflection and force must both \
                             increase strictly",
                            w[0].0, w[0].1, w[1].0, w[1].1
                        ));
                    }
                }
                Ok(())
            }
        }
    }
}

/// The linear law the state space already holds for an element (deviation from static
/// equilibrium): `f − f_static = k e + c δ̇`. Zero for an element the linear model does not have.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HeldLaw {
    /// Stiffness, N/m.
    pub stiffness_n_m: f64,
    /// Damping, N·s/m.
    pub damping_n_s_m: f64,
}

/// A nonlinear element between two points of the model.
#[derive(Debug, Clone)]
pub struct Element {
    /// Name, for messages and results.
    pub name: String,
    /// The true force law.
    pub law: Law,
    /// The linear law of this element in the state space.
    pub held: HeldLaw,
    /// `δ₀`: total deflection in static equilibrium (`s = 0`, `u = 0`), m.
    pub static_deflection_m: f64,
    /// `D` (one per state): `e = D·s + E·u`, m per unit of each state.
    pub deflection_per_state: DVector<f64>,
    /// `E` (one per input): m of deflection per m of road input.
    pub deflection_per_input: DVector<f64>,
    /// `G` (one per state): `ṡ` per newton of force, `M⁻¹` times the generalised-force
    /// direction of a compressive force.
    pub force_column: DVector<f64>,
}

/// One located change of regime.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// Time, s, from the first sample.
    pub time_s: f64,
    /// Index of the element.
    pub element: usize,
    /// Regime before.
    pub from: usize,
    /// Regime after.
    pub to: usize,
    /// Total deflection at the event, m.
    pub deflection_m: f64,
    /// Deflection rate at the event, m/s.
    pub rate_m_s: f64,
}

/// What a run did.
#[derive(Debug, Clone, Default)]
pub struct RunStats {
    /// Every located event, in time order.
    pub events: Vec<Event>,
    /// Steps in which some element was outside its linear regime (the corrector ran).
    pub active_steps: usize,
    /// Sub-steps of event-split steps, each with its own matrices.
    pub sub_steps: usize,
    /// Steps with more than [`MAX_EVENTS_PER_STEP`] events.
    pub unresolved_steps: usize,
}

/// How a margin combines its affine pieces ([`Law::margin_pieces`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pieces {
    /// The smallest piece.
    Least,
    /// The largest piece.
    Most,
}

/// Receives the state and the elements' deviation forces `Δf` (N) at every grid point.
pub trait NonlinearSink {
    /// Called once per step `k`, in order.
    fn record(&mut self, k: usize, at: &GridPoint<'_>);
}

/// The solution at one grid point, in the coordinates the solver holds it in: the physical state
/// (the dense reference) or the kept modes' coordinates `ζ` with `s = Re(V_fold ζ)`
/// (`nonlinear/modal.rs`). Read it through [`GridPoint::state_into`] or, without forming the
/// state, through a [`StateMap`] built by the same solver.
#[derive(Debug, Clone, Copy)]
pub struct GridPoint<'a> {
    state: StateRepr<'a>,
    /// The elements' deviation forces `Δf`, N.
    pub deviation_n: &'a [f64],
}

#[derive(Debug, Clone, Copy)]
enum StateRepr<'a> {
    Physical(&'a [f64]),
    /// `ζ` (kept modes) and `V_fold` (row-major, states × kept modes).
    Modal {
        z: &'a [Complex64],
        v: &'a [Complex64],
    },
}

impl GridPoint<'_> {
    /// Writes the physical state into `out` (one entry per state).
    pub fn state_into(&self, out: &mut [f64]) {
        match self.state {
            StateRepr::Physical(s) => out.copy_from_slice(s),
            StateRepr::Modal { z, v } => {
                let nk = z.len();
                for (i, o) in out.iter_mut().enumerate() {
                    *o = modal::re_dot(&v[i * nk..(i + 1) * nk], z);
                }
            }
        }
    }

    /// `out = M s` for the map `m` (one entry per row of `M`).
    #[inline(always)]
    pub fn apply(&self, m: &StateMap, out: &mut [f64]) {
        match (self.state, &m.modal) {
            (StateRepr::Modal { z, .. }, Some((re, im))) if re.len() == m.physical.nrows() * z.len() => {
                modal::apply_mode_major(re, im, z, out);
            }
            (StateRepr::Physical(s), _) => {
                for (r, o) in out.iter_mut().enumerate() {
                    *o = m.physical.row(r).iter().zip(s).map(|(a, b)| a * b).sum();
                }
            }
            (StateRepr::Modal { .. }, _) => {
                let mut s = vec![0.0; m.physical.ncols()];
                self.state_into(&mut s);
                GridPoint {
                    state: StateRepr::Physical(&s),
                    deviation_n: self.deviation_n,
                }
                .apply(m, out);
            }
        }
    }
}

/// A linear map of the state, `M` (rows × states), with its modal form `M V_fold` when the
/// solver that built it ([`Solver::state_map`]) runs in modal coordinates.
#[derive(Debug, Clone)]
pub struct StateMap {
    physical: DMatrix<f64>,
    /// Real and imaginary parts, mode-major (`[mode * rows + row]`).
    modal: Option<(Vec<f64>, Vec<f64>)>,
}

impl StateMap {
    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.physical.nrows()
    }
}

/// Keeps every state and deviation force (`states[step][state]`, `deviation_n[step][element]`).
#[derive(Debug, Clone, Default)]
pub struct Trajectory {
    /// States per step.
    pub states: Vec<Vec<f64>>,
    /// Deviation forces per step, N.
    pub deviation_n: Vec<Vec<f64>>,
}

impl NonlinearSink for Trajectory {
    fn record(&mut self, _k: usize, at: &GridPoint<'_>) {
        let n = self.states.first().map_or(0, Vec::len);
        let mut s = vec![0.0; n];
        if n == 0 {
            s = match at.state {
                StateRepr::Physical(x) => vec![0.0; x.len()],
                StateRepr::Modal { z, v } => vec![0.0; v.len() / z.len().max(1)],
            };
        }
        at.state_into(&mut s);
        self.states.push(s);
        self.deviation_n.push(at.deviation_n.to_vec());
    }
}

/// The exact FOH matrices of one step length, for the road input and the element forces.
#[derive(Debug, Clone)]
struct StepMatrices {
    phi: DMatrix<f64>,
    g0u: DMatrix<f64>,
    g1u: DMatrix<f64>,
    g0f: DMatrix<f64>,
    g1f: DMatrix<f64>,
    /// `DΓ₁ᶠ`.
    p: DMatrix<f64>,
    /// `(DA)Γ₁ᶠ`.
    q: DMatrix<f64>,
}

/// The end of a (sub-)step.
#[derive(Debug, Clone)]
struct End {
    s: DVector<f64>,
    f: DVector<f64>,
    e: DVector<f64>,
    v: DVector<f64>,
}

/// The corrector's buffers, kept over a run, and the factorised Jacobian of the full step for
/// the regimes it was made for.
struct Work {
    e0: DVector<f64>,
    v0: DVector<f64>,
    e: DVector<f64>,
    v: DVector<f64>,
    law: DVector<f64>,
    f: DVector<f64>,
    full_lu: Option<(Vec<usize>, LU<f64, Dyn, Dyn>)>,
}

impl Work {
    fn new(ne: usize) -> Self {
        let z = || DVector::zeros(ne);
        Work {
            e0: z(),
            v0: z(),
            e: z(),
            v: z(),
            law: z(),
            f: z(),
            full_lu: None,
        }
    }
}

/// A prepared nonlinear simulation for one model, its elements and one step size.
#[derive(Debug, Clone)]
pub struct Solver {
    dt_s: f64,
    /// The linear model (`A`, `B₀`, `B₁` step it).
    ss: StateSpace,
    /// `G` (states × elements).
    g: DMatrix<f64>,
    /// `D` (elements × states).
    d: DMatrix<f64>,
    /// `E` (elements × inputs).
    e: DMatrix<f64>,
    /// `DA`.
    dv: DMatrix<f64>,
    /// `DB₀`.
    dvu: DMatrix<f64>,
    elements: Vec<Element>,
    /// `(α, β, γ)` per element and regime.
    deviation: Vec<Vec<(f64, f64, f64)>>,
    /// `[B₀ B₁ G]`: every input of the hold integrals.
    inputs: DMatrix<f64>,
    /// The step's matrices, built at the first step ([`Self::stepping`]).
    stepping: OnceLock<Stepping>,
}

/// What a solver needs to step beyond its laws and maps: the hold integrals of the full step and
/// their modal form. Built when a run first steps, not with the solver, so that a ride on the
/// linear path (`idle.rs`) that never hands over does not pay for them (4 % of such a ride).
#[derive(Debug, Clone)]
struct Stepping {
    /// The sub-steps' matrices in modal form, when accepted.
    modal: Option<ModalHold>,
    full: StepMatrices,
    /// The same solver in modal coordinates (`nonlinear/modal.rs`), when the modal form was
    /// accepted: what [`Solver::run`] runs. The dense one is the reference.
    fast: Option<modal::Engine>,
}

impl Solver {
    /// Prepares the solver for `ss` with `elements` and step `dt_s` (s); refuses elements with
    /// invalid laws or maps of the wrong size, and deflection maps that read velocities.
    pub fn new(ss: &StateSpace, elements: Vec<Element>, dt_s: f64) -> Result<Self, Error> {
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return Err(Error::InvalidRequest(format!(
                "time step {dt_s} s must be finite and > 0"
            )));
        }
        let (ns, nu, ne) = (ss.n_states(), ss.n_inputs(), elements.len());
        let bad = |el: &Element, why: String| Error::InvalidRequest(format!("nonlinear element '{}': {why}", el.name));
        let mut d = DMatrix::zeros(ne, ns);
        let mut e = DMatrix::zeros(ne, nu);
        let mut g = DMatrix::zeros(ns, ne);
        for (j, el) in elements.iter().enumerate() {
            el.law.validate().map_err(|w| bad(el, w))?;
            if el.deflection_per_state.len() != ns || el.force_column.len() != ns || el.deflection_per_input.len() != nu
            {
                return Err(bad(
                    el,
                    format!(
                        "D has {}, G {} and E {} entries; the model has {ns} states and {nu} inputs",
                        el.deflection_per_state.len(),
                        el.force_column.len(),
                        el.deflection_per_input.len()
                    ),
                ));
            }
            let finite = |x: f64| x.is_finite();
            if !(finite(el.static_deflection_m) && finite(el.held.stiffness_n_m) && finite(el.held.damping_n_s_m)) {
                return Err(bad(el, "static deflection and held law must be finite".into()));
            }
            d.set_row(j, &el.deflection_per_state.transpose());
            e.set_row(j, &el.deflection_per_input.transpose());
            g.set_column(j, &el.force_column);
        }
        for (j, el) in elements.iter().enumerate() {
            let row = d.row(j);
            let dg = (row * &g).amax();
            let db1 = (row * &ss.b1).amax();
            let scale = row.amax() * g.amax().max(ss.b1.amax()).max(f64::MIN_POSITIVE);
            if dg > 1e-12 * scale || db1 > 1e-12 * scale {
                return Err(bad(
                    el,
                    "the deflection map D must read positions only (D·G = 0 and D·B₁ = 0)".into(),
                ));
            }
        }
        let deviation = elements
            .iter()
            .map(|el| {
                let d0 = el.static_deflection_m;
                let (a, k, _) = el.law.affine(el.law.classify(d0, 0.0));
                let f_static = a + k * d0;
                (0..el.law.n_regimes())
                    .map(|r| {
                        let (a, k, c) = el.law.affine(r);
                        (
                            (a + k * d0) - f_static,
                            k - el.held.stiffness_n_m,
                            c - el.held.damping_n_s_m,
                        )
                    })
                    .collect()
            })
            .collect();
        let dv = &d * &ss.a;
        let dvu = &d * &ss.b0;
        let mut inputs = DMatrix::zeros(ns, 2 * nu + ne);
        inputs.columns_mut(0, nu).copy_from(&ss.b0);
        inputs.columns_mut(nu, nu).copy_from(&ss.b1);
        inputs.columns_mut(2 * nu, ne).copy_from(&g);
        Ok(Solver {
            dt_s,
            ss: ss.clone(),
            g,
            d,
            e,
            dv,
            dvu,
            elements,
            deviation,
            inputs,
            stepping: OnceLock::new(),
        })
    }

    /// The step's matrices, built on the first call.
    fn stepping(&self) -> &Stepping {
        self.stepping.get_or_init(|| {
            let (ss, dt_s) = (&self.ss, self.dt_s);
            // Accepted when it reproduces the block exponential at the full step and at a short
            // sub-step (the event sub-steps lie between).
            let modal = ModalHold::new(&ss.a, &self.inputs, &[dt_s, 1e-3 * dt_s]);
            // The full step from the block exponential, once.
            let mut full = self.step_matrices(hold::block_exponential(&ss.a, &self.inputs, dt_s), dt_s);
            // The linear part from the linear core itself, so that an inactive run is its
            // recursion.
            let lin = Discretisation::first_order_hold(ss, dt_s);
            full.phi = lin.phi;
            full.g0u = lin.gamma0;
            full.g1u = lin.gamma1;
            let fast = modal.as_ref().map(|m| modal::Engine::new(self, m, ss));
            Stepping { modal, full, fast }
        })
    }

    /// The same solver without its modal coordinates: every step with the dense matrices (and
    /// the sub-steps' from the modal hold integrals when accepted), the reference the modal
    /// solver is tested against.
    pub fn reference(&self) -> Solver {
        let stepping = Stepping {
            fast: None,
            ..self.stepping().clone()
        };
        Solver {
            stepping: OnceLock::from(stepping),
            ..self.clone()
        }
    }

    /// True when [`Solver::run`] runs in modal coordinates.
    pub fn is_modal(&self) -> bool {
        self.stepping().fast.is_some()
    }

    /// The map `m` (rows × states) of the state, with its modal form when this solver runs in
    /// modal coordinates, for [`GridPoint::apply`].
    pub fn state_map(&self, m: DMatrix<f64>) -> StateMap {
        let modal = self
            .stepping()
            .fast
            .as_ref()
            .map(|f| modal::mode_major(&f.modal_rows(&m), m.nrows()));
        StateMap { physical: m, modal }
    }

    /// The step, s.
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// The elements.
    pub fn elements(&self) -> &[Element] {
        &self.elements
    }

    /// Total deflection of element `j`, m, at state `s` and inputs `u`.
    pub fn deflection_m(&self, j: usize, s: &[f64], u: &[f64]) -> f64 {
        let e: f64 = self.d.row(j).iter().zip(s).map(|(a, b)| a * b).sum::<f64>()
            + self.e.row(j).iter().zip(u).map(|(a, b)| a * b).sum::<f64>();
        self.elements[j].static_deflection_m + e
    }

    /// True when regime `r` of element `j` is the held linear law (`Δf ≡ 0`).
    pub fn is_linear(&self, j: usize, r: usize) -> bool {
        self.deviation[j][r] == (0.0, 0.0, 0.0)
    }

    /// The exact FOH matrices for a step of `len_s`: from the modal form when it was accepted
    /// (`dynamics/hold.rs`), else one block exponential of dimension `n + 2(2m + q)`.
    fn matrices(&self, len_s: f64) -> StepMatrices {
        let hold = match &self.stepping().modal {
            Some(modal) => modal.matrices(len_s),
            None => hold::block_exponential(&self.ss.a, &self.inputs, len_s),
        };
        self.step_matrices(hold, len_s)
    }

    /// Splits the hold integrals of `[B₀ B₁ G]` into the road input's and the forces' matrices.
    fn step_matrices(&self, hold: Hold, len_s: f64) -> StepMatrices {
        let (nu, ne) = (self.ss.b0.ncols(), self.g.ncols());
        let Hold {
            phi,
            psi0,
            psi1_over_len,
        } = hold;
        // u̇ = (u_b − u_a)/L enters through B₁ as a constant over the step.
        let g1u = psi1_over_len.columns(0, nu) + psi0.columns(nu, nu) / len_s;
        let g0u = psi0.columns(0, nu) - &g1u;
        let g1f = psi1_over_len.columns(2 * nu, ne).into_owned();
        let g0f = psi0.columns(2 * nu, ne) - &g1f;
        let p = &self.d * &g1f;
        let q = &self.dv * &g1f;
        StepMatrices {
            phi,
            g0u,
            g1u,
            g0f,
            g1f,
            p,
            q,
        }
    }

    /// True when sub-steps take their matrices from the modal form (`dynamics/hold.rs`), false
    /// when from the block exponential (a model without an accurate eigenvector basis).
    pub fn modal_substeps(&self) -> bool {
        self.stepping().modal.is_some()
    }

    /// `e = D s + E u`, `v = (DA) s + (DB₀) u + E u̇`.
    fn project(
        &self,
        s: &DVector<f64>,
        u: &DVector<f64>,
        udot: &DVector<f64>,
        e: &mut DVector<f64>,
        v: &mut DVector<f64>,
    ) {
        e.gemv(1.0, &self.d, s, 0.0);
        e.gemv(1.0, &self.e, u, 1.0);
        self.deflection_rate(s, u, udot, v);
    }

    /// `v = (DA) s + (DB₀) u + E u̇`, the `v` of [`Self::project`].
    fn deflection_rate(&self, s: &DVector<f64>, u: &DVector<f64>, udot: &DVector<f64>, v: &mut DVector<f64>) {
        v.gemv(1.0, &self.dv, s, 0.0);
        v.gemv(1.0, &self.dvu, u, 1.0);
        v.gemv(1.0, &self.e, udot, 1.0);
    }

    /// The elements outside their linear regime, into `out`.
    fn active_into(&self, regimes: &[usize], out: &mut Vec<usize>) {
        out.clear();
        out.extend((0..regimes.len()).filter(|&j| !self.is_linear(j, regimes[j])));
    }

    fn all_linear(&self, regimes: &[usize]) -> bool {
        regimes.iter().enumerate().all(|(j, &r)| self.is_linear(j, r))
    }

    /// `Δf` of the frozen regimes at `(e, v)`.
    fn law(&self, regimes: &[usize], e: &[f64], v: &[f64], f: &mut [f64]) {
        for (j, &r) in regimes.iter().enumerate() {
            let (al, be, ga) = self.deviation[j][r];
            f[j] = if (al, be, ga) == (0.0, 0.0, 0.0) {
                0.0
            } else {
                al + be * e[j] + ga * v[j]
            };
        }
    }

    /// `ṡ = A s + B₀ u + B₁ u̇ + G Δf`.
    fn rate(&self, s: &DVector<f64>, u: &DVector<f64>, udot: &DVector<f64>, f: &DVector<f64>) -> DVector<f64> {
        let mut r = &self.ss.a * s;
        r.gemv(1.0, &self.ss.b0, u, 1.0);
        r.gemv(1.0, &self.ss.b1, udot, 1.0);
        r.gemv(1.0, &self.g, f, 1.0);
        r
    }

    /// The corrector's Jacobian `I − diag(β)P − diag(γ)Q` of the frozen regimes, factorised.
    fn jacobian(&self, m: &StepMatrices, regimes: &[usize]) -> LU<f64, Dyn, Dyn> {
        let ne = regimes.len();
        let mut jac = DMatrix::identity(ne, ne);
        for (j, &r) in regimes.iter().enumerate() {
            let (_, be, ga) = self.deviation[j][r];
            for l in 0..ne {
                jac[(j, l)] -= be * m.p[(j, l)] + ga * m.q[(j, l)];
            }
        }
        jac.lu()
    }

    /// One (sub-)step with frozen regimes: predictor, then the Newton corrector on `Δf_b`.
    #[allow(clippy::too_many_arguments)]
    fn substep(
        &self,
        m: &StepMatrices,
        s_a: &DVector<f64>,
        u_a: &DVector<f64>,
        u_b: &DVector<f64>,
        udot: &DVector<f64>,
        f_a: &DVector<f64>,
        regimes: &[usize],
        work: &mut Work,
        out: &mut End,
    ) -> Result<bool, Error> {
        out.s.gemv(1.0, &m.phi, s_a, 0.0);
        out.s.gemv(1.0, &m.g0u, u_a, 1.0);
        out.s.gemv(1.0, &m.g1u, u_b, 1.0);
        if self.all_linear(regimes) {
            out.f.fill(0.0);
            self.project(&out.s, u_b, udot, &mut out.e, &mut out.v);
            return Ok(false);
        }
        out.s.gemv(1.0, &m.g0f, f_a, 1.0);
        self.project(&out.s, u_b, udot, &mut work.e0, &mut work.v0);
        // The full step's Jacobian depends on the regimes only: kept while they stay.
        let fresh;
        let lu = if std::ptr::eq(m, &self.stepping().full) {
            if work.full_lu.as_ref().is_none_or(|(r, _)| r != regimes) {
                work.full_lu = Some((regimes.to_vec(), self.jacobian(m, regimes)));
            }
            &work.full_lu.as_ref().expect("just set").1
        } else {
            fresh = self.jacobian(m, regimes);
            &fresh
        };
        let f = &mut work.f;
        f.copy_from(f_a);
        let mut converged = false;
        for _ in 0..MAX_CORRECTOR_ITERATIONS {
            work.e.copy_from(&work.e0);
            work.e.gemv(1.0, &m.p, f, 1.0);
            work.v.copy_from(&work.v0);
            work.v.gemv(1.0, &m.q, f, 1.0);
            self.law(regimes, work.e.as_slice(), work.v.as_slice(), work.law.as_mut_slice());
            let mut scale = f.amax();
            for (j, &r) in regimes.iter().enumerate() {
                let (al, be, ga) = self.deviation[j][r];
                scale = scale
                    .max(al.abs())
                    .max((be * work.e[j]).abs())
                    .max((ga * work.v[j]).abs());
            }
            // The Newton update, in place of the residual `law − f`.
            let step = &mut work.law;
            *step -= &*f;
            if !lu.solve_mut(step) {
                return Err(Error::Numerical(
                    "the nonlinear corrector's Jacobian is singular".into(),
                ));
            }
            *f += &*step;
            if step.amax() <= CORRECTOR_TOLERANCE * scale {
                converged = true;
                break;
            }
        }
        if !converged {
            return Err(Error::Numerical(format!(
                "the nonlinear corrector did not converge to {CORRECTOR_TOLERANCE:e} in {MAX_CORRECTOR_ITERATIONS} iterations"
            )));
        }
        out.s.gemv(1.0, &m.g1f, f, 1.0);
        self.project(&out.s, u_b, udot, &mut out.e, &mut out.v);
        out.f.copy_from(f);
        Ok(true)
    }

    /// Elements that have left their regime at `end` into one with a different law; elements
    /// that crossed into a regime with the same law are relabelled in `regimes`.
    fn flagged(&self, regimes: &mut [usize], end: &End) -> Vec<usize> {
        let mut out = Vec::new();
        self.flagged_into(regimes, end.e.as_slice(), end.v.as_slice(), &mut out);
        out
    }

    /// [`Self::flagged`] at deflections `e` and rates `v`, into `out`.
    fn flagged_into(&self, regimes: &mut [usize], e: &[f64], v: &[f64], out: &mut Vec<usize>) {
        out.clear();
        for (j, el) in self.elements.iter().enumerate() {
            let d = el.static_deflection_m + e[j];
            if el.law.margin(regimes[j], d, v[j]) < 0.0 {
                let r = el.law.classify(d, v[j]);
                if self.deviation[j][r] == self.deviation[j][regimes[j]] {
                    regimes[j] = r;
                } else {
                    out.push(j);
                }
            }
        }
    }

    /// Runs from state `s0` over the input, feeding each grid point's state and `Δf` to `sink`.
    /// The deviation recorded at a grid point is the end of the step that reaches it.
    pub fn run<I: InputSource + ?Sized, S: NonlinearSink + ?Sized>(
        &self,
        s0: &DVector<f64>,
        input: &mut I,
        sink: &mut S,
    ) -> Result<RunStats, Error> {
        self.run_in(s0, None, input, sink)
    }

    /// [`Self::run`], the elements starting in `regimes` when given (else classified at `s0`).
    fn run_in<I: InputSource + ?Sized, S: NonlinearSink + ?Sized>(
        &self,
        s0: &DVector<f64>,
        regimes: Option<&[usize]>,
        input: &mut I,
        sink: &mut S,
    ) -> Result<RunStats, Error> {
        if let Some(fast) = &self.stepping().fast {
            return fast.run(self, s0, regimes, input, sink);
        }
        let mut stats = RunStats::default();
        let n = input.n_steps();
        let (ns, nu, ne) = (self.ss.a.nrows(), self.ss.b0.ncols(), self.elements.len());
        if n == 0 {
            return Ok(stats);
        }
        if s0.len() != ns {
            return Err(Error::InvalidRequest(format!(
                "initial state has {} entries, the model {ns} states",
                s0.len()
            )));
        }
        let h = self.dt_s;
        let mut buf = vec![0.0; nu];
        input.fill(0, &mut buf);
        let mut u_a = DVector::from_column_slice(&buf);
        let mut u_b = u_a.clone();
        if n > 1 {
            input.fill(1, &mut buf);
            u_b.copy_from_slice(&buf);
        }
        let mut udot = (&u_b - &u_a) / h;
        let mut s = s0.clone();
        let (mut e, mut v) = (DVector::zeros(ne), DVector::zeros(ne));
        self.project(&s, &u_a, &udot, &mut e, &mut v);
        let mut regimes: Vec<usize> = match regimes {
            Some(r) => r.to_vec(),
            None => (0..ne)
                .map(|j| {
                    self.elements[j]
                        .law
                        .classify(self.elements[j].static_deflection_m + e[j], v[j])
                })
                .collect(),
        };
        let mut f = DVector::zeros(ne);
        self.law(&regimes, e.as_slice(), v.as_slice(), f.as_mut_slice());
        sink.record(
            0,
            &GridPoint {
                state: StateRepr::Physical(s.as_slice()),
                deviation_n: f.as_slice(),
            },
        );
        let mut end = End {
            s: DVector::zeros(ns),
            f: DVector::zeros(ne),
            e: DVector::zeros(ne),
            v: DVector::zeros(ne),
        };
        let mut work = Work::new(ne);
        for k in 0..n.saturating_sub(1) {
            if k > 0 {
                input.fill(k + 1, &mut buf);
                u_b.copy_from_slice(&buf);
                udot.copy_from(&u_b);
                udot -= &u_a;
                udot /= h;
                // The input's slope changes at a grid point: a rate-dependent regime may jump here.
                // The deflection is the one the last step ended on; its rate takes the new slope.
                e.copy_from(&end.e);
                self.deflection_rate(&s, &u_a, &udot, &mut v);
                self.grid_point_switches(k as f64 * h, &mut regimes, e.as_slice(), v.as_slice(), &mut stats);
                self.law(&regimes, e.as_slice(), v.as_slice(), f.as_mut_slice());
            }
            self.step(
                k,
                &s,
                &u_a,
                &u_b,
                &udot,
                &f,
                &mut regimes,
                &mut work,
                &mut end,
                &mut stats,
            )?;
            s.copy_from(&end.s);
            f.copy_from(&end.f);
            sink.record(
                k + 1,
                &GridPoint {
                    state: StateRepr::Physical(s.as_slice()),
                    deviation_n: f.as_slice(),
                },
            );
            std::mem::swap(&mut u_a, &mut u_b);
        }
        Ok(stats)
    }

    /// Advances grid step `k` from `s_a`, splitting it at events.
    #[allow(clippy::too_many_arguments)]
    fn step(
        &self,
        k: usize,
        s_a: &DVector<f64>,
        u_a: &DVector<f64>,
        u_b: &DVector<f64>,
        udot: &DVector<f64>,
        f_a: &DVector<f64>,
        regimes: &mut [usize],
        work: &mut Work,
        end: &mut End,
        stats: &mut RunStats,
    ) -> Result<(), Error> {
        let h = self.dt_s;
        let mut active = self.substep(&self.stepping().full, s_a, u_a, u_b, udot, f_a, regimes, work, end)?;
        let mut flagged = self.flagged(regimes, end);
        if flagged.is_empty() {
            stats.active_steps += usize::from(active);
            return Ok(());
        }
        // Event-split step: [t, h] remains, from (s, u, f).
        let (mut t, mut s, mut u, mut f) = (0.0, s_a.clone(), u_a.clone(), f_a.clone());
        let mut mats: Option<StepMatrices> = None;
        let mut n_events = 0;
        loop {
            if n_events == MAX_EVENTS_PER_STEP {
                for &j in &flagged {
                    let el = &self.elements[j];
                    regimes[j] = el.law.classify(el.static_deflection_m + end.e[j], end.v[j]);
                }
                self.law(regimes, end.e.as_slice(), end.v.as_slice(), end.f.as_mut_slice());
                stats.unresolved_steps += 1;
                break;
            }
            let len = h - t;
            let tau = self.locate(&flagged, regimes, len, &s, &u, udot, &f, end);
            // The sub-step to the event (skipped when the event is at its start).
            let mut at = End {
                s: s.clone(),
                f: f.clone(),
                e: DVector::zeros(f.len()),
                v: DVector::zeros(f.len()),
            };
            let u_tau = u_a + (u_b - u_a) * ((t + tau) / h);
            if tau > 0.0 {
                let m = self.matrices(tau);
                active |= self.substep(&m, &s, &u, &u_tau, udot, &f, regimes, work, &mut at)?;
                stats.sub_steps += 1;
            } else {
                let (mut e, mut v) = (std::mem::take(&mut at.e), std::mem::take(&mut at.v));
                self.project(&s, &u, udot, &mut e, &mut v);
                (at.e, at.v) = (e, v);
            }
            // Switch every flagged element whose margin is spent at the event (at least one).
            let mut switched = false;
            let mut nearest = (f64::INFINITY, flagged[0]);
            for &j in &flagged {
                let el = &self.elements[j];
                let d = el.static_deflection_m + at.e[j];
                let g = el.law.margin(regimes[j], d, at.v[j]);
                if g < nearest.0 {
                    nearest = (g, j);
                }
                if g <= 0.0 {
                    switched = true;
                    self.switch(j, regimes, &at, k as f64 * h + t + tau, stats);
                }
            }
            if !switched {
                self.switch(nearest.1, regimes, &at, k as f64 * h + t + tau, stats);
            }
            n_events += 1;
            t += tau;
            s = at.s;
            u = u_tau;
            self.law(regimes, at.e.as_slice(), at.v.as_slice(), f.as_mut_slice());
            // The remainder of the step.
            if h - t <= 1e-3 * EVENT_TOLERANCE_S {
                end.s.copy_from(&s);
                end.f.copy_from(&f);
                end.e.copy_from(&at.e);
                end.v.copy_from(&at.v);
                break;
            }
            let m = mats.insert(self.matrices(h - t));
            active |= self.substep(m, &s, &u, u_b, udot, &f, regimes, work, end)?;
            stats.sub_steps += 1;
            flagged = self.flagged(regimes, end);
            if flagged.is_empty() {
                break;
            }
        }
        stats.active_steps += usize::from(active);
        Ok(())
    }

    /// At a grid point the input's slope changes, so a rate-dependent regime may jump: every
    /// element whose margin is spent at deflections `e` and rates `v` (the new slope's) takes the
    /// regime it is in, an event when the law changes.
    fn grid_point_switches(&self, time_s: f64, regimes: &mut [usize], e: &[f64], v: &[f64], stats: &mut RunStats) {
        self.grid_point_switches_of(0..self.elements.len(), time_s, regimes, e, v, stats);
    }

    /// [`Self::grid_point_switches`] of the elements `candidates` only.
    fn grid_point_switches_of(
        &self,
        candidates: impl IntoIterator<Item = usize>,
        time_s: f64,
        regimes: &mut [usize],
        e: &[f64],
        v: &[f64],
        stats: &mut RunStats,
    ) {
        for j in candidates {
            let el = &self.elements[j];
            let d = el.static_deflection_m + e[j];
            if el.law.margin(regimes[j], d, v[j]) < 0.0 {
                let r = el.law.classify(d, v[j]);
                if self.deviation[j][r] != self.deviation[j][regimes[j]] {
                    stats.events.push(Event {
                        time_s,
                        element: j,
                        from: regimes[j],
                        to: r,
                        deflection_m: d,
                        rate_m_s: v[j],
                    });
                }
                regimes[j] = r;
            }
        }
    }

    fn switch(&self, j: usize, regimes: &mut [usize], at: &End, time_s: f64, stats: &mut RunStats) {
        self.switch_at(j, regimes, at.e[j], at.v[j], time_s, stats);
    }

    /// Element `j` crosses into the neighbouring regime at deflection `e` (from static
    /// equilibrium) and rate `v`: an event.
    fn switch_at(&self, j: usize, regimes: &mut [usize], e: f64, v: f64, time_s: f64, stats: &mut RunStats) {
        let el = &self.elements[j];
        let d = el.static_deflection_m + e;
        let to = el.law.across(regimes[j], d, v);
        stats.events.push(Event {
            time_s,
            element: j,
            from: regimes[j],
            to,
            deflection_m: d,
            rate_m_s: v,
        });
        regimes[j] = to;
    }

    /// The first time in `[0, len]` at which a flagged element's margin reaches zero, on the cubic
    /// Hermite interpolant of the sub-step from `(s, u, f)` to `end`; Illinois to
    /// [`EVENT_TOLERANCE_S`]. Returns the end of the final bracket on which the margin is ≤ 0.
    #[allow(clippy::too_many_arguments)]
    fn locate(
        &self,
        flagged: &[usize],
        regimes: &[usize],
        len: f64,
        s: &DVector<f64>,
        u: &DVector<f64>,
        udot: &DVector<f64>,
        f: &DVector<f64>,
        end: &End,
    ) -> f64 {
        let u_end = u + udot * len;
        let sd_a = self.rate(s, u, udot, f);
        let sd_b = self.rate(&end.s, &u_end, udot, &end.f);
        // Δf is linear over the sub-step, so s̈ = A ṡ + B₀ u̇ + G (Δf_b − Δf_a)/L and δ̈ = D s̈.
        let ne = f.len();
        let (mut e_a, mut v_a) = (DVector::zeros(ne), DVector::zeros(ne));
        self.project(s, u, udot, &mut e_a, &mut v_a);
        let acc = |sd: &DVector<f64>| {
            let mut a = &self.dv * sd;
            a.gemv(1.0, &self.dvu, udot, 1.0);
            a
        };
        let (acc_a, acc_b) = (acc(&sd_a), acc(&sd_b));
        // Per flagged element: (δ_a, δ̇_a, δ_b, δ̇_b, δ̈_a, δ̈_b).
        let ends: Vec<[f64; 6]> = flagged
            .iter()
            .map(|&j| {
                let d0 = self.elements[j].static_deflection_m;
                [d0 + e_a[j], v_a[j], d0 + end.e[j], end.v[j], acc_a[j], acc_b[j]]
            })
            .collect();
        self.first_crossing(flagged, regimes, len, &ends)
    }

    /// The first time in `[0, len]` at which a flagged element's margin reaches zero, on the cubic
    /// Hermite interpolant through `ends[i] = (δ_a, δ̇_a, δ_b, δ̇_b, δ̈_a, δ̈_b)` of `flagged[i]`;
    /// Illinois to [`EVENT_TOLERANCE_S`]. Returns the end of the final bracket on which the margin
    /// is ≤ 0.
    fn first_crossing(&self, flagged: &[usize], regimes: &[usize], len: f64, ends: &[[f64; 6]]) -> f64 {
        let nf = flagged.len();
        let margin = |tau: f64| -> f64 {
            let th = tau / len;
            let (t2, t3) = (th * th, th * th * th);
            let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
            let h10 = t3 - 2.0 * t2 + th;
            let h01 = -2.0 * t3 + 3.0 * t2;
            let h11 = t3 - t2;
            let mut g = f64::INFINITY;
            for (i, &j) in flagged.iter().enumerate().take(nf) {
                let [da, va, db, vb, aa, ab] = ends[i];
                let d = h00 * da + h10 * len * va + h01 * db + h11 * len * vb;
                let v = h00 * va + h10 * len * aa + h01 * vb + h11 * len * ab;
                g = g.min(self.elements[j].law.margin(regimes[j], d, v));
            }
            g
        };
        let (mut a, mut b) = (0.0, len);
        let mut ga = margin(a);
        let mut gb = margin(b);
        if ga <= 0.0 {
            return 0.0;
        }
        if gb > 0.0 {
            // The interpolant misses the sign change the step found: take the step's end.
            return len;
        }
        let mut side = 0i8;
        for _ in 0..200 {
            if b - a <= EVENT_TOLERANCE_S {
                break;
            }
            let mut c = b - gb * (b - a) / (gb - ga);
            if !(c > a && c < b) {
                c = 0.5 * (a + b);
            }
            let gc = margin(c);
            if gc > 0.0 {
                a = c;
                ga = gc;
                if side == 1 {
                    gb *= 0.5;
                }
                side = 1;
            } else {
                b = c;
                gb = gc;
                if side == -1 {
                    ga *= 0.5;
                }
                side = -1;
                if gc == 0.0 {
                    break;
                }
            }
        }
        b
    }
}

/// What a solver element stands for in the vehicle (see [`from_vehicle`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The unilateral contact of wheel `wheel`'s tyre (`lift_off = true`).
    Contact {
        /// Index of the wheel.
        wheel: usize,
    },
    /// A spring table.
    Spring,
    /// A bilinear damper.
    Damper,
    /// A stop.
    Stop(StopSide),
}

/// A solver element and where it comes from in the vehicle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Origin {
    /// Index of the vehicle element.
    pub element: usize,
    /// What it models.
    pub role: Role,
}

/// The solver elements of `vehicle`'s nonlinear laws, from the geometry of its assembly `asm`
/// (states `s = [x; ẋ]`, inputs the road under each wheel, as `StateSpace::from_assembly`).
///
/// A vehicle element whose ends move by `g_upperᵀx` and `g_lowerᵀx` (or the road `u_w`) has the
/// compression `e = dᵀx (+ u_w)` from static equilibrium with `d = g_lower − g_upper` (as
/// `assemble.rs` builds `K = Σ k d dᵀ`), so `D = [dᵀ, 0]`, `E` is 1 at its wheel for a tyre
/// (0 else), and a compressive force `F` is the generalised force `−d F`, so `G = [0; −M⁻¹d]`.
/// Each law of an element is one solver element on these rows:
/// - `lift_off`: [`Law::Contact`] with the tyre's stiffness and damping, held as they are, and
///   `δ₀ = dᵀx_s`, the tyre's static compression (static force over stiffness);
/// - `stiffness_table`: [`Law::SpringTable`] on the deflection from static equilibrium
///   (`δ₀ = 0`), held at the element's stiffness (the table's slope at the static point);
/// - bilinear `damping_n_s_m`: [`Law::BilinearDamper`], held at the element's damping (the mean
///   of the two rates);
/// - `damping_table`: [`Law::DamperTable`], held at the element's damping (the table's slope at
///   zero velocity);
/// - `stops`: one [`Law::Stop`] per clearance (`δ₀ = 0`: clearances from static equilibrium),
///   held at zero (the linear model has no stops).
///
/// The element's own linear spring and damper stay in the state space; the laws enter as the
/// deviation of their force from that held law.
pub fn from_vehicle(vehicle: &Vehicle, asm: &Assembly) -> (Vec<Element>, Vec<Origin>) {
    let n = asm.mass.len();
    let nw = vehicle.wheels.len();
    let mut elements = Vec::new();
    let mut origins = Vec::new();
    for (i, el) in vehicle.elements.iter().enumerate() {
        let nl = &el.nonlinear;
        if nl.is_linear() {
            continue;
        }
        let d = vehicle.element_geometry(i);
        let mut rows = DVector::zeros(2 * n);
        rows.rows_mut(0, n).copy_from(&d);
        let mut per_input = DVector::zeros(nw);
        if let Lower::Road(w) = el.lower {
            per_input[w] = 1.0;
        }
        let mut column = DVector::zeros(2 * n);
        for k in 0..n {
            column[n + k] = -d[k] / asm.mass[k];
        }
        let mut push = |suffix: &str, law: Law, held: HeldLaw, static_deflection_m: f64, role: Role| {
            elements.push(Element {
                name: format!("{} ({suffix})", el.name),
                law,
                held,
                static_deflection_m,
                deflection_per_state: rows.clone(),
                deflection_per_input: per_input.clone(),
                force_column: column.clone(),
            });
            origins.push(Origin { element: i, role });
        };
        if nl.lift_off
            && let Lower::Road(wheel) = el.lower
        {
            push(
                "contact",
                Law::Contact {
                    stiffness_n_m: el.stiffness_n_m,
                    damping_n_s_m: el.damping_n_s_m,
                },
                HeldLaw {
                    stiffness_n_m: el.stiffness_n_m,
                    damping_n_s_m: el.damping_n_s_m,
                },
                d.dot(&asm.static_displacement),
                Role::Contact { wheel },
            );
        }
        if let Some(points) = &nl.stiffness_table {
            push(
                "spring table",
                Law::SpringTable { points: points.clone() },
                HeldLaw {
                    stiffness_n_m: el.stiffness_n_m,
                    damping_n_s_m: 0.0,
                },
                0.0,
                Role::Spring,
            );
        }
        if let Some((compression_n_s_m, rebound_n_s_m)) = nl.bilinear_damping {
            push(
                "damper",
                Law::BilinearDamper {
                    compression_n_s_m,
                    rebound_n_s_m,
                },
                HeldLaw {
                    stiffness_n_m: 0.0,
                    damping_n_s_m: el.damping_n_s_m,
                },
                0.0,
                Role::Damper,
            );
        }
        if let Some(points) = &nl.damping_table {
            push(
                "damper table",
                Law::DamperTable { points: points.clone() },
                HeldLaw {
                    stiffness_n_m: 0.0,
                    damping_n_s_m: el.damping_n_s_m,
                },
                0.0,
                Role::Damper,
            );
        }
        if let Some(st) = nl.stops {
            for (side, clearance, suffix) in [
                (StopSide::Compression, st.compression_m, "bump stop"),
                (StopSide::Rebound, st.rebound_m, "rebound stop"),
            ] {
                if let Some(clearance_m) = clearance {
                    push(
                        suffix,
                        Law::Stop {
                            side,
                            clearance_m,
                            stiffness_n_m: st.stiffness_n_m,
                            damping_n_s_m: st.damping_n_s_m,
                        },
                        HeldLaw::default(),
                        0.0,
                        Role::Stop(side),
                    );
                }
            }
        }
    }
    (elements, origins)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The margin's affine pieces (what the linear path reads as outputs of the recursion) give
    /// the margin itself, for every law and regime, over deflections and rates around each
    /// boundary.
    #[test]
    fn margin_pieces_give_the_margin() {
        let table = vec![(-0.05, -1000.0), (0.0, 0.0), (0.03, 900.0), (0.1, 5000.0)];
        let laws = [
            Law::Contact {
                stiffness_n_m: 2e5,
                damping_n_s_m: 300.0,
            },
            Law::Stop {
                side: StopSide::Compression,
                clearance_m: 0.02,
                stiffness_n_m: 1e5,
                damping_n_s_m: 400.0,
            },
            Law::Stop {
                side: StopSide::Rebound,
                clearance_m: 0.03,
                stiffness_n_m: 1e5,
                damping_n_s_m: 0.0,
            },
            Law::BilinearDamper {
                compression_n_s_m: 1000.0,
                rebound_n_s_m: 3000.0,
            },
            Law::SpringTable { points: table.clone() },
            Law::DamperTable { points: table },
        ];
        let mut checked = 0;
        for law in &laws {
            for r in 0..law.n_regimes() {
                let (combine, pieces) = law.margin_pieces(r);
                for i in 0..41 {
                    for k in 0..41 {
                        let (d, v) = (-0.12 + 0.006 * i as f64, -0.6 + 0.03 * k as f64);
                        let values = pieces.iter().map(|(a, b, c)| a + b * d + c * v);
                        let m = match combine {
                            Pieces::Least => values.fold(f64::INFINITY, f64::min),
                            Pieces::Most => values.fold(f64::NEG_INFINITY, f64::max),
                        };
                        let want = law.margin(r, d, v);
                        assert!(
                            (m - want).abs() <= 1e-12 * want.abs().max(1.0) || (m.is_infinite() && want.is_infinite()),
                            "{law:?} regime {r} at ({d}, {v}): pieces {m}, margin {want}"
                        );
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 10_000);
    }

    /// `Recursion::run_until` stops where its sink refuses a step and gives back the state of
    /// the step before, which the outputs (here the state itself) confirm.
    #[test]
    fn run_until_gives_back_the_state_before_the_refused_step() {
        use crate::dynamics::simulate::{FnInput, Method, OutputSink, Recursion};
        struct Until {
            stop_at: usize,
            seen: Vec<Vec<f64>>,
            done: bool,
        }
        impl OutputSink for Until {
            fn record(&mut self, k: usize, y: &[f64]) {
                self.done = k == self.stop_at;
                self.seen.push(y.to_vec());
            }
            fn finished(&self) -> bool {
                self.done
            }
        }
        let (ss, _) = quarter_car();
        for method in [Method::Modal, Method::Dense] {
            let rec = Recursion::new(&ss, 1e-3, method).unwrap();
            let road = |k: usize, u: &mut [f64]| u[0] = 0.05 * (k as f64 * 0.013).sin();
            let mut sink = Until {
                stop_at: 700,
                seen: Vec::new(),
                done: false,
            };
            let (k, s) = rec
                .run_until(&mut FnInput { n_steps: 2000, f: road }, &mut sink)
                .unwrap();
            assert_eq!((k, sink.seen.len()), (700, 701));
            // The outputs are the states (C = I, D = 0): step 699's is the state given back.
            let y = &sink.seen[699];
            let worst = (0..4).map(|i| (y[i] - s[i]).abs()).fold(0.0, f64::max);
            let scale = y.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            assert!(worst <= 1e-12 * scale, "{method:?}: {worst:e} of {scale:e}");
            let mut never = Until {
                stop_at: usize::MAX,
                seen: Vec::new(),
                done: false,
            };
            assert!(
                rec.run_until(&mut FnInput { n_steps: 50, f: road }, &mut never)
                    .is_none()
            );
        }
    }
    use crate::dynamics::simulate::{FnInput, Method, Recorder, Recursion, WheelSeries};
    use std::f64::consts::PI;

    const G_M_S2: f64 = 9.81;

    /// A state space with the given `A`, `B₀`, `B₁`, every state as an output and a zero static
    /// gain (the tests start from states they give).
    fn system(a: DMatrix<f64>, b0: DMatrix<f64>, b1: DMatrix<f64>) -> StateSpace {
        let (ns, m) = (a.nrows(), b0.ncols());
        StateSpace {
            a,
            b0,
            b1,
            c: DMatrix::identity(ns, ns),
            d0: DMatrix::zeros(ns, m),
            d1: DMatrix::zeros(ns, m),
            static_gain: DMatrix::zeros(ns / 2, m),
            state_names: (0..ns).map(|i| format!("s{i}")).collect(),
            output_names: (0..ns).map(|i| format!("s{i}")).collect(),
        }
    }

    fn element(law: Law, held: HeldLaw, static_deflection_m: f64, d: &[f64], e: &[f64], g: &[f64]) -> Element {
        Element {
            name: "test".into(),
            law,
            held,
            static_deflection_m,
            deflection_per_state: DVector::from_column_slice(d),
            deflection_per_input: DVector::from_column_slice(e),
            force_column: DVector::from_column_slice(g),
        }
    }

    /// Runs `n` steps from `s0` with input `u(k)` (one input).
    fn run(solver: &Solver, s0: &[f64], n: usize, u: impl Fn(usize) -> f64) -> (Trajectory, RunStats) {
        let mut traj = Trajectory::default();
        let mut input = FnInput {
            n_steps: n,
            f: |k: usize, out: &mut [f64]| out[0] = u(k),
        };
        let stats = solver
            .run(&DVector::from_column_slice(s0), &mut input, &mut traj)
            .unwrap();
        (traj, stats)
    }

    /// A free mass, 1 kg, 2 states `[x, ẋ]`, with gravity as the constant input `u = 1`
    /// (`B₀ = [0, −g]`) or without it.
    fn free_mass(gravity: bool) -> StateSpace {
        system(
            DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]),
            DMatrix::from_row_slice(2, 1, &[0.0, if gravity { -G_M_S2 } else { 0.0 }]),
            DMatrix::zeros(2, 1),
        )
    }

    fn sci(x: &[f64]) -> Vec<String> {
        x.iter().map(|e| format!("{e:.1e}")).collect()
    }

    fn rel(x: f64, want: f64) -> f64 {
        (x - want).abs() / want.abs()
    }

    #[test]
    fn a_mass_dropped_on_a_unilateral_spring_bounces_as_the_closed_form() {
        // Mass m on a spring k that only pushes; x is the height of the mass above the spring's
        // top (δ = −x), dropped from rest at x = h under gravity. Closed form:
        //   touch-down t₁ = √(2h/g) at speed v₀ = √(2gh);
        //   in contact y = x + mg/k oscillates at ω = √(k/m) from y₀ = mg/k, ẏ = −v₀, and leaves
        //   at y = y₀, ẏ = +v₀: contact time t_c = 2(π − φ)/ω, φ = atan2(v₀/ω, mg/k)
        //   (→ π/ω as gravity's share mg/k → 0);
        //   flight 2v₀/g; lift-off at v₀, so the rebound height is v₀²/(2g) = h (undamped).
        let (m, k, h) = (1.0, 1e4, 0.05);
        let contact = element(
            Law::Contact {
                stiffness_n_m: k,
                damping_n_s_m: 0.0,
            },
            HeldLaw::default(),
            0.0,
            &[-1.0, 0.0],
            &[0.0],
            &[0.0, 1.0 / m],
        );
        let dt = 1e-5;
        let solver = Solver::new(&free_mass(true), vec![contact.clone()], dt).unwrap();
        let (traj, stats) = run(&solver, &[h, 0.0], 40_000, |_| 1.0);
        let ev = &stats.events;
        assert_eq!(
            ev.iter().map(|e| (e.from, e.to)).collect::<Vec<_>>(),
            [(0, 1), (1, 0), (0, 1), (1, 0)]
        );
        let omega = (k / m).sqrt();
        let v0 = (2.0 * G_M_S2 * h).sqrt();
        let t1 = (2.0 * h / G_M_S2).sqrt();
        let tc = 2.0 * (PI - (v0 / omega).atan2(m * G_M_S2 / k)) / omega;
        let flight = 2.0 * v0 / G_M_S2;
        let errors = [
            rel(ev[0].time_s, t1),
            rel(ev[1].time_s - ev[0].time_s, tc),
            rel(ev[2].time_s - ev[1].time_s, flight),
            rel(ev[3].time_s - ev[2].time_s, tc),
            // δ̇ = −ẋ at lift-off.
            rel(ev[1].rate_m_s.powi(2) / (2.0 * G_M_S2), h),
        ];
        // The apex of the second flight on the grid (grid error ≤ g·dt²/8 ≈ 1e-10 m).
        let apex = traj.states[(ev[1].time_s / dt) as usize..(ev[2].time_s / dt) as usize]
            .iter()
            .map(|s| s[0])
            .fold(f64::NEG_INFINITY, f64::max);
        let apex_error = rel(apex, h);
        eprintln!(
            "drop: relative errors t₁, t_c, flight, t_c, height {:?}, apex {apex_error:.1e}; {stats:?}",
            sci(&errors)
        );
        assert!(errors.iter().all(|e| *e < 1e-6) && apex_error < 1e-6);

        // Weightless, thrown at the spring at 1 m/s from 1 mm: contact time exactly π/ω.
        let solver = Solver::new(&free_mass(false), vec![contact], dt).unwrap();
        let (_, stats) = run(&solver, &[1e-3, -1.0], 4_000, |_| 0.0);
        let ev = &stats.events;
        assert_eq!(ev.len(), 2);
        let e_touch = rel(ev[0].time_s, 1e-3);
        let e_contact = rel(ev[1].time_s - ev[0].time_s, PI / omega);
        let e_speed = rel(ev[1].rate_m_s, -1.0);
        eprintln!("weightless: relative errors touch {e_touch:.1e}, contact {e_contact:.1e}, speed {e_speed:.1e}");
        assert!(e_touch < 1e-9 && e_contact < 1e-6 && e_speed < 1e-6);
    }

    #[test]
    fn a_bilinear_oscillator_has_the_period_of_its_two_half_oscillators() {
        // ẍ = −f(x)/m with f = k₁x for x ≥ 0 (held in A) and k₂x for x < 0 (a two-segment
        // table): each half is half a period of its own oscillator, T = π/ω₁ + π/ω₂ = 0.75 s
        // for ω₁ = 4π, ω₂ = 2π rad/s. The crossings of x = 0 are the table's events.
        let (k1, k2) = ((4.0 * PI).powi(2), (2.0 * PI).powi(2));
        let spring = element(
            Law::SpringTable {
                points: vec![(-1.0, -k2), (0.0, 0.0), (1.0, k1)],
            },
            HeldLaw {
                stiffness_n_m: k1,
                damping_n_s_m: 0.0,
            },
            0.0,
            &[1.0, 0.0],
            &[0.0],
            &[0.0, -1.0],
        );
        let ss = system(
            DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -k1, 0.0]),
            DMatrix::zeros(2, 1),
            DMatrix::zeros(2, 1),
        );
        let solver = Solver::new(&ss, vec![spring], 1e-4).unwrap();
        let (_, stats) = run(&solver, &[0.01, 0.0], 16_000, |_| 0.0);
        let t: Vec<f64> = stats.events.iter().map(|e| e.time_s).collect();
        assert!(t.len() >= 4, "{t:?}");
        let period = PI / k1.sqrt() + PI / k2.sqrt();
        let errors = [rel(t[2] - t[0], period), rel(t[3] - t[1], period), rel(t[0], 0.125)];
        eprintln!(
            "bilinear oscillator: relative errors of two periods and the first crossing {:?}",
            sci(&errors)
        );
        assert!(errors.iter().all(|e| *e < 1e-6));
    }

    /// Spring-mass (1 kg, 1 Hz) with an asymmetric damper (compression held in `A`).
    fn asymmetric(c_c: f64, c_r: f64) -> (StateSpace, Element) {
        let k = (2.0 * PI).powi(2);
        let ss = system(
            DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -k, -c_c]),
            DMatrix::zeros(2, 1),
            DMatrix::zeros(2, 1),
        );
        let damper = element(
            Law::BilinearDamper {
                compression_n_s_m: c_c,
                rebound_n_s_m: c_r,
            },
            HeldLaw {
                stiffness_n_m: 0.0,
                damping_n_s_m: c_c,
            },
            0.0,
            &[1.0, 0.0],
            &[0.0],
            &[0.0, -1.0],
        );
        (ss, damper)
    }

    #[test]
    fn an_asymmetric_damper_decays_each_half_cycle_by_its_own_damping_ratio() {
        // Between two extrema the velocity keeps its sign, so the motion is that of a linear
        // oscillator with the damping of that direction, started at rest: the next extremum is
        // −x₀·exp(−ζπ/√(1−ζ²)), ζ = c/(2√(km)). The extrema are the damper's events (ẋ = 0).
        let (c_c, c_r) = (0.6, 1.8);
        let (ss, damper) = asymmetric(c_c, c_r);
        let solver = Solver::new(&ss, vec![damper], 5e-4).unwrap();
        let (_, stats) = run(&solver, &[0.01, 0.0], 5_000, |_| 0.0);
        let ev = &stats.events;
        assert!(ev.len() >= 5, "{ev:?}");
        assert_eq!(ev[0].time_s, 0.0);
        let omega = 2.0 * PI;
        let mut worst = 0.0f64;
        for w in ev.windows(2).take(4) {
            let c = if w[0].to == 0 { c_c } else { c_r };
            let zeta = c / (2.0 * omega);
            let want = (-zeta * PI / (1.0 - zeta * zeta).sqrt()).exp();
            let got = -w[1].deflection_m / w[0].deflection_m;
            worst = worst.max(rel(got, want));
        }
        eprintln!("asymmetric damper: worst relative error of the half-cycle decays {worst:.1e}");
        assert!(worst < 1e-4);
    }

    /// Progressive spring (k to 30 mm, 3k beyond, k in extension) with the asymmetric damper.
    fn progressive(k: f64) -> Element {
        element(
            Law::SpringTable {
                points: vec![
                    (-0.05, -0.05 * k),
                    (0.0, 0.0),
                    (0.03, 0.03 * k),
                    (0.1, 0.03 * k + 0.07 * 3.0 * k),
                ],
            },
            HeldLaw {
                stiffness_n_m: k,
                damping_n_s_m: 0.0,
            },
            0.0,
            &[1.0, 0.0],
            &[0.0],
            &[0.0, -1.0],
        )
    }

    /// `∫₀^δ f` of a table, m·N = J, exact for the piecewise-linear law.
    fn table_energy_j(law: &Law, d: f64) -> f64 {
        let Law::SpringTable { points } = law else {
            unreachable!()
        };
        let cuts: Vec<f64> = points
            .iter()
            .map(|p| p.0)
            .filter(|x| *x > d.min(0.0) && *x < d.max(0.0))
            .collect();
        let mut xs = vec![0.0];
        if d >= 0.0 {
            xs.extend(cuts);
        } else {
            xs.extend(cuts.into_iter().rev());
        }
        xs.push(d);
        xs.windows(2)
            .map(|w| 0.5 * (law.force_n(w[0], 0.0) + law.force_n(w[1], 0.0)) * (w[1] - w[0]))
            .sum()
    }

    #[test]
    fn a_nonlinear_free_decay_loses_the_energy_its_damper_dissipates() {
        // E = ½mẋ² + ∫₀ˣ f_spring; dE/dt = −f_damper·ẋ, so E(0) − E(T) = ∫₀ᵀ f_damper ẋ dt,
        // with f_damper = c_c ẋ + Δf_damper (held part plus deviation) from the run, integrated
        // by Simpson's rule over the grid.
        let k = (2.0 * PI).powi(2);
        let (ss, damper) = asymmetric(0.6, 1.8);
        let spring = progressive(k);
        let law = spring.law.clone();
        let dt = 1e-4;
        let solver = Solver::new(&ss, vec![spring, damper], dt).unwrap();
        let (traj, stats) = run(&solver, &[0.08, 0.0], 20_001, |_| 0.0);
        let energy = |s: &[f64]| 0.5 * s[1] * s[1] + table_energy_j(&law, s[0]);
        let power: Vec<f64> = traj
            .states
            .iter()
            .zip(&traj.deviation_n)
            .map(|(s, f)| (0.6 * s[1] + f[1]) * s[1])
            .collect();
        let n = power.len() - 1;
        assert_eq!(n % 2, 0);
        let simpson = dt / 3.0
            * (power[0]
                + power[n]
                + (1..n)
                    .map(|i| if i % 2 == 1 { 4.0 } else { 2.0 } * power[i])
                    .sum::<f64>());
        let lost = energy(&traj.states[0]) - energy(&traj.states[n]);
        let error = rel(lost, simpson);
        eprintln!(
            "energy: lost {lost:.9} J of {:.6} J, dissipated {simpson:.9} J, relative error {error:.1e}; {} events",
            energy(&traj.states[0]),
            stats.events.len()
        );
        assert!(stats.events.iter().any(|e| e.element == 0) && stats.events.iter().any(|e| e.element == 1));
        assert!(error < 1e-6);
    }

    #[test]
    fn halving_the_step_converges_at_second_order() {
        // The peak after one full cycle (the damper's third event) of the progressive, asymmetric
        // free decay at h, h/2, h/4. Observed: differences shrink 4× per halving (order ≈ 2, the
        // trapezoidal corrector's), and the last halving changes the peak by < 1e-6 relative.
        let k = (2.0 * PI).powi(2);
        let peak = |dt: f64| {
            let (ss, damper) = asymmetric(0.6, 1.8);
            let solver = Solver::new(&ss, vec![progressive(k), damper], dt).unwrap();
            let (_, stats) = run(&solver, &[0.08, 0.0], (1.2 / dt) as usize, |_| 0.0);
            stats
                .events
                .iter()
                .filter(|e| e.element == 1)
                .nth(2)
                .unwrap()
                .deflection_m
        };
        let p: Vec<f64> = [4e-4, 2e-4, 1e-4].iter().map(|dt| peak(*dt)).collect();
        let (d1, d2) = ((p[0] - p[1]).abs(), (p[1] - p[2]).abs());
        let order = (d1 / d2).log2();
        eprintln!("convergence: peaks {p:?}, changes {d1:.2e}, {d2:.2e}, observed order {order:.2}");
        assert!((1.7..2.3).contains(&order), "order {order}");
        assert!(d2 / p[2].abs() < 1e-6);
    }

    /// Quarter car (sprung 300 kg, unsprung 40 kg) with a tyre that can lift off, a bilinear
    /// damper with equal rates, a spring table collinear with `k_s` around static, and a bump stop.
    fn quarter_car() -> (StateSpace, Vec<Element>) {
        let (ms, mu, ks, cs, kt, ct) = (300.0, 40.0, 2e4, 1500.0, 2e5, 100.0);
        #[rustfmt::skip]
        let a = DMatrix::from_row_slice(4, 4, &[
            0.0, 0.0, 1.0, 0.0,
            0.0, 0.0, 0.0, 1.0,
            -ks / ms, ks / ms, -cs / ms, cs / ms,
            ks / mu, -(ks + kt) / mu, cs / mu, -(cs + ct) / mu,
        ]);
        let ss = system(
            a,
            DMatrix::from_row_slice(4, 1, &[0.0, 0.0, 0.0, kt / mu]),
            DMatrix::from_row_slice(4, 1, &[0.0, 0.0, 0.0, ct / mu]),
        );
        let susp_d = [-1.0, 1.0, 0.0, 0.0];
        let susp_g = [0.0, 0.0, 1.0 / ms, -1.0 / mu];
        let elements = vec![
            element(
                Law::Contact {
                    stiffness_n_m: kt,
                    damping_n_s_m: ct,
                },
                HeldLaw {
                    stiffness_n_m: kt,
                    damping_n_s_m: ct,
                },
                (ms + mu) * G_M_S2 / kt,
                &[0.0, -1.0, 0.0, 0.0],
                &[1.0],
                &[0.0, 0.0, 0.0, 1.0 / mu],
            ),
            element(
                Law::BilinearDamper {
                    compression_n_s_m: cs,
                    rebound_n_s_m: cs,
                },
                HeldLaw {
                    stiffness_n_m: 0.0,
                    damping_n_s_m: cs,
                },
                0.0,
                &susp_d,
                &[0.0],
                &susp_g,
            ),
            element(
                Law::SpringTable {
                    points: vec![(-0.25, -0.25 * ks), (0.125, 0.125 * ks), (0.25, 0.5 * ks)],
                },
                HeldLaw {
                    stiffness_n_m: ks,
                    damping_n_s_m: 0.0,
                },
                0.0,
                &susp_d,
                &[0.0],
                &susp_g,
            ),
            element(
                Law::Stop {
                    side: StopSide::Compression,
                    clearance_m: 0.05,
                    stiffness_n_m: 1e5,
                    damping_n_s_m: 500.0,
                },
                HeldLaw::default(),
                0.0,
                &susp_d,
                &[0.0],
                &susp_g,
            ),
        ];
        (ss, elements)
    }

    #[test]
    fn nothing_active_is_the_linear_recursion_bit_for_bit() {
        // A 5 mm half-sine bump: the tyre stays on the road, the stop is not reached, the table
        // stays on its held segment and the damper's rates are equal, so every step must be
        // s_{k+1} = Φs_k + Γ₀u_k + Γ₁u_{k+1} exactly, and equal simulate::Recursion to 1e-12.
        let (ss, elements) = quarter_car();
        let dt = 1e-3;
        let n = 1000;
        let road: Vec<f64> = (0..n)
            .map(|k| {
                let t = k as f64 * dt;
                if (0.1..0.3).contains(&t) {
                    0.005 * (PI * (t - 0.1) / 0.2).sin()
                } else {
                    0.0
                }
            })
            .collect();
        let solver = Solver::new(&ss, elements, dt).unwrap();
        assert!(solver.is_modal());
        // The dense reference bit for bit, the modal solver (what runs) to 1e-12.
        let (traj, stats) = run(&solver.reference(), &[0.0; 4], n, |k| road[k]);
        let (modal, modal_stats) = run(&solver, &[0.0; 4], n, |k| road[k]);
        for stats in [&stats, &modal_stats] {
            assert!(
                stats.events.is_empty() && stats.active_steps == 0 && stats.sub_steps == 0,
                "{stats:?}"
            );
        }
        assert!(
            traj.deviation_n
                .iter()
                .chain(&modal.deviation_n)
                .flatten()
                .all(|f| *f == 0.0)
        );
        let lin = Discretisation::first_order_hold(&ss, dt);
        let mut s = DVector::zeros(4);
        let mut next = DVector::zeros(4);
        for k in 0..n - 1 {
            assert_eq!(traj.states[k], s.as_slice().to_vec(), "step {k}");
            next.gemv(1.0, &lin.phi, &s, 0.0);
            next.gemv(1.0, &lin.gamma0, &DVector::from_element(1, road[k]), 1.0);
            next.gemv(1.0, &lin.gamma1, &DVector::from_element(1, road[k + 1]), 1.0);
            std::mem::swap(&mut s, &mut next);
        }
        // Each against the linear recursion of its own kind (a linear ride runs the modal one).
        for (name, traj, method) in [("dense", &traj, Method::Dense), ("modal", &modal, Method::Modal)] {
            let worst = from_recursion(&ss, dt, method, &road, traj);
            eprintln!("linear, {name} solver: largest difference from simulate::Recursion {worst:.1e} relative");
            assert!(worst <= 1e-12, "{name}");
        }
    }

    /// The largest difference of `traj`'s states from the linear recursion's (`ss` with every
    /// state as an output) over the one-input `road`, relative to the largest state.
    fn from_recursion(ss: &StateSpace, dt: f64, method: Method, road: &[f64], traj: &Trajectory) -> f64 {
        let rec = Recursion::new(ss, dt, method).unwrap();
        let mut out = Recorder::default();
        rec.run(
            &mut WheelSeries {
                elevations_m: std::slice::from_ref(&road.to_vec()),
            },
            &mut out,
        );
        let scale = out.values.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs()));
        let worst = (0..road.len())
            .flat_map(|k| (0..out.values.len()).map(move |i| (k, i)))
            .map(|(k, i)| (traj.states[k][i] - out.values[i][k]).abs())
            .fold(0.0f64, f64::max);
        worst / scale
    }

    /// The shared test quarter car with `edit` applied (pattern, replacement), resolved.
    fn vehicle_quarter_car(edits: &[(&str, &str)]) -> Vehicle {
        let mut text = include_str!("../../../tests/data/quarter-car.toml").to_string();
        for (from, to) in edits {
            assert_eq!(text.matches(from).count(), 1, "{from}");
            text = text.replacen(from, to, 1);
        }
        crate::vehicle::ModelDoc::parse(&text, crate::error::Origin::Text)
            .unwrap()
            .resolve(&crate::vehicle::SetChoice::Base)
            .unwrap()
    }

    #[test]
    fn a_vehicle_whose_laws_stay_linear_runs_the_linear_recursion() {
        // Lift-off on a tyre that stays loaded and very stiff stops never reached: nothing is
        // active, every step is the linear one, and the states equal simulate::Recursion's.
        let v = vehicle_quarter_car(&[
            (
                "stiffness_n_m = \"kt\"",
                "stiffness_n_m = \"kt\"\ndamping_n_s_m = 50.0\nlift_off = true",
            ),
            (
                "damping_n_s_m = \"cs\"",
                "damping_n_s_m = \"cs\"\nstops = { compression_m = 0.05, rebound_m = 0.05, stiffness_n_m = 1e8 }",
            ),
        ]);
        assert!(v.is_nonlinear());
        let asm = v.assemble().unwrap();
        let mut ss = StateSpace::from_assembly(&asm).unwrap();
        let (elements, origins) = from_vehicle(&v, &asm);
        // File order: the suspension's two stops, then the tyre's contact.
        let roles: Vec<Role> = origins.iter().map(|o| o.role).collect();
        assert_eq!(
            roles,
            [
                Role::Stop(StopSide::Compression),
                Role::Stop(StopSide::Rebound),
                Role::Contact { wheel: 0 }
            ]
        );
        // δ₀ of the tyre: its static force over its stiffness.
        let d0 = elements[2].static_deflection_m;
        assert!(rel(d0, asm.static_tyre_force_n[0] / 160000.0) < 1e-12, "{d0}");
        assert!(rel(asm.static_tyre_force_n[0], 285.0 * 9.80665) < 1e-12);
        let dt = 1e-3;
        let n = 1000;
        let road: Vec<f64> = (0..n)
            .map(|k| {
                let t = k as f64 * dt;
                if (0.1..0.3).contains(&t) {
                    0.005 * (PI * (t - 0.1) / 0.2).sin()
                } else {
                    0.0
                }
            })
            .collect();
        let solver = Solver::new(&ss, elements, dt).unwrap();
        let (traj, stats) = run(&solver, &[0.0; 4], n, |k| road[k]);
        assert!(
            stats.events.is_empty() && stats.active_steps == 0 && stats.sub_steps == 0,
            "{stats:?}"
        );
        // Every state as an output.
        ss.c = DMatrix::identity(4, 4);
        ss.d0 = DMatrix::zeros(4, 1);
        ss.d1 = DMatrix::zeros(4, 1);
        let worst = from_recursion(&ss, dt, Method::Dense, &road, &traj);
        eprintln!("vehicle: largest difference from simulate::Recursion {worst:.1e} relative");
        assert!(worst <= 1e-12);
    }

    #[test]
    fn a_vehicle_tyre_with_lift_off_leaves_the_road_and_never_pulls() {
        // The quarter car over a 10 cm step down: the tyre built from the model lifts off.
        let v = vehicle_quarter_car(&[("stiffness_n_m = \"kt\"", "stiffness_n_m = \"kt\"\nlift_off = true")]);
        let asm = v.assemble().unwrap();
        let ss = StateSpace::from_assembly(&asm).unwrap();
        let (elements, _) = from_vehicle(&v, &asm);
        let dt = 1e-3;
        let solver = Solver::new(&ss, elements, dt).unwrap();
        let road = |k: usize| if k >= 100 { -0.1 } else { 0.0 };
        let (traj, stats) = run(&solver, &[0.0; 4], 1000, road);
        let lift = stats.events.iter().filter(|e| (e.from, e.to) == (1, 0)).count();
        assert!(lift >= 1, "{stats:?}");
        let kt = 160000.0;
        let d0 = solver.elements()[0].static_deflection_m;
        for (k, (s, f)) in traj.states.iter().zip(&traj.deviation_n).enumerate() {
            let total = kt * solver.deflection_m(0, s, &[road(k)]) + f[0];
            assert!(total >= -1e-6 * kt * d0, "step {k}: tyre force {total} N");
        }
    }

    #[test]
    fn a_tyre_thrown_off_the_road_lifts_off_and_lands() {
        // The same quarter car over a 10 cm step down at t = 0.1 s: the wheel falls, the tyre
        // must lift off (never pull) and land again; its total force stays ≥ 0 throughout.
        let (ss, elements) = quarter_car();
        let dt = 1e-3;
        let solver = Solver::new(&ss, elements, dt).unwrap();
        let road = |k: usize| if k >= 100 { -0.1 } else { 0.0 };
        let (traj, stats) = run(&solver, &[0.0; 4], 1000, road);
        let tyre: Vec<&Event> = stats.events.iter().filter(|e| e.element == 0).collect();
        assert!(tyre.len() >= 2 && (tyre[0].from, tyre[0].to) == (1, 0), "{tyre:?}");
        let (kt, ct) = (2e5, 100.0);
        let d0 = solver.elements()[0].static_deflection_m;
        for (k, (s, f)) in traj.states.iter().zip(&traj.deviation_n).enumerate().skip(1) {
            let e = solver.deflection_m(0, s, &[road(k)]) - d0;
            let v = -s[3] + (road(k) - road(k - 1)) / dt;
            let total = kt * d0 + kt * e + ct * v + f[0];
            assert!(total >= -1e-6 * kt * d0, "step {k}: tyre force {total} N");
        }
    }

    #[test]
    fn modal_sub_steps_give_the_block_exponential_s_run() {
        // The quarter car over a 10 cm step down and back up: lift-off, landing, stop contacts
        // and damper switches, every event sub-step from the modal form, against the same run
        // with every sub-step from the block exponential (the slow path).
        let (ss, elements) = quarter_car();
        let modal = Solver::new(&ss, elements, 1e-3).unwrap();
        assert!(modal.modal_substeps());
        let mut block = modal.clone();
        if let Some(stepping) = block.stepping.get_mut() {
            stepping.modal = None;
        }
        // Then 4 cm waves of 37 ms: the wheel hops from crest to crest.
        let road = |k: usize| match k {
            100..400 => -0.1,
            500..900 => 0.04 * (2.0 * std::f64::consts::PI * k as f64 / 37.0).sin(),
            _ => 0.0,
        };
        let (fast, fast_stats) = run(&modal, &[0.0; 4], 1000, road);
        let (slow, slow_stats) = run(&block, &[0.0; 4], 1000, road);
        assert!(fast_stats.sub_steps > 30, "{} sub-steps", fast_stats.sub_steps);
        assert_eq!(fast_stats.events.len(), slow_stats.events.len());
        for (a, b) in fast_stats.events.iter().zip(&slow_stats.events) {
            assert_eq!((a.element, a.from, a.to), (b.element, b.from, b.to));
            assert!((a.time_s - b.time_s).abs() < 1e-11, "{a:?} {b:?}");
        }
        let scale = slow.states.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
        let worst = fast
            .states
            .iter()
            .flatten()
            .zip(slow.states.iter().flatten())
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        eprintln!(
            "modal against block-exponential sub-steps ({} events, {} sub-steps): largest state difference {worst:e} of {scale:e}",
            fast_stats.events.len(),
            fast_stats.sub_steps
        );
        assert!(worst <= 1e-10 * scale, "{worst:e} of {scale:e}");
    }

    #[test]
    fn the_modal_solver_runs_as_the_dense_reference() {
        // The quarter car over a 10 cm step down and back up and then 4 cm waves of 37 ms:
        // lift-off, landing, stop contacts and damper switches. The modal solver (what rides run)
        // against the dense one, event by event and state by state.
        let (ss, elements) = quarter_car();
        let solver = Solver::new(&ss, elements, 1e-3).unwrap();
        assert!(solver.is_modal());
        let road = |k: usize| match k {
            100..400 => -0.1,
            500..1900 => 0.04 * (2.0 * std::f64::consts::PI * k as f64 / 37.0).sin(),
            _ => 0.0,
        };
        let (fast, fast_stats) = run(&solver, &[0.0; 4], 2000, road);
        let (slow, slow_stats) = run(&solver.reference(), &[0.0; 4], 2000, road);
        assert!(fast_stats.events.len() > 60, "{} events", fast_stats.events.len());
        assert_eq!(fast_stats.events.len(), slow_stats.events.len());
        assert_eq!(
            (
                fast_stats.active_steps,
                fast_stats.sub_steps,
                fast_stats.unresolved_steps
            ),
            (
                slow_stats.active_steps,
                slow_stats.sub_steps,
                slow_stats.unresolved_steps
            )
        );
        let mut worst_event_s = 0.0f64;
        for (a, b) in fast_stats.events.iter().zip(&slow_stats.events) {
            assert_eq!((a.element, a.from, a.to), (b.element, b.from, b.to));
            worst_event_s = worst_event_s.max((a.time_s - b.time_s).abs());
        }
        let scale = slow.states.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
        let worst = fast
            .states
            .iter()
            .flatten()
            .zip(slow.states.iter().flatten())
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        let force_scale = slow.deviation_n.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
        let worst_force = fast
            .deviation_n
            .iter()
            .flatten()
            .zip(slow.deviation_n.iter().flatten())
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        eprintln!(
            "modal against dense ({} events): events {worst_event_s:.1e} s apart at most, states {:.1e}, forces {:.1e} relative",
            fast_stats.events.len(),
            worst / scale,
            worst_force / force_scale
        );
        assert!(worst_event_s < 1e-11, "{worst_event_s:e} s");
        assert!(worst <= 1e-9 * scale, "{worst:e} of {scale:e}");
        assert!(worst_force <= 1e-9 * force_scale, "{worst_force:e} of {force_scale:e}");
    }

    #[test]
    fn a_damper_table_of_two_rates_is_the_bilinear_damper() {
        // The same law written as a table through (0, 0): the same events and the same
        // trajectory (the regimes are numbered differently; the margins are the same ±δ̇).
        let (c_c, c_r) = (0.6, 1.8);
        let (ss, damper) = asymmetric(c_c, c_r);
        let mut table = damper.clone();
        table.law = Law::DamperTable {
            points: vec![(-1.0, -c_r), (0.0, 0.0), (1.0, c_c)],
        };
        let (a, ea) = run(
            &Solver::new(&ss, vec![damper], 5e-4).unwrap(),
            &[0.01, 0.0],
            5_000,
            |_| 0.0,
        );
        let (b, eb) = run(
            &Solver::new(&ss, vec![table], 5e-4).unwrap(),
            &[0.01, 0.0],
            5_000,
            |_| 0.0,
        );
        assert!(ea.events.len() >= 5);
        assert_eq!(ea.events.len(), eb.events.len());
        for (x, y) in ea.events.iter().zip(&eb.events) {
            assert!((x.time_s - y.time_s).abs() < 1e-12, "{x:?} {y:?}");
        }
        let worst = a
            .states
            .iter()
            .zip(&b.states)
            .flat_map(|(x, y)| x.iter().zip(y).map(|(p, q)| (p - q).abs()))
            .fold(0.0f64, f64::max);
        assert!(worst <= 1e-12 * 0.01, "largest difference {worst:e}");
    }

    #[test]
    fn a_damper_table_with_blow_off_knees_loses_the_energy_it_dissipates() {
        // Rebound 1.8 N·s/m up to 0.1 m/s, 0.5 beyond; compression 0.6 up to 0.1 m/s, 0.2 beyond
        // (the blow-off knees). The free decay from 0.08 m reaches about 0.5 m/s, so the knees are
        // crossed; E = ½(ẋ² + kx²) must fall by ∫ f(ẋ)ẋ dt (Simpson's rule on the grid), and the
        // force held + deviation must be the table's at every sample.
        let k = (2.0 * PI).powi(2);
        let (ss, mut damper) = asymmetric(0.6, 1.8);
        damper.law = Law::DamperTable {
            points: vec![
                (-1.0, -0.18 - 0.9 * 0.5),
                (-0.1, -0.18),
                (0.0, 0.0),
                (0.1, 0.06),
                (1.0, 0.06 + 0.9 * 0.2),
            ],
        };
        let law = damper.law.clone();
        let dt = 1e-4;
        let solver = Solver::new(&ss, vec![damper], dt).unwrap();
        let (traj, stats) = run(&solver, &[0.08, 0.0], 20_001, |_| 0.0);
        let force: Vec<f64> = traj
            .states
            .iter()
            .zip(&traj.deviation_n)
            .map(|(s, f)| 0.6 * s[1] + f[0])
            .collect();
        for (s, f) in traj.states.iter().zip(&force) {
            assert!((f - law.force_n(0.0, s[1])).abs() < 1e-9, "{f} at {} m/s", s[1]);
        }
        let knees = stats
            .events
            .iter()
            .filter(|e| (e.rate_m_s.abs() - 0.1).abs() < 1e-6)
            .count();
        assert!(knees >= 4, "{:?}", stats.events);
        let power: Vec<f64> = traj.states.iter().zip(&force).map(|(s, f)| f * s[1]).collect();
        let n = power.len() - 1;
        let simpson = dt / 3.0
            * (power[0]
                + power[n]
                + (1..n)
                    .map(|i| if i % 2 == 1 { 4.0 } else { 2.0 } * power[i])
                    .sum::<f64>());
        let energy = |s: &[f64]| 0.5 * (s[1] * s[1] + k * s[0] * s[0]);
        let lost = energy(&traj.states[0]) - energy(&traj.states[n]);
        let error = rel(lost, simpson);
        eprintln!(
            "damper table: lost {lost:.9} J, dissipated {simpson:.9} J, relative error {error:.1e}; {knees} knee events"
        );
        assert!(error < 1e-6);
    }

    #[test]
    fn the_laws_are_their_definitions() {
        let contact = Law::Contact {
            stiffness_n_m: 1e5,
            damping_n_s_m: 100.0,
        };
        assert_eq!(contact.force_n(0.01, 0.5), 1e5 * 0.01 + 100.0 * 0.5);
        assert_eq!(contact.force_n(-0.01, 0.5), 0.0);
        // Compressed but separating faster than the spring can follow: no pull.
        assert_eq!(contact.force_n(0.001, -2.0), 0.0);
        let damper = Law::BilinearDamper {
            compression_n_s_m: 1000.0,
            rebound_n_s_m: 3000.0,
        };
        assert_eq!(damper.force_n(0.0, 0.2), 200.0);
        assert_eq!(damper.force_n(0.0, -0.2), -600.0);
        let stop = |side| Law::Stop {
            side,
            clearance_m: 0.02,
            stiffness_n_m: 1e5,
            damping_n_s_m: 0.0,
        };
        assert_eq!(stop(StopSide::Compression).force_n(0.019, 0.0), 0.0);
        assert!((stop(StopSide::Compression).force_n(0.03, 0.0) - 1000.0).abs() < 1e-9);
        assert!((stop(StopSide::Rebound).force_n(-0.03, 0.0) + 1000.0).abs() < 1e-9);
        assert_eq!(stop(StopSide::Rebound).force_n(0.03, 0.0), 0.0);
        let table = Law::SpringTable {
            points: vec![(0.0, 0.0), (0.1, 1000.0), (0.2, 3000.0)],
        };
        assert!((table.force_n(0.05, 0.0) - 500.0).abs() < 1e-9);
        assert!(
            (table.force_n(0.25, 0.0) - 4000.0).abs() < 1e-9,
            "linear beyond the end"
        );
        assert!(
            (table.force_n(-0.1, 0.0) + 1000.0).abs() < 1e-9,
            "linear before the start"
        );
        for (law, why) in [
            (
                Law::SpringTable {
                    points: vec![(0.0, 0.0), (0.1, 1000.0), (0.1, 2000.0)],
                },
                "increase strictly",
            ),
            (
                Law::SpringTable {
                    points: vec![(0.0, 0.0), (0.1, 1000.0), (0.2, 900.0)],
                },
                "increase strictly",
            ),
            (
                Law::SpringTable {
                    points: vec![(0.0, 0.0)],
                },
                "two points",
            ),
            (
                Law::DamperTable {
                    points: vec![(-1.0, -500.0), (0.0, 0.0), (1.0, -100.0)],
                },
                "increase strictly",
            ),
            (
                Law::Stop {
                    side: StopSide::Compression,
                    clearance_m: 0.0,
                    stiffness_n_m: 1e5,
                    damping_n_s_m: 0.0,
                },
                "clearance_m",
            ),
            (
                Law::Contact {
                    stiffness_n_m: -1.0,
                    damping_n_s_m: 0.0,
                },
                "stiffness_n_m",
            ),
            (
                Law::BilinearDamper {
                    compression_n_s_m: f64::NAN,
                    rebound_n_s_m: 1.0,
                },
                "compression_n_s_m",
            ),
        ] {
            let err = law.validate().unwrap_err();
            assert!(err.contains(why), "{err}");
        }
        // A deflection map that reads a velocity is refused.
        let (ss, mut elements) = quarter_car();
        elements[1].deflection_per_state = DVector::from_column_slice(&[0.0, 0.0, -1.0, 1.0]);
        let err = Solver::new(&ss, elements, 1e-3).unwrap_err().to_string();
        assert!(err.contains("positions only"), "{err}");
    }
}
