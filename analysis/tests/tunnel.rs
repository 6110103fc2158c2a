//! A tunnel scan's figures against scans made from a closed form: a
//! Gaussian plume whose centre drifts sideways at a known rate and whose
//! width grows as sqrt(sigma0^2 + g (x - x_s)), read with noise; and a wind
//! map of known speeds.

use analysis::tunnel::{plume_estimates, wind_homogeneity, PlumeOptions, WorkingArea};
use datasets::{Scan, ScanMetadata, ScanPoint, ScanQuantity, ScanSource};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

const SOURCE_X: f64 = 1.0;
const SOURCE_Y: f64 = 2.0;
const DRIFT: f64 = 0.05;
const BASELINE: f64 = 200.0;
const PEAK: f64 = 400.0;

/// The known plume's section sd at `x`: 3 cm at the source, growing.
fn sigma(x: f64) -> f64 {
    (0.03f64.powi(2) + 0.0006 * (x - SOURCE_X)).sqrt()
}

/// The known plume's mean reading at (x, y).
fn reading(x: f64, y: f64) -> f64 {
    let centre = SOURCE_Y + DRIFT * (x - SOURCE_X);
    let s = sigma(x);
    // The peak falls as the section widens (the odor's flux conserved).
    BASELINE + PEAK * sigma(2.0) / s * (-(y - centre).powi(2) / (2.0 * s * s)).exp()
}

/// The thesis's odor grid (30 cm downwind, 5 cm across) from 2 m to 13 m,
/// each point the mean of `n` readings of sd `noise` (0: exact).
fn odor_scan(noise: f64, seed: u64) -> Scan {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = 200u32;
    let mean_noise = Normal::new(0.0, noise / f64::from(n).sqrt()).unwrap();
    let mut points = Vec::new();
    for i in 0..=36 {
        let x = 2.0 + 0.3 * i as f64;
        for j in 0..=60 {
            let y = 0.5 + 0.05 * j as f64;
            let value = reading(x, y)
                + if noise > 0.0 {
                    mean_noise.sample(&mut rng)
                } else {
                    0.0
                };
            points.push(ScanPoint {
                x_m: x,
                y_m: y,
                z_m: 0.05,
                quantity: ScanQuantity::Odor,
                value,
                sd: (noise > 0.0).then_some(noise),
                n: (noise > 0.0).then_some(n),
            });
        }
    }
    let metadata = ScanMetadata {
        source: Some(ScanSource {
            x_m: SOURCE_X,
            y_m: SOURCE_Y,
            z_m: 0.05,
        }),
        arena: Some((16.0, 4.0)),
        ..ScanMetadata::default()
    };
    Scan { metadata, points }
}

#[test]
fn an_exact_plume_gives_its_width_centre_and_drift() {
    let scan = odor_scan(0.0, 0);
    let estimates = plume_estimates(&scan, &PlumeOptions::default());
    assert_eq!(estimates.len(), 1);
    let e = &estimates[0];
    assert_eq!(e.sections.len(), 37);
    for s in &e.sections {
        let fit = s
            .fit
            .as_ref()
            .unwrap_or_else(|| panic!("x = {}: {:?}", s.x_m, s.unavailable));
        assert!(
            (fit.spread_m - 4.0 * sigma(s.x_m)).abs() < 1e-6,
            "x = {}: {fit:?}",
            s.x_m
        );
        assert!((fit.centre_y_m - (SOURCE_Y + DRIFT * (s.x_m - SOURCE_X))).abs() < 1e-6);
        assert!((fit.baseline - BASELINE).abs() < 1e-6);
        // Above baseline + 100: 2 s sqrt(2 ln(A / 100)).
        let a = PEAK * sigma(2.0) / sigma(s.x_m);
        let expected = 2.0 * sigma(s.x_m) * (2.0 * (a / 100.0).ln()).sqrt();
        assert!((fit.width_m.unwrap() - expected).abs() < 1e-6, "{fit:?}");
    }
    let (drift, drift_sd) = e.drift_per_m().unwrap();
    assert!(
        (drift - DRIFT).abs() < 1e-8 && drift_sd < 1e-6,
        "{drift} +- {drift_sd}"
    );
    let centre = e.centre_line.unwrap();
    assert!((centre.at_reference - SOURCE_Y).abs() < 1e-7);
}

#[test]
fn a_noisy_plume_gives_its_width_and_drift_within_their_uncertainty() {
    let scan = odor_scan(40.0, 7);
    let e = &plume_estimates(&scan, &PlumeOptions::default())[0];
    let (drift, drift_sd) = e.drift_per_m().unwrap();
    // Informative (a tenth of the drift) and honest (within 2 sd).
    assert!(drift_sd > 0.0 && drift_sd < 0.005, "drift sd {drift_sd}");
    assert!(
        (drift - DRIFT).abs() < 2.0 * drift_sd,
        "drift {drift} +- {drift_sd}"
    );
    // Each row's width: about two thirds within one sd of the truth, nearly
    // all within two (the sds are neither too small nor too large).
    let errors: Vec<f64> = e
        .sections
        .iter()
        .map(|s| {
            let fit = s
                .fit
                .as_ref()
                .unwrap_or_else(|| panic!("x = {}: {:?}", s.x_m, s.unavailable));
            assert!(fit.spread_sd_m > 0.0 && fit.spread_sd_m < 0.02, "{fit:?}");
            (fit.spread_m - 4.0 * sigma(s.x_m)).abs() / fit.spread_sd_m
        })
        .collect();
    let within = |k: f64| errors.iter().filter(|&&e| e < k).count() as f64 / errors.len() as f64;
    assert!((0.5..=0.9).contains(&within(1.0)), "{errors:?}");
    assert!(within(2.0) >= 0.88, "{errors:?}");
    // The width line at 12 m against the known width there.
    let (w, w_sd) = e.spread_at(12.0).unwrap();
    assert!(
        (w - 4.0 * sigma(12.0)).abs() < 2.0 * w_sd.max(0.01),
        "{w} +- {w_sd}"
    );
}

#[test]
fn rows_without_a_plume_or_too_coarse_say_why() {
    // The plume ends half way: the far rows are fresh air.
    let mut scan = odor_scan(40.0, 3);
    for p in scan.points.iter_mut().filter(|p| p.x_m > 8.0) {
        p.value = BASELINE + (p.value - reading(p.x_m, p.y_m));
    }
    let e = &plume_estimates(&scan, &PlumeOptions::default())[0];
    let far = e.sections.iter().filter(|s| s.x_m > 8.0);
    for s in far {
        assert!(s.fit.is_none(), "x = {}: {:?}", s.x_m, s.fit);
        assert!(
            s.unavailable.as_deref().unwrap().contains("no plume"),
            "{:?}",
            s.unavailable
        );
    }
    assert!(e.drift_per_m().is_some());
    // Readings 50 cm apart across a section of sd 4 to 10 cm.
    let mut coarse = odor_scan(0.0, 0);
    coarse
        .points
        .retain(|p| ((p.y_m - 0.5) / 0.05).round() as i64 % 10 == 0);
    let e = &plume_estimates(&coarse, &PlumeOptions::default())[0];
    assert!(e.sections.iter().all(|s| s.fit.is_none()));
    assert!(
        e.unavailable.as_deref().unwrap().contains("0 of 37"),
        "{:?}",
        e.unavailable
    );
    let reasons: Vec<_> = e
        .sections
        .iter()
        .filter_map(|s| s.unavailable.clone())
        .collect();
    assert!(
        reasons
            .iter()
            .any(|r| r.contains("too coarse") || r.contains("readings across")),
        "{reasons:?}"
    );
}

#[test]
fn the_wind_is_as_homogeneous_as_its_points() {
    // Speeds 0.9 .. 1.1 on a 20 cm grid; the working area leaves out the
    // fastest column.
    let mut points = Vec::new();
    for i in 0..=10 {
        for j in 0..=4 {
            points.push(ScanPoint {
                x_m: 2.0 + 0.2 * i as f64,
                y_m: 1.0 + 0.2 * j as f64,
                z_m: 0.1,
                quantity: ScanQuantity::WindSpeed,
                value: 0.9 + 0.02 * i as f64,
                sd: Some(0.05),
                n: Some(25),
            });
        }
    }
    let scan = Scan {
        metadata: ScanMetadata::default(),
        points,
    };
    let h = &wind_homogeneity(&scan, None)[0];
    assert_eq!(h.points, 55);
    assert!((h.mean_m_s - 1.0).abs() < 1e-12 && (h.range_m_s - 0.2).abs() < 1e-12);
    // sd of 0.9 + 0.02 i over i = 0..10 (each 5 times), n - 1 = 54.
    let var: f64 = (0..=10)
        .map(|i| (0.02 * (i as f64 - 5.0)).powi(2) * 5.0)
        .sum::<f64>()
        / 54.0;
    assert!((h.sd_m_s - var.sqrt()).abs() < 1e-12);
    assert!((h.mean_sd_m_s - var.sqrt() / 55f64.sqrt()).abs() < 1e-12);
    assert!((h.range_sd_m_s.unwrap() - (0.01f64 * 0.01 * 2.0).sqrt()).abs() < 1e-12);
    let area: WorkingArea = "2,3.9,0,4".parse().unwrap();
    let h = &wind_homogeneity(&scan, Some(area))[0];
    assert_eq!(h.points, 50);
    assert!((h.max_m_s - 1.08).abs() < 1e-12);
    assert!("2,1,0,4".parse::<WorkingArea>().is_err());
}
