//! Exact linear time simulation (scipy's `lsim` with first-order hold, without its Python loop).
//!
//! A [`Recursion`] is prepared once per model and step size and run over any number of inputs.
//! With `s̃_k = s_k − Γ₁u_k` the first-order-hold recursion of the exact discretisation becomes
//! `s̃_{k+1} = Φ s̃_k + (ΦΓ₁ + Γ₀) u_k` and `y_k = C s̃_k + (CΓ₁ + D₀) u_k + D₁ u̇_k`, so each step
//! touches each input once.
//!
//! Two equivalent recursions are provided: [`Method::Dense`] multiplies by `Φ`; [`Method::Modal`]
//! runs the same recursion in the eigenvector basis of `A` (`Φ = V e^{Λh} V⁻¹`), keeping one mode
//! of each complex-conjugate pair, so a step costs O(modes) instead of O(states²). The modal basis
//! is accepted only when it reproduces `Φ` and the input matrices to 1e-10 relative; otherwise
//! [`Method::Auto`] falls back to the dense recursion.
//!
//! The road velocity at a sample, used only by outputs with a direct `u̇` term (accelerations of
//! masses with tyre damping, tyre forces), is the mean of the slopes on both sides of the sample,
//! `(u_{k+1} − u_{k−1})/(2h)`; the road is taken flat before the first sample and after the last.

use super::discretise::Discretisation;
use super::statespace::StateSpace;
use crate::error::Error;
use crate::signal::{larger, smaller};
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

/// Road elevations under the wheels, one sample per time step.
pub trait InputSource {
    /// Number of time steps (samples).
    fn n_steps(&self) -> usize;
    /// Writes the elevations (m) of step `k` into `u` (one per wheel).
    fn fill(&mut self, k: usize, u: &mut [f64]);
}

/// Receives the outputs of every time step.
pub trait OutputSink {
    /// Called once per step, in order, with all outputs of step `k`.
    fn record(&mut self, k: usize, y: &[f64]);

    /// [`Self::record`], with the road heights the step read: at steps `k − 1`, `k`, `k + 1`
    /// (the first and the last step's own where there is none). What [`Recursion`] calls; a
    /// sink that needs the road overrides it instead of reading the road again.
    #[inline(always)]
    fn record_on_road(&mut self, k: usize, y: &[f64], _road: [&[f64]; 3]) {
        self.record(k, y);
    }

    /// Whether the sink refused the last step's outputs and wants no more: read by
    /// [`Recursion::run_until`] after each step (never by [`Recursion::run`]).
    #[inline(always)]
    fn finished(&self) -> bool {
        false
    }
}

/// Per-wheel elevation sequences held in memory (`elevations_m[wheel][step]`).
#[derive(Debug, Clone, Copy)]
pub struct WheelSeries<'a> {
    /// Elevations, m, one slice per wheel, all of the same length.
    pub elevations_m: &'a [Vec<f64>],
}

impl InputSource for WheelSeries<'_> {
    fn n_steps(&self) -> usize {
        self.elevations_m.first().map_or(0, Vec::len)
    }
    fn fill(&mut self, k: usize, u: &mut [f64]) {
        for (ui, w) in u.iter_mut().zip(self.elevations_m) {
            *ui = w[k];
        }
    }
}

/// Input computed on the fly by a closure `f(k, u)`: nothing is stored.
pub struct FnInput<F: FnMut(usize, &mut [f64])> {
    /// Number of steps.
    pub n_steps: usize,
    /// The closure.
    pub f: F,
}

impl<F: FnMut(usize, &mut [f64])> InputSource for FnInput<F> {
    fn n_steps(&self) -> usize {
        self.n_steps
    }
    fn fill(&mut self, k: usize, u: &mut [f64]) {
        (self.f)(k, u)
    }
}

/// Keeps every output sample (`values[output][step]`).
#[derive(Debug, Clone, Default)]
pub struct Recorder {
    /// Recorded values.
    pub values: Vec<Vec<f64>>,
}

impl OutputSink for Recorder {
    fn record(&mut self, _k: usize, y: &[f64]) {
        if self.values.len() != y.len() {
            self.values = vec![Vec::new(); y.len()];
        }
        for (v, x) in self.values.iter_mut().zip(y) {
            v.push(*x);
        }
    }
}

/// Streaming summary statistics per output: memory independent of the run length.
#[derive(Debug, Clone, Default)]
pub struct Summary {
    /// Samples seen.
    pub count: usize,
    /// Sum per output.
    pub sum: Vec<f64>,
    /// Sum of squares per output.
    pub sum_sq: Vec<f64>,
    /// Minimum per output.
    pub min: Vec<f64>,
    /// Maximum per output.
    pub max: Vec<f64>,
}

impl OutputSink for Summary {
    #[inline(always)]
    fn record(&mut self, _k: usize, y: &[f64]) {
        if self.count == 0 {
            self.sum = vec![0.0; y.len()];
            self.sum_sq = vec![0.0; y.len()];
            self.min = vec![f64::INFINITY; y.len()];
            self.max = vec![f64::NEG_INFINITY; y.len()];
        }
        self.count += 1;
        let n = y.len();
        let (sum, sum_sq, min, max) = (
            &mut self.sum[..n],
            &mut self.sum_sq[..n],
            &mut self.min[..n],
            &mut self.max[..n],
        );
        for i in 0..n {
            let x = y[i];
            sum[i] += x;
            sum_sq[i] += x * x;
            min[i] = smaller(min[i], x);
            max[i] = larger(max[i], x);
        }
    }
}

impl Summary {
    /// Root mean square of output `i` over the run (about zero, i.e. about static equilibrium).
    pub fn rms(&self, i: usize) -> f64 {
        (self.sum_sq[i] / self.count.max(1) as f64).sqrt()
    }
    /// Largest absolute value of output `i`.
    pub fn peak(&self, i: usize) -> f64 {
        self.min[i].abs().max(self.max[i].abs())
    }
    /// Mean of output `i`.
    pub fn mean(&self, i: usize) -> f64 {
        self.sum[i] / self.count.max(1) as f64
    }
}

/// Which recursion to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Multiply by the dense `Φ` every step: the reference.
    Dense,
    /// Diagonal recursion in the modal basis; an error if the basis is not accurate.
    Modal,
    /// Modal when accurate, dense otherwise.
    Auto,
}

#[derive(Debug, Clone)]
struct DenseRecursion {
    ns: usize,
    /// Row-major `Φ`.
    phi: Vec<f64>,
    /// Row-major `ΦΓ₁ + Γ₀` (states × inputs).
    b: Vec<f64>,
    /// Row-major `C` (outputs × states).
    c: Vec<f64>,
}

/// Modal data in structure-of-arrays layout, modes padded to a multiple of [`LANES`].
#[derive(Debug, Clone)]
struct ModalRecursion {
    nm: usize,
    mu_re: Vec<f64>,
    mu_im: Vec<f64>,
    /// `b[i * nm + j]`: weight of input `i` on mode `j`.
    b_re: Vec<f64>,
    b_im: Vec<f64>,
    /// Outputs padded to a multiple of [`LANES`].
    nyp: usize,
    /// `c[j * nyp + o]`: weight of mode `j` in output `o`, conjugate pairs folded in (×2); mode
    /// by mode, so one mode's contributions to all outputs are adjacent and add as vectors.
    c_re: Vec<f64>,
    c_im: Vec<f64>,
    /// `d0[i * nyp + o]`: the direct term `CΓ₁ + D₀` input by input, outputs padded.
    d0: Vec<f64>,
    /// `D₁` the same way, or empty when zero.
    d1: Vec<f64>,
    /// `V⁻¹` rows of the kept modes, to start from an equilibrium state (row-major, nm × ns).
    vinv_re: Vec<f64>,
    vinv_im: Vec<f64>,
    /// `V` of the kept modes, conjugate pairs folded in (×2), to give back the physical state
    /// (row-major, ns × nm).
    v_re: Vec<f64>,
    v_im: Vec<f64>,
}

const LANES: usize = 4;

/// A prepared exact simulation for one model and one step size.
#[derive(Debug, Clone)]
pub struct Recursion {
    dt_s: f64,
    ns: usize,
    nu: usize,
    ny: usize,
    gamma1: DMatrix<f64>,
    static_gain: DMatrix<f64>,
    /// Row-major `CΓ₁ + D₀`.
    d0: Vec<f64>,
    /// Row-major `D₁`, or empty when zero.
    d1: Vec<f64>,
    dense: DenseRecursion,
    modal: Option<ModalRecursion>,
    modal_error: f64,
}

/// `m` (outputs × inputs) input by input, each input's column padded to `p` outputs.
fn by_input(m: &DMatrix<f64>, p: usize) -> Vec<f64> {
    let mut v = vec![0.0; m.ncols() * p];
    for i in 0..m.ncols() {
        for o in 0..m.nrows() {
            v[i * p + o] = m[(o, i)];
        }
    }
    v
}

fn row_major(m: &DMatrix<f64>) -> Vec<f64> {
    let mut v = Vec::with_capacity(m.len());
    for i in 0..m.nrows() {
        for j in 0..m.ncols() {
            v.push(m[(i, j)]);
        }
    }
    v
}

impl Recursion {
    /// Prepares the recursion for step `dt_s` (s).
    pub fn new(ss: &StateSpace, dt_s: f64, method: Method) -> Result<Self, Error> {
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return Err(Error::InvalidRequest(format!(
                "time step {dt_s} s must be finite and > 0"
            )));
        }
        let disc = Discretisation::first_order_hold(ss, dt_s);
        let b = &disc.phi * &disc.gamma1 + &disc.gamma0;
        let d0 = &ss.c * &disc.gamma1 + &ss.d0;
        let dense = DenseRecursion {
            ns: ss.n_states(),
            phi: row_major(&disc.phi),
            b: row_major(&b),
            c: row_major(&ss.c),
        };
        let (modal, modal_error) = match method {
            Method::Dense => (None, f64::NAN),
            Method::Modal | Method::Auto => match modal_recursion(ss, dt_s, &disc.phi, &b, &d0) {
                Some((m, err)) if err <= 1e-10 => (Some(m), err),
                Some((_, err)) if method == Method::Auto => (None, err),
                Some((_, err)) => {
                    return Err(Error::Numerical(format!(
                        "the modal basis reproduces the discrete system only to {err:.1e} relative \
                         (repeated or defective eigenvalues); use the dense recursion"
                    )));
                }
                None if method == Method::Auto => (None, f64::NAN),
                None => {
                    return Err(Error::Numerical(
                        "eigen-decomposition of the state matrix failed".into(),
                    ));
                }
            },
        };
        Ok(Recursion {
            dt_s,
            ns: ss.n_states(),
            nu: ss.n_inputs(),
            ny: ss.n_outputs(),
            gamma1: disc.gamma1,
            static_gain: ss.static_gain.clone(),
            d0: row_major(&d0),
            d1: if ss.d1.iter().any(|x| *x != 0.0) {
                row_major(&ss.d1)
            } else {
                Vec::new()
            },
            dense,
            modal,
            modal_error,
        })
    }

    /// Bytes held on the heap (for the bound of [`super::cache`]).
    pub fn heap_bytes(&self) -> usize {
        let m = self.modal.as_ref().map_or(0, |m| {
            [
                &m.mu_re, &m.mu_im, &m.b_re, &m.b_im, &m.c_re, &m.c_im, &m.d0, &m.d1, &m.vinv_re, &m.vinv_im, &m.v_re,
                &m.v_im,
            ]
            .iter()
            .map(|v| v.len())
            .sum()
        });
        let d = self.dense.phi.len() + self.dense.b.len() + self.dense.c.len();
        8 * (self.gamma1.len() + self.static_gain.len() + self.d0.len() + self.d1.len() + d + m)
    }

    /// The step size, s.
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// True when the modal recursion is used.
    pub fn is_modal(&self) -> bool {
        self.modal.is_some()
    }

    /// Relative error of the modal reconstruction of `Φ` and the input matrix (NaN if not tried).
    pub fn modal_error(&self) -> f64 {
        self.modal_error
    }

    /// Runs the recursion from equilibrium on the first sample's road heights, feeding every
    /// step's outputs to `sink`.
    pub fn run<I: InputSource + ?Sized, S: OutputSink + ?Sized>(&self, input: &mut I, sink: &mut S) {
        self.run_impl::<false, I, S>(input, sink);
    }

    /// [`Self::run`] until the sink is [`finished`](OutputSink::finished) after a step: returns
    /// `None` when it never was, else the number `k` of steps it accepted (every step before the
    /// one it refused) and the physical state `s` of step `k − 1` (of step 0 when it refused the
    /// first), from which another solver can go on. Keeps the step before in a second modal
    /// state, the two swapped each step (no copy).
    pub fn run_until<I: InputSource + ?Sized, S: OutputSink + ?Sized>(
        &self,
        input: &mut I,
        sink: &mut S,
    ) -> Option<(usize, DVector<f64>)> {
        self.run_impl::<true, I, S>(input, sink)
    }

    fn run_impl<const STOP: bool, I: InputSource + ?Sized, S: OutputSink + ?Sized>(
        &self,
        input: &mut I,
        sink: &mut S,
    ) -> Option<(usize, DVector<f64>)> {
        let n = input.n_steps();
        if n == 0 {
            return None;
        }
        let mut io = StepIo::new(self.nu, self.ny);
        input.fill(0, &mut io.u);
        io.u_prev.copy_from_slice(&io.u);
        // Start: s₀ = equilibrium on u₀; s̃₀ = s₀ − Γ₁u₀.
        let uv = DVector::from_column_slice(&io.u);
        let n_dof = self.static_gain.nrows();
        let mut s0 = DVector::zeros(self.ns);
        s0.rows_mut(0, n_dof).copy_from(&(&self.static_gain * &uv));
        let s_tilde = s0 - &self.gamma1 * &uv;
        // The physical state of `s̃` on the road heights `u`.
        let physical = |s_tilde: DVector<f64>, u: &[f64]| s_tilde + &self.gamma1 * DVector::from_column_slice(u);
        match &self.modal {
            Some(m) => {
                let nm = m.nm;
                let mut z = ModalState {
                    re: vec![0.0; nm],
                    im: vec![0.0; nm],
                };
                for j in 0..nm {
                    let (mut ar, mut ai) = (0.0, 0.0);
                    for (l, s) in s_tilde.iter().enumerate() {
                        ar += m.vinv_re[j * self.ns + l] * s;
                        ai += m.vinv_im[j * self.ns + l] * s;
                    }
                    z.re[j] = ar;
                    z.im[j] = ai;
                }
                // One loop per padded output count, so the accumulators of `output` live in
                // registers; each compiled for AVX2 as well and chosen at run time (`modal_steps`).
                let stopped = match m.nyp {
                    4 => self.modal_steps::<4, STOP, I, S>(m, z, io, n, input, sink),
                    8 => self.modal_steps::<8, STOP, I, S>(m, z, io, n, input, sink),
                    12 => self.modal_steps::<12, STOP, I, S>(m, z, io, n, input, sink),
                    16 => self.modal_steps::<16, STOP, I, S>(m, z, io, n, input, sink),
                    _ => self.modal_steps::<0, STOP, I, S>(m, z, io, n, input, sink),
                };
                stopped.map(|(k, z, u)| {
                    let s_tilde = DVector::from_fn(self.ns, |i, _| {
                        (0..nm)
                            .map(|j| m.v_re[i * nm + j] * z.re[j] - m.v_im[i * nm + j] * z.im[j])
                            .sum()
                    });
                    (k, physical(s_tilde, &u))
                })
            }
            None => {
                let d = &self.dense;
                let mut s: Vec<f64> = s_tilde.iter().copied().collect();
                let mut s_new = vec![0.0; self.ns];
                let mut s_prev = s.clone();
                for k in 0..n {
                    self.prepare_step(k, n, input, &mut io);
                    for (o, yo) in io.y.iter_mut().enumerate() {
                        *yo += dot(&d.c[o * d.ns..(o + 1) * d.ns], &s);
                    }
                    sink.record_on_road(k, &io.y, [&io.u_prev, &io.u, &io.u_next]);
                    if STOP && sink.finished() {
                        let (state, u) = if k == 0 { (&s, &io.u) } else { (&s_prev, &io.u_prev) };
                        return Some((k, physical(DVector::from_column_slice(state), u)));
                    }
                    for (i, sn) in s_new.iter_mut().enumerate() {
                        *sn = dot(&d.phi[i * d.ns..(i + 1) * d.ns], &s)
                            + dot(&d.b[i * self.nu..(i + 1) * self.nu], &io.u);
                    }
                    if STOP {
                        s_prev.copy_from_slice(&s);
                    }
                    std::mem::swap(&mut s, &mut s_new);
                    if k % FLUSH_EVERY == 0 {
                        flush_subnormal(&mut s);
                    }
                    io.shift();
                }
                None
            }
        }
    }

    /// The modal loop with the outputs padded to `P` (0: any count). `pulp` compiles it for
    /// x86-64-v3 (AVX2) besides the baseline and runs the one the processor has: the same
    /// operations in the same order (Rust never fuses a multiply and an add on its own), so both
    /// give the same bits, the wider one about 1.5× sooner.
    #[allow(clippy::type_complexity)]
    fn modal_steps<const P: usize, const STOP: bool, I: InputSource + ?Sized, S: OutputSink + ?Sized>(
        &self,
        m: &ModalRecursion,
        z: ModalState,
        io: StepIo,
        n: usize,
        input: &mut I,
        sink: &mut S,
    ) -> Option<(usize, ModalState, Vec<f64>)> {
        pulp::Arch::new().dispatch(ModalLoop::<P, STOP, I, S> {
            rec: self,
            m,
            z,
            io,
            n,
            input,
            sink,
        })
    }

    /// Reads the next step's road heights and computes the direct part of step `k`'s outputs.
    #[inline(always)]
    fn prepare_step<I: InputSource + ?Sized>(&self, k: usize, n: usize, input: &mut I, io: &mut StepIo) {
        self.next_input(k, n, input, io);
        self.direct(&io.u, &io.udot, &mut io.y);
    }

    /// Reads the next step's road heights (the last step's again at the end) and the road
    /// velocity at step `k` when an output needs it.
    #[inline(always)]
    fn next_input<I: InputSource + ?Sized>(&self, k: usize, n: usize, input: &mut I, io: &mut StepIo) {
        if k + 1 < n {
            input.fill(k + 1, &mut io.u_next);
        } else {
            io.u_next.copy_from_slice(&io.u);
        }
        if !self.d1.is_empty() {
            let h2 = 2.0 * self.dt_s;
            for i in 0..self.nu {
                io.udot[i] = (io.u_next[i] - io.u_prev[i]) / h2;
            }
        }
    }

    /// `y = (CΓ₁ + D₀)u + D₁u̇`.
    #[inline(always)]
    fn direct(&self, u: &[f64], udot: &[f64], y: &mut [f64]) {
        let nu = self.nu;
        for (o, yo) in y.iter_mut().enumerate() {
            let mut acc = dot(&self.d0[o * nu..(o + 1) * nu], u);
            if !self.d1.is_empty() {
                acc += dot(&self.d1[o * nu..(o + 1) * nu], udot);
            }
            *yo = acc;
        }
    }
}

/// The road heights around a step and the outputs of the step.
struct StepIo {
    u_prev: Vec<f64>,
    u: Vec<f64>,
    u_next: Vec<f64>,
    udot: Vec<f64>,
    y: Vec<f64>,
}

impl StepIo {
    fn new(nu: usize, ny: usize) -> Self {
        StepIo {
            u_prev: vec![0.0; nu],
            u: vec![0.0; nu],
            u_next: vec![0.0; nu],
            udot: vec![0.0; nu],
            y: vec![0.0; ny],
        }
    }

    /// On to the next step.
    #[inline(always)]
    fn shift(&mut self) {
        std::mem::swap(&mut self.u_prev, &mut self.u);
        std::mem::swap(&mut self.u, &mut self.u_next);
    }
}

/// The modal loop as a `pulp` operation, so its body is compiled inside each instruction set's
/// function ([`Recursion::modal_steps`]).
struct ModalLoop<'a, const P: usize, const STOP: bool, I: ?Sized, S: ?Sized> {
    rec: &'a Recursion,
    m: &'a ModalRecursion,
    z: ModalState,
    io: StepIo,
    n: usize,
    input: &'a mut I,
    sink: &'a mut S,
}

impl<const P: usize, const STOP: bool, I: InputSource + ?Sized, S: OutputSink + ?Sized> pulp::WithSimd
    for ModalLoop<'_, P, STOP, I, S>
{
    /// With `STOP`, where the sink finished: the steps it accepted, the modal state of the last
    /// one (of the first when it accepted none) and that step's road heights.
    type Output = Option<(usize, ModalState, Vec<f64>)>;

    #[inline(always)]
    fn with_simd<Simd: pulp::Simd>(self, _simd: Simd) -> Self::Output {
        let ModalLoop {
            rec,
            m,
            mut z,
            mut io,
            n,
            input,
            sink,
        } = self;
        let mut y = [0.0; P];
        let mut z_prev = if STOP {
            ModalState {
                re: z.re.clone(),
                im: z.im.clone(),
            }
        } else {
            ModalState {
                re: Vec::new(),
                im: Vec::new(),
            }
        };
        for k in 0..n {
            if P == 0 {
                rec.prepare_step(k, n, input, &mut io);
                m.output_any(&z, &mut io.y);
                sink.record_on_road(k, &io.y, [&io.u_prev, &io.u, &io.u_next]);
            } else {
                rec.next_input(k, n, input, &mut io);
                m.direct::<P>(&io.u, &io.udot, &mut y);
                m.output::<P>(&z, &mut y);
                sink.record_on_road(k, &y[..rec.ny], [&io.u_prev, &io.u, &io.u_next]);
            }
            if STOP {
                if sink.finished() {
                    return Some(if k == 0 { (0, z, io.u) } else { (k, z_prev, io.u_prev) });
                }
                // Step k + 1's state into the buffer of step k − 1's, then the two swapped.
                m.advance_into(&z, &mut z_prev, &io.u);
                std::mem::swap(&mut z, &mut z_prev);
            } else {
                m.advance(&mut z, &io.u);
            }
            if k % FLUSH_EVERY == 0 {
                flush_subnormal(&mut z.re);
                flush_subnormal(&mut z.im);
            }
            io.shift();
        }
        None
    }
}

/// Modal coordinates of the kept modes, real and imaginary parts.
struct ModalState {
    re: Vec<f64>,
    im: Vec<f64>,
}

/// How often (in steps) decayed states are flushed to zero.
const FLUSH_EVERY: usize = 1024;

/// Sets states below 1e-200 to zero. A free response decays geometrically; left alone it enters
/// the subnormal range, where floating-point arithmetic is about a hundred times slower (a run
/// over a long flat road after one bump slowed by 8× before this). 1e-200 m is far below any
/// physical meaning, so results are unchanged.
#[inline]
fn flush_subnormal(x: &mut [f64]) {
    for v in x {
        if v.abs() < 1e-200 {
            *v = 0.0;
        }
    }
}

#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl ModalRecursion {
    /// `y += Re(Σ_j c_j z_j)`. Four accumulators per output, mode `j` in accumulator `j mod 4`,
    /// summed `(a₀ + a₁) + (a₂ + a₃)`: the order of the one-output-at-a-time loop this replaced,
    /// so the bits are the same, with all outputs of a mode added together (`P` of them, the
    /// padded count, or any count for `P = 0`).
    #[inline(always)]
    fn output<const P: usize>(&self, z: &ModalState, y: &mut [f64; P]) {
        let mut acc = [[0.0f64; P]; LANES];
        let modes = z.re.chunks_exact(LANES).zip(z.im.chunks_exact(LANES));
        let weights = self.c_re.chunks_exact(LANES * P).zip(self.c_im.chunks_exact(LANES * P));
        for ((zr, zi), (cr, ci)) in modes.zip(weights) {
            for l in 0..LANES {
                let cr = &cr[l * P..(l + 1) * P];
                let ci = &ci[l * P..(l + 1) * P];
                for o in 0..P {
                    acc[l][o] += cr[o] * zr[l] - ci[o] * zi[l];
                }
            }
        }
        for (o, yo) in y.iter_mut().enumerate() {
            *yo += (acc[0][o] + acc[1][o]) + (acc[2][o] + acc[3][o]);
        }
    }

    /// `y = (CΓ₁ + D₀)u + D₁u̇` for all `P` (padded) outputs together, each a sum from −0 in
    /// input order as [`Recursion::direct`] does it, so the bits are the same.
    #[inline(always)]
    fn direct<const P: usize>(&self, u: &[f64], udot: &[f64], y: &mut [f64; P]) {
        let mut a = [-0.0f64; P];
        for (i, ui) in u.iter().enumerate() {
            let d: &[f64; P] = self.d0[i * P..(i + 1) * P].try_into().expect("P columns");
            for o in 0..P {
                a[o] += d[o] * ui;
            }
        }
        if !self.d1.is_empty() {
            let mut b = [-0.0f64; P];
            for (i, ui) in udot.iter().enumerate() {
                let d: &[f64; P] = self.d1[i * P..(i + 1) * P].try_into().expect("P columns");
                for o in 0..P {
                    b[o] += d[o] * ui;
                }
            }
            for o in 0..P {
                a[o] += b[o];
            }
        }
        *y = a;
    }

    /// [`Self::output`] for any number of outputs, one at a time.
    fn output_any(&self, z: &ModalState, y: &mut [f64]) {
        let p = self.nyp;
        for (o, yo) in y.iter_mut().enumerate() {
            let mut acc = [0.0f64; LANES];
            for (q, (zr, zi)) in z.re.chunks_exact(LANES).zip(z.im.chunks_exact(LANES)).enumerate() {
                for l in 0..LANES {
                    let j = q * LANES + l;
                    acc[l] += self.c_re[j * p + o] * zr[l] - self.c_im[j * p + o] * zi[l];
                }
            }
            *yo += (acc[0] + acc[1]) + (acc[2] + acc[3]);
        }
    }

    /// `z ← μ∘z + B u`, four modes at a time: each mode's `μz`, then its input terms in input
    /// order (the order of the mode-at-a-time loop, so the same bits), loaded and stored once.
    #[inline(always)]
    fn advance(&self, z: &mut ModalState, u: &[f64]) {
        let chunks = z.re.chunks_exact_mut(LANES).zip(z.im.chunks_exact_mut(LANES));
        self.advance_chunks(
            chunks.map(|(zr, zi)| {
                let (r, i): ([f64; LANES], [f64; LANES]) = (
                    zr[..].try_into().expect("LANES modes"),
                    zi[..].try_into().expect("LANES modes"),
                );
                ((r, i), (zr, zi))
            }),
            u,
        );
    }

    /// [`Self::advance`] from `z` into `next` (the same operations), leaving `z` as it was: a
    /// loop that keeps the step before swaps the two instead of copying one.
    #[inline(always)]
    fn advance_into(&self, z: &ModalState, next: &mut ModalState, u: &[f64]) {
        let from = z.re.chunks_exact(LANES).zip(z.im.chunks_exact(LANES));
        let to = next.re.chunks_exact_mut(LANES).zip(next.im.chunks_exact_mut(LANES));
        self.advance_chunks(
            from.zip(to).map(|((zr, zi), out)| {
                let (r, i): ([f64; LANES], [f64; LANES]) =
                    (zr.try_into().expect("LANES modes"), zi.try_into().expect("LANES modes"));
                ((r, i), out)
            }),
            u,
        );
    }

    /// The advance of each chunk of four modes: its state and where the next goes.
    #[inline(always)]
    fn advance_chunks<'z>(
        &self,
        chunks: impl Iterator<Item = (([f64; LANES], [f64; LANES]), (&'z mut [f64], &'z mut [f64]))>,
        u: &[f64],
    ) {
        let nm = self.nm;
        let mu = self.mu_re.chunks_exact(LANES).zip(self.mu_im.chunks_exact(LANES));
        for (q, (((zr, zi), (out_r, out_i)), (mr, mi))) in chunks.zip(mu).enumerate() {
            let mut nr = [0.0f64; LANES];
            let mut ni = [0.0f64; LANES];
            for l in 0..LANES {
                nr[l] = mr[l] * zr[l] - mi[l] * zi[l];
                ni[l] = mr[l] * zi[l] + mi[l] * zr[l];
            }
            for (k, uk) in u.iter().enumerate() {
                let at = k * nm + q * LANES;
                let br: &[f64; LANES] = self.b_re[at..at + LANES].try_into().expect("LANES modes");
                let bi: &[f64; LANES] = self.b_im[at..at + LANES].try_into().expect("LANES modes");
                for l in 0..LANES {
                    nr[l] += br[l] * uk;
                    ni[l] += bi[l] * uk;
                }
            }
            out_r.copy_from_slice(&nr);
            out_i.copy_from_slice(&ni);
        }
    }
}

/// Builds the modal recursion; returns it with the relative reconstruction error of `Φ` and `B`.
fn modal_recursion(
    ss: &StateSpace,
    dt_s: f64,
    phi: &DMatrix<f64>,
    b: &DMatrix<f64>,
    d0: &DMatrix<f64>,
) -> Option<(ModalRecursion, f64)> {
    let ns = ss.n_states();
    let (lambda, v) = super::modal::eigen(&ss.a)?;
    let vinv = v.clone().try_inverse()?;
    // Keep one mode of each conjugate pair (Im λ > 0, folded ×2) and every real mode.
    let kept = super::modal::kept_modes(&lambda);
    let nm = kept.len().div_ceil(LANES) * LANES;
    let nu = ss.n_inputs();
    let ny = ss.n_outputs();
    let nyp = ny.div_ceil(LANES) * LANES;
    let mut m = ModalRecursion {
        nm,
        mu_re: vec![0.0; nm],
        mu_im: vec![0.0; nm],
        b_re: vec![0.0; nu * nm],
        b_im: vec![0.0; nu * nm],
        nyp,
        c_re: vec![0.0; nm * nyp],
        c_im: vec![0.0; nm * nyp],
        d0: by_input(d0, nyp),
        d1: if ss.d1.iter().any(|x| *x != 0.0) {
            by_input(&ss.d1, nyp)
        } else {
            Vec::new()
        },
        vinv_re: vec![0.0; nm * ns],
        vinv_im: vec![0.0; nm * ns],
        v_re: vec![0.0; ns * nm],
        v_im: vec![0.0; ns * nm],
    };
    let bc = b.map(|x| Complex64::new(x, 0.0));
    let cc = ss.c.map(|x| Complex64::new(x, 0.0));
    let vb = &vinv * &bc;
    let cv = &cc * &v;
    let mut phi_rec = DMatrix::<f64>::zeros(ns, ns);
    let mut b_rec = DMatrix::<f64>::zeros(ns, nu);
    for (slot, &(j, fold)) in kept.iter().enumerate() {
        let mu = (lambda[j] * dt_s).exp();
        m.mu_re[slot] = mu.re;
        m.mu_im[slot] = mu.im;
        for i in 0..nu {
            m.b_re[i * nm + slot] = vb[(j, i)].re;
            m.b_im[i * nm + slot] = vb[(j, i)].im;
        }
        for o in 0..ny {
            m.c_re[slot * nyp + o] = fold * cv[(o, j)].re;
            m.c_im[slot * nyp + o] = fold * cv[(o, j)].im;
        }
        for l in 0..ns {
            m.vinv_re[slot * ns + l] = vinv[(j, l)].re;
            m.vinv_im[slot * ns + l] = vinv[(j, l)].im;
            m.v_re[l * nm + slot] = fold * v[(l, j)].re;
            m.v_im[l * nm + slot] = fold * v[(l, j)].im;
        }
        for r in 0..ns {
            let vr = v[(r, j)];
            for c in 0..ns {
                phi_rec[(r, c)] += fold * (vr * mu * vinv[(j, c)]).re;
            }
            for c in 0..nu {
                b_rec[(r, c)] += fold * (vr * vb[(j, c)]).re;
            }
        }
    }
    let err_phi = (&phi_rec - phi).norm() / phi.norm().max(f64::MIN_POSITIVE);
    let err_b = (&b_rec - b).norm() / b.norm().max(f64::MIN_POSITIVE);
    Some((m, err_phi.max(err_b)))
}
