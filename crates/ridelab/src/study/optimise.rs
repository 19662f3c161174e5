//! Optimisation of model parameters within bounds: minimise one metric subject to upper limits on
//! others, with the Nelder–Mead simplex of the `argmin` crate (derivative-free: ride metrics are
//! smooth but their gradients are not available). Bounds are enforced by optimising in the unit
//! box (each parameter mapped linearly onto [0, 1]) with a quadratic penalty outside it;
//! constraints by a quadratic penalty on the relative violation, weighted so that a feasible
//! optimum is preferred.
//!
//! Over several runs (speeds × contact models, [`run_optimise`]) the objective is the mean of
//! its values and a constrained metric its largest value ([`aggregate`]): the design is judged
//! on average comfort and held to its limits in every run.

use super::metrics::pick;
use super::{Bound, RunMetrics};
use crate::comfort::AwMethod;
use crate::error::Error;
use crate::ride::{Road, SetRule};
use crate::road::contact::Contact;
use crate::vehicle::ModelDoc;
use argmin::core::{CostFunction, Executor, State};
use argmin::solver::neldermead::NelderMead;
use std::sync::Mutex;

/// An upper limit on a metric.
#[derive(Debug, Clone, PartialEq)]
pub struct Constraint {
    /// Metric name.
    pub metric: String,
    /// Upper limit.
    pub max: f64,
}

impl Constraint {
    /// Parses `METRIC<=LIMIT`.
    pub fn parse(s: &str) -> Result<Self, Error> {
        let (m, v) = s
            .split_once("<=")
            .ok_or_else(|| Error::InvalidRequest(format!("--constraint '{s}': use METRIC<=LIMIT")))?;
        let max = v
            .trim()
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| Error::InvalidRequest(format!("--constraint '{s}': '{v}' is not a number")))?;
        Ok(Constraint {
            metric: m.trim().to_string(),
            max,
        })
    }
}

/// One improvement of the best point during an optimisation.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[non_exhaustive]
pub struct PathPoint {
    /// Model evaluation at which it was found, from 1.
    pub evaluation: usize,
    /// Parameter values, in the order of the bounds.
    pub params: Vec<f64>,
    /// Objective there.
    pub objective: f64,
    /// Whether every constraint holds there.
    pub feasible: bool,
}

/// The result of an optimisation.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct Optimum {
    /// Parameter values at the optimum, in the order of the bounds.
    pub params: Vec<f64>,
    /// Objective there.
    pub objective: f64,
    /// Every metric there.
    pub metrics: Vec<(String, f64)>,
    /// Successive best points.
    pub path: Vec<PathPoint>,
    /// Constraints within 1 % of their limit at the optimum.
    pub active_constraints: Vec<String>,
    /// Parameters within 0.1 % of the bound range from a bound.
    pub at_bounds: Vec<String>,
    /// Number of model evaluations.
    pub evaluations: usize,
    /// Whether every constraint holds at the optimum.
    pub feasible: bool,
}

/// Options of the search (the knobs of the Nelder–Mead simplex).
#[derive(Debug, Clone, Copy)]
pub struct OptimiseOptions {
    /// Iteration limit of the simplex.
    pub max_iters: u64,
    /// Stop when the standard deviation of the simplex's costs falls below this.
    pub tolerance: f64,
}

impl Default for OptimiseOptions {
    fn default() -> Self {
        OptimiseOptions {
            max_iters: 300,
            tolerance: 1e-10,
        }
    }
}

/// One logged evaluation: parameters, objective, feasible, metrics.
type Evaluation = (Vec<f64>, f64, bool, Vec<(String, f64)>);

type Evaluate<'a> = dyn Fn(&[f64]) -> Result<Vec<(String, f64)>, Error> + Sync + 'a;

struct Problem<'a> {
    bounds: &'a [Bound],
    evaluate: &'a Evaluate<'a>,
    objective: &'a str,
    constraints: &'a [Constraint],
    log: Mutex<Vec<Evaluation>>,
    failure: Mutex<Option<Error>>,
}

impl Problem<'_> {
    fn params(&self, u: &[f64]) -> Vec<f64> {
        self.bounds
            .iter()
            .zip(u)
            .map(|(b, x)| b.lo + x.clamp(0.0, 1.0) * (b.hi - b.lo))
            .collect()
    }
}

impl Problem<'_> {
    fn fail(&self, e: Error) {
        if let Ok(mut f) = self.failure.lock()
            && f.is_none()
        {
            *f = Some(e);
        }
    }
}

impl CostFunction for Problem<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, u: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        let p = self.params(u);
        let outside: f64 = u.iter().map(|x| (x - x.clamp(0.0, 1.0)).powi(2)).sum();
        let metrics = match (self.evaluate)(&p) {
            Ok(m) => m,
            Err(e) => {
                self.fail(e);
                return Ok(f64::INFINITY);
            }
        };
        let f = match pick(&metrics, self.objective) {
            Ok(f) => f,
            Err(e) => {
                self.fail(e);
                return Ok(f64::INFINITY);
            }
        };
        let mut violation = 0.0;
        for c in self.constraints {
            match pick(&metrics, &c.metric) {
                Ok(v) => violation += ((v - c.max) / c.max.abs().max(1e-300)).max(0.0).powi(2),
                Err(e) => {
                    self.fail(e);
                    return Ok(f64::INFINITY);
                }
            }
        }
        let scale = f.abs().max(1e-12);
        let cost = f + scale * 1e4 * (violation + outside);
        if let Ok(mut log) = self.log.lock() {
            log.push((p, f, violation == 0.0 && outside == 0.0, metrics));
        }
        Ok(cost)
    }
}

/// Minimises `objective` over the box `bounds` subject to `constraints`, starting from `start`
/// (inside the bounds). `evaluate(params)` gives every metric at a parameter point.
pub fn optimise(
    bounds: &[Bound],
    start: &[f64],
    evaluate: &Evaluate,
    objective: &str,
    constraints: &[Constraint],
    options: OptimiseOptions,
) -> Result<Optimum, Error> {
    if bounds.is_empty() || start.len() != bounds.len() {
        return Err(Error::InvalidRequest(
            "optimise: give one start value per bounded parameter".into(),
        ));
    }
    for (b, s) in bounds.iter().zip(start) {
        if !(b.lo..=b.hi).contains(s) {
            return Err(Error::InvalidRequest(format!(
                "optimise: start value {s} of '{}' is outside its bounds {}:{}",
                b.name, b.lo, b.hi
            )));
        }
    }
    let problem = Problem {
        bounds,
        evaluate,
        objective,
        constraints,
        log: Mutex::new(Vec::new()),
        failure: Mutex::new(None),
    };
    // Initial simplex: the start and a step of 10 % of each range (inward from a bound).
    let u0: Vec<f64> = bounds
        .iter()
        .zip(start)
        .map(|(b, s)| (s - b.lo) / (b.hi - b.lo))
        .collect();
    let mut simplex = vec![u0.clone()];
    for i in 0..u0.len() {
        let mut v = u0.clone();
        v[i] = if v[i] + 0.1 <= 1.0 { v[i] + 0.1 } else { v[i] - 0.1 };
        simplex.push(v);
    }
    let fail = |e: argmin::core::Error| Error::Numerical(format!("optimise: {e}"));
    let solver = NelderMead::new(simplex)
        .with_sd_tolerance(options.tolerance)
        .map_err(fail)?;
    let result = Executor::new(problem, solver)
        .configure(|s| s.max_iters(options.max_iters))
        .run()
        .map_err(fail)?;
    let problem = result
        .problem
        .problem
        .as_ref()
        .ok_or_else(|| Error::Numerical("optimise: no problem".into()))?;
    if let Some(e) = problem.failure.lock().ok().and_then(|mut f| f.take()) {
        return Err(e);
    }
    let best_u = result
        .state()
        .get_best_param()
        .cloned()
        .ok_or_else(|| Error::Numerical("optimise: no best point".into()))?;
    let log = problem.log.lock().map(|l| l.clone()).unwrap_or_default();
    let mut path = Vec::new();
    let mut best = f64::INFINITY;
    let mut best_feasible = false;
    for (i, (p, f, feasible, _)) in log.iter().enumerate() {
        let better = (*feasible && !best_feasible) || (*feasible == best_feasible && *f < best);
        if better {
            best = *f;
            best_feasible = *feasible;
            path.push(PathPoint {
                evaluation: i + 1,
                params: p.clone(),
                objective: *f,
                feasible: *feasible,
            });
        }
    }
    let params = problem.params(&best_u);
    let metrics = evaluate(&params)?;
    let objective_value = pick(&metrics, objective)?;
    let mut active = Vec::new();
    let mut feasible = true;
    for c in constraints {
        let v = pick(&metrics, &c.metric)?;
        if v > c.max * (1.0 + 1e-9) {
            feasible = false;
        }
        if (v - c.max).abs() <= 0.01 * c.max.abs() {
            active.push(format!("{} <= {}", c.metric, c.max));
        }
    }
    let at_bounds = bounds
        .iter()
        .zip(&params)
        .filter(|(b, p)| ((**p - b.lo) / (b.hi - b.lo)).min((b.hi - **p) / (b.hi - b.lo)) < 1e-3)
        .map(|(b, _)| b.name.clone())
        .collect();
    Ok(Optimum {
        params,
        objective: objective_value,
        metrics,
        path,
        active_constraints: active,
        at_bounds,
        evaluations: log.len(),
        feasible,
    })
}

/// The metrics of several runs as one point of the optimisation: `objective` is the mean over
/// the runs, every other metric (those a constraint may limit) its largest value. The names are
/// those of the first run.
pub fn aggregate(runs: &[RunMetrics], objective: &str) -> Vec<(String, f64)> {
    let Some(first) = runs.first() else {
        return Vec::new();
    };
    first
        .metrics
        .iter()
        .map(|m| {
            let n = &m.0;
            let vals: Vec<f64> = runs.iter().filter_map(|r| pick(&r.metrics, n).ok()).collect();
            let v = if n == objective {
                vals.iter().sum::<f64>() / vals.len() as f64
            } else {
                vals.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            };
            (n.clone(), v)
        })
        .collect()
}

/// An optimisation of a model's parameters over rides: every speed with every contact model.
#[derive(Debug, Clone)]
pub struct OptimisePlan<'a> {
    /// The model.
    pub doc: &'a ModelDoc,
    /// Which parameter set each speed gets.
    pub set: SetRule,
    /// The road.
    pub road: &'a Road,
    /// Speeds, km/h.
    pub speeds_kmh: &'a [f64],
    /// Contact models.
    pub contacts: &'a [Contact],
    /// Simulation step, s.
    pub dt_s: f64,
    /// How each seat's a_w is obtained.
    pub aw_method: AwMethod,
    /// The parameters optimised and their bounds.
    pub bounds: &'a [Bound],
    /// The metric minimised (its mean over the runs).
    pub objective: &'a str,
    /// Upper limits on metrics (on their largest value over the runs).
    pub constraints: &'a [Constraint],
    /// The simplex's knobs.
    pub options: OptimiseOptions,
}

/// The result of [`run_optimise`].
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct PlannedOptimum {
    /// Start values: the model's values (after the set of the first speed) clamped into the
    /// bounds, in the order of the bounds.
    pub start: Vec<f64>,
    /// The optimum.
    pub optimum: Optimum,
}

/// Runs an optimisation plan: checks the speeds and the parameters (each once), starts from the
/// model's values and minimises the mean objective over the runs ([`aggregate`],
/// [`evaluate_runs`](super::evaluate_runs)) with [`optimise`].
pub fn run_optimise(plan: &OptimisePlan) -> Result<PlannedOptimum, Error> {
    super::check_speeds(plan.speeds_kmh)?;
    super::check_distinct(plan.bounds.iter().map(|b| b.name.as_str()))?;
    if plan.contacts.is_empty() {
        return Err(Error::InvalidRequest("give at least one contact model".into()));
    }
    let start = super::start_values(plan.doc, &plan.set.choice(plan.speeds_kmh[0]), plan.bounds)?;
    let evaluate = |p: &[f64]| -> Result<Vec<(String, f64)>, Error> {
        let overrides = super::overrides(plan.bounds, p);
        let runs = super::evaluate_runs(
            plan.doc,
            &plan.set,
            &overrides,
            plan.road,
            plan.speeds_kmh,
            plan.contacts,
            plan.dt_s,
            plan.aw_method,
        )?;
        Ok(aggregate(&runs, plan.objective))
    };
    let optimum = optimise(
        plan.bounds,
        &start,
        &evaluate,
        plan.objective,
        plan.constraints,
        plan.options,
    )?;
    Ok(PlannedOptimum { start, optimum })
}
