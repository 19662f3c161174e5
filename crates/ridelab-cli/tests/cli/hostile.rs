//! The inputs of a hostile-input campaign against the `ridelab` binary, one test per defect it
//! found: each gives the input, and checks the exit code, the message and what is on the file
//! system afterwards. Nothing wrong may leave silently: no NaN as a result, no wrong number with
//! exit code 0, no damage to what is at an output path, no panic.

use super::common::ridelab;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ridelab-hostile-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A one-track class C profile of 200 m at 0.25 m in metres, as `(distance_m, elevation_m)`.
fn profile_points(dir: &Path) -> Vec<(f64, f64)> {
    let out = ridelab(&["road", "generate"])
        .opt("--class", "C")
        .opt("--length", "200")
        .opt("--spacing", "0.25")
        .opt("--seed", "3")
        .in_dir(dir)
        .output();
    assert!(out.status.success(), "{}", stderr(&out));
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let (d, z) = l.split_once(',').unwrap();
            (d.parse().unwrap(), z.parse().unwrap())
        })
        .collect()
}

fn write_profile(dir: &Path, name: &str, header: &str, rows: impl Iterator<Item = (f64, f64)>) -> String {
    let mut s = format!("{header}\n");
    for (d, z) in rows {
        s += &format!("{d},{z}\n");
    }
    std::fs::write(dir.join(name), s).unwrap();
    name.to_string()
}

fn overall_iri(dir: &Path, args: &[&str]) -> f64 {
    let mut a = vec!["road", "iri"];
    a.extend_from_slice(args);
    a.extend_from_slice(&["--segment", "1000", "--format", "json"]);
    ridelab(&a).in_dir(dir).json()["overall"]["iri_m_per_km"]
        .as_f64()
        .unwrap()
}

// 1. Outputs never replace what is at the path.

#[test]
fn outputs_go_to_stdout_devices_links_and_pipes_without_replacing_them() {
    let dir = temp_dir("outputs");
    let generate = [
        "road",
        "generate",
        "--class",
        "C",
        "--length",
        "50",
        "--spacing",
        "0.25",
    ];
    // `-` is standard output.
    let out = ridelab(&generate).args(["-o", "-"]).in_dir(&dir).output();
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(String::from_utf8_lossy(&out.stdout).starts_with("distance_m,elevation_m\n0.0,"));
    // A character device is written through: /dev/null stays a device.
    let out = ridelab(&generate).args(["-o", "/dev/null"]).in_dir(&dir).output();
    assert!(out.status.success(), "{}", stderr(&out));
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        assert!(std::fs::metadata("/dev/null").unwrap().file_type().is_char_device());
        // A full device is an I/O failure (exit 3), not bad input.
        if Path::new("/dev/full").exists() {
            ridelab(&generate)
                .args(["-o", "/dev/full"])
                .in_dir(&dir)
                .fails_cleanly(3, &["/dev/full", "No space left"]);
            assert!(std::fs::metadata("/dev/full").unwrap().file_type().is_char_device());
        }
        // A symbolic link is written through: the link stays, its target gets the profile.
        std::fs::write(dir.join("target.csv"), "old").unwrap();
        std::os::unix::fs::symlink("target.csv", dir.join("link.csv")).unwrap();
        let out = ridelab(&generate).args(["-o", "link.csv"]).in_dir(&dir).output();
        assert!(out.status.success(), "{}", stderr(&out));
        assert!(
            std::fs::symlink_metadata(dir.join("link.csv"))
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert!(
            std::fs::read_to_string(dir.join("target.csv"))
                .unwrap()
                .starts_with("distance_m")
        );
        // A named pipe is written into, and its reader gets the profile.
        let fifo = dir.join("pipe.csv");
        let made = Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            let reader = {
                let fifo = fifo.clone();
                std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
            };
            let out = ridelab(&generate).args(["-o", "pipe.csv"]).in_dir(&dir).output();
            assert!(out.status.success(), "{}", stderr(&out));
            assert!(reader.join().unwrap().starts_with("distance_m"));
            assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
        }
    }
    // `--report -`: standard output carries the report alone; the results table goes to stderr.
    let ride = ["ride", "golden-car", "--road", "class:C,length=200", "--speed", "80"];
    let out = ridelab(&ride).args(["--report", "-"]).in_dir(&dir).output();
    assert!(out.status.success(), "{}", stderr(&out));
    let html = String::from_utf8_lossy(&out.stdout);
    assert!(html.starts_with("<!DOCTYPE html>") && html.trim_end().ends_with("</html>"));
    assert!(stderr(&out).contains("aw_m_s2"));
    // `/dev/stdout` on a pipe (a magic link to `pipe:[…]`) is written through.
    let out = ridelab(&ride).args(["--report", "/dev/stdout"]).in_dir(&dir).output();
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(String::from_utf8_lossy(&out.stdout).starts_with("<!DOCTYPE html>"));
    // A temporary a killed run left beside an output is removed when the output is written.
    let stale = dir.join(".road.csv.ridelab-4000000000.tmp");
    std::fs::write(&stale, "partial").unwrap();
    let out = ridelab(&generate).args(["-o", "road.csv"]).in_dir(&dir).output();
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(!stale.exists() && dir.join("road.csv").exists());
    // A folder is refused, and left alone.
    std::fs::create_dir_all(dir.join("folder")).unwrap();
    ridelab(&generate)
        .args(["-o", "folder"])
        .in_dir(&dir)
        .fails_cleanly(2, &["folder", "is a folder"]);
    assert!(dir.join("folder").is_dir());
}

#[cfg(unix)]
#[test]
fn a_full_standard_output_is_an_error_not_a_panic() {
    if !Path::new("/dev/full").exists() {
        return;
    }
    let full = std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_ridelab"))
        .args(["models"])
        .stdout(Stdio::from(full))
        .output()
        .unwrap();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(3), "{err}");
    assert!(
        err.contains("standard output") && err.contains("No space left"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}

// 3, 4, 5. Units, byte-order marks and plausibility of profile files.

#[test]
fn distance_units_in_the_header_are_honoured() {
    let dir = temp_dir("distance-units");
    let pts = profile_points(&dir);
    let metres = write_profile(&dir, "m.csv", "distance_m,elevation_m", pts.iter().copied());
    let feet = write_profile(
        &dir,
        "ft.csv",
        "distance_ft,elevation_m",
        pts.iter().map(|(d, z)| (d / 0.3048, *z)),
    );
    let mm = write_profile(
        &dir,
        "mm.csv",
        "distance_mm,elevation_m",
        pts.iter().map(|(d, z)| (d * 1000.0, *z)),
    );
    let reference = overall_iri(&dir, &[&metres]);
    assert!(reference > 1.0, "a class C road has an IRI of a few m/km: {reference}");
    for f in [&feet, &mm] {
        let iri = overall_iri(&dir, &[f]);
        assert!((iri - reference).abs() < 1e-9 * reference, "{f}: {iri} vs {reference}");
    }
    // The option overrides the header.
    let plain = write_profile(
        &dir,
        "plain.csv",
        "distance,elevation",
        pts.iter().map(|(d, z)| (d / 0.3048, *z)),
    );
    let iri = overall_iri(&dir, &[&plain, "--distance-units", "ft"]);
    assert!((iri - reference).abs() < 1e-9 * reference);
    let info = ridelab(&["road", "info", &feet]).in_dir(&dir).format_json();
    assert!((info["length_m"].as_f64().unwrap() - 200.0).abs() < 1e-9);
    assert_eq!(info["distance_unit"], "ft");
}

#[test]
fn a_byte_order_mark_is_skipped_and_a_distance_never_becomes_elevations() {
    let dir = temp_dir("bom");
    let pts = profile_points(&dir);
    let plain = write_profile(&dir, "plain.csv", "distance_m,elevation_m", pts.iter().copied());
    let text = std::fs::read_to_string(dir.join(&plain)).unwrap();
    std::fs::write(dir.join("bom.csv"), format!("\u{feff}{text}")).unwrap();
    assert_eq!(overall_iri(&dir, &["bom.csv"]), overall_iri(&dir, &[&plain]));
    // --spacing with a distance column is refused rather than ignored.
    ridelab(&["road", "iri", "bom.csv"])
        .opt("--spacing", "0.25")
        .in_dir(&dir)
        .fails_cleanly(2, &["distance_m", "drop --spacing"]);
    // A steadily increasing column under another name is not read as a wheel path.
    write_profile(&dir, "renamed.csv", "a,b", pts.iter().copied());
    ridelab(&["road", "iri", "renamed.csv"])
        .opt("--spacing", "0.25")
        .in_dir(&dir)
        .fails_cleanly(2, &["column 1 ('a')", "like a distance"]);
}

#[test]
fn millimetres_read_as_metres_are_warned_about_with_the_likely_unit() {
    let dir = temp_dir("mm");
    let pts = profile_points(&dir);
    let mm = write_profile(
        &dir,
        "mm.csv",
        "distance,elevation",
        pts.iter().map(|(d, z)| (*d, z * 1000.0)),
    );
    let out = ridelab(&["road", "iri", &mm])
        .opt("--format", "json")
        .in_dir(&dir)
        .output();
    assert!(out.status.success());
    let err = stderr(&out);
    assert!(err.contains("warning") && err.contains("--units mm"), "{err}");
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(!doc["warnings"].as_array().unwrap().is_empty());
    // With the unit given, the warning goes and the IRI is the metre file's.
    let metres = write_profile(&dir, "m.csv", "distance,elevation", pts.iter().copied());
    let out = ridelab(&["road", "iri", &mm])
        .opt("--units", "mm")
        .in_dir(&dir)
        .output();
    assert!(
        out.status.success() && !stderr(&out).contains("warning"),
        "{}",
        stderr(&out)
    );
    let a = overall_iri(&dir, &[&mm, "--units", "mm"]);
    let b = overall_iri(&dir, &[&metres]);
    assert!((a - b).abs() < 1e-9 * b);
    // `ride` reads the same options (13).
    let out = ridelab(&["ride", "golden-car"])
        .opt("--road", &mm)
        .opt("--units", "mm")
        .opt("--speed", "80")
        .opt("--format", "json")
        .in_dir(&dir)
        .output();
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(!stderr(&out).contains("does not look like a road"));
}

// 6. Time steps that cannot see the road or the model.

#[test]
fn events_between_steps_and_modes_above_nyquist_are_refused() {
    let dir = temp_dir("sampling");
    ridelab(&["ride", "golden-car"])
        .opt("--bump", "pothole:0.05,0.2")
        .opt("--speed", "100")
        .opt("--dt-ms", "10")
        .in_dir(&dir)
        .fails_cleanly(2, &["fall between", "--dt-ms"]);
    ridelab(&["ride", "golden-car"])
        .opt("--bump", "pothole:0.05,0.2")
        .opt("--speed", "1e6")
        .in_dir(&dir)
        .fails_cleanly(2, &["fall between"]);
    // At 100 ms the Golden Car's wheel hop (10 Hz) is above the 5 Hz Nyquist frequency.
    ridelab(&["ride", "golden-car"])
        .opt("--bump", "half-sine:0.05,1.0")
        .opt("--speed", "10")
        .opt("--dt-ms", "100")
        .in_dir(&dir)
        .fails_cleanly(2, &["Nyquist", "wheel.bounce", "--dt-ms"]);
    // The default step sees the pothole, and the tyre loses contact.
    let v = ridelab(&["ride", "golden-car"])
        .opt("--bump", "pothole:0.05,0.2")
        .opt("--speed", "100")
        .in_dir(&dir)
        .format_json();
    assert_eq!(v["runs"][0]["tyres"][0]["lost_contact"], true);
}

#[test]
fn a_stiff_tyre_is_ill_conditioned_not_singular_and_its_fast_mode_is_refused_by_ride() {
    let dir = temp_dir("stiff");
    let model = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/golden-car.toml")).unwrap();
    // The Golden Car's tyre stiffness (per unit sprung mass) raised to 1e15.
    let stiff = model
        .lines()
        .map(|l| {
            if l.trim_start().starts_with("tyre_k") {
                "tyre_k = 1e15".to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert_ne!(stiff, model, "the model has a tyre_k parameter");
    std::fs::write(dir.join("stiff.toml"), stiff).unwrap();
    let modes = ridelab(&["modes", "stiff.toml"]).in_dir(&dir).format_json();
    let fastest = modes["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["undamped_hz"].as_f64().unwrap())
        .fold(0.0, f64::max);
    assert!(fastest > 1e5, "the tyre mode is very fast: {fastest} Hz");
    ridelab(&["ride", "stiff.toml"])
        .opt("--bump", "half-sine:0.05,1.0")
        .opt("--speed", "40")
        .in_dir(&dir)
        .fails_cleanly(2, &["Nyquist", "--dt-ms"]);
}

// 7. No NaN or infinity as a result.

#[test]
fn overflowing_values_are_refused_not_printed_as_results() {
    let dir = temp_dir("overflow");
    let pts = profile_points(&dir);
    let mut rows: Vec<(f64, f64)> = pts.clone();
    rows[100].1 = 1e308;
    let huge = write_profile(&dir, "huge.csv", "distance_m,elevation_m", rows.into_iter());
    ridelab(&["road", "iri", &huge])
        .in_dir(&dir)
        .fails_cleanly(2, &["line 102", "not a road elevation", "--sentinel"]);
    ridelab(&["ride", "golden-car"])
        .opt("--bump", "half-sine:1e308,1.0")
        .opt("--speed", "40")
        .in_dir(&dir)
        .fails_cleanly(2, &["not a road elevation"]);
    let mut s = String::from("time,seat_z\n");
    for i in 0..2000 {
        let a = if i == 1000 { 1e300 } else { (i as f64 * 0.04).sin() };
        s += &format!("{},{a}\n", i as f64 / 250.0);
    }
    std::fs::write(dir.join("seat.csv"), s).unwrap();
    ridelab(&["comfort", "seat.csv"])
        .in_dir(&dir)
        .fails_cleanly(2, &["overflow", "1e300"]);
    ridelab(&["weighting", "wk"])
        .opt("--fs", "1e12")
        .in_dir(&dir)
        .fails_cleanly(2, &["--fs", "precision"]);
}

// 8, 2. The batch: values checked up front, failures retried and reported, keys on every setting.

fn write_batch(dir: &Path, body: &str) -> String {
    std::fs::write(dir.join("batch.toml"), body).unwrap();
    "batch.toml".into()
}

#[test]
fn batch_refuses_bad_manifest_values_before_running_anything() {
    let dir = temp_dir("batch-values");
    let base = "vehicles = [\"golden-car\"]\nspeeds_kmh = [80]\n";
    let road = "[[synthetic]]\nclass = \"C\"\ncount = 1\nlength_m = 100\nspacing_m = 0.25\n";
    for (extra, parts) in [
        ("dt_ms = 0\n", &["dt_ms = 0"][..]),
        ("segment_m = -1\n", &["segment_m = -1"][..]),
        ("resample_m = 0\n", &["resample_m = 0"][..]),
    ] {
        let m = write_batch(&dir, &format!("{base}{extra}{road}"));
        ridelab(&["batch", &m])
            .opt("--out", "out")
            .in_dir(&dir)
            .fails_cleanly(2, parts);
        assert!(!dir.join("out/runs.csv").exists());
    }
    let m = write_batch(&dir, base);
    ridelab(&["batch", &m])
        .opt("--out", "out")
        .in_dir(&dir)
        .fails_cleanly(2, &["no roads"]);
    let m = write_batch(
        &dir,
        &format!("{base}[[synthetic]]\nclass = \"Cxyz\"\ncount = 1\nlength_m = 100\nspacing_m = 0.25\n"),
    );
    ridelab(&["batch", &m])
        .opt("--out", "out")
        .in_dir(&dir)
        .fails_cleanly(2, &["Cxyz", "A … H"]);
    let m = write_batch(
        &dir,
        &format!("{base}[[synthetic]]\nclass = \"C\"\ncount = 1000000000\nlength_m = 100\nspacing_m = 0.25\n"),
    );
    ridelab(&["batch", &m])
        .opt("--out", "out")
        .in_dir(&dir)
        .fails_cleanly(2, &["jobs", "RIDELAB_MAX_JOBS"]);
}

#[test]
fn batch_reruns_a_job_when_a_reading_option_changes_and_retries_failures() {
    let dir = temp_dir("batch-key");
    // An irregular profile: every other interval 0.2 m instead of 0.3 m.
    let mut s = String::from("distance_m,elevation_m\n");
    let mut x = 0.0;
    for i in 0..800 {
        s += &format!("{x},{}\n", 0.003 * (x * 1.7_f64).sin() + 0.001 * (x * 9.1_f64).cos());
        x += if i % 2 == 0 { 0.2 } else { 0.3 };
    }
    std::fs::write(dir.join("irregular.csv"), s).unwrap();
    let manifest = |resample: f64| {
        write_batch(
            &dir,
            &format!(
                "vehicles = [\"golden-car\"]\nspeeds_kmh = [80]\nresample_m = {resample}\nprofiles = [\"irregular.csv\", \"later.csv\"]\n"
            ),
        )
    };
    let iri = |dir: &Path| -> f64 {
        let t = std::fs::read_to_string(dir.join("out/runs.csv")).unwrap();
        let mut lines = t.lines();
        let head: Vec<&str> = lines.next().unwrap().split(',').collect();
        let row: Vec<&str> = lines.next().unwrap().split(',').collect();
        let k = head.iter().position(|h| *h == "iri_left_m_per_km").unwrap();
        row[k].parse().unwrap()
    };
    let m = manifest(0.25);
    // later.csv is missing: that job fails, the batch exits 5, says so and prints its summary.
    let out = ridelab(&["batch", &m])
        .opt("--out", "out")
        .opt("--format", "json")
        .in_dir(&dir)
        .output();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(5), "{err}");
    assert!(err.contains("later.csv") && err.contains("1 of 2 jobs failed"), "{err}");
    let summary: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["failed"], 1);
    let written: Vec<&str> = summary["written"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_str().unwrap())
        .collect();
    assert!(written.iter().any(|w| w.ends_with("runs.csv")) && !written.iter().any(|w| w.contains("deltas")));
    let first = iri(&dir);
    // A one-track road has no right wheel path: an empty cell, never NaN.
    let runs = std::fs::read_to_string(dir.join("out/runs.csv")).unwrap();
    assert!(!runs.contains("NaN") && !runs.contains("inf"), "{runs}");
    // Another resampling spacing is another result: the job runs again.
    let m = manifest(0.1);
    std::fs::copy(dir.join("irregular.csv"), dir.join("later.csv")).unwrap();
    let v = ridelab(&["batch", &m]).opt("--out", "out").in_dir(&dir).format_json();
    assert_eq!(v["ran"], 2, "{v}");
    assert_eq!(v["failed"], 0);
    assert_ne!(iri(&dir), first);
    // Nothing changed: nothing runs.
    let v = ridelab(&["batch", &m]).opt("--out", "out").in_dir(&dir).format_json();
    assert_eq!(v["ran"], 0);
}

// 9, 10. Sizes checked before allocating.

#[test]
fn requests_too_large_for_memory_are_refused_before_allocating() {
    let dir = temp_dir("sizes");
    std::fs::write(
        dir.join("big.erd"),
        "ERDFILEV2.00\n1, 1000000000000000000, 1, 1, 1, 0.25, 0, 0, 0\nUNITS   m\nEND\n0.0\n0.1\n",
    )
    .unwrap();
    ridelab(&["road", "info", "big.erd"])
        .in_dir(&dir)
        .fails_cleanly(2, &["points", "RIDELAB_MAX_POINTS"]);
    let pts = profile_points(&dir);
    // Irregular, so that --resample applies.
    let irregular = write_profile(
        &dir,
        "irr.csv",
        "distance_m,elevation_m",
        pts.iter()
            .enumerate()
            .map(|(i, (d, z))| (d + if i % 2 == 0 { 0.0 } else { 0.1 }, *z)),
    );
    ridelab(&["road", "iri", &irregular])
        .opt("--resample", "1e-9")
        .in_dir(&dir)
        .fails_cleanly(2, &["--resample", "RIDELAB_MAX_POINTS"]);
    ridelab(&["road", "iri", &irregular])
        .opt("--resample", "0")
        .in_dir(&dir)
        .fails_cleanly(2, &["--resample 0 m"]);
    ridelab(&["road", "generate"])
        .opt("--class", "C")
        .opt("--length", "1e9")
        .opt("--spacing", "0.001")
        .in_dir(&dir)
        .fails_cleanly(2, &["RIDELAB_MAX_POINTS"]);
    // A ride at 1 m/h over 1 km would simulate 40 days; at 10 m/h, 4 days, whose series
    // (--out) would fill 11 GB.
    let started = std::time::Instant::now();
    ridelab(&["ride", "golden-car"])
        .opt("--road", "class:C,length=1000")
        .opt("--speed", "0.001")
        .in_dir(&dir)
        .fails_cleanly(2, &["limit of 1000000000", "RIDELAB_MAX_STEPS"]);
    ridelab(&["ride", "golden-car"])
        .opt("--road", "class:C,length=1000")
        .opt("--speed", "0.01")
        .opt("--out", "series")
        .in_dir(&dir)
        .fails_cleanly(2, &["GB", "RIDELAB_MAX_MEMORY_GB"]);
    assert!(started.elapsed().as_secs() < 30, "refused before running");
}

// 11. Interrupted writes leave nothing that looks finished.

#[test]
fn ride_out_cleans_stale_temporaries_and_lists_what_it_wrote() {
    let dir = temp_dir("out-marker");
    let out = dir.join("runs");
    std::fs::create_dir_all(&out).unwrap();
    // A temporary of a process that no longer runs, and one of this (running) process.
    let stale = out.join(".golden-car_80kmh_time.csv.ridelab-4000000000.tmp");
    let live = out.join(format!(".other.csv.ridelab-{}.tmp", std::process::id()));
    std::fs::write(&stale, "partial").unwrap();
    std::fs::write(&live, "in progress").unwrap();
    std::fs::write(out.join("ridelab-outputs.json"), "{\"stale\": true}").unwrap();
    let v = ridelab(&["ride", "golden-car"])
        .opt("--road", "class:C,length=200")
        .opt("--speed", "80")
        .opt("--out", "runs")
        .in_dir(&dir)
        .output();
    assert!(v.status.success(), "{}", stderr(&v));
    assert!(!stale.exists(), "the dead process's temporary is removed");
    assert!(live.exists(), "a running process's temporary is left alone");
    let listing: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("ridelab-outputs.json")).unwrap()).unwrap();
    assert_eq!(listing["complete"], true);
    let files: Vec<&str> = listing["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap())
        .collect();
    assert_eq!(
        files,
        ["golden-car_80kmh_time.csv", "golden-car_80kmh_psd.csv", "ride.json"]
    );
    for f in &files {
        assert!(out.join(f).exists());
    }
    assert!(stderr(&v).contains("wrote 3 files"));
    // 16: column names carry units; numbers are in shortest form.
    let time = std::fs::read_to_string(out.join(files[0])).unwrap();
    let header = time.lines().next().unwrap();
    assert!(header.starts_with("t_s,"), "{header}");
    for name in header.split(',').skip(1) {
        assert!(
            ["_m", "_m_s", "_m_s2", "_n", "_rad", "_rad_s", "_rad_s2"]
                .iter()
                .any(|u| name.ends_with(u)),
            "column {name} names its unit"
        );
    }
    let psd = std::fs::read_to_string(out.join(files[1])).unwrap();
    assert!(psd.lines().next().unwrap().contains("_psd_m2_s4_per_hz"));
}

// 15. Options: negative numbers, strict keys, messages that name the option.

#[test]
fn option_values_are_parsed_strictly_and_errors_name_the_option() {
    let dir = temp_dir("options");
    ridelab(&["ride", "golden-car"])
        .opt("--bump", "step:0.01")
        .opt("--speed", "-10")
        .in_dir(&dir)
        .fails_cleanly(2, &["--speed -10 km/h must be > 0"]);
    for (road, part) in [
        ("class:C,seed=-3", "seed '-3'"),
        ("class:C,seed=1.9", "seed '1.9'"),
        ("class:Cxyz", "class 'Cxyz'"),
        ("class:C,length=-5", "length '-5'"),
        ("class:C,seed=1,seed=2", "seed is given twice"),
    ] {
        ridelab(&["ride", "golden-car"])
            .opt("--road", road)
            .opt("--speed", "80")
            .in_dir(&dir)
            .fails_cleanly(2, &[part]);
    }
    let pts = profile_points(&dir);
    let p = write_profile(&dir, "p.csv", "distance_m,elevation_m", pts.into_iter());
    ridelab(&["road", "iri", &p])
        .opt("--segment", "1e-6")
        .in_dir(&dir)
        .fails_cleanly(2, &["--segment", "shorter than the profile spacing"]);
    let mut s = String::from("time,seat_z\n");
    for i in 0..1000 {
        s += &format!("{},{}\n", i as f64 / 250.0, (i as f64 * 0.1).sin());
    }
    std::fs::write(dir.join("seat.csv"), s).unwrap();
    ridelab(&["comfort", "seat.csv"])
        .opt("--fs", "250")
        .in_dir(&dir)
        .fails_cleanly(2, &["'time'", "drop --fs"]);
}

// A second campaign (603 cases against the fixed binary) found these; each is pinned here.

#[test]
fn header_units_in_words_and_per_column_units_are_honoured() {
    let dir = temp_dir("unit-words");
    let pts = profile_points(&dir);
    let metres = write_profile(&dir, "m.csv", "distance_m,elevation_m", pts.iter().copied());
    let reference = overall_iri(&dir, &[&metres]);
    let words = write_profile(
        &dir,
        "words.csv",
        "Distance (feet),Elevation (inches)",
        pts.iter().map(|(d, z)| (d / 0.3048, z / 0.0254)),
    );
    let iri = overall_iri(&dir, &[&words]);
    assert!((iri - reference).abs() < 1e-9 * reference, "{iri} vs {reference}");
    // A bracketed unit the reader does not know is refused, not read as metres.
    write_profile(&dir, "furlong.csv", "distance (furlong),elevation", pts.iter().copied());
    ridelab(&["road", "iri", "furlong.csv"])
        .in_dir(&dir)
        .fails_cleanly(2, &["'furlong'", "not a length unit"]);
    // An option that contradicts the header is refused.
    ridelab(&["road", "iri", &metres])
        .opt("--units", "mm")
        .in_dir(&dir)
        .fails_cleanly(2, &["--units mm contradicts", "elevation_m"]);
    // Each wheel path in its own unit; R/L named by whole words, in any order.
    let mut s = String::from("Distance [m],Elevation R [mm],Elevation L [m]\n");
    for (d, z) in &pts {
        s += &format!("{d},{},{z}\n", 1000.0 * 0.5 * z);
    }
    std::fs::write(dir.join("rl.csv"), s).unwrap();
    let v = ridelab(&["road", "iri", "rl.csv"])
        .opt("--segment", "1000")
        .in_dir(&dir)
        .format_json();
    let left = v["overall"]["iri_left_m_per_km"].as_f64().unwrap();
    let right = v["overall"]["iri_right_m_per_km"].as_f64().unwrap();
    assert!(
        (left - reference).abs() < 1e-9 * reference,
        "left {left} vs {reference}"
    );
    assert!((right - 0.5 * reference).abs() < 1e-6 * reference, "right {right}");
}

#[test]
fn erd_channels_are_found_by_whole_labels() {
    let dir = temp_dir("erd-labels");
    let pts = profile_points(&dir);
    let mut s = format!(
        "ERDFILEV2.00\n3, {}, 1, 1, 1, 0.25, 0, 0, 0\nUNITS   m\nLABELS  Lane_Center Left Right\nEND\n",
        pts.len()
    );
    for (_, z) in &pts {
        s += &format!("0.0 {z} {}\n", 2.0 * z);
    }
    std::fs::write(dir.join("lanes.erd"), s).unwrap();
    let metres = write_profile(&dir, "m.csv", "distance_m,elevation_m", pts.iter().copied());
    let reference = overall_iri(&dir, &[&metres]);
    let v = ridelab(&["road", "iri", "lanes.erd"])
        .opt("--segment", "1000")
        .in_dir(&dir)
        .format_json();
    let left = v["overall"]["iri_left_m_per_km"].as_f64().unwrap();
    assert!(
        (left - reference).abs() < 1e-9 * reference,
        "the Left channel, not Lane_Center: {left}"
    );
}

#[test]
fn a_steady_offset_is_removed_and_said_and_a_headerless_record_is_refused() {
    let dir = temp_dir("offset");
    let record = |offset: f64| {
        let mut s = String::from("time,seat_z\n");
        for i in 0..5000 {
            let t = i as f64 / 250.0;
            s += &format!("{t},{}\n", offset + (std::f64::consts::TAU * 4.0 * t).sin());
        }
        s
    };
    std::fs::write(dir.join("plain.csv"), record(0.0)).unwrap();
    std::fs::write(dir.join("gravity.csv"), record(9.80665)).unwrap();
    let a = ridelab(&["comfort", "plain.csv"]).in_dir(&dir).format_json();
    let out = ridelab(&["comfort", "gravity.csv"])
        .opt("--format", "json")
        .in_dir(&dir)
        .output();
    assert!(out.status.success());
    assert!(stderr(&out).contains("steady offset of 9.8"), "{}", stderr(&out));
    let b: Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in ["aw_m_s2", "vdv_m_s175", "mtvv_m_s2"] {
        let (x, y) = (
            a["channels"][0][key].as_f64().unwrap(),
            b["channels"][0][key].as_f64().unwrap(),
        );
        assert!((x - y).abs() < 1e-3 * x, "{key}: {x} without the offset, {y} with it");
    }
    let mut s = String::new();
    for i in 0..500 {
        s += &format!("{},{}\n", i as f64 / 250.0, (i as f64 * 0.1).sin());
    }
    std::fs::write(dir.join("noheader.csv"), s).unwrap();
    ridelab(&["comfort", "noheader.csv"])
        .opt("--fs", "250")
        .in_dir(&dir)
        .fails_cleanly(2, &["header row"]);
    ridelab(&["comfort", "plain.csv"])
        .opt("--duration", "1e308h")
        .in_dir(&dir)
        .fails_cleanly(2, &["at most 24h"]);
    ridelab(&["weighting", "wk"])
        .opt("--fs", "1")
        .in_dir(&dir)
        .fails_cleanly(2, &["above the Nyquist frequency"]);
}

#[test]
fn repeated_parameters_folder_outputs_and_empty_paths_are_refused() {
    let dir = temp_dir("repeats");
    let sweep = ["sweep", "half-car-scooter", "--bump", "circular:0.12", "--speed", "36"];
    ridelab(&sweep)
        .args(["--param", "front_k=1000,2000", "--param", "front_k=3000"])
        .in_dir(&dir)
        .fails_cleanly(2, &["'front_k' is given twice"]);
    let ride = ["ride", "golden-car", "--road", "class:C,length=200", "--speed", "80"];
    ridelab(&ride)
        .args(["--out", "-"])
        .in_dir(&dir)
        .fails_cleanly(2, &["--out '-'", "name a folder"]);
    ridelab(&ride)
        .args(["--out", ""])
        .in_dir(&dir)
        .fails_cleanly(2, &["name a folder"]);
    ridelab(&ride)
        .args(["--report", ""])
        .in_dir(&dir)
        .fails_cleanly(2, &["output path is empty"]);
    assert!(!dir.join("-").exists() && !dir.join("ridelab-outputs.json").exists());
    ridelab(&ride)
        .env("RIDELAB_MAX_MEMORY_GB", "abc")
        .in_dir(&dir)
        .fails_cleanly(2, &["RIDELAB_MAX_MEMORY_GB='abc'"]);
}

#[test]
fn edge_roads_are_driven_or_refused_as_they_should_be() {
    let dir = temp_dir("edges");
    // A step has no length: it is driven, not refused for falling between steps.
    ridelab(&["ride", "golden-car"])
        .opt("--bump", "step:0.01")
        .opt("--speed", "50")
        .in_dir(&dir)
        .format_json();
    // A one-track road under a two-track car: driven, with a warning that there is no roll input.
    let pts = profile_points(&dir);
    let one = write_profile(&dir, "one.csv", "distance_m,elevation_m", pts.iter().copied());
    let out = ridelab(&["ride", "full-car-8dof-sapienza"])
        .opt("--road", &one)
        .opt("--speed", "60")
        .in_dir(&dir)
        .output();
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("no roll input"), "{}", stderr(&out));
    // A flat road has no ISO 8608 class (it read as class H).
    write_profile(
        &dir,
        "flat.csv",
        "distance_m,elevation_m",
        pts.iter().map(|(d, _)| (*d, 0.0)),
    );
    ridelab(&["road", "psd", "flat.csv"])
        .in_dir(&dir)
        .fails_cleanly(2, &["no roughness", "no ISO 8608 fit"]);
    // A moving-average base longer than the road would flatten it.
    ridelab(&["ride", "golden-car"])
        .opt("--road", &one)
        .opt("--speed", "60")
        .opt("--contact", "average:1e9")
        .in_dir(&dir)
        .fails_cleanly(2, &["longer than the road"]);
    // --resample on a regular file resamples it.
    let v = ridelab(&["road", "info", &one])
        .opt("--resample", "0.05")
        .in_dir(&dir)
        .format_json();
    assert_eq!(v["resampled"], true);
    assert!((v["spacing_m"].as_f64().unwrap() - 0.05).abs() < 1e-12);
}

#[cfg(unix)]
#[test]
fn a_full_standard_error_ends_with_the_exit_code_not_a_panic() {
    if !Path::new("/dev/full").exists() {
        return;
    }
    let full = std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_ridelab"))
        .args(["road", "iri", "no-such-file.csv"])
        .stderr(Stdio::from(full))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn a_lag_search_longer_than_the_record_is_refused_at_once() {
    let dir = temp_dir("lag");
    let base = ["half-car-scooter", "--bump", "circular:0.12", "--speed", "36"];
    let out = ridelab(&["ride"]).args(base).opt("--out", "sig").in_dir(&dir).output();
    assert!(out.status.success(), "{}", stderr(&out));
    let started = std::time::Instant::now();
    for lag in ["1e308", "-1"] {
        ridelab(&["calibrate"])
            .args(base)
            .opt("--param", "tyre_k=20000:200000")
            .opt("--signals", "sig/half-car-scooter_36kmh_time.csv")
            .opt("--max-lag-s", lag)
            .in_dir(&dir)
            .fails_cleanly(2, &["--max-lag-s", "duration"]);
    }
    assert!(started.elapsed().as_secs() < 30);
}
