//! The nonlinear solver of [`super`] in the modal coordinates of its linear core: the same
//! predictor, corrector, regimes and event location, with the state held as the coordinates of
//! the kept modes, `ζ = V⁻¹ s` and `s = Re(V_fold ζ)` (one mode of each conjugate pair, its
//! column doubled; `dynamics/hold.rs`). This is what [`super::Solver::run`] runs when the modal
//! form of the hold integrals was accepted; the dense solver is the reference it is tested
//! against.
//!
//! # The step in modal coordinates
//!
//! With `A = VΛV⁻¹` the first-order-hold step of `ṡ = As + Bw(t)`, `w` the straight line from
//! `w_a` to `w_b` over a (sub-)step of length `τ`, is diagonal (Hochbruck & Ostermann,
//! *Exponential integrators*, Acta Numerica 2010, §2, the φ-functions):
//!
//! `ζ_b = e^{λτ} ζ_a + τφ₁(λτ)·(W w_a) + τφ₂(λτ)·(W (w_b − w_a))` per mode, `W = V⁻¹[B₀ B₁ G]`,
//!
//! with `w = (u, u̇, Δf)`: the road input and the deviation forces straight lines, the road's
//! slope `u̇` constant over the grid step. So a step of any length costs `O(modes·(m + q))`
//! (`m` inputs, `q` elements) and needs no `n × n` matrix: the dense step's `Φ s` alone is `n²`,
//! and an event in the dense solver forms three `n × n`-sized matrices twice.
//!
//! The element deflections and rates read the modal state through folded rows:
//! `e = Re(DV ζ) + E u`, `δ̇ = (DA)s + DB₀u + Eu̇ = Re(DVΛ ζ) + DB₀u + Eu̇` (`AV = VΛ`), and the
//! event interpolant's accelerations `δ̈ = (DA)ṡ + DB₀u̇ = Re(DVΛ² ζ) + DAB₀u + (DAB₁ + DB₀)u̇ +
//! DAG Δf`. The corrector's maps from the end-of-step forces to the end deflections and rates
//! are `P = Re(DV diag(τφ₂) W_G)` and `Q = Re(DVΛ diag(τφ₂) W_G)`, and only their columns of the
//! *active* elements (those outside their linear regime) are needed: an element in a linear regime
//! has `Δf ≡ 0`, so the corrector's system is `a × a` for `a` active elements,
//! `(I − diag(β)P_AA − diag(γ)Q_AA) Δf_A = α + β e⁰_A + γ δ̇⁰_A` (the affine law of the frozen
//! regimes: the Newton iteration of the dense solver converges in its first step, so the system
//! is solved directly and the residual checked, Newton steps following only when it is above
//! [`CORRECTOR_TOLERANCE`]). The full step's inverse Jacobian is kept per set of regimes.
//!
//! # Cost
//!
//! A step with nothing active: `modes·(1 + 3m)` complex multiply-adds for the state and
//! `2q·modes` real ones (two per mode and element) for the deflections and rates the margins
//! need. An active step adds `2a·modes` complex ones for the forces and `2qa + a²` for the
//! corrector. An event: `modes` complex exponentials and φ-functions per sub-step, the `P`, `Q`
//! columns of the active elements (`2qa·modes`) and one `a × a` inverse.
//!
//! # Accuracy
//!
//! The modal form is accepted only when it reproduces the block exponential to 1e-10 at the full
//! step and at a thousandth of it (`ModalHold::new`); the runs of this solver and the dense one
//! agree to that order (tests: every located event at the same time to 1e-11 s, states to 1e-9
//! relative, and with nothing active the linear recursion to 1e-12).

use super::{
    CORRECTOR_TOLERANCE, EVENT_TOLERANCE_S, GridPoint, MAX_CORRECTOR_ITERATIONS, MAX_EVENTS_PER_STEP, NonlinearSink,
    RunStats, Solver, StateRepr,
};
use crate::dynamics::hold::{ModalHold, exp_and_phi_functions};
use crate::dynamics::simulate::InputSource;
use crate::dynamics::statespace::StateSpace;
use crate::error::Error;
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64 as C;

/// `Re(Σ a_k z_k)`.
#[inline(always)]
pub(super) fn re_dot(a: &[C], z: &[C]) -> f64 {
    let mut acc = 0.0;
    for (a, z) in a.iter().zip(z) {
        acc += a.re * z.re - a.im * z.im;
    }
    acc
}

/// `out[r] = Σ_k Re(m[k, r] z_k)` for a mode-major map (`m_re[k * rows + r]`, `rows =
/// out.len()`): one mode's contributions to every row add as a vector, each row its own sum.
#[inline(always)]
pub(super) fn apply_mode_major(m_re: &[f64], m_im: &[f64], z: &[C], out: &mut [f64]) {
    let rows = out.len();
    out.fill(0.0);
    for (k, z) in z.iter().enumerate() {
        let (a, b) = (&m_re[k * rows..(k + 1) * rows], &m_im[k * rows..(k + 1) * rows]);
        for ((o, a), b) in out.iter_mut().zip(a).zip(b) {
            *o += a * z.re - b * z.im;
        }
    }
}

/// Mode-major real and imaginary parts of a row-major `rows × modes` complex map.
pub(super) fn mode_major(m: &[C], rows: usize) -> (Vec<f64>, Vec<f64>) {
    let nk = m.len() / rows.max(1);
    let mut re = vec![0.0; m.len()];
    let mut im = vec![0.0; m.len()];
    for r in 0..rows {
        for k in 0..nk {
            re[k * rows + r] = m[r * nk + k].re;
            im[k * rows + r] = m[r * nk + k].im;
        }
    }
    (re, im)
}

/// `Σ m[i, j] x[j]` of a row-major `rows × x.len()` matrix, row `i`.
#[inline(always)]
fn row_dot(m: &[f64], i: usize, x: &[f64]) -> f64 {
    let n = x.len();
    m[i * n..(i + 1) * n].iter().zip(x).map(|(a, b)| a * b).sum()
}

/// Row-major copy of `m`.
fn row_major(m: &DMatrix<f64>) -> Vec<f64> {
    (0..m.nrows())
        .flat_map(|i| (0..m.ncols()).map(move |j| m[(i, j)]))
        .collect()
}

/// A full step's inverse Jacobians kept, at most, per set of regimes.
const JACOBIAN_CACHE: usize = 256;
/// Modes whose step coefficients are formed on the stack.
const MAX_MODES_ON_STACK: usize = 32;

/// The step-length-dependent coefficients of one (sub-)step, for the elements active in it.
#[derive(Debug, Clone, Default)]
struct Sub {
    /// `e^{λτ}` per mode.
    mu: Vec<C>,
    /// Coefficients of `u_a`, `u_b` and `u̇`, input-major (`[i * modes + k]`).
    ua: Vec<C>,
    ub: Vec<C>,
    u1: Vec<C>,
    /// Coefficients of `Δf_a` and `Δf_b`, element-major.
    fa: Vec<C>,
    fb: Vec<C>,
    /// `P` and `Q` (row-major elements × elements), valid in the columns of the elements active
    /// when made (every column for the full step).
    p: Vec<f64>,
    q: Vec<f64>,
}

/// The end of a (sub-)step: modal state, deviation forces, deflections from static equilibrium
/// and their rates.
#[derive(Debug, Clone)]
struct End {
    z: Vec<C>,
    f: Vec<f64>,
    e: Vec<f64>,
    v: Vec<f64>,
}

impl End {
    fn new(nk: usize, ne: usize) -> Self {
        End {
            z: vec![C::new(0.0, 0.0); nk],
            f: vec![0.0; ne],
            e: vec![0.0; ne],
            v: vec![0.0; ne],
        }
    }
}

/// Buffers kept over a run.
struct Work {
    active: Vec<usize>,
    flagged: Vec<usize>,
    e0: Vec<f64>,
    v0: Vec<f64>,
    rhs: Vec<f64>,
    /// The full step's inverse Jacobian (row-major, active × active) per set of regimes, and
    /// the entry used last.
    full_inverse: Vec<(Vec<usize>, Vec<f64>)>,
    last_inverse: usize,
    /// The sub-steps' coefficients.
    sub: Option<Box<Sub>>,
}

/// The solver's modal data for one model, its elements and step.
#[derive(Debug, Clone)]
pub(super) struct Engine {
    nk: usize,
    ns: usize,
    nu: usize,
    ne: usize,
    lambda: Vec<C>,
    /// Kept rows of `V⁻¹`, row-major modes × states.
    vinv: Vec<C>,
    /// `V_fold`, row-major states × modes.
    v: Vec<C>,
    /// `W = V⁻¹[B₀ B₁ G]` of the kept modes, column by column (`[i * modes + k]`).
    wu: Vec<C>,
    w1: Vec<C>,
    wg: Vec<C>,
    /// Folded rows `DV`, `DVΛ`, `DVΛ²` (`[j * modes + k]`).
    dv: Vec<C>,
    dvl: Vec<C>,
    dvl2: Vec<C>,
    /// `[DV; DVΛ]` mode-major (`[k * 2q + r]`), and the inputs' terms `[E; DB₀]` of `u` and
    /// `[0; E]` of `u̇` input-major (`[i * 2q + r]`): the deflections and rates together.
    ev_re: Vec<f64>,
    ev_im: Vec<f64>,
    ev_u: Vec<f64>,
    ev_udot: Vec<f64>,
    /// `E`, `DAB₀`, `DAB₁ + DB₀` (row-major elements × inputs) and `DAG` (elements ×
    /// elements).
    e_u: Vec<f64>,
    dab0: Vec<f64>,
    dab1: Vec<f64>,
    dag: Vec<f64>,
    /// The elements whose rate reads the road's slope (`E` row not zero).
    rate_reads_road: Vec<usize>,
    full: Sub,
}

impl Engine {
    /// The modal data of `solver` in the accepted basis of `hold` (of `A` and `[B₀ B₁ G]`).
    pub(super) fn new(solver: &Solver, hold: &ModalHold, ss: &StateSpace) -> Self {
        let (ns, nu, ne, nk) = (ss.n_states(), ss.n_inputs(), solver.elements.len(), hold.lambda.len());
        let c = |re: f64, im: f64| C::new(re, im);
        let vinv = (0..nk)
            .flat_map(|k| (0..ns).map(move |l| (k, l)))
            .map(|(k, l)| c(hold.vinv_re[(k, l)], hold.vinv_im[(k, l)]))
            .collect();
        let v = (0..ns)
            .flat_map(|i| (0..nk).map(move |k| (i, k)))
            .map(|(i, k)| c(hold.v_re[(i, k)], hold.v_im[(i, k)]))
            .collect();
        let w_cols = |first: usize, count: usize| -> Vec<C> {
            (first..first + count)
                .flat_map(|col| (0..nk).map(move |k| (col, k)))
                .map(|(col, k)| c(hold.w_re[(k, col)], hold.w_im[(k, col)]))
                .collect()
        };
        let (wu, w1, wg) = (w_cols(0, nu), w_cols(nu, nu), w_cols(2 * nu, ne));
        // DV_fold: folded columns of V read by D.
        let mut dv = vec![c(0.0, 0.0); ne * nk];
        for j in 0..ne {
            for k in 0..nk {
                let (mut re, mut im) = (0.0, 0.0);
                for i in 0..ns {
                    re += solver.d[(j, i)] * hold.v_re[(i, k)];
                    im += solver.d[(j, i)] * hold.v_im[(i, k)];
                }
                dv[j * nk + k] = c(re, im);
            }
        }
        let times = |x: &[C], p: u32| -> Vec<C> {
            x.iter()
                .enumerate()
                .map(|(i, a)| a * hold.lambda[i % nk].powu(p))
                .collect()
        };
        let (dvl, dvl2) = (times(&dv, 1), times(&dv, 2));
        let mut stacked = Vec::with_capacity(2 * ne * nk);
        stacked.extend_from_slice(&dv);
        stacked.extend_from_slice(&dvl);
        let (ev_re, ev_im) = mode_major(&stacked, 2 * ne);
        let (mut ev_u, mut ev_udot) = (vec![0.0; nu * 2 * ne], vec![0.0; nu * 2 * ne]);
        for i in 0..nu {
            for j in 0..ne {
                ev_u[i * 2 * ne + j] = solver.e[(j, i)];
                ev_u[i * 2 * ne + ne + j] = solver.dvu[(j, i)];
                ev_udot[i * 2 * ne + ne + j] = solver.e[(j, i)];
            }
        }
        let dab0 = &solver.dv * &ss.b0;
        let dab1 = &solver.dv * &ss.b1 + &solver.dvu;
        let dag = &solver.dv * &solver.g;
        let mut engine = Engine {
            nk,
            ns,
            nu,
            ne,
            lambda: hold.lambda.clone(),
            vinv,
            v,
            wu,
            w1,
            wg,
            dv,
            dvl,
            dvl2,
            ev_re,
            ev_im,
            ev_u,
            ev_udot,
            e_u: row_major(&solver.e),
            dab0: row_major(&dab0),
            dab1: row_major(&dab1),
            dag: row_major(&dag),
            rate_reads_road: (0..ne).filter(|&j| solver.e.row(j).iter().any(|x| *x != 0.0)).collect(),
            full: Sub::default(),
        };
        let all: Vec<usize> = (0..ne).collect();
        engine.full = engine.sub(solver.dt_s, &all);
        engine
    }

    /// The modal rows `M V_fold` (row-major rows × modes) of a map `M` of the state.
    pub(super) fn modal_rows(&self, m: &DMatrix<f64>) -> Vec<C> {
        let nk = self.nk;
        let mut out = vec![C::new(0.0, 0.0); m.nrows() * nk];
        for r in 0..m.nrows() {
            for i in 0..self.ns {
                let x = m[(r, i)];
                if x != 0.0 {
                    for k in 0..nk {
                        out[r * nk + k] += self.v[i * nk + k] * x;
                    }
                }
            }
        }
        out
    }

    /// The coefficients of a (sub-)step of `len_s`, with `P`, `Q` in the columns `active`.
    fn sub(&self, len_s: f64, active: &[usize]) -> Sub {
        let mut m = Sub::default();
        self.sub_into(len_s, active, &mut m);
        m
    }

    /// [`Self::sub`] into `m`'s buffers.
    #[inline(always)]
    fn sub_into(&self, len_s: f64, active: &[usize], m: &mut Sub) {
        let (nk, nu, ne) = (self.nk, self.nu, self.ne);
        m.mu.clear();
        let mut k0 = [C::new(0.0, 0.0); MAX_MODES_ON_STACK];
        let mut k1 = k0;
        let mut k2 = k0;
        let (mut k0_heap, mut k1_heap, mut k2_heap);
        let (k0, k1, k2): (&mut [C], &mut [C], &mut [C]) = if nk <= MAX_MODES_ON_STACK {
            (&mut k0[..nk], &mut k1[..nk], &mut k2[..nk])
        } else {
            k0_heap = vec![C::new(0.0, 0.0); nk];
            k1_heap = k0_heap.clone();
            k2_heap = k0_heap.clone();
            (&mut k0_heap[..], &mut k1_heap[..], &mut k2_heap[..])
        };
        for (k, &l) in self.lambda.iter().enumerate() {
            let (mu, f1, f2) = exp_and_phi_functions(l * len_s);
            m.mu.push(mu);
            // τφ₁ weighs w_a, τφ₂ the change w_b − w_a: w_a's coefficient is τ(φ₁ − φ₂).
            k0[k] = (f1 - f2) * len_s;
            k1[k] = f1 * len_s;
            k2[k] = f2 * len_s;
        }
        // Column by column of W (`nk` modes each); of `W_G` only the active elements' columns
        // (an element in a linear regime has Δf = 0 at both ends of the sub-step).
        let scaled = |w: &[C], k: &[C], columns: Option<&[usize]>, out: &mut Vec<C>| {
            out.resize(w.len(), C::new(0.0, 0.0));
            let mut one = |c: usize| {
                let (src, dst) = (&w[c * nk..(c + 1) * nk], &mut out[c * nk..(c + 1) * nk]);
                for ((o, x), kk) in dst.iter_mut().zip(src).zip(k.iter()) {
                    *o = x * kk;
                }
            };
            match columns {
                Some(cols) => cols.iter().for_each(|&c| one(c)),
                None => (0..w.len() / nk.max(1)).for_each(one),
            }
        };
        scaled(&self.wu, k0, None, &mut m.ua);
        scaled(&self.wu, k2, None, &mut m.ub);
        scaled(&self.w1, k1, None, &mut m.u1);
        scaled(&self.wg, k0, Some(active), &mut m.fa);
        scaled(&self.wg, k2, Some(active), &mut m.fb);
        m.p.resize(ne * ne, 0.0);
        m.q.resize(ne * ne, 0.0);
        for j in 0..ne {
            for &l in active {
                let col = &m.fb[l * nk..(l + 1) * nk];
                m.p[j * ne + l] = re_dot(&self.dv[j * nk..(j + 1) * nk], col);
                m.q[j * ne + l] = re_dot(&self.dvl[j * nk..(j + 1) * nk], col);
            }
        }
        debug_assert_eq!(m.ua.len(), nu * nk);
    }

    /// `e = Re(DV ζ) + E u`, `v = Re(DVΛ ζ) + DB₀ u + E u̇`.
    #[inline(always)]
    fn project(&self, z: &[C], u: &[f64], udot: &[f64], e: &mut [f64], v: &mut [f64]) {
        let ne = self.ne;
        let mut stack = [0.0; 64];
        let mut heap;
        let ev: &mut [f64] = if 2 * ne <= stack.len() {
            &mut stack[..2 * ne]
        } else {
            heap = vec![0.0; 2 * ne];
            &mut heap
        };
        apply_mode_major(&self.ev_re, &self.ev_im, z, ev);
        for (i, (&ui, &di)) in u.iter().zip(udot).enumerate() {
            let r = i * 2 * ne..(i + 1) * 2 * ne;
            for ((o, a), b) in ev.iter_mut().zip(&self.ev_u[r.clone()]).zip(&self.ev_udot[r]) {
                *o += a * ui + b * di;
            }
        }
        e.copy_from_slice(&ev[..ne]);
        v.copy_from_slice(&ev[ne..]);
    }

    /// `δ̈` of element `j` (module docs).
    #[inline(always)]
    fn acceleration(&self, j: usize, z: &[C], u: &[f64], udot: &[f64], f: &[f64]) -> f64 {
        let nk = self.nk;
        re_dot(&self.dvl2[j * nk..(j + 1) * nk], z)
            + row_dot(&self.dab0, j, u)
            + row_dot(&self.dab1, j, udot)
            + row_dot(&self.dag, j, f)
    }

    /// The predictor's state, `Δf_b = 0`: `e^{λτ}ζ_a` plus the road input's and `Δf_a`'s terms.
    /// Of `Δf_a` only the elements in `active` are read (the others are in a linear regime,
    /// `Δf_a = 0`).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn predict(
        &self,
        m: &Sub,
        z_a: &[C],
        (u_a, u_b, udot): (&[f64], &[f64], &[f64]),
        f_a: &[f64],
        active: &[usize],
        out: &mut [C],
    ) {
        let nk = self.nk;
        for ((o, mu), z) in out.iter_mut().zip(&m.mu).zip(z_a) {
            *o = mu * z;
        }
        for i in 0..self.nu {
            let (a, b, d) = (u_a[i], u_b[i], udot[i]);
            let r = i * nk..(i + 1) * nk;
            for (((o, ca), cb), c1) in out.iter_mut().zip(&m.ua[r.clone()]).zip(&m.ub[r.clone()]).zip(&m.u1[r]) {
                *o += ca * a + cb * b + c1 * d;
            }
        }
        for &j in active {
            let f = f_a[j];
            if f != 0.0 {
                for (o, c) in out.iter_mut().zip(&m.fa[j * nk..(j + 1) * nk]) {
                    *o += c * f;
                }
            }
        }
    }

    /// The inverse of the corrector's Jacobian `I − diag(β)P_AA − diag(γ)Q_AA` (row-major).
    fn inverse_jacobian(
        &self,
        solver: &Solver,
        m: &Sub,
        regimes: &[usize],
        active: &[usize],
    ) -> Result<Vec<f64>, Error> {
        let (a, ne) = (active.len(), self.ne);
        let jac = DMatrix::from_fn(a, a, |r, c| {
            let (j, l) = (active[r], active[c]);
            let (_, be, ga) = solver.deviation[j][regimes[j]];
            f64::from(u8::from(r == c)) - be * m.p[j * ne + l] - ga * m.q[j * ne + l]
        });
        let inv = jac
            .try_inverse()
            .ok_or_else(|| Error::Numerical("the nonlinear corrector's Jacobian is singular".into()))?;
        Ok(row_major(&inv))
    }

    /// One (sub-)step with frozen regimes: predictor, then the corrector on `Δf_b`. Returns
    /// whether any element was active.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn substep(
        &self,
        solver: &Solver,
        m: &Sub,
        is_full: bool,
        z_a: &[C],
        u_a: &[f64],
        u_b: &[f64],
        udot: &[f64],
        f_a: &[f64],
        regimes: &[usize],
        work: &mut Work,
        out: &mut End,
    ) -> Result<bool, Error> {
        solver.active_into(regimes, &mut work.active);
        self.predict(m, z_a, (u_a, u_b, udot), f_a, &work.active, &mut out.z);
        if work.active.is_empty() {
            out.f.fill(0.0);
            self.project(&out.z, u_b, udot, &mut out.e, &mut out.v);
            return Ok(false);
        }
        let ne = self.ne;
        let Work {
            active,
            e0,
            v0,
            rhs,
            full_inverse,
            last_inverse,
            ..
        } = work;
        self.project(&out.z, u_b, udot, e0, v0);
        let fresh;
        let inv = if is_full {
            if full_inverse.get(*last_inverse).is_none_or(|(r, _)| r != regimes) {
                match full_inverse.iter().position(|(r, _)| r == regimes) {
                    Some(i) => *last_inverse = i,
                    None => {
                        if full_inverse.len() >= JACOBIAN_CACHE {
                            full_inverse.clear();
                        }
                        let inv = self.inverse_jacobian(solver, m, regimes, active)?;
                        full_inverse.push((regimes.to_vec(), inv));
                        *last_inverse = full_inverse.len() - 1;
                    }
                }
            }
            &full_inverse[*last_inverse].1
        } else {
            fresh = self.inverse_jacobian(solver, m, regimes, active)?;
            &fresh
        };
        let a = active.len();
        // The law's value at the predictor: the right-hand side of the first Newton step from Δf = 0.
        rhs.clear();
        for &j in active.iter() {
            let (al, be, ga) = solver.deviation[j][regimes[j]];
            rhs.push(al + be * e0[j] + ga * v0[j]);
        }
        out.f.fill(0.0);
        let mut converged = false;
        for _ in 0..MAX_CORRECTOR_ITERATIONS {
            for (r, &j) in active.iter().enumerate() {
                out.f[j] += row_dot(inv, r, &rhs[..a]);
            }
            // End deflections and rates of every element from the active forces.
            for j in 0..ne {
                let (mut de, mut dv) = (0.0, 0.0);
                for &l in active.iter() {
                    de += m.p[j * ne + l] * out.f[l];
                    dv += m.q[j * ne + l] * out.f[l];
                }
                out.e[j] = e0[j] + de;
                out.v[j] = v0[j] + dv;
            }
            // The residual law − Δf of the active elements, against the scale of the law's terms.
            let mut scale = 0.0f64;
            let mut worst = 0.0f64;
            for (r, &j) in active.iter().enumerate() {
                let (al, be, ga) = solver.deviation[j][regimes[j]];
                let (te, tv) = (be * out.e[j], ga * out.v[j]);
                scale = scale.max(al.abs()).max(te.abs()).max(tv.abs()).max(out.f[j].abs());
                rhs[r] = al + te + tv - out.f[j];
                worst = worst.max(rhs[r].abs());
            }
            if worst <= CORRECTOR_TOLERANCE * scale {
                converged = true;
                break;
            }
        }
        if !converged {
            return Err(Error::Numerical(format!(
                "the nonlinear corrector did not converge to {CORRECTOR_TOLERANCE:e} in {MAX_CORRECTOR_ITERATIONS} iterations"
            )));
        }
        let nk = self.nk;
        for &l in active.iter() {
            let f = out.f[l];
            for (o, c) in out.z.iter_mut().zip(&m.fb[l * nk..(l + 1) * nk]) {
                *o += c * f;
            }
        }
        Ok(true)
    }

    /// Runs from the physical state `s0` over the input (as [`Solver::run`]). `pulp` compiles
    /// the run for x86-64-v3 (AVX2) besides the baseline and runs the one the processor has, as
    /// the linear recursion does (`dynamics/simulate.rs`): the same operations in the same
    /// order, so both give the same bits.
    pub(super) fn run<I: InputSource + ?Sized, S: NonlinearSink + ?Sized>(
        &self,
        solver: &Solver,
        s0: &DVector<f64>,
        regimes: Option<&[usize]>,
        input: &mut I,
        sink: &mut S,
    ) -> Result<RunStats, Error> {
        struct Dispatch<'a, I: ?Sized, S: ?Sized> {
            engine: &'a Engine,
            solver: &'a Solver,
            s0: &'a DVector<f64>,
            regimes: Option<&'a [usize]>,
            input: &'a mut I,
            sink: &'a mut S,
        }
        impl<I: InputSource + ?Sized, S: NonlinearSink + ?Sized> pulp::WithSimd for Dispatch<'_, I, S> {
            type Output = Result<RunStats, Error>;
            #[inline(always)]
            fn with_simd<Simd: pulp::Simd>(self, _simd: Simd) -> Self::Output {
                self.engine
                    .run_inlined(self.solver, self.s0, self.regimes, self.input, self.sink)
            }
        }
        pulp::Arch::new().dispatch(Dispatch {
            engine: self,
            solver,
            s0,
            regimes,
            input,
            sink,
        })
    }

    #[inline(always)]
    fn run_inlined<I: InputSource + ?Sized, S: NonlinearSink + ?Sized>(
        &self,
        solver: &Solver,
        s0: &DVector<f64>,
        start_regimes: Option<&[usize]>,
        input: &mut I,
        sink: &mut S,
    ) -> Result<RunStats, Error> {
        let mut stats = RunStats::default();
        let n = input.n_steps();
        let (ns, nu, ne, nk) = (self.ns, self.nu, self.ne, self.nk);
        if n == 0 {
            return Ok(stats);
        }
        if s0.len() != ns {
            return Err(Error::InvalidRequest(format!(
                "initial state has {} entries, the model {ns} states",
                s0.len()
            )));
        }
        let h = solver.dt_s;
        let mut u_a = vec![0.0; nu];
        let mut u_b = vec![0.0; nu];
        input.fill(0, &mut u_a);
        if n > 1 {
            input.fill(1, &mut u_b);
        } else {
            u_b.copy_from_slice(&u_a);
        }
        let mut udot: Vec<f64> = u_b.iter().zip(&u_a).map(|(b, a)| (b - a) / h).collect();
        let mut z: Vec<C> = (0..nk)
            .map(|k| {
                self.vinv[k * ns..(k + 1) * ns]
                    .iter()
                    .zip(s0.iter())
                    .map(|(a, s)| a * s)
                    .sum()
            })
            .collect();
        // The first deflections and rates from the physical state given, as the dense solver's:
        // a start at rest classifies as the state says, not as its modal rounding.
        let (mut e0, mut v0) = (DVector::zeros(ne), DVector::zeros(ne));
        solver.project(
            s0,
            &DVector::from_column_slice(&u_a),
            &DVector::from_column_slice(&udot),
            &mut e0,
            &mut v0,
        );
        let (mut e, mut v) = (e0.as_slice().to_vec(), v0.as_slice().to_vec());
        let mut regimes: Vec<usize> = match start_regimes {
            Some(r) => r.to_vec(),
            None => solver
                .elements
                .iter()
                .enumerate()
                .map(|(j, el)| el.law.classify(el.static_deflection_m + e[j], v[j]))
                .collect(),
        };
        let mut f = vec![0.0; ne];
        solver.law(&regimes, &e, &v, &mut f);
        sink.record(
            0,
            &GridPoint {
                state: StateRepr::Modal { z: &z, v: &self.v },
                deviation_n: &f,
            },
        );
        let mut end = End::new(nk, ne);
        let mut work = Work {
            active: Vec::with_capacity(ne),
            flagged: Vec::with_capacity(ne),
            e0: vec![0.0; ne],
            v0: vec![0.0; ne],
            rhs: Vec::with_capacity(ne),
            full_inverse: Vec::new(),
            last_inverse: 0,
            sub: None,
        };
        let mut udot_new = vec![0.0; nu];
        let mut checked_at_end = false;
        for k in 0..n.saturating_sub(1) {
            if k > 0 {
                input.fill(k + 1, &mut u_b);
                for ((d, b), a) in udot_new.iter_mut().zip(&u_b).zip(&u_a) {
                    *d = (b - a) / h;
                }
                // The deflection the last step ended on; its rate with the new slope:
                // δ̇ = Re(DVΛζ) + DB₀u + Eu̇ changes by E·(u̇_new − u̇_old).
                e.copy_from_slice(&end.e);
                for (j, (vj, end_v)) in v.iter_mut().zip(&end.v).enumerate() {
                    let change: f64 = (0..nu).map(|i| self.e_u[j * nu + i] * (udot_new[i] - udot[i])).sum();
                    *vj = end_v + change;
                }
                udot.copy_from_slice(&udot_new);
                // An element whose margin the last step checked at its end, at these e and v, is
                // still inside its regime unless its rate reads the road's slope.
                let time_s = k as f64 * h;
                if checked_at_end {
                    let candidates = self.rate_reads_road.iter().copied();
                    solver.grid_point_switches_of(candidates, time_s, &mut regimes, &e, &v, &mut stats);
                } else {
                    solver.grid_point_switches_of(0..ne, time_s, &mut regimes, &e, &v, &mut stats);
                }
                solver.law(&regimes, &e, &v, &mut f);
            }
            checked_at_end = self.step(
                solver,
                k,
                &z,
                (&u_a, &u_b, &udot),
                &f,
                &mut regimes,
                &mut work,
                &mut end,
                &mut stats,
            )?;
            // The next step overwrites all of `end`.
            std::mem::swap(&mut z, &mut end.z);
            std::mem::swap(&mut f, &mut end.f);
            sink.record(
                k + 1,
                &GridPoint {
                    state: StateRepr::Modal { z: &z, v: &self.v },
                    deviation_n: &f,
                },
            );
            std::mem::swap(&mut u_a, &mut u_b);
        }
        Ok(stats)
    }

    /// Advances grid step `k` from `z_a`, splitting it at events (as the dense solver's step).
    /// Returns true when every element's margin was found non-negative at the step's end in the
    /// regimes it ends in.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn step(
        &self,
        solver: &Solver,
        k: usize,
        z_a: &[C],
        (u_a, u_b, udot): (&[f64], &[f64], &[f64]),
        f_a: &[f64],
        regimes: &mut [usize],
        work: &mut Work,
        end: &mut End,
        stats: &mut RunStats,
    ) -> Result<bool, Error> {
        let h = solver.dt_s;
        let mut active = self.substep(solver, &self.full, true, z_a, u_a, u_b, udot, f_a, regimes, work, end)?;
        let mut flagged = std::mem::take(&mut work.flagged);
        solver.flagged_into(regimes, &end.e, &end.v, &mut flagged);
        if flagged.is_empty() {
            work.flagged = flagged;
            stats.active_steps += usize::from(active);
            return Ok(true);
        }
        // Event-split step: [t, h] remains, from (z, u, f).
        let (mut t, mut z, mut u, mut f) = (0.0, z_a.to_vec(), u_a.to_vec(), f_a.to_vec());
        let mut at = End::new(self.nk, self.ne);
        let mut u_tau = vec![0.0; self.nu];
        let mut n_events = 0;
        let mut checked = false;
        loop {
            if n_events == MAX_EVENTS_PER_STEP {
                for &j in &flagged {
                    let el = &solver.elements[j];
                    regimes[j] = el.law.classify(el.static_deflection_m + end.e[j], end.v[j]);
                }
                solver.law(regimes, &end.e, &end.v, &mut end.f);
                stats.unresolved_steps += 1;
                break;
            }
            let len = h - t;
            let tau = self.locate(solver, &flagged, regimes, len, (&z, &u, udot, &f), end);
            for ((ut, a), b) in u_tau.iter_mut().zip(u_a).zip(u_b) {
                *ut = a + (b - a) * ((t + tau) / h);
            }
            // The sub-step to the event (skipped when the event is at its start).
            if tau > 0.0 {
                solver.active_into(regimes, &mut work.active);
                let mut m = work.sub.take().unwrap_or_else(|| Box::new(self.sub(tau, &[])));
                self.sub_into(tau, &work.active, &mut m);
                let result = self.substep(solver, &m, false, &z, &u, &u_tau, udot, &f, regimes, work, &mut at);
                work.sub = Some(m);
                active |= result?;
                stats.sub_steps += 1;
            } else {
                at.z.copy_from_slice(&z);
                at.f.copy_from_slice(&f);
                self.project(&z, &u, udot, &mut at.e, &mut at.v);
            }
            // Switch every flagged element whose margin is spent at the event (at least one).
            let mut switched = false;
            let mut nearest = (f64::INFINITY, flagged[0]);
            let time_s = k as f64 * h + t + tau;
            for &j in &flagged {
                let el = &solver.elements[j];
                let g = el.law.margin(regimes[j], el.static_deflection_m + at.e[j], at.v[j]);
                if g < nearest.0 {
                    nearest = (g, j);
                }
                if g <= 0.0 {
                    switched = true;
                    solver.switch_at(j, regimes, at.e[j], at.v[j], time_s, stats);
                }
            }
            if !switched {
                let j = nearest.1;
                solver.switch_at(j, regimes, at.e[j], at.v[j], time_s, stats);
            }
            n_events += 1;
            t += tau;
            z.copy_from_slice(&at.z);
            u.copy_from_slice(&u_tau);
            solver.law(regimes, &at.e, &at.v, &mut f);
            // The remainder of the step.
            if h - t <= 1e-3 * EVENT_TOLERANCE_S {
                end.z.copy_from_slice(&z);
                end.f.copy_from_slice(&f);
                end.e.copy_from_slice(&at.e);
                end.v.copy_from_slice(&at.v);
                break;
            }
            solver.active_into(regimes, &mut work.active);
            let mut m = work.sub.take().unwrap_or_else(|| Box::new(self.sub(h - t, &[])));
            self.sub_into(h - t, &work.active, &mut m);
            let result = self.substep(solver, &m, false, &z, &u, u_b, udot, &f, regimes, work, end);
            work.sub = Some(m);
            active |= result?;
            stats.sub_steps += 1;
            solver.flagged_into(regimes, &end.e, &end.v, &mut flagged);
            if flagged.is_empty() {
                checked = true;
                break;
            }
        }
        work.flagged = flagged;
        stats.active_steps += usize::from(active);
        Ok(checked)
    }

    /// The first time in `[0, len]` at which a flagged element's margin reaches zero, on the
    /// cubic Hermite interpolant of the sub-step from `(z, u, f)` to `end` (as the dense
    /// solver's `locate`).
    #[inline(always)]
    fn locate(
        &self,
        solver: &Solver,
        flagged: &[usize],
        regimes: &[usize],
        len: f64,
        (z, u, udot, f): (&[C], &[f64], &[f64], &[f64]),
        end: &End,
    ) -> f64 {
        let ne = self.ne;
        let (mut e_a, mut v_a) = (vec![0.0; ne], vec![0.0; ne]);
        self.project(z, u, udot, &mut e_a, &mut v_a);
        let u_end: Vec<f64> = u.iter().zip(udot).map(|(a, d)| a + d * len).collect();
        let ends: Vec<[f64; 6]> = flagged
            .iter()
            .map(|&j| {
                let d0 = solver.elements[j].static_deflection_m;
                [
                    d0 + e_a[j],
                    v_a[j],
                    d0 + end.e[j],
                    end.v[j],
                    self.acceleration(j, z, u, udot, f),
                    self.acceleration(j, &end.z, &u_end, udot, &end.f),
                ]
            })
            .collect();
        solver.first_crossing(flagged, regimes, len, &ends)
    }
}
