//! The report's interactive figures along the road: drawn in the browser by uPlot 1.6.32
//! (vendored from the npm registry with its MIT licence, `report/vendor/uplot/`, and inlined, so
//! the page still opens offline), zoomed by dragging across a chart (a double click zooms out),
//! read by hovering (the legend under each chart gives every series' value at the cursor, with
//! its unit), a series hidden or shown by clicking its legend entry. Every chart along the road
//! is linked: zooming one sets the same distance range on all, and the cursor follows on all.
//!
//! # The data
//!
//! A series along the road is uniform in distance (a ride's samples are a step of travel apart),
//! but the runs of one chart have different steps (the speed), and uPlot draws the series of one
//! chart on one shared abscissa. So every chart has a grid of buckets of width `w` (at least two
//! of the finest series' steps, and at most [`MAX_BUCKETS`] over the chart's span) with two
//! points each, at a quarter and three quarters of the bucket: each series puts there the
//! smallest and the largest of its samples in the bucket, in the order they occur (a min/max
//! envelope; a bucket with one sample has it at the first point and a gap at the second, drawn
//! through). At the finest step nothing is lost but a shift of the abscissa by up to half a step;
//! on a long road every peak is kept and the zoom shows the envelope. The values travel as
//! little-endian `f32` in base64 (`NaN` for a gap), the abscissa as `(x₀, w, buckets)`; a chart
//! of piecewise-constant values (per segment) carries its boundaries instead.
//!
//! The page's own script (`report/interactive.js`) builds the charts on load, links them, and
//! checks what a browser test can measure: that every series drew pixels of its colour, that the
//! series of a chart differ in colour, that the legend lies outside the plotted area; with the
//! address ending in `#selftest` it zooms the first chart and checks that every other chart
//! followed. It records the results on `<body>` (`tests/browser/report.sh`).

use super::plot::LineStyle;
use base64::Engine as _;
use std::fmt::Write;

/// Buckets of a chart's abscissa at most: two points each, so a series of a chart is at most
/// `2 × MAX_BUCKETS` values (48 KB of `f32`, 64 KB as base64).
pub(crate) const MAX_BUCKETS: usize = 6000;

/// A series uniform along the road: `values[k]` at `start_m + k·step_m`.
#[derive(Debug, Clone)]
pub(crate) struct AlongRoad {
    /// Legend label.
    pub label: String,
    /// Distance of the first value, m.
    pub start_m: f64,
    /// Distance between values, m (> 0).
    pub step_m: f64,
    /// The values, in the chart's unit.
    pub values: Vec<f64>,
    /// Colour and dash pattern.
    pub style: LineStyle,
}

/// A piecewise-constant series: `values[i]` from `bounds_m[i]` to `bounds_m[i + 1]`.
#[derive(Debug, Clone)]
pub(crate) struct Stepped {
    /// Legend label.
    pub label: String,
    /// One value per interval (`NaN`: not available).
    pub values: Vec<f64>,
    /// Colour and dash pattern.
    pub style: LineStyle,
}

/// The series of a chart: along the road, or stepped over shared boundaries.
#[derive(Debug, Clone)]
pub(crate) enum Data {
    /// Uniform series.
    AlongRoad(Vec<AlongRoad>),
    /// Piecewise-constant series over `bounds_m` (increasing).
    Stepped {
        /// Interval boundaries, m.
        bounds_m: Vec<f64>,
        /// The series.
        series: Vec<Stepped>,
    },
    /// Points, no lines: `series[i].values[k]` at `x[k]` (`x` increasing; the `Stepped` type
    /// without its last repeated value).
    Points {
        /// Abscissae, in the chart's x unit.
        x: Vec<f64>,
        /// The series, one value per abscissa (`NaN`: none).
        series: Vec<Stepped>,
    },
}

/// One interactive chart.
#[derive(Debug, Clone)]
pub(crate) struct Chart {
    /// Title above the chart.
    pub title: String,
    /// The x axis: label with unit and the unit alone, and the group of charts zoomed together
    /// ([`Chart::along_road`] sets the road's).
    pub x: Abscissa,
    /// y-axis label with its unit, e.g. `acceleration [m/s²]`.
    pub y_label: String,
    /// The unit of the values, for the legend's read-out, e.g. `m/s²`.
    pub unit: String,
    /// A horizontal reference line at zero, with its legend label (e.g. `0: lift-off`).
    pub zero_line: Option<String>,
    /// Height of the plotting area, px.
    pub height_px: u32,
    /// The series.
    pub data: Data,
}

/// A chart's x axis.
#[derive(Debug, Clone)]
pub(crate) struct Abscissa {
    /// Label with unit, e.g. `distance [m]`.
    pub label: String,
    /// Unit, for the read-out.
    pub unit: String,
    /// Charts with the same group zoom and move their cursors together; `None`: on its own.
    pub link: Option<String>,
}

impl Abscissa {
    /// Distance along the road, every such chart of the page linked.
    pub(crate) fn along_road() -> Self {
        Abscissa {
            label: "distance [m]".into(),
            unit: "m".into(),
            link: Some("road".into()),
        }
    }
}

impl Chart {
    /// Number of series drawn from data (the zero line not counted).
    pub(crate) fn n_series(&self) -> usize {
        match &self.data {
            Data::AlongRoad(s) => s.len(),
            Data::Stepped { series, .. } | Data::Points { series, .. } => series.len(),
        }
    }
}

/// `values` as little-endian `f32` in base64, `None` as `NaN`.
fn encode(values: impl Iterator<Item = Option<f64>>) -> String {
    let mut bytes = Vec::new();
    for v in values {
        // A value beyond `f32`'s range would arrive as an infinity: a gap, as a missing one.
        let x = v.map_or(f32::NAN, |x| x as f32);
        bytes.extend_from_slice(&(if x.is_finite() { x } else { f32::NAN }).to_le_bytes());
    }
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

/// The bucket grid `(x₀, w, buckets)` of uniform series (module docs).
fn grid(series: &[AlongRoad]) -> (f64, f64, usize) {
    let lo = series.iter().map(|s| s.start_m).fold(f64::INFINITY, f64::min);
    let hi = series
        .iter()
        .map(|s| s.start_m + s.step_m * s.values.len().saturating_sub(1) as f64)
        .fold(f64::NEG_INFINITY, f64::max);
    let finest = series.iter().map(|s| s.step_m).fold(f64::INFINITY, f64::min);
    if !(lo.is_finite() && hi.is_finite() && finest.is_finite() && finest > 0.0) {
        return (0.0, 1.0, 0);
    }
    let span = (hi - lo).max(finest);
    let w = (2.0 * finest).max(span / MAX_BUCKETS as f64);
    let buckets = ((span / w).floor() as usize + 1).min(MAX_BUCKETS + 1);
    (lo, w, buckets)
}

/// The min/max envelope of `s` on the grid: two values per bucket, the bucket's extremes in the
/// order they occur.
fn envelope(s: &AlongRoad, x0: f64, w: f64, buckets: usize) -> Vec<Option<f64>> {
    let mut out = vec![None; 2 * buckets];
    if buckets == 0 {
        return out;
    }
    // (index, value) of the bucket's smallest and of its largest finite value.
    type Extremes = ((usize, f64), (usize, f64));
    let mut ext: Vec<Option<Extremes>> = vec![None; buckets];
    for (k, &v) in s.values.iter().enumerate() {
        if !v.is_finite() {
            continue;
        }
        let x = s.start_m + s.step_m * k as f64;
        let b = (((x - x0) / w).floor().max(0.0) as usize).min(buckets - 1);
        ext[b] = Some(match ext[b] {
            None => ((k, v), (k, v)),
            Some((lo, hi)) => (if v < lo.1 { (k, v) } else { lo }, if v > hi.1 { (k, v) } else { hi }),
        });
    }
    for (b, e) in ext.into_iter().enumerate() {
        if let Some(((klo, lo), (khi, hi))) = e {
            if klo == khi {
                out[2 * b] = Some(lo);
            } else if klo < khi {
                (out[2 * b], out[2 * b + 1]) = (Some(lo), Some(hi));
            } else {
                (out[2 * b], out[2 * b + 1]) = (Some(hi), Some(lo));
            }
        }
    }
    out
}

/// `"rgb(r,g,b)"`.
fn css_colour(style: &LineStyle) -> String {
    let (r, g, b) = style.colour;
    format!("rgb({r},{g},{b})")
}

/// The dash pattern as a canvas line dash (px), empty for a solid line.
fn dash(style: &LineStyle) -> Vec<f64> {
    style
        .dash
        .dasharray()
        .map(|d| d.split(' ').filter_map(|x| x.parse().ok()).collect())
        .unwrap_or_default()
}

/// The chart's specification as JSON (what `interactive.js` reads).
fn spec(chart: &Chart) -> serde_json::Value {
    let series = |label: &str, style: &LineStyle, data: String| serde_json::json!({"label": label, "colour": css_colour(style), "dash": dash(style), "data": data});
    let mut v = serde_json::json!({
        "title": chart.title,
        "xlabel": chart.x.label,
        "xunit": chart.x.unit,
        "link": chart.x.link,
        "ylabel": chart.y_label,
        "unit": chart.unit,
        "height": chart.height_px,
        "zero": chart.zero_line,
    });
    match &chart.data {
        Data::AlongRoad(all) => {
            let (x0, w, buckets) = grid(all);
            v["grid"] = serde_json::json!({"x0": x0, "w": w, "n": buckets});
            v["stepped"] = false.into();
            v["series"] = all
                .iter()
                .map(|s| series(&s.label, &s.style, encode(envelope(s, x0, w, buckets).into_iter())))
                .collect();
        }
        Data::Stepped { bounds_m, series: all } => {
            v["x"] = bounds_m.clone().into();
            v["stepped"] = true.into();
            // uPlot's stepped path holds each value to the next point: the last value repeated
            // at the last boundary.
            v["series"] = all
                .iter()
                .map(|s| {
                    let values = s
                        .values
                        .iter()
                        .chain(s.values.last())
                        .map(|x| x.is_finite().then_some(*x));
                    series(&s.label, &s.style, encode(values))
                })
                .collect();
        }
        Data::Points { x, series: all } => {
            v["x"] = x.clone().into();
            v["points"] = true.into();
            v["series"] = all
                .iter()
                .map(|s| {
                    series(
                        &s.label,
                        &s.style,
                        encode(s.values.iter().map(|x| x.is_finite().then_some(*x))),
                    )
                })
                .collect();
        }
    }
    v
}

/// The chart's HTML: a host element and its specification, `id` unique in the page.
pub(crate) fn chart_html(id: usize, chart: &Chart) -> String {
    // No `<` in the JSON of a `<script>` element's text (`</script>` would end it, `<!--` change
    // how the parser reads it): `<` occurs only inside the JSON's strings, written `\u003c`.
    let json = spec(chart).to_string().replace('<', "\\u003c");
    let mut s = String::new();
    let _ = write!(
        s,
        "<div class=\"chart\" data-chart=\"{id}\" data-series=\"{}\"></div>\n<script type=\"application/json\" id=\"chart-{id}\">{json}</script>",
        chart.n_series()
    );
    s
}

/// uPlot's stylesheet and code with its licence, and the page's chart script: once per page,
/// after the charts.
pub(crate) fn runtime() -> String {
    format!(
        "<style>\n{}\n</style>\n<script>\n/* uPlot 1.6.32, https://github.com/leeoniya/uPlot\n{}*/\n{}\n</script>\n<script>\n{}\n</script>\n",
        include_str!("vendor/uplot/uPlot.min.css"),
        include_str!("vendor/uplot/LICENSE").replace("*/", "* /"),
        include_str!("vendor/uplot/uPlot.iife.min.js"),
        include_str!("interactive.js")
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::plot::Dash;

    fn style() -> LineStyle {
        LineStyle {
            colour: (1, 2, 3),
            dash: Dash::Solid,
        }
    }

    #[test]
    fn the_vendored_library_is_the_release_it_names() {
        // The provenance of report/vendor/uplot/README.md: the banner and size of the npm file.
        let js = include_str!("vendor/uplot/uPlot.iife.min.js");
        assert!(js.starts_with("/*! https://github.com/leeoniya/uPlot (v1.6.32) */"));
        assert_eq!(js.len(), 51_081);
        assert_eq!(include_str!("vendor/uplot/uPlot.min.css").len(), 1_857);
        assert!(include_str!("vendor/uplot/LICENSE").starts_with("The MIT License (MIT)"));
    }

    #[test]
    fn at_the_finest_step_the_envelope_keeps_every_sample_in_order() {
        // Buckets of two steps: each holds two samples, written in their order.
        let s = AlongRoad {
            label: "a".into(),
            start_m: 10.0,
            step_m: 0.5,
            values: vec![3.0, 1.0, 2.0, 5.0, 4.0],
            style: style(),
        };
        let (x0, w, n) = grid(std::slice::from_ref(&s));
        assert_eq!((x0, w, n), (10.0, 1.0, 3));
        let e = envelope(&s, x0, w, n);
        assert_eq!(e, [Some(3.0), Some(1.0), Some(2.0), Some(5.0), Some(4.0), None]);
    }

    #[test]
    fn a_long_series_keeps_its_extremes_in_at_most_max_buckets() {
        // 10⁶ samples of a sine with one spike: the envelope has both extremes of every bucket,
        // so the spike and the sine's amplitude survive.
        let n = 1_000_000;
        let mut values: Vec<f64> = (0..n).map(|k| (k as f64 * 1e-3).sin()).collect();
        values[123_457] = 9.0;
        let s = AlongRoad {
            label: "a".into(),
            start_m: 0.0,
            step_m: 0.01,
            values,
            style: style(),
        };
        let (x0, w, n_b) = grid(std::slice::from_ref(&s));
        assert!(n_b <= MAX_BUCKETS + 1, "{n_b}");
        let e = envelope(&s, x0, w, n_b);
        let largest = e.iter().flatten().fold(f64::NEG_INFINITY, |a, b| a.max(*b));
        let smallest = e.iter().flatten().fold(f64::INFINITY, |a, b| a.min(*b));
        assert_eq!(largest, 9.0);
        assert!(smallest < -0.9999, "{smallest}");
        // The spike is in the bucket of its distance.
        let b = ((123_457.0 * 0.01 - x0) / w).floor() as usize;
        assert!(e[2 * b] == Some(9.0) || e[2 * b + 1] == Some(9.0));
    }

    #[test]
    fn the_specification_carries_the_values_as_f32() {
        let chart = Chart {
            title: "t</script>".into(),
            x: Abscissa::along_road(),
            y_label: "y [m]".into(),
            unit: "m".into(),
            zero_line: None,
            height_px: 200,
            data: Data::Stepped {
                bounds_m: vec![0.0, 100.0, 200.0],
                series: vec![Stepped {
                    label: "s".into(),
                    values: vec![1.5, f64::NAN],
                    style: style(),
                }],
            },
        };
        let html = chart_html(7, &chart);
        // No `<` inside the JSON text (a `</script>` or `<!--` in a label would end or change it).
        let json = &html[html.find("application/json").unwrap()..html.rfind("</script>").unwrap()];
        let json = &json[json.find('>').unwrap() + 1..];
        assert!(!json.contains('<') && json.contains("t\\u003c/script>"), "{json}");
        assert_eq!(
            serde_json::from_str::<serde_json::Value>(json).unwrap()["title"],
            "t</script>"
        );
        let v = spec(&chart);
        let b64 = v["series"][0]["data"].as_str().unwrap();
        let bytes = base64::engine::general_purpose::STANDARD.decode(b64).unwrap();
        let f: Vec<f32> = bytes
            .chunks(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        assert_eq!(f.len(), 3);
        assert_eq!(f[0], 1.5);
        assert!(f[1].is_nan() && f[2].is_nan());
        assert_eq!(v["x"], serde_json::json!([0.0, 100.0, 200.0]));
    }
}
