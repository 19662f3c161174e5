//! The report of a batch (`ridelab report RESULTS`): one self-contained HTML page from the
//! tables `ridelab batch` writes (`runs.csv`, `deltas.csv` — or their Parquet forms when only
//! those are there — and the job files under `runs/`), so
//! a study over thousands of profiles gets a report as a single ride does.
//!
//! What it shows, for each vehicle: a summary first — per seat and run kind (speed × contact
//! model) the median, 95th percentile and largest a_w over the roads with the ISO 2631-1 Annex C
//! reaction of the median, and the mean contact-model Δ of a_w and of each tyre's dynamic force
//! σ; then interactive charts (`report/interactive.rs`): the distribution of each seat's a_w and
//! of each tyre's dynamic force σ_F per run kind, each seat's a_w against the road's MRI, and the Δ of the enveloping contact models
//! against MRI (the charts against MRI zoom together); then the worst roads (largest a_w of the
//! first seat at the highest speed with the reference contact model), each with its job file;
//! then the tables, collapsed, each saved as CSV from the page.
//!
//! The values are the batch's own, nothing recomputed. A worst road's own ride page needs its
//! profile and time histories, which a batch does not keep (for thousands of profiles they would
//! take gigabytes): [`write_ride_pages`] drives each of those jobs again from the batch's saved
//! settings (`batch.json`) and refuses a page whose rides do not give the job file's numbers.

use super::html::escape;
use super::interactive::{Abscissa, Chart, Data, Stepped, chart_html};
use super::plot::LineStyle;
use crate::error::Error;
use std::fmt::Write;
use std::path::Path;

/// A CSV table read whole: header and text cells.
#[derive(Debug, Clone, Default)]
pub struct Table {
    /// Column names.
    pub columns: Vec<String>,
    /// Rows, one cell per column.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// Reads `path` (a header row, then rows of as many cells), refusing a file that is not one.
    pub fn read_csv(path: &Path) -> Result<Self, Error> {
        let mut reader = csv::ReaderBuilder::new()
            .flexible(false)
            .from_path(path)
            .map_err(|e| Error::io(path.display(), std::io::Error::other(e.to_string())))?;
        let columns = reader
            .headers()
            .map_err(|e| Error::InvalidRequest(format!("{}: {e}", path.display())))?
            .iter()
            .map(str::to_string)
            .collect();
        let mut rows = Vec::new();
        for (i, record) in reader.records().enumerate() {
            let record =
                record.map_err(|e| Error::InvalidRequest(format!("{}: row {}: {e}", path.display(), i + 2)))?;
            rows.push(record.iter().map(str::to_string).collect());
        }
        Ok(Table { columns, rows })
    }

    /// Reads a Parquet table (a batch's `runs.parquet`): its float columns as numbers in their
    /// shortest round-trip form (an empty cell for a missing or non-finite value), its text
    /// columns as text; any other column type is refused, naming it.
    #[cfg(feature = "parquet")]
    pub fn read_parquet(path: &Path) -> Result<Self, Error> {
        use arrow_array::Array;
        use arrow_array::cast::AsArray;
        use arrow_array::types::{Float32Type, Float64Type};
        use arrow_schema::DataType;
        use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
        let bad = |m: String| Error::data_in(path.display(), m);
        let file = std::fs::File::open(path).map_err(|e| Error::io(path.display(), e))?;
        let builder = ParquetRecordBatchReaderBuilder::try_new(file)
            .map_err(|e| bad(format!("not a readable Parquet file: {e}")))?;
        let columns: Vec<String> = builder.schema().fields().iter().map(|f| f.name().clone()).collect();
        let reader = builder.build().map_err(|e| bad(e.to_string()))?;
        let mut rows: Vec<Vec<String>> = Vec::new();
        for batch in reader {
            let batch = batch.map_err(|e| bad(e.to_string()))?;
            let start = rows.len();
            rows.resize(start + batch.num_rows(), vec![String::new(); columns.len()]);
            for (c, col) in batch.columns().iter().enumerate() {
                let cell = |i: usize, x: f64| {
                    if col.is_null(i) || !x.is_finite() {
                        String::new()
                    } else {
                        x.to_string()
                    }
                };
                for i in 0..batch.num_rows() {
                    rows[start + i][c] = match col.data_type() {
                        DataType::Float64 => cell(i, col.as_primitive::<Float64Type>().value(i)),
                        DataType::Float32 => cell(i, f64::from(col.as_primitive::<Float32Type>().value(i))),
                        DataType::Utf8 => col.as_string::<i32>().value(i).to_string(),
                        DataType::LargeUtf8 => col.as_string::<i64>().value(i).to_string(),
                        t => {
                            return Err(bad(format!(
                                "column {} is {t}, not a number or text column",
                                columns[c]
                            )));
                        }
                    };
                }
            }
        }
        Ok(Table { columns, rows })
    }

    /// The index of column `name`.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// Cell `(row, column)` as a number (`NaN` when empty or not a number).
    fn number(&self, row: usize, column: usize) -> f64 {
        self.rows[row][column].trim().parse().unwrap_or(f64::NAN)
    }
}

/// A batch's results as `ridelab batch` wrote them under one folder.
#[derive(Debug, Clone)]
pub struct BatchResults {
    /// The folder, as given (for the title and the links to the job files).
    pub folder: String,
    /// `runs.csv`: a row per road × vehicle × speed × contact model.
    pub runs: Table,
    /// `deltas.csv`: the contact models' Δ against the reference, when written.
    pub deltas: Option<Table>,
    /// `(road, vehicle, job file relative to the folder)` from the job files under `runs/`.
    pub job_files: Vec<(String, String, String)>,
}

/// The columns a batch's `runs.csv` must have.
const REQUIRED: [&str; 5] = ["road", "vehicle", "speed_kmh", "contact", "mri_m_per_km"];

/// Reads a batch's results from `folder` (`runs.csv`; `deltas.csv` and `runs/*.json` when there),
/// refusing a folder without `runs.csv` or a `runs.csv` without the batch's columns.
pub fn read_batch(folder: &Path) -> Result<BatchResults, Error> {
    let runs_path = if folder.join("runs.csv").is_file() {
        folder.join("runs.csv")
    } else {
        folder.join("runs.parquet")
    };
    // The CSV tables, or the Parquet ones when only those are there.
    let read = |name: &str| -> Result<Option<Table>, Error> {
        let csv = folder.join(format!("{name}.csv"));
        if csv.is_file() {
            return Table::read_csv(&csv).map(Some);
        }
        #[cfg(feature = "parquet")]
        {
            let parquet = folder.join(format!("{name}.parquet"));
            if parquet.is_file() {
                return Table::read_parquet(&parquet).map(Some);
            }
        }
        Ok(None)
    };
    let Some(runs) = read("runs")? else {
        return Err(Error::InvalidRequest(format!(
            "{}: no runs.csv or runs.parquet here; `ridelab report` reads the folder `ridelab batch --out` wrote",
            folder.display()
        )));
    };
    let missing: Vec<&str> = REQUIRED.iter().copied().filter(|c| runs.column(c).is_none()).collect();
    if !missing.is_empty() {
        return Err(Error::InvalidRequest(format!(
            "{}: not a batch's runs table: no column {}",
            runs_path.display(),
            missing.join(", ")
        )));
    }
    if runs.rows.is_empty() {
        return Err(Error::InvalidRequest(format!("{}: no runs", runs_path.display())));
    }
    let deltas = read("deltas")?;
    // A job file's key starts with its road's and its vehicle's names, each with a hash:
    // `road [hash] | vehicle [hash] | …`.
    let mut job_files = Vec::new();
    if let Ok(entries) = std::fs::read_dir(folder.join("runs")) {
        let mut names: Vec<String> = entries
            .flatten()
            .filter_map(|e| e.file_name().into_string().ok())
            .filter(|n| n.ends_with(".json"))
            .collect();
        names.sort();
        for name in names {
            let Ok(text) = std::fs::read_to_string(folder.join("runs").join(&name)) else {
                continue;
            };
            let Ok(doc) = serde_json::from_str::<serde_json::Value>(&text) else {
                continue;
            };
            let Some(key) = doc["key"].as_str() else { continue };
            let mut parts = key.split(" | ");
            let name_of = |part: Option<&str>| part.and_then(|p| p.rfind(" [").map(|cut| p[..cut].to_string()));
            if let (Some(road), Some(vehicle)) = (name_of(parts.next()), name_of(parts.next())) {
                job_files.push((road, vehicle, format!("runs/{name}")));
            }
        }
    }
    Ok(BatchResults {
        folder: folder.display().to_string(),
        runs,
        deltas,
        job_files,
    })
}

/// The `p`-quantile (0–1) of `v` by linear interpolation between order statistics (the
/// "type 7" of Hyndman & Fan, *Sample quantiles in statistical packages*, 1996; NumPy's default).
fn quantile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let h = p * (sorted.len() - 1) as f64;
    let (i, f) = (h.floor() as usize, h - h.floor());
    if i + 1 < sorted.len() {
        sorted[i] + f * (sorted[i + 1] - sorted[i])
    } else {
        sorted[i]
    }
}

/// A run kind: speed and contact model (speeds compared by their bits, so a speed that does
/// not read as a number is one kind, not one per row).
#[derive(Debug, Clone)]
struct Kind {
    speed_kmh: f64,
    contact: String,
}

impl PartialEq for Kind {
    fn eq(&self, other: &Self) -> bool {
        self.speed_kmh.to_bits() == other.speed_kmh.to_bits() && self.contact == other.contact
    }
}

impl Kind {
    fn label(&self) -> String {
        format!("{} km/h, {}", self.speed_kmh, self.contact)
    }
}

/// The distinct values of `f` over `rows`, in order of appearance.
fn distinct<T: PartialEq + Clone>(rows: impl Iterator<Item = T>) -> Vec<T> {
    let mut out: Vec<T> = Vec::new();
    for x in rows {
        if !out.contains(&x) {
            out.push(x);
        }
    }
    out
}

/// The style of a run kind: a colour family per speed, a shade and dash per contact model (as
/// the ride report's runs).
fn kind_style(kinds: &[Kind], k: usize) -> LineStyle {
    let speeds = distinct(kinds.iter().map(|x| x.speed_kmh.to_bits()));
    let contacts = distinct(kinds.iter().map(|x| x.contact.clone()));
    let si = speeds
        .iter()
        .position(|s| *s == kinds[k].speed_kmh.to_bits())
        .unwrap_or(0);
    let ci = contacts.iter().position(|c| *c == kinds[k].contact).unwrap_or(0);
    LineStyle::grid(si, ci).unwrap_or_else(|| LineStyle::auto(k))
}

/// The worst roads of one vehicle: the rows of the largest a_w of its first seat with values, at
/// the highest speed with the first contact model run there, largest first.
struct Worst {
    seat: String,
    speed_kmh: f64,
    contact: String,
    rows: Vec<usize>,
}

/// How many worst roads a vehicle's section lists.
pub const WORST_ROADS: usize = 10;

fn worst_roads(b: &BatchResults, vehicle: &str) -> Option<Worst> {
    let runs = &b.runs;
    let (c_vehicle, c_speed, c_contact) = (
        runs.column("vehicle")?,
        runs.column("speed_kmh")?,
        runs.column("contact")?,
    );
    let rows: Vec<usize> = (0..runs.rows.len())
        .filter(|&i| runs.rows[i][c_vehicle] == vehicle)
        .collect();
    let (seat, c) = runs.columns.iter().enumerate().find_map(|(c, name)| {
        let seat = name.strip_suffix(".aw_m_s2")?;
        rows.iter()
            .any(|&i| runs.number(i, c).is_finite())
            .then(|| (seat.to_string(), c))
    })?;
    let fastest = rows
        .iter()
        .map(|&i| runs.number(i, c_speed))
        .filter(|s| s.is_finite())
        .fold(None, |a: Option<f64>, s| Some(a.map_or(s, |a| a.max(s))))?;
    let at_fastest = |i: &usize| runs.number(*i, c_speed).to_bits() == fastest.to_bits();
    let contact = runs.rows[*rows.iter().find(|i| at_fastest(i))?][c_contact].clone();
    let mut worst: Vec<usize> = rows
        .iter()
        .copied()
        .filter(|i| at_fastest(i) && runs.rows[*i][c_contact] == contact && runs.number(*i, c).is_finite())
        .collect();
    worst.sort_by(|&a, &b| runs.number(b, c).total_cmp(&runs.number(a, c)));
    worst.truncate(WORST_ROADS);
    Some(Worst {
        seat,
        speed_kmh: fastest,
        contact,
        rows: worst,
    })
}

/// The job file (`runs/…`) of `road` with `vehicle`.
fn job_file<'b>(b: &'b BatchResults, road: &str, vehicle: &str) -> Option<&'b str> {
    b.job_files
        .iter()
        .find(|(r, v, _)| r == road && v == vehicle)
        .map(|(_, _, f)| f.as_str())
}

/// A worst road's own ride page: its job file (`runs/NNNNNN.json`) and the page
/// (`rides/NNNNNN.html`, both relative to the results folder), or why the page was not made.
#[derive(Debug, Clone)]
pub struct RidePage {
    /// The job file, relative to the results folder.
    pub job_file: String,
    /// The page, relative to the results folder, or why it was not made.
    pub page: Result<String, String>,
}

/// Writes the ride page of every worst road (at most [`WORST_ROADS`] a vehicle) under
/// `folder/rides/`: each job driven again from the batch's saved settings
/// ([`crate::study::batch::Batch::rerun`], which checks that it gives the job file's numbers) and
/// drawn as `ridelab ride --report` draws a ride. The manifest's relative paths resolve against
/// the working directory, which the caller sets to the batch's (returned by
/// [`crate::study::batch::Batch::reopen`]). A job that cannot be driven again (an input changed or
/// gone) gets its reason instead of a page, and an earlier page of it is removed; `batch` is the
/// reason for every road when the batch cannot be reopened (earlier pages are then left). Failing
/// to write a page is an error.
pub fn write_ride_pages(
    folder: &Path,
    b: &BatchResults,
    batch: Result<&crate::study::batch::Batch, &str>,
) -> Result<Vec<RidePage>, Error> {
    let mut pages = Vec::new();
    let vehicles = distinct(
        b.runs
            .column("vehicle")
            .into_iter()
            .flat_map(|c| b.runs.rows.iter().map(move |r| r[c].clone())),
    );
    let c_road = b.runs.column("road");
    for vehicle in &vehicles {
        let (Some(w), Some(c_road)) = (worst_roads(b, vehicle), c_road) else {
            continue;
        };
        for &i in &w.rows {
            let road = &b.runs.rows[i][c_road];
            let Some(file) = job_file(b, road, vehicle) else {
                continue;
            };
            let index = file
                .strip_prefix("runs/")
                .and_then(|f| f.strip_suffix(".json"))
                .and_then(|n| n.parse::<usize>().ok());
            let page_of = |index: usize| format!("rides/{index:06}.html");
            let rerun = |k: usize| {
                batch
                    .map_err(str::to_string)
                    .and_then(|b| b.rerun(k).map_err(|e| e.to_string()))
            };
            let page = match index.map(|k| (k, rerun(k))) {
                None => Err(format!("{file}: not a job file's name")),
                Some((k, Err(why))) => {
                    // A page of an earlier report would no longer be this job's (when the batch
                    // itself could not be reopened, nothing is known of the job: its page stays).
                    if batch.is_ok() {
                        let stale = folder.join(page_of(k));
                        match std::fs::remove_file(&stale) {
                            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                                return Err(Error::io(format!("{}: cannot remove", stale.display()), e));
                            }
                            _ => {}
                        }
                    }
                    Err(why)
                }
                Some((k, Ok(done))) => {
                    let html = super::html::ride_report(&super::html::RideReport {
                        vehicle_name: vehicle,
                        road_name: road,
                        vehicle: &done.vehicle,
                        profile: &done.profile,
                        runs: &done.rides,
                    })?;
                    let page = page_of(k);
                    let path = folder.join(&page);
                    if let Some(dir) = path.parent() {
                        std::fs::create_dir_all(dir)
                            .map_err(|e| Error::io(format!("{}: cannot create", dir.display()), e))?;
                    }
                    super::write_output(&path, html.as_bytes())?;
                    Ok(page)
                }
            };
            pages.push(RidePage {
                job_file: file.to_string(),
                page,
            });
        }
    }
    Ok(pages)
}

/// Renders the batch report. `links_to` leads the links to the job files (`runs/…`) and ride
/// pages (`rides/…`, those of `pages`): empty for a page written in the results folder, else the
/// folder's path as the page will reach it.
pub fn batch_report(b: &BatchResults, links_to: &str, pages: &[RidePage]) -> Result<String, Error> {
    let runs = &b.runs;
    let need = |name: &str| {
        runs.column(name)
            .ok_or_else(|| Error::InvalidRequest(format!("{}: not a batch's runs table: no column {name}", b.folder)))
    };
    let (c_road, c_vehicle, c_speed, c_contact, c_mri) = (
        need("road")?,
        need("vehicle")?,
        need("speed_kmh")?,
        need("contact")?,
        need("mri_m_per_km")?,
    );
    // Seat columns are found among the columns below, so they are there.
    let col = |name: &str| runs.column(name).expect("a column found among the table's columns");
    let seats: Vec<String> = runs
        .columns
        .iter()
        .filter_map(|c| c.strip_suffix(".aw_m_s2").map(str::to_string))
        .collect();
    let vehicles = distinct(runs.rows.iter().map(|r| r[c_vehicle].clone()));
    let roads = distinct(runs.rows.iter().map(|r| r[c_road].clone()));
    let mut html = String::new();
    let title = format!("ridelab batch: {}", b.folder);
    let _ = write!(
        html,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title>\n{}</head>\n\
         <body data-plots-rendered=\"0\" data-errors=\"0\">\n<h1>{}</h1>\n<p>{} roads × {} vehicle{} — {} rides \
         (<code>runs.csv</code>{}). Seat values per ISO 2631-1 (a_w with each seat's weighting, Annex C reactions); \
         Δ of a contact model against the reference model of the same road and speed.</p>\n",
        escape(&title),
        super::html::STYLE,
        escape(&title),
        roads.len(),
        vehicles.len(),
        if vehicles.len() == 1 { "" } else { "s" },
        runs.rows.len(),
        if b.deltas.is_some() {
            ", <code>deltas.csv</code>"
        } else {
            ""
        }
    );
    let mut chart_id = 0;
    let mut tables = Vec::new();
    for vehicle in &vehicles {
        let rows: Vec<usize> = (0..runs.rows.len())
            .filter(|&i| &runs.rows[i][c_vehicle] == vehicle)
            .collect();
        let kinds = distinct(rows.iter().map(|&i| Kind {
            speed_kmh: runs.number(i, c_speed),
            contact: runs.rows[i][c_contact].clone(),
        }));
        let of_kind = |k: &Kind| -> Vec<usize> {
            rows.iter()
                .copied()
                .filter(|&i| {
                    runs.number(i, c_speed).to_bits() == k.speed_kmh.to_bits() && runs.rows[i][c_contact] == k.contact
                })
                .collect()
        };
        let _ = write!(
            html,
            "\n<h2>{}</h2>\n<section class=\"verdict\"><h3>Summary</h3>\n",
            escape(vehicle)
        );
        // Per seat and kind: median, 95th percentile and largest a_w.
        let mut summary = vec![];
        for seat in &seats {
            let c = col(&format!("{seat}.aw_m_s2"));
            for k in &kinds {
                let mut v: Vec<f64> = of_kind(k)
                    .iter()
                    .map(|&i| runs.number(i, c))
                    .filter(|x| x.is_finite())
                    .collect();
                v.sort_by(f64::total_cmp);
                let median = quantile(&v, 0.5);
                summary.push(vec![
                    seat.clone(),
                    k.label(),
                    v.len().to_string(),
                    super::rows::num(median, 3),
                    super::rows::num(quantile(&v, 0.95), 3),
                    super::rows::num(v.last().copied().unwrap_or(f64::NAN), 3),
                    if median.is_finite() {
                        crate::comfort::assess::comfort_labels(median).1.to_string()
                    } else {
                        "-".into()
                    },
                ]);
            }
        }
        let head = [
            "seat",
            "run",
            "roads",
            "median a_w [m/s²]",
            "95th percentile a_w [m/s²]",
            "largest a_w [m/s²]",
            "comfort of the median (Annex C)",
        ];
        html += &plain_table(&head, &summary);
        // The contact models' mean Δ.
        if let Some(deltas) = &b.deltas {
            let dv = deltas.column("vehicle");
            let (ds, dc) = (deltas.column("speed_kmh"), deltas.column("contact"));
            let metrics = delta_metrics(deltas);
            if let (Some(dv), Some(ds), Some(dc)) = (dv, ds, dc)
                && !metrics.is_empty()
            {
                let mut rows_d = Vec::new();
                let dkinds = delta_kinds(deltas, (dv, ds, dc), vehicle);
                for k in &dkinds {
                    let of: Vec<usize> = (0..deltas.rows.len())
                        .filter(|&i| {
                            &deltas.rows[i][dv] == vehicle
                                && deltas.number(i, ds).to_bits() == k.speed_kmh.to_bits()
                                && deltas.rows[i][dc] == k.contact
                        })
                        .collect();
                    let mut row = vec![k.label(), of.len().to_string()];
                    for (c, _) in &metrics {
                        let v: Vec<f64> = of
                            .iter()
                            .map(|&i| deltas.number(i, *c))
                            .filter(|x| x.is_finite())
                            .collect();
                        // `num` prints "-" for the NaN of no values.
                        row.push(super::rows::num(v.iter().sum::<f64>() / v.len() as f64, 3));
                    }
                    rows_d.push(row);
                }
                let mut head: Vec<String> = vec!["run".into(), "roads".into()];
                head.extend(metrics.iter().map(|(_, m)| format!("mean {} [%]", delta_label(m))));
                let head: Vec<&str> = head.iter().map(String::as_str).collect();
                html += "<p>The contact models against the reference, mean Δ over the roads:</p>\n";
                html += &plain_table(&head, &rows_d);
            }
        }
        html += "</section>\n";
        // Charts: the distribution of each seat's a_w and of each tyre's dynamic force σ, a_w
        // against MRI, Δ against MRI.
        let mut charts = Vec::new();
        let tyres: Vec<String> = runs
            .columns
            .iter()
            .filter_map(|c| c.strip_suffix(&format!(".{}", crate::study::metrics::DYNAMIC_FORCE_STD_N)))
            .map(str::to_string)
            .collect();
        let distributions = seats
            .iter()
            .map(|seat| {
                (
                    format!("{seat}.aw_m_s2"),
                    format!("{seat}: distribution of a_w"),
                    "a_w",
                    "m/s²",
                )
            })
            .chain(tyres.iter().map(|tyre| {
                (
                    format!("{tyre}.{}", crate::study::metrics::DYNAMIC_FORCE_STD_N),
                    format!("tyre {tyre}: distribution of the dynamic force σ_F"),
                    "σ_F",
                    "N",
                )
            }));
        for (column, title, quantity, unit) in distributions {
            let c = col(&column);
            let all: Vec<f64> = rows
                .iter()
                .map(|&i| runs.number(i, c))
                .filter(|x| x.is_finite())
                .collect();
            let (lo, hi) = all
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(*x), b.max(*x)));
            if !(lo.is_finite() && hi.is_finite()) {
                continue;
            }
            // Bins: Freedman–Diaconis would need the spread of each kind; 30 equal bins over the
            // whole range keep the kinds comparable.
            let n_bins = 30usize;
            let width = ((hi - lo) / n_bins as f64).max(1e-9 * hi.abs().max(1.0));
            let bounds: Vec<f64> = (0..=n_bins).map(|i| lo + i as f64 * width).collect();
            let series = kinds
                .iter()
                .enumerate()
                .map(|(ki, k)| {
                    let mut counts = vec![0.0; n_bins];
                    for &i in &of_kind(k) {
                        let x = runs.number(i, c);
                        if x.is_finite() {
                            counts[(((x - lo) / width) as usize).min(n_bins - 1)] += 1.0;
                        }
                    }
                    Stepped {
                        label: k.label(),
                        values: counts,
                        style: kind_style(&kinds, ki),
                    }
                })
                .collect();
            charts.push(Chart {
                title: format!("{title} over the roads"),
                x: Abscissa {
                    label: format!("{quantity} [{unit}]"),
                    unit: unit.into(),
                    link: None,
                },
                y_label: "roads".into(),
                unit: "roads".into(),
                zero_line: None,
                height_px: 220,
                data: Data::Stepped {
                    bounds_m: bounds,
                    series,
                },
            });
        }
        // Against MRI: each road once (sorted by MRI), a value per kind.
        let mut road_mri: Vec<(String, f64)> = distinct(rows.iter().map(|&i| runs.rows[i][c_road].clone()))
            .into_iter()
            .map(|r| {
                let mri = rows
                    .iter()
                    .find(|&&i| runs.rows[i][c_road] == r)
                    .map_or(f64::NAN, |&i| runs.number(i, c_mri));
                (r, mri)
            })
            .filter(|(_, m)| m.is_finite())
            .collect();
        road_mri.sort_by(|a, b| a.1.total_cmp(&b.1));
        let x_mri: Vec<f64> = road_mri.iter().map(|r| r.1).collect();
        let mri_axis = || Abscissa {
            label: "road MRI [m/km]".into(),
            unit: "m/km".into(),
            link: Some("mri".into()),
        };
        let value_of = |table: &Table, c_v: usize, c_r: usize, c_s: usize, c_c: usize, veh: Option<usize>, k: &Kind| {
            road_mri
                .iter()
                .map(|(road, _)| {
                    (0..table.rows.len())
                        .find(|&i| {
                            table.rows[i][c_r] == *road
                                && veh.is_none_or(|v| &table.rows[i][v] == vehicle)
                                && table.number(i, c_s).to_bits() == k.speed_kmh.to_bits()
                                && table.rows[i][c_c] == k.contact
                        })
                        .map_or(f64::NAN, |i| table.number(i, c_v))
                })
                .collect::<Vec<f64>>()
        };
        for seat in &seats {
            let c = col(&format!("{seat}.aw_m_s2"));
            let series = kinds
                .iter()
                .enumerate()
                .map(|(ki, k)| Stepped {
                    label: k.label(),
                    values: value_of(runs, c, c_road, c_speed, c_contact, Some(c_vehicle), k),
                    style: kind_style(&kinds, ki),
                })
                .collect();
            charts.push(Chart {
                title: format!("{seat}: a_w against the road's MRI"),
                x: mri_axis(),
                y_label: "a_w [m/s²]".into(),
                unit: "m/s²".into(),
                zero_line: None,
                height_px: 240,
                data: Data::Points {
                    x: x_mri.clone(),
                    series,
                },
            });
        }
        if let Some(deltas) = &b.deltas
            && let (Some(dr), Some(dv), Some(ds), Some(dc)) = (
                deltas.column("road"),
                deltas.column("vehicle"),
                deltas.column("speed_kmh"),
                deltas.column("contact"),
            )
        {
            let dkinds = delta_kinds(deltas, (dv, ds, dc), vehicle);
            let metric_columns = delta_metrics(deltas);
            let shown = metric_columns
                .iter()
                .find(|(_, m)| m.ends_with(".aw_m_s2"))
                .into_iter()
                .chain(metric_columns.iter().find(|(_, m)| m.ends_with(".dynamic_force_std_n")));
            for (c, metric) in shown.filter(|_| !dkinds.is_empty()) {
                let series = dkinds
                    .iter()
                    .enumerate()
                    .map(|(ki, k)| Stepped {
                        label: k.label(),
                        values: value_of(deltas, *c, dr, ds, dc, Some(dv), k),
                        style: kind_style(&dkinds, ki),
                    })
                    .collect();
                charts.push(Chart {
                    title: format!(
                        "{} of the contact models against the reference, against the road's MRI",
                        delta_label(metric)
                    ),
                    x: mri_axis(),
                    y_label: "Δ [%]".into(),
                    unit: "%".into(),
                    zero_line: Some("0: the reference".into()),
                    height_px: 240,
                    data: Data::Points {
                        x: x_mri.clone(),
                        series,
                    },
                });
            }
        }
        html += "<h3>Figures</h3>\n<figure class=\"plot interactive\"><figcaption>Distributions and the road's \
                 roughness</figcaption>\n<p class=\"key\">Colour: speed; shade and line: contact model. Drag across \
                 a chart to zoom (the charts against MRI follow each other), the wheel zooms, shift + drag pans, double-click zooms out; hover to \
                 read the values; click a legend entry to hide or show its series.</p>\n";
        for chart in &charts {
            html += &chart_html(chart_id, chart);
            html += "\n";
            chart_id += 1;
        }
        html += "</figure>\n";
        if let Some(w) = worst_roads(b, vehicle) {
            let c = col(&format!("{}.aw_m_s2", w.seat));
            let _ = write!(
                html,
                "<h3>The worst roads</h3>\n<p>The largest a_w of the {} at {} km/h with the {} model. Each road's \
                 job file holds its runs; its ride page (every run of the road, its figures along the road) is the \
                 job driven again from the batch's settings, checked to give the job file's numbers.</p>\n\
                 <table><thead><tr><th>road</th><th>MRI [m/km]</th><th>IRI left [m/km]</th><th>a_w [m/s²]</th>\
                 <th>comfort (Annex C)</th><th>ride page</th><th>job file</th></tr></thead><tbody>",
                escape(&w.seat),
                w.speed_kmh,
                escape(&w.contact)
            );
            for &i in &w.rows {
                let road = &runs.rows[i][c_road];
                let file = job_file(b, road, vehicle);
                let cells = [
                    road.clone(),
                    super::rows::num(runs.number(i, c_mri), 3),
                    runs.column("iri_left_m_per_km")
                        .map_or("-".into(), |ci| super::rows::num(runs.number(i, ci), 3)),
                    super::rows::num(runs.number(i, c), 3),
                    crate::comfort::assess::comfort_labels(runs.number(i, c)).1.to_string(),
                ];
                html += "<tr>";
                for c in cells {
                    let _ = write!(html, "<td>{}</td>", escape(&c));
                }
                let link = |f: &str| format!("<a href=\"{0}\">{0}</a>", escape(&format!("{links_to}{f}")));
                let page = file
                    .and_then(|f| pages.iter().find(|p| p.job_file == f))
                    .map_or("-".to_string(), |p| match &p.page {
                        Ok(page) => link(page),
                        Err(why) => format!("<span class=\"label\">not made: {}</span>", escape(why)),
                    });
                let _ = write!(
                    html,
                    "<td>{page}</td><td>{}</td></tr>",
                    file.map_or("-".to_string(), link)
                );
            }
            html += "</tbody></table>\n";
        }
        tables.push((
            format!("{vehicle}: summary"),
            head.map(str::to_string).to_vec(),
            summary,
        ));
    }
    html += "\n<h2>Tables</h2>\n";
    for (title, head, rows) in &tables {
        let head: Vec<&str> = head.iter().map(String::as_str).collect();
        html += &super::html::section(title, &head, rows);
    }
    let runs_head: Vec<&str> = runs.columns.iter().map(String::as_str).collect();
    html += &super::html::section("runs", &runs_head, &runs.rows);
    html += &super::interactive::runtime();
    html += &super::html::page_checks();
    html += "</body></html>\n";
    Ok(html)
}

/// A Δ metric's label: `driver_seat.aw_m_s2` → `Δ a_w, driver_seat`, `front.dynamic_force_std_n`
/// → `Δ σ_F, front tyre`.
fn delta_label(metric: &str) -> String {
    if let Some(seat) = metric.strip_suffix(".aw_m_s2") {
        format!("Δ a_w, {seat}")
    } else if let Some(wheel) = metric.strip_suffix(".dynamic_force_std_n") {
        format!("Δ σ_F, {wheel} tyre")
    } else {
        format!("Δ {metric}")
    }
}

fn plain_table(head: &[&str], rows: &[Vec<String>]) -> String {
    super::html::table_with_class(head, rows, Some("verdict")) + "\n"
}

/// The run kinds of `vehicle`'s rows in the Δ table (columns vehicle, speed, contact).
fn delta_kinds(deltas: &Table, (dv, ds, dc): (usize, usize, usize), vehicle: &str) -> Vec<Kind> {
    distinct(
        (0..deltas.rows.len())
            .filter(|&i| deltas.rows[i][dv] == vehicle)
            .map(|i| Kind {
                speed_kmh: deltas.number(i, ds),
                contact: deltas.rows[i][dc].clone(),
            }),
    )
}

/// The Δ columns the report shows (of a_w and of the tyres' σ_F), with their metric names.
fn delta_metrics(deltas: &Table) -> Vec<(usize, String)> {
    deltas
        .columns
        .iter()
        .enumerate()
        .filter(|(_, c)| c.ends_with(".aw_m_s2_pct") || c.ends_with(".dynamic_force_std_n_pct"))
        .map(|(i, c)| (i, c.trim_start_matches("delta_").trim_end_matches("_pct").to_string()))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_are_numpys_default() {
        // numpy.quantile([1, 2, 3, 4], [0.5, 0.95]) = [2.5, 3.85].
        let v = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile(&v, 0.5), 2.5);
        assert!((quantile(&v, 0.95) - 3.85).abs() < 1e-12);
        assert_eq!(quantile(&v, 1.0), 4.0);
        assert!(quantile(&[], 0.5).is_nan());
    }
}
