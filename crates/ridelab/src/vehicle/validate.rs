//! Parsing and validation of model files: every rule of `docs/model-format.md` is checked here,
//! and every failure names the origin, the item and the reason.

use super::format::{
    BodySpec, Damping, DofKind, ElementSpec, ModelFile, OutputSpec, Quantity, SetSpec, StopsSpec, Value,
};
use super::model::{Body, Dof, Element, Lower, Nonlinear, Output, Point, Stops, Target, Vehicle, Wheel};
use crate::error::{ModelError, Origin};
use std::collections::{BTreeMap, HashMap};

/// Standard gravity (ISO 80000-3), m/s².
pub const STANDARD_GRAVITY_M_S2: f64 = 9.80665;

/// A parsed, not yet resolved, model description.
#[derive(Debug, Clone)]
pub struct ModelDoc {
    /// Where it came from.
    pub origin: Origin,
    /// The raw items.
    pub file: ModelFile,
}

/// Which parameter set to apply.
#[derive(Debug, Clone, PartialEq)]
pub enum SetChoice {
    /// The values of `[parameters]`, no set.
    Base,
    /// The named set.
    Named(String),
    /// The set whose speed range holds this speed (km/h); the base values when the model has no
    /// sets with speed ranges.
    Auto {
        /// Driving speed, km/h.
        speed_kmh: f64,
    },
}

impl ModelDoc {
    /// Parses a model description. TOML errors carry line and column.
    pub fn parse(text: &str, origin: Origin) -> Result<Self, ModelError> {
        let file: ModelFile = toml::from_str(text).map_err(|e| ModelError::Parse {
            origin: origin.clone(),
            message: e.to_string().trim_end().to_string(),
        })?;
        let doc = ModelDoc { origin, file };
        doc.check_sets()?;
        Ok(doc)
    }

    fn invalid(&self, item: impl Into<String>, reason: impl Into<String>) -> ModelError {
        ModelError::Invalid {
            origin: self.origin.clone(),
            item: item.into(),
            reason: reason.into(),
        }
    }

    fn check_sets(&self) -> Result<(), ModelError> {
        for (name, value) in &self.file.parameters {
            if !value.is_finite() {
                return Err(self.invalid(format!("parameter '{name}'"), format!("value {value} is not finite")));
            }
        }
        let mut seen = HashMap::new();
        for set in &self.file.sets {
            if seen.insert(set.name.as_str(), ()).is_some() {
                return Err(self.invalid(format!("set '{}'", set.name), "duplicated name"));
            }
            for (key, value) in &set.values {
                if !self.file.parameters.contains_key(key) {
                    return Err(self.invalid(
                        format!("set '{}'", set.name),
                        format!("overrides '{key}', which is not in [parameters]"),
                    ));
                }
                if !value.is_finite() {
                    return Err(self.invalid(
                        format!("set '{}'", set.name),
                        format!("'{key}' = {value} is not finite"),
                    ));
                }
            }
            if let Some([lo, hi]) = set.speed_kmh
                && !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && hi > lo)
            {
                return Err(self.invalid(
                    format!("set '{}'", set.name),
                    format!("speed_kmh = [{lo}, {hi}] must be an increasing pair of speeds ≥ 0"),
                ));
            }
        }
        Ok(())
    }

    /// The model's name.
    pub fn name(&self) -> &str {
        &self.file.model.name
    }

    /// The parameter sets the model carries.
    pub fn sets(&self) -> &[SetSpec] {
        &self.file.sets
    }

    /// Picks the set for a choice; `None` means the base parameters.
    pub fn select_set(&self, choice: &SetChoice) -> Result<Option<&SetSpec>, ModelError> {
        match choice {
            SetChoice::Base => Ok(None),
            SetChoice::Named(name) => self
                .file
                .sets
                .iter()
                .find(|s| &s.name == name)
                .map(Some)
                .ok_or_else(|| {
                    let known: Vec<&str> = self.file.sets.iter().map(|s| s.name.as_str()).collect();
                    self.invalid(
                        format!("set '{name}'"),
                        if known.is_empty() {
                            "no such parameter set: the model has none".to_string()
                        } else {
                            format!("no such parameter set; the model has: {}", known.join(", "))
                        },
                    )
                }),
            SetChoice::Auto { speed_kmh } => {
                let ranged: Vec<&SetSpec> = self.file.sets.iter().filter(|s| s.speed_kmh.is_some()).collect();
                if ranged.is_empty() {
                    return Ok(None);
                }
                ranged
                    .iter()
                    .find(|s| {
                        let [lo, hi] = s.speed_kmh.unwrap_or([0.0, 0.0]);
                        *speed_kmh >= lo && *speed_kmh < hi
                    })
                    .map(|s| Some(*s))
                    .ok_or_else(|| {
                        let ranges: Vec<String> = ranged
                            .iter()
                            .map(|s| {
                                let [lo, hi] = s.speed_kmh.unwrap_or([0.0, 0.0]);
                                format!("{} [{lo}, {hi}) km/h", s.name)
                            })
                            .collect();
                        self.invalid(
                            format!("speed {speed_kmh} km/h"),
                            format!("no parameter set covers this speed; sets: {}", ranges.join(", ")),
                        )
                    })
            }
        }
    }

    /// Applies a parameter set, resolves every value and checks every rule.
    pub fn resolve(&self, choice: &SetChoice) -> Result<Vehicle, ModelError> {
        self.resolve_with(choice, &[])
    }

    /// The value of `[parameters]` entry `name` after applying the set of `choice` (for `a+b`,
    /// the value of `a`, after checking that `b` exists).
    pub fn parameter(&self, choice: &SetChoice, name: &str) -> Result<f64, ModelError> {
        let mut names = name.split('+').map(str::trim);
        let name = names.next().unwrap_or_default();
        if let Some(missing) = names.find(|n| !self.file.parameters.contains_key(*n)) {
            return Err(self.unknown_parameter(missing));
        }
        let set = self.select_set(choice)?;
        set.and_then(|s| s.values.get(name))
            .or_else(|| self.file.parameters.get(name))
            .copied()
            .ok_or_else(|| self.unknown_parameter(name))
    }

    fn unknown_parameter(&self, name: &str) -> ModelError {
        let known: Vec<&str> = self.file.parameters.keys().map(String::as_str).collect();
        self.invalid(
            format!("parameter '{name}'"),
            format!("not in [parameters]; the model has: {}", known.join(", ")),
        )
    }

    /// [`ModelDoc::resolve`] with `overrides` (names of `[parameters]` entries and values) applied
    /// after the set — what sweeps, optimisation and calibration vary. A name `a+b` sets both.
    pub fn resolve_with(&self, choice: &SetChoice, overrides: &[(String, f64)]) -> Result<Vehicle, ModelError> {
        let set = self.select_set(choice)?;
        let mut params: BTreeMap<&str, f64> = self.file.parameters.iter().map(|(k, v)| (k.as_str(), *v)).collect();
        if let Some(set) = set {
            for (k, v) in &set.values {
                params.insert(k.as_str(), *v);
            }
        }
        // `a+b` sets several entries to the same value (e.g. front and rear springs together).
        for (keys, v) in overrides {
            for k in keys.split('+').map(str::trim) {
                let Some(slot) = params.get_mut(k) else {
                    return Err(self.unknown_parameter(k));
                };
                if !v.is_finite() {
                    return Err(self.invalid(format!("parameter '{k}'"), format!("value {v} is not finite")));
                }
                *slot = *v;
            }
        }
        Resolver { doc: self, params }.vehicle(set.map(|s| s.name.clone()))
    }
}

struct Resolver<'a> {
    doc: &'a ModelDoc,
    params: BTreeMap<&'a str, f64>,
}

/// Which sign a value must have.
#[derive(Clone, Copy)]
enum Sign {
    Any,
    Positive,
    NonNegative,
}

impl<'a> Resolver<'a> {
    fn err(&self, item: &str, reason: impl Into<String>) -> ModelError {
        self.doc.invalid(item, reason)
    }

    fn value(&self, item: &str, field: &str, v: &Value, sign: Sign) -> Result<f64, ModelError> {
        let x = self.number(item, field, v)?;
        if !x.is_finite() {
            return Err(self.err(item, format!("{field} = {x} is not finite")));
        }
        match sign {
            Sign::Positive if x <= 0.0 => Err(self.err(item, format!("{field} = {x} must be > 0"))),
            Sign::NonNegative if x < 0.0 => Err(self.err(item, format!("{field} = {x} must not be negative"))),
            _ => Ok(x),
        }
    }

    /// The number a value stands for (a literal, or the parameter it names), unchecked.
    fn number(&self, item: &str, field: &str, v: &Value) -> Result<f64, ModelError> {
        Ok(match v {
            Value::Number(x) => *x,
            Value::Parameter(p) => {
                // "-name" is the negated parameter (positions behind the CG).
                let (sign, name) = match p.strip_prefix('-') {
                    Some(rest) => (-1.0, rest),
                    None => (1.0, p.as_str()),
                };
                sign * *self.params.get(name).ok_or_else(|| {
                    self.err(
                        item,
                        format!("{field} refers to parameter '{name}', which is not in [parameters]"),
                    )
                })?
            }
        })
    }

    /// A table's points with their parameters resolved (the table's own checks follow).
    fn table_numbers(&self, item: &str, field: &str, table: &[[Value; 2]]) -> Result<Vec<[f64; 2]>, ModelError> {
        table
            .iter()
            .map(|[x, f]| Ok([self.number(item, field, x)?, self.number(item, field, f)?]))
            .collect()
    }

    fn opt(&self, item: &str, field: &str, v: &Option<Value>, sign: Sign, default: f64) -> Result<f64, ModelError> {
        v.as_ref().map_or(Ok(default), |v| self.value(item, field, v, sign))
    }

    /// The vehicle the model file describes, with the parameters of `set` applied: the `[model]`
    /// table, then bodies, points, wheels' tyres, elements, wheels and outputs, in this order, so
    /// the first rule broken is the one reported.
    fn vehicle(&self, set: Option<String>) -> Result<Vehicle, ModelError> {
        let f = &self.doc.file;
        let gravity_m_s2 = self.check_model()?;
        let ResolvedBodies {
            bodies,
            dofs,
            mut points,
            body_index,
        } = self.resolve_bodies()?;
        let point_index = self.resolve_points(&body_index, &mut points)?;
        let wheel_of_tyre = self.claim_tyres()?;
        let (elements, element_index) = self.resolve_elements(&point_index, &wheel_of_tyre, &points)?;
        let wheels = self.resolve_wheels(&element_index, &elements, &points)?;
        let outputs = self.resolve_outputs(&point_index, &dofs, &element_index)?;
        Ok(Vehicle {
            origin: self.doc.origin.clone(),
            name: f.model.name.clone(),
            description: f.model.description.clone(),
            source: f.model.source.clone(),
            gravity_m_s2,
            set,
            bodies,
            dofs,
            points,
            elements,
            wheels,
            outputs,
        })
    }

    /// Checks the `[model]` table and that the model has bodies and wheels; returns the gravity,
    /// m/s² (finite and ≥ 0; [`STANDARD_GRAVITY_M_S2`] when not given).
    fn check_model(&self) -> Result<f64, ModelError> {
        let f = &self.doc.file;
        let gravity_m_s2 = f.model.gravity_m_s2.unwrap_or(STANDARD_GRAVITY_M_S2);
        if !(gravity_m_s2.is_finite() && gravity_m_s2 >= 0.0) {
            return Err(self.err(
                "[model]",
                format!("gravity_m_s2 = {gravity_m_s2} must be finite and ≥ 0"),
            ));
        }
        if f.model.name.trim().is_empty() {
            return Err(self.err("[model]", "name must not be empty"));
        }
        if f.bodies.is_empty() {
            return Err(self.err("[[bodies]]", "the model has no bodies"));
        }
        if f.wheels.is_empty() {
            return Err(self.err("[[wheels]]", "the model has no wheels: nothing connects it to the road"));
        }
        Ok(gravity_m_s2)
    }

    /// Resolves `[[bodies]]`: names unique and not `road`, then each body (see
    /// [`Resolver::resolve_body`]) with its DOFs and its CG point, in file order.
    fn resolve_bodies(&self) -> Result<ResolvedBodies<'a>, ModelError> {
        let f: &'a ModelFile = &self.doc.file;
        let mut resolved = ResolvedBodies {
            bodies: Vec::new(),
            dofs: Vec::new(),
            points: Vec::new(),
            body_index: HashMap::new(),
        };
        for (bi, b) in f.bodies.iter().enumerate() {
            let item = format!("body '{}'", b.name);
            check_name(self, &item, &b.name)?;
            if resolved.body_index.insert(b.name.as_str(), bi).is_some() {
                return Err(self.err(&item, "duplicated name"));
            }
            let (body, dofs) = self.resolve_body(&item, bi, b)?;
            resolved.dofs.extend(dofs);
            resolved.points.push(Point {
                name: b.name.clone(),
                body: bi,
                x_m: body.x_m,
                y_m: body.y_m,
            });
            resolved.bodies.push(body);
        }
        Ok(resolved)
    }

    /// One body (index `bi`): its DOFs (see [`dof_kinds`]), named `<body>.<kind>`; mass, kg
    /// (> 0); pitch and roll inertia, kg·m² (> 0, given exactly when the DOF is there, else 0);
    /// CG position `x_m`, `y_m`, m (default 0).
    fn resolve_body(&self, item: &str, bi: usize, b: &BodySpec) -> Result<(Body, Vec<Dof>), ModelError> {
        let kinds = dof_kinds(&b.dofs).map_err(|reason| self.err(item, reason))?;
        let has = |k| kinds.contains(&k);
        let mass_kg = self.value(item, "mass_kg", &b.mass_kg, Sign::Positive)?;
        let pitch = inertia(
            self,
            item,
            "pitch_inertia_kg_m2",
            &b.pitch_inertia_kg_m2,
            has(DofKind::Pitch),
            "pitch",
        )?;
        let roll = inertia(
            self,
            item,
            "roll_inertia_kg_m2",
            &b.roll_inertia_kg_m2,
            has(DofKind::Roll),
            "roll",
        )?;
        let x_m = self.opt(item, "x_m", &b.x_m, Sign::Any, 0.0)?;
        let y_m = self.opt(item, "y_m", &b.y_m, Sign::Any, 0.0)?;
        let dofs = kinds
            .iter()
            .map(|&kind| Dof {
                body: bi,
                kind,
                name: format!("{}.{}", b.name, kind.as_str()),
            })
            .collect();
        let body = Body {
            name: b.name.clone(),
            mass_kg,
            pitch_inertia_kg_m2: pitch,
            roll_inertia_kg_m2: roll,
            x_m,
            y_m,
        };
        Ok((body, dofs))
    }

    /// Resolves `[[points]]` and appends them to `points` (which holds the bodies' CG points):
    /// names unique across bodies and points, the body exists, position `x_m` (given) and `y_m`
    /// (default 0), m. Returns the index in `points` of every body and point by name.
    fn resolve_points(
        &self,
        body_index: &HashMap<&'a str, usize>,
        points: &mut Vec<Point>,
    ) -> Result<HashMap<&'a str, usize>, ModelError> {
        let f: &'a ModelFile = &self.doc.file;
        let mut point_index: HashMap<&'a str, usize> =
            f.bodies.iter().enumerate().map(|(i, b)| (b.name.as_str(), i)).collect();
        for p in &f.points {
            let item = format!("point '{}'", p.name);
            check_name(self, &item, &p.name)?;
            if body_index.contains_key(p.name.as_str()) || point_index.contains_key(p.name.as_str()) {
                return Err(self.err(&item, "duplicated name (bodies and points share one namespace)"));
            }
            let body = *body_index
                .get(p.body.as_str())
                .ok_or_else(|| self.err(&item, format!("body '{}' does not exist", p.body)))?;
            let x_m = self.value(&item, "x_m", &p.x_m, Sign::Any)?;
            let y_m = self.opt(&item, "y_m", &p.y_m, Sign::Any, 0.0)?;
            point_index.insert(p.name.as_str(), points.len());
            points.push(Point {
                name: p.name.clone(),
                body,
                x_m,
                y_m,
            });
        }
        Ok(point_index)
    }

    /// The index in the points of the body or point `name` that `field` of `item` refers to.
    fn point_ref(
        &self,
        point_index: &HashMap<&str, usize>,
        item: &str,
        field: &str,
        name: &str,
    ) -> Result<usize, ModelError> {
        point_index
            .get(name)
            .copied()
            .ok_or_else(|| self.err(item, format!("{field} = '{name}' is neither a body nor a point")))
    }

    /// The wheels' claims on their tyre elements, before the elements are read: wheel names
    /// unique and not `road`, no element the tyre of two wheels. Returns the wheel index of each
    /// tyre element by name.
    fn claim_tyres(&self) -> Result<HashMap<&'a str, usize>, ModelError> {
        let f: &'a ModelFile = &self.doc.file;
        let mut wheel_of_tyre: HashMap<&'a str, usize> = HashMap::new();
        let mut wheel_names: HashMap<&str, ()> = HashMap::new();
        for (wi, w) in f.wheels.iter().enumerate() {
            let item = format!("wheel '{}'", w.name);
            check_name(self, &item, &w.name)?;
            if wheel_names.insert(w.name.as_str(), ()).is_some() {
                return Err(self.err(&item, "duplicated name"));
            }
            if let Some(other) = wheel_of_tyre.insert(w.tyre.as_str(), wi) {
                return Err(self.err(
                    &item,
                    format!(
                        "tyre '{}' is already the tyre of wheel '{}'",
                        w.tyre, f.wheels[other].name
                    ),
                ));
            }
        }
        Ok(wheel_of_tyre)
    }

    /// Resolves `[[elements]]`: names unique and not `road`, both ends (see
    /// [`Resolver::resolve_lower`]), stiffness N/m and damping N·s/m (≥ 0, default 0, not both
    /// 0). Returns the elements and each one's index by name.
    fn resolve_elements(
        &self,
        point_index: &HashMap<&str, usize>,
        wheel_of_tyre: &HashMap<&str, usize>,
        points: &[Point],
    ) -> Result<(Vec<Element>, HashMap<&'a str, usize>), ModelError> {
        let f: &'a ModelFile = &self.doc.file;
        let mut elements = Vec::new();
        let mut element_index: HashMap<&'a str, usize> = HashMap::new();
        for (ei, e) in f.elements.iter().enumerate() {
            let item = format!("element '{}'", e.name);
            check_name(self, &item, &e.name)?;
            if element_index.insert(e.name.as_str(), ei).is_some() {
                return Err(self.err(&item, "duplicated name"));
            }
            let upper = self.point_ref(point_index, &item, "upper", &e.upper)?;
            let lower = self.resolve_lower(&item, e, upper, point_index, wheel_of_tyre, points)?;
            let (k, stiffness_table) = match &e.stiffness_table {
                None => (
                    self.opt(&item, "stiffness_n_m", &e.stiffness_n_m, Sign::NonNegative, 0.0)?,
                    None,
                ),
                Some(table) => {
                    if e.stiffness_n_m.is_some() {
                        return Err(self.err(
                            &item,
                            "has both stiffness_n_m and stiffness_table: give one (the table's slope at the static \
                             point is the linear stiffness)",
                        ));
                    }
                    let points = self.stiffness_table(&item, &self.table_numbers(&item, "stiffness_table", table)?)?;
                    (table_slope_at_static(&points), Some(points))
                }
            };
            let (c, bilinear_damping) = match (&e.damping_n_s_m, &e.damping_table) {
                (Some(_), Some(_)) => {
                    return Err(self.err(
                        &item,
                        "has both damping_n_s_m and damping_table: give one (the table's slope at zero velocity is \
                         the linear damping)",
                    ));
                }
                (None, Some(_)) => (0.0, None),
                (None, None) => (0.0, None),
                (Some(Damping::Linear(v)), None) => (self.value(&item, "damping_n_s_m", v, Sign::NonNegative)?, None),
                (Some(Damping::Bilinear(b)), None) => {
                    let cc = self.value(&item, "damping_n_s_m.compression", &b.compression, Sign::NonNegative)?;
                    let cr = self.value(&item, "damping_n_s_m.rebound", &b.rebound, Sign::NonNegative)?;
                    // The linear model's damping: the mean of the two (equal rates: exactly that rate).
                    ((cc + cr) / 2.0, Some((cc, cr)))
                }
            };
            let damping_table = e
                .damping_table
                .as_ref()
                .map(|t| self.damping_table(&item, &self.table_numbers(&item, "damping_table", t)?))
                .transpose()?;
            let c = damping_table.as_deref().map_or(c, table_slope_at_static);
            if k == 0.0 && c == 0.0 {
                return Err(self.err(&item, "has neither stiffness nor damping"));
            }
            let stops = e.stops.as_ref().map(|st| self.stops(&item, st)).transpose()?;
            let lift_off = e.lift_off.unwrap_or(false);
            if lift_off {
                if !matches!(lower, Lower::Road(_)) {
                    return Err(self.err(
                        &item,
                        "lift_off = true needs a tyre (lower = 'road'): only a tyre leaves the road",
                    ));
                }
                if k == 0.0 {
                    return Err(self.err(&item, "lift_off = true needs stiffness_n_m > 0 (a tyre in contact)"));
                }
                if stiffness_table.is_some() || bilinear_damping.is_some() || damping_table.is_some() || stops.is_some()
                {
                    return Err(self.err(
                        &item,
                        "lift_off = true cannot be combined with stiffness_table, bilinear damping_n_s_m, damping_table \
                         or stops on the same element (the tyre's contact law is its linear spring and damper while in contact)",
                    ));
                }
            }
            elements.push(Element {
                name: e.name.clone(),
                upper,
                lower,
                stiffness_n_m: k,
                damping_n_s_m: c,
                nonlinear: Nonlinear {
                    stiffness_table,
                    bilinear_damping,
                    damping_table,
                    stops,
                    lift_off,
                },
            });
        }
        Ok((elements, element_index))
    }

    /// `stiffness_table`: at least two finite points, deflection (m) and force (N) both strictly
    /// increasing.
    fn stiffness_table(&self, item: &str, table: &[[f64; 2]]) -> Result<Vec<(f64, f64)>, ModelError> {
        if table.len() < 2 {
            return Err(self.err(
                item,
                format!(
                    "stiffness_table needs at least two [deflection_m, force_n] points, not {}",
                    table.len()
                ),
            ));
        }
        if let Some([d, f]) = table.iter().find(|p| !(p[0].is_finite() && p[1].is_finite())) {
            return Err(self.err(item, format!("stiffness_table point [{d}, {f}] is not finite")));
        }
        for w in table.windows(2) {
            let ([d0, f0], [d1, f1]) = (w[0], w[1]);
            if d1 <= d0 || f1 <= f0 {
                return Err(self.err(
                    item,
                    format!(
                        "stiffness_table points [{d0}, {f0}] and [{d1}, {f1}]: deflection_m and force_n must both \
                         increase strictly (a spring's force rises with its compression)"
                    ),
                ));
            }
        }
        Ok(table.iter().map(|p| (p[0], p[1])).collect())
    }

    /// `damping_table`: at least two finite points, velocity (m/s) and force (N) both strictly
    /// increasing, and through zero (the force interpolated at zero velocity is 0: a damper
    /// at rest carries no force), so the damper only dissipates.
    fn damping_table(&self, item: &str, table: &[[f64; 2]]) -> Result<Vec<(f64, f64)>, ModelError> {
        if table.len() < 2 {
            return Err(self.err(
                item,
                format!(
                    "damping_table needs at least two [velocity_m_s, force_n] points, not {}",
                    table.len()
                ),
            ));
        }
        if let Some([v, f]) = table.iter().find(|p| !(p[0].is_finite() && p[1].is_finite())) {
            return Err(self.err(item, format!("damping_table point [{v}, {f}] is not finite")));
        }
        for w in table.windows(2) {
            let ([v0, f0], [v1, f1]) = (w[0], w[1]);
            if v1 <= v0 || f1 <= f0 {
                return Err(self.err(
                    item,
                    format!(
                        "damping_table points [{v0}, {f0}] and [{v1}, {f1}]: velocity_m_s and force_n must both \
                         increase strictly (a damper's force rises with its compression rate)"
                    ),
                ));
            }
        }
        let points: Vec<(f64, f64)> = table.iter().map(|p| (p[0], p[1])).collect();
        let largest = points.iter().map(|p| p.1.abs()).fold(0.0, f64::max);
        let (_, at_rest) = table_segment(&points, 0.0);
        if at_rest.abs() > 1e-9 * largest {
            return Err(self.err(
                item,
                format!(
                    "damping_table gives {at_rest} N at velocity 0: a damper's table must pass through [0, 0] \
                     (no force at rest)"
                ),
            ));
        }
        Ok(points)
    }

    /// `stops`: at least one clearance, each > 0 m; stiffness > 0 N/m; damping ≥ 0 N·s/m.
    fn stops(&self, item: &str, st: &StopsSpec) -> Result<Stops, ModelError> {
        let clearance = |field: &str, v: &Option<Value>| {
            v.as_ref()
                .map(|v| self.value(item, &format!("stops.{field}"), v, Sign::Positive))
                .transpose()
        };
        let compression_m = clearance("compression_m", &st.compression_m)?;
        let rebound_m = clearance("rebound_m", &st.rebound_m)?;
        if compression_m.is_none() && rebound_m.is_none() {
            return Err(self.err(item, "stops has neither compression_m nor rebound_m: give a clearance"));
        }
        Ok(Stops {
            compression_m,
            rebound_m,
            stiffness_n_m: self.value(item, "stops.stiffness_n_m", &st.stiffness_n_m, Sign::Positive)?,
            damping_n_s_m: self.opt(item, "stops.damping_n_s_m", &st.damping_n_s_m, Sign::NonNegative, 0.0)?,
        })
    }

    /// The lower end of element `e` (whose upper end is point `upper`): `road` exactly when a
    /// wheel names the element as its tyre, else a body or point on another body than `upper`.
    fn resolve_lower(
        &self,
        item: &str,
        e: &ElementSpec,
        upper: usize,
        point_index: &HashMap<&str, usize>,
        wheel_of_tyre: &HashMap<&str, usize>,
        points: &[Point],
    ) -> Result<Lower, ModelError> {
        if e.lower == "road" {
            let wi = *wheel_of_tyre
                .get(e.name.as_str())
                .ok_or_else(|| self.err(item, "lower = 'road' but no wheel names this element as its tyre"))?;
            return Ok(Lower::Road(wi));
        }
        if wheel_of_tyre.contains_key(e.name.as_str()) {
            return Err(self.err(item, "is a wheel's tyre, so its lower end must be 'road'"));
        }
        let lower = self.point_ref(point_index, item, "lower", &e.lower)?;
        if points[lower].body == points[upper].body {
            return Err(self.err(item, "both ends are on the same body: the element would do nothing"));
        }
        Ok(Lower::Point(lower))
    }

    /// Resolves `[[wheels]]`: the tyre is an element with lower end `road`; contact position
    /// `x_m`, m (default: `x` of the tyre's upper end); nominal static load, N, and unloaded
    /// radius, m (> 0 when given).
    fn resolve_wheels(
        &self,
        element_index: &HashMap<&str, usize>,
        elements: &[Element],
        points: &[Point],
    ) -> Result<Vec<Wheel>, ModelError> {
        let f = &self.doc.file;
        let mut wheels = Vec::new();
        for w in &f.wheels {
            let item = format!("wheel '{}'", w.name);
            let tyre = *element_index
                .get(w.tyre.as_str())
                .ok_or_else(|| self.err(&item, format!("tyre = '{}' is not an element", w.tyre)))?;
            if f.elements[tyre].lower != "road" {
                return Err(self.err(&item, format!("tyre '{}' must have lower = 'road'", w.tyre)));
            }
            let default_x = points[elements[tyre].upper].x_m;
            wheels.push(Wheel {
                name: w.name.clone(),
                tyre,
                path: w.path,
                x_m: self.opt(&item, "x_m", &w.x_m, Sign::Any, default_x)?,
                nominal_static_load_n: w
                    .static_load_n
                    .as_ref()
                    .map(|v| self.value(&item, "static_load_n", v, Sign::Positive))
                    .transpose()?,
                unloaded_radius_m: w
                    .unloaded_radius_m
                    .as_ref()
                    .map(|v| self.value(&item, "unloaded_radius_m", v, Sign::Positive))
                    .transpose()?,
            });
        }
        Ok(wheels)
    }

    /// Resolves `[[outputs]]`: names unique and not `road`, exactly one target (see
    /// [`Resolver::output_target`]), and a quantity that fits it (see [`quantity_needs`]).
    fn resolve_outputs(
        &self,
        point_index: &HashMap<&str, usize>,
        dofs: &[Dof],
        element_index: &HashMap<&str, usize>,
    ) -> Result<Vec<Output>, ModelError> {
        let f = &self.doc.file;
        let mut outputs = Vec::new();
        let mut output_names: HashMap<&str, ()> = HashMap::new();
        for o in &f.outputs {
            let item = format!("output '{}'", o.name);
            check_name(self, &item, &o.name)?;
            if output_names.insert(o.name.as_str(), ()).is_some() {
                return Err(self.err(&item, "duplicated name"));
            }
            let target = self.output_target(&item, o, point_index, dofs, element_index)?;
            if let Some(needed) = quantity_needs(o.quantity, target) {
                return Err(self.err(&item, format!("quantity '{}' needs {needed}", o.quantity.as_str())));
            }
            outputs.push(Output {
                name: o.name.clone(),
                quantity: o.quantity,
                target,
                weighting: o.weighting,
            });
        }
        Ok(outputs)
    }

    /// What output `o` is attached to: exactly one of a body or point, a DOF `<body>.<kind>`, or
    /// an element, which must exist.
    fn output_target(
        &self,
        item: &str,
        o: &OutputSpec,
        point_index: &HashMap<&str, usize>,
        dofs: &[Dof],
        element_index: &HashMap<&str, usize>,
    ) -> Result<Target, ModelError> {
        let given = [o.point.is_some(), o.dof.is_some(), o.element.is_some()]
            .iter()
            .filter(|x| **x)
            .count();
        if given != 1 {
            return Err(self.err(item, "give exactly one of point, dof, element"));
        }
        if let Some(p) = &o.point {
            return Ok(Target::Point(self.point_ref(point_index, item, "point", p)?));
        }
        if let Some(d) = &o.dof {
            let i = dofs.iter().position(|x| &x.name == d).ok_or_else(|| {
                let known: Vec<&str> = dofs.iter().map(|x| x.name.as_str()).collect();
                self.err(
                    item,
                    format!("dof = '{d}' does not exist; the model has: {}", known.join(", ")),
                )
            })?;
            return Ok(Target::Dof(i));
        }
        let e = o.element.as_deref().unwrap_or_default();
        let i = *element_index
            .get(e)
            .ok_or_else(|| self.err(item, format!("element = '{e}' does not exist")))?;
        Ok(Target::Element(i))
    }
}

/// What the bodies resolve to, in file order.
struct ResolvedBodies<'a> {
    bodies: Vec<Body>,
    /// The bodies' DOFs, body by body, each body's sorted (bounce, pitch, roll).
    dofs: Vec<Dof>,
    /// One CG point per body, at the body's index.
    points: Vec<Point>,
    /// Each body's index by name.
    body_index: HashMap<&'a str, usize>,
}

/// The degrees of freedom a body lists, sorted (bounce, pitch, roll); the reason when the list
/// is empty or names one twice.
fn dof_kinds(listed: &[DofKind]) -> Result<Vec<DofKind>, &'static str> {
    if listed.is_empty() {
        return Err("dofs is empty: give at least one of bounce, pitch, roll");
    }
    let mut kinds = listed.to_vec();
    kinds.sort();
    kinds.dedup();
    if kinds.len() != listed.len() {
        return Err("dofs lists a degree of freedom twice");
    }
    Ok(kinds)
}

/// What `quantity` must be attached to when `target` does not fit it: force and deflection need
/// an element, the motions (displacement, velocity, acceleration) a point or a DOF; `None` when
/// it fits.
fn quantity_needs(quantity: Quantity, target: Target) -> Option<&'static str> {
    let element_quantity = matches!(quantity, Quantity::Force | Quantity::Deflection);
    if element_quantity == matches!(target, Target::Element(_)) {
        None
    } else if element_quantity {
        Some("an element")
    } else {
        Some("a point or a dof")
    }
}

fn check_name(r: &Resolver<'_>, item: &str, name: &str) -> Result<(), ModelError> {
    if name.trim().is_empty() || name == "road" {
        return Err(r.err(item, "name must be non-empty and not 'road'"));
    }
    Ok(())
}

fn inertia(
    r: &Resolver<'_>,
    item: &str,
    field: &str,
    v: &Option<Value>,
    needed: bool,
    dof: &str,
) -> Result<f64, ModelError> {
    match (v, needed) {
        (Some(v), true) => r.value(item, field, v, Sign::Positive),
        (None, true) => Err(r.err(item, format!("has a {dof} DOF but no {field}"))),
        (Some(_), false) => Err(r.err(
            item,
            format!("gives {field} but has no {dof} DOF (add \"{dof}\" to dofs or remove it)"),
        )),
        (None, false) => Ok(0.0),
    }
}

/// The slope of a spring table (deflection from static equilibrium) at the static point,
/// deflection 0: the segment holding 0, the compression-side one at a breakpoint, the end
/// segments extended beyond the ends (as `dynamics::nonlinear::Law::SpringTable` classifies).
pub(crate) fn table_slope_at_static(points: &[(f64, f64)]) -> f64 {
    let (i, _) = table_segment(points, 0.0);
    let ((x0, f0), (x1, f1)) = (points[i], points[i + 1]);
    (f1 - f0) / (x1 - x0)
}

/// The segment `i` (points `i`, `i + 1`) holding `d_m`, and the force there, N.
pub(crate) fn table_segment(points: &[(f64, f64)], d_m: f64) -> (usize, f64) {
    let nseg = points.len() - 1;
    let mut i = 0;
    while i + 1 < nseg && d_m >= points[i + 1].0 {
        i += 1;
    }
    let ((x0, f0), (x1, f1)) = (points[i], points[i + 1]);
    (i, f0 + (f1 - f0) / (x1 - x0) * (d_m - x0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_body_lists_each_degree_of_freedom_once_and_they_come_sorted() {
        // Declaration order of `DofKind` is bounce, pitch, roll.
        assert_eq!(
            dof_kinds(&[DofKind::Roll, DofKind::Bounce]),
            Ok(vec![DofKind::Bounce, DofKind::Roll])
        );
        assert_eq!(dof_kinds(&[DofKind::Pitch]), Ok(vec![DofKind::Pitch]));
        assert_eq!(
            dof_kinds(&[]),
            Err("dofs is empty: give at least one of bounce, pitch, roll")
        );
        assert_eq!(
            dof_kinds(&[DofKind::Pitch, DofKind::Bounce, DofKind::Pitch]),
            Err("dofs lists a degree of freedom twice")
        );
    }

    #[test]
    fn forces_and_deflections_need_an_element_and_motions_a_point_or_a_dof() {
        for q in [Quantity::Force, Quantity::Deflection] {
            assert_eq!(quantity_needs(q, Target::Element(0)), None);
            assert_eq!(quantity_needs(q, Target::Point(0)), Some("an element"));
            assert_eq!(quantity_needs(q, Target::Dof(0)), Some("an element"));
        }
        for q in [Quantity::Displacement, Quantity::Velocity, Quantity::Acceleration] {
            assert_eq!(quantity_needs(q, Target::Point(1)), None);
            assert_eq!(quantity_needs(q, Target::Dof(1)), None);
            assert_eq!(quantity_needs(q, Target::Element(1)), Some("a point or a dof"));
        }
    }
}
