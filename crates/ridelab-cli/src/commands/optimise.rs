//! `ridelab optimise`: minimise a metric within bounds under constraints.

use super::args::{AwMethodArgs, ContactArgs, Format, FormatArgs, RoadArgs, SpeedArgs, StepArgs, VehicleArgs};
use super::study::{check_speeds, road};
use crate::table::{num, render};
use ridelab::ride::SetRule;
use ridelab::study::Bound;
use ridelab::study::optimise::{Constraint, OptimiseOptions, OptimisePlan, PlannedOptimum, run_optimise};
use ridelab::vehicle;
use serde_json::json;

/// Arguments of `ridelab optimise`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub road: RoadArgs,
    /// NAME=LO:HI for each [parameters] entry to optimise.
    #[arg(long = "param", required = true, value_parser = super::args::bound)]
    pub params: Vec<Bound>,
    #[command(flatten)]
    pub speeds: SpeedArgs,
    #[command(flatten)]
    pub contacts: ContactArgs,
    #[command(flatten)]
    pub vehicle: VehicleArgs,
    #[command(flatten)]
    pub step: StepArgs,
    #[command(flatten)]
    pub aw: AwMethodArgs,
    /// The metric to minimise, e.g. driver_seat_acceleration.aw_m_s2.
    #[arg(long)]
    pub objective: String,
    /// METRIC<=LIMIT on the largest value over the runs; repeat for several.
    #[arg(long = "constraint", value_parser = super::args::constraint)]
    pub constraints: Vec<Constraint>,
    /// Iteration limit of the simplex.
    #[arg(long, default_value_t = 300, allow_negative_numbers = true)]
    pub max_iters: u64,
    #[command(flatten)]
    pub output: FormatArgs,
}

/// Runs an optimisation.
pub fn optimise(a: &Args) -> anyhow::Result<()> {
    let (set, speeds_kmh, objective) = (a.vehicle.set.as_str(), &a.speeds.speed[..], a.objective.as_str());
    check_speeds(speeds_kmh)?;
    let doc = vehicle::load(&a.vehicle.vehicle)?;
    let bounds = &a.params;
    ridelab::study::check_distinct(bounds.iter().map(|b| b.name.as_str()))?;
    let contacts = a.contacts.models();
    let road = road(&a.road)?;
    let plan = OptimisePlan {
        doc: &doc,
        set: SetRule::parse(set),
        road: &road,
        speeds_kmh,
        contacts,
        dt_s: a.step.dt_s(),
        aw_method: a.aw.method(),
        bounds,
        objective,
        constraints: &a.constraints,
        options: OptimiseOptions {
            max_iters: a.max_iters,
            ..OptimiseOptions::default()
        },
    };
    let PlannedOptimum { start, optimum: o, .. } = run_optimise(&plan)?;
    match a.output.format {
        Format::Json => super::print_json(&json!({
            "vehicle": a.vehicle.vehicle, "objective": objective, "objective_value": o.objective,
            "aw_method": a.aw.method().as_str(),
            "optimum": bounds.iter().zip(&o.params).map(|(b, v)| (b.name.clone(), json!(v))).collect::<serde_json::Map<_, _>>(),
            "start": bounds.iter().zip(&start).map(|(b, v)| (b.name.clone(), json!(v))).collect::<serde_json::Map<_, _>>(),
            "feasible": o.feasible, "active_constraints": o.active_constraints, "at_bounds": o.at_bounds,
            "evaluations": o.evaluations,
            "path": o.path,
            "metrics": o.metrics.iter().map(|(k, v)| (k.clone(), json!(v))).collect::<serde_json::Map<_, _>>(),
        })),
        Format::Table => {
            let rows: Vec<Vec<String>> = bounds
                .iter()
                .zip(&o.params)
                .zip(&start)
                .map(|((b, v), s)| vec![b.name.clone(), num(*s, 6), num(*v, 6), format!("{}:{}", b.lo, b.hi)])
                .collect();
            out!("{}", render(&["parameter", "start", "optimum", "bounds"], &rows))?;
            outln!(
                "{} = {} (mean over {} run(s)); {} evaluations; {}",
                objective,
                num(o.objective, 5),
                speeds_kmh.len() * contacts.len(),
                o.evaluations,
                if o.feasible {
                    "feasible"
                } else {
                    "INFEASIBLE: a constraint is violated"
                }
            )?;
            for c in &o.active_constraints {
                outln!("active constraint: {c}")?;
            }
            for b in &o.at_bounds {
                outln!("at a bound: {b}")?;
            }
            Ok(())
        }
    }
}
