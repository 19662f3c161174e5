//! Line charts rendered to SVG text with plotters (svg backend, the embedded DejaVu Sans font for
//! text metrics, no system fontconfig). Logarithmic axes are drawn by plotting `log10` of the
//! values and labelling ticks with the powers they stand for.
//!
//! What a reader can rely on:
//! - every series of a panel has its own style (colour, and a dash pattern once the colours run
//!   out; [`LineStyle::grid`] encodes a two-way table such as speed × contact model as colour
//!   family × shade and dash), and the legend sits in a column right of the plotting area, never
//!   over the data;
//! - axis ranges ignore non-finite values (and, on a log axis, values ≤ 0); a log axis spans at
//!   most 8 decades, from the largest value down; lines leaving the range are
//!   clipped at its edge;
//! - tick values are whole multiples of a 1–2–5 step (decades, or 1–2–5 within decades, on log
//!   axes), so a tick at zero reads `0`; labels are sized into the figure's margins;
//! - band labels (e.g. the ISO 2631-1 Annex C comfort bands) and reference-line labels (the
//!   ISO 8608 class bounds) that would overprint another label are moved or left out.

use crate::error::Error;
use plotters::coord::Shift;
use plotters::coord::ranged1d::{KeyPointHint, NoDefaultFormatting, Ranged, ValueFormatter};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::ops::Range;
use std::sync::Once;

/// One line.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
}

/// A line's dash pattern.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Dash {
    /// Continuous.
    #[default]
    Solid,
    /// Long dashes.
    Dashed,
    /// Dots.
    Dotted,
    /// Dash, dot.
    DashDot,
}

impl Dash {
    /// The patterns in the order the automatic styles use them.
    pub const ALL: [Dash; 4] = [Dash::Solid, Dash::Dashed, Dash::Dotted, Dash::DashDot];

    /// The pattern's name, for a legend in words.
    pub fn name(self) -> &'static str {
        match self {
            Dash::Solid => "solid",
            Dash::Dashed => "dashed",
            Dash::Dotted => "dotted",
            Dash::DashDot => "dash-dotted",
        }
    }

    /// The SVG `stroke-dasharray` value, `None` for a solid line.
    pub fn dasharray(self) -> Option<&'static str> {
        match self {
            Dash::Solid => None,
            Dash::Dashed => Some("7 4"),
            Dash::Dotted => Some("2 3"),
            Dash::DashDot => Some("9 3 2 3"),
        }
    }
}

/// How one series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct LineStyle {
    /// Colour as red, green, blue.
    pub colour: (u8, u8, u8),
    /// Dash pattern.
    pub dash: Dash,
}

/// Series colours: the Tableau 10 palette without its grey (grey is kept for reference lines).
pub const PALETTE: [(u8, u8, u8); 9] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (188, 189, 34),
    (23, 190, 207),
];

/// Colour families (dark to light) for [`LineStyle::grid`]: blue, orange, green, purple, red.
const FAMILIES: [[(u8, u8, u8); 4]; 5] = [
    [(8, 69, 148), (33, 113, 181), (66, 146, 198), (107, 174, 214)],
    [(140, 45, 4), (217, 72, 1), (241, 105, 19), (253, 141, 60)],
    [(0, 90, 50), (35, 139, 69), (65, 171, 93), (116, 196, 118)],
    [(63, 0, 125), (106, 81, 163), (128, 125, 186), (158, 154, 200)],
    [(153, 0, 13), (203, 24, 29), (239, 59, 44), (251, 106, 74)],
];

impl LineStyle {
    /// The `i`-th automatic style: the nine [`PALETTE`] colours solid, then dashed, dotted and
    /// dash-dotted: 36 distinct styles before they repeat (a panel of more than 36 series has
    /// lines alike; its legend lists about 15).
    pub fn auto(i: usize) -> Self {
        LineStyle {
            colour: PALETTE[i % PALETTE.len()],
            dash: Dash::ALL[(i / PALETTE.len()) % Dash::ALL.len()],
        }
    }

    /// The style of cell (`group`, `member`) of a two-way table of series, e.g. speed ×
    /// contact model: a colour family per group (blue, orange, green, purple, red) and, within
    /// it, a shade and a dash pattern per member. Every cell differs in colour from every
    /// other. `None` beyond 5 groups or 4 members.
    pub fn grid(group: usize, member: usize) -> Option<Self> {
        let colour = *FAMILIES.get(group)?.get(member)?;
        Some(LineStyle {
            colour,
            dash: Dash::ALL[member],
        })
    }
}

/// A log axis spans at most this many decades, counted down from the largest value shown.
pub(crate) const MAX_DECADES: f64 = 8.0;

/// One chart.
#[derive(Debug, Clone, Default)]
pub struct Panel {
    /// Title above the chart.
    pub title: String,
    /// x-axis label with unit.
    pub x_label: String,
    /// y-axis label with unit.
    pub y_label: String,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// Lines.
    pub series: Vec<Series>,
    /// Horizontal reference bands `(low, high, label)` drawn behind the lines (e.g. comfort
    /// classes).
    pub bands: Vec<(f64, f64, String)>,
    /// Styles of the series, in order. Empty, shorter than `series` or with two styles alike:
    /// every series gets [`LineStyle::auto`] instead.
    pub styles: Vec<LineStyle>,
    /// Reference lines (e.g. the ISO 8608 class bounds), drawn thin, dashed and in shades of
    /// grey behind the data and labelled at their right end instead of in the legend. On a log
    /// axis they widen the range by at most one decade above the data; a linear range is the
    /// data's alone (the references' when there is no data).
    pub references: Vec<Series>,
}

/// ISO 8608 class bounds A/B … G/H (w = 2) as lines over `lo..hi` cycles/m, for PSD plots.
pub(crate) fn iso8608_bound_series(lo: f64, hi: f64) -> Vec<Series> {
    use crate::roughness::iso8608::{CLASSES, N0};
    (0..CLASSES.len() - 1)
        .map(|i| {
            // ISO 8608 Table 1 upper limits of Gd(n₀): 32·10⁻⁶ m³ × 4^i.
            let bound = 32e-6 * 4f64.powi(i as i32);
            let line = |n: f64| bound * (n / N0).powi(-2);
            Series {
                label: format!("{}/{} bound", CLASSES[i], CLASSES[i + 1]),
                x: vec![lo, hi],
                y: vec![line(lo), line(hi)],
            }
        })
        .collect()
}

/// A road's Welch displacement PSD per wheel path (from [`crate::roughness::iso8608::fit_profile`])
/// with the ISO 8608 class bounds up to the Nyquist frequency of `spacing_m` as labelled
/// reference lines, on log–log axes.
pub fn road_psd_panel(title: String, fits: &[(&str, crate::roughness::iso8608::Iso8608Fit)], spacing_m: f64) -> Panel {
    let series: Vec<Series> = fits
        .iter()
        .map(|(name, f)| Series {
            label: format!("{name} (Welch)"),
            x: f.psd.iter().map(|v| v.0).collect(),
            y: f.psd.iter().map(|v| v.1).collect(),
        })
        .collect();
    Panel {
        title,
        x_label: "spatial frequency [cycles/m]".into(),
        y_label: "Gd [m³]  (dashed: ISO 8608 class bounds)".into(),
        log_x: true,
        log_y: true,
        series,
        references: iso8608_bound_series(0.011, 0.5 / spacing_m)
            .into_iter()
            .map(|s| Series {
                label: s.label.trim_end_matches(" bound").to_string(),
                ..s
            })
            .collect(),
        ..Panel::default()
    }
}

/// The continuous index along the road (every wheel path's IRI and the MRI of two, from
/// [`crate::roughness::continuous::continuous_iri`]), decimated to keep its peaks, with the
/// localized-roughness threshold as a labelled reference line.
pub fn continuous_panel(title: String, c: &crate::roughness::continuous::Continuous, threshold_m_per_km: f64) -> Panel {
    let x: Vec<f64> = (0..c.len()).map(|i| c.centre_m(i)).collect();
    let mut lines: Vec<(String, &[f64])> = c
        .tracks
        .iter()
        .map(|(name, v)| (format!("IRI {name}"), v.as_slice()))
        .collect();
    if let Some(mri) = &c.mri_m_per_km {
        lines.push(("MRI".to_string(), mri.as_slice()));
    }
    let series = lines
        .into_iter()
        .map(|(label, y)| {
            let (x, y) = decimate(&x, y, 2000);
            Series { label, x, y }
        })
        .collect();
    let (first, last) = (c.centre_m(0), c.centre_m(c.len().saturating_sub(1)));
    Panel {
        title,
        x_label: "distance [m] (window centres)".into(),
        y_label: format!("continuous IRI over {:.3} m [m/km]", c.base_m),
        series,
        references: vec![Series {
            label: format!("threshold {threshold_m_per_km:.3} m/km"),
            x: vec![first, last],
            y: vec![threshold_m_per_km; 2],
        }],
        ..Panel::default()
    }
}

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        // The font is embedded; registration fails only for a malformed font file.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            include_bytes!("../../../../assets/fonts/DejaVuSans.ttf"),
        );
    });
}

/// Reduces a long series to at most `2·buckets` points, keeping each bucket's minimum and
/// maximum so that peaks stay visible.
pub fn decimate(x: &[f64], y: &[f64], buckets: usize) -> (Vec<f64>, Vec<f64>) {
    if x.len() <= 2 * buckets {
        return (x.to_vec(), y.to_vec());
    }
    let per = x.len().div_ceil(buckets);
    let (mut xo, mut yo) = (Vec::new(), Vec::new());
    for (cx, cy) in x.chunks(per).zip(y.chunks(per)) {
        let (imin, imax) = cy.iter().enumerate().fold((0, 0), |(a, b), (i, v)| {
            (if *v < cy[a] { i } else { a }, if *v > cy[b] { i } else { b })
        });
        for i in if imin <= imax { [imin, imax] } else { [imax, imin] } {
            xo.push(cx[i]);
            yo.push(cy[i]);
        }
    }
    (xo, yo)
}

/// Renders panels stacked vertically into one SVG document.
pub fn svg(panels: &[Panel], width_px: u32, panel_height_px: u32) -> Result<String, Error> {
    register_font();
    let width_px = width_px.max(200);
    let panel_height_px = panel_height_px.max(120);
    let mut out = String::new();
    let fail = |e: String| Error::output("plot", e);
    let mut strokes = Vec::new();
    let mut layouts = Vec::new();
    {
        let root = SVGBackend::with_string(&mut out, (width_px, panel_height_px * panels.len().max(1) as u32))
            .into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
        let areas = root.split_evenly((panels.len().max(1), 1));
        for (panel, area) in panels.iter().zip(areas) {
            layouts.push(draw_panel(panel, &area, &mut strokes).map_err(fail)?);
        }
        root.present().map_err(|e| fail(e.to_string()))?;
    }
    Ok(with_layout(&restyle(&out, &strokes), &layouts))
}

/// Where a panel drew, in the SVG's pixels: its plotting area and legend (left, top, right,
/// bottom) and the colours of the data series it drew.
struct PanelLayout {
    plot: (i32, i32, i32, i32),
    legend: Option<(i32, i32, i32, i32)>,
    colours: Vec<(u8, u8, u8)>,
}

/// The panels' layout as attributes of the root `<svg>` element (`data-plot-areas`,
/// `data-legend-areas`: `l,t,r,b;…`; `data-series-colours`: `r,g,b;…`), which the report page
/// reads for the browser test's pixel checks of each figure's screenshot (`report/page.js`).
fn with_layout(svg: &str, layouts: &[PanelLayout]) -> String {
    let rects = |r: &mut dyn Iterator<Item = (i32, i32, i32, i32)>| {
        r.map(|(a, b, c, d)| format!("{a},{b},{c},{d}"))
            .collect::<Vec<_>>()
            .join(";")
    };
    let plots = rects(&mut layouts.iter().map(|l| l.plot));
    let legends = rects(&mut layouts.iter().filter_map(|l| l.legend));
    let mut colours: Vec<(u8, u8, u8)> = Vec::new();
    for c in layouts.iter().flat_map(|l| &l.colours) {
        if !colours.contains(c) {
            colours.push(*c);
        }
    }
    let colours = colours
        .iter()
        .map(|(r, g, b)| format!("{r},{g},{b}"))
        .collect::<Vec<_>>()
        .join(";");
    svg.replacen(
        "<svg ",
        &format!("<svg data-plot-areas=\"{plots}\" data-legend-areas=\"{legends}\" data-series-colours=\"{colours}\" "),
        1,
    )
}

/// Each drawn line is first given a placeholder colour of its own (`#0102xx`, `#0103xx`, …,
/// used for nothing else); here, in one pass, the placeholders become the line's colour and dash
/// pattern, which the plotters SVG backend cannot write itself.
fn restyle(svg: &str, strokes: &[LineStyle]) -> String {
    let mut out = String::with_capacity(svg.len() + svg.len() / 20);
    let mut rest = svg;
    while let Some(i) = rest.find("=\"#01") {
        let (head, tail) = rest.split_at(i);
        out.push_str(head);
        // tail is `="#01GGBB"…`
        let style = tail
            .get(5..9)
            .and_then(|c| u32::from_str_radix(c, 16).ok())
            .and_then(|v| (v >> 8).checked_sub(2).map(|g| (g * 256 + (v & 255)) as usize))
            .and_then(|id| strokes.get(id));
        match style {
            Some(st) if tail.as_bytes().get(9) == Some(&b'"') => {
                let (r, g, b) = st.colour;
                out.push_str(&format!("=\"#{r:02X}{g:02X}{b:02X}\""));
                if let (true, Some(d)) = (head.ends_with(" stroke"), st.dash.dasharray()) {
                    out.push_str(&format!(" stroke-dasharray=\"{d}\""));
                }
                rest = &tail[10..];
            }
            _ => {
                out.push_str(&tail[..5]);
                rest = &tail[5..];
            }
        }
    }
    out.push_str(rest);
    out
}

/// Placeholder colours for 250 × 256 lines; later lines share the first ones' styles.
const PLACEHOLDERS: usize = 250 * 256;

fn placeholder(id: usize) -> RGBColor {
    let id = id % PLACEHOLDERS;
    RGBColor(1, 2 + (id / 256) as u8, (id % 256) as u8)
}

/// Registers `style` for the next line and returns its placeholder colour.
fn next_stroke(strokes: &mut Vec<LineStyle>, style: LineStyle) -> RGBColor {
    let c = placeholder(strokes.len());
    if strokes.len() < PLACEHOLDERS {
        strokes.push(style);
    } else {
        strokes.push(strokes[strokes.len() % PLACEHOLDERS]);
    }
    c
}

const TITLE_FONT: u32 = 20;
const LABEL_FONT: u32 = 14;
const SMALL_FONT: u32 = 12;
/// Distance from the axis line to its tick labels (plotters: twice the tick mark).
const TICK_MARK: i32 = 5;
const MARKER_POINTS: usize = 40;
/// Space below the x-axis title, before the next panel's title.
const BOTTOM: i32 = 10;

fn font(size: u32) -> TextStyle<'static> {
    TextStyle::from(("sans-serif", size as f64).into_font())
}

/// Width and height of `text` in pixels, as the layout measures it.
fn measure(area: &DrawingArea<SVGBackend, Shift>, text: &str, size: u32) -> (i32, i32) {
    if text.is_empty() {
        return (0, size as i32);
    }
    area.estimate_text_size(text, &font(size)).map_or(
        (text.chars().count() as i32 * size as i32 * 6 / 10, size as i32),
        |(w, h)| (w as i32, h as i32),
    )
}

/// `text`, shortened with an ellipsis to at most `max_w` pixels.
fn fit(area: &DrawingArea<SVGBackend, Shift>, text: &str, size: u32, max_w: i32) -> String {
    if measure(area, text, size).0 <= max_w {
        return text.to_string();
    }
    let chars: Vec<char> = text.chars().collect();
    let (mut lo, mut hi) = (0, chars.len());
    while lo < hi {
        let mid = (lo + hi).div_ceil(2);
        let s: String = chars[..mid].iter().collect::<String>() + "…";
        if measure(area, &s, size).0 <= max_w {
            lo = mid;
        } else {
            hi = mid - 1;
        }
    }
    if lo == 0 {
        String::new()
    } else {
        chars[..lo].iter().collect::<String>() + "…"
    }
}

/// One axis in plotted units (`log10` of the value on a log axis), with its ticks.
#[derive(Debug, Clone)]
struct Axis {
    lo: f64,
    hi: f64,
    major: Vec<(f64, String)>,
    minor: Vec<f64>,
}

impl Ranged for Axis {
    type FormatOption = NoDefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let t = (v - self.lo) / (self.hi - self.lo);
        let p = limit.0 as f64 + t * (limit.1 - limit.0) as f64;
        if p.is_finite() {
            p.round().clamp(-1e7, 1e7) as i32
        } else {
            limit.0
        }
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        let mut k: Vec<f64> = self.major.iter().map(|m| m.0).collect();
        if hint.weight().allow_light_points() {
            k.extend(&self.minor);
        }
        k
    }

    fn range(&self) -> Range<f64> {
        self.lo..self.hi
    }
}

impl ValueFormatter<f64> for Axis {
    fn format_ext(&self, v: &f64) -> String {
        self.major
            .iter()
            .find(|m| m.0 == *v)
            .map_or_else(String::new, |m| m.1.clone())
    }
}

/// The step of about `span / target` among 1, 2, 5 × 10ᵏ, with its mantissa.
fn nice_step(span: f64, target: usize) -> (f64, u8) {
    let raw = span / target.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let m = raw / mag;
    if m < 1.5 {
        (mag, 1)
    } else if m < 3.5 {
        (2.0 * mag, 2)
    } else if m < 7.5 {
        (5.0 * mag, 5)
    } else {
        (10.0 * mag, 1)
    }
}

/// A linear tick label: as many decimals as the step needs; scientific for large or small
/// magnitudes.
fn linear_label(v: f64, step: f64, max_abs: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let e = max_abs.log10().floor();
    let s = step.log10().floor();
    if !(-3.0..6.0).contains(&e) {
        let d = (e - s).clamp(0.0, 12.0) as usize;
        format!("{v:.d$e}")
    } else {
        let d = (-s).clamp(0.0, 15.0) as usize;
        format!("{v:.d$}")
    }
}

/// Whole multiples of a 1–2–5 step in `lo..=hi`, about `target` of them, with labels; and the
/// minor ticks between.
fn linear_ticks(lo: f64, hi: f64, target: usize) -> (Vec<(f64, String)>, Vec<f64>, f64) {
    let span = hi - lo;
    if !(span.is_finite() && span > 0.0) {
        return (Vec::new(), Vec::new(), 0.0);
    }
    let (step, mantissa) = nice_step(span, target);
    if !(step.is_finite() && step > 0.0) {
        return (Vec::new(), Vec::new(), 0.0);
    }
    let (i0, i1) = ((lo / step - 1e-9).ceil(), (hi / step + 1e-9).floor());
    if !(i0.is_finite() && i1.is_finite()) || i1 - i0 > 1000.0 {
        return (Vec::new(), Vec::new(), 0.0);
    }
    let values: Vec<f64> = (0..=(i1 - i0) as i64)
        .map(|k| {
            let v = (i0 + k as f64) * step;
            if v.abs() < step * 1e-9 { 0.0 } else { v }
        })
        .filter(|v| *v >= lo && *v <= hi)
        .collect();
    let max_abs = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut major: Vec<(f64, String)> = Vec::new();
    for v in values {
        let label = linear_label(v, step, max_abs);
        if major.last().is_none_or(|m| m.1 != label) {
            major.push((v, label));
        }
    }
    let sub = step / if mantissa == 2 { 4.0 } else { 5.0 };
    let (j0, j1) = ((lo / sub).ceil(), (hi / sub).floor());
    let minor = if j1 - j0 <= 500.0 {
        (0..=(j1 - j0).max(-1.0) as i64)
            .map(|k| (j0 + k as f64) * sub)
            .filter(|v| major.iter().all(|m| (m.0 - v).abs() > sub * 1e-6))
            .collect()
    } else {
        Vec::new()
    };
    (major, minor, step)
}

fn superscript(n: i32) -> String {
    n.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            _ => '⁹',
        })
        .collect()
}

/// The label of `m × 10ᵏ` (m in 1, 2, 5): plain from 0.001 to 10000, else `10⁻⁵`, `2×10⁻⁵`.
fn power_label(m: u32, k: i32) -> String {
    if (-3..=4).contains(&k) {
        let v = m as f64 * 10f64.powi(k);
        format!("{v:.*}", (-k).max(0) as usize)
    } else if m == 1 {
        format!("10{}", superscript(k))
    } else {
        format!("{m}×10{}", superscript(k))
    }
}

/// Ticks of a log axis over `lo..=hi` decades (plotted units), at most about `target` labels.
fn log_ticks(lo: f64, hi: f64, target: usize) -> (Vec<(f64, String)>, Vec<f64>) {
    let target = target.max(2);
    let (k0, k1) = (lo.ceil() as i32, hi.floor() as i32);
    let decades = (k1 - k0 + 1).max(0) as usize;
    let mut minor = Vec::new();
    if decades >= 2 {
        let every = decades.div_ceil(target).max(1) as i32;
        let mut major = Vec::new();
        for k in k0..=k1 {
            if k.rem_euclid(every) == 0 {
                major.push((k as f64, power_label(1, k)));
            } else {
                minor.push(k as f64);
            }
        }
        let thirds = every == 1 && decades * 3 <= target;
        for k in (k0 - 1)..=k1 {
            for j in 2..=9u32 {
                let p = k as f64 + (j as f64).log10();
                if p < lo || p > hi {
                    continue;
                }
                if thirds && (j == 2 || j == 5) {
                    major.push((p, power_label(j, k)));
                } else if every == 1 {
                    minor.push(p);
                }
            }
        }
        major.sort_by(|a, b| a.0.total_cmp(&b.0));
        return (major, minor);
    }
    // Less than two decades: 1–2–5 ticks of the values themselves.
    let (v0, v1) = (10f64.powf(lo), 10f64.powf(hi));
    let (values, small, _) = linear_ticks(v0, v1, target.min(6));
    let major: Vec<(f64, String)> = values
        .into_iter()
        .filter(|v| v.0 > 0.0)
        .map(|(v, l)| (v.log10(), l))
        .collect();
    minor.extend(small.into_iter().filter(|v| *v > 0.0).map(f64::log10));
    (major, minor)
}

impl Axis {
    fn new(lo: f64, hi: f64, log: bool, target: usize) -> Self {
        let (major, minor) = if log {
            log_ticks(lo, hi, target)
        } else {
            let (major, minor, _) = linear_ticks(lo, hi, target);
            (major, minor)
        };
        Axis { lo, hi, major, minor }
    }

    /// The axis with the most ticks (up to `max`) whose labels, `size_of` each, keep `gap`
    /// pixels apart along `pixels`.
    fn fitted(lo: f64, hi: f64, log: bool, pixels: i32, max: usize, size_of: impl Fn(&str) -> i32, gap: i32) -> Self {
        let mut target = max.max(2);
        loop {
            let a = Axis::new(lo, hi, log, target);
            let widest = a.major.iter().map(|m| size_of(&m.1)).max().unwrap_or(0);
            let closest = a
                .major
                .windows(2)
                .map(|w| (w[1].0 - w[0].0) / (hi - lo) * pixels as f64)
                .fold(f64::INFINITY, f64::min);
            if target <= 2 || (a.major.len() <= max.max(2) && closest >= (widest + gap) as f64) {
                return a;
            }
            target -= 1;
        }
    }
}

/// `lo..hi` of finite plotted values: on a log axis at most [`MAX_DECADES`] (padding included)
/// below the top, on a linear one padded by 5 %.
fn axis_range(lo: f64, hi: f64, log: bool, pad: bool) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) {
        return if log { (-1.0, 1.0) } else { (0.0, 1.0) };
    }
    let (lo, hi) = if log {
        (lo.max(hi - MAX_DECADES), hi)
    } else {
        (lo.max(-1e300), hi.min(1e300))
    };
    let span = hi - lo;
    if span <= 0.0 {
        let h = if log {
            0.5
        } else if hi != 0.0 {
            0.1 * hi.abs()
        } else {
            1.0
        };
        return (lo - h, hi + h);
    }
    if !pad {
        return (lo, hi);
    }
    let p = span * if log { 0.03 } else { 0.05 };
    let top = hi + p;
    let bottom = if log { (lo - p).max(top - MAX_DECADES) } else { lo - p };
    (bottom, top)
}

/// Plotted points of a series with `None` at every value the axes cannot show.
fn plotted(s: &Series, log_x: bool, log_y: bool) -> Vec<Option<(f64, f64)>> {
    let t = |v: f64, log: bool| {
        if !v.is_finite() || (log && v <= 0.0) {
            None
        } else if log {
            Some(v.log10())
        } else {
            Some(v)
        }
    };
    s.x.iter()
        .zip(&s.y)
        .map(|(x, y)| Some((t(*x, log_x)?, t(*y, log_y)?)))
        .collect()
}

/// Segment `p`–`q` clipped to the rectangle (Liang–Barsky), or `None` outside it.
fn clip(p: (f64, f64), q: (f64, f64), r: (f64, f64, f64, f64)) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (pk, qk) in [(-dx, p.0 - r.0), (dx, r.1 - p.0), (-dy, p.1 - r.2), (dy, r.3 - p.1)] {
        if pk == 0.0 {
            if qk < 0.0 {
                return None;
            }
        } else {
            let t = qk / pk;
            if pk < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    (t0 <= t1).then_some(((p.0 + t0 * dx, p.1 + t0 * dy), (p.0 + t1 * dx, p.1 + t1 * dy)))
}

/// The visible pieces of a line: consecutive valid points, clipped to the rectangle.
fn visible_runs(pts: &[Option<(f64, f64)>], r: (f64, f64, f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut open = false;
    let inside = |p: (f64, f64)| p.0 >= r.0 && p.0 <= r.1 && p.1 >= r.2 && p.1 <= r.3;
    for (i, p) in pts.iter().enumerate() {
        let Some(p) = *p else {
            open = false;
            continue;
        };
        let next = pts.get(i + 1).copied().flatten();
        match next {
            Some(q) => match clip(p, q, r) {
                Some((a, b)) => {
                    if !open || a != p {
                        runs.push(vec![a]);
                    }
                    if let Some(run) = runs.last_mut() {
                        run.push(b);
                    }
                    open = b == q;
                }
                None => open = false,
            },
            None => {
                if !open && inside(p) {
                    runs.push(vec![p]);
                }
                open = false;
            }
        }
    }
    runs
}

/// A filled marker at `at`: circle, square, triangle or diamond, one per dash pattern.
fn draw_marker<CT: CoordTranslate>(
    area: &DrawingArea<SVGBackend<'_>, CT>,
    at: CT::From,
    dash: Dash,
    colour: RGBColor,
) -> Result<(), String> {
    let style = colour.filled();
    let e = EmptyElement::at(at);
    match dash {
        Dash::Solid => area.draw(&(e + Circle::new((0, 0), 3, style))),
        Dash::Dashed => area.draw(&(e + Rectangle::new([(-3, -3), (3, 3)], style))),
        Dash::Dotted => area.draw(&(e + Polygon::new(vec![(0, -4), (4, 3), (-4, 3)], style))),
        Dash::DashDot => area.draw(&(e + Polygon::new(vec![(0, -4), (4, 0), (0, 4), (-4, 0)], style))),
    }
    .map_err(|e| e.to_string())
}

fn draw_panel(
    p: &Panel,
    area: &DrawingArea<SVGBackend, Shift>,
    strokes: &mut Vec<LineStyle>,
) -> Result<PanelLayout, String> {
    let err = |e: DrawingAreaErrorKind<_>| e.to_string();
    let (w, _) = area.dim_in_pixel();
    let w = w as i32;
    let title = fit(area, &p.title, TITLE_FONT, w - 40);
    let body = if title.is_empty() {
        area.margin(6, 0, 0, 0)
    } else {
        area.titled(&title, font(TITLE_FONT)).map_err(err)?
    };
    let (bw, bh) = body.dim_in_pixel();
    let (bw, bh) = (bw as i32, bh as i32);

    // Styles: as given when complete and distinct, else automatic.
    let styles: Vec<LineStyle> = {
        let given = &p.styles;
        let mut seen = std::collections::HashSet::new();
        let distinct = given.iter().all(|s| seen.insert(*s));
        if given.len() >= p.series.len() && distinct {
            given[..p.series.len()].to_vec()
        } else {
            (0..p.series.len()).map(LineStyle::auto).collect()
        }
    };
    let ref_styles: Vec<LineStyle> = (0..p.references.len())
        .map(|i| {
            let g = (60 + 110 * i / p.references.len().max(2)) as u8;
            LineStyle {
                colour: (g, g, g),
                dash: Dash::Dashed,
            }
        })
        .collect();

    // Ranges.
    let data: Vec<Vec<Option<(f64, f64)>>> = p.series.iter().map(|s| plotted(s, p.log_x, p.log_y)).collect();
    let refs: Vec<Vec<Option<(f64, f64)>>> = p.references.iter().map(|s| plotted(s, p.log_x, p.log_y)).collect();
    let bounds = |lines: &[Vec<Option<(f64, f64)>>]| {
        lines.iter().flatten().flatten().fold(
            (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY),
            |b, (x, y)| (b.0.min(*x), b.1.max(*x), b.2.min(*y), b.3.max(*y)),
        )
    };
    let d = bounds(&data);
    let r = bounds(&refs);
    let has_data = d.0.is_finite();
    let (mut y_lo, mut y_hi) = if has_data { (d.2, d.3) } else { (r.2, r.3) };
    if has_data && r.2.is_finite() && p.log_y {
        // References widen a log axis by at most a decade above the data.
        y_hi = y_hi.max(r.3.min(d.3 + 1.0));
        y_lo = y_lo.min(r.2);
    }
    let (y0, y1) = axis_range(y_lo, y_hi, p.log_y, true);
    // On a log axis, points below its bottom (the decades it leaves out: the numerical floor of
    // a PSD above a band-limited road's highest frequency) are off the scale: gaps, not lines
    // dropping to the axis, and outside the x range.
    let data: Vec<Vec<Option<(f64, f64)>>> = if p.log_y && has_data {
        data.into_iter()
            .map(|line| line.into_iter().map(|pt| pt.filter(|&(_, y)| y >= y0)).collect())
            .collect()
    } else {
        data
    };
    let d = bounds(&data);
    let (x_lo, x_hi) = if d.0.is_finite() { (d.0, d.1) } else { (r.0, r.1) };
    let (x0, x1) = axis_range(x_lo, x_hi, p.log_x, false);

    // Layout: title; plot with its y labels on the left and x labels below; legend column on
    // the right.
    let labelled: Vec<(usize, String)> = if p.series.len() > 1 {
        p.series
            .iter()
            .zip(&data)
            .map(|(s, d)| {
                if d.iter().any(Option::is_some) {
                    s.label.clone()
                } else {
                    format!("{} (no data)", s.label)
                }
            })
            .enumerate()
            .collect()
    } else {
        Vec::new()
    };
    let legend_w = if labelled.is_empty() {
        0
    } else {
        let widest = labelled
            .iter()
            .map(|(_, l)| measure(area, l, LABEL_FONT).0)
            .max()
            .unwrap_or(0);
        (widest + 46).max(90).min((bw * 3 / 10).max(40))
    };
    let label_h = measure(area, "0.1", LABEL_FONT).1;
    let top = 8;
    let x_area = 2 * TICK_MARK + label_h + 6 + label_h + 4;
    let plot_h = (bh - top - x_area - BOTTOM).max(20);
    let y_axis = Axis::fitted(
        y0,
        y1,
        p.log_y,
        plot_h,
        (plot_h / 32).clamp(2, 12) as usize,
        |_| label_h,
        12,
    );
    let y_label_w = y_axis
        .major
        .iter()
        .map(|m| measure(area, &m.1, LABEL_FONT).0)
        .max()
        .unwrap_or(0);
    let y_area = label_h + 8 + y_label_w + 2 * TICK_MARK + 2;
    let left = 4;
    let plot_w_guess = (bw - legend_w - y_area - left - 10).max(40);
    let x_size = |s: &str| measure(area, s, LABEL_FONT).0;
    let mut x_axis = Axis::fitted(
        x0,
        x1,
        p.log_x,
        plot_w_guess,
        (plot_w_guess / 60).clamp(2, 12) as usize,
        x_size,
        16,
    );
    let mut right = 10;
    for m in x_axis.major.iter().rev().take(2) {
        // Room for the half of a tick label that overhangs the plot's right edge.
        let from_edge = (x1 - m.0) / (x1 - x0) * plot_w_guess as f64;
        let overhang = x_size(&m.1) / 2 - from_edge as i32 + 4;
        right = right.max(overhang);
    }
    let plot_w = (bw - legend_w - y_area - left - right).max(40);
    if plot_w != plot_w_guess {
        x_axis = Axis::fitted(x0, x1, p.log_x, plot_w, (plot_w / 60).clamp(2, 12) as usize, x_size, 16);
    }
    let (chart_area, legend_area) = body.split_horizontally(bw - legend_w);

    let mut chart = ChartBuilder::on(&chart_area)
        .margin_top(top)
        .margin_bottom(BOTTOM)
        .margin_left(left)
        .margin_right(right)
        .x_label_area_size(x_area)
        .y_label_area_size(y_area)
        .build_cartesian_2d(x_axis, y_axis)
        .map_err(err)?;
    let (pw, ph) = chart.plotting_area().dim_in_pixel();
    let (pw, ph) = (pw as i32, ph as i32);
    let x_desc = fit(area, &p.x_label, LABEL_FONT, pw);
    let y_desc = fit(area, &p.y_label, LABEL_FONT, ph);
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(font(LABEL_FONT))
        .axis_desc_style(font(LABEL_FONT))
        .bold_line_style(BLACK.mix(0.16))
        .light_line_style(BLACK.mix(0.06))
        .set_all_tick_mark_size(TICK_MARK)
        .draw()
        .map_err(err)?;
    let rect = (x0, x1, y0, y1);
    let px_y = (y1 - y0) / ph.max(1) as f64;
    let px_x = (x1 - x0) / pw.max(1) as f64;

    // Bands behind everything, labelled at the left, top of the visible part first; a label
    // that would overprint another moves down within its band or is left out.
    let small_h = measure(area, "Ag", SMALL_FONT).1 as f64 + 2.0;
    let mut taken: Vec<(f64, f64)> = Vec::new();
    for (i, (lo, hi, label)) in p.bands.iter().enumerate() {
        if hi.is_nan() || (p.log_y && *hi <= 0.0) {
            continue;
        }
        let t = |v: f64| if p.log_y { v.log10() } else { v };
        let a = if p.log_y && *lo <= 0.0 { y0 } else { t(*lo).max(y0) };
        let b = t(*hi).min(y1);
        if b <= a || b.is_nan() || a.is_nan() {
            continue;
        }
        let k = (i % 6) as u8;
        let shade = RGBColor(255 - 12 * k, 245 - 20 * k, 200).mix(0.35);
        chart
            .draw_series(std::iter::once(Rectangle::new([(x0, a), (x1, b)], shade.filled())))
            .map_err(err)?;
        let h = small_h * px_y;
        let mut top_at = b - 2.0 * px_y;
        while top_at > a && top_at - h >= y0 {
            let free = taken.iter().all(|(t0, t1)| top_at - h >= *t1 || top_at <= *t0);
            if free {
                taken.push((top_at - h, top_at));
                let text = fit(area, label, SMALL_FONT, pw - 8);
                chart
                    .plotting_area()
                    .draw(&Text::new(
                        text,
                        (x0 + 4.0 * px_x, top_at),
                        font(SMALL_FONT).color(&RGBColor(70, 60, 40)),
                    ))
                    .map_err(err)?;
                break;
            }
            top_at -= h / 2.0;
        }
    }

    // Reference lines, labelled at their last visible point unless that label would overprint.
    let mut ref_boxes: Vec<(i32, i32, i32, i32)> = Vec::new();
    for (i, (line, s)) in refs.iter().zip(&p.references).enumerate() {
        let colour = next_stroke(strokes, ref_styles[i]);
        let runs = visible_runs(line, rect);
        for run in &runs {
            chart
                .plotting_area()
                .draw(&PathElement::new(run.clone(), colour.stroke_width(1)))
                .map_err(err)?;
        }
        let Some(end) = runs.last().and_then(|r| r.last()).copied() else {
            continue;
        };
        let text = fit(area, &s.label, SMALL_FONT, pw / 3);
        let (tw, th) = measure(area, &text, SMALL_FONT);
        // Above-left of the end point, in pixels of the panel's area.
        let (ex, ey) = chart.backend_coord(&end);
        let (ax, ay) = area.get_base_pixel();
        let (px0, py0) = chart.plotting_area().get_base_pixel();
        let (bx, by) = (ex - 4, ey - 3);
        let b = (bx - tw, by - th, bx, by);
        if b.1 < py0
            || b.0 < px0
            || ref_boxes
                .iter()
                .any(|o| b.0 < o.2 && o.0 < b.2 && b.1 < o.3 && o.1 < b.3)
        {
            continue;
        }
        ref_boxes.push(b);
        area.draw(&Text::new(
            text,
            (bx - ax, by - ay),
            font(SMALL_FONT)
                .color(&RGBColor(80, 80, 80))
                .pos(Pos::new(HPos::Right, VPos::Bottom)),
        ))
        .map_err(err)?;
    }

    // Data.
    let mut legend: Vec<(RGBColor, bool)> = Vec::new();
    let mut drawn_colours = Vec::new();
    for (i, line) in data.iter().enumerate() {
        let colour = next_stroke(strokes, styles[i]);
        let valid = line.iter().flatten().count();
        let markers = valid <= MARKER_POINTS;
        let width = if valid <= 400 { 2 } else { 1 };
        let mut drew = false;
        for run in visible_runs(line, rect) {
            if run.len() >= 2 {
                chart
                    .plotting_area()
                    .draw(&PathElement::new(run, colour.stroke_width(width)))
                    .map_err(err)?;
                drew = true;
            }
        }
        if markers {
            for pt in line.iter().flatten() {
                if pt.0 >= x0 && pt.0 <= x1 && pt.1 >= y0 && pt.1 <= y1 {
                    draw_marker(chart.plotting_area(), *pt, styles[i].dash, colour)?;
                    drew = true;
                }
            }
        }
        if drew {
            drawn_colours.push(styles[i].colour);
        }
        legend.push((colour, markers));
    }
    let (px, py) = chart.plotting_area().get_pixel_range();
    let mut layout = PanelLayout {
        plot: (px.start, py.start, px.end, py.end),
        legend: None,
        colours: drawn_colours,
    };
    if !has_data {
        chart
            .plotting_area()
            .draw(&Text::new(
                "no finite data to show".to_string(),
                ((x0 + x1) / 2.0, (y0 + y1) / 2.0),
                font(LABEL_FONT).pos(Pos::new(HPos::Center, VPos::Center)),
            ))
            .map_err(err)?;
    }

    // Legend: one row per series, in the column right of the plot, from the plot's top.
    if !labelled.is_empty() {
        let row = label_h + 6;
        let rows_fit = ((ph / row).max(1)) as usize;
        let shown = if labelled.len() <= rows_fit {
            labelled.len()
        } else {
            rows_fit - 1
        };
        let text_w = legend_w - 40;
        for (k, (i, label)) in labelled.iter().take(shown).enumerate() {
            let y = top + row / 2 + k as i32 * row;
            let (colour, markers) = legend[*i];
            legend_area
                .draw(&PathElement::new(vec![(6, y), (30, y)], colour.stroke_width(2)))
                .map_err(err)?;
            if markers {
                draw_marker(&legend_area, (18, y), styles[*i].dash, colour)?;
            }
            legend_area
                .draw(&Text::new(
                    fit(area, label, LABEL_FONT, text_w),
                    (36, y),
                    font(LABEL_FONT).pos(Pos::new(HPos::Left, VPos::Center)),
                ))
                .map_err(err)?;
        }
        if shown < labelled.len() {
            let y = top + row / 2 + shown as i32 * row;
            legend_area
                .draw(&Text::new(
                    format!("… {} more", labelled.len() - shown),
                    (36, y),
                    font(LABEL_FONT).pos(Pos::new(HPos::Left, VPos::Center)),
                ))
                .map_err(err)?;
        }
        let rows = (shown + usize::from(shown < labelled.len())) as i32;
        let (lx, ly) = legend_area.get_base_pixel();
        layout.legend = Some((lx, ly + top, lx + legend_w, ly + top + rows * row));
    }
    Ok(layout)
}
