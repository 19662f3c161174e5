//! `ridelab modes`: natural frequencies, damping ratios and dominant degrees of freedom.

use super::args::{Format, FormatArgs, ModelArgs};
use crate::table::{num, render};
use ridelab::dynamics::{ModalAnalysis, StateSpace, modal_analysis};
use ridelab::vehicle::{Assembly, Vehicle};
use serde_json::json;

/// Assembles a vehicle and computes its modes.
pub fn analyse(v: &Vehicle) -> anyhow::Result<(Assembly, ModalAnalysis)> {
    let asm = v.assemble()?;
    let ss = StateSpace::from_assembly(&asm)?;
    let modal = modal_analysis(&asm, &ss)?;
    Ok((asm, modal))
}

/// The modes as table rows.
pub fn rows(modal: &ModalAnalysis) -> Vec<Vec<String>> {
    modal
        .modes
        .iter()
        .enumerate()
        .map(|(i, m)| {
            vec![
                (i + 1).to_string(),
                num(m.undamped_hz, 4),
                m.damped_hz.map_or("overdamped".into(), |f| num(f, 4)),
                m.damping_ratio.map_or("-".into(), |z| num(z, 3)),
                format!("{} ({:.0} %)", m.dominant_dof, 100.0 * m.dominant_share),
                num(m.match_mac, 2),
            ]
        })
        .collect()
}

pub const HEADER: [&str; 6] = [
    "mode",
    "undamped_hz",
    "damped_hz",
    "damping_ratio",
    "dominant_dof (energy)",
    "mac",
];

/// Arguments of `ridelab modes`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub output: FormatArgs,
}

pub fn run(a: &Args) -> anyhow::Result<()> {
    let v = super::load_vehicle(&a.model.vehicle, &super::fixed_set(a.model.set.as_deref()))?;
    let (asm, modal) = analyse(&v)?;
    match a.output.format {
        Format::Json => {
            let modes: Vec<_> = modal
                .modes
                .iter()
                .map(|m| {
                    json!({
                        "undamped_hz": m.undamped_hz, "damped_hz": m.damped_hz,
                        "damping_ratio": m.damping_ratio, "overdamped": m.overdamped,
                        "dominant_dof": m.dominant_dof, "dominant_energy_share": m.dominant_share, "match_mac": m.match_mac,
                        "shape": asm.dof_names.iter().zip(&m.shape).map(|(d, x)| (d.clone(), json!(x))).collect::<serde_json::Map<_, _>>(),
                    })
                })
                .collect();
            let eig: Vec<_> = modal
                .eigenvalues
                .iter()
                .map(|l| json!({"re_rad_s": l.re, "im_rad_s": l.im}))
                .collect();
            let tyres: Vec<_> = v
                .wheels
                .iter()
                .zip(&asm.static_tyre_force_n)
                .map(|(w, f)| json!({"wheel": w.name, "static_force_n": f, "nominal_static_load_n": w.nominal_static_load_n}))
                .collect();
            let dofs: serde_json::Map<_, _> = asm
                .dof_names
                .iter()
                .zip(asm.static_displacement.iter())
                .map(|(d, x)| (d.clone(), json!(x)))
                .collect();
            let elements: serde_json::Map<_, _> = v
                .elements
                .iter()
                .zip(&asm.static_element_force_n)
                .map(|(e, f)| (e.name.clone(), json!(f)))
                .collect();
            super::print_json(&json!({
                "model": v.name, "set": v.set, "modes": modes, "eigenvalues": eig, "static_tyre_forces": tyres,
                "linearised": super::linearised_json(&v),
                "static_equilibrium": {
                    "note": "from the unloaded geometry under gravity: DOF displacements in m or rad, element forces in N (compression positive)",
                    "dof_displacement": dofs, "element_force_n": elements,
                },
            }))
        }
        Format::Table => {
            outln!(
                "{} ({} DOF){}",
                v.name,
                v.dofs.len(),
                v.set.as_ref().map_or(String::new(), |s| format!(", set {s}"))
            )?;
            out!("{}", render(&HEADER, &rows(&modal)))?;
            let loads: Vec<String> = v
                .wheels
                .iter()
                .zip(&asm.static_tyre_force_n)
                .map(|(w, f)| format!("{} {:.0} N", w.name, f))
                .collect();
            outln!("static tyre forces: {}", loads.join(", "))?;
            super::print_linearisation(&v, "the modes are the linear model's")?;
            Ok(())
        }
    }
}
