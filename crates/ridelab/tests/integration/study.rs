//! Studies: a sweep's point equals the single ride at the same parameters; the optimiser finds the
//! closed-form optimum damping of a quarter car; calibration recovers known parameters and
//! reports what the data cannot identify.

use ridelab::dynamics::spectral::spectral_response;
use ridelab::ride::{Record, Request};
use ridelab::road::contact::Contact;
use ridelab::road::synth::RoadSpec;
use ridelab::study::metrics::{pick, ride_metrics};
use ridelab::study::optimise::{Constraint, OptimiseOptions, optimise};
use ridelab::study::sweep::{SweepPlan, run_sweep, sweep_table};
use ridelab::study::{Bound, ParamRange};
use ridelab::vehicle::{ModelDoc, SetChoice};

use crate::common::QUARTER_CAR;

/// The shared quarter car (`tests/data/quarter-car.toml`): body 250 kg, wheel 35 kg, suspension
/// `ks`, `cs`, tyre `kt` without damping.
fn quarter() -> ModelDoc {
    ModelDoc::parse(QUARTER_CAR, ridelab::error::Origin::Text).unwrap()
}

/// The sweep of `grid` × `speeds_kmh` on one road, point contact, base parameters, 1 ms.
fn sweep_on(
    doc: &ModelDoc,
    grid: &[ParamRange],
    speeds_kmh: &[f64],
    road: &ridelab::road::Profile,
) -> Vec<ridelab::study::sweep::SweepRun> {
    let set = |_: f64| SetChoice::Base;
    let road_for = |_: &ridelab::vehicle::Vehicle, _: f64| Ok(road.clone());
    let plan = SweepPlan {
        doc,
        set: &set,
        grid,
        speeds_kmh,
        contacts: &[Contact::Point],
        road: &road_for,
        dt_s: 1e-3,
        aw_method: ridelab::comfort::AwMethod::Sections,
    };
    run_sweep(&plan, &|| {}).unwrap()
}

/// The quarter car with a parameter `spare` that nothing uses: the point of the calibration
/// test, which must report that the data cannot identify it.
fn quarter_with_spare() -> ModelDoc {
    let text = QUARTER_CAR.replacen("kt = 160000.0\n", "kt = 160000.0\nspare = 1.0\n", 1);
    assert!(text.contains("spare = 1.0"), "the fixture no longer sets kt = 160000.0");
    ModelDoc::parse(&text, ridelab::error::Origin::Text).unwrap()
}

#[test]
fn a_sweep_point_equals_the_single_ride() {
    let doc = quarter();
    let grid = [
        ParamRange::parse("ks=10000:20000:5000").unwrap(),
        ParamRange::parse("cs=800,1600").unwrap(),
    ];
    assert_eq!(grid[0].values, [10000.0, 15000.0, 20000.0]);
    let (road, _) = ridelab::road::synth::generate(&RoadSpec::class('C', 200.0, 0.05, 1, 4).unwrap()).unwrap();
    let runs = sweep_on(&doc, &grid, &[50.0, 80.0], &road);
    assert_eq!(runs.len(), 12);
    let table = sweep_table(&grid, &runs);
    assert_eq!(table.rows().unwrap(), 12);
    // Row 7: ks = 15 000, cs = 1 600 at 80 km/h (grid row-major, speeds inside).
    let run = &runs[7];
    assert_eq!(
        (run.params.as_slice(), run.speed_kmh),
        ([15000.0, 1600.0].as_slice(), 80.0)
    );
    let v = doc
        .resolve_with(&SetChoice::Base, &[("ks".into(), 15000.0), ("cs".into(), 1600.0)])
        .unwrap();
    let single = ridelab::ride::run(&Request::new(&v, &road, 80.0)).unwrap();
    let m = ride_metrics(&single);
    for name in ["body_acceleration.rms", "wheel.dynamic_force_std_n", "tyre_force.peak"] {
        assert_eq!(pick(&run.metrics, name).unwrap(), pick(&m, name).unwrap(), "{name}");
    }
    // mode metrics are there too, and unknown parameters are refused by name.
    assert!(pick(&run.metrics, "mode1_hz").unwrap() > 0.5);
    let e = doc
        .resolve_with(&SetChoice::Base, &[("kz".into(), 1.0)])
        .unwrap_err()
        .to_string();
    assert!(e.contains("parameter 'kz'") && e.contains("ks"), "{e}");
    for (bad, msg) in [
        ("ks", "NAME=LO"),
        ("ks=1:0:1", "LO ≤ HI"),
        ("ks=a,b", "not a number"),
        ("ks=1:2", "LO:HI:STEP"),
    ] {
        let e = ParamRange::parse(bad).unwrap_err().to_string();
        assert!(e.contains(msg), "{bad}: {e}");
    }
}

#[test]
fn a_sweep_of_a_stop_clearance_runs_the_nonlinear_model_and_names_its_results() {
    // The quarter car with a lift-off tyre, a bump stop whose clearance is a parameter and a
    // bilinear damper, over a 6 cm step at 40 km/h: each sweep point is the single nonlinear
    // ride at that clearance, and its stop, contact and damper results are metrics.
    let text = QUARTER_CAR
        .replacen("kt = 160000.0\n", "kt = 160000.0\nbump = 0.02\n", 1)
        .replacen("stiffness_n_m = \"kt\"", "stiffness_n_m = \"kt\"\nlift_off = true", 1)
        .replacen(
            "damping_n_s_m = \"cs\"",
            "damping_n_s_m = { compression = 500.0, rebound = 1500.0 }\n\
             stops = { compression_m = \"bump\", stiffness_n_m = 2e5 }",
            1,
        );
    let doc = ModelDoc::parse(&text, ridelab::error::Origin::Text).unwrap();
    let grid = [ParamRange::parse("bump=0.005,0.01,0.5").unwrap()];
    let road = ridelab::road::Profile::single(
        0.0,
        0.005,
        (0..2001).map(|i| if i >= 400 { 0.06 } else { 0.0 }).collect(),
    )
    .unwrap();
    let runs = sweep_on(&doc, &grid, &[40.0], &road);
    let peaks: Vec<f64> = runs
        .iter()
        .map(|r| pick(&r.metrics, "suspension.compression_stop.peak_force_n").unwrap())
        .collect();
    eprintln!("bump stop peak force at 5, 10, 500 mm clearance: {peaks:?} N");
    assert!(peaks[0] > peaks[1] && peaks[1] > 0.0 && peaks[2] == 0.0, "{peaks:?}");
    for (run, bump) in runs.iter().zip([0.005, 0.01, 0.5]) {
        let v = doc.resolve_with(&SetChoice::Base, &[("bump".into(), bump)]).unwrap();
        let single = ridelab::ride::run(&Request::new(&v, &road, 40.0)).unwrap();
        assert!(single.nonlinear);
        // The sweep's metrics: the ride's, then the model's natural frequencies.
        let of_ride = ride_metrics(&single);
        assert_eq!(run.metrics[..of_ride.len()], of_ride, "{bump} m");
        for name in [
            "wheel.lift_offs",
            "wheel.airborne_s",
            "suspension.peak_rebound_force_n",
            "suspension.compression_stop.engaged_s",
        ] {
            pick(&run.metrics, name).unwrap();
        }
    }
}

/// Body acceleration variance of the quarter car on a road of white velocity spectrum (ISO 8608
/// waviness 2): σ² = π²·Gd(n₀)·n₀²·V·(c²·kt + ks²·(ms + mu)) / (c·ms²), from the H₂ norm of its
/// transfer function (Lyapunov equation solved symbolically); minimum at c* = ks·√((ms+mu)/kt).
fn closed_form_sigma(gd: f64, v: f64, c: f64) -> f64 {
    let (ms, mu, ks, kt) = (250.0, 35.0, 16000.0, 160000.0); // tests/data/quarter-car.toml
    let n0: f64 = 0.1;
    (std::f64::consts::PI.powi(2) * gd * n0 * n0 * v * (c * c * kt + ks * ks * (ms + mu)) / (c * ms * ms)).sqrt()
}

#[test]
fn the_optimiser_finds_the_closed_form_optimum_damping() {
    let doc = quarter();
    let mut road = RoadSpec::class('B', 1000.0, 0.05, 1, 0).unwrap();
    road.band = (1e-4, 1e3);
    // A centre wheel path is the mean of the two tracks of an isotropic road; with (almost) no
    // track width they coincide and the input is the single-track ISO 8608 road of the oracle.
    road.track_width_m = 1e-9;
    let speed_kmh = 72.0;
    let evaluate = |p: &[f64]| -> Result<Vec<(String, f64)>, ridelab::Error> {
        let v = doc.resolve_with(&SetChoice::Base, &[("cs".into(), p[0])])?;
        let r = spectral_response(&v, &road, speed_kmh, 6000)?;
        Ok(v.outputs
            .iter()
            .zip(&r.rms)
            .map(|(o, x)| (format!("{}.rms", o.name), *x))
            .collect())
    };
    // The spectral prediction agrees with the closed form (checks the oracle's scaling).
    let sigma = pick(&evaluate(&[1000.0]).unwrap(), "body_acceleration.rms").unwrap();
    let want = closed_form_sigma(road.gd_n0_m3, speed_kmh / 3.6, 1000.0);
    assert!((sigma / want - 1.0).abs() < 2e-3, "{sigma} vs {want}");
    let c_opt = 16000.0 * ((250.0_f64 + 35.0) / 160000.0).sqrt();
    let bounds = [Bound::parse("cs=100:20000").unwrap()];
    let o = optimise(
        &bounds,
        &[3000.0],
        &evaluate,
        "body_acceleration.rms",
        &[],
        OptimiseOptions::default(),
    )
    .unwrap();
    assert!((o.params[0] / c_opt - 1.0).abs() < 5e-3, "{} vs {c_opt}", o.params[0]);
    assert!(o.feasible && o.active_constraints.is_empty() && o.at_bounds.is_empty());
    assert!(o.path.len() >= 2 && o.path.windows(2).all(|w| w[1].objective <= w[0].objective));
    // A tyre-force limit below the unconstrained optimum's value makes the constraint active:
    // tyre force falls with damping here, so the constrained optimum is where the force meets the
    // limit, at the higher damping that gives it.
    let free_force = pick(&o.metrics, "tyre_force.rms").unwrap();
    let c_limit = 1.5 * c_opt;
    let limit = pick(&evaluate(&[c_limit]).unwrap(), "tyre_force.rms").unwrap();
    assert!(limit < free_force, "{limit} vs {free_force}");
    let cons = [Constraint::parse(&format!("tyre_force.rms<={limit}")).unwrap()];
    let oc = optimise(
        &bounds,
        &[3000.0],
        &evaluate,
        "body_acceleration.rms",
        &cons,
        OptimiseOptions::default(),
    )
    .unwrap();
    assert_eq!(oc.active_constraints.len(), 1, "{:?}", oc.metrics);
    assert!(
        (oc.params[0] / c_limit - 1.0).abs() < 0.01,
        "{} vs {c_limit}",
        oc.params[0]
    );
    assert!(
        optimise(
            &bounds,
            &[30000.0],
            &evaluate,
            "body_acceleration.rms",
            &[],
            OptimiseOptions::default()
        )
        .unwrap_err()
        .to_string()
        .contains("outside its bounds")
    );
}

#[test]
fn calibration_recovers_known_parameters_and_flags_what_the_data_cannot_identify() {
    use rand::{Rng, SeedableRng};
    use ridelab::study::calibrate::calibrate;
    let doc = quarter_with_spare();
    let (road, _) = ridelab::road::synth::generate(&RoadSpec::class('C', 300.0, 0.05, 1, 8).unwrap()).unwrap();
    let speeds = [40.0, 70.0, 100.0];
    let metrics = [
        "body_acceleration.rms",
        "wheel.dynamic_force_std_n",
        "suspension_deflection.rms",
    ];
    let predict = |names: &[&str], p: &[f64]| -> Result<Vec<f64>, ridelab::Error> {
        let overrides: Vec<(String, f64)> = names.iter().zip(p).map(|(n, v)| (n.to_string(), *v)).collect();
        let v = doc.resolve_with(&SetChoice::Base, &overrides)?;
        let mut out = Vec::new();
        for s in speeds {
            let r = ridelab::ride::run(&Request::new(&v, &road, s))?;
            let m = ride_metrics(&r);
            for name in metrics {
                out.push(pick(&m, name)?);
            }
        }
        Ok(out)
    };
    // Synthetic measurements at ks = 16 000, cs = 1 000 with 0.3 % noise.
    let truth = predict(&["ks", "cs"], &[16000.0, 1000.0]).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let measured: Vec<f64> = truth
        .iter()
        .map(|v| v * (1.0 + 0.003 * rng.random_range(-1.0..1.0)))
        .collect();
    let sigma: Vec<f64> = measured.iter().map(|v| 0.003 * v / 3f64.sqrt()).collect();
    let bounds = [
        Bound::parse("ks=2000:80000").unwrap(),
        Bound::parse("cs=100:8000").unwrap(),
    ];
    let f2 = |p: &[f64]| predict(&["ks", "cs"], p);
    let c = calibrate(&bounds, &[9000.0, 2500.0], &f2, &measured, Some(&sigma)).unwrap();
    for (k, want) in [16000.0, 1000.0].iter().enumerate() {
        let se = c.std_errors[k].unwrap();
        assert!(
            (c.params[k] / want - 1.0).abs() < 0.03,
            "{}: {} vs {want}",
            c.names[k],
            c.params[k]
        );
        assert!(
            (c.params[k] - want).abs() < 5.0 * se,
            "{}: error {} vs s.e. {se}",
            c.names[k],
            c.params[k] - want
        );
    }
    assert!(c.identifiable.iter().all(|x| *x));
    assert!(c.correlation[0][1].abs() < 1.0 && (c.correlation[0][0] - 1.0).abs() < 1e-9);
    // A parameter the model does not use cannot be identified, and the others still fit.
    let bounds3 = [
        bounds[0].clone(),
        bounds[1].clone(),
        Bound::parse("spare=0.1:10").unwrap(),
    ];
    let f3 = |p: &[f64]| predict(&["ks", "cs", "spare"], p);
    let c3 = calibrate(&bounds3, &[9000.0, 2500.0, 2.0], &f3, &measured, Some(&sigma)).unwrap();
    assert_eq!(c3.identifiable, [true, true, false]);
    assert!(c3.std_errors[2].is_none());
    assert!((c3.params[0] / 16000.0 - 1.0).abs() < 0.03 && (c3.params[1] / 1000.0 - 1.0).abs() < 0.03);
    let e = calibrate(&[Bound::parse("cs=-1:10").unwrap()], &[1.0], &f2, &measured, None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("must be > 0"), "{e}");
}

#[test]
fn signal_calibration_recovers_parameters_and_the_time_offset() {
    use rand::{Rng, SeedableRng};
    use ridelab::study::calibrate::{Signals, calibrate_signals};
    let doc = quarter();
    let bump = ridelab::road::Event::parse("half-sine:0.04,0.8").unwrap();
    let simulate = |p: &[f64]| -> Result<(Vec<Vec<f64>>, f64), ridelab::Error> {
        let v = doc.resolve_with(&SetChoice::Base, &[("ks".into(), p[0]), ("cs".into(), p[1])])?;
        let road = ridelab::ride::event_profile(&bump, &v, &ridelab::ride::RideSettings::at_speed(30.0))?;
        let ride = ridelab::ride::run(&Request::new(&v, &road, 30.0).record(Record::Series))?;
        let series = ride.series.map(|s| s.outputs).unwrap_or_default();
        // body acceleration and suspension deflection
        Ok((vec![series[0].clone(), series[2].clone()], 1e-3))
    };
    // "Measured" at 500 Hz, starting 0.213 s into the simulated run, with 1 % noise.
    let (truth, _) = simulate(&[16000.0, 1000.0]).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let fs = 500.0;
    let lag_true = 0.214;
    let channels: Vec<Vec<f64>> = truth
        .iter()
        .map(|s| {
            let peak = s.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
            (0..1200)
                .map(|k| {
                    let t = k as f64 / fs + lag_true;
                    let i = (t * 1000.0).round() as usize;
                    s[i] + 0.01 * peak * rng.random_range(-1.0..1.0)
                })
                .collect()
        })
        .collect();
    let measured = Signals { fs_hz: fs, channels };
    let bounds = [
        Bound::parse("ks=2000:80000").unwrap(),
        Bound::parse("cs=100:8000").unwrap(),
    ];
    let (c, lag) = calibrate_signals(&bounds, &[12000.0, 1400.0], &simulate, &measured, 0.5).unwrap();
    assert!((lag - lag_true).abs() < 0.5 / fs + 1e-9, "lag {lag}");
    assert!((c.params[0] / 16000.0 - 1.0).abs() < 0.01, "{:?}", c.params);
    assert!((c.params[1] / 1000.0 - 1.0).abs() < 0.01, "{:?}", c.params);
    assert!(c.identifiable.iter().all(|x| *x));
}

#[test]
fn measurement_files_are_read_with_comments_and_errors_name_line_and_column() {
    use ridelab::study::calibrate::read_measurements;
    let dir = std::env::temp_dir().join(format!("ridelab-meas-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let good = dir.join("good.csv");
    std::fs::write(
        &good,
        "# measured\nspeed_kmh,metric,value,sigma\n30,seat.aw_m_s2,0.49,0.01\n40,seat.aw_m_s2,0.55,0.02\n",
    )
    .unwrap();
    let m = read_measurements(good.to_str().unwrap()).unwrap();
    assert_eq!(m.len(), 2);
    assert_eq!((m[1].speed_kmh, m[1].value, m[1].sigma), (40.0, 0.55, Some(0.02)));
    let bad = dir.join("bad.csv");
    std::fs::write(
        &bad,
        "# measured\nspeed_kmh,metric,value\n30,seat.aw_m_s2,0.49\n40,seat.aw_m_s2,abc\n",
    )
    .unwrap();
    let e = read_measurements(bad.to_str().unwrap()).unwrap_err().to_string();
    assert!(
        e.contains("bad.csv") && e.contains("line 4, column 3") && e.contains("value"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn sweeps_and_the_runs_optimisation_and_calibration_evaluate_weight_the_seats_by_the_method_asked_for() {
    // Each seat's a_w of a sweep point and of the runs an optimisation or a calibration
    // evaluates (`evaluate_runs`), with either method, is the single ride's with that method to
    // the bit; the two methods differ by the sections' realisation error (under 0.5 %).
    use ridelab::comfort::AwMethod;
    use ridelab::ride::{Road, SetRule};
    let doc = ridelab::vehicle::load("planar-12dof-iso5982").unwrap();
    let (profile, _) = ridelab::road::synth::generate(&RoadSpec::class('C', 150.0, 0.05, 2, 3).unwrap()).unwrap();
    let grid = [ParamRange::parse("front_c=2842").unwrap()];
    let set = |_: f64| SetChoice::Base;
    let road_for = |_: &ridelab::vehicle::Vehicle, _: f64| Ok(profile.clone());
    let v = doc
        .resolve_with(&SetChoice::Base, &[("front_c".into(), 2842.0)])
        .unwrap();
    let seats = |metrics: &[(String, f64)]| -> Vec<(String, f64)> {
        metrics
            .iter()
            .filter(|(n, _)| n.ends_with(".aw_m_s2"))
            .cloned()
            .collect()
    };
    let mut by_method = Vec::new();
    for aw_method in [AwMethod::Sections, AwMethod::Exact] {
        let plan = SweepPlan {
            doc: &doc,
            set: &set,
            grid: &grid,
            speeds_kmh: &[80.0],
            contacts: &[Contact::Point],
            road: &road_for,
            dt_s: 1e-3,
            aw_method,
        };
        let swept = seats(&run_sweep(&plan, &|| {}).unwrap()[0].metrics);
        let evaluated = ridelab::study::evaluate_runs(
            &doc,
            &SetRule::Base,
            &[("front_c".into(), 2842.0)],
            &Road::Profile(profile.clone()),
            &[80.0],
            &[Contact::Point],
            1e-3,
            aw_method,
        )
        .unwrap();
        let single = ridelab::ride::run(&Request::new(&v, &profile, 80.0).aw_method(aw_method)).unwrap();
        let want = seats(&ride_metrics(&single));
        assert_eq!(want.len(), 2, "{want:?}");
        for got in [&swept, &seats(&evaluated[0].metrics)] {
            assert_eq!(got.len(), want.len());
            for ((n, a), (m, b)) in got.iter().zip(&want) {
                assert_eq!(
                    (n, a.to_bits()),
                    (m, b.to_bits()),
                    "{aw_method:?}: {n} {a} against the ride's {b}"
                );
            }
        }
        by_method.push(want);
    }
    for ((name, sections), (_, exact)) in by_method[0].iter().zip(&by_method[1]) {
        let rel = (sections / exact - 1.0).abs();
        assert!(
            rel > 0.0 && rel < 5e-3,
            "{name}: sections {sections} against exact {exact}"
        );
    }
}
