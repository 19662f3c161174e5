//! Parameter sweeps: every point of a grid over model parameters × speeds × contact models is
//! one ride (run in parallel); the result is one table row per run with the parameter values,
//! the speed, the contact model and every metric of [`super::metrics`]. [`sweep_model`] runs a
//! grid of a model over a [`Road`]; [`run_sweep`] takes the set and the road as functions.

use super::ParamRange;
use super::metrics::{modal_metrics, ride_metrics};
use crate::comfort::AwMethod;
use crate::error::Error;
#[cfg(not(feature = "rayon"))]
use crate::par::*;
use crate::report::table::Table;
use crate::ride::{Request, Road, SetRule};
use crate::road::Profile;
use crate::road::contact::Contact;
use crate::vehicle::validate::ModelDoc;
use crate::vehicle::{SetChoice, Vehicle};
#[cfg(feature = "rayon")]
use rayon::prelude::*;

/// What a sweep runs.
pub struct SweepPlan<'a> {
    /// The model.
    pub doc: &'a ModelDoc,
    /// Parameter set choice per speed (e.g. `Auto`).
    pub set: &'a (dyn Fn(f64) -> SetChoice + Sync),
    /// The grid: the cartesian product of the ranges.
    pub grid: &'a [ParamRange],
    /// Speeds, km/h.
    pub speeds_kmh: &'a [f64],
    /// Contact models.
    pub contacts: &'a [Contact],
    /// The road for a vehicle at a speed (a fixed profile, or an event laid out for the vehicle).
    pub road: &'a (dyn Fn(&Vehicle, f64) -> Result<Profile, Error> + Sync),
    /// Simulation step, s.
    pub dt_s: f64,
    /// How each seat's a_w is obtained.
    pub aw_method: AwMethod,
}

/// One run of a sweep.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct SweepRun {
    /// Parameter values, in the order of the grid.
    pub params: Vec<f64>,
    /// Speed, km/h.
    pub speed_kmh: f64,
    /// Contact model.
    pub contact: Contact,
    /// Parameter set used.
    pub set: Option<String>,
    /// Every metric.
    pub metrics: Vec<(String, f64)>,
}

/// The grid points in row-major order (the last parameter varies fastest).
pub fn grid_points(grid: &[ParamRange]) -> Vec<Vec<f64>> {
    let mut points = vec![Vec::new()];
    for r in grid {
        points = points
            .into_iter()
            .flat_map(|p| {
                r.values.iter().map(move |v| {
                    let mut q = p.clone();
                    q.push(*v);
                    q
                })
            })
            .collect();
    }
    points
}

/// Runs every grid point × speed × contact model; `progress` is called after each run.
pub fn run_sweep(plan: &SweepPlan, progress: &(dyn Fn() + Sync)) -> Result<Vec<SweepRun>, Error> {
    let points = grid_points(plan.grid);
    let jobs: Vec<(usize, f64, Contact)> = (0..points.len())
        .flat_map(|p| {
            plan.speeds_kmh
                .iter()
                .flat_map(move |s| plan.contacts.iter().map(move |c| (p, *s, *c)))
        })
        .collect();
    jobs.par_iter()
        .map(|&(p, speed, contact)| {
            let overrides: Vec<(String, f64)> = plan
                .grid
                .iter()
                .zip(&points[p])
                .map(|(r, v)| (r.name.clone(), *v))
                .collect();
            let v = plan.doc.resolve_with(&(plan.set)(speed), &overrides)?;
            let profile = (plan.road)(&v, speed)?;
            let request = Request::new(&v, &profile, speed)
                .contact(contact)
                .dt_s(plan.dt_s)
                .aw_method(plan.aw_method);
            let r = crate::ride::run(&request)?;
            let mut metrics = ride_metrics(&r);
            metrics.extend(modal_metrics(&v)?);
            progress();
            Ok(SweepRun {
                params: points[p].clone(),
                speed_kmh: speed,
                contact,
                set: r.set,
                metrics,
            })
        })
        .collect()
}

/// The sweep as a table: one column per parameter, `speed_kmh`, `contact`, `set`, then every
/// metric.
pub fn sweep_table(grid: &[ParamRange], runs: &[SweepRun]) -> Table {
    let mut t = Table::default();
    for (i, r) in grid.iter().enumerate() {
        t = t.number(&r.name, runs.iter().map(|x| x.params[i]).collect());
    }
    t = t
        .number("speed_kmh", runs.iter().map(|x| x.speed_kmh).collect())
        .text("contact", runs.iter().map(|x| x.contact.name().to_string()).collect())
        .text(
            "set",
            runs.iter()
                .map(|x| x.set.clone().unwrap_or_else(|| "base".into()))
                .collect(),
        );
    if let Some(first) = runs.first() {
        for (k, (name, _)) in first.metrics.iter().enumerate() {
            t = t.number(
                name,
                runs.iter()
                    .map(|x| x.metrics.get(k).map_or(f64::NAN, |m| m.1))
                    .collect(),
            );
        }
    }
    t
}

/// Checks a sweep before anything runs: the speeds ([`super::check_speeds`]), each parameter
/// given once ([`super::check_distinct`]) and in the model's `[parameters]` (after the set of
/// the first speed).
pub fn check_sweep(doc: &ModelDoc, set: &SetRule, grid: &[ParamRange], speeds_kmh: &[f64]) -> Result<(), Error> {
    super::check_speeds(speeds_kmh)?;
    super::check_distinct(grid.iter().map(|g| g.name.as_str()))?;
    for g in grid {
        doc.parameter(&set.choice(speeds_kmh[0]), &g.name)?;
    }
    Ok(())
}

/// Every point of `grid` × `speeds_kmh` × `contacts` of the model over `road` (each speed with
/// the set `set` gives it), each seat's a_w by `aw_method`, checked by [`check_sweep`] first;
/// `progress` is called after each run. The runs are in the order of [`grid_points`], speeds,
/// contact models.
#[allow(clippy::too_many_arguments)]
pub fn sweep_model(
    doc: &ModelDoc,
    set: &SetRule,
    road: &Road,
    grid: &[ParamRange],
    speeds_kmh: &[f64],
    contacts: &[Contact],
    dt_s: f64,
    aw_method: AwMethod,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<SweepRun>, Error> {
    check_sweep(doc, set, grid, speeds_kmh)?;
    let choice = |s: f64| set.choice(s);
    let road_for = |v: &Vehicle, s: f64| road.profile_for(v, s).map(std::borrow::Cow::into_owned);
    let plan = SweepPlan {
        doc,
        set: &choice,
        grid,
        speeds_kmh,
        contacts,
        road: &road_for,
        dt_s,
        aw_method,
    };
    run_sweep(&plan, progress)
}
