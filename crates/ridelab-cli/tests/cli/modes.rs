//! `ridelab modes`: modes, parameter sets and user model files.

use super::common::ridelab;

/// A user model file: the quarter car of the library's tests (body, wheel, suspension, tyre).
const QUARTER_CAR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../ridelab/tests/data/quarter-car.toml");
use serde_json::Value;

#[test]
fn modes_json_has_the_documented_keys() {
    let v = ridelab(&["modes", "golden-car"]).format_json();
    let modes = v["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 2);
    for key in ["undamped_hz", "damped_hz", "damping_ratio", "dominant_dof"] {
        assert!(modes[0].get(key).is_some(), "missing {key}");
    }
    assert_eq!(modes[0]["dominant_dof"], "body.bounce");
    let fd = modes[1]["damped_hz"].as_f64().unwrap();
    assert!((fd - 64.4226 / (2.0 * std::f64::consts::PI)).abs() < 1e-4);
    let static_force = v["static_tyre_forces"][0]["static_force_n"].as_f64().unwrap();
    assert!((static_force - 287.5 * 9.80665).abs() < 1e-6);
}

#[test]
fn modes_of_a_nonlinear_model_say_how_the_linear_model_holds_each_element() {
    let v = ridelab(&["modes", "full-car-8dof-kumar"]).format_json();
    let held = v["linearised"].as_array().unwrap();
    assert_eq!(held.len(), 8, "{held:?}");
    assert_eq!(held[0]["element"], "front_left_suspension");
    let how = held[0]["held"].as_str().unwrap();
    assert!(
        how.contains("mean 2460 N·s/m of compression 1230 and rebound 3690") && how.contains("stops left out"),
        "{how}"
    );
    assert_eq!(held[1]["held"], "tyre always on the road (no lift-off)");
    let text = ridelab(&["modes", "full-car-8dof-kumar"]).ok().stdout;
    assert!(text.contains("note: the modes are the linear model's"), "{text}");
    let linear = ridelab(&["modes", "golden-car"]).format_json();
    assert_eq!(linear["linearised"], serde_json::json!([]));
}

#[test]
fn overdamped_modes_have_no_damped_frequency() {
    let v = ridelab(&["modes", "half-car-mendes"]).format_json();
    let over: Vec<&Value> = v["modes"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|m| m["overdamped"] == true)
        .collect();
    assert_eq!(over.len(), 2);
    assert!(over.iter().all(|m| m["damped_hz"].is_null()));
}

#[test]
fn parameter_sets_change_the_modes() {
    let base = ridelab(&["modes", "full-car-8dof-sapienza"]).format_json();
    let fast = ridelab(&["modes", "full-car-8dof-sapienza"])
        .opt("--set", "70kmh")
        .format_json();
    assert_eq!(fast["set"], "70kmh");
    assert!(fast["modes"][1]["undamped_hz"].as_f64() > base["modes"][1]["undamped_hz"].as_f64());
}

#[test]
fn a_user_model_file_is_accepted_and_its_errors_name_the_file() {
    let dir = std::env::temp_dir().join(format!("ridelab-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let good = std::path::Path::new(QUARTER_CAR);
    let text = std::fs::read_to_string(good).unwrap();
    let v = ridelab(&["modes", good.to_str().unwrap()]).format_json();
    assert_eq!(v["model"], "quarter");
    let bad = dir.join("bad.toml");
    assert_eq!(text.matches("mass_kg = \"mu\"").count(), 1);
    std::fs::write(&bad, text.replace("mass_kg = \"mu\"", "mass_kg = -40.0")).unwrap();
    ridelab(&["modes", bad.to_str().unwrap()]).fails(2, &["bad.toml", "body 'wheel'", "mass_kg = -40 must be > 0"]);
    std::fs::remove_dir_all(&dir).ok();
}
