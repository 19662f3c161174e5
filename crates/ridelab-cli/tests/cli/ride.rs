//! `ridelab ride`: bumps, roads, contact models, segments, `--out` and `--report`.

use super::common::{ridelab, temp_dir};

#[test]
fn ride_reports_every_output_at_every_speed() {
    let v = ridelab(&["ride", "full-car-8dof-sapienza"])
        .opt("--bump", "half-sine:0.05,1.0")
        .opt("--speed", "30,60")
        .format_json();
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    assert_eq!(runs[0]["speed_kmh"], 30.0);
    assert_eq!(runs[0]["set"], "25-50kmh");
    assert_eq!(runs[1]["set"], "60kmh");
    let outputs = runs[0]["outputs"].as_array().unwrap();
    assert_eq!(outputs.len(), 13);
    let seat = &outputs[0];
    assert_eq!(seat["name"], "seat_acceleration");
    assert_eq!(seat["weighting"], "wk");
    assert!(seat["peak"].as_f64().unwrap() > seat["rms"].as_f64().unwrap());
}

#[test]
fn ride_over_a_bump_scales_linearly_with_its_height() {
    let a = ridelab(&["ride", "golden-car"])
        .opt("--bump", "half-sine:0.02,1.0")
        .opt("--speed", "40")
        .format_json();
    let b = ridelab(&["ride", "golden-car"])
        .opt("--bump", "half-sine:0.04,1.0")
        .opt("--speed", "40")
        .format_json();
    for (x, y) in a["runs"][0]["outputs"]
        .as_array()
        .unwrap()
        .iter()
        .zip(b["runs"][0]["outputs"].as_array().unwrap())
    {
        let (x, y) = (x["rms"].as_f64().unwrap(), y["rms"].as_f64().unwrap());
        assert!((y - 2.0 * x).abs() <= 1e-9 * y, "{x} {y}");
    }
}

#[test]
fn ride_over_a_road_reports_seats_tyres_and_outputs() {
    let course = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../courses/sapienza-a.toml");
    let v = ridelab(&["ride", "full-car-8dof-sapienza"])
        .opt("--road", course.to_str().unwrap())
        .opt("--speed", "30,60")
        .format_json();
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs[1]["set"], "60kmh");
    let seat = &runs[0]["seats"][0];
    assert_eq!(seat["weighting"], "wk");
    // Peak of the weighted signal: above the r.m.s.; crest factor = peak / r.m.s. of the
    // time-domain weighted signal, which is a_w to the realisation's 1 %.
    let (peak, aw) = (seat["peak_m_s2"].as_f64().unwrap(), seat["aw_m_s2"].as_f64().unwrap());
    let crest = seat["crest_factor"].as_f64().unwrap();
    assert!(
        peak > aw && (crest * aw / peak - 1.0).abs() < 0.02,
        "{peak} {aw} {crest}"
    );
    assert!(seat["aw_m_s2"].as_f64().unwrap() > 0.1);
    let tyres = runs[0]["tyres"].as_array().unwrap();
    assert_eq!(tyres.len(), 4);
    for t in tyres {
        let dlc = t["dynamic_load_coefficient"].as_f64().unwrap();
        assert!(
            (dlc - t["dynamic_force_std_n"].as_f64().unwrap() / t["static_force_n"].as_f64().unwrap()).abs() < 1e-12
        );
        assert!(t.get("lost_contact").is_some());
    }
    // The 300 mm moving average removes short wavelengths, so the body moves less.
    let a = ridelab(&["ride", "golden-car"])
        .opt("--road", "class:C,seed=2,length=300")
        .opt("--speed", "50")
        .format_json();
    let b = ridelab(&["ride", "golden-car"])
        .opt("--road", "class:C,seed=2,length=300")
        .opt("--speed", "50")
        .opt("--contact", "average")
        .format_json();
    let (ra, rb) = (
        a["runs"][0]["outputs"][0]["rms"].as_f64().unwrap(),
        b["runs"][0]["outputs"][0]["rms"].as_f64().unwrap(),
    );
    assert!(rb < ra, "the moving average smooths the input: {rb} vs {ra}");
}

#[test]
fn ride_over_a_road_refuses_impossible_requests() {
    ridelab(&["ride", "bus-10dof"])
        .opt("--road", "class:B,length=5")
        .opt("--speed", "60")
        .fails(2, &["shorter than the wheel base"]);
    ridelab(&["ride", "golden-car"])
        .opt("--road", "class:B,length=200")
        .opt("--speed", "60")
        .opt("--contact", "cams")
        .fails(2, &["wheel", "unloaded radius", "cams:r0"]);
    ridelab(&["ride", "golden-car"])
        .opt("--road", "class:B,length=200")
        .opt("--speed", "60")
        .arg("--segment=0")
        .fails(2, &["--segment 0 m must be > 0"]);
    ridelab(&["ride", "golden-car"])
        .opt("--road", "class:Q")
        .opt("--speed", "60")
        .fails(2, &["class 'Q': give one of A … H"]);
    ridelab(&["ride", "golden-car"])
        .opt("--road", "class:B,colour=red")
        .opt("--speed", "60")
        .fails(2, &["unknown key 'colour'"]);
    ridelab(&["ride", "golden-car"])
        .opt("--speed", "60")
        .fails(2, &["--bump"]);
}

#[test]
fn ride_out_writes_time_histories_and_psds_per_speed() {
    let dir = temp_dir("ride-out");
    let out = dir.join("out");
    let v = ridelab(&["ride", "golden-car"])
        .opt("--road", "class:C,length=200")
        .opt("--speed", "36,72")
        .opt("--out", out.to_str().unwrap())
        .format_json();
    for (run, speed) in v["runs"].as_array().unwrap().iter().zip(["36", "72"]) {
        let time = std::fs::read_to_string(out.join(format!("golden-car_{speed}kmh_time.csv"))).unwrap();
        let mut lines = time.lines();
        assert_eq!(
            lines.next().unwrap(),
            "t_s,body_acceleration_m_s2,wheel_acceleration_m_s2,suspension_deflection_m,tyre_force_n"
        );
        let steps = (run["duration_s"].as_f64().unwrap() / 1e-3).ceil() as usize + 1;
        assert_eq!(lines.count(), steps);
        let psd = std::fs::read_to_string(out.join(format!("golden-car_{speed}kmh_psd.csv"))).unwrap();
        assert!(psd.starts_with("frequency_hz,body_acceleration_psd"));
    }
    let pq = dir.join("pq");
    ridelab(&["ride", "golden-car"])
        .opt("--road", "class:C,length=200")
        .opt("--speed", "36")
        .opt("--contact", "point,average")
        .opt("--out", pq.to_str().unwrap())
        .opt("--out-format", "parquet")
        .format_json();
    for c in ["point", "average"] {
        for kind in ["time", "psd"] {
            let b = std::fs::read(pq.join(format!("golden-car_36kmh_{c}_{kind}.parquet"))).unwrap();
            assert!(b.starts_with(b"PAR1") && b.ends_with(b"PAR1"), "{c} {kind}");
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn ride_runs_every_contact_model_at_every_speed_with_segments_and_a_report() {
    let dir = temp_dir("ride-contacts");
    let report = dir.join("report.html");
    let v = ridelab(&["ride", "planar-12dof-iso5982"])
        .opt("--road", "class:D,seed=5,length=300,spacing=0.025")
        .opt("--speed", "60,90")
        .opt("--contact", "point,average,cams:shift=0.8,order=1.8")
        .opt("--segment", "100")
        .opt("--report", report.to_str().unwrap())
        .format_json();
    let runs = v["runs"].as_array().unwrap();
    let names: Vec<(f64, &str)> = runs
        .iter()
        .map(|r| (r["speed_kmh"].as_f64().unwrap(), r["contact"].as_str().unwrap()))
        .collect();
    assert_eq!(
        names,
        [
            (60.0, "point"),
            (90.0, "point"),
            (60.0, "average"),
            (90.0, "average"),
            (60.0, "cams"),
            (90.0, "cams")
        ]
    );
    for r in runs {
        let segs = r["segments"].as_array().unwrap();
        assert_eq!(segs.len(), 3);
        assert_eq!(
            (segs[0]["start_m"].as_f64(), segs[2]["end_m"].as_f64()),
            (Some(0.0), Some(300.0))
        );
        assert!(segs.iter().all(|s| s["mri_m_per_km"].as_f64().unwrap() > 1.0));
        assert!(segs[1]["seats"][0]["aw_m_s2"].as_f64().unwrap() > 0.0);
        assert!(segs[1]["tyres"][1]["dynamic_force_std_n"].as_f64().unwrap() > 0.0);
    }
    // The cams are dimensioned from each tyre's static load (MF-Tyre 6.1 contact half-length,
    // l_s = 0.8·2a with R0 = 0.31 m, 300 kN/m tyres, Q_RA1 = 0.5, Q_RA2 = 1).
    for t in runs[4]["tyres"].as_array().unwrap() {
        let rho = t["static_force_n"].as_f64().unwrap() / 300_000.0 / 0.31;
        let a = 0.31 * (rho + 0.5 * rho.sqrt());
        let base = t["cam"]["tandem_base_m"].as_f64().unwrap();
        assert!((base - 0.8 * 2.0 * a).abs() < 1e-12, "{base} vs {}", 1.6 * a);
        assert_eq!(t["cam"]["semi_length_m"], 0.31);
    }
    assert!(runs[0]["tyres"][0]["cam"].is_null());
    // The enveloping models reduce the dynamic tyre force of a rough road.
    let force = |i: usize| runs[i]["tyres"][0]["dynamic_force_std_n"].as_f64().unwrap();
    assert!(
        force(2) < force(0) && force(4) < force(0),
        "{} {} {}",
        force(0),
        force(2),
        force(4)
    );
    let html = std::fs::read_to_string(&report).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>") && html.trim_end().ends_with("</html>"));
    // Static figures (PSDs, transfer functions, comfort against speed) and the interactive
    // ones along the road (road and segments, seats, tyres).
    assert_eq!(html.matches("<figure class=\"plot\">").count(), 4);
    assert_eq!(html.matches("<figure class=\"plot interactive\">").count(), 3);
    assert!(html.contains("<section class=\"verdict\">"));
    assert!(html.contains("Tyre forces and stop contacts") && html.contains("0: lift-off"));
    assert!(html.contains("Segments") && html.contains("90 km/h, cams"));
}

#[test]
fn a_model_with_lift_off_rides_nonlinear_and_linear_forces_the_linear_model() {
    let quarter = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../ridelab/tests/data/quarter-car.toml"
    ))
    .unwrap();
    let model = temp_dir("lift-off").join("qc-lift.toml");
    std::fs::write(
        &model,
        quarter.replacen("stiffness_n_m = \"kt\"", "stiffness_n_m = \"kt\"\nlift_off = true", 1),
    )
    .unwrap();
    let ride = |linear: bool| {
        let r = ridelab(&["ride"])
            .arg(&model)
            .opt("--bump", "half-sine:0.1,0.5")
            .opt("--speed", "60");
        if linear { r.arg("--linear") } else { r }.format_json()
    };
    let (nl, lin) = (ride(false), ride(true));
    let warned = |v: &serde_json::Value, what: &str| {
        v["runs"][0]["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().contains(what))
    };
    assert!(warned(&nl, "the nonlinear model ran"), "{nl}");
    assert!(warned(&lin, "the linear model ran"), "{lin}");
    let contact = &nl["runs"][0]["tyres"][0]["contact"];
    assert!(contact["airborne_s"].as_f64().unwrap() > 0.0, "{contact}");
    assert!(contact["lift_offs"].as_u64().unwrap() >= 1);
    assert!(lin["runs"][0]["tyres"][0].get("contact").is_none());
    assert!(nl["runs"][0]["tyres"][0]["min_total_force_n"].as_f64().unwrap() > -1e-6);
    assert!(lin["runs"][0]["tyres"][0]["min_total_force_n"].as_f64().unwrap() < 0.0);
}
