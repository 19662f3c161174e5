//! The exact first-order-hold integrals of `ṡ = A s + B w(t)` over a step of any length `τ`, with
//! `w` the straight line from `w_a` to `w_b`:
//!
//! `s(τ) = Φ s_a + Ψ₀ w_a + (Ψ₁/τ)(w_b − w_a)`, `Φ = e^{Aτ}`, `Ψ₀ = ∫₀^τ e^{Ar} dr B`,
//! `Ψ₁/τ = (1/τ)∫₀^τ e^{A(τ−σ)} σ dσ B`.
//!
//! Two ways to the same three matrices:
//!
//! * [`block_exponential`]: one exponential of the block matrix `[[Aτ, Bτ, 0], [0, 0, I], [0, 0, 0]]`,
//!   whose first block row is `[Φ, Ψ₀, Ψ₁/τ]` (Van Loan, *Computing integrals involving the matrix
//!   exponential*, IEEE TAC 1978; Franklin, Powell & Workman, *Digital Control of Dynamic
//!   Systems*, §6.3). Padé with scaling and squaring at dimension `n + 2m`: about `30·dim³` flops.
//! * [`ModalHold`]: with `A = V Λ V⁻¹` the integrals are diagonal in the modes, with the scalar
//!   functions of `z = λτ` (the "φ-functions" of exponential integrators: Hochbruck & Ostermann,
//!   *Exponential integrators*, Acta Numerica 2010, §2)
//!   `φ₁(z) = (e^z − 1)/z = Σ zᵏ/(k+1)!` and `φ₂(z) = (e^z − 1 − z)/z² = Σ zᵏ/(k+2)!`:
//!   `Φ = V e^{Λτ} V⁻¹`, `Ψ₀ = V diag(τ φ₁(λτ)) V⁻¹B`, `Ψ₁/τ = V diag(τ φ₂(λτ)) V⁻¹B`
//!   (`∫₀^τ e^{λr}(τ − r) dr / τ = τ φ₂(λτ)`, by parts). One mode of each complex-conjugate pair
//!   is kept and its real part doubled. Cost `O(n·modes·(n + m))` per step length, no
//!   factorisation: the nonlinear solver needs new matrices at every located event
//!   (`dynamics/nonlinear/`), and this is what makes events cheap.
//!
//! The modal form is only as good as the eigenvector basis: [`ModalHold::new`] builds it and
//! accepts it only when it reproduces the block exponential's three matrices to
//! [`MODAL_TOLERANCE`] (relative: `Φ` as a whole, each input column on its own) at the step
//! lengths it is given (the slow path checks
//! the fast one); a defective or ill-conditioned `A` falls back to the block exponential.

use nalgebra::DMatrix;
use num_complex::Complex64;

/// The modal matrices must reproduce the block exponential's to this, relative
/// ([`Hold::relative_error`]).
pub const MODAL_TOLERANCE: f64 = 1e-10;

/// `Φ`, `Ψ₀` and `Ψ₁/τ` of one step length (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Hold {
    /// `e^{Aτ}` (states × states).
    pub phi: DMatrix<f64>,
    /// `∫₀^τ e^{Ar} dr B` (states × inputs).
    pub psi0: DMatrix<f64>,
    /// `(1/τ)∫₀^τ e^{A(τ−σ)} σ dσ B` (states × inputs).
    pub psi1_over_len: DMatrix<f64>,
}

impl Hold {
    /// The largest relative difference from `other`'s: of `Φ` (Frobenius) and of every column
    /// of `Ψ₀` and `Ψ₁/τ` on its own (an input column of small scale, such as a force's, is held
    /// to the same relative accuracy as the largest).
    pub fn relative_error(&self, other: &Hold) -> f64 {
        let rel = |a: &DMatrix<f64>, b: &DMatrix<f64>| (a - b).norm() / b.norm().max(f64::MIN_POSITIVE);
        let columns = |a: &DMatrix<f64>, b: &DMatrix<f64>| {
            (0..b.ncols())
                .map(|j| (a.column(j) - b.column(j)).norm() / b.column(j).norm().max(f64::MIN_POSITIVE))
                .fold(0.0, f64::max)
        };
        rel(&self.phi, &other.phi)
            .max(columns(&self.psi0, &other.psi0))
            .max(columns(&self.psi1_over_len, &other.psi1_over_len))
    }
}

/// The three matrices of a step of `len_s` from one block exponential (module docs).
pub fn block_exponential(a: &DMatrix<f64>, b: &DMatrix<f64>, len_s: f64) -> Hold {
    let (n, m) = (a.nrows(), b.ncols());
    let dim = n + 2 * m;
    let mut big = DMatrix::zeros(dim, dim);
    big.view_mut((0, 0), (n, n)).copy_from(&(a * len_s));
    big.view_mut((0, n), (n, m)).copy_from(&(b * len_s));
    for i in 0..m {
        big[(n + i, n + m + i)] = 1.0;
    }
    let x = big.exp();
    Hold {
        phi: x.view((0, 0), (n, n)).into_owned(),
        psi0: x.view((0, n), (n, m)).into_owned(),
        psi1_over_len: x.view((0, n + m), (n, m)).into_owned(),
    }
}

/// `(φ₁(z), φ₂(z))` (module docs), from [`exp_and_phi_functions`].
pub(crate) fn phi_functions(z: Complex64) -> (Complex64, Complex64) {
    let (_, f1, f2) = exp_and_phi_functions(z);
    (f1, f2)
}

/// `(e^z, φ₁(z), φ₂(z))`. Inside the unit circle, where the closed forms lose digits to
/// cancellation, the Taylor series of `φ₂ = Σ zᵏ/(k+2)!` (Horner) with as many terms as `|z|`
/// needs for a remainder below `1e-17·φ₂(0)`, and from it `φ₁ = 1 + zφ₂` and `e^z = 1 + zφ₁`
/// (no cancellation: the added terms are smaller than 1); outside, the closed forms.
#[inline(always)]
pub(crate) fn exp_and_phi_functions(z: Complex64) -> (Complex64, Complex64, Complex64) {
    let r = z.norm();
    if r < 1.0 {
        // The smallest K with |z|^K/(K+2)! < 1e-17/2: at most 17 for |z| < 1.
        let (mut terms, mut bound) = (0usize, 0.5);
        while bound >= 0.5e-17 && terms < 22 {
            terms += 1;
            bound *= r / (terms + 2) as f64;
        }
        let mut p = Complex64::new(1.0, 0.0);
        for k in (1..=terms).rev() {
            p = Complex64::new(1.0, 0.0) + p * z * (1.0 / (k + 2) as f64);
        }
        let f2 = p * 0.5;
        let f1 = Complex64::new(1.0, 0.0) + z * f2;
        (Complex64::new(1.0, 0.0) + z * f1, f1, f2)
    } else {
        let e = z.exp();
        let p1 = (e - 1.0) / z;
        (e, p1, (p1 - 1.0) / z)
    }
}

/// The modal form of the first-order-hold integrals of one `(A, B)` (module docs).
#[derive(Debug, Clone)]
pub struct ModalHold {
    /// The kept eigenvalues (one of each conjugate pair, every real one).
    pub(crate) lambda: Vec<Complex64>,
    /// Real and imaginary parts of the kept eigenvectors, each column times its fold (2 for a
    /// pair, 1 for a real mode): states × kept.
    pub(crate) v_re: DMatrix<f64>,
    pub(crate) v_im: DMatrix<f64>,
    /// The kept rows of `V⁻¹`: kept × states.
    pub(crate) vinv_re: DMatrix<f64>,
    pub(crate) vinv_im: DMatrix<f64>,
    /// The kept rows of `V⁻¹B`: kept × inputs.
    pub(crate) w_re: DMatrix<f64>,
    pub(crate) w_im: DMatrix<f64>,
}

impl ModalHold {
    /// The modal form of `(a, b)`, when `A` has an eigenvector basis in which the matrices of
    /// every step length in `check_lens_s` equal the block exponential's to [`MODAL_TOLERANCE`];
    /// else `None`.
    pub fn new(a: &DMatrix<f64>, b: &DMatrix<f64>, check_lens_s: &[f64]) -> Option<Self> {
        let (lambda, v) = super::modal::eigen(a)?;
        let vinv = v.clone().try_inverse()?;
        let kept = super::modal::kept_modes(&lambda);
        let (n, m, nk) = (a.nrows(), b.ncols(), kept.len());
        let w = &vinv * b.map(|x| Complex64::new(x, 0.0));
        let hold = ModalHold {
            lambda: kept.iter().map(|&(j, _)| lambda[j]).collect(),
            v_re: DMatrix::from_fn(n, nk, |r, c| kept[c].1 * v[(r, kept[c].0)].re),
            v_im: DMatrix::from_fn(n, nk, |r, c| kept[c].1 * v[(r, kept[c].0)].im),
            vinv_re: DMatrix::from_fn(nk, n, |r, c| vinv[(kept[r].0, c)].re),
            vinv_im: DMatrix::from_fn(nk, n, |r, c| vinv[(kept[r].0, c)].im),
            w_re: DMatrix::from_fn(nk, m, |r, c| w[(kept[r].0, c)].re),
            w_im: DMatrix::from_fn(nk, m, |r, c| w[(kept[r].0, c)].im),
        };
        let accepted = check_lens_s
            .iter()
            .all(|&len| hold.matrices(len).relative_error(&block_exponential(a, b, len)) <= MODAL_TOLERANCE);
        accepted.then_some(hold)
    }

    /// The three matrices of a step of `len_s`.
    pub fn matrices(&self, len_s: f64) -> Hold {
        let nk = self.lambda.len();
        // Re((V·diag(d))·R) = (V_re·d_re − V_im·d_im)·R_re − (V_re·d_im + V_im·d_re)·R_im.
        let scaled = |d: &[Complex64], r_re: &DMatrix<f64>, r_im: &DMatrix<f64>| {
            let mut l_re = self.v_re.clone();
            let mut l_im = self.v_im.clone();
            for (c, dc) in d.iter().enumerate() {
                for (x_re, x_im) in l_re.column_mut(c).iter_mut().zip(l_im.column_mut(c).iter_mut()) {
                    let (a, b) = (*x_re, *x_im);
                    *x_re = a * dc.re - b * dc.im;
                    *x_im = a * dc.im + b * dc.re;
                }
            }
            let mut out = &l_re * r_re;
            out.gemm(-1.0, &l_im, r_im, 1.0);
            out
        };
        let (mut mu, mut p0, mut p1) = (Vec::with_capacity(nk), Vec::with_capacity(nk), Vec::with_capacity(nk));
        for &l in &self.lambda {
            let z = l * len_s;
            let (f1, f2) = phi_functions(z);
            mu.push(z.exp());
            p0.push(f1 * len_s);
            p1.push(f2 * len_s);
        }
        Hold {
            phi: scaled(&mu, &self.vinv_re, &self.vinv_im),
            psi0: scaled(&p0, &self.w_re, &self.w_im),
            psi1_over_len: scaled(&p1, &self.w_re, &self.w_im),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_phi_functions_are_continuous_across_the_unit_circle_and_match_their_closed_forms() {
        // Both branches at |z| = 1 ± 1e-9 in several directions, and the closed forms far out.
        for angle in [0.0f64, 0.7, 1.6, 2.5, 3.1] {
            let dir = Complex64::from_polar(1.0, angle);
            let (a1, a2) = phi_functions(dir * (1.0 - 1e-9));
            let (b1, b2) = phi_functions(dir * (1.0 + 1e-9));
            assert!(
                (a1 - b1).norm() < 1e-8 && (a2 - b2).norm() < 1e-8,
                "{angle}: {a1} {b1} {a2} {b2}"
            );
        }
        let z = Complex64::new(-3.0, 40.0);
        let (f1, f2) = phi_functions(z);
        assert!((f1 - (z.exp() - 1.0) / z).norm() < 1e-15);
        assert!((f2 - (z.exp() - 1.0 - z) / (z * z)).norm() < 1e-15);
        // φ₁(0) = 1, φ₂(0) = 1/2; a small argument against the leading terms.
        assert_eq!(
            phi_functions(Complex64::new(0.0, 0.0)),
            (Complex64::new(1.0, 0.0), Complex64::new(0.5, 0.0))
        );
        let z = Complex64::new(1e-6, -2e-6);
        let (f1, f2) = phi_functions(z);
        assert!((f1 - (1.0 + z / 2.0 + z * z / 6.0)).norm() < 1e-18);
        assert!((f2 - (0.5 + z / 6.0 + z * z / 24.0)).norm() < 1e-18);
        // The series' exponential is libm's, and its φ-functions the closed forms where these
        // keep their digits, over the whole disc.
        for r in [1e-8, 1e-4, 1e-2, 0.1, 0.5, 0.99] {
            for angle in [0.0f64, 0.9, 1.6, 2.4, 3.1, -2.0] {
                let z = Complex64::from_polar(r, angle);
                let (e, f1, f2) = exp_and_phi_functions(z);
                assert!((e - z.exp()).norm() <= 4e-16 * z.exp().norm(), "{z}: {e} {}", z.exp());
                if r >= 0.1 {
                    let want1 = (z.exp() - 1.0) / z;
                    assert!((f1 - want1).norm() < 1e-14, "{z}");
                    assert!((f2 - (want1 - 1.0) / z).norm() < 1e-13, "{z}");
                }
            }
        }
    }

    /// A damped two-mass chain (one complex pair and one overdamped pair) with two inputs.
    fn system() -> (DMatrix<f64>, DMatrix<f64>) {
        let a = DMatrix::from_row_slice(
            4,
            4,
            &[
                0.0, 0.0, 1.0, 0.0, //
                0.0, 0.0, 0.0, 1.0, //
                -64.0, 64.0, -2.0, 2.0, //
                640.0, -1240.0, 20.0, -420.0,
            ],
        );
        let b = DMatrix::from_row_slice(4, 2, &[0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 600.0, 4.0]);
        (a, b)
    }

    #[test]
    fn the_modal_matrices_are_the_block_exponential_at_every_step_length() {
        let (a, b) = system();
        let modal = ModalHold::new(&a, &b, &[1e-3]).expect("a diagonalisable system");
        for len in [1e-9, 3.7e-6, 1e-4, 1e-3, 2e-2, 0.3] {
            let err = modal.matrices(len).relative_error(&block_exponential(&a, &b, len));
            assert!(err < 1e-12, "{len} s: {err:e}");
        }
    }

    #[test]
    fn a_defective_matrix_falls_back_to_the_block_exponential() {
        // A Jordan block (double eigenvalue, one eigenvector): no basis reproduces Φ.
        let a = DMatrix::from_row_slice(2, 2, &[-1.0, 1.0, 0.0, -1.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        assert!(ModalHold::new(&a, &b, &[1e-3, 1e-6]).is_none());
    }
}
