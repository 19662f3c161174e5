//! The HTML report in headless Chromium (`tests/browser/report.sh`): loads without script errors,
//! every figure renders, nothing is fetched from the network; the page's screenshot is kept in
//! `target/tmp/browser-report/report.png`, and one screenshot per figure of the ride and the batch
//! pages in `target/tmp/browser-report/figures/`, whose pixels are checked here against the
//! hygiene rules that can be measured. When chromium is missing, the script says so on stderr and
//! installs Debian's `chromium` package and its dependencies (no recommended packages) with
//! apt-get if it runs as root, and fails with a message otherwise. Set `RIDELAB_SKIP_BROWSER=1` to
//! skip on a machine without Chromium or root (the test says so).

use std::process::Command;

#[test]
fn html_report_renders_in_headless_chromium() {
    if std::env::var_os("RIDELAB_SKIP_BROWSER").is_some() {
        eprintln!("SKIPPED: RIDELAB_SKIP_BROWSER is set; the HTML report was not checked in a browser");
        return;
    }
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let out = concat!(env!("CARGO_TARGET_TMPDIR"), "/browser-report");
    let status = Command::new(format!("{root}/tests/browser/report.sh"))
        .arg(env!("CARGO_BIN_EXE_ridelab"))
        .arg(out)
        .status()
        .expect("tests/browser/report.sh runs");
    assert!(status.success(), "tests/browser/report.sh failed; see {out}");
    assert!(std::fs::metadata(format!("{out}/report.png")).unwrap().len() > 10_000);
    let mut checked = 0;
    for page in ["ride", "batch"] {
        let dir = format!("{out}/figures");
        let geometry: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(format!("{dir}/{page}.json")).unwrap()).unwrap();
        let figures = geometry.as_array().unwrap();
        assert!(
            figures.len() >= if page == "ride" { 10 } else { 4 },
            "{page}: {} figures",
            figures.len()
        );
        for (k, g) in figures.iter().enumerate() {
            let shot = Screenshot::read(&format!("{dir}/{page}-{k}.png"));
            match check_figure(&shot, g) {
                Ok(summary) => eprintln!("{page} figure {k}: {summary}"),
                Err(e) => panic!("{page} figure {k} ({dir}/{page}-{k}.png): {e}"),
            }
            checked += 1;
        }
    }
    eprintln!("{checked} figure screenshots checked");
}

/// A screenshot's pixels, RGB.
struct Screenshot {
    width: usize,
    height: usize,
    rgb: Vec<[u8; 3]>,
}

impl Screenshot {
    fn read(path: &str) -> Self {
        let mut decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
        decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        let channels = info.color_type.samples();
        assert!(channels >= 3, "{path}: a colour screenshot");
        let rgb = buf[..info.buffer_size()]
            .chunks_exact(channels)
            .map(|p| [p[0], p[1], p[2]])
            .collect();
        Screenshot {
            width: info.width as usize,
            height: info.height as usize,
            rgb,
        }
    }
}

/// A pixel is a series' when within this distance (|Δr| + |Δg| + |Δb|) of its colour and of no
/// other; the series' colours must lie twice as far apart, so no pixel could be two series'.
const COLOUR_TOLERANCE: u32 = 36;
/// A series drew when it has at least this many pixels of its own colour inside a plotting area.
const SERIES_PIXELS: usize = 8;
/// How far outside its plotting area a series' pixel may lie: a marker's radius and a line's
/// anti-aliased edge at the area's border.
const BORDER_PX: f64 = 6.0;
/// The drawn data must fill at least this share of each plotting area's height: an axis over
/// decades or a range the data do not reach would leave it mostly empty.
const DATA_SHARE_OF_HEIGHT: f64 = 0.35;

fn distance(a: [u8; 3], b: [u8; 3]) -> u32 {
    (0..3).map(|i| u32::from(a[i].abs_diff(b[i]))).sum()
}

fn rects(g: &serde_json::Value, key: &str) -> Vec<[f64; 4]> {
    g[key]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            let v: Vec<f64> = r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
            [v[0], v[1], v[2], v[3]]
        })
        .collect()
}

fn inside(r: &[f64; 4], x: f64, y: f64, grow: f64) -> bool {
    x >= r[0] - grow && x < r[2] + grow && y >= r[1] - grow && y < r[3] + grow
}

/// The measurable hygiene rules on one figure's screenshot, with the page's account of where the
/// figure's plotting areas, legends and series lie (`report/page.js`): every series drew pixels
/// of its colour in a plotting area; the series' colours are distinct; no legend lies over a
/// plotting area, and no series' pixel lies outside the plotting areas and legends (so none is
/// under a legend); the data fill a good share of each plotting area's height.
fn check_figure(shot: &Screenshot, g: &serde_json::Value) -> Result<String, String> {
    let (plots, legends) = (rects(g, "plots"), rects(g, "legends"));
    let colours: Vec<[u8; 3]> = g["colours"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            let v: Vec<u8> = c
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_u64().unwrap() as u8)
                .collect();
            [v[0], v[1], v[2]]
        })
        .collect();
    let (w, h) = (g["width"].as_f64().unwrap(), g["height"].as_f64().unwrap());
    if w > shot.width as f64 || h > shot.height as f64 {
        return Err(format!("the figure ({w} × {h} px) is larger than the screenshot"));
    }
    if plots.is_empty() || colours.is_empty() {
        return Err(format!("{} plotting areas, {} series", plots.len(), colours.len()));
    }
    for (i, a) in colours.iter().enumerate() {
        for b in &colours[i + 1..] {
            if distance(*a, *b) < 2 * COLOUR_TOLERANCE {
                return Err(format!("series colours {a:?} and {b:?} are too close to tell apart"));
            }
        }
    }
    for l in &legends {
        for p in &plots {
            if l[0] < p[2] && l[2] > p[0] && l[1] < p[3] && l[3] > p[1] {
                return Err(format!("legend {l:?} over the plotting area {p:?}"));
            }
        }
    }
    let mut own = vec![0usize; colours.len()];
    let mut stray = Vec::new();
    // Per plotting area, the rows holding data.
    let mut rows: Vec<(f64, f64)> = vec![(f64::INFINITY, f64::NEG_INFINITY); plots.len()];
    for y in 0..shot.height {
        for x in 0..shot.width {
            let px = shot.rgb[y * shot.width + x];
            let Some(s) = colours.iter().position(|c| distance(*c, px) <= COLOUR_TOLERANCE) else {
                continue;
            };
            let (fx, fy) = (x as f64 + 0.5, y as f64 + 0.5);
            if let Some(p) = plots.iter().position(|r| inside(r, fx, fy, 0.0)) {
                own[s] += 1;
                rows[p] = (rows[p].0.min(fy), rows[p].1.max(fy));
            } else if !plots.iter().any(|r| inside(r, fx, fy, BORDER_PX))
                && !legends.iter().any(|r| inside(r, fx, fy, 0.0))
            {
                stray.push((x, y));
            }
        }
    }
    if let Some(s) = own.iter().position(|&n| n < SERIES_PIXELS) {
        return Err(format!(
            "series {s} ({:?}) drew {} pixels of its colour",
            colours[s], own[s]
        ));
    }
    if !stray.is_empty() {
        return Err(format!(
            "{} series pixels outside the plotting areas and legends, the first at {:?}",
            stray.len(),
            stray[0]
        ));
    }
    let mut least = f64::INFINITY;
    for (p, (top, bottom)) in plots.iter().zip(&rows) {
        let share = (bottom - top).max(0.0) / (p[3] - p[1]);
        if share < DATA_SHARE_OF_HEIGHT {
            return Err(format!(
                "the data fill {:.0} % of the plotting area {p:?}'s height",
                100.0 * share
            ));
        }
        least = least.min(share);
    }
    Ok(format!(
        "{} series, {} to {} pixels each; the data fill at least {:.0} % of the height",
        colours.len(),
        own.iter().min().unwrap(),
        own.iter().max().unwrap(),
        100.0 * least
    ))
}
