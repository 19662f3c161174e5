//! `ridelab response`: the spectral prediction.

use super::common::ridelab;
use serde_json::Value;

#[test]
fn response_predicts_seat_aw_per_speed() {
    let v = ridelab(&["response", "planar-12dof-iso5982"])
        .opt("--road", "class:B")
        .opt("--speed", "60,120")
        .format_json();
    let runs = v["runs"].as_array().unwrap();
    let aw = |r: &Value| r["outputs"][0]["aw_m_s2"].as_f64().unwrap();
    assert!(aw(&runs[1]) > aw(&runs[0]), "faster is rougher on the same road");
    assert!(
        runs[0]["outputs"][2]["aw_m_s2"].is_null(),
        "tyre force has no weighting"
    );
    ridelab(&["response", "golden-car"])
        .opt("--road", "profile.csv")
        .opt("--speed", "60")
        .fails(2, &["class:A"]);
}

#[test]
fn the_spectral_method_says_it_holds_a_nonlinear_model_linear() {
    let v = ridelab(&["response", "full-car-8dof-kumar"])
        .opt("--road", "class:C")
        .opt("--speed", "60")
        .format_json();
    let held = v["runs"][0]["linearised"].as_array().unwrap();
    assert_eq!(held.len(), 8, "{held:?}");
    assert_eq!(held[1]["held"], "tyre always on the road (no lift-off)");
    let text = ridelab(&["response", "full-car-8dof-kumar"])
        .opt("--road", "class:C")
        .opt("--speed", "60")
        .ok()
        .stdout;
    assert!(text.contains("note: the spectral method is linear"), "{text}");
    let linear = ridelab(&["response", "golden-car"])
        .opt("--road", "class:C")
        .opt("--speed", "60")
        .format_json();
    assert_eq!(linear["runs"][0]["linearised"], serde_json::json!([]));
}
