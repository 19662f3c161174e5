//! Rides over profiles: a flat road reads zero, doubling the road doubles every r.m.s., and the
//! run ends when the front wheel reaches the end of the road.

use crate::common;

use ridelab::ride::{Record, Request, run};
use ridelab::road::Profile;
use ridelab::road::contact::Contact;
use ridelab::road::synth::{RoadSpec, generate};

#[test]
fn flat_road_reads_zero_and_doubling_the_road_doubles_every_rms() {
    let v = common::built_in("planar-12dof-iso5982");
    let flat = Profile::pair(0.0, 0.05, vec![0.2; 4001], vec![0.2; 4001]).unwrap();
    let r = run(&Request::new(&v, &flat, 60.0).contact(Contact::Point)).unwrap();
    // Round-off only: 0.2 m under 3·10⁵ N/m tyres is 60 kN of offset, read back to 1e-13 relative.
    assert!(
        r.outputs
            .iter()
            .all(|o| o.rms < if o.unit == "N" { 1e-7 } else { 1e-9 }),
        "{:?}",
        r.outputs
    );
    let (p, _) = generate(&RoadSpec::class('C', 400.0, 0.05, 2, 9).unwrap()).unwrap();
    let double = Profile::pair(
        0.0,
        0.05,
        p.left_m.iter().map(|z| 2.0 * z).collect(),
        p.right_m.as_ref().unwrap().iter().map(|z| 2.0 * z).collect(),
    )
    .unwrap();
    let a = run(&Request::new(&v, &p, 90.0).contact(Contact::MovingAverage { base_m: 0.3 })).unwrap();
    let b = run(&Request::new(&v, &double, 90.0).contact(Contact::MovingAverage { base_m: 0.3 })).unwrap();
    for (x, y) in a.outputs.iter().zip(&b.outputs) {
        assert!(
            (y.rms - 2.0 * x.rms).abs() <= 1e-9 * y.rms,
            "{}: {} vs {}",
            x.name,
            x.rms,
            y.rms
        );
    }
    for (x, y) in a.seats.iter().zip(&b.seats) {
        assert!((y.comfort.aw_m_s2 - 2.0 * x.comfort.aw_m_s2).abs() <= 1e-9 * y.comfort.aw_m_s2);
    }
    assert!((a.duration_s - (p.length_m() - v.wheelbase_m()) / 25.0).abs() < 1e-12);
}

#[test]
fn spectral_prediction_agrees_with_time_simulation_on_long_random_roads() {
    use ridelab::dynamics::spectral::spectral_response;
    for (name, speed, class) in [("planar-12dof-iso5982", 90.0, 'C'), ("bus-10dof", 80.0, 'B')] {
        let v = common::built_in(name);
        let spec = RoadSpec::class(class, 4000.0, 0.05, 2, 0).unwrap();
        let predicted = spectral_response(&v, &spec, speed, 4000).unwrap();
        let seeds = 4;
        let mut ratio_rms = vec![0.0; v.outputs.len()];
        let mut ratio_aw = vec![0.0; v.outputs.len()];
        for seed in 0..seeds {
            let (p, _) = generate(&RoadSpec { seed, ..spec.clone() }).unwrap();
            let r = run(&Request::new(&v, &p, speed).contact(Contact::Point)).unwrap();
            for (i, o) in r.outputs.iter().enumerate() {
                ratio_rms[i] += o.rms / predicted.rms[i] / seeds as f64;
            }
            for s in &r.seats {
                let i = v.outputs.iter().position(|o| o.name == s.name).unwrap();
                ratio_aw[i] += s.comfort.aw_m_s2 / predicted.aw_m_s2[i].unwrap() / seeds as f64;
            }
        }
        for (i, o) in v.outputs.iter().enumerate() {
            println!(
                "{name} {}: time/spectral r.m.s. {:.4}, a_w {:.4}",
                o.name, ratio_rms[i], ratio_aw[i]
            );
            assert!(
                (ratio_rms[i] - 1.0).abs() < 0.03,
                "{name} {}: time/spectral r.m.s. {:.4}",
                o.name,
                ratio_rms[i]
            );
            if o.weighting.is_some() {
                assert!(
                    (ratio_aw[i] - 1.0).abs() < 0.03,
                    "{name} {}: time/spectral a_w {:.4}",
                    o.name,
                    ratio_aw[i]
                );
            }
        }
    }
}

#[test]
fn ride_on_a_sine_road_equals_the_frequency_response_for_every_built_in_model() {
    use num_complex::Complex64;
    use ridelab::dynamics::{StateSpace, freqresp};
    // Steady state on z = a·sin(2πx/λ) on both wheel paths: output amplitude = a·|Σᵢ Hᵢ(f)·e^{−j2πfτᵢ}|,
    // τᵢ the wheel-base delay, f = v/λ. Both paths carry the same sine, so "centre" wheels see it too.
    for (name, _) in ridelab::vehicle::BUILT_IN {
        let v = common::built_in(name);
        let ss = StateSpace::from_assembly(&v.assemble().unwrap()).unwrap();
        let (speed_kmh, lambda, a) = (54.0, 6.0, 0.01); // f = 15 m/s / 6 m = 2.5 Hz
        let vel = speed_kmh / 3.6;
        let dx = lambda / 600.0;
        let n = (900.0 / dx) as usize;
        let z: Vec<f64> = (0..n)
            .map(|i| a * (2.0 * std::f64::consts::PI * i as f64 * dx / lambda).sin())
            .collect();
        let p = Profile::pair(0.0, dx, z.clone(), z).unwrap();
        // The frequency response is the linear model's: a model with nonlinear elements
        // (full-car-8dof-kumar) runs its linear one here.
        let ride = run(&Request::new(&v, &p, speed_kmh).record(Record::Series).linear(true)).unwrap();
        let series = ride.series.as_ref().unwrap().outputs.clone();
        let f = vel / lambda;
        let h = freqresp(&ss, f).unwrap();
        let front = v.wheels.iter().map(|w| w.x_m).fold(f64::NEG_INFINITY, f64::max);
        for (o, s) in series.iter().enumerate() {
            let g: Complex64 = (0..v.wheels.len())
                .map(|i| {
                    h[(o, i)]
                        * Complex64::from_polar(1.0, -2.0 * std::f64::consts::PI * f * (front - v.wheels[i].x_m) / vel)
                })
                .sum();
            let want = a * g.norm();
            // The last 20 s: transients of the start have decayed (slowest mode ~e^{-0.4 t}).
            let tail = &s[s.len() - 20_000..];
            let got = tail.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
            assert!(
                (got / want - 1.0).abs() < 2e-3,
                "{name} {}: amplitude {got:.6e}, |H|·a {want:.6e}",
                ride.outputs[o].name
            );
        }
    }
}

#[test]
fn segments_partition_the_ride_and_read_zero_before_the_roughness() {
    // 200 m flat, then 400 m of class C: the segments' weighted mean squares, weighted by their
    // step counts, add up to the whole ride's time-domain a_w²; segments the wheel base has not
    // yet left the flat for read exactly zero.
    let v = common::built_in("planar-12dof-iso5982");
    let (c, _) = generate(&RoadSpec::class('C', 400.0, 0.05, 2, 3).unwrap()).unwrap();
    let mut left = vec![0.0; 4000];
    left.extend(c.left_m.iter().map(|z| z - c.left_m[0]));
    let mut right = vec![0.0; 4000];
    right.extend(
        c.right_m
            .as_ref()
            .unwrap()
            .iter()
            .map(|z| z - c.right_m.as_ref().unwrap()[0]),
    );
    let p = Profile::pair(0.0, 0.05, left, right).unwrap();
    let r = run(&Request::new(&v, &p, 72.0).segments(100.0)).unwrap();
    assert_eq!(r.segments.len(), 6);
    assert_eq!((r.segments[0].start_m, r.segments[5].end_m), (0.0, p.length_m()));
    // The wheel base is 2.4 m: half of it is not covered at either end.
    assert!(
        (r.segments[0].covered_m - 98.8).abs() < 0.03,
        "{}",
        r.segments[0].covered_m
    );
    assert!((r.segments[2].covered_m - 100.0).abs() < 0.03);
    for s in &r.segments[..1] {
        assert!(
            s.seats.iter().all(|v| v.aw_m_s2 == 0.0) && s.tyres.iter().all(|v| v.dynamic_force_std_n == 0.0),
            "{s:?}"
        );
    }
    let step = 72.0 / 3.6 * 1e-3;
    for (seat, result) in r.seats.iter().enumerate() {
        let total_steps: f64 = r.segments.iter().map(|s| s.covered_m / step).sum();
        let mean_square: f64 = r
            .segments
            .iter()
            .map(|s| s.seats[seat].aw_m_s2.powi(2) * s.covered_m / step)
            .sum::<f64>()
            / total_steps;
        let aw = result.comfort.aw_time_m_s2;
        assert!(
            (mean_square.sqrt() - aw).abs() < 1e-6 * aw,
            "{} vs {aw}",
            mean_square.sqrt()
        );
        assert!(r.segments[2..].iter().all(|s| s.seats[seat].aw_m_s2 > 0.1 * aw));
    }
    assert!(
        run(&Request::new(&v, &p, 72.0).segments(0.0))
            .unwrap_err()
            .to_string()
            .contains("segment length")
    );
}

#[test]
fn axle_forces_sum_their_wheels_and_working_space_spans_the_deflection() {
    let (p, _) = generate(&RoadSpec::class('C', 300.0, 0.05, 2, 6).unwrap()).unwrap();
    // One wheel per axle: the axle is the wheel.
    let planar = common::built_in("planar-12dof-iso5982");
    let r = run(&Request::new(&planar, &p, 80.0).contact(Contact::Point)).unwrap();
    for (a, t) in r.axles.iter().zip(&r.tyres) {
        assert_eq!(a.wheels, std::slice::from_ref(&t.wheel));
        assert!((a.dynamic_force_std_n - t.dynamic_force_std_n).abs() < 1e-9 * t.dynamic_force_std_n);
    }
    // Two wheels per axle: static loads add; the dynamic σ lies between |σL − σR| and σL + σR.
    let car = common::built_in("full-car-8dof-sapienza");
    let r = run(&Request::new(&car, &p, 80.0).contact(Contact::Point)).unwrap();
    assert_eq!(r.axles.len(), 2);
    for a in &r.axles {
        let members: Vec<_> = r.tyres.iter().filter(|t| a.wheels.contains(&t.wheel)).collect();
        assert_eq!(members.len(), 2);
        let sum: f64 = members.iter().map(|t| t.static_force_n).sum();
        assert!((a.static_force_n - sum).abs() < 1e-9 * sum);
        let (s0, s1) = (members[0].dynamic_force_std_n, members[1].dynamic_force_std_n);
        assert!(a.dynamic_force_std_n <= s0 + s1 && a.dynamic_force_std_n >= (s0 - s1).abs());
    }
    assert_eq!(r.working_space.len(), 4);
    for w in &r.working_space {
        let o = r.outputs.iter().find(|o| o.name == w.output).unwrap();
        assert!(w.max_m > 0.0 && w.min_m < 0.0 && (w.travel_m - (w.max_m - w.min_m)).abs() < 1e-15);
        assert!(
            (o.peak - w.max_m.max(-w.min_m)).abs() < 1e-15,
            "peak equals the larger excursion"
        );
    }
}

/// The test quarter car with `lift_off = true` on its tyre.
fn lift_off_quarter_car() -> ridelab::vehicle::Vehicle {
    let text = common::QUARTER_CAR.replacen("stiffness_n_m = \"kt\"", "stiffness_n_m = \"kt\"\nlift_off = true", 1);
    common::from_text(&text).0
}

#[test]
fn a_tyre_with_lift_off_leaves_the_road_over_a_step_and_never_pulls() {
    let v = lift_off_quarter_car();
    // A 10 cm step up at 10 m, at 60 km/h.
    let road = Profile::single(0.0, 0.05, (0..801).map(|i| if i >= 200 { 0.1 } else { 0.0 }).collect()).unwrap();
    let request = Request::new(&v, &road, 60.0).record(Record::Series);
    let nl = run(&request).unwrap();
    let lin = run(&request.linear(true)).unwrap();
    let (t, tl) = (&nl.tyres[0], &lin.tyres[0]);
    let c = t.contact.as_ref().expect("contact results of a lift_off tyre");
    eprintln!(
        "nonlinear: airborne {:.4} s, {} lift-offs, longest flight {:.4} s, min total force {:.3} N; linear: min total \
         force {:.1} N, lost contact {}",
        c.airborne_s, c.lift_offs, c.longest_flight_s, t.min_total_force_n, tl.min_total_force_n, tl.lost_contact
    );
    assert!(
        nl.warnings.iter().any(|w| w.contains("the nonlinear model ran")),
        "{:?}",
        nl.warnings
    );
    assert!(
        lin.warnings.iter().any(|w| w.contains("the linear model ran")),
        "{:?}",
        lin.warnings
    );
    assert!(
        c.airborne_s > 0.0 && c.lift_offs >= 1 && c.longest_flight_s > 0.0,
        "{c:?}"
    );
    assert!(c.longest_flight_s <= c.airborne_s);
    assert!(tl.lost_contact && tl.contact.is_none());
    // Never pulls: the total force (static + dynamic) at every sample is ≥ 0 up to round-off.
    let series = nl.series.as_ref().unwrap();
    let i = nl.outputs.iter().position(|o| o.name == "tyre_force").unwrap();
    let worst = series.outputs[i]
        .iter()
        .map(|f| t.static_force_n + f)
        .fold(f64::INFINITY, f64::min);
    assert!(worst >= -1e-6 * t.static_force_n, "total tyre force down to {worst} N");
    // Lost contact for a lift-off tyre: it left the road.
    assert!(t.lost_contact, "{t:?}");
}

#[test]
fn the_kumar_car_run_linear_is_the_source_s_linear_model_bit_for_bit() {
    // full-car-8dof-kumar's nonlinear elements hold the source's linear values: its bilinear
    // dampers' mean is the source's damping, its tyres in contact and its stops open are the
    // source's tyres and nothing. `--linear` must therefore be the source's model exactly.
    let text = ridelab::vehicle::BUILT_IN
        .iter()
        .find(|(n, _)| *n == "full-car-8dof-kumar")
        .unwrap()
        .1;
    let source = text
        .replace(
            "damping_n_s_m = { compression = \"front_c_compression\", rebound = \"front_c_rebound\" }",
            "damping_n_s_m = 2460.0",
        )
        .replace(
            "damping_n_s_m = { compression = \"rear_c_compression\", rebound = \"rear_c_rebound\" }",
            "damping_n_s_m = 2281.0",
        )
        .lines()
        .filter(|l| !l.starts_with("stops = ") && *l != "lift_off = true")
        .collect::<Vec<_>>()
        .join("\n");
    let (linear, nonlinear) = (common::from_text(&source).0, common::built_in("full-car-8dof-kumar"));
    assert!(!linear.is_nonlinear() && nonlinear.is_nonlinear());
    let road = ridelab::road::events::Event::parse("half-sine:0.05,1.0").unwrap();
    for speed in [10.0, 40.0, 80.0] {
        let profile =
            ridelab::ride::event_profile(&road, &nonlinear, &ridelab::ride::RideSettings::at_speed(speed)).unwrap();
        let a = run(&Request::new(&linear, &profile, speed).record(Record::Series)).unwrap();
        let b = run(&Request::new(&nonlinear, &profile, speed)
            .record(Record::Series)
            .linear(true))
        .unwrap();
        assert_eq!(a.series.unwrap().outputs, b.series.unwrap().outputs, "{speed} km/h");
        assert!(!b.nonlinear);
    }
}

#[test]
fn the_sapienza_car_with_stops_run_linear_is_the_built_in_model_bit_for_bit() {
    // docs/examples/full-car-8dof-sapienza-stops.toml adds lift-off tyres and stops to the
    // built-in car and changes no linear value: run linear over hump course A it is the built-in
    // model exactly, at each speed's parameter set.
    let text = include_str!("../../../../docs/examples/full-car-8dof-sapienza-stops.toml");
    let stops = ridelab::vehicle::ModelDoc::parse(text, ridelab::error::Origin::Text).unwrap();
    let built_in = ridelab::vehicle::load("full-car-8dof-sapienza").unwrap();
    let course = include_str!("../../../../courses/sapienza-a.toml");
    let road = ridelab::road::course::render(
        &ridelab::road::course::parse_course(course, "sapienza-a.toml").unwrap(),
        "sapienza-a.toml",
    )
    .unwrap();
    for speed in [20.0, 60.0, 70.0] {
        let at = ridelab::vehicle::SetChoice::Auto { speed_kmh: speed };
        let (a, b) = (built_in.resolve(&at).unwrap(), stops.resolve(&at).unwrap());
        assert!(b.is_nonlinear() && !a.is_nonlinear());
        let a = run(&Request::new(&a, &road, speed).record(Record::Series)).unwrap();
        let b = run(&Request::new(&b, &road, speed).record(Record::Series).linear(true)).unwrap();
        assert_eq!(a.set, b.set);
        assert_eq!(a.series.unwrap().outputs, b.series.unwrap().outputs, "{speed} km/h");
    }
}

#[test]
fn the_12dof_car_with_stops_run_linear_is_the_built_in_model_bit_for_bit() {
    // docs/examples/planar-12dof-iso5982-stops.toml, the same for the 12-DOF car in a pothole;
    // run nonlinear, its wheels leave the road there at 40 km/h.
    let text = include_str!("../../../../docs/examples/planar-12dof-iso5982-stops.toml");
    let (stops, built_in) = (common::from_text(text).0, common::built_in("planar-12dof-iso5982"));
    assert!(stops.is_nonlinear() && !built_in.is_nonlinear());
    let pothole = ridelab::road::events::Event::parse("pothole:0.08,0.6").unwrap();
    let profile = ridelab::ride::event_profile(&pothole, &stops, &ridelab::ride::RideSettings::at_speed(40.0)).unwrap();
    let a = run(&Request::new(&built_in, &profile, 40.0).record(Record::Series)).unwrap();
    let b = run(&Request::new(&stops, &profile, 40.0).record(Record::Series).linear(true)).unwrap();
    assert_eq!(a.series.unwrap().outputs, b.series.unwrap().outputs);
    let c = run(&Request::new(&stops, &profile, 40.0)).unwrap();
    let lift_offs: usize = c.tyres.iter().map(|t| t.contact.as_ref().unwrap().lift_offs).sum();
    assert!(c.nonlinear && lift_offs > 0, "{lift_offs} lift-offs");
}

#[test]
fn every_built_in_model_with_idle_nonlinear_elements_rides_as_its_linear_model() {
    // Every built-in model with lift-off tyres and stops 0.3 m away (full-car-8dof-kumar with
    // its own lift-off tyres and 60/80 mm stops, its dampers' two rates set equal, to their mean)
    // over a 5 mm bump: nothing leaves its linear range, so the nonlinear ride stays on its
    // linear path (`dynamics/nonlinear/idle.rs`: the linear recursion with the margins as extra
    // outputs) and is the linear ride to 1e-12 of each output's peak. (How the solver itself
    // rides at rest, against the same path: the unit test of the handover in
    // `ride/nonlinear.rs`; against the dense reference: `the_modal_solver_runs_as_the_dense_reference`.)
    let bump = ridelab::road::events::Event::parse("half-sine:0.005,1.0").unwrap();
    for (name, text) in ridelab::vehicle::BUILT_IN {
        let mut text = text
            .replace("front_c_compression = 1230.0", "front_c_compression = 2460.0")
            .replace("front_c_rebound = 3690.0", "front_c_rebound = 2460.0")
            .replace("rear_c_compression = 1140.5", "rear_c_compression = 2281.0")
            .replace("rear_c_rebound = 3421.5", "rear_c_rebound = 2281.0");
        if !text.contains("lift_off = true") {
            text = text.replace("lower = \"road\"\n", "lower = \"road\"\nlift_off = true\n");
            // A stop on every element that is not a tyre and has a stiffness.
            let mut out = String::new();
            for block in text.split("[[elements]]") {
                if out.is_empty() {
                    out.push_str(block);
                    continue;
                }
                out.push_str("[[elements]]");
                if block.contains("lower = \"road\"") || !block.contains("\nstiffness_n_m = ") {
                    out.push_str(block);
                } else {
                    let end = block.find("\n\n").unwrap_or(block.len());
                    out.push_str(&block[..end]);
                    out.push_str("\nstops = { compression_m = 0.3, rebound_m = 0.3, stiffness_n_m = 1e6 }");
                    out.push_str(&block[end..]);
                }
            }
            text = out;
        }
        let v = common::from_text(&text).0;
        assert!(v.is_nonlinear(), "{name}");
        let settings = ridelab::ride::RideSettings::at_speed(30.0);
        let profile = ridelab::ride::event_profile(&bump, &v, &settings).unwrap();
        let nl = run(&Request::new(&v, &profile, 30.0).record(Record::Series)).unwrap();
        let li = run(&Request::new(&v, &profile, 30.0).record(Record::Series).linear(true)).unwrap();
        assert!(nl.nonlinear && !li.nonlinear, "{name}");
        assert!(
            nl.warnings.iter().any(|w| w.contains(": 0 events, 0 of")),
            "{name}: {:?}",
            nl.warnings
        );
        let (a, b) = (nl.series.unwrap().outputs, li.series.unwrap().outputs);
        let worst = a
            .iter()
            .zip(&b)
            .map(|(x, y)| {
                let scale = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                x.iter().zip(y).fold(0.0f64, |m, (p, q)| m.max((p - q).abs())) / scale
            })
            .fold(0.0f64, f64::max);
        eprintln!("{name}: idle nonlinear against linear, largest difference {worst:.2e} of each output's peak");
        assert!(worst < 1e-12, "{name}: {worst:e}");
    }
}

#[test]
fn every_wheel_gets_tyre_results_whether_or_not_the_model_declares_its_tyre_force() {
    // The quarter car without its tyre-force output, linear and with lift-off, over the step:
    // the same tyre results as with the output, and the output list is the model's.
    let road = Profile::single(0.0, 0.05, (0..801).map(|i| if i >= 200 { 0.1 } else { 0.0 }).collect()).unwrap();
    let strip = |text: &str| {
        let start = text
            .find("[[outputs]]\nname = \"tyre_force\"")
            .expect("the quarter car's tyre output");
        let end = text[start + 1..]
            .find("[[outputs]]")
            .map_or(text.len(), |e| start + 1 + e);
        format!("{}{}", &text[..start], &text[end..])
    };
    let lift = common::QUARTER_CAR.replacen("stiffness_n_m = \"kt\"", "stiffness_n_m = \"kt\"\nlift_off = true", 1);
    for text in [common::QUARTER_CAR.to_string(), lift] {
        let with = common::from_text(&text).0;
        let without = common::from_text(&strip(&text)).0;
        assert_eq!(without.outputs.len() + 1, with.outputs.len());
        let a = run(&Request::new(&with, &road, 60.0).record(Record::Series)).unwrap();
        let b = run(&Request::new(&without, &road, 60.0).record(Record::Series)).unwrap();
        let (ta, tb) = (&a.tyres[0], &b.tyres[0]);
        assert_eq!(ta.output.as_deref(), Some("tyre_force"));
        assert_eq!(tb.output, None);
        assert_eq!(b.outputs.len(), without.outputs.len());
        assert_eq!(b.series.as_ref().unwrap().outputs.len(), without.outputs.len());
        for (x, y) in [
            (ta.dynamic_force_std_n, tb.dynamic_force_std_n),
            (ta.min_total_force_n, tb.min_total_force_n),
        ] {
            assert!((x - y).abs() <= 1e-12 * ta.static_force_n, "{ta:?} vs {tb:?}");
        }
        assert_eq!((ta.lost_contact, &ta.contact), (tb.lost_contact, &tb.contact));
        let force = &a.series.as_ref().unwrap().outputs[a.outputs.iter().position(|o| o.name == "tyre_force").unwrap()];
        assert_eq!(&a.series.as_ref().unwrap().tyre_forces_n[0], force);
        let hidden = &b.series.as_ref().unwrap().tyre_forces_n[0];
        let worst = force.iter().zip(hidden).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        assert!(worst <= 1e-9 * ta.static_force_n, "{worst} N");
    }
}

#[test]
fn a_lift_off_tyre_that_stays_on_the_road_rides_as_the_linear_model() {
    let v = lift_off_quarter_car();
    let (p, _) = generate(&RoadSpec::class('A', 200.0, 0.05, 1, 3).unwrap()).unwrap();
    let request = Request::new(&v, &p, 60.0).record(Record::Series);
    let nl = run(&request).unwrap();
    let lin = run(&request.linear(true)).unwrap();
    let c = nl.tyres[0].contact.as_ref().unwrap();
    assert_eq!((c.airborne_s, c.lift_offs), (0.0, 0));
    let worst = nl
        .series
        .as_ref()
        .unwrap()
        .outputs
        .iter()
        .zip(&lin.series.as_ref().unwrap().outputs)
        .map(|(a, b)| {
            let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs() / scale))
        })
        .fold(0.0, f64::max);
    eprintln!("lift-off tyre in contact: nonlinear vs linear outputs {worst:.1e} relative");
    assert!(worst <= 1e-12, "{worst}");
}

#[test]
fn with_stops_and_an_asymmetric_damper_the_outputs_carry_the_element_laws() {
    // The suspension's force output is its true law (spring, bilinear damper, stops) of its
    // deflection and rate, and the body, hanging on the suspension alone, accelerates by it.
    let text = common::QUARTER_CAR
        .replacen(
            "damping_n_s_m = \"cs\"",
            "damping_n_s_m = { compression = 500.0, rebound = 1500.0 }\n\
             stops = { compression_m = 0.02, rebound_m = 0.03, stiffness_n_m = 2e5, damping_n_s_m = 300.0 }",
            1,
        )
        .replacen(
            "[[outputs]]\nname = \"tyre_force\"",
            "[[outputs]]\nname = \"suspension_force\"\nquantity = \"force\"\nelement = \"suspension\"\n\n\
             [[outputs]]\nname = \"body_velocity\"\nquantity = \"velocity\"\npoint = \"body\"\n\n\
             [[outputs]]\nname = \"wheel_velocity\"\nquantity = \"velocity\"\npoint = \"wheel\"\n\n\
             [[outputs]]\nname = \"tyre_force\"",
            1,
        );
    let v = common::from_text(&text).0;
    let road = Profile::single(0.0, 0.05, (0..801).map(|i| if i >= 200 { 0.08 } else { 0.0 }).collect()).unwrap();
    let r = run(&Request::new(&v, &road, 40.0).record(Record::Series)).unwrap();
    assert!(
        r.warnings.iter().any(|w| w.contains("the nonlinear model ran")),
        "{:?}",
        r.warnings
    );
    let s = &r.series.as_ref().unwrap().outputs;
    let idx = |n: &str| r.outputs.iter().position(|o| o.name == n).unwrap();
    let series = |n: &str| &s[idx(n)];
    let (acc, force, defl) = (
        series("body_acceleration"),
        series("suspension_force"),
        series("suspension_deflection"),
    );
    let (vb, vw) = (series("body_velocity"), series("wheel_velocity"));
    // Both stops are reached.
    assert!(defl.iter().any(|d| *d > 0.02) && defl.iter().any(|d| *d < -0.03));
    let law = |d: f64, rate: f64| {
        let damper = if rate >= 0.0 { 500.0 } else { 1500.0 } * rate;
        let stop = |p: f64, pdot: f64| {
            if p > 0.0 {
                (2e5 * p + 300.0 * pdot).max(0.0)
            } else {
                0.0
            }
        };
        16000.0 * d + damper + stop(d - 0.02, rate) - stop(-d - 0.03, -rate)
    };
    let scale = force.iter().fold(0.0f64, |a, f| a.max(f.abs()));
    let (mut worst_law, mut worst_newton) = (0.0f64, 0.0f64);
    for k in 0..force.len() {
        // Compression rate: wheel up minus body up.
        worst_law = worst_law.max((force[k] - law(defl[k], vw[k] - vb[k])).abs());
        worst_newton = worst_newton.max((250.0 * acc[k] - force[k]).abs());
    }
    eprintln!(
        "stops: peak suspension force {scale:.0} N; force output vs its law {:.1e}, m·a vs force {:.1e} relative",
        worst_law / scale,
        worst_newton / scale
    );
    assert!(worst_law <= 1e-9 * scale && worst_newton <= 1e-9 * scale);
    // The stop and damper results are the extremes of those laws on the grid, and a stop's
    // time engaged is the grid's to within a step per engagement (the events are located
    // between samples).
    let n = force.len();
    let rate = |k: usize| vw[k] - vb[k];
    let stop_force = |p: f64, pdot: f64| {
        if p > 0.0 {
            (2e5 * p + 300.0 * pdot).max(0.0)
        } else {
            0.0
        }
    };
    let largest = |f: &dyn Fn(usize) -> f64| (0..n).map(f).fold(0.0f64, f64::max);
    let bump = |k: usize| stop_force(defl[k] - 0.02, rate(k));
    let rebound = |k: usize| stop_force(-defl[k] - 0.03, -rate(k));
    assert_eq!(r.stops.len(), 2, "{:?}", r.stops);
    let dt = r.dt_s;
    for (st, grid, side) in [
        (&r.stops[0], &bump as &dyn Fn(usize) -> f64, "compression"),
        (&r.stops[1], &rebound as &dyn Fn(usize) -> f64, "rebound"),
    ] {
        assert_eq!((st.element.as_str(), st.side), ("suspension", side));
        assert!(st.engagements >= 1, "{st:?}");
        assert!((st.peak_force_n - largest(grid)).abs() <= 1e-9 * scale, "{st:?}");
        let on_s = (0..n).filter(|&k| grid(k) > 0.0).count() as f64 * dt;
        assert!(
            (st.engaged_s - on_s).abs() <= 2.0 * dt * st.engagements as f64,
            "{st:?}: {on_s} s on the grid"
        );
    }
    let d = &r.dampers[0];
    let compression = largest(&|k| 500.0 * rate(k).max(0.0));
    let extension = largest(&|k| -1500.0 * rate(k).min(0.0));
    assert!(
        (d.peak_compression_force_n - compression).abs() <= 1e-9 * scale
            && (d.peak_rebound_force_n - extension).abs() <= 1e-9 * scale,
        "{d:?}: {compression} N, {extension} N"
    );
    // The recorded stop forces are the same laws on the grid.
    let kept = &r.series.as_ref().unwrap().stop_forces_n;
    assert_eq!(kept.len(), 2);
    for (series, grid) in kept.iter().zip([&bump as &dyn Fn(usize) -> f64, &rebound]) {
        let worst = (0..n).map(|k| (series[k] - grid(k)).abs()).fold(0.0, f64::max);
        assert!(worst <= 1e-9 * scale, "recorded stop force off its law by {worst} N");
    }
    // The report draws the tyre force with its zero line and the stop forces, and tabulates the
    // stops and dampers.
    let html = ridelab::report::html::ride_report(&ridelab::report::html::RideReport {
        vehicle_name: "quarter",
        road_name: "step",
        vehicle: &v,
        profile: &road,
        runs: std::slice::from_ref(&r),
    })
    .unwrap();
    for shown in [
        "Tyre forces and stop contacts",
        "0: lift-off",
        "stop forces along the road",
        "suspension compression stop",
        "<summary>Stops — 2 rows</summary>",
        "<summary>Dampers — 1 row</summary>",
        "suspension compression stop engaged",
    ] {
        assert!(html.contains(shown), "the report lacks {shown:?}");
    }
    let json = serde_json::to_value(&r).unwrap();
    assert_eq!(json["stops"][0]["side"], "compression");
    assert!(json["dampers"][0]["peak_rebound_force_n"].as_f64().unwrap() > 0.0);
}

fn json<T: serde::Serialize>(x: &T) -> String {
    serde_json::to_string(x).unwrap()
}

#[test]
fn streamed_seats_are_the_sections_of_the_recorded_signal_and_the_exact_method_is_the_whole_record_s() {
    // The streamed seats against the whole-record evaluation of the same signal (the slow path,
    // checked against ISO 2631-1's tables in `comfort.rs`), and the sections' a_w against the
    // exact frequency-domain weighting (an independent method); the axle's σ against a two-pass
    // σ of the recorded forces.
    use ridelab::comfort::{AwMethod, Options, evaluate_weighted};
    let v = common::built_in("planar-12dof-iso5982");
    let (p, _) = generate(&RoadSpec::class('C', 300.0, 0.05, 2, 11).unwrap()).unwrap();
    let ask = Request::new(&v, &p, 80.0).contact(Contact::Point);
    let streamed = run(&ask).unwrap();
    let recorded = run(&ask.record(Record::Series)).unwrap();
    let exact = run(&ask.aw_method(AwMethod::Exact)).unwrap();
    // Recording changes nothing that is reported.
    assert_eq!(json(&streamed.seats), json(&recorded.seats));
    assert_eq!(json(&streamed.axles), json(&exact.axles));
    assert_eq!(json(&streamed.tyres), json(&exact.tyres));
    let series = recorded.series.as_ref().unwrap();
    let seat_outputs: Vec<usize> = (0..v.outputs.len())
        .filter(|&i| v.outputs[i].weighting.is_some())
        .collect();
    assert_eq!(seat_outputs.len(), streamed.seats.len());
    for (((s, x), &i), kept) in streamed
        .seats
        .iter()
        .zip(&exact.seats)
        .zip(&seat_outputs)
        .zip(&series.weighted_seats_m_s2)
    {
        let w = v.outputs[i].weighting.unwrap();
        let (whole, weighted) = evaluate_weighted(&series.outputs[i], 1.0 / series.dt_s, &Options::new(w)).unwrap();
        let (s, x) = (&s.comfort, &x.comfort);
        assert_eq!((s.aw_method, x.aw_method), (AwMethod::Sections, AwMethod::Exact));
        assert_eq!(kept, &weighted, "{}: the kept weighted signal", v.outputs[i].name);
        // Streamed: the sections' a_w and every time-domain quantity of the whole record, bit for
        // bit; exact: the whole record's evaluation, bit for bit.
        assert_eq!(s.aw_m_s2.to_bits(), whole.aw_time_m_s2.to_bits());
        assert_eq!(x.aw_m_s2.to_bits(), whole.aw_m_s2.to_bits());
        assert_eq!(x.aw_band_m_s2, whole.aw_band_m_s2);
        assert_eq!(s.aw_band_m_s2, None);
        for (a, b) in [
            (s.vdv_m_s175, x.vdv_m_s175),
            (s.mtvv_m_s2, x.mtvv_m_s2),
            (s.mtvv_exp_m_s2, x.mtvv_exp_m_s2),
            (s.peak_m_s2, x.peak_m_s2),
        ] {
            assert_eq!(a.to_bits(), b.to_bits());
        }
        let rel = (s.aw_m_s2 / x.aw_m_s2 - 1.0).abs();
        assert!(
            rel < 1e-4,
            "{}: sections {} exact {}: {rel:e}",
            v.outputs[i].name,
            s.aw_m_s2,
            x.aw_m_s2
        );
    }
    // An axle's σ, summed as the ride goes, against the two-pass σ of its recorded tyre forces.
    for (a, f) in streamed.axles.iter().zip(&series.tyre_forces_n) {
        let n = f.len() as f64;
        let mean = f.iter().sum::<f64>() / n;
        let two_pass = (f.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt();
        assert!(
            (a.dynamic_force_std_n / two_pass - 1.0).abs() < 1e-12,
            "{} {two_pass}",
            a.dynamic_force_std_n
        );
    }
}

#[test]
fn a_streamed_seat_weights_its_mean_as_motion_where_the_whole_record_removes_it() {
    // A regression guard on the choice (not an oracle): the ride's seat is the stream of its
    // recorded signal with the mean kept, and the exact evaluation removed it.
    use ridelab::comfort::{AwMethod, Options, Stream};
    // A 5 % grade: the car rises at 1 m/s after the lead-in, so its seats' mean acceleration is
    // about 1 m/s over the ride's 10 s, above the 0.01 m/s² offset the exact evaluation removes.
    let v = common::built_in("planar-12dof-iso5982");
    let z: Vec<f64> = (0..4001).map(|k| 0.05 * 0.05 * k as f64).collect();
    let ramp = Profile::pair(0.0, 0.05, z.clone(), z).unwrap();
    let ask = Request::new(&v, &ramp, 72.0).record(Record::Series);
    let streamed = run(&ask).unwrap();
    let exact = run(&ask.aw_method(AwMethod::Exact)).unwrap();
    let series = streamed.series.as_ref().unwrap();
    let seat_outputs: Vec<usize> = (0..v.outputs.len())
        .filter(|&i| v.outputs[i].weighting.is_some())
        .collect();
    for ((s, x), &i) in streamed.seats.iter().zip(&exact.seats).zip(&seat_outputs) {
        let signal = &series.outputs[i];
        let mean = signal.iter().sum::<f64>() / signal.len() as f64;
        assert!(mean.abs() > 0.01, "{}: mean {mean}", s.name);
        let mut stream = Stream::new(1.0 / series.dt_s, &Options::new(v.outputs[i].weighting.unwrap()), false).unwrap();
        signal.iter().for_each(|&a| stream.push(a));
        assert!(stream.offset_m_s2().is_some());
        let (as_is, _) = stream.finish_with_mean().unwrap();
        assert_eq!(s.comfort.aw_m_s2.to_bits(), as_is.aw_m_s2.to_bits(), "{}", s.name);
        assert!(s.comfort.warnings.iter().all(|w| !w.contains("offset")));
        assert!(x.comfort.warnings.iter().any(|w| w.contains("steady offset")));
        // The exact evaluation removed the mean and weighted the step it leaves at the start.
        assert!(s.comfort.aw_m_s2 != x.comfort.aw_m_s2);
    }
}
