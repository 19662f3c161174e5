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
use super::plot::{Dash, LineStyle, Panel, Series, decimate, svg};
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

/// Tables longer than this are collapsed in a `<details>` element.
pub(crate) const COLLAPSE_ROWS: usize = 20;

/// One style per run, systematic over speed × contact model: a colour family per speed and a
/// shade and dash pattern per contact model ([`LineStyle::grid`]); automatic styles when there
/// are more speeds or contact models than that encodes.
fn run_styles(runs: &[Ride]) -> Vec<LineStyle> {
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

/// One figure of the report: its SVG, or why it could not be made.
type Figure = (String, Result<String, String>);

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
        self.drawn.push((caption.to_string(), Ok(s[start..].to_string())));
        Ok(())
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
    let x: Vec<f64> = (0..p.left_m.len()).map(|i| p.distance_m(i)).collect();
    let road_series: Vec<Series> = p
        .tracks()
        .into_iter()
        .map(|(name, z)| {
            let (xd, zd) = decimate(&x, z, 1500);
            Series {
                label: name.into(),
                x: xd,
                y: zd.iter().map(|v| v * 1000.0).collect(),
            }
        })
        .collect();
    figures.add(
        "Road profile",
        &[Panel {
            title: format!("{}: elevation", d.road_name),
            x_label: "distance [m]".into(),
            y_label: "elevation [mm]".into(),
            series: road_series,
            ..Panel::default()
        }],
        380,
    )?;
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
        let mut h = Vec::new();
        let mut sp = Vec::new();
        let mut st = Vec::new();
        for ((run, style), psd) in d.runs.iter().zip(&styles).zip(&d.seat_psds[si]) {
            let (Some(y), Some(psd)) = (run.series.as_ref().and_then(|s| s.outputs.get(oi)), psd) else {
                continue;
            };
            let step = run.speed_kmh / 3.6 * run.dt_s;
            let mid0 = p.start_m + d.wheelbase_m / 2.0;
            let at: Vec<f64> = (0..y.len()).map(|k| mid0 + k as f64 * step).collect();
            let (dd, yd) = decimate(&at, y, 800);
            h.push(Series {
                label: run_label(run),
                x: dd,
                y: yd,
            });
            sp.push(Series {
                label: run_label(run),
                x: psd.frequency_hz.clone(),
                y: psd.psd_m2_s4_per_hz.clone(),
            });
            st.push(*style);
        }
        history.push(Panel {
            title: format!("{seat}: acceleration along the road (middle of the wheel base)"),
            x_label: "distance [m]".into(),
            y_label: "acceleration [m/s²]".into(),
            series: h,
            styles: st.clone(),
            ..Panel::default()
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
        figures.add("Seat accelerations", &history, 320)?;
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
    let mut panels = Vec::new();
    for (wi, tyre) in first.tyres.iter().enumerate() {
        let ahead = d.wheel_ahead_m.get(wi).copied().unwrap_or(0.0);
        let mut lines = Vec::new();
        let mut st = Vec::new();
        for (run, style) in d.runs.iter().zip(&styles) {
            let (Some(f), Some(t)) = (
                run.series.as_ref().and_then(|s| s.tyre_forces_n.get(wi)),
                run.tyres.get(wi),
            ) else {
                continue;
            };
            let step = run.speed_kmh / 3.6 * run.dt_s;
            let at: Vec<f64> = (0..f.len()).map(|k| p.start_m + ahead + k as f64 * step).collect();
            let total_kn: Vec<f64> = f.iter().map(|v| (t.static_force_n + v) / 1e3).collect();
            let (x, y) = decimate(&at, &total_kn, 800);
            lines.push(Series {
                label: run_label(run),
                x,
                y,
            });
            st.push(*style);
        }
        if lines.is_empty() {
            continue;
        }
        let span = (p.start_m, p.start_m + p.length_m());
        panels.push(Panel {
            title: format!("{}: total tyre force along the road (at the wheel)", tyre.wheel),
            x_label: "distance [m]".into(),
            y_label: "tyre force [kN]".into(),
            series: lines,
            styles: st,
            references: vec![Series {
                label: "0: lift-off".into(),
                x: vec![span.0, span.1],
                y: vec![0.0, 0.0],
            }],
            ..Panel::default()
        });
    }
    let mut stop_lines = Vec::new();
    for run in d.runs {
        let Some(series) = run.series.as_ref() else { continue };
        let step = run.speed_kmh / 3.6 * run.dt_s;
        let mid0 = p.start_m + d.wheelbase_m / 2.0;
        for (stop, f) in run.stops.iter().zip(&series.stop_forces_n) {
            if stop.engagements == 0 {
                continue;
            }
            let at: Vec<f64> = (0..f.len()).map(|k| mid0 + k as f64 * step).collect();
            let kn: Vec<f64> = f.iter().map(|v| v / 1e3).collect();
            let (x, y) = decimate(&at, &kn, 800);
            stop_lines.push(Series {
                label: format!("{} {} stop, {}", stop.element, stop.side, run_label(run)),
                x,
                y,
            });
        }
    }
    if !stop_lines.is_empty() {
        panels.push(Panel {
            title: "stop forces along the road (middle of the wheel base): the stop contacts".into(),
            x_label: "distance [m]".into(),
            y_label: "stop force [kN]".into(),
            series: stop_lines,
            ..Panel::default()
        });
    }
    if !panels.is_empty() {
        figures.add("Tyre forces and stop contacts", &panels, 300)?;
    }
    Ok(())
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

/// A heading and its table; a table of more than [`COLLAPSE_ROWS`] rows inside a collapsed
/// `<details>` whose summary says how many rows it has.
fn section(title: &str, head: &[&str], rows: &[Vec<String>]) -> String {
    let t = table(head, rows);
    if rows.len() > COLLAPSE_ROWS {
        format!(
            "\n<h2>{}</h2>\n<details><summary>{} rows (select to show)</summary>\n{t}\n</details>\n",
            escape(title),
            rows.len()
        )
    } else {
        format!("\n<h2>{}</h2>\n{t}\n", escape(title))
    }
}

fn table(head: &[&str], rows: &[Vec<String>]) -> String {
    let mut t = String::from("<table><thead><tr>");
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
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title>\n<style>\
body{{font-family:sans-serif;margin:2em auto;max-width:1040px;color:#222}}\
table{{border-collapse:collapse;margin:0.5em 0 1.5em;font-size:0.85em}}\
th,td{{border:1px solid #bbb;padding:2px 6px;text-align:right}}th{{background:#eee}}\
td:nth-child(-n+2){{text-align:left}}figure{{margin:1em 0}}figcaption{{font-weight:bold;margin-bottom:0.3em}}\
svg{{max-width:100%;height:auto}}details{{margin:0.5em 0 1.5em}}summary{{cursor:pointer;color:#333}}</style></head>\n<body data-plots-rendered=\"pending\" data-errors=\"0\">\n",
        escape(&title)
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
    // The figures first, then the tables; a figure that could not be made says why.
    for (caption, figure) in figures {
        let _ = match figure {
            Ok(svg) => write!(
                html,
                "\n<figure class=\"plot\"><figcaption>{}</figcaption>\n{}\n</figure>\n",
                escape(caption),
                svg
            ),
            Err(reason) => write!(
                html,
                "\n<figure class=\"unavailable\"><figcaption>{}</figcaption>\n<p>not available: {}</p>\n</figure>\n",
                escape(caption),
                escape(reason)
            ),
        };
    }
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
    html += "\n<script>\nwindow.addEventListener('error',function(){var b=document.body;b.dataset.errors=String(Number(b.dataset.errors)+1);});\n\
window.addEventListener('load',function(){var n=0;document.querySelectorAll('figure.plot svg').forEach(function(s){var r=s.getBoundingClientRect();if(r.width>0&&r.height>0&&s.querySelector('polyline,path,line')){n++;}});document.body.dataset.plotsRendered=String(n);document.body.dataset.plotsExpected=String(document.querySelectorAll('figure.plot').length);});\n</script>\n</body></html>\n";
    html
}
