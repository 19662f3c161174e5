//! The validated, fully resolved vehicle: plain numbers in SI units, references by index.

use crate::comfort::WeightingName;
use crate::error::Origin;
use crate::road::WheelPath;
use serde::{Deserialize, Serialize};

/// A degree of freedom of a rigid body, about its centre of gravity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DofKind {
    /// Vertical translation `z` (m), positive up.
    Bounce,
    /// Rotation `θ` about the lateral axis (rad), positive nose-up.
    Pitch,
    /// Rotation `φ` about the longitudinal axis (rad), positive left side up.
    Roll,
}

impl DofKind {
    /// Lower-case name as used in DOF names (`body.pitch`).
    pub fn as_str(self) -> &'static str {
        match self {
            DofKind::Bounce => "bounce",
            DofKind::Pitch => "pitch",
            DofKind::Roll => "roll",
        }
    }
}

/// What an output measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Quantity {
    /// Displacement from static equilibrium (m or rad).
    Displacement,
    /// Velocity (m/s or rad/s).
    Velocity,
    /// Absolute acceleration, gravity excluded (m/s² or rad/s²).
    Acceleration,
    /// Dynamic element force, compression positive (N), static preload excluded.
    Force,
    /// Dynamic element compression (m), static compression excluded.
    Deflection,
}

impl Quantity {
    /// Lower-case name.
    pub fn as_str(self) -> &'static str {
        match self {
            Quantity::Displacement => "displacement",
            Quantity::Velocity => "velocity",
            Quantity::Acceleration => "acceleration",
            Quantity::Force => "force",
            Quantity::Deflection => "deflection",
        }
    }
}

/// A validated vehicle model with one parameter set applied.
#[derive(Debug, Clone)]
pub struct Vehicle {
    /// Where the description came from (used in error messages).
    pub origin: Origin,
    /// Short name, e.g. `golden-car`.
    pub name: String,
    /// One-line description.
    pub description: String,
    /// Publication or standard the model follows.
    pub source: String,
    /// Gravitational acceleration, m/s².
    pub gravity_m_s2: f64,
    /// The parameter set applied, if any.
    pub set: Option<String>,
    /// Rigid bodies.
    pub bodies: Vec<Body>,
    /// Degrees of freedom in assembly order (bodies in file order; bounce, pitch, roll).
    pub dofs: Vec<Dof>,
    /// Points: first one per body at its CG (named after the body), then the named points.
    pub points: Vec<Point>,
    /// Springs and dampers.
    pub elements: Vec<Element>,
    /// Wheels in file order; wheel `i` is road input `i`.
    pub wheels: Vec<Wheel>,
    /// Outputs in file order.
    pub outputs: Vec<Output>,
}

/// A rigid body.
#[derive(Debug, Clone)]
pub struct Body {
    /// Name.
    pub name: String,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Pitch inertia about the CG, kg·m² (0 when the body has no pitch DOF).
    pub pitch_inertia_kg_m2: f64,
    /// Roll inertia about the CG, kg·m² (0 when the body has no roll DOF).
    pub roll_inertia_kg_m2: f64,
    /// CG position in the vehicle frame, m.
    pub x_m: f64,
    /// CG lateral position in the vehicle frame, m (left positive).
    pub y_m: f64,
}

/// One degree of freedom.
#[derive(Debug, Clone)]
pub struct Dof {
    /// Index of the body.
    pub body: usize,
    /// Which motion.
    pub kind: DofKind,
    /// `<body>.<bounce|pitch|roll>`.
    pub name: String,
}

/// A point fixed on a body.
#[derive(Debug, Clone)]
pub struct Point {
    /// Name.
    pub name: String,
    /// Index of the body.
    pub body: usize,
    /// Vehicle-frame longitudinal position, m.
    pub x_m: f64,
    /// Vehicle-frame lateral position, m.
    pub y_m: f64,
}

/// The lower end of an element.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Lower {
    /// A point (index into [`Vehicle::points`]).
    Point(usize),
    /// The road under wheel `i`.
    Road(usize),
}

/// A linear spring and viscous damper in parallel.
#[derive(Debug, Clone)]
pub struct Element {
    /// Name.
    pub name: String,
    /// Upper end (index into [`Vehicle::points`]).
    pub upper: usize,
    /// Lower end.
    pub lower: Lower,
    /// Stiffness, N/m.
    pub stiffness_n_m: f64,
    /// Damping, N·s/m.
    pub damping_n_s_m: f64,
    /// The element's nonlinear laws, if any; `stiffness_n_m` and `damping_n_s_m` are then its
    /// linearisation about static equilibrium (for the linear model, modes and spectra).
    pub nonlinear: Nonlinear,
}

/// The nonlinear laws of an element (all optional; none: the element is linear).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Nonlinear {
    /// Progressive spring `(deflection_m, force_n)`: deflection from static equilibrium
    /// (compression positive), total force; both strictly increasing, linear beyond the ends.
    /// The element's `stiffness_n_m` is the slope of the segment holding the static point
    /// (deflection 0; at a breakpoint, the segment on the compression side).
    pub stiffness_table: Option<Vec<(f64, f64)>>,
    /// Bilinear damper `(compression, rebound)`, N·s/m; the element's `damping_n_s_m` is their
    /// mean.
    pub bilinear_damping: Option<(f64, f64)>,
    /// Tabulated damper `(velocity_m_s, force_n)`: deflection rate (compression positive) and
    /// force, both strictly increasing, through zero, linear beyond the ends. The element's
    /// `damping_n_s_m` is the slope of the segment holding zero velocity (at a breakpoint, the
    /// segment on the compression side), as for `stiffness_table`.
    pub damping_table: Option<Vec<(f64, f64)>>,
    /// Bump and rebound stops.
    pub stops: Option<Stops>,
    /// The tyre leaves the road instead of pulling (tyre elements only).
    pub lift_off: bool,
}

impl Nonlinear {
    /// True when the element has no nonlinear law.
    pub fn is_linear(&self) -> bool {
        *self == Nonlinear::default()
    }
}

/// Bump and rebound stops of an element, clearances from static equilibrium.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stops {
    /// Clearance in compression, m (> 0), if there is a bump stop.
    pub compression_m: Option<f64>,
    /// Clearance in extension, m (> 0), if there is a rebound stop.
    pub rebound_m: Option<f64>,
    /// Stiffness once engaged, N/m.
    pub stiffness_n_m: f64,
    /// Damping once engaged, N·s/m.
    pub damping_n_s_m: f64,
}

/// A wheel.
#[derive(Debug, Clone)]
pub struct Wheel {
    /// Name.
    pub name: String,
    /// Index of its tyre element.
    pub tyre: usize,
    /// Wheel path.
    pub path: WheelPath,
    /// Longitudinal position of the contact point in the vehicle frame, m.
    pub x_m: f64,
    /// Nominal static load quoted by the source, N.
    pub nominal_static_load_n: Option<f64>,
    /// Unloaded radius, m.
    pub unloaded_radius_m: Option<f64>,
}

/// What an output is attached to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// Vertical motion of a point.
    Point(usize),
    /// A generalised coordinate.
    Dof(usize),
    /// An element's force or compression.
    Element(usize),
}

/// A response of the model.
#[derive(Debug, Clone)]
pub struct Output {
    /// Name.
    pub name: String,
    /// What is measured.
    pub quantity: Quantity,
    /// Where.
    pub target: Target,
    /// ISO 2631 weighting of a seat output.
    pub weighting: Option<WeightingName>,
}

impl Output {
    /// SI unit of the output's values.
    pub fn unit(&self, vehicle: &Vehicle) -> &'static str {
        let angular = matches!(self.target, Target::Dof(i) if vehicle.dofs[i].kind != DofKind::Bounce);
        match (self.quantity, angular) {
            (Quantity::Displacement, false) | (Quantity::Deflection, _) => "m",
            (Quantity::Displacement, true) => "rad",
            (Quantity::Velocity, false) => "m/s",
            (Quantity::Velocity, true) => "rad/s",
            (Quantity::Acceleration, false) => "m/s2",
            (Quantity::Acceleration, true) => "rad/s2",
            (Quantity::Force, _) => "N",
        }
    }
}

impl Vehicle {
    /// How the linear model (`modes`, `ss`, the spectral method, `ride --linear`) holds each
    /// element with a nonlinear law: `(element, what it holds)`, in the order of the elements;
    /// empty for a linear model.
    pub fn linearisation(&self) -> Vec<(String, String)> {
        self.elements
            .iter()
            .filter(|e| !e.nonlinear.is_linear())
            .map(|e| {
                let n = &e.nonlinear;
                let mut held = Vec::new();
                if n.stiffness_table.is_some() {
                    held.push(format!(
                        "spring table at its slope at the static point, {} N/m",
                        e.stiffness_n_m
                    ));
                }
                if let Some((compression, rebound)) = n.bilinear_damping {
                    held.push(format!(
                        "damper at the mean {} N·s/m of compression {compression} and rebound {rebound} N·s/m",
                        e.damping_n_s_m
                    ));
                }
                if n.damping_table.is_some() {
                    held.push(format!(
                        "damper table at its slope at zero velocity, {} N·s/m",
                        e.damping_n_s_m
                    ));
                }
                if n.stops.is_some() {
                    held.push("stops left out (open)".to_string());
                }
                if n.lift_off {
                    held.push("tyre always on the road (no lift-off)".to_string());
                }
                (e.name.clone(), held.join("; "))
            })
            .collect()
    }

    /// True when some element has a nonlinear law.
    pub fn is_nonlinear(&self) -> bool {
        self.elements.iter().any(|e| !e.nonlinear.is_linear())
    }

    /// Longitudinal distance from the front-most wheel to the rear-most wheel, m.
    pub fn wheelbase_m(&self) -> f64 {
        let max = self.wheels.iter().map(|w| w.x_m).fold(f64::NEG_INFINITY, f64::max);
        let min = self.wheels.iter().map(|w| w.x_m).fold(f64::INFINITY, f64::min);
        max - min
    }

    /// Total mass, kg.
    pub fn total_mass_kg(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass_kg).sum()
    }
}
