//! `ridelab report`: the HTML report of a batch's results folder.

use super::common::{ridelab, temp_dir};

#[test]
fn a_batch_gets_a_report_of_its_results() {
    let dir = temp_dir("report");
    let manifest = dir.join("batch.toml");
    std::fs::write(
        &manifest,
        r#"
vehicles = ["planar-12dof-iso5982"]
speeds_kmh = [60, 90]
contacts = ["point", "cams"]
[[synthetic]]
class = "C"
count = 6
length_m = 100
spacing_m = 0.025
seed = 3
"#,
    )
    .unwrap();
    let out = dir.join("results");
    ridelab(&["batch", manifest.to_str().unwrap()])
        .opt("--out", out.to_str().unwrap())
        .ok();
    let ran = ridelab(&["report", out.to_str().unwrap()]).ok();
    assert!(
        ran.stderr.contains("wrote") && ran.stderr.contains("(24 runs; 6 ride pages in"),
        "{}",
        ran.stderr
    );
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>") && html.trim_end().ends_with("</html>"));
    assert!(html.contains("6 roads × 1 vehicle — 24 rides"), "title line");
    // Per seat × run kind a summary row: 2 seats × 4 kinds.
    let summary = &html[html.find("<h3>Summary</h3>").unwrap()..html.find("</section>").unwrap()];
    assert_eq!(summary.matches("<td>driver_seat_acceleration</td>").count(), 4);
    assert!(summary.contains("mean Δ a_w, driver_seat_acceleration [%]"));
    // Charts: a distribution and a_w against MRI per seat, a distribution of σ_F per tyre, Δ a_w
    // and Δ σ_F against MRI.
    assert_eq!(html.matches("<div class=\"chart\" data-chart=").count(), 8);
    assert!(html.contains("distribution of a_w over the roads") && html.contains("against the road's MRI"));
    assert!(html.contains("tyre front: distribution of the dynamic force σ_F over the roads"));
    // The worst roads: six at 90 km/h with point contact, each linked to its job file and to
    // its ride page, the job driven again.
    let worst = &html[html.find("<h3>The worst roads</h3>").unwrap()..];
    let worst = &worst[..worst.find("</table>").unwrap()];
    assert_eq!(worst.matches("<a href=\"runs/").count(), 6, "{worst}");
    assert_eq!(worst.matches("<a href=\"rides/").count(), 6, "{worst}");
    for link in worst.split("<a href=\"").skip(1) {
        let file = &link[..link.find('"').unwrap()];
        assert!(out.join(file).is_file(), "{file}");
    }
    // A ride page is the ride report of the job's road: every speed × contact model, its figures
    // along the road; the same page as the job file's own report.
    let page = std::fs::read_to_string(out.join("rides/000002.html")).unwrap();
    assert!(
        page.contains("synthetic class C") && page.contains("seed=5"),
        "the job's road"
    );
    for run in ["60 km/h, point", "60 km/h, cams", "90 km/h, point", "90 km/h, cams"] {
        assert!(page.contains(run), "{run}");
    }
    let alone = dir.join("job2.html");
    ridelab(&["report", out.join("runs/000002.json").to_str().unwrap()])
        .opt("--out", alone.to_str().unwrap())
        .ok();
    assert_eq!(std::fs::read_to_string(&alone).unwrap(), page);
    // By default a job's page goes where the batch report puts it; from another folder too.
    std::fs::remove_file(out.join("rides/000002.html")).unwrap();
    ridelab(&["report", out.join("runs/000002.json").to_str().unwrap()])
        .in_dir(&std::env::temp_dir())
        .ok();
    assert_eq!(std::fs::read_to_string(out.join("rides/000002.html")).unwrap(), page);
    // A copy of a job file under another name is not that job's.
    std::fs::copy(out.join("runs/000005.json"), out.join("runs/000001.json.bak")).unwrap();
    std::fs::copy(out.join("runs/000005.json"), dir.join("000001.json")).unwrap();
    ridelab(&["report", dir.join("000001.json").to_str().unwrap()])
        .fails_cleanly(2, &["000001.json", "runs/NNNNNN.json"]);
    std::fs::remove_file(out.join("runs/000001.json.bak")).unwrap();
    // A job's rides, held at once with their time histories, are bounded together: refused
    // before any is driven, nothing written.
    let bounded = dir.join("bounded.html");
    ridelab(&["report", out.join("runs/000003.json").to_str().unwrap()])
        .opt("--out", bounded.to_str().unwrap())
        .env("RIDELAB_MAX_MEMORY_GB", "0.001")
        .fails_cleanly(
            2,
            &[
                "driven again with its time histories (4 rides)",
                "RIDELAB_MAX_MEMORY_GB",
            ],
        );
    assert!(!bounded.exists());
    // The page never replaces what it is drawn from.
    for target in ["runs.csv", "batch.json", "runs/000000.json", "rides/notes.txt"] {
        let t = out.join(target);
        let before = std::fs::read(&t).ok();
        ridelab(&["report", out.to_str().unwrap(), "--no-ride-pages"])
            .opt("--out", t.to_str().unwrap())
            .fails_cleanly(2, &["--out", "a file of the results it is drawn from"]);
        assert_eq!(std::fs::read(&t).ok(), before, "{target}");
    }
    ridelab(&["report", out.join("runs/000000.json").to_str().unwrap()])
        .opt("--out", out.join("runs/000000.json").to_str().unwrap())
        .fails_cleanly(2, &["--out", "the input itself"]);
    ridelab(&["report", out.to_str().unwrap()])
        .opt("--out", dir.join("no/such/folder.html").to_str().unwrap())
        .fails_cleanly(2, &["--out", "its folder does not exist"]);
    // A job file whose numbers the job no longer gives: no page (the earlier one removed), the
    // reason on the batch page and on stderr; the job file alone is refused.
    let job = out.join("runs/000002.json");
    let kept = std::fs::read_to_string(&job).unwrap();
    let mut doc: serde_json::Value = serde_json::from_str(&kept).unwrap();
    let aw = doc["runs"][0]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .find(|c| c[0] == "driver_seat_acceleration.aw_m_s2")
        .unwrap();
    aw[1] = serde_json::json!(aw[1].as_f64().unwrap() * 1.001);
    std::fs::write(&job, doc.to_string()).unwrap();
    let ran = ridelab(&["report", out.to_str().unwrap()]).ok();
    assert!(ran.stderr.contains("no ride page for runs/000002.json") && ran.stderr.contains("saved numbers"));
    assert!(!out.join("rides/000002.html").exists());
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("not made: ") && html.matches("<a href=\"rides/").count() == 5);
    ridelab(&["report", job.to_str().unwrap()])
        .fails_cleanly(2, &["000002.json", "driven again", "driver_seat_acceleration.aw_m_s2"]);
    std::fs::write(&job, kept).unwrap();
    // Self-contained, tables collapsed with their CSV buttons.
    assert!(!html.contains("src=\"http") && !html.contains("href=\"http"));
    assert!(html.contains("<details class=\"table\"><summary>runs — 24 rows</summary>"));
    // Written elsewhere, the page links to the job files by the folder's absolute path.
    let elsewhere = dir.join("elsewhere.html");
    ridelab(&["report", out.to_str().unwrap()])
        .opt("--out", elsewhere.to_str().unwrap())
        .ok();
    let html = std::fs::read_to_string(&elsewhere).unwrap();
    let folder = std::fs::canonicalize(&out).unwrap();
    let links: Vec<&str> = html
        .split("<a href=\"")
        .skip(1)
        .map(|l| &l[..l.find('"').unwrap()])
        .collect();
    assert_eq!(links.len(), 12);
    for link in links {
        assert!(
            link.starts_with(&format!("{}/runs/", folder.display()))
                || link.starts_with(&format!("{}/rides/", folder.display())),
            "{link}"
        );
        assert!(std::path::Path::new(link).is_file(), "{link}");
    }
    // From the Parquet tables alone: the same figures and worst roads.
    let csv_page = std::fs::read_to_string(out.join("report.html")).unwrap();
    let only_parquet = dir.join("parquet-only");
    std::fs::create_dir_all(&only_parquet).unwrap();
    for f in ["runs.parquet", "deltas.parquet"] {
        std::fs::copy(out.join(f), only_parquet.join(f)).unwrap();
    }
    ridelab(&["report", only_parquet.to_str().unwrap()]).ok();
    let parquet_page = std::fs::read_to_string(only_parquet.join("report.html")).unwrap();
    let section = |page: &str, from: &str, to: &str| {
        let a = page.find(from).unwrap();
        page[a..a + page[a..].find(to).unwrap()].to_string()
    };
    assert_eq!(
        parquet_page.matches("<div class=\"chart\" data-chart=").count(),
        csv_page.matches("<div class=\"chart\" data-chart=").count()
    );
    let roads = |page: &str| {
        let worst = section(page, "<h3>The worst roads</h3>", "</table>");
        worst
            .split("<tr><td>")
            .skip(1)
            .map(|r| r[..r.find('<').unwrap()].to_string())
            .collect::<Vec<_>>()
    };
    assert_eq!(roads(&parquet_page), roads(&csv_page));
    assert_eq!(roads(&csv_page).len(), 6);
    // Without ride pages: none made, none linked.
    std::fs::remove_dir_all(out.join("rides")).unwrap();
    ridelab(&["report", out.to_str().unwrap(), "--no-ride-pages"]).ok();
    assert!(!out.join("rides").exists());
    assert!(
        !std::fs::read_to_string(out.join("report.html"))
            .unwrap()
            .contains("href=\"rides/")
    );
    // Standard output, and the refusals.
    let to_stdout = ridelab(&["report", out.to_str().unwrap()]).opt("--out", "-").ok();
    assert!(to_stdout.stdout.starts_with("<!DOCTYPE html>"));
    ridelab(&["report", dir.to_str().unwrap()]).fails_cleanly(2, &["no runs.csv", "no ridelab-outputs.json"]);
    ridelab(&["report", manifest.to_str().unwrap()]).fails_cleanly(2, &["batch.toml", "not JSON"]);
    std::fs::write(dir.join("runs.csv"), "a,b\n1,2\n").unwrap();
    ridelab(&["report", dir.to_str().unwrap()]).fails_cleanly(2, &["not a batch's runs table", "no column road"]);
}

/// A saved ride (`ridelab ride --format json`, or the `ride.json` of `--out`) gets the report
/// `ridelab ride --report` writes, byte for byte, from any working directory; a saved ride whose
/// numbers a new run does not give again is refused, naming the first difference.
#[test]
fn a_saved_ride_gets_its_report_again() {
    let dir = temp_dir("report-ride");
    let road = dir.join("road.csv");
    ridelab(&["road", "generate", "--class", "C", "--length", "200", "--seed", "4"])
        .opt("-o", road.to_str().unwrap())
        .ok();
    let ride = [
        "ride",
        "golden-car",
        "--road",
        "road.csv",
        "--speed",
        "50,80",
        "--contact",
        "point,average",
        "--segment",
        "50",
    ];
    let direct = ridelab(&ride).in_dir(&dir).opt("--report", "direct.html").ok();
    let saved = ridelab(&ride).in_dir(&dir).opt("--format", "json").ok();
    std::fs::write(dir.join("ride.json"), &saved.stdout).unwrap();
    let doc: serde_json::Value = serde_json::from_str(&saved.stdout).unwrap();
    assert_eq!(doc["command"][0], "ride");
    assert_eq!(
        doc["command"][3], "road.csv",
        "the command line as given, its paths relative"
    );
    // From elsewhere: the relative road path is the saved working directory's.
    let elsewhere = temp_dir("report-ride-elsewhere");
    let page = dir.join("again.html");
    ridelab(&["report", dir.join("ride.json").to_str().unwrap()])
        .in_dir(&elsewhere)
        .opt("--out", page.to_str().unwrap())
        .ok();
    let direct_html = std::fs::read_to_string(dir.join("direct.html")).unwrap();
    assert_eq!(std::fs::read_to_string(&page).unwrap(), direct_html);
    drop(direct);
    // An --out folder holds the same document; its report lands in the folder.
    ridelab(&ride).in_dir(&dir).opt("--out", "series").ok();
    let listing = std::fs::read_to_string(dir.join("series/ridelab-outputs.json")).unwrap();
    assert!(listing.contains("\"ride.json\""), "{listing}");
    ridelab(&["report", dir.join("series").to_str().unwrap()]).ok();
    assert_eq!(
        std::fs::read_to_string(dir.join("series/report.html")).unwrap(),
        direct_html
    );
    // A folder whose run did not finish (no listing) is refused, though an older ride.json
    // would be there.
    std::fs::remove_file(dir.join("series/ridelab-outputs.json")).unwrap();
    ridelab(&["report", dir.join("series").to_str().unwrap()])
        .fails_cleanly(2, &["ridelab-outputs.json", "interrupted"]);
    // The saved ride is never the page's own path.
    ridelab(&["report", dir.join("ride.json").to_str().unwrap()])
        .opt("--out", dir.join("ride.json").to_str().unwrap())
        .fails_cleanly(2, &["the input itself"]);
    assert!(std::fs::read_to_string(dir.join("ride.json")).unwrap().starts_with('{'));
    // The road changed since: refused, nothing written.
    ridelab(&["road", "generate", "--class", "D", "--length", "200", "--seed", "4"])
        .opt("-o", road.to_str().unwrap())
        .ok();
    let target = dir.join("changed.html");
    ridelab(&["report", dir.join("ride.json").to_str().unwrap()])
        .opt("--out", target.to_str().unwrap())
        .fails_cleanly(2, &["ride.json", "does not give its saved numbers", "runs[0]."]);
    assert!(!target.exists());
    // Not a saved ride: a ride's JSON of another command, or no command line.
    std::fs::write(dir.join("other.json"), r#"{"runs": []}"#).unwrap();
    ridelab(&["report", dir.join("other.json").to_str().unwrap()]).fails_cleanly(2, &["not a saved ride"]);
}

/// A batch over a folder of profiles named relative to its manifest, at a speed whose decimal
/// form has every digit: its ride pages are made from any working directory (the batch's
/// settings read back to the bit, the manifest's paths taken from the folder it ran in), and a
/// `batch.json` that asks for more jobs than the limit is refused before any is listed.
#[test]
fn ride_pages_of_a_batch_over_a_folder_from_elsewhere() {
    let dir = temp_dir("report-dirs");
    std::fs::create_dir_all(dir.join("profiles")).unwrap();
    std::fs::create_dir_all(dir.join("cfg")).unwrap();
    for seed in ["1", "2"] {
        ridelab(&["road", "generate", "--class", "D", "--length", "120", "--seed", seed])
            .opt("-o", dir.join(format!("profiles/r{seed}.csv")).to_str().unwrap())
            .ok();
    }
    std::fs::write(
        dir.join("cfg/m.toml"),
        "vehicles = [\"planar-12dof-iso5982\"]\nspeeds_kmh = [117.63331139400017]\nprofile_dirs = [\"../profiles\"]\n",
    )
    .unwrap();
    ridelab(&["batch", "cfg/m.toml", "--out", "out"]).in_dir(&dir).ok();
    let ran = ridelab(&["report", dir.join("out").to_str().unwrap()])
        .in_dir(&std::env::temp_dir())
        .ok();
    assert!(ran.stderr.contains("2 ride pages"), "{}", ran.stderr);
    assert!(dir.join("out/rides/000000.html").is_file() && dir.join("out/rides/000001.html").is_file());
    // batch.json asking for a billion synthetic roads: refused at once, not listed.
    let saved = std::fs::read_to_string(dir.join("out/batch.json")).unwrap();
    let mut doc: serde_json::Value = serde_json::from_str(&saved).unwrap();
    doc["manifest"]["synthetic"] =
        serde_json::json!([{"class": "C", "count": 1_000_000_000u64, "length_m": 100.0, "spacing_m": 0.05}]);
    std::fs::write(dir.join("out/batch.json"), doc.to_string()).unwrap();
    let started = std::time::Instant::now();
    ridelab(&["report", dir.join("out/runs/000000.json").to_str().unwrap()]).fails_cleanly(2, &["jobs", "limit"]);
    assert!(started.elapsed().as_secs() < 20);
}
