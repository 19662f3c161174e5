//! Plots and the HTML report as a reader sees them (issue item 17): every series in a figure has
//! its own style, legends stay off the data, log axes span a readable range, tick labels carry no
//! rounding residue and stay inside the figure, texts do not overprint one another, and the
//! report shows its figures before its tables, with long tables collapsed.
//!
//! The SVG is read back with a small parser: `<polyline>` strokes (colour and dash pattern) and
//! `<text>` elements with a box estimated from the font size (DejaVu Sans advance widths by character class).

use crate::common;

use ridelab::report::html::{RideReport, ride_report};
use ridelab::report::plot::{Panel, Series, road_psd_panel, svg};
use ridelab::ride::{Record, Request};
use ridelab::road::contact::Contact;
use ridelab::road::synth::{RoadSpec, generate};

/// The value of attribute `name` in the tag text `tag`.
fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    let len = tag[start..].find('"')?;
    Some(&tag[start..start + len])
}

struct Line {
    stroke: String,
    dash: String,
    points: Vec<(f64, f64)>,
}

/// Every polyline that is not black or grey (the axes, grid and reference lines).
fn coloured_lines(svg: &str) -> Vec<Line> {
    svg.split("<polyline")
        .skip(1)
        .filter_map(|rest| {
            let tag = &rest[..rest.find("/>")?];
            let stroke = attr(tag, "stroke")?.to_ascii_uppercase();
            let hex = u32::from_str_radix(stroke.trim_start_matches('#'), 16).ok()?;
            let (r, g, b) = (hex >> 16, (hex >> 8) & 255, hex & 255);
            if r == g && g == b {
                return None;
            }
            let points = attr(tag, "points")?
                .split_whitespace()
                .filter_map(|p| {
                    let (x, y) = p.split_once(',')?;
                    Some((x.parse().ok()?, y.parse().ok()?))
                })
                .collect();
            Some(Line {
                stroke,
                dash: attr(tag, "stroke-dasharray").unwrap_or("").to_string(),
                points,
            })
        })
        .collect()
}

#[derive(Debug)]
struct Text {
    text: String,
    anchor: String,
    /// Estimated box: left, top, right, bottom.
    bbox: (f64, f64, f64, f64),
}

/// A DejaVu Sans advance width in em, by character class (a little generous).
fn char_em(c: char) -> f64 {
    match c {
        '0'..='9' => 0.64,
        'i' | 'j' | 'l' | '.' | ',' | ':' | ';' | '\'' | '|' | '!' => 0.3,
        'f' | 't' | 'r' | '(' | ')' | '[' | ']' | '-' | '/' | ' ' => 0.42,
        'm' | 'w' => 0.95,
        'M' | 'W' | '×' => 1.0,
        'A'..='Z' => 0.72,
        _ => 0.64,
    }
}

fn texts(svg: &str) -> Vec<Text> {
    svg.split("<text")
        .skip(1)
        .filter_map(|rest| {
            let open = rest.find('>')?;
            let tag = &rest[..open];
            if attr(tag, "transform").is_some() {
                return None; // the rotated y-axis title
            }
            let body = &rest[open + 1..rest.find("</text>")?];
            let text = body
                .trim()
                .replace("&lt;", "<")
                .replace("&gt;", ">")
                .replace("&quot;", "\"")
                .replace("&amp;", "&");
            let x: f64 = attr(tag, "x")?.parse().ok()?;
            let y: f64 = attr(tag, "y")?.parse().ok()?;
            let size: f64 = attr(tag, "font-size")?.parse().ok()?;
            let anchor = attr(tag, "text-anchor").unwrap_or("start").to_string();
            let w = size * text.chars().map(char_em).sum::<f64>();
            let left = match anchor.as_str() {
                "end" => x - w,
                "middle" => x - w / 2.0,
                _ => x,
            };
            let top = match attr(tag, "dy").unwrap_or("") {
                "0.76em" => y,
                "0.5ex" => y - size / 2.0,
                _ => y - size,
            };
            Some(Text {
                text,
                anchor,
                bbox: (left, top, left + w, top + size),
            })
        })
        .collect()
}

fn svg_size(svg: &str) -> (f64, f64) {
    let tag = &svg[svg.find("<svg").unwrap()..];
    let tag = &tag[..tag.find('>').unwrap()];
    (
        attr(tag, "width").unwrap().parse().unwrap(),
        attr(tag, "height").unwrap().parse().unwrap(),
    )
}

fn overlaps(a: (f64, f64, f64, f64), b: (f64, f64, f64, f64)) -> bool {
    a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3
}

/// No text leaves the figure and no two texts overprint each other.
fn assert_texts_readable(svg: &str) {
    let (w, h) = svg_size(svg);
    let t = texts(svg);
    for a in &t {
        let (l, top, r, b) = a.bbox;
        assert!(
            l >= -0.5 && r <= w + 0.5 && top >= -0.5 && b <= h + 0.5,
            "text {a:?} leaves the {w}×{h} figure"
        );
    }
    for (i, a) in t.iter().enumerate() {
        for b in &t[i + 1..] {
            assert!(!overlaps(a.bbox, b.bbox), "texts overprint: {a:?} and {b:?}");
        }
    }
}

/// A tick label's value: `0.01`, `-2.5`, `1.0e-5`, `10⁻⁵`, `2×10⁻⁵`.
fn label_value(s: &str) -> Option<f64> {
    let s = s.replace('−', "-");
    if let Ok(v) = s.parse::<f64>() {
        return Some(v);
    }
    let (mantissa, power) = match s.split_once("×") {
        Some((m, p)) => (m.parse::<f64>().ok()?, p),
        None => (1.0, s.as_str()),
    };
    let exp = power.strip_prefix("10")?;
    let digits: String = exp
        .chars()
        .map(|c| match c {
            '⁻' => Some('-'),
            '⁰' => Some('0'),
            '¹' => Some('1'),
            '²' => Some('2'),
            '³' => Some('3'),
            '⁴' => Some('4'),
            '⁵' => Some('5'),
            '⁶' => Some('6'),
            '⁷' => Some('7'),
            '⁸' => Some('8'),
            '⁹' => Some('9'),
            _ => None,
        })
        .collect::<Option<String>>()?;
    Some(mantissa * 10f64.powi(digits.parse().ok()?))
}

/// The y-axis tick labels (right-aligned numbers).
fn y_ticks(svg: &str) -> Vec<(String, f64)> {
    texts(svg)
        .into_iter()
        .filter(|t| t.anchor == "end")
        .filter_map(|t| label_value(&t.text).map(|v| (t.text, v)))
        .collect()
}

fn speed_contact_series(n_points: usize) -> Vec<Series> {
    let mut out = Vec::new();
    for contact in ["point", "average", "cams"] {
        for (k, speed) in [60.0, 90.0, 120.0].iter().enumerate() {
            let x: Vec<f64> = (0..n_points).map(|i| i as f64).collect();
            let y = x
                .iter()
                .map(|x| (x * 0.05 * (k + 1) as f64).sin() + speed / 100.0)
                .collect();
            out.push(Series {
                label: format!("{speed} km/h, {contact}"),
                x,
                y,
            });
        }
    }
    out
}

#[test]
fn nine_series_get_nine_distinct_styles_and_the_legend_stays_off_the_data() {
    let panel = Panel {
        title: "seat acceleration".into(),
        x_label: "distance [m]".into(),
        y_label: "acceleration [m/s²]".into(),
        series: speed_contact_series(400),
        ..Panel::default()
    };
    let s = svg(&[panel], 1000, 360).unwrap();
    let lines = coloured_lines(&s);
    let data: Vec<&Line> = lines.iter().filter(|l| l.points.len() > 20).collect();
    assert_eq!(data.len(), 9, "one polyline per series");
    let mut styles: Vec<(String, String)> = data.iter().map(|l| (l.stroke.clone(), l.dash.clone())).collect();
    styles.sort();
    styles.dedup();
    assert_eq!(styles.len(), 9, "two series share a style: {styles:?}");
    let mut colours: Vec<&str> = data.iter().map(|l| l.stroke.as_str()).collect();
    colours.sort();
    colours.dedup();
    assert_eq!(colours.len(), 9, "two series share a colour: {colours:?}");
    // Every legend entry is to the right of every data point.
    let right = data
        .iter()
        .flat_map(|l| l.points.iter().map(|p| p.0))
        .fold(f64::NEG_INFINITY, f64::max);
    let t = texts(&s);
    for label in ["60 km/h, point", "120 km/h, cams"] {
        let entry = t.iter().find(|t| t.text == label).expect("legend entry");
        assert!(
            entry.bbox.0 > right,
            "legend {entry:?} over the data (right edge {right})"
        );
    }
    assert_texts_readable(&s);
}

#[test]
fn psd_log_axes_span_at_most_eight_decades() {
    // A generated road has no content above its synthesis band: its Welch PSD falls to 1e-20
    // and below, which stretched the axis over 25–30 decades.
    let (road, _) = generate(&RoadSpec::class('C', 1000.0, 0.025, 2, 7).unwrap()).unwrap();
    let fits = ridelab::roughness::iso8608::fit_profile(&road).unwrap();
    let s = svg(&[road_psd_panel("road PSD".into(), &fits, road.spacing_m)], 900, 500).unwrap();
    let ticks = y_ticks(&s);
    assert!(ticks.len() >= 3, "{ticks:?}");
    let decades = |t: &[(String, f64)]| {
        let (lo, hi) = t.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (_, v)| {
            (a.min(*v), b.max(*v))
        });
        (hi / lo).log10()
    };
    assert!(decades(&ticks) <= 8.0, "{ticks:?}");
    assert_texts_readable(&s);

    // A near-zero value, a zero, a negative and a NaN in log data.
    let x: Vec<f64> = (1..=200).map(|i| i as f64 * 0.5).collect();
    let mut y: Vec<f64> = x.iter().map(|f| 1e-2 / (1.0 + f * f)).collect();
    y[50] = 1e-300;
    y[60] = 0.0;
    y[70] = -1.0;
    y[80] = f64::NAN;
    let panel = Panel {
        title: "PSD".into(),
        x_label: "frequency [Hz]".into(),
        y_label: "PSD [(m/s²)²/Hz]".into(),
        log_x: true,
        log_y: true,
        series: vec![Series {
            label: "psd".into(),
            x,
            y,
        }],
        ..Panel::default()
    };
    let s = svg(&[panel], 900, 400).unwrap();
    let ticks = y_ticks(&s);
    assert!(ticks.len() >= 3, "{ticks:?}");
    assert!(decades(&ticks) <= 8.0, "{ticks:?}");
    // The data's own range (1e-2 down to 2.5e-7) is shown, not clipped.
    assert!(
        ticks.iter().any(|t| t.1 >= 1e-3) && ticks.iter().any(|t| t.1 <= 1e-6),
        "{ticks:?}"
    );
    assert_texts_readable(&s);
}

#[test]
fn ticks_carry_no_rounding_residue_and_stay_inside_the_figure() {
    // Data crossing zero over spans whose steps are not exact in binary; wide values at the
    // ends of the x axis.
    for (lo, hi) in [
        (-0.3, 0.7),
        (-0.7, 0.3),
        (-0.35, 0.35),
        (-1.1, 0.9),
        (-0.06, 0.14),
        (-3.3, 0.3),
        (-0.29, 0.61),
        (-2.2e-3, 1.3e-3),
    ] {
        let n = 101;
        let x: Vec<f64> = (0..n).map(|i| i as f64 * 300.0).collect();
        let y: Vec<f64> = (0..n).map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64).collect();
        let panel = Panel {
            title: format!("{lo} to {hi}"),
            x_label: "x".into(),
            y_label: "y".into(),
            series: vec![Series {
                label: "ramp".into(),
                x,
                y,
            }],
            ..Panel::default()
        };
        let s = svg(&[panel], 900, 360).unwrap();
        let ticks = y_ticks(&s);
        assert!(ticks.len() >= 3, "{lo}..{hi}: {ticks:?}");
        let span = hi - lo;
        for (label, v) in &ticks {
            assert!(
                *v == 0.0 || v.abs() > 1e-6 * span,
                "{lo}..{hi}: tick label {label:?} is rounding residue"
            );
        }
        let mut labels: Vec<&str> = ticks.iter().map(|t| t.0.as_str()).collect();
        labels.dedup();
        assert_eq!(labels.len(), ticks.len(), "{lo}..{hi}: repeated tick labels {ticks:?}");
        assert!(ticks.iter().any(|t| t.1 == 0.0), "{lo}..{hi}: no 0 tick in {ticks:?}");
        assert_texts_readable(&s);
    }
}

#[test]
fn comfort_band_labels_do_not_overprint() {
    // Annex C bands overlap; a narrow a_w range clips several to the same top edge.
    for (lo, hi) in [(0.4, 0.75), (0.53, 0.82), (0.1, 3.0)] {
        let x: Vec<f64> = vec![60.0, 90.0, 120.0];
        let series = ["point", "average", "cams"]
            .iter()
            .enumerate()
            .map(|(k, c)| Series {
                label: format!("a_w, {c}"),
                x: x.clone(),
                y: vec![lo + 0.01 * k as f64, (lo + hi) / 2.0, hi - 0.01 * k as f64],
            })
            .collect();
        let panel = Panel {
            title: "a_w against speed".into(),
            x_label: "speed [km/h]".into(),
            y_label: "a_w [m/s²]".into(),
            series,
            bands: ridelab::comfort::assess::COMFORT_BANDS
                .iter()
                .map(|(a, b, l)| (*a, *b, l.to_string()))
                .collect(),
            ..Panel::default()
        };
        let s = svg(&[panel], 1000, 340).unwrap();
        assert_texts_readable(&s);
        let lines = coloured_lines(&s);
        let mut styles: Vec<(String, String)> = lines.iter().map(|l| (l.stroke.clone(), l.dash.clone())).collect();
        styles.sort();
        styles.dedup();
        assert!(styles.len() >= 3, "{styles:?}");
    }
}

#[test]
fn report_shows_figures_first_and_collapses_long_tables() {
    let car = common::built_in("planar-12dof-iso5982");
    let (road, _) = generate(&RoadSpec::class('C', 300.0, 0.025, 2, 4).unwrap()).unwrap();
    let contacts = [
        Contact::Point,
        Contact::parse("average").unwrap(),
        Contact::parse("cams").unwrap(),
    ];
    let runs: Vec<_> = contacts
        .iter()
        .flat_map(|c| [60.0, 90.0, 120.0].map(|s| (s, *c)))
        .map(|(speed, c)| {
            let request = Request::new(&car, &road, speed).contact(c).segments(15.0);
            ridelab::ride::run(&request.record(Record::Series)).unwrap()
        })
        .collect();
    let html = ride_report(&RideReport {
        vehicle_name: "planar-12dof-iso5982",
        road_name: "class:C,seed=4,length=300,spacing=0.025",
        vehicle: &car,
        profile: &road,
        runs: &runs,
    })
    .unwrap();
    // The browser test's hooks.
    assert!(html.contains("data-plots-rendered=\"pending\"") && html.contains("data-errors=\"0\""));
    assert!(html.matches("<figure class=\"plot\">").count() >= 3);
    assert!(html.matches("<figure class=\"plot interactive\">").count() >= 3);
    assert!(!html.contains("src=\"http") && !html.contains("href=\"http"));
    // The verdict first, then the figures, then the tables.
    let verdict = html.find("<section class=\"verdict\">").unwrap();
    let tables = html.find("<h2>Tables</h2>").unwrap();
    assert!(verdict < html.find("<figure").unwrap());
    assert!(html.rfind("<figure").unwrap() < tables);
    let v = &html[verdict..html[verdict..].find("</section>").unwrap() + verdict];
    assert_eq!(v.matches("<tr><td>").count(), 9, "a row per run");
    assert!(v.contains("worst at") && v.contains("Health (ISO 2631-1 Annex B") && v.contains("Worst road segments"));
    // Every result table is collapsed in a <details> whose summary gives its row count, with a
    // button that saves it as CSV; the 9 × 20 = 180-row segment table is one of them.
    let mut counts = Vec::new();
    for (at, _) in html[tables..].match_indices("<table") {
        let at = at + tables;
        let end = at + html[at..].find("</table>").unwrap();
        let rows = html[at..end].matches("<tr>").count() - 1;
        let open = html[..at].rfind("<details").unwrap();
        assert!(
            html[..at].rfind("</details>").is_none_or(|c| c < open),
            "a table outside <details>"
        );
        let summary = &html[open..at];
        assert!(
            !summary.contains(" open") && summary.contains(&format!("{rows} row")) && summary.contains("save as CSV"),
            "{summary}"
        );
        counts.push(rows);
    }
    assert!(counts.contains(&180), "{counts:?}");
    // The seat accelerations along the road: interactive, 9 runs in 9 styles.
    let fig = html
        .split("<figure class=\"plot interactive\">")
        .find(|f| f.contains("Seat accelerations along the road"))
        .unwrap();
    let fig = &fig[..fig.find("</figure>").unwrap()];
    assert!(fig.contains("Colour: speed (blue 60 km/h, orange 90 km/h, green 120 km/h); line: contact model"));
    let start = fig.find("<script type=\"application/json\"").unwrap();
    let json = &fig[fig[start..].find('>').unwrap() + start + 1..fig.find("</script>").unwrap()];
    let spec: serde_json::Value = serde_json::from_str(json).unwrap();
    let series = spec["series"].as_array().unwrap();
    assert_eq!(series.len(), 9);
    let mut styles: Vec<String> = series
        .iter()
        .map(|s| format!("{} {}", s["colour"], s["dash"]))
        .collect();
    styles.sort();
    styles.dedup();
    assert_eq!(styles.len(), 9, "{styles:?}");
    assert_eq!(spec["unit"], "m/s²");
}
