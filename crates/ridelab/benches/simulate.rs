//! Benchmarks of the exact linear simulation (divan): planar-12dof-iso5982 over 10⁶ time steps at
//! 1 ms with the modal and the dense recursion, streaming summary statistics only.
//! Run with `cargo bench -p ridelab --bench simulate`.

#[path = "common/testroad.rs"]
mod testroad;

use ridelab::dynamics::{FnInput, Method, Recursion, StateSpace, Summary};
use ridelab::vehicle::{SetChoice, load};

fn main() {
    divan::main();
}

const STEPS: usize = 1_000_000;

fn setup(method: Method) -> (Recursion, Vec<Vec<f64>>) {
    let v = load("planar-12dof-iso5982").unwrap().resolve(&SetChoice::Base).unwrap();
    let ss = StateSpace::from_assembly(&v.assemble().unwrap()).unwrap();
    let dt = 1e-3;
    let speed = 25.0;
    let front = v.wheels.iter().map(|w| w.x_m).fold(f64::NEG_INFINITY, f64::max);
    let road = v
        .wheels
        .iter()
        .map(|w| {
            (0..STEPS)
                .map(|k| testroad::elevation_m(k as f64 * dt, (front - w.x_m) / speed))
                .collect()
        })
        .collect();
    (Recursion::new(&ss, dt, method).unwrap(), road)
}

fn run(rec: &Recursion, road: &[Vec<f64>]) -> Summary {
    let mut s = Summary::default();
    let mut input = FnInput {
        n_steps: STEPS,
        f: |k: usize, u: &mut [f64]| {
            for (ui, w) in u.iter_mut().zip(road) {
                *ui = w[k];
            }
        },
    };
    rec.run(&mut input, &mut s);
    s
}

#[divan::bench(sample_count = 10, counter = divan::counter::ItemsCount::new(STEPS))]
fn planar12_modal_1e6_steps(bencher: divan::Bencher) {
    let (rec, road) = setup(Method::Modal);
    bencher.bench(|| run(&rec, &road));
}

#[divan::bench(sample_count = 5, counter = divan::counter::ItemsCount::new(STEPS))]
fn planar12_dense_1e6_steps(bencher: divan::Bencher) {
    let (rec, road) = setup(Method::Dense);
    bencher.bench(|| run(&rec, &road));
}

#[divan::bench(sample_count = 20)]
fn planar12_prepare_recursion(bencher: divan::Bencher) {
    let v = load("planar-12dof-iso5982").unwrap().resolve(&SetChoice::Base).unwrap();
    let ss = StateSpace::from_assembly(&v.assemble().unwrap()).unwrap();
    bencher.bench(|| Recursion::new(&ss, 1e-3, Method::Auto).unwrap());
}

/// Steps of the nonlinear rides: 200 s at 1 ms (5 km at 90 km/h).
const NONLINEAR_STEPS: usize = 200_001;

/// The 12-DOF car with tyres that lift off and bump and rebound stops on both axles: `active`,
/// stops 15 mm from static equilibrium and asymmetric dampers (rebound three times compression,
/// the model's damping their mean) over a class D road, where the tyres leave the road and the
/// stops engage; else stops 0.5 m away and the model's linear dampers over a class A road, which
/// never leaves the linear range (the linear path of the nonlinear solver).
fn planar12_nonlinear(active: bool) -> (ridelab::vehicle::Vehicle, ridelab::road::Profile) {
    let text = ridelab::vehicle::BUILT_IN
        .iter()
        .find(|(n, _)| *n == "planar-12dof-iso5982")
        .unwrap()
        .1;
    let clearance_m = if active { 0.015 } else { 0.5 };
    let mut text = text.replace(
        "stiffness_n_m = \"tyre_k\"\n",
        "stiffness_n_m = \"tyre_k\"\nlift_off = true\n",
    );
    for (axle, damping_n_s_m) in [("front", 2842.0), ("rear", 2462.0)] {
        let damper = if active {
            format!(
                "damping_n_s_m = {{ compression = {}, rebound = {} }}",
                damping_n_s_m * 0.5,
                damping_n_s_m * 1.5
            )
        } else {
            format!("damping_n_s_m = \"{axle}_c\"")
        };
        text = text.replace(
            &format!("damping_n_s_m = \"{axle}_c\"\n"),
            &format!(
                "{damper}\nstops = {{ compression_m = {clearance_m}, rebound_m = {clearance_m}, stiffness_n_m = 2e5, damping_n_s_m = 500.0 }}\n"
            ),
        );
    }
    let v = ridelab::vehicle::ModelDoc::parse(&text, ridelab::error::Origin::Text)
        .unwrap()
        .resolve(&SetChoice::Base)
        .unwrap();
    assert!(v.is_nonlinear());
    let length_m = 25.0 * 1e-3 * (NONLINEAR_STEPS - 1) as f64 + v.wheelbase_m() + 0.1;
    let spec = ridelab::road::synth::RoadSpec::class(if active { 'D' } else { 'A' }, length_m, 0.05, 1, 7).unwrap();
    (v, ridelab::road::synth::generate(&spec).unwrap().0)
}

fn nonlinear_ride(v: &ridelab::vehicle::Vehicle, road: &ridelab::road::Profile, linear: bool) -> ridelab::ride::Ride {
    ridelab::ride::run(&ridelab::ride::Request::new(v, road, 90.0).linear(linear)).unwrap()
}

#[divan::bench(sample_count = 5, counter = divan::counter::ItemsCount::new(NONLINEAR_STEPS))]
fn planar12_lift_off_and_stops_active_2e5_steps(bencher: divan::Bencher) {
    let (v, road) = planar12_nonlinear(true);
    let r = nonlinear_ride(&v, &road, false);
    let lift_offs: usize = r
        .tyres
        .iter()
        .filter_map(|t| t.contact.as_ref())
        .map(|c| c.lift_offs)
        .sum();
    let engagements: usize = r.stops.iter().map(|s| s.engagements).sum();
    assert!(
        lift_offs > 0 && engagements > 0,
        "nothing active: {lift_offs} lift-offs, {engagements} engagements"
    );
    eprintln!(
        "active: {lift_offs} lift-offs, {engagements} stop engagements; {}",
        r.warnings.join("; ")
    );
    bencher.bench(|| nonlinear_ride(&v, &road, false));
}

#[divan::bench(sample_count = 5, counter = divan::counter::ItemsCount::new(NONLINEAR_STEPS))]
fn planar12_lift_off_and_stops_idle_2e5_steps(bencher: divan::Bencher) {
    let (v, road) = planar12_nonlinear(false);
    bencher.bench(|| nonlinear_ride(&v, &road, false));
}

#[divan::bench(sample_count = 5, counter = divan::counter::ItemsCount::new(NONLINEAR_STEPS))]
fn planar12_same_ride_linear_2e5_steps(bencher: divan::Bencher) {
    let (v, road) = planar12_nonlinear(false);
    bencher.bench(|| nonlinear_ride(&v, &road, true));
}
