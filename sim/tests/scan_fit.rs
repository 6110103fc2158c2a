//! The simulated plume against a tunnel scan: the closed-form mean plume
//! checked against a long simulation, and the fit recovering the known
//! parameters of synthetic scans (issue 25's acceptance).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sim::{
    fit_plume, synthetic_scan, FitOptions, GridAxis, MeanPlume, Plume, ScanGrid, ScanPlan,
    SimConfig, WindField,
};

fn config(extra: &str) -> SimConfig {
    toml::from_str(&format!(
        "label = \"scan\"\nalgorithm = {{ kind = \"casting\", beta_deg = 10.0, d_lost_m = 0.5 }}\n{extra}"
    ))
    .unwrap()
}

/// A plan scanning x from 2 to 14 m downwind every metre, 60 cm either side
/// of the centre line every 5 cm, 20 s a point, no wind scan.
fn plan(config: &SimConfig, seed: u64) -> ScanPlan {
    let (xs, ys) = (config.source.x_m, config.source_y());
    let mut plan = ScanPlan::thesis(config, seed);
    plan.odor_grid = ScanGrid {
        x: GridAxis {
            from_m: xs + 2.0,
            to_m: xs + 14.0,
            step_m: 1.0,
        },
        y: GridAxis {
            from_m: ys - 0.8,
            to_m: ys + 0.8,
            step_m: 0.05,
        },
    };
    plan.wind_grid = None;
    plan
}

#[test]
fn the_mean_plume_is_the_long_simulations_average() {
    let config = config("");
    let mean = MeanPlume::of(&config).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut wind = WindField::from_config(&config, &mut rng).unwrap();
    let mut plume = Plume::from_config(&config);
    let dt = config.dt_s;
    for _ in 0..(config.warm_up_s() / dt) as usize {
        wind.step(dt, &mut rng);
        plume.step(&wind, &mut rng);
    }
    let (xs, ys) = (config.source.x_m, config.source_y());
    let points: Vec<(f64, f64)> = [1.0, 4.0, 10.0, 14.0]
        .iter()
        .flat_map(|dx| [0.0, 0.08, 0.16].map(|dy| (xs + dx, ys + dy)))
        .collect();
    let mut sums = vec![0.0; points.len()];
    let steps = (300.0 / dt) as usize;
    for _ in 0..steps {
        wind.step(dt, &mut rng);
        plume.step(&wind, &mut rng);
        for (k, &(x, y)) in points.iter().enumerate() {
            sums[k] += plume.concentration(x, y, &wind, &mut rng);
        }
    }
    for (k, &(x, y)) in points.iter().enumerate() {
        let simulated = sums[k] / steps as f64;
        let closed = mean.concentration(x, y);
        assert!(
            (simulated / closed - 1.0).abs() < 0.03,
            "({x}, {y}): {simulated} vs {closed}"
        );
    }
}

/// The probe of the fit's tests: the odor board's noise and its 0.1 s
/// response, the same rising and recovering (a linear lag keeps the mean;
/// the board's slower recovery does not, see the next test).
const PROBE: &str = "odor_sensor = { rise_t90_s = 0.1, recovery_t90_s = 0.1 }";

/// The known plume of the recovery tests (with the board's baseline).
const KNOWN: &[(&str, f64)] = &[
    ("sigma_p_m_s", 0.14),
    ("particles", 1.2e10),
    ("drift_per_m", 0.0),
    ("baseline", 200.0),
];

/// Each parameter within two of its reported sd of the known one.
fn assert_recovered(fit: &sim::PlumeFit, known: &[(&str, f64)]) {
    for &(name, value) in known {
        let p = fit.parameter(name).unwrap();
        let sd = p.sd.expect("a fitted parameter has an sd");
        assert!(
            (p.value - value).abs() < 2.0 * sd,
            "{name}: fitted {} +- {sd}, known {value}",
            p.value
        );
    }
}

#[test]
fn the_fit_recovers_a_synthetic_scans_plume() {
    let truth = config(&format!(
        "plume = {{ model = \"filament\", sigma_p_m_s = 0.14, particles = 1.2e10 }}\n{PROBE}"
    ));
    let scan = synthetic_scan(&truth, &plan(&truth, 11)).unwrap();
    let fit = fit_plume(&scan, &FitOptions::default()).unwrap();
    assert_recovered(&fit, KNOWN);
    // The fixed ones are as the fit started, without an sd.
    let gamma = fit.parameter("gamma_m2_s").unwrap();
    assert_eq!((gamma.value, gamma.sd), (4e-7, None));
}

#[test]
fn a_drift_of_5_cm_per_m_is_recovered() {
    let truth = config(&format!(
        "plume = {{ model = \"filament\", drift_per_m = 0.05 }}\n{PROBE}"
    ));
    let mut plan = plan(&truth, 12);
    // The plume leaves the source's line by 70 cm at 14 m: scan where it goes.
    plan.odor_grid.y = GridAxis {
        from_m: 1.5,
        to_m: 3.4,
        step_m: 0.05,
    };
    let scan = synthetic_scan(&truth, &plan).unwrap();
    let fit = fit_plume(&scan, &FitOptions::default()).unwrap();
    assert_recovered(&fit, &[("drift_per_m", 0.05), ("sigma_p_m_s", 0.1)]);
    let sd = fit.parameter("drift_per_m").unwrap().sd.unwrap();
    assert!(sd < 0.002, "{sd}");
    // The fitted plume drifts by it in the simulator too.
    let sim::PlumeConfig::Filament { drift_per_m, .. } = fit.plume else {
        unreachable!()
    };
    assert!((drift_per_m - 0.05).abs() < 2.0 * sd);
}

/// The shipped odor board (its recovery ten times slower than its rise)
/// scanned as `plumelab sim scan` does (20 s a point, no settling, the
/// serpentine path): the fit models the board and recovers the plume, over
/// a few seeds.
#[test]
fn the_fit_recovers_the_plume_through_the_shipped_board() {
    for seed in [11, 12, 13] {
        let truth =
            config("plume = { model = \"filament\", sigma_p_m_s = 0.14, particles = 1.2e10 }");
        let scan = synthetic_scan(&truth, &plan(&truth, seed)).unwrap();
        let fit = fit_plume(&scan, &FitOptions::default()).unwrap();
        assert!(fit.warnings.is_empty(), "{:?}", fit.warnings);
        assert!(fit.probe.contains("MiCS-5521"), "{}", fit.probe);
        assert_recovered(&fit, KNOWN);
    }
}

/// A scan whose sensor the fit does not know is fitted as a linear,
/// instantaneous probe, and says so; through the shipped board that reads
/// high (the board's slow recovery holds the reading up between filaments).
#[test]
fn an_unknown_sensor_is_fitted_as_linear_with_a_warning() {
    let truth = config("plume = { model = \"filament\", sigma_p_m_s = 0.14, particles = 1.2e10 }");
    let mut scan = synthetic_scan(&truth, &plan(&truth, 11)).unwrap();
    scan.metadata.sensor = Some("PID 3000".into());
    let fit = fit_plume(&scan, &FitOptions::default()).unwrap();
    assert!(
        fit.warnings.len() == 1 && fit.warnings[0].contains("PID 3000"),
        "{:?}",
        fit.warnings
    );
    assert!(fit.probe.contains("linear"), "{}", fit.probe);
    let p = fit.parameter("particles").unwrap();
    assert!(p.value > 1.2e10 + 4.0 * p.sd.unwrap(), "{p:?}");
}

/// The thesis's tunnel (the shipped plume and odor board) scanned as the
/// lab scanned it (30 x 5 cm, 20 s a point), a metre either side of the
/// centre line: the fitted plume is the thesis's 35 cm wide 14 m downwind.
#[test]
fn the_thesis_tunnels_scan_gives_a_35_cm_plume_at_14_m() {
    let truth = config("");
    let mut plan = ScanPlan::thesis(&truth, 3);
    let ys = truth.source_y();
    plan.odor_grid = ScanGrid::thesis(&truth, 0.3, 0.05, 14.0);
    plan.odor_grid.y = GridAxis {
        from_m: ys - 1.0,
        to_m: ys + 1.0,
        step_m: 0.05,
    };
    let scan = synthetic_scan(&truth, &plan).unwrap();
    let fit = fit_plume(&scan, &FitOptions::default()).unwrap();
    let width = fit.width_m(14.0);
    assert!((width.value - 0.354).abs() < 0.015, "{width:?}");
    // The wind's speed is the anemometer's, within its sd of the tunnel's.
    let u = fit.wind_speed;
    assert!(
        (u.value - 1.0).abs() < 3.0 * u.sd.unwrap().max(1e-3),
        "{u:?}"
    );
}

#[test]
fn a_scan_that_cannot_tell_a_parameter_is_refused_naming_it() {
    let truth = config(PROBE);
    let scan = synthetic_scan(&truth, &plan(&truth, 4)).unwrap();
    // gamma and sigma_p widen the mean plume alike.
    let both = FitOptions {
        free: vec![
            sim::FitParameter::SigmaP,
            sim::FitParameter::Gamma,
            sim::FitParameter::Particles,
        ],
        ..FitOptions::default()
    };
    let e = fit_plume(&scan, &both).unwrap_err().to_string();
    assert!(
        e.starts_with("gamma_m2_s: not identifiable") && e.contains("sigma_p_m_s"),
        "{e}"
    );
    // One cross-section cannot tell the width at the source from the walk.
    let mut one = plan(&truth, 4);
    one.odor_grid.x = GridAxis {
        from_m: 9.0,
        to_m: 9.0,
        step_m: 1.0,
    };
    let scan = synthetic_scan(&truth, &one).unwrap();
    let widths = FitOptions {
        free: vec![
            sim::FitParameter::SigmaP,
            sim::FitParameter::InitialWidth,
            sim::FitParameter::Particles,
        ],
        ..FitOptions::default()
    };
    let e = fit_plume(&scan, &widths).unwrap_err().to_string();
    assert!(
        e.contains("not identifiable") && e.contains("initial_width_m"),
        "{e}"
    );
    // A scan that misses the plume sees no spread.
    let mut aside = plan(&truth, 4);
    aside.odor_grid.y = GridAxis {
        from_m: 0.1,
        to_m: 0.6,
        step_m: 0.05,
    };
    let scan = synthetic_scan(&truth, &aside).unwrap();
    let e = fit_plume(&scan, &FitOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("not identifiable") && e.contains("near zero"),
        "{e}"
    );
}

#[test]
fn a_sweep_reads_its_plume_from_a_plume_file_beside_it() {
    let dir = tempfile::tempdir().unwrap();
    let plume = sim::PlumeConfig::Filament {
        rate_hz: 100.0,
        initial_width_m: 0.1,
        sigma_p_m_s: 0.13,
        gamma_m2_s: 4e-7,
        particles: 9e9,
        drift_per_m: 0.04,
    };
    let text = sim::plume_file_text("fitted", &plume, toml::Table::new());
    std::fs::create_dir(dir.path().join("fits")).unwrap();
    std::fs::write(dir.path().join("fits/PLUME.toml"), text).unwrap();
    let sweep = dir.path().join("sweep.toml");
    std::fs::write(
        &sweep,
        "name = \"s\"\nseed = 1\n[defaults]\nalgorithm = { kind = \"casting\", beta_deg = 10.0, d_lost_m = 0.5 }\n\
         plume = { from = \"fits/PLUME.toml\" }\n\
         [[configuration]]\nlabel = \"as-fitted\"\n\
         [[configuration]]\nlabel = \"more\"\nplume = { particles = 1e10 }\n",
    )
    .unwrap();
    let sweep = sim::Sweep::from_file(&sweep).unwrap();
    assert_eq!(sweep.configurations[0].plume, plume);
    let sim::PlumeConfig::Filament {
        particles,
        drift_per_m,
        ..
    } = sweep.configurations[1].plume
    else {
        unreachable!()
    };
    assert_eq!((particles, drift_per_m), (1e10, 0.04));
    // The run's configuration JSON holds the numbers; a 0 drift is left out.
    let json = serde_json::to_string(&sweep.configurations[0]).unwrap();
    assert!(
        json.contains("\"drift_per_m\":0.04") && !json.contains("PLUME"),
        "{json}"
    );
    assert!(!serde_json::to_string(&sim::PlumeConfig::default())
        .unwrap()
        .contains("drift"));

    // A file that is not a plume file is refused, naming it.
    std::fs::write(dir.path().join("fits/PLUME.toml"), "format = \"other\"\n").unwrap();
    let e = sim::Sweep::from_file(&dir.path().join("sweep.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("PLUME.toml") && e.contains("plumelab.plume/1"),
        "{e}"
    );
}

/// The plume's own drift moves the filaments, uniform wind or carried by a
/// gridded one, by its metres per metre downwind.
#[test]
fn the_plume_drifts_by_its_own_drift_in_either_wind() {
    let dir = tempfile::tempdir().unwrap();
    let nodes: Vec<[f64; 4]> = [0.0, 16.0]
        .iter()
        .flat_map(|&x| [0.0, 4.0].map(|y| [x, y, 1.0, 0.0]))
        .collect();
    std::fs::write(
        dir.path().join("flat.csv"),
        sim::WindGrid::csv_of("uniform", &nodes),
    )
    .unwrap();
    for field in ["", "wind = { field = { from = \"flat.csv\" } }"] {
        let mut config = config(&format!(
            "plume = {{ model = \"filament\", drift_per_m = 0.05 }}\n{field}"
        ));
        config.load_wind_file(dir.path()).unwrap();
        let profile = sim::plume_profile(&config, 2, 10.0, 60.0).unwrap();
        assert!(
            (profile.mean_offset_m - 0.5).abs() < 0.02,
            "{field}: {profile:?}"
        );
    }
}

/// A scan with wind at two heights: the wind grid and the fit's wind speed
/// are one layer's (the plume's height by default, or the one asked for),
/// never the two mixed, and the fit says which it took.
#[test]
fn the_wind_is_taken_at_one_height_of_a_scan_with_several() {
    let truth = config(PROBE);
    let mut plan = plan(&truth, 5);
    plan.wind_grid = Some(ScanGrid {
        x: GridAxis {
            from_m: 2.0,
            to_m: 14.0,
            step_m: 2.0,
        },
        y: GridAxis {
            from_m: 0.5,
            to_m: 3.5,
            step_m: 0.5,
        },
    });
    let mut scan = synthetic_scan(&truth, &plan).unwrap();
    // Higher up the air is half as fast again.
    let upper: Vec<datasets::ScanPoint> = scan
        .points_of(datasets::ScanQuantity::WindSpeed)
        .map(|p| datasets::ScanPoint {
            z_m: 0.5,
            value: 1.5 * p.value,
            ..p.clone()
        })
        .collect();
    scan.points.extend(upper);
    let speeds = |text: &str| -> Vec<f64> {
        text.lines()
            .filter(|l| !l.starts_with('#') && !l.starts_with('x'))
            .map(|l| l.split(',').nth(2).unwrap().parse().unwrap())
            .collect()
    };
    for (z, speed) in [(0.0, 1.0), (0.5, 1.5)] {
        let layer = sim::wind_grid_text(&scan, z, "wind").unwrap().unwrap();
        assert_eq!((layer.height_m, &layer.heights_m[..]), (z, &[0.0, 0.5][..]));
        let u = speeds(&layer.text);
        assert_eq!(u.len(), 7 * 7);
        assert!(u.iter().all(|u| (u - speed).abs() < 0.1), "{z}: {u:?}");
    }
    let fit = fit_plume(&scan, &FitOptions::default()).unwrap();
    assert!(
        (fit.wind_speed.value - 1.0).abs() < 0.01,
        "{:?}",
        fit.wind_speed
    );
    assert_eq!(fit.wind_height_m, Some(0.0));
    assert!(
        fit.warnings
            .iter()
            .any(|w| w.contains("heights 0, 0.5 m") && w.contains("layer at 0 m")),
        "{:?}",
        fit.warnings
    );
    let above = FitOptions {
        wind_height_m: Some(0.5),
        ..FitOptions::default()
    };
    let fit = fit_plume(&scan, &above).unwrap();
    assert!(
        (fit.wind_speed.value - 1.5).abs() < 0.015,
        "{:?}",
        fit.wind_speed
    );
}
