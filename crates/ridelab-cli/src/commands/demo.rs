//! `ridelab demo`: the main job on built-in defaults, no files needed — one screen of results and
//! an HTML report.

use crate::table::render;
use rayon::prelude::*;
use ridelab::report::html::{RideReport, ride_report};
use ridelab::ride::{self, Record, Request};
use ridelab::road::contact::Contact;
use ridelab::vehicle::{SetChoice, load};

/// The hump course of the Sapienza study, embedded so the demo needs no files.
const SAPIENZA_A: &str = include_str!("../../../../courses/sapienza-a.toml");

/// Arguments of `ridelab demo`.
#[derive(clap::Args)]
pub struct Args {
    /// Where to write the HTML report.
    #[arg(long, default_value = "ridelab-demo.html")]
    pub report: String,
}

pub fn run(a: &Args) -> anyhow::Result<()> {
    let report_path = a.report.as_str();
    let started = std::time::Instant::now();
    // Before anything is printed: with `--report -` the printout goes to standard error.
    let report_file = crate::output_path(report_path);
    outln!("ridelab demo — rides of three built-in vehicles, ISO 2631-1 comfort and dynamic tyre forces\n")?;

    outln!("1. full-car-8dof-sapienza over hump course A (two 43 mm trapezoidal humps 75 m apart),")?;
    outln!("   parameter set by speed, against the source's first measured series (docs/validation.md)")?;
    outln!("   ridelab ride full-car-8dof-sapienza --road courses/sapienza-a.toml --speed 20,30,40,50,60,70")?;
    let course = ridelab::road::course::parse_course(SAPIENZA_A, "courses/sapienza-a.toml")?;
    let hump = ridelab::road::course::render(&course, "courses/sapienza-a.toml")?;
    let doc = load("full-car-8dof-sapienza")?;
    let measured = [0.34, 0.49, 0.55, 0.56, 0.63, 0.67];
    let speeds = [20.0, 30.0, 40.0, 50.0, 60.0, 70.0];
    let rows = speeds
        .par_iter()
        .zip(measured)
        .map(|(&speed, m)| {
            let v = doc.resolve(&SetChoice::Auto { speed_kmh: speed })?;
            let r = ride::run(&Request::new(&v, &hump, speed))?;
            let seat = r.seats.iter().find(|s| s.name == "seat_acceleration");
            Ok(vec![
                format!("{speed:.0}"),
                r.set.unwrap_or_default(),
                seat.map_or("-".into(), |s| format!("{:.3}", s.comfort.aw_m_s2)),
                format!("{m:.2}"),
                seat.map_or("-".into(), |s| s.comfort.comfort_label.to_string()),
            ])
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    out!(
        "{}",
        render(
            &[
                "speed_kmh",
                "set",
                "seat_aw_m_s2",
                "measured_m_s2",
                "ISO 2631-1 Annex C"
            ],
            &rows
        )
    )?;

    outln!("\n2. bus-10dof over a generated ISO 8608 class C road (1 km, two correlated wheel paths)")?;
    outln!("   ridelab ride bus-10dof --road class:C,seed=1,length=1000 --speed 40,60,80,100 --contact point,cams")?;
    let road = super::ride::load_road("class:C,seed=1,length=1000", &Default::default())?;
    let bus = load("bus-10dof")?.resolve(&SetChoice::Base)?;
    let jobs: Vec<(f64, Contact)> = [Contact::Point, Contact::parse("cams")?]
        .into_iter()
        .flat_map(|c| [40.0, 60.0, 80.0, 100.0].map(|s| (s, c)))
        .collect();
    let runs = jobs
        .par_iter()
        .map(|&(speed, c)| {
            let request = Request::new(&bus, &road, speed).contact(c).segments(250.0);
            Ok(ride::run(&request.record(Record::Series))?)
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    let rows: Vec<Vec<String>> = runs
        .iter()
        .filter(|r| r.contact == Contact::Point)
        .map(|r| {
            let mut row = vec![format!("{:.0}", r.speed_kmh)];
            row.extend(r.seats.iter().map(|s| format!("{:.3}", s.comfort.aw_m_s2)));
            row.extend(
                r.tyres
                    .iter()
                    .take(1)
                    .map(|t| format!("{:.3}", t.dynamic_load_coefficient)),
            );
            row
        })
        .collect();
    let mut head = vec!["speed_kmh".to_string()];
    head.extend(runs[0].seats.iter().map(|s| format!("{}_aw", s.name)));
    head.push("front_left_dlc".into());
    let head: Vec<&str> = head.iter().map(String::as_str).collect();
    out!("{}", render(&head, &rows))?;

    outln!("\n3. planar-12dof-iso5982 over class C at 25 mm (500 m): the three contact models of the")?;
    outln!("   tyre-contact study; Δ = change from point contact")?;
    outln!(
        "   ridelab ride planar-12dof-iso5982 --road class:C,seed=3,length=500,spacing=0.025 --speed 60,90,120 --contact point,average,cams"
    )?;
    let road12 = super::ride::load_road("class:C,seed=3,length=500,spacing=0.025", &Default::default())?;
    let car = load("planar-12dof-iso5982")?.resolve(&SetChoice::Base)?;
    let contacts = [Contact::Point, Contact::parse("average")?, Contact::parse("cams")?];
    let jobs: Vec<(f64, Contact)> = [60.0, 90.0, 120.0]
        .into_iter()
        .flat_map(|s| contacts.map(|c| (s, c)))
        .collect();
    let rides = jobs
        .par_iter()
        .map(|&(speed, c)| Ok(ride::run(&Request::new(&car, &road12, speed).contact(c))?))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let rows: Vec<Vec<String>> = rides
        .chunks(3)
        .flat_map(|trio| {
            let point = &trio[0];
            trio.iter().map(move |r| {
                let d = |a: f64, b: f64| format!("{:+.1} %", 100.0 * (a / b - 1.0));
                let (aw, aw0) = (r.seats[0].comfort.aw_m_s2, point.seats[0].comfort.aw_m_s2);
                let (f, f0) = (r.tyres[0].dynamic_force_std_n, point.tyres[0].dynamic_force_std_n);
                vec![
                    format!("{:.0}", r.speed_kmh),
                    r.contact.name().into(),
                    format!("{aw:.3}"),
                    d(aw, aw0),
                    format!("{f:.0}"),
                    d(f, f0),
                ]
            })
        })
        .collect();
    out!(
        "{}",
        render(
            &[
                "speed_kmh",
                "contact",
                "driver_aw_m_s2",
                "Δ_aw",
                "front_dynamic_force_std_n",
                "Δ_force"
            ],
            &rows
        )
    )?;

    let html = ride_report(&RideReport {
        vehicle_name: "bus-10dof",
        road_name: "class:C,seed=1,length=1000",
        vehicle: &bus,
        profile: &road,
        runs: &runs,
    })?;
    ridelab::report::write_output(report_file, html.as_bytes())?;
    outln!(
        "\nHTML report of the bus runs: {report_path} ({} kB). Done in {:.2} s.",
        html.len() / 1000,
        started.elapsed().as_secs_f64()
    )?;
    outln!(
        "More: ridelab models | modes <vehicle> | road iri|psd|localized <profile> | comfort <file.csv> | response"
    )?;
    Ok(())
}
