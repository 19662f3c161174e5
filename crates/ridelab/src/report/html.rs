//! The ride report: one self-contained HTML file (inline SVG, inline CSS, no network) with the
//! road profile and its PSD against the ISO 8608 class bounds, the seat accelerations along the
//! road, the weighted-acceleration PSDs, the seat transfer functions, comfort against speed over
//! the ISO 2631-1 Annex C bands, and then the result tables; a table of more than
//! 20 rows (the per-segment table of a long road) is collapsed in a `<details>`
//! element whose summary gives its row count. Runs keep one style throughout: a colour family
//! per speed, a shade and dash pattern per contact model.
//!
//! A short inline script checks on load that every figure rendered (non-zero size) and records the
//! count and any script error on `<body data-plots-rendered=… data-errors=…>`, for the headless
//! browser test (`tests/browser/report.sh`).

use super::data::ReportData;
use super::interactive::{Abscissa, AlongRoad, Chart, Data, Stepped, chart_html};
use super::plot::{Dash, LineStyle, Panel, Series, svg};
use crate::error::Error;
use crate::ride::Ride;
use crate::road::Profile;
use crate::vehicle::Vehicle;
use std::fmt::Write;

/// What the report shows.
pub struct RideReport<'a> {
    /// Vehicle name as given.
    pub vehicle_name: &'a str,
    /// Road as given.
    pub road_name: &'a str,
    /// The vehicle (the first run's parameter set) for the transfer functions.
    pub vehicle: &'a Vehicle,
    /// The road profile.
    pub profile: &'a Profile,
    /// Runs, in the order of the tables; their recorded series ([`crate::ride::Record::Series`])
    /// give the figures along the road.
    pub runs: &'a [Ride],
}

/// Escapes text for HTML.
pub(crate) fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn run_label(r: &Ride) -> String {
    format!("{} km/h, {}", r.speed_kmh, r.contact.name())
}

/// ISO 2631-1 Annex B's health guidance curves (Figure B.1) start at this exposure, s (10 min).
const ANNEX_B_SHORTEST_S: f64 = 600.0;

/// The report pages' stylesheet.
pub(crate) const STYLE: &str = "<style>\
body{font-family:sans-serif;margin:2em auto;max-width:1040px;color:#222}\
table{border-collapse:collapse;margin:0.5em 0 1.5em;font-size:0.85em}\
th,td{border:1px solid #bbb;padding:2px 6px;text-align:right}th{background:#eee}\
td:nth-child(-n+2){text-align:left}figure{margin:1em 0}figcaption{font-weight:bold;margin-bottom:0.3em}\
svg{max-width:100%;height:auto}details{margin:0.5em 0 1em}summary{cursor:pointer;color:#333;font-weight:bold}\
details.table button{margin:0.3em 0;font-size:0.8em}p.key{font-size:0.85em;color:#444;margin:0.2em 0 0.6em}\
div.chart{margin:0.4em 0 1.2em}section.verdict{border:1px solid #bbb;background:#fafafa;padding:0.2em 1em 0.6em;margin:1em 0}\
table.verdict td{text-align:center}table.verdict td:first-child{text-align:left}span.label{font-style:italic;color:#444}</style>";

/// The page's own checks for the browser test (`report/page.js`): script errors, the static
/// figures that rendered, and each figure alone for its screenshot.
pub(crate) fn page_checks() -> String {
    format!("\n<script>\n{}</script>\n", include_str!("page.js"))
}

/// The runs' distinct speeds and contact models, in order of appearance.
fn speeds_and_contacts(runs: &[Ride]) -> (Vec<f64>, Vec<&'static str>) {
    let mut speeds: Vec<f64> = Vec::new();
    let mut contacts: Vec<&str> = Vec::new();
    for run in runs {
        if !speeds.contains(&run.speed_kmh) {
            speeds.push(run.speed_kmh);
        }
        if !contacts.contains(&run.contact.name()) {
            contacts.push(run.contact.name());
        }
    }
    (speeds, contacts)
}

/// One style per run, systematic over speed × contact model: a colour family per speed and a
/// shade and dash pattern per contact model ([`LineStyle::grid`]); automatic styles when there
/// are more speeds or contact models than that encodes.
fn run_styles(runs: &[Ride]) -> Vec<LineStyle> {
    let (speeds, contacts) = speeds_and_contacts(runs);
    let grid: Option<Vec<LineStyle>> = runs
        .iter()
        .map(|run| {
            let si = speeds.iter().position(|s| *s == run.speed_kmh)?;
            let ci = contacts.iter().position(|c| *c == run.contact.name())?;
            LineStyle::grid(si, ci)
        })
        .collect();
    grid.unwrap_or_else(|| (0..runs.len()).map(LineStyle::auto).collect())
}

/// Builds the report: `data::prepare` computes what it shows, `render` draws it.
pub fn ride_report(r: &RideReport) -> Result<String, Error> {
    render(&super::data::prepare(r)?)
}

/// What a figure holds: a static SVG, or interactive charts along the road (`interactive`).
enum Content {
    Svg(String),
    Charts { key: Option<String>, charts: Vec<Chart> },
}

/// One figure of the report: its content, or why it could not be made.
type Figure = (String, Result<Content, String>);

/// The figures of the report, in order, and those that could not be made (shown after them).
#[derive(Default)]
struct Figures {
    drawn: Vec<Figure>,
    unavailable: Vec<Figure>,
}

impl Figures {
    /// Draws `panels` one under the other, `height` px each, under `caption`.
    fn add(&mut self, caption: &str, panels: &[Panel], height: u32) -> Result<(), Error> {
        let s = svg(panels, 1000, height)?;
        let start = s.find("<svg").unwrap_or(0);
        self.drawn
            .push((caption.to_string(), Ok(Content::Svg(s[start..].to_string()))));
        Ok(())
    }

    /// Interactive charts along the road under `caption`, with a sentence on the runs' styles.
    fn add_charts(&mut self, caption: &str, key: Option<String>, charts: Vec<Chart>) {
        if !charts.is_empty() {
            self.drawn
                .push((caption.to_string(), Ok(Content::Charts { key, charts })));
        }
    }

    /// A figure that could not be made, and why.
    fn unavailable(&mut self, caption: &str, reason: &str) {
        self.unavailable.push((caption.to_string(), Err(reason.to_string())));
    }
}

/// Draws the prepared report: the figures (each analysis that could not be made says so in its
/// place), then the tables.
pub(crate) fn render(d: &ReportData) -> Result<String, Error> {
    let mut figures = Figures::default();
    road_figures(d, &mut figures)?;
    seat_figures(d, &mut figures)?;
    tyre_figure(d, &mut figures)?;
    transfer_figure(d, &mut figures)?;
    comfort_against_speed(d, &mut figures)?;
    let mut all = figures.drawn;
    all.extend(figures.unavailable);
    Ok(page(d, &all))
}

/// The road's elevation along each wheel path and its displacement PSD against the ISO 8608
/// class bounds.
fn road_figures(d: &ReportData, figures: &mut Figures) -> Result<(), Error> {
    let p = d.profile;
    // Road: elevation along each wheel path.
    let tracks = p
        .tracks()
        .into_iter()
        .enumerate()
        .map(|(i, (name, z))| AlongRoad {
            label: format!("{name} wheel path"),
            start_m: p.start_m,
            step_m: p.spacing_m,
            values: z.iter().map(|v| v * 1000.0).collect(),
            style: LineStyle::auto(i),
        })
        .collect();
    let mut charts = vec![Chart {
        x: Abscissa::along_road(),
        title: format!("{}: elevation", d.road_name),
        y_label: "elevation [mm]".into(),
        unit: "mm".into(),
        zero_line: None,
        height_px: 240,
        data: Data::AlongRoad(tracks),
    }];
    let segments = segment_charts(d);
    let key = if segments.is_empty() { None } else { style_key(d.runs) };
    charts.extend(segments);
    figures.add_charts("Road profile and its segments", key, charts);
    // Road PSD and the ISO 8608 class bounds.
    let psd_caption = "Road displacement PSD against the ISO 8608 class bounds";
    match &d.road_fits {
        Ok(fits) => figures.add(
            psd_caption,
            &[super::plot::road_psd_panel(
                "displacement PSD".into(),
                fits,
                p.spacing_m,
            )],
            420,
        )?,
        Err(reason) => figures.unavailable(psd_caption, reason),
    }
    Ok(())
}

/// Each seat's acceleration along the road (at the middle of the wheel base) and the PSD of its
/// weighted acceleration, every run in its style.
fn seat_figures(d: &ReportData, figures: &mut Figures) -> Result<(), Error> {
    let p = d.profile;
    // Seats: acceleration along the road, weighted PSDs, comfort against speed.
    let styles = run_styles(d.runs);
    let mut history = Vec::new();
    let mut spectra = Vec::new();
    for (si, seat) in d.seat_names.iter().enumerate() {
        let Some(oi) = d.seat_outputs[si] else { continue };
        let mut h: Vec<AlongRoad> = Vec::new();
        let mut sp = Vec::new();
        let mut st = Vec::new();
        for ((run, style), psd) in d.runs.iter().zip(&styles).zip(&d.seat_psds[si]) {
            let (Some(y), Some(psd)) = (run.series.as_ref().and_then(|s| s.outputs.get(oi)), psd) else {
                continue;
            };
            h.push(AlongRoad {
                label: run_label(run),
                start_m: p.start_m + d.wheelbase_m / 2.0,
                step_m: run.speed_kmh / 3.6 * run.dt_s,
                values: y.clone(),
                style: *style,
            });
            sp.push(Series {
                label: run_label(run),
                x: psd.frequency_hz.clone(),
                y: psd.psd_m2_s4_per_hz.clone(),
            });
            st.push(*style);
        }
        if h.is_empty() {
            continue;
        }
        history.push(Chart {
            x: Abscissa::along_road(),
            title: format!("{seat}: acceleration along the road (middle of the wheel base)"),
            y_label: "acceleration [m/s²]".into(),
            unit: "m/s²".into(),
            zero_line: None,
            height_px: 220,
            data: Data::AlongRoad(h),
        });
        spectra.push(Panel {
            title: format!("{seat}: PSD of the weighted acceleration"),
            x_label: "frequency [Hz]".into(),
            y_label: "PSD [(m/s²)²/Hz]".into(),
            log_x: true,
            log_y: true,
            series: sp,
            styles: st,
            ..Panel::default()
        });
    }
    if !history.is_empty() {
        figures.add_charts("Seat accelerations along the road", style_key(d.runs), history);
        figures.add("Weighted seat acceleration PSDs", &spectra, 340)?;
    }
    Ok(())
}

/// Each wheel's total tyre force (static load plus dynamic force) along the road at the wheel's
/// own position, with the zero line below which a tyre would pull on the road (a tyre with
/// `lift_off` stays on it: zero while airborne), and, when the nonlinear model ran with stops,
/// every stop's force along the road (middle of the wheel base): the stop contacts.
fn tyre_figure(d: &ReportData, figures: &mut Figures) -> Result<(), Error> {
    let p = d.profile;
    let styles = run_styles(d.runs);
    let Some(first) = d.runs.first() else { return Ok(()) };
    let mut charts = Vec::new();
    for (wi, tyre) in first.tyres.iter().enumerate() {
        let ahead = d.wheel_ahead_m.get(wi).copied().unwrap_or(0.0);
        let lines: Vec<AlongRoad> = d
            .runs
            .iter()
            .zip(&styles)
            .filter_map(|(run, style)| {
                let f = run.series.as_ref()?.tyre_forces_n.get(wi)?;
                let t = run.tyres.get(wi)?;
                Some(AlongRoad {
                    label: run_label(run),
                    start_m: p.start_m + ahead,
                    step_m: run.speed_kmh / 3.6 * run.dt_s,
                    values: f.iter().map(|v| (t.static_force_n + v) / 1e3).collect(),
                    style: *style,
                })
            })
            .collect();
        if lines.is_empty() {
            continue;
        }
        charts.push(Chart {
            x: Abscissa::along_road(),
            title: format!("{}: total tyre force along the road (at the wheel)", tyre.wheel),
            y_label: "tyre force [kN]".into(),
            unit: "kN".into(),
            zero_line: Some("0: lift-off".into()),
            height_px: 220,
            data: Data::AlongRoad(lines),
        });
    }
    let mut stop_lines = Vec::new();
    for run in d.runs {
        let Some(series) = run.series.as_ref() else { continue };
        for (stop, f) in run.stops.iter().zip(&series.stop_forces_n) {
            if stop.engagements == 0 {
                continue;
            }
            stop_lines.push(AlongRoad {
                label: format!("{} {} stop, {}", stop.element, stop.side, run_label(run)),
                start_m: p.start_m + d.wheelbase_m / 2.0,
                step_m: run.speed_kmh / 3.6 * run.dt_s,
                values: f.iter().map(|v| v / 1e3).collect(),
                style: LineStyle::auto(stop_lines.len()),
            });
        }
    }
    if !stop_lines.is_empty() {
        charts.push(Chart {
            x: Abscissa::along_road(),
            title: "stop forces along the road (middle of the wheel base): the stop contacts".into(),
            y_label: "stop force [kN]".into(),
            unit: "kN".into(),
            zero_line: None,
            height_px: 200,
            data: Data::AlongRoad(stop_lines),
        });
    }
    figures.add_charts("Tyre forces and stop contacts", style_key(d.runs), charts);
    Ok(())
}

/// The segments' IRI along the road and each seat's a_w per segment, every run in its style
/// (stepped: a value holds over its segment); none when the runs have no segments.
fn segment_charts(d: &ReportData) -> Vec<Chart> {
    let Some(first) = d.runs.first() else { return Vec::new() };
    if first.segments.is_empty() {
        return Vec::new();
    }
    let mut bounds_m: Vec<f64> = first.segments.iter().map(|s| s.start_m).collect();
    bounds_m.extend(first.segments.last().map(|s| s.end_m));
    let mut charts = Vec::new();
    let iri = |side: fn(&crate::ride::SegmentResult) -> Option<f64>, label: &str, i: usize| Stepped {
        label: label.into(),
        values: first.segments.iter().map(|s| side(s).unwrap_or(f64::NAN)).collect(),
        style: LineStyle::auto(i),
    };
    let mut roughness = vec![iri(|s| s.iri_left_m_per_km, "IRI, left", 0)];
    if first.segments.iter().any(|s| s.iri_right_m_per_km.is_some()) {
        roughness.push(iri(|s| s.iri_right_m_per_km, "IRI, right", 1));
    }
    roughness.push(iri(|s| s.mri_m_per_km, "MRI", 2));
    charts.push(Chart {
        x: Abscissa::along_road(),
        title: "IRI and MRI per segment (ASTM E1926)".into(),
        y_label: "roughness [m/km]".into(),
        unit: "m/km".into(),
        zero_line: None,
        height_px: 200,
        data: Data::Stepped {
            bounds_m: bounds_m.clone(),
            series: roughness,
        },
    });
    let styles = run_styles(d.runs);
    for seat in &d.seat_names {
        let series: Vec<Stepped> = d
            .runs
            .iter()
            .zip(&styles)
            .filter(|(run, _)| run.segments.len() == first.segments.len())
            .map(|(run, style)| Stepped {
                label: run_label(run),
                values: run
                    .segments
                    .iter()
                    .map(|s| s.seats.iter().find(|x| &x.name == seat).map_or(f64::NAN, |x| x.aw_m_s2))
                    .collect(),
                style: *style,
            })
            .collect();
        charts.push(Chart {
            x: Abscissa::along_road(),
            title: format!("{seat}: a_w per segment (ISO 2631-1)"),
            y_label: "a_w [m/s²]".into(),
            unit: "m/s²".into(),
            zero_line: None,
            height_px: 200,
            data: Data::Stepped {
                bounds_m: bounds_m.clone(),
                series,
            },
        });
    }
    charts
}

/// What the runs' styles encode, in words: the colour family per speed and the dash pattern per
/// contact model of [`LineStyle::grid`]; `None` for automatic styles.
fn style_key(runs: &[Ride]) -> Option<String> {
    const FAMILY: [&str; 5] = ["blue", "orange", "green", "purple", "red"];
    let (speeds, contacts) = speeds_and_contacts(runs);
    if speeds.len() > FAMILY.len() || contacts.len() > Dash::ALL.len() {
        return None;
    }
    let colours: Vec<String> = speeds
        .iter()
        .zip(FAMILY)
        .map(|(s, f)| format!("{f} {s} km/h"))
        .collect();
    let dashes: Vec<String> = contacts
        .iter()
        .zip(Dash::ALL)
        .map(|(c, dash)| format!("{} {c}", dash.name()))
        .collect();
    Some(format!(
        "Colour: speed ({}); line: contact model ({}). Drag across a chart to zoom (all charts along the \
         road follow), the wheel zooms, shift + drag pans, double-click zooms out; hover to read the values; click a legend entry to hide or show \
         its series.",
        colours.join(", "),
        dashes.join(", ")
    ))
}

/// Seat acceleration per unit road displacement at each wheel.
fn transfer_figure(d: &ReportData, figures: &mut Figures) -> Result<(), Error> {
    let tf_caption = "Transfer functions from each wheel's road input";
    match &d.transfer {
        Ok(t) => {
            let tf: Vec<Panel> = d
                .seat_names
                .iter()
                .zip(&t.gain)
                .filter(|(_, g)| !g.is_empty())
                .map(|(seat, gain)| Panel {
                    title: format!("{seat}: transfer function (set {})", t.set.as_deref().unwrap_or("base")),
                    x_label: "frequency [Hz]".into(),
                    y_label: "|H| [(m/s²)/m]".into(),
                    log_x: true,
                    log_y: true,
                    series: t
                        .wheels
                        .iter()
                        .zip(gain)
                        .map(|(w, g)| Series {
                            label: format!("from {w}"),
                            x: t.frequency_hz.clone(),
                            y: g.clone(),
                        })
                        .collect(),
                    ..Panel::default()
                })
                .collect();
            if !tf.is_empty() {
                figures.add(tf_caption, &tf, 340)?;
            }
        }
        Err(reason) => figures.unavailable(tf_caption, reason),
    }
    Ok(())
}

/// Each seat's a_w against speed per contact model, over the ISO 2631-1 Annex C bands.
fn comfort_against_speed(d: &ReportData, figures: &mut Figures) -> Result<(), Error> {
    let mut contacts: Vec<&'static str> = Vec::new();
    for run in d.runs {
        if !contacts.contains(&run.contact.name()) {
            contacts.push(run.contact.name());
        }
    }
    let mut vs_speed = Vec::new();
    for (si, seat) in d.seat_names.iter().enumerate() {
        let series = contacts
            .iter()
            .map(|c| {
                let pts: Vec<(f64, f64)> = d
                    .runs
                    .iter()
                    .filter(|run| run.contact.name() == *c)
                    .filter_map(|run| run.seats.get(si).map(|s| (run.speed_kmh, s.comfort.aw_m_s2)))
                    .collect();
                Series {
                    label: format!("a_w, {c}"),
                    x: pts.iter().map(|v| v.0).collect(),
                    y: pts.iter().map(|v| v.1).collect(),
                }
            })
            .collect();
        vs_speed.push(Panel {
            title: format!("{seat}: a_w against speed, ISO 2631-1 Annex C bands"),
            x_label: "speed [km/h]".into(),
            y_label: "a_w [m/s²]".into(),
            series,
            // The dash pattern of each contact model as in the figures above.
            styles: (0..contacts.len())
                .map(|ci| LineStyle {
                    colour: super::plot::PALETTE[(ci + 3) % super::plot::PALETTE.len()],
                    dash: Dash::ALL[ci % Dash::ALL.len()],
                })
                .collect(),
            bands: crate::comfort::assess::COMFORT_BANDS
                .iter()
                .map(|(lo, hi, l)| (*lo, *hi, l.to_string()))
                .collect(),
            ..Panel::default()
        });
    }
    if !vs_speed.is_empty() {
        figures.add("Comfort against speed", &vs_speed, 340)?;
    }
    Ok(())
}

/// A result table, collapsed in a `<details>` element whose summary gives its row count, with a
/// button that saves it as CSV from the page (`interactive.js`).
pub(crate) fn section(title: &str, head: &[&str], rows: &[Vec<String>]) -> String {
    let t = table_with_class(head, rows, None);
    let file: String = title
        .to_lowercase()
        .chars()
        .map(|c| if c.is_alphanumeric() { c } else { '-' })
        .collect();
    format!(
        "\n<details class=\"table\"><summary>{} — {} row{}</summary>\n<button type=\"button\" data-file=\"{}.csv\" \
         onclick=\"ridelabCsv(this)\">save as CSV</button>\n{t}\n</details>\n",
        escape(title),
        rows.len(),
        if rows.len() == 1 { "" } else { "s" },
        escape(&file)
    )
}

/// The verdict at the top of the report, in words and numbers: per seat the ISO 2631-1 comfort
/// reaction (Annex C) and a_w in every run, the worst run; the health guidance (Annex B) where
/// it is not "below the caution zone"; the worst road segments; the tyres that left the road and
/// the stops that were reached.
fn verdict(d: &ReportData) -> String {
    let mut out = String::from("\n<section class=\"verdict\"><h2>Verdict</h2>\n");
    let runs = d.runs;
    // Runs × seats: a_w and the Annex C reaction.
    if !d.seat_names.is_empty() && !runs.is_empty() {
        out += "<table class=\"verdict\"><thead><tr><th>run</th>";
        for seat in &d.seat_names {
            let _ = write!(out, "<th>{}: a_w, comfort (Annex C)</th>", escape(seat));
        }
        out += "</tr></thead><tbody>";
        for run in runs {
            let _ = write!(out, "<tr><td>{}</td>", escape(&run_label(run)));
            for seat in &d.seat_names {
                let cell = run.seats.iter().find(|x| &x.name == seat).map_or("-".to_string(), |x| {
                    format!(
                        "{} m/s², <span class=\"label\">{}</span>",
                        super::rows::num(x.comfort.aw_m_s2, 3),
                        escape(x.comfort.comfort_label)
                    )
                });
                let _ = write!(out, "<td>{cell}</td>");
            }
            out += "</tr>";
        }
        out += "</tbody></table>\n<ul>\n";
        for seat in &d.seat_names {
            let worst = runs
                .iter()
                .filter_map(|run| run.seats.iter().find(|x| &x.name == seat).map(|x| (run, x)))
                .max_by(|a, b| a.1.comfort.aw_m_s2.total_cmp(&b.1.comfort.aw_m_s2));
            if let Some((run, x)) = worst {
                let _ = writeln!(
                    out,
                    "<li><b>{}</b>: worst at {}: a_w {} m/s², <i>{}</i> (ISO 2631-1 Annex C); VDV {} m/s^1.75, MTVV {} m/s².</li>",
                    escape(seat),
                    escape(&run_label(run)),
                    super::rows::num(x.comfort.aw_m_s2, 3),
                    escape(x.comfort.comfort_label),
                    super::rows::num(x.comfort.vdv_m_s175, 3),
                    super::rows::num(x.comfort.mtvv_m_s2, 3)
                );
            }
        }
        // Health guidance, Annex B, for the ride's own duration — which the Annex's curves
        // (Figure B.1) cover from 10 min on only.
        let mut zones = Vec::new();
        let (mut assessed, mut short) = (0, 0);
        for run in runs {
            for x in &run.seats {
                let Some(h) = &x.comfort.health_zone else { continue };
                if h.exposure_s < ANNEX_B_SHORTEST_S {
                    short += 1;
                    continue;
                }
                assessed += 1;
                let worst = [Some(h.b1), Some(h.b2), h.vdv]
                    .into_iter()
                    .flatten()
                    .max_by_key(|z| match z {
                        crate::comfort::assess::Zone::Below => 0,
                        crate::comfort::assess::Zone::Within => 1,
                        crate::comfort::assess::Zone::Above => 2,
                    });
                if let Some(z) = worst.filter(|z| *z != crate::comfort::assess::Zone::Below) {
                    zones.push(format!(
                        "{}, {}: {} the caution zone",
                        x.name,
                        run_label(run),
                        z.as_str()
                    ));
                }
            }
        }
        let health = if assessed == 0 && short > 0 {
            "not assessed: the guidance covers daily exposures of 10 min and more, and the rides are shorter \
             (the seat tables give the zones at the ride's own duration)"
                .to_string()
        } else if assessed == 0 {
            "not available".to_string()
        } else if zones.is_empty() {
            format!(
                "below the caution zone for every seat in every run of 10 min or more{}",
                if short > 0 { " (shorter rides not assessed)" } else { "" }
            )
        } else {
            escape(&zones.join("; "))
        };
        let _ = writeln!(
            out,
            "<li>Health (ISO 2631-1 Annex B, a daily exposure as long as the ride): {health}.</li>"
        );
    } else {
        out += "<ul>\n";
    }
    // The worst segments by the first seat's a_w in the run where it is largest.
    if let Some(seat) = d.seat_names.first() {
        let mut all: Vec<(f64, &crate::ride::SegmentResult, &Ride)> = runs
            .iter()
            .flat_map(|run| {
                run.segments
                    .iter()
                    .filter_map(move |sg| sg.seats.iter().find(|x| &x.name == seat).map(|x| (x.aw_m_s2, sg, run)))
            })
            .filter(|(aw, _, _)| aw.is_finite())
            .collect();
        all.sort_by(|a, b| b.0.total_cmp(&a.0));
        let mut seen: Vec<f64> = Vec::new();
        let mut worst = Vec::new();
        for (aw, sg, run) in all {
            if seen.contains(&sg.start_m) {
                continue;
            }
            seen.push(sg.start_m);
            worst.push(format!(
                "{:.1}–{:.1} m: a_w {} m/s² ({}){}",
                sg.start_m,
                sg.end_m,
                super::rows::num(aw, 3),
                run_label(run),
                sg.iri_left_m_per_km.map_or(String::new(), |iri| format!(
                    ", IRI left {} m/km",
                    super::rows::num(iri, 3)
                ))
            ));
            if worst.len() == 3 {
                break;
            }
        }
        if !worst.is_empty() {
            let _ = writeln!(
                out,
                "<li>Worst road segments for the {}: {}.</li>",
                escape(seat),
                escape(&worst.join("; "))
            );
        }
    }
    // Tyres and stops.
    let mut contact = Vec::new();
    for run in runs {
        for t in &run.tyres {
            match &t.contact {
                Some(c) if c.lift_offs > 0 => contact.push(format!(
                    "{} lifted off {} time{} ({} s airborne, longest {} s) at {}",
                    t.wheel,
                    c.lift_offs,
                    if c.lift_offs == 1 { "" } else { "s" },
                    super::rows::num(c.airborne_s, 3),
                    super::rows::num(c.longest_flight_s, 3),
                    run_label(run)
                )),
                None if t.lost_contact => contact.push(format!(
                    "{} would pull on the road (least total force {} N) at {}: the linear model cannot lift off",
                    t.wheel,
                    super::rows::num(t.min_total_force_n, 4),
                    run_label(run)
                )),
                _ => {}
            }
        }
        for st in &run.stops {
            if st.engagements > 0 {
                contact.push(format!(
                    "{} {} stop engaged {} time{} ({} s, peak {} kN) at {}",
                    st.element,
                    st.side,
                    st.engagements,
                    if st.engagements == 1 { "" } else { "s" },
                    super::rows::num(st.engaged_s, 3),
                    super::rows::num(st.peak_force_n / 1e3, 3),
                    run_label(run)
                ));
            }
        }
    }
    let _ = writeln!(
        out,
        "<li>Tyres and stops: {}.</li>",
        if contact.is_empty() {
            "every tyre stayed on the road and no stop was reached in any run".to_string()
        } else {
            escape(&contact.join("; "))
        }
    );
    out += "</ul></section>\n";
    out
}

/// An HTML table of text cells, escaped; with `class` its class attribute.
pub(crate) fn table_with_class(head: &[&str], rows: &[Vec<String>], class: Option<&str>) -> String {
    let mut t = match class {
        Some(c) => format!("<table class=\"{}\"><thead><tr>", escape(c)),
        None => String::from("<table><thead><tr>"),
    };
    for h in head {
        let _ = write!(t, "<th>{}</th>", escape(h));
    }
    t += "</tr></thead><tbody>";
    for row in rows {
        t += "<tr>";
        for c in row {
            let _ = write!(t, "<td>{}</td>", escape(c));
        }
        t += "</tr>";
    }
    t + "</tbody></table>"
}

fn page(r: &ReportData, figures: &[Figure]) -> String {
    // The tables of every run, one under the other, each row led by its run.
    let tables: [fn(&Ride) -> super::rows::Rows; 9] = [
        super::rows::seats,
        super::rows::tyres,
        super::rows::contacts,
        super::rows::stops,
        super::rows::dampers,
        super::rows::axles,
        super::rows::working_space,
        super::rows::segments,
        super::rows::outputs,
    ];
    let mut merged: Vec<super::rows::Rows> = Vec::new();
    for build in tables {
        let mut all: Option<super::rows::Rows> = None;
        for run in r.runs {
            let t = build(run);
            let l = run_label(run);
            let rows = t
                .rows
                .iter()
                .map(|row| std::iter::once(l.clone()).chain(row.iter().cloned()).collect());
            match &mut all {
                Some(a) => a.rows.extend(rows),
                None => {
                    let mut a = t.clone();
                    a.columns.insert(
                        0,
                        super::rows::Column {
                            name: "run".into(),
                            label: "run".into(),
                        },
                    );
                    a.rows = rows.collect();
                    all = Some(a);
                }
            }
        }
        merged.extend(all);
    }
    let mut html = String::new();
    let title = format!("ridelab: {} over {}", r.vehicle_name, r.road_name);
    let _ = write!(
        html,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title>\n{}</head>\n<body data-plots-rendered=\"pending\" data-errors=\"0\">\n",
        escape(&title),
        STYLE
    );
    let _ = write!(
        html,
        "<h1>{}</h1>\n<p>{} m of road, {} run(s). Seat values per ISO 2631-1 (a_w with the seat's \
weighting, VDV, MTVV τ = 1 s, Annex C labels); tyre forces about the static load; {}.</p>\n",
        escape(&title),
        format_args!("{:.1}", r.profile.length_m()),
        r.runs.len(),
        if r.runs.iter().any(|run| run.nonlinear) {
            "the nonlinear model ran: tyres with lift_off leave the road and land, stops and nonlinear dampers act \
             (their tables below)"
        } else {
            "a lost contact is reported, not modelled (linear model)"
        }
    );
    match &r.road_roughness {
        Ok(overall) => {
            let _ = writeln!(
                html,
                "<p>Road IRI (ASTM E1926): left {:.2} m/km{}; MRI {:.2} m/km.</p>",
                overall.iri_left_m_per_km,
                overall
                    .iri_right_m_per_km
                    .map_or(String::new(), |v| format!(", right {v:.2} m/km")),
                overall.mri_m_per_km
            );
        }
        Err(reason) => {
            let _ = writeln!(html, "<p>Road IRI (ASTM E1926): not available: {}.</p>", escape(reason));
        }
    }
    // The verdict, the figures, then the tables; a figure that could not be made says why.
    html += &verdict(r);
    html += "\n<h2>Figures</h2>\n";
    let mut chart_id = 0;
    for (caption, figure) in figures {
        let _ = match figure {
            Ok(Content::Svg(svg)) => write!(
                html,
                "\n<figure class=\"plot\"><figcaption>{}</figcaption>\n{}\n</figure>\n",
                escape(caption),
                svg
            ),
            Ok(Content::Charts { key, charts }) => {
                let mut body = String::new();
                if let Some(key) = key {
                    let _ = writeln!(body, "<p class=\"key\">{}</p>", escape(key));
                }
                for chart in charts {
                    body += &chart_html(chart_id, chart);
                    body += "\n";
                    chart_id += 1;
                }
                write!(
                    html,
                    "\n<figure class=\"plot interactive\"><figcaption>{}</figcaption>\n{}</figure>\n",
                    escape(caption),
                    body
                )
            }
            Err(reason) => write!(
                html,
                "\n<figure class=\"unavailable\"><figcaption>{}</figcaption>\n<p>not available: {}</p>\n</figure>\n",
                escape(caption),
                escape(reason)
            ),
        };
    }
    html += "\n<h2>Tables</h2>\n";
    for t in &merged {
        // Axles are shown when one holds more than one wheel; other tables when they have rows.
        let show = match t.title {
            "Axles" => t.rows.iter().any(|row| row[1].contains('+')),
            _ => !t.rows.is_empty(),
        };
        if show {
            html += &section(t.title, &t.labels(), &t.rows);
        }
    }
    html += &super::interactive::runtime();
    html += &page_checks();
    html += "</body></html>\n";
    html
}
