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
        ran.stderr.contains("wrote") && ran.stderr.contains("(24 runs)"),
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
    // Charts: a distribution and a_w against MRI per seat, Δ a_w and Δ σ_F against MRI.
    assert_eq!(html.matches("<div class=\"chart\" data-chart=").count(), 6);
    assert!(html.contains("distribution of a_w over the roads") && html.contains("against the road's MRI"));
    // The worst roads: six at 90 km/h with point contact, each linked to its job file.
    let worst = &html[html.find("<h3>The worst roads</h3>").unwrap()..];
    let worst = &worst[..worst.find("</table>").unwrap()];
    assert_eq!(worst.matches("<a href=\"runs/").count(), 6, "{worst}");
    for link in worst.split("<a href=\"").skip(1) {
        let file = &link[..link.find('"').unwrap()];
        assert!(out.join(file).is_file(), "{file}");
    }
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
    assert_eq!(links.len(), 6);
    for link in links {
        assert!(link.starts_with(&format!("{}/runs/", folder.display())), "{link}");
        assert!(std::path::Path::new(link).is_file(), "{link}");
    }
    // Standard output, and the refusals.
    let to_stdout = ridelab(&["report", out.to_str().unwrap()]).opt("--out", "-").ok();
    assert!(to_stdout.stdout.starts_with("<!DOCTYPE html>"));
    ridelab(&["report", dir.to_str().unwrap()]).fails_cleanly(2, &["no runs.csv here", "ridelab batch --out"]);
    ridelab(&["report", manifest.to_str().unwrap()]).fails_cleanly(2, &["a file", "ridelab ride"]);
    std::fs::write(dir.join("runs.csv"), "a,b\n1,2\n").unwrap();
    ridelab(&["report", dir.to_str().unwrap()]).fails_cleanly(2, &["not a batch's runs table", "no column road"]);
}
