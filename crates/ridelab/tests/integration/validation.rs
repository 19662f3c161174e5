//! Every validation rule of the model format: the error names the origin, the item and the reason.

use ridelab::error::Origin;
use ridelab::vehicle::{ModelDoc, SetChoice};
use std::sync::LazyLock;

use crate::common::QUARTER_CAR;

/// The shared quarter car (`tests/data/quarter-car.toml`) with a speed-dependent set appended:
/// the set is the point of the tests of sets, so it is kept here rather than in the fixture.
static BASE: LazyLock<String> = LazyLock::new(|| {
    QUARTER_CAR.to_string()
        + r#"
[[sets]]
name = "soft"
speed_kmh = [0.0, 50.0]
values = { ks = 10000.0 }
"#
});

/// The base model with the one occurrence of `from` replaced by `to` (a pattern that matched
/// nothing, or more than once, would test some other model than the one meant).
fn edited(from: &str, to: &str) -> String {
    assert_eq!(
        BASE.matches(from).count(),
        1,
        "{from:?} must occur exactly once in the base model"
    );
    BASE.replacen(from, to, 1)
}

/// Builds, validates and assembles; returns the error message.
fn error_of(text: &str) -> String {
    let origin = Origin::File("cars/qc.toml".into());
    let result = ModelDoc::parse(text, origin)
        .and_then(|d| d.resolve(&SetChoice::Base))
        .and_then(|v| v.assemble());
    match result {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

fn assert_error(text: &str, parts: &[&str]) {
    let msg = error_of(text);
    assert!(msg.starts_with("cars/qc.toml"), "message does not name the file: {msg}");
    for p in parts {
        assert!(msg.contains(p), "message {msg:?} lacks {p:?}");
    }
}

#[test]
fn the_base_model_is_valid() {
    let doc = ModelDoc::parse(&BASE, Origin::Text).unwrap();
    doc.resolve(&SetChoice::Base).unwrap().assemble().unwrap();
    let soft = doc.resolve(&SetChoice::Auto { speed_kmh: 30.0 }).unwrap();
    assert_eq!(soft.set.as_deref(), Some("soft"));
    assert_eq!(soft.elements[0].stiffness_n_m, 10000.0);
}

#[test]
fn toml_syntax_errors_carry_line_and_column() {
    let msg = error_of(&edited("mass_kg = \"mu\"", "mass_kg = = 35.0"));
    // The line of the broken cell, counted in the text (1-based).
    let line = BASE.lines().position(|l| l == "mass_kg = \"mu\"").unwrap() + 1;
    assert!(msg.contains(&format!("line {line}")), "{msg}");
    assert!(msg.contains("column"), "{msg}");
}

#[test]
fn unknown_fields_are_refused() {
    assert_error(
        &edited("mass_kg = \"mu\"", "mass_kg = 35.0\nstiffnes = 3"),
        &["unknown field", "stiffnes"],
    );
}

#[test]
fn non_positive_mass_and_inertia_are_refused() {
    assert_error(
        &edited("mass_kg = \"mu\"", "mass_kg = 0.0"),
        &["body 'wheel'", "mass_kg = 0 must be > 0"],
    );
    assert_error(
        &edited("mass_kg = \"ms\"", "mass_kg = -250.0"),
        &["body 'body'", "must be > 0"],
    );
    let pitch = edited(
        "dofs = [\"bounce\"]\n\n[[bodies]]",
        "dofs = [\"bounce\", \"pitch\"]\npitch_inertia_kg_m2 = -3\n\n[[bodies]]",
    );
    assert_error(&pitch, &["body 'body'", "pitch_inertia_kg_m2 = -3 must be > 0"]);
    let missing = edited(
        "dofs = [\"bounce\"]\n\n[[bodies]]",
        "dofs = [\"bounce\", \"pitch\"]\n\n[[bodies]]",
    );
    assert_error(&missing, &["body 'body'", "has a pitch DOF but no pitch_inertia_kg_m2"]);
    let extra = edited(
        "dofs = [\"bounce\"]\n\n[[bodies]]",
        "dofs = [\"bounce\"]\nroll_inertia_kg_m2 = 3\n\n[[bodies]]",
    );
    assert_error(&extra, &["body 'body'", "no roll DOF"]);
}

#[test]
fn negative_stiffness_or_damping_is_refused() {
    assert_error(
        &edited("damping_n_s_m = \"cs\"", "damping_n_s_m = -1.0"),
        &["element 'suspension'", "damping_n_s_m = -1 must not be negative"],
    );
    assert_error(
        &edited("ks = 16000.0", "ks = -16000.0"),
        &["element 'suspension'", "stiffness_n_m = -16000"],
    );
}

#[test]
fn nan_and_infinity_are_refused() {
    assert_error(
        &edited("mass_kg = \"mu\"", "mass_kg = nan"),
        &["body 'wheel'", "not finite"],
    );
    assert_error(
        &edited("stiffness_n_m = \"kt\"", "stiffness_n_m = inf"),
        &["element 'tyre'", "not finite"],
    );
    assert_error(&edited("ks = 16000.0", "ks = nan"), &["parameter 'ks'", "not finite"]);
}

#[test]
fn unknown_and_duplicated_names_are_refused() {
    assert_error(
        &edited("lower = \"wheel\"", "lower = \"wheell\""),
        &["element 'suspension'", "lower = 'wheell' is neither a body nor a point"],
    );
    assert_error(
        &edited("name = \"wheel\"\nmass_kg", "name = \"body\"\nmass_kg"),
        &["body 'body'", "duplicated name"],
    );
    assert_error(
        &edited("stiffness_n_m = \"ks\"", "stiffness_n_m = \"kss\""),
        &["element 'suspension'", "parameter 'kss'"],
    );
    assert_error(
        &edited("tyre = \"tyre\"", "tyre = \"tire\""),
        &["element 'tyre'", "no wheel names this element"],
    );
    assert_error(
        &edited("values = { ks = 10000.0 }", "values = { kz = 1.0 }"),
        &["set 'soft'", "overrides 'kz'"],
    );
    let dup_output =
        BASE.to_string() + "[[outputs]]\nname = \"body_acceleration\"\nquantity = \"velocity\"\npoint = \"wheel\"\n";
    assert_error(&dup_output, &["output 'body_acceleration'", "duplicated name"]);
}

#[test]
fn outputs_that_name_nothing_are_refused() {
    assert_error(
        &edited("point = \"body\"", "point = \"bdy\""),
        &["output 'body_acceleration'", "point = 'bdy'"],
    );
    assert_error(
        &edited("point = \"body\"", "dof = \"body.pitch\""),
        &[
            "output 'body_acceleration'",
            "dof = 'body.pitch' does not exist",
            "body.bounce",
        ],
    );
    assert_error(
        &edited("point = \"body\"", "element = \"spring\""),
        &["output 'body_acceleration'"],
    );
    assert_error(
        &edited(
            "quantity = \"acceleration\"\npoint = \"body\"",
            "quantity = \"force\"\npoint = \"body\"",
        ),
        &["output 'body_acceleration'", "quantity 'force' needs an element"],
    );
    assert_error(
        &edited("point = \"body\"", "point = \"body\"\nelement = \"tyre\""),
        &["output 'body_acceleration'", "exactly one of point, dof, element"],
    );
}

#[test]
fn a_floating_body_is_refused_with_its_degree_of_freedom_named() {
    let floating = BASE.to_string() + "[[bodies]]\nname = \"loose\"\nmass_kg = 5.0\ndofs = [\"bounce\"]\n";
    assert_error(&floating, &["degree of freedom 'loose.bounce'", "no restoring path"]);
    // A pitch DOF with both springs at the CG has no pitch stiffness.
    let no_pitch = edited(
        "dofs = [\"bounce\"]\n\n[[bodies]]",
        "dofs = [\"bounce\", \"pitch\"]\npitch_inertia_kg_m2 = 100.0\n\n[[bodies]]",
    );
    assert_error(&no_pitch, &["degree of freedom 'body.pitch'", "no restoring path"]);
}

#[test]
fn damper_only_to_the_road_leaves_the_wheel_without_stiffness() {
    let t = edited("stiffness_n_m = \"kt\"", "damping_n_s_m = 100.0");
    assert_error(&t, &["no restoring path"]);
}

#[test]
fn element_without_stiffness_or_damping_or_on_one_body_is_refused() {
    assert_error(
        &edited("stiffness_n_m = \"kt\"", ""),
        &["element 'tyre'", "neither stiffness nor damping"],
    );
    assert_error(
        &edited("lower = \"wheel\"", "lower = \"body\""),
        &["element 'suspension'", "same body"],
    );
}

#[test]
fn unknown_sets_and_uncovered_speeds_are_refused() {
    let doc = ModelDoc::parse(&BASE, Origin::File("cars/qc.toml".into())).unwrap();
    let e = doc.resolve(&SetChoice::Named("hard".into())).unwrap_err().to_string();
    assert!(e.contains("set 'hard'") && e.contains("soft"), "{e}");
    let e = doc
        .resolve(&SetChoice::Auto { speed_kmh: 80.0 })
        .unwrap_err()
        .to_string();
    assert!(e.contains("80 km/h") && e.contains("soft [0, 50)"), "{e}");
    assert_error(
        &edited("speed_kmh = [0.0, 50.0]", "speed_kmh = [50.0, 10.0]"),
        &["set 'soft'", "increasing"],
    );
}

#[test]
fn a_model_without_wheels_is_refused() {
    let t = edited("[[wheels]]\nname = \"wheel\"\ntyre = \"tyre\"\npath = \"centre\"\n", "");
    let msg = error_of(&t);
    assert!(msg.contains("no wheel"), "{msg}");
}

// Nonlinear elements (issue 13). The suspension carries the body, 250 kg × 9.80665 m/s² =
// 2451.66 N in static equilibrium; its tables are written in deflection from there.

/// The suspension's `stiffness_n_m = "ks"` replaced by `table`.
fn with_table(table: &str) -> String {
    edited("stiffness_n_m = \"ks\"", &format!("stiffness_table = {table}"))
}

/// The suspension with `stops = { … }` added.
fn with_stops(stops: &str) -> String {
    edited(
        "damping_n_s_m = \"cs\"",
        &format!("damping_n_s_m = \"cs\"\nstops = {{ {stops} }}"),
    )
}

#[test]
fn a_nonlinear_model_is_valid_and_linearised_about_static_equilibrium() {
    let text = edited(
        "stiffness_n_m = \"ks\"\ndamping_n_s_m = \"cs\"",
        "stiffness_table = [[-0.1, 851.66], [0.0, 2451.66], [0.05, 3451.66], [0.1, 5451.66]]\n\
         damping_n_s_m = { compression = 600.0, rebound = \"cs\" }\n\
         stops = { compression_m = 0.06, rebound_m = 0.08, stiffness_n_m = 2e5, damping_n_s_m = 500.0 }",
    );
    let text = text.replacen("stiffness_n_m = \"kt\"", "stiffness_n_m = \"kt\"\nlift_off = true", 1);
    let v = ModelDoc::parse(&text, Origin::Text)
        .unwrap()
        .resolve(&SetChoice::Base)
        .unwrap();
    v.assemble().unwrap();
    assert!(v.is_nonlinear());
    let s = &v.elements[0];
    // The static point is a breakpoint: the compression-side segment's slope, 1000 N / 0.05 m.
    assert!((s.stiffness_n_m - 20000.0).abs() < 1e-9, "{}", s.stiffness_n_m);
    // The mean of the two rates.
    assert_eq!(s.damping_n_s_m, 800.0);
    assert_eq!(s.nonlinear.bilinear_damping, Some((600.0, 1000.0)));
    let st = s.nonlinear.stops.unwrap();
    assert_eq!((st.compression_m, st.rebound_m), (Some(0.06), Some(0.08)));
    assert_eq!((st.stiffness_n_m, st.damping_n_s_m), (2e5, 500.0));
    assert!(v.elements[1].nonlinear.lift_off);
    // The plain forms stay linear.
    let base = ModelDoc::parse(&BASE, Origin::Text)
        .unwrap()
        .resolve(&SetChoice::Base)
        .unwrap();
    assert!(!base.is_nonlinear());
}

#[test]
fn table_entries_may_be_parameters_checked_at_every_value() {
    // The spring table's end force and the damper table's rebound knee as parameters: resolved
    // at each value like any other (a sweep or optimisation varies them), the table's rules
    // applied to the resolved numbers, an unknown name refused.
    let text = edited(
        "stiffness_n_m = \"ks\"\ndamping_n_s_m = \"cs\"",
        "stiffness_table = [[-0.1, 851.66], [0.0, 2451.66], [0.1, \"end_force\"]]\n\
         damping_table = [[\"knee_m_s\", -300.0], [0.0, 0.0], [0.5, 400.0]]",
    )
    .replacen(
        "[parameters]\n",
        "[parameters]\nend_force = 5451.66\nknee_m_s = -0.2\n",
        1,
    );
    let doc = ModelDoc::parse(&text, Origin::Text).unwrap();
    let at = |edits: &[(&str, f64)]| {
        let edits: Vec<(String, f64)> = edits.iter().map(|(n, x)| (n.to_string(), *x)).collect();
        doc.resolve_with(&SetChoice::Base, &edits)
    };
    let base = at(&[]).unwrap();
    let n = &base.elements[0].nonlinear;
    assert_eq!(n.stiffness_table.as_ref().unwrap()[2], (0.1, 5451.66));
    assert_eq!(n.damping_table.as_ref().unwrap()[0], (-0.2, -300.0));
    let stiffer = at(&[("end_force", 7451.66)]).unwrap();
    assert_eq!(
        stiffer.elements[0].nonlinear.stiffness_table.as_ref().unwrap()[2],
        (0.1, 7451.66)
    );
    // Below the static force: no longer increasing, refused with the table's message.
    let e = at(&[("end_force", 2000.0)]).unwrap_err().to_string();
    assert!(
        e.contains("element 'suspension'") && e.contains("increase strictly"),
        "{e}"
    );
    let e = at(&[("knee_m_s", 0.2)]).unwrap_err().to_string();
    assert!(e.contains("damping_table points [0.2, -300] and [0, 0]"), "{e}");
    assert_error(
        &with_table("[[-0.1, 851.66], [0.0, 2451.66], [0.1, \"nowhere\"]]"),
        &["element 'suspension'", "stiffness_table refers to parameter 'nowhere'"],
    );
}

#[test]
fn spring_tables_must_be_monotonic_finite_and_pass_through_the_static_point() {
    assert_error(
        &with_table("[[0.0, 2451.66]]"),
        &["element 'suspension'", "at least two", "not 1"],
    );
    assert_error(
        &with_table("[[-0.1, 851.66], [0.0, 2451.66], [0.0, 3451.66]]"),
        &[
            "element 'suspension'",
            "[0, 2451.66] and [0, 3451.66]",
            "increase strictly",
        ],
    );
    assert_error(
        &with_table("[[-0.1, 2451.66], [0.1, 2000.0]]"),
        &["element 'suspension'", "increase strictly"],
    );
    assert_error(
        &with_table("[[-0.1, 851.66], [0.1, nan]]"),
        &["element 'suspension'", "stiffness_table point [0.1, NaN] is not finite"],
    );
    // Through (0, 3000 N) instead of the static 2451.66 N.
    assert_error(
        &with_table("[[-0.1, 2000.0], [0.1, 4000.0]]"),
        &[
            "element 'suspension'",
            "3000.0 N at deflection 0",
            "static force is 2451.7 N",
            "static point",
        ],
    );
    assert_error(
        &edited(
            "stiffness_n_m = \"ks\"",
            "stiffness_n_m = \"ks\"\nstiffness_table = [[-0.1, 851.66], [0.1, 4051.66]]",
        ),
        &["element 'suspension'", "both stiffness_n_m and stiffness_table"],
    );
}

#[test]
fn damper_tables_must_be_monotonic_finite_and_pass_through_zero() {
    let with_damper_table = |table: &str| edited("damping_n_s_m = \"cs\"", &format!("damping_table = {table}"));
    // A valid table: asymmetric, with blow-off knees; the linear damping is the slope at rest on
    // the compression side, 600 N·s/m.
    let v = ModelDoc::parse(
        &with_damper_table("[[-1.0, -1800.0], [-0.2, -400.0], [0.0, 0.0], [0.3, 180.0], [1.5, 400.0]]"),
        Origin::Text,
    )
    .unwrap()
    .resolve(&SetChoice::Base)
    .unwrap();
    assert!(v.is_nonlinear());
    assert!((v.elements[0].damping_n_s_m - 600.0).abs() < 1e-9);
    assert_error(
        &with_damper_table("[[0.0, 0.0]]"),
        &["element 'suspension'", "damping_table needs at least two", "not 1"],
    );
    assert_error(
        &with_damper_table("[[-1.0, -500.0], [0.0, 0.0], [1.0, -100.0]]"),
        &["element 'suspension'", "[0, 0] and [1, -100]", "increase strictly"],
    );
    assert_error(
        &with_damper_table("[[-1.0, -500.0], [1.0, inf]]"),
        &["element 'suspension'", "damping_table point [1, inf] is not finite"],
    );
    assert_error(
        &with_damper_table("[[-1.0, -400.0], [1.0, 600.0]]"),
        &["element 'suspension'", "100 N at velocity 0", "through [0, 0]"],
    );
    assert_error(
        &edited(
            "damping_n_s_m = \"cs\"",
            "damping_n_s_m = \"cs\"\ndamping_table = [[-1.0, -500.0], [1.0, 500.0]]",
        ),
        &["element 'suspension'", "both damping_n_s_m and damping_table"],
    );
}

#[test]
fn bilinear_damping_must_be_non_negative_and_spelled_right() {
    assert_error(
        &edited(
            "damping_n_s_m = \"cs\"",
            "damping_n_s_m = { compression = 500.0, rebound = -1.0 }",
        ),
        &[
            "element 'suspension'",
            "damping_n_s_m.rebound = -1 must not be negative",
        ],
    );
    assert_error(
        &edited(
            "damping_n_s_m = \"cs\"",
            "damping_n_s_m = { compression = \"cc\", rebound = 1.0 }",
        ),
        &[
            "element 'suspension'",
            "damping_n_s_m.compression refers to parameter 'cc'",
        ],
    );
    // A misspelt or missing key is no damping at all.
    assert_error(
        &edited(
            "damping_n_s_m = \"cs\"",
            "damping_n_s_m = { compresion = 500.0, rebound = 1.0 }",
        ),
        &["damping_n_s_m: a number or parameter name (N·s/m), or { compression = …, rebound = … }"],
    );
}

#[test]
fn stops_need_positive_clearances_and_stiffness() {
    assert_error(
        &with_stops("compression_m = 0.0, stiffness_n_m = 1e5"),
        &["element 'suspension'", "stops.compression_m = 0 must be > 0"],
    );
    assert_error(
        &with_stops("rebound_m = -0.02, stiffness_n_m = 1e5"),
        &["element 'suspension'", "stops.rebound_m = -0.02 must be > 0"],
    );
    assert_error(
        &with_stops("compression_m = 0.05, stiffness_n_m = -1e5"),
        &["element 'suspension'", "stops.stiffness_n_m = -100000 must be > 0"],
    );
    assert_error(
        &with_stops("compression_m = 0.05, stiffness_n_m = 1e5, damping_n_s_m = -5.0"),
        &["element 'suspension'", "stops.damping_n_s_m = -5 must not be negative"],
    );
    assert_error(
        &with_stops("stiffness_n_m = 1e5"),
        &["element 'suspension'", "neither compression_m nor rebound_m"],
    );
    assert_error(
        &with_stops("compression_mm = 0.05, stiffness_n_m = 1e5"),
        &["unknown field", "compression_mm"],
    );
}

#[test]
fn lift_off_is_for_a_tyre_with_its_linear_contact_law() {
    assert_error(
        &edited("damping_n_s_m = \"cs\"", "damping_n_s_m = \"cs\"\nlift_off = true"),
        &["element 'suspension'", "lift_off = true needs a tyre"],
    );
    assert_error(
        &edited(
            "stiffness_n_m = \"kt\"",
            "stiffness_n_m = \"kt\"\nlift_off = true\nstops = { compression_m = 0.05, stiffness_n_m = 1e5 }",
        ),
        &["element 'tyre'", "cannot be combined"],
    );
    assert_error(
        &edited("stiffness_n_m = \"kt\"", "damping_n_s_m = 100.0\nlift_off = true"),
        &["element 'tyre'", "lift_off = true needs stiffness_n_m > 0"],
    );
}
