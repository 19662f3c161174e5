//! The vehicle model file format (TOML), as written by users and by `models/*.toml`.
//!
//! These are the raw, unvalidated items of a file; [`super::validate`] resolves parameters and
//! checks every rule, producing a [`super::Vehicle`]. The format is documented with a worked
//! example in `docs/model-format.md`.

use serde::Deserialize;
use std::collections::BTreeMap;

// The core types a model file names, defined by the modules that own them.
pub use super::model::{DofKind, Quantity};
pub use crate::comfort::WeightingName;
pub use crate::road::WheelPath;

/// A numeric field: a literal number or the name of an entry of `[parameters]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum Value {
    /// A literal value in the field's unit.
    Number(f64),
    /// The name of a parameter, resolved against `[parameters]` and the active parameter set.
    Parameter(String),
}

/// The whole model file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    /// Name, description and source of the model.
    pub model: ModelInfo,
    /// Named scalar parameters that numeric fields may refer to by name.
    #[serde(default)]
    pub parameters: BTreeMap<String, f64>,
    /// Rigid bodies (sprung body, unsprung masses, seat and occupant masses).
    #[serde(default)]
    pub bodies: Vec<BodySpec>,
    /// Named points on bodies.
    #[serde(default)]
    pub points: Vec<PointSpec>,
    /// Springs and dampers between two points, or between a point and the road.
    #[serde(default)]
    pub elements: Vec<ElementSpec>,
    /// Wheels: where a tyre element meets the road.
    #[serde(default)]
    pub wheels: Vec<WheelSpec>,
    /// Responses the model reports.
    #[serde(default)]
    pub outputs: Vec<OutputSpec>,
    /// Named parameter sets that override `[parameters]`, optionally tied to a speed range.
    #[serde(default)]
    pub sets: Vec<SetSpec>,
}

/// `[model]`: what the model is and where it comes from.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelInfo {
    /// Short name used on the command line, e.g. `golden-car`.
    pub name: String,
    /// One line saying what the model represents.
    #[serde(default)]
    pub description: String,
    /// The publication or standard the model follows.
    #[serde(default)]
    pub source: String,
    /// Gravitational acceleration in m/s² (default 9.80665, the standard value).
    pub gravity_m_s2: Option<f64>,
}

/// `[[bodies]]`: a rigid body.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Unique name; also names the point at the body's centre of gravity.
    pub name: String,
    /// Mass in kg.
    pub mass_kg: Value,
    /// Degrees of freedom the body has (any of `bounce`, `pitch`, `roll`).
    pub dofs: Vec<DofKind>,
    /// Moment of inertia about the lateral axis through the CG, kg·m² (needed with `pitch`).
    pub pitch_inertia_kg_m2: Option<Value>,
    /// Moment of inertia about the longitudinal axis through the CG, kg·m² (needed with `roll`).
    pub roll_inertia_kg_m2: Option<Value>,
    /// Longitudinal position of the CG in the vehicle frame, m (default 0).
    pub x_m: Option<Value>,
    /// Lateral position of the CG in the vehicle frame, m, positive left (default 0).
    pub y_m: Option<Value>,
}

/// `[[points]]`: a named point fixed on a body, in vehicle-frame coordinates.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointSpec {
    /// Unique name (shared namespace with bodies).
    pub name: String,
    /// The body the point belongs to.
    pub body: String,
    /// Longitudinal position in the vehicle frame, m.
    pub x_m: Value,
    /// Lateral position in the vehicle frame, m, positive left (default 0).
    pub y_m: Option<Value>,
}

/// `[[elements]]`: a linear spring, damper, or both in parallel (a Kelvin–Voigt element).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ElementSpec {
    /// Unique name.
    pub name: String,
    /// The upper end: a point or a body (its CG).
    pub upper: String,
    /// The lower end: a point, a body, or `road` (the element is then a wheel's tyre).
    pub lower: String,
    /// Stiffness in N/m (default 0).
    pub stiffness_n_m: Option<Value>,
    /// Viscous damping in N·s/m (default 0): one number (linear), or
    /// `{ compression = …, rebound = … }` (bilinear).
    pub damping_n_s_m: Option<Damping>,
    /// Progressive spring: `[[deflection_m, force_n], …]`, the deflection measured from static
    /// equilibrium (positive in compression), the force the total force (static load included);
    /// replaces `stiffness_n_m`. Each entry a number or a parameter name.
    pub stiffness_table: Option<Vec<[Value; 2]>>,
    /// Tabulated damper: `[[velocity_m_s, force_n], …]`, the deflection rate (positive in
    /// compression) and the damper's force, both strictly increasing and through zero (blow-off
    /// knees as breakpoints); replaces `damping_n_s_m`. Each entry a number or a parameter name.
    pub damping_table: Option<Vec<[Value; 2]>>,
    /// Bump and rebound stops, clearances from static equilibrium.
    pub stops: Option<StopsSpec>,
    /// A tyre (lower = "road") that can leave the road: it pushes and never pulls.
    pub lift_off: Option<bool>,
}

/// `damping_n_s_m` of an element: linear (a number or a parameter) or bilinear.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(
    untagged,
    expecting = "damping_n_s_m: a number or parameter name (N·s/m), or { compression = …, rebound = … }"
)]
pub enum Damping {
    /// Linear viscous damping, N·s/m.
    Linear(Value),
    /// Different damping in compression and rebound, N·s/m.
    Bilinear(BilinearDamping),
}

/// `damping_n_s_m = { compression = …, rebound = … }`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BilinearDamping {
    /// Damping while the element is compressed (deflection rate ≥ 0), N·s/m.
    pub compression: Value,
    /// Damping while it extends (deflection rate < 0), N·s/m.
    pub rebound: Value,
}

/// `stops = { compression_m = …, rebound_m = …, stiffness_n_m = …, damping_n_s_m = … }`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StopsSpec {
    /// Clearance to the bump stop in compression from static equilibrium, m (> 0).
    pub compression_m: Option<Value>,
    /// Clearance to the rebound stop in extension from static equilibrium, m (> 0).
    pub rebound_m: Option<Value>,
    /// Stiffness of the stops once engaged, N/m (> 0).
    pub stiffness_n_m: Value,
    /// Damping of the stops once engaged, N·s/m (≥ 0, default 0).
    pub damping_n_s_m: Option<Value>,
}

/// `[[wheels]]`: where a tyre element meets the road.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelSpec {
    /// Unique name.
    pub name: String,
    /// The element (with `lower = "road"`) that is this wheel's tyre.
    pub tyre: String,
    /// Wheel path: `left`, `right` or `centre`.
    pub path: WheelPath,
    /// Longitudinal position of the contact point, m (default: `x` of the tyre's upper end).
    pub x_m: Option<Value>,
    /// Nominal static load in N quoted by the source (the assembler computes the actual one).
    pub static_load_n: Option<Value>,
    /// Unloaded tyre radius in m (for enveloping contact models).
    pub unloaded_radius_m: Option<Value>,
}

/// `[[outputs]]`: a response the model reports. Exactly one of `point`, `dof`, `element`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Unique name.
    pub name: String,
    /// What is measured.
    pub quantity: Quantity,
    /// A point or body (vertical motion at that point).
    pub point: Option<String>,
    /// A degree of freedom `<body>.<bounce|pitch|roll>`.
    pub dof: Option<String>,
    /// An element (force or deflection).
    pub element: Option<String>,
    /// ISO 2631 weighting for a seat output.
    pub weighting: Option<WeightingName>,
}

/// `[[sets]]`: a named parameter set.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SetSpec {
    /// Unique name, used with `--set`.
    pub name: String,
    /// What the set is for.
    #[serde(default)]
    pub description: String,
    /// Speed range `[min, max)` in km/h the set applies to (for `--set auto`).
    pub speed_kmh: Option<[f64; 2]>,
    /// Parameter overrides.
    #[serde(default)]
    pub values: BTreeMap<String, f64>,
}
