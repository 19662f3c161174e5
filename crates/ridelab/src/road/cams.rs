//! The tandem elliptical cam enveloping model of Schmeitz (2004, *A semi-empirical
//! three-dimensional model of the pneumatic tyre rolling over arbitrarily uneven road surfaces*,
//! PhD thesis, TU Delft), as used by MF-Swift.
//!
//! A cam is the lower half of the super-ellipse `(x/a_e)^c_e + (z/b_e)^c_e = 1`; it slides over the
//! *unfiltered* profile and rests on its highest point:
//! `h(x_c) = max over |x − x_c| ≤ a_e of [w(x) − b_e·(1 − (1 − (|x − x_c|/a_e)^c_e)^(1/c_e))]`.
//! Two identical cams a distance l_s apart give the effective road height `(h_f + h_r)/2` and the
//! effective slope `(h_f − h_r)/l_s`.
//!
//! Parameters follow the MF-Swift tyre property file (`[CONTACT_PATCH]`): `ELLIPS_LENGTH`
//! (semimajor axis of the ellipse, per unit unloaded radius: a_e = ELLIPS_LENGTH·R0),
//! `ELLIPS_HEIGHT` (semiminor axis: b_e = ELLIPS_HEIGHT·R0), `ELLIPS_ORDER` (c_e) and
//! `ELLIPS_SHIFT` (p_ls, the scaling of the distance between the cams), with MF-Swift's defaults
//! 1.0, 1.0, 1.8 and 0.8.
//!
//! **The tandem base is a fraction of the whole contact length 2a**: `l_s = p_ls·2a`. Schmeitz
//! takes it from Zegelaar's two-point follower (P. W. A. Zegelaar, *The dynamic response of tyres
//! to brake torque variations and road unevennesses*, PhD thesis, TU Delft, 1998, eq. 4.15), and
//! the implementations that cite both read it so: MBDyn's `module-wheel4` (L. Gagnon, Politecnico
//! di Milano) documents its parameter as "patch contact-length to elleptical \[sic\] cam tandem base
//! parameter (Zegelaar eq. 4.15) dPls = l_s/(2a)" and reads the road at x ± p_ls·a, "multiplied by
//! dPls as stated in Schmeitz". Until 2026-12 ridelab used `l_s = p_ls·a`, half of it (a 50 mm base
//! on a passenger-car tyre instead of about 100 mm), which left the cams removing a fifth of what
//! a 300 mm moving average removes. The printed equations of the thesis and of Pacejka, *Tire and
//! Vehicle Dynamics* (3rd ed., 2012, §10.2) were not available to the project; no published
//! effective-height curve over a step or cleat with numbers was found either, so the step test
//! (`tests/integration/contact.rs`) is against the model's closed form, not a measurement.
//!
//! The half-length follows MF-Tyre 6.1 (Besselink, Schmeitz & Pacejka 2010, *An improved Magic
//! Formula/Swift tyre model that can handle inflation pressure changes*, VSD 48 suppl., eq. for
//! the contact length): `a = R0·(Q_RA2·ρ/R0 + Q_RA1·√(ρ/R0))` with the static deflection
//! ρ = F_z/C_z. The cams' scaling with R0 is the project's reading of the MF-Swift parameter
//! descriptions, not checked against the printed equations — every parameter can be set
//! explicitly.

use crate::error::Error;
use crate::signal::larger;

/// Dimensionless cam parameters of an MF-Swift tyre property file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CamScaling {
    /// `ELLIPS_SHIFT` (p_ls): tandem base l_s per contact length 2a.
    pub shift: f64,
    /// `ELLIPS_LENGTH`: semimajor axis a_e per unloaded radius R0.
    pub length: f64,
    /// `ELLIPS_HEIGHT`: semiminor axis b_e per unloaded radius R0.
    pub height: f64,
    /// `ELLIPS_ORDER`: super-ellipse exponent c_e.
    pub order: f64,
    /// `Q_RA1`: root term of the contact-length equation.
    pub q_ra1: f64,
    /// `Q_RA2`: linear term of the contact-length equation.
    pub q_ra2: f64,
    /// Unloaded radius R0 in m; `None` takes the wheel's `unloaded_radius_m` from the model.
    pub unloaded_radius_m: Option<f64>,
}

impl Default for CamScaling {
    /// MF-Swift's defaults for the cam shape; Q_RA1 = 0.5 and Q_RA2 = 1.0 for the contact length
    /// (a generic passenger-car patch: 2a ≈ 0.12 m at 20 mm deflection of a 0.31 m tyre).
    fn default() -> Self {
        CamScaling {
            shift: 0.8,
            length: 1.0,
            height: 1.0,
            order: 1.8,
            q_ra1: 0.5,
            q_ra2: 1.0,
            unloaded_radius_m: None,
        }
    }
}

/// The dimensional tandem cam of one tyre.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct TandemCam {
    /// Half-length of each cam, a_e (m).
    pub semi_length_m: f64,
    /// Half-height of each cam, b_e (m).
    pub semi_height_m: f64,
    /// Exponent c_e.
    pub order: f64,
    /// Distance between the two cams, l_s (m).
    pub tandem_base_m: f64,
}

impl TandemCam {
    /// The cam of a tyre of unloaded radius `r0_m` under `static_load_n` with vertical stiffness
    /// `stiffness_n_m` (module docs for the relations).
    pub fn for_tyre(s: &CamScaling, r0_m: f64, static_load_n: f64, stiffness_n_m: f64) -> Result<Self, Error> {
        let bad = |what: &str, v: f64| Error::InvalidRequest(format!("cam contact: {what} = {v} must be a number > 0"));
        for (what, v) in [
            ("unloaded radius (m)", r0_m),
            ("static tyre load (N)", static_load_n),
            ("tyre stiffness (N/m)", stiffness_n_m),
            ("shift", s.shift),
            ("length", s.length),
            ("height", s.height),
            ("order", s.order),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(bad(what, v));
            }
        }
        let rho = static_load_n / stiffness_n_m / r0_m;
        let half_contact_m = r0_m * (s.q_ra2 * rho + s.q_ra1 * rho.sqrt());
        if !(half_contact_m.is_finite() && half_contact_m > 0.0) {
            return Err(Error::InvalidRequest(format!(
                "cam contact: contact half-length {half_contact_m} m from q_ra1 = {}, q_ra2 = {} is not > 0",
                s.q_ra1, s.q_ra2
            )));
        }
        Ok(TandemCam {
            semi_length_m: s.length * r0_m,
            semi_height_m: s.height * r0_m,
            order: s.order,
            tandem_base_m: s.shift * 2.0 * half_contact_m,
        })
    }

    /// Height of the cam's contour above its lowest point at horizontal distance `u_m` from its
    /// centre (`|u| ≤ a_e`): `b_e·(1 − (1 − (|u|/a_e)^c_e)^(1/c_e))`.
    pub fn contour_m(&self, u_m: f64) -> f64 {
        let r = (u_m.abs() / self.semi_length_m).min(1.0);
        self.semi_height_m * (1.0 - (1.0 - r.powf(self.order)).max(0.0).powf(1.0 / self.order))
    }

    /// Height of one cam centred on each sample of `track` (spacing `dx_m`): the largest
    /// `w(x_j) − contour(x_j − x_i)` over the samples under the cam, never below the sample itself.
    /// Near the ends only the samples present count.
    pub fn single_cam_heights(&self, track: &[f64], dx_m: f64) -> Vec<f64> {
        // The contour at the sample offsets is the same for every centre: tabulate it once.
        let reach = (self.semi_length_m / dx_m).floor() as usize;
        let drop: Vec<f64> = (1..=reach).map(|k| self.contour_m(k as f64 * dx_m)).collect();
        // Offset by offset over the whole track, so each pass is a branch-free loop the compiler
        // vectorises; every sample still takes its maxima in the order offset 1 behind, offset 1
        // ahead, offset 2 behind, … (only samples present), so the heights are those of the
        // sample-by-sample loop.
        let n = track.len();
        let mut best = track.to_vec();
        for (k, d) in (1..n).zip(&drop) {
            for (b, t) in best[k..].iter_mut().zip(&track[..n - k]) {
                *b = larger(*b, t - d);
            }
            for (b, t) in best[..n - k].iter_mut().zip(&track[k..]) {
                *b = larger(*b, t - d);
            }
        }
        best
    }

    /// Effective road height and slope at every sample of `track`: the mean and the difference
    /// quotient of the front cam at x + l_s/2 and the rear cam at x − l_s/2. Cams between samples
    /// take the height interpolated linearly between the cams on the neighbouring samples (a cam
    /// of order c_e < 2 is pointed at its bottom, so evaluating it off the grid against the sampled
    /// road alone would let it hang between two samples); the ends hold the end cams.
    pub fn effective(&self, track: &[f64], dx_m: f64) -> (Vec<f64>, Vec<f64>) {
        let h = self.single_cam_heights(track, dx_m);
        let n = h.len();
        let at = |i: usize, shift_m: f64| {
            let pos = (i as f64 + shift_m / dx_m).clamp(0.0, (n - 1) as f64);
            // `pos ≥ 0`: truncation is the floor, without libm's `floor` on baseline x86-64.
            let j = (pos as usize).min(n.saturating_sub(2));
            let t = pos - j as f64;
            if n == 1 { h[0] } else { h[j] + t * (h[j + 1] - h[j]) }
        };
        let half = self.tandem_base_m / 2.0;
        let mut height = Vec::with_capacity(n);
        let mut slope = Vec::with_capacity(n);
        for i in 0..n {
            let (f, r) = (at(i, half), at(i, -half));
            height.push(0.5 * (f + r));
            slope.push((f - r) / self.tandem_base_m);
        }
        (height, slope)
    }
}
