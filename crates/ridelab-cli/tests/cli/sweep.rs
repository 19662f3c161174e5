//! `ridelab sweep`: parameter grids.

use super::common::{ridelab, temp_dir};

#[test]
fn sweep_points_equal_single_rides_and_tables_and_plots_are_written() {
    let dir = temp_dir("sweep");
    let table = dir.join("sweep.parquet");
    let plots = dir.join("plots");
    let v = ridelab(&["sweep", "half-car-scooter"])
        .opt("--bump", "circular:0.12")
        .opt("--speed", "36,54")
        .opt("--param", "front_k+rear_k=5000:15000:5000")
        .opt("--metric", "body_acceleration.rms,mode1_hz")
        .opt("--out", table.to_str().unwrap())
        .opt("--plot", plots.to_str().unwrap())
        .format_json();
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 6);
    // The base model has 15 000 N/m struts: that sweep point is the plain ride.
    let point = runs
        .iter()
        .find(|r| r["params"]["front_k+rear_k"] == 15000.0 && r["speed_kmh"] == 54.0)
        .unwrap();
    let single = ridelab(&["ride", "half-car-scooter"])
        .opt("--bump", "circular:0.12")
        .opt("--speed", "54")
        .format_json();
    let body = single["runs"][0]["outputs"]
        .as_array()
        .unwrap()
        .iter()
        .find(|o| o["name"] == "body_acceleration")
        .unwrap()["rms"]
        .as_f64()
        .unwrap();
    assert_eq!(point["metrics"]["body_acceleration.rms"].as_f64().unwrap(), body);
    let b = std::fs::read(&table).unwrap();
    assert!(b.starts_with(b"PAR1"));
    for m in ["body_acceleration.rms", "mode1_hz"] {
        let svg = std::fs::read_to_string(plots.join(format!("{m}.svg"))).unwrap();
        assert!(svg.contains("<svg") && svg.contains("front_k+rear_k"));
    }
    ridelab(&["sweep", "half-car-scooter"])
        .opt("--bump", "circular:0.12")
        .opt("--speed", "36")
        .opt("--param", "front_q=1:2:1")
        .fails(2, &["parameter 'front_q'", "front_k"]);
    ridelab(&["sweep", "half-car-scooter"])
        .opt("--bump", "circular:0.12")
        .opt("--speed", "36")
        .opt("--param", "front_k=1:2:1")
        .opt("--metric", "nope")
        .fails(2, &["metric 'nope'"]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_sweep_weights_the_seats_by_the_method_asked_for_as_a_ride_does() {
    // `--aw-method` of sweep is ride's: each method's seat a_w of the sweep point is the ride's
    // with that method, to the digit printed; the two differ.
    let road = "class:C,seed=3,length=120";
    let mut by_method = Vec::new();
    for method in ["sections", "exact"] {
        let swept = ridelab(&["sweep", "planar-12dof-iso5982"])
            .opt("--road", road)
            .opt("--speed", "80")
            .opt("--param", "front_c=2842")
            .opt("--aw-method", method)
            .format_json();
        assert_eq!(swept["aw_method"], method);
        let ride = ridelab(&["ride", "planar-12dof-iso5982"])
            .opt("--road", road)
            .opt("--speed", "80")
            .opt("--aw-method", method)
            .format_json();
        let seats = ride["runs"][0]["seats"].as_array().unwrap();
        assert_eq!(seats.len(), 2);
        for s in seats {
            assert_eq!(s["aw_method"], method);
            let name = format!("{}.aw_m_s2", s["name"].as_str().unwrap());
            assert_eq!(swept["runs"][0]["metrics"][&name], s["aw_m_s2"], "{method}: {name}");
        }
        by_method.push(seats[0]["aw_m_s2"].as_f64().unwrap());
    }
    assert_ne!(by_method[0], by_method[1]);
    ridelab(&["sweep", "planar-12dof-iso5982"])
        .opt("--road", road)
        .opt("--speed", "80")
        .opt("--param", "front_c=2842")
        .opt("--aw-method", "fft")
        .fails(2, &["--aw-method", "sections", "exact"]);
}
