//! Times IRI (ASTM E1926) and the continuous IRI over 25 ft over a long synthetic profile, the
//! synthesis of a 10⁷-sample two-track ISO 8608 road, and the profiler cross-correlation of two
//! 10⁵-sample runs (±5 m searched), and the IRI of both tracks of a two-track road one after the
//! other and together; prints one JSON line (used by `bench/peers.py --job road`).
//!
//! `cargo run --release --example road_throughput -- [IRI_SAMPLES] [SYNTH_SAMPLES] [CSV_OUT]`
//! writes the IRI profile to CSV_OUT when given, so a peer can compute the same IRI.

use ridelab::road::Profile;
use ridelab::road::synth::{RoadSpec, generate};
use ridelab::roughness::continuous::continuous_iri;
use ridelab::roughness::correlate;
use ridelab::roughness::iri::{QuarterCarFilter, iri_segments, iri_segments_of_two, rectified_slope};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n_iri: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(10_000_000);
    let n_syn: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(10_000_000);
    let dx = 0.25;
    let spec = RoadSpec::class('C', (n_iri - 1) as f64 * dx, dx, 1, 3).expect("spec");
    let (p, _) = generate(&spec).expect("road");
    if let Some(path) = args.get(3) {
        let mut s = String::with_capacity(p.len() * 14);
        for z in &p.left_m {
            s += &format!("{z:.9}\n");
        }
        std::fs::write(path, s).expect("write");
    }
    let mut t_iri = f64::INFINITY;
    let mut iri = 0.0;
    for _ in 0..3 {
        let t0 = Instant::now();
        iri = iri_segments(&p.left_m, 0.0, dx, 1e9).expect("iri")[0].value_m_per_km;
        t_iri = t_iri.min(t0.elapsed().as_secs_f64());
    }
    // Both wheel paths of a two-track road: one pass each, then the two filters together.
    let two = generate(&RoadSpec::class('C', (n_iri - 1) as f64 * dx, dx, 2, 5).expect("spec"))
        .expect("road")
        .0;
    let right = two.right_m.as_ref().expect("two tracks");
    let (mut t_each, mut t_both) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..3 {
        let t0 = Instant::now();
        let l = iri_segments(&two.left_m, 0.0, dx, 1e9).expect("iri");
        let r = iri_segments(right, 0.0, dx, 1e9).expect("iri");
        t_each = t_each.min(t0.elapsed().as_secs_f64());
        let t0 = Instant::now();
        let both = iri_segments_of_two(&two.left_m, right, 0.0, dx, 1e9).expect("iri");
        t_both = t_both.min(t0.elapsed().as_secs_f64());
        assert_eq!(both, [l, r], "two tracks together give each track's own IRI");
    }
    let best_of_3 = |f: &dyn Fn()| {
        (0..3)
            .map(|_| {
                let t0 = Instant::now();
                f();
                t0.elapsed().as_secs_f64()
            })
            .fold(f64::INFINITY, f64::min)
    };
    let t_ciri = best_of_3(&|| {
        continuous_iri(&p, 7.62).expect("continuous iri");
    });
    let runs: Vec<Profile> = [11, 12]
        .into_iter()
        .map(|seed| {
            let spec = RoadSpec::class('C', 99_999.0 * 0.025, 0.025, 1, seed).expect("spec");
            generate(&spec).expect("road").0
        })
        .collect();
    let t_corr = best_of_3(&|| {
        correlate::profiles(&runs[0], &runs[1], 5.0).expect("correlate");
    });
    let rs = rectified_slope(&QuarterCarFilter::GOLDEN_CAR, &p.left_m, dx).expect("filter");
    let check = 1000.0 * rs.iter().sum::<f64>() / rs.len() as f64;
    let syn = RoadSpec::class('C', (n_syn - 1) as f64 * 0.025, 0.025, 2, 7).expect("spec");
    let t0 = Instant::now();
    let (q, _) = generate(&syn).expect("road");
    let t_syn = t0.elapsed().as_secs_f64();
    println!(
        "{{\"iri_samples\": {}, \"iri_seconds\": {t_iri:.6}, \"iri_samples_per_second\": {:.0}, \"iri_m_per_km\": {iri}, \"iri_check\": {}, \"synth_samples\": {}, \"synth_tracks\": 2, \"synth_seconds\": {t_syn:.6}, \"continuous_iri_seconds\": {t_ciri:.6}, \"correlate_1e5_seconds\": {t_corr:.6}, \"iri_two_tracks_one_by_one_seconds\": {t_each:.6}, \"iri_two_tracks_together_seconds\": {t_both:.6}, \"iri_together_samples_per_second_per_track\": {:.0}}}",
        p.len(),
        p.len() as f64 / t_iri,
        check,
        q.len(),
        two.len() as f64 / t_both
    );
}
