//! `ridelab calibrate` (and `ridelab optimise`, on the same half car): fits and optima.

use super::common::{ridelab, temp_dir};

#[test]
fn calibrate_recovers_tyre_stiffness_and_pitch_inertia_and_optimise_respects_bounds() {
    let dir = temp_dir("calibrate");
    // Measurements made with the parameter-study set (tyres 44 000 N/m); the fit starts from the
    // base model's 100 000 N/m.
    let mut csv = String::from("speed_kmh,metric,value\n");
    for speed in ["36", "54", "72"] {
        let r = ridelab(&["ride", "half-car-scooter"])
            .opt("--bump", "circular:0.12")
            .opt("--speed", speed)
            .opt("--set", "parameter-study")
            .format_json();
        for o in r["runs"][0]["outputs"].as_array().unwrap() {
            if o["name"] == "body_acceleration" || o["name"] == "front_tyre_force" {
                csv += &format!("{speed},{}.rms,{}\n", o["name"].as_str().unwrap(), o["rms"]);
            }
        }
    }
    // Six measurements: body acceleration and front tyre force at three speeds.
    let measured = dir.join("measured.csv");
    std::fs::write(&measured, csv).unwrap();
    let v = ridelab(&["calibrate", "half-car-scooter"])
        .opt("--bump", "circular:0.12")
        .opt("--param", "tyre_k=20000:200000")
        .opt("--param", "pitch_inertia=5:100")
        .opt("--measured", measured.to_str().unwrap())
        .format_json();
    for (p, start, truth) in [
        (&v["parameters"][0], 100000.0, 44000.0),
        (&v["parameters"][1], 20.0, 40.0),
    ] {
        assert_eq!(p["start"], start);
        assert!((p["fitted"].as_f64().unwrap() / truth - 1.0).abs() < 1e-3, "{v}");
        assert_eq!(p["identifiable"], true);
    }
    let o = ridelab(&["optimise", "half-car-scooter"])
        .opt("--bump", "circular:0.12")
        .opt("--speed", "36")
        .opt("--param", "front_c+rear_c=300:3000")
        .opt("--objective", "body_acceleration.rms")
        .opt("--max-iters", "40")
        .format_json();
    let c = o["optimum"]["front_c+rear_c"].as_f64().unwrap();
    assert!((300.0..=3000.0).contains(&c));
    assert!(o["objective_value"].as_f64().unwrap() <= o["path"][0]["objective"].as_f64().unwrap());
    // The same from time histories: the parameter-study ride's outputs as "measured" signals.
    let out = dir.join("signals");
    ridelab(&["ride", "half-car-scooter"])
        .opt("--bump", "circular:0.12")
        .opt("--speed", "36")
        .opt("--set", "parameter-study")
        .opt("--out", out.to_str().unwrap())
        .format_json();
    let s = ridelab(&["calibrate", "half-car-scooter"])
        .opt("--bump", "circular:0.12")
        .opt("--speed", "36")
        .opt(
            "--signals",
            out.join("half-car-scooter_36kmh_time.csv").to_str().unwrap(),
        )
        .opt("--max-lag-s", "0.2")
        .opt("--param", "tyre_k=20000:200000")
        .opt("--param", "pitch_inertia=5:100")
        .format_json();
    assert!(s["lag_s"].as_f64().unwrap().abs() < 1e-9, "{s}");
    for (p, truth) in [(&s["parameters"][0], 44000.0), (&s["parameters"][1], 40.0)] {
        assert!((p["fitted"].as_f64().unwrap() / truth - 1.0).abs() < 1e-3, "{s}");
    }
    // The exact a_w method is for measured a_w values: with signals it is refused, not ignored.
    ridelab(&["calibrate", "half-car-scooter"])
        .opt("--bump", "circular:0.12")
        .opt("--speed", "36")
        .opt(
            "--signals",
            out.join("half-car-scooter_36kmh_time.csv").to_str().unwrap(),
        )
        .opt("--param", "tyre_k=20000:200000")
        .opt("--aw-method", "exact")
        .fails(2, &["exact a_w method", "measured a_w values", "time histories"]);
    std::fs::write(&measured, "speed,value\n1,2\n").unwrap();
    ridelab(&["calibrate", "golden-car"])
        .opt("--bump", "step:0.01")
        .opt("--param", "ks=1:2")
        .opt("--measured", measured.to_str().unwrap())
        .fails(2, &["measured.csv", "speed_kmh, metric, value"]);
    std::fs::remove_dir_all(&dir).ok();
}
