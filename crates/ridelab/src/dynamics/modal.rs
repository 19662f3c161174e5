//! Modal analysis: undamped natural frequencies from the generalised eigenproblem `K φ = ω² M φ`,
//! damped frequencies and damping ratios from the eigenvalues of the state matrix, and mode shapes
//! with the dominant degree of freedom named.
//!
//! Damped eigenvalues `λ = −ζω ± jω√(1−ζ²)` give `ω = |λ|`, `ζ = −Re λ/|λ|`, `f_d = |Im λ|/2π`.
//! An overdamped mode has two real eigenvalues `λ₁, λ₂ < 0`; then `ω = √(λ₁λ₂)` and
//! `ζ = −(λ₁+λ₂)/(2ω) ≥ 1`, and there is no damped frequency. Each damped eigenvalue is matched to
//! the undamped mode whose shape it resembles most (the modal assurance criterion, weighted by `M`).

use super::statespace::StateSpace;
use crate::error::Error;
use crate::vehicle::Assembly;
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use std::f64::consts::PI;

/// Eigenvalues and right eigenvectors (columns) of a real square matrix, by faer.
pub(crate) fn eigen(a: &DMatrix<f64>) -> Option<(Vec<Complex64>, DMatrix<Complex64>)> {
    let n = a.nrows();
    let fa = faer::Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)]);
    let evd = fa.eigen().ok()?;
    let s = evd.S();
    let u = evd.U();
    let lambda: Vec<Complex64> = (0..n)
        .map(|i| {
            let c = s[i];
            Complex64::new(c.re, c.im)
        })
        .collect();
    let v = DMatrix::from_fn(n, n, |i, j| {
        let c = u[(i, j)];
        Complex64::new(c.re, c.im)
    });
    if lambda.iter().any(|l| !l.re.is_finite() || !l.im.is_finite()) {
        return None;
    }
    Some((lambda, v))
}

/// The modes a real system's response is the real part of: one of each complex-conjugate pair
/// (`Im λ > 0`, folded ×2) and every real mode (×1), as `(index, fold)`, with
/// `Σ_all x = Σ_kept fold · Re x` for any term `x` that is conjugate between the two of a pair.
pub(crate) fn kept_modes(lambda: &[Complex64]) -> Vec<(usize, f64)> {
    let scale = lambda
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    lambda
        .iter()
        .enumerate()
        .filter_map(|(j, l)| {
            if l.im > 1e-12 * scale {
                Some((j, 2.0))
            } else {
                (l.im.abs() <= 1e-12 * scale).then_some((j, 1.0))
            }
        })
        .collect()
}

/// One vibration mode.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct Mode {
    /// Undamped natural frequency, Hz.
    pub undamped_hz: f64,
    /// Damped natural frequency, Hz; `None` for an overdamped mode.
    pub damped_hz: Option<f64>,
    /// Damping ratio ζ (≥ 1 when overdamped); `None` when it cannot be determined.
    pub damping_ratio: Option<f64>,
    /// True when the mode does not oscillate.
    pub overdamped: bool,
    /// The DOF with the largest share of the mode's kinetic energy, e.g. `body.pitch`.
    pub dominant_dof: String,
    /// That share, 0–1.
    pub dominant_share: f64,
    /// Undamped mode shape, scaled to a largest component of +1 (m or rad per DOF).
    pub shape: Vec<f64>,
    /// Modal assurance criterion (0–1, mass-weighted) between the undamped shape and the damped
    /// eigenvector(s) matched to it; well below 1 when damping couples the modes strongly.
    pub match_mac: f64,
}

/// The modes of a model, sorted by undamped frequency, and the state matrix eigenvalues.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct ModalAnalysis {
    /// Modes.
    pub modes: Vec<Mode>,
    /// Eigenvalues of `A`, rad/s, sorted by magnitude.
    pub eigenvalues: Vec<Complex64>,
}

/// Computes the modes of an assembled model.
///
/// ```
/// use ridelab::dynamics::{StateSpace, modal_analysis};
/// use ridelab::vehicle::{SetChoice, load};
///
/// // The IRI Golden Car: ASTM E1926 publishes its eigenvalues −2.5901 ± 7.3234i (body bounce)
/// // and −20.4099 ± 64.4226i rad/s (wheel hop).
/// let car = load("golden-car")?.resolve(&SetChoice::Base)?;
/// let asm = car.assemble()?;
/// let modes = modal_analysis(&asm, &StateSpace::from_assembly(&asm)?)?;
/// let body = &modes.modes[0];
/// assert_eq!(body.dominant_dof, "body.bounce");
/// let tau = std::f64::consts::TAU;
/// assert!((body.damped_hz.unwrap() - 7.3234 / tau).abs() < 1e-5);
/// // ζ = −Re λ / |λ|.
/// let zeta = 2.5901 / (2.5901_f64.powi(2) + 7.3234_f64.powi(2)).sqrt();
/// assert!((body.damping_ratio.unwrap() - zeta).abs() < 1e-4);
/// assert_eq!(modes.modes[1].dominant_dof, "wheel.bounce");
/// assert!((modes.modes[1].damped_hz.unwrap() - 64.4226 / tau).abs() < 1e-5);
/// # Ok::<(), ridelab::Error>(())
/// ```
pub fn modal_analysis(asm: &Assembly, ss: &StateSpace) -> Result<ModalAnalysis, Error> {
    let n = asm.mass.len();
    // K φ = ω² M φ with diagonal M: symmetric reduction M^{-1/2} K M^{-1/2}.
    let s = asm.mass.map(|m| 1.0 / m.sqrt());
    let kt = DMatrix::from_fn(n, n, |i, j| asm.stiffness[(i, j)] * s[i] * s[j]);
    let eig = kt.symmetric_eigen();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let shapes: Vec<DVector<f64>> = order
        .iter()
        .map(|&i| DVector::from_fn(n, |r, _| eig.eigenvectors[(r, i)] * s[r]))
        .collect();
    let omega2: Vec<f64> = order.iter().map(|&i| eig.eigenvalues[i].max(0.0)).collect();

    let (lambda, v) =
        eigen(&ss.a).ok_or_else(|| Error::Numerical("eigen-decomposition of the state matrix failed".into()))?;
    let scale = lambda
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    // Candidate damped items: a complex pair (Im > 0) or a real eigenvalue.
    struct Item {
        lambda: Complex64,
        pair: bool,
    }
    let mut items = Vec::new();
    let mut mac = Vec::new();
    for (j, l) in lambda.iter().enumerate() {
        let pair = l.im > 1e-12 * scale;
        if !pair && l.im.abs() > 1e-12 * scale {
            continue; // the conjugate of a kept pair
        }
        let psi: Vec<Complex64> = (0..n).map(|r| v[(r, j)]).collect();
        let psi_m: f64 = (0..n).map(|r| asm.mass[r] * psi[r].norm_sqr()).sum();
        let row: Vec<f64> = shapes
            .iter()
            .map(|phi| {
                let cross: Complex64 = (0..n).map(|r| psi[r] * (asm.mass[r] * phi[r])).sum();
                let phi_m: f64 = (0..n).map(|r| asm.mass[r] * phi[r] * phi[r]).sum();
                cross.norm_sqr() / (psi_m * phi_m).max(f64::MIN_POSITIVE)
            })
            .collect();
        mac.push(row);
        items.push(Item { lambda: *l, pair });
    }
    // Greedy assignment by decreasing MAC: a mode takes one pair or up to two real eigenvalues.
    let mut candidates: Vec<(usize, usize, f64)> = Vec::new();
    for (it, row) in mac.iter().enumerate() {
        for (md, m) in row.iter().enumerate() {
            candidates.push((it, md, *m));
        }
    }
    // Oscillating pairs first (they are the modes proper), then real eigenvalues; within each
    // group by decreasing MAC.
    candidates.sort_by(|a, b| items[b.0].pair.cmp(&items[a.0].pair).then(b.2.total_cmp(&a.2)));
    let mut capacity = vec![2usize; n];
    let mut assigned: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut match_mac = vec![f64::NAN; n];
    let mut done = vec![false; items.len()];
    for (it, md, mac_value) in candidates {
        let need = if items[it].pair { 2 } else { 1 };
        if done[it] || capacity[md] < need || (items[it].pair && !assigned[md].is_empty()) {
            continue;
        }
        capacity[md] -= need;
        assigned[md].push(it);
        match_mac[md] = if match_mac[md].is_nan() {
            mac_value
        } else {
            match_mac[md].min(mac_value)
        };
        done[it] = true;
    }

    let mut modes = Vec::with_capacity(n);
    for (md, phi) in shapes.iter().enumerate() {
        let energy: Vec<f64> = (0..n).map(|r| asm.mass[r] * phi[r] * phi[r]).collect();
        let total: f64 = energy.iter().sum();
        let dom = energy
            .iter()
            .enumerate()
            .fold(0, |b, (i, e)| if *e > energy[b] { i } else { b });
        let peak = phi.iter().fold(0.0_f64, |a, x| if x.abs() > a.abs() { *x } else { a });
        let shape: Vec<f64> = phi.iter().map(|x| x / if peak == 0.0 { 1.0 } else { peak }).collect();
        let its = &assigned[md];
        let (damped_hz, damping_ratio, overdamped) = match its.as_slice() {
            [i] if items[*i].pair => {
                let l = items[*i].lambda;
                (Some(l.im / (2.0 * PI)), Some(-l.re / l.norm()), false)
            }
            [a, b] => {
                let (l1, l2) = (items[*a].lambda.re, items[*b].lambda.re);
                let w = (l1 * l2).abs().sqrt();
                (None, Some(-(l1 + l2) / (2.0 * w)), true)
            }
            _ => (None, None, true),
        };
        modes.push(Mode {
            undamped_hz: omega2[md].sqrt() / (2.0 * PI),
            damped_hz,
            damping_ratio,
            overdamped,
            dominant_dof: asm.dof_names[dom].clone(),
            dominant_share: energy[dom] / total.max(f64::MIN_POSITIVE),
            shape,
            match_mac: match_mac[md],
        });
    }
    let mut eigenvalues = lambda;
    eigenvalues.sort_by(|a, b| a.norm().total_cmp(&b.norm()).then(a.im.total_cmp(&b.im)));
    Ok(ModalAnalysis { modes, eigenvalues })
}
