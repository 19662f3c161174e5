//! Continuous IRI and localized roughness (`roughness/continuous.rs`).

use ridelab::road::Profile;
use ridelab::road::synth::{RoadSpec, generate};
use ridelab::roughness::continuous::{continuous_iri, histogram, localized_roughness};
use ridelab::roughness::iri::roughness;

#[test]
fn the_continuous_iri_over_a_segment_long_base_is_the_segment_iri() {
    // A two-path class C road, 1 km at 50 mm (the 250 mm moving average of the slopes on):
    // the window that starts at each 100 m segment's first interval is that segment's IRI, on
    // both paths and as MRI.
    let (p, _) = generate(&RoadSpec::class('C', 1000.0, 0.05, 2, 11).unwrap()).unwrap();
    let (segments, _) = roughness(&p, 100.0).unwrap();
    let c = continuous_iri(&p, 100.0).unwrap();
    assert_eq!(c.base_m, 100.0);
    let per = 2000;
    let mut worst = 0.0f64;
    for (m, s) in segments
        .iter()
        .enumerate()
        .filter(|(_, s)| s.end_m - s.start_m > 99.999)
    {
        let i = m * per;
        assert!(
            (c.centre_m(i) - (s.start_m + 50.0)).abs() < 1e-9,
            "window {i} centre {}",
            c.centre_m(i)
        );
        for (got, want) in [
            (c.tracks[0].1[i], s.iri_left_m_per_km),
            (c.tracks[1].1[i], s.iri_right_m_per_km.unwrap()),
            (c.mri_m_per_km.as_ref().unwrap()[i], s.mri_m_per_km),
        ] {
            worst = worst.max((got / want - 1.0).abs());
        }
    }
    eprintln!("continuous over 100 m against the 100 m segments: largest relative difference {worst:e}");
    assert!(worst < 1e-13, "{worst:e}");
}

/// A smooth road (600 m at 25 mm, one path: long waves of 3 mm and 40 m and 1 mm and 7.3 m) with
/// three half-sine bumps 12 mm high and 0.5 m long at `BUMPS_M`.
const BUMPS_M: [f64; 3] = [120.0, 300.0, 470.0];

fn bumpy(with_bumps: bool) -> Profile {
    use std::f64::consts::PI;
    let y = (0..24_001)
        .map(|i| {
            let x = i as f64 * 0.025;
            let waves = 0.003 * (2.0 * PI * x / 40.0).sin() + 0.001 * (2.0 * PI * x / 7.3).sin();
            let bump: f64 = BUMPS_M
                .iter()
                .filter(|&&b| with_bumps && x >= b && x <= b + 0.5)
                .map(|&b| 0.012 * (PI * (x - b) / 0.5).sin())
                .sum();
            waves + bump
        })
        .collect();
    Profile::single(0.0, 0.025, y).unwrap()
}

#[test]
fn localized_roughness_finds_the_planted_bumps_and_nothing_else() {
    let base = 7.62;
    let background = continuous_iri(&bumpy(false), base).unwrap();
    let quiet = background.index_m_per_km().iter().cloned().fold(0.0, f64::max);
    let c = continuous_iri(&bumpy(true), base).unwrap();
    assert_eq!(c.base_m, 7.625); // 305 intervals of 25 mm, the nearest to 25 ft
    // A threshold twice the smooth road's worst.
    let threshold = 2.0 * quiet;
    let found = localized_roughness(&c, c.index_m_per_km(), threshold, 0.0).unwrap();
    eprintln!(
        "smooth road's largest continuous IRI {quiet:.3} m/km, threshold {threshold:.3}: {:?}",
        found.features
    );
    assert_eq!(found.features.len(), BUMPS_M.len(), "{:?}", found.features);
    for (f, b) in found.features.iter().zip(BUMPS_M) {
        // A window sees the bump once its far end reaches it: the feature starts no earlier
        // than half a base before the bump, and the bump's own windows are in it.
        assert!(
            f.start_m >= b - base / 2.0 - 0.025 && f.start_m <= b + 0.5,
            "{f:?} for the bump at {b} m"
        );
        assert!(f.end_m >= b + 0.5, "{f:?}");
        assert!(
            f.peak_at_m >= b - base / 2.0 && f.peak_at_m <= b + 0.5 + base / 2.0,
            "{f:?}"
        );
        assert!(f.peak_m_per_km > threshold && f.base_m == 7.625);
        assert!((f.length_m - (f.end_m - f.start_m + 0.025)).abs() < 1e-9);
    }
    assert!((found.total_length_m - found.features.iter().map(|f| f.length_m).sum::<f64>()).abs() < 1e-9);
    // A minimum length longer than every feature drops them all and counts them.
    let longest = found.features.iter().map(|f| f.length_m).fold(0.0, f64::max);
    let none = localized_roughness(&c, c.index_m_per_km(), threshold, longest + 0.1).unwrap();
    assert!(none.features.is_empty() && none.dropped_short == 3);
}

#[test]
fn bad_bases_thresholds_and_lengths_are_refused() {
    let p = bumpy(true);
    for (base, part) in [
        (0.0, "must be > 0"),
        (f64::NAN, "must be > 0"),
        (0.01, "shorter than the profile spacing"),
        (700.0, "longer than"),
    ] {
        let e = continuous_iri(&p, base).unwrap_err().to_string();
        assert!(e.contains(part), "{base}: {e}");
    }
    let c = continuous_iri(&p, 7.62).unwrap();
    for (threshold, min_length, part) in [
        (-1.0, 0.0, "threshold -1 m/km"),
        (f64::INFINITY, 0.0, "threshold inf"),
        (1.0, -2.0, "minimum feature length -2 m"),
    ] {
        let e = localized_roughness(&c, c.index_m_per_km(), threshold, min_length)
            .unwrap_err()
            .to_string();
        assert!(e.contains(part), "{e}");
    }
    let short = Profile::single(0.0, 0.25, vec![0.0; 20]).unwrap();
    assert!(
        continuous_iri(&short, 1.0)
            .unwrap_err()
            .to_string()
            .contains("too short")
    );
}

#[test]
fn the_roughness_histogram_counts_every_window_once() {
    let c = continuous_iri(&bumpy(true), 7.62).unwrap();
    let index = c.index_m_per_km();
    let bins = histogram(&c, index, 0.25).unwrap();
    let largest = index.iter().cloned().fold(0.0, f64::max);
    assert_eq!(bins.len(), (largest / 0.25).floor() as usize + 1);
    assert!((bins.iter().map(|b| b.share).sum::<f64>() - 1.0).abs() < 1e-12);
    assert!((bins.iter().map(|b| b.length_m).sum::<f64>() - c.len() as f64 * 0.025).abs() < 1e-6);
    // Each bin holds exactly the windows whose value lies in it.
    for b in &bins {
        let n = index
            .iter()
            .filter(|&&v| v >= b.from_m_per_km && v < b.to_m_per_km)
            .count();
        assert!((b.length_m - n as f64 * 0.025).abs() < 1e-9, "{b:?}: {n} windows");
    }
    assert!(
        histogram(&c, index, 0.0)
            .unwrap_err()
            .to_string()
            .contains("must be > 0")
    );
    for tiny in [1e-9, 1e-300] {
        let e = histogram(&c, index, tiny).unwrap_err().to_string();
        assert!(e.contains("more than 100000 bins"), "{e}");
    }
}
