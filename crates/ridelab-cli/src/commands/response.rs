//! `ridelab response`: the spectral (frequency-domain) prediction for an ISO 8608 road.

use super::args::{Format, FormatArgs, SpeedArgs, Spelled, VehicleArgs};
use crate::table::{num, render};
use ridelab::dynamics::spectral::{self, SpectralResponse, speed_responses};
use ridelab::ride::SetRule;
use ridelab::vehicle::{self, Vehicle};
use serde_json::json;

/// Arguments of `ridelab response`.
#[derive(clap::Args)]
pub struct Args {
    /// The road: class:A … class:H (two wheel paths, isotropic coherence, 1.5 m track width).
    #[arg(long, value_parser = class_road)]
    pub road: Spelled<char>,
    #[command(flatten)]
    pub speeds: SpeedArgs,
    #[command(flatten)]
    pub vehicle: VehicleArgs,
    #[command(flatten)]
    pub output: FormatArgs,
}

/// `--road class:C`: the class letter (checked against A … H by the road's spectrum).
fn class_road(s: &str) -> Result<Spelled<char>, String> {
    s.strip_prefix("class:")
        .and_then(|c| c.trim().chars().next())
        .map(|class| Spelled {
            text: s.into(),
            value: class,
        })
        .ok_or_else(|| "use class:A … class:H".to_string())
}

pub fn run(a: &Args) -> anyhow::Result<()> {
    let (vehicle, set, speeds_kmh, format) = (
        a.vehicle.vehicle.as_str(),
        a.vehicle.set.as_str(),
        &a.speeds.speed[..],
        a.output.format,
    );
    let (road, class) = (a.road.text.as_str(), a.road.value);
    let spec = spectral::class_road(class)?;
    let doc = vehicle::load(vehicle)?;
    let runs: Vec<(f64, Vehicle, SpectralResponse)> = speed_responses(&doc, &SetRule::parse(set), &spec, speeds_kmh)?
        .into_iter()
        .map(|r| (r.speed_kmh, r.vehicle, r.response))
        .collect();
    match format {
        Format::Json => super::print_json(&json!({
            "vehicle": vehicle, "road": road, "gd_n0_m3": spec.gd_n0_m3, "waviness": spec.waviness,
            "band_cycles_per_m": [spec.band.0, spec.band.1], "track_width_m": spec.track_width_m,
            "runs": runs.iter().map(|(speed, v, r)| json!({
                "speed_kmh": speed, "set": v.set,
                "linearised": super::linearised_json(v),
                "outputs": v.outputs.iter().enumerate().map(|(i, o)| json!({
                    "name": o.name, "unit": o.unit(v), "rms": r.rms[i], "aw_m_s2": r.aw_m_s2[i],
                })).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
        })),
        Format::Table => {
            for (speed, v, r) in &runs {
                outln!(
                    "{} on an ISO 8608 class {class} road at {} km/h (spectral prediction), set {}",
                    vehicle,
                    num(*speed, 4),
                    v.set.as_deref().unwrap_or("base")
                )?;
                let rows: Vec<Vec<String>> = v
                    .outputs
                    .iter()
                    .enumerate()
                    .map(|(i, o)| {
                        vec![
                            o.name.clone(),
                            o.unit(v).into(),
                            num(r.rms[i], 4),
                            r.aw_m_s2[i].map_or("-".into(), |a| num(a, 4)),
                        ]
                    })
                    .collect();
                out!("{}", render(&["output", "unit", "rms", "aw_m_s2"], &rows))?;
                super::print_linearisation(v, "the spectral method is linear")?;
                outln!()?;
            }
            Ok(())
        }
    }
}
