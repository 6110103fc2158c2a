//! `plumelab sim scan`, `tunnel fit` and `tunnel compare` end to end: a
//! synthetic scan of a plume drifting 5 cm/m, the fit finding the drift,
//! a sweep running in the fitted plume (its run files recording the
//! numbers), and the fitted tunnel compared with the scan.

mod common;

use common::{fails, ok_json, s, sweep_runs};

const TUNNEL: &str = r#"
name = "scanned"
seed = 1
runs_per_configuration = 1
[[configuration]]
label = "drifting"
algorithm = { kind = "casting", beta_deg = 10.0, d_lost_m = 0.5 }
plume = { model = "filament", drift_per_m = 0.05, sigma_p_m_s = 0.12 }
odor_sensor = { rise_t90_s = 0.1, recovery_t90_s = 0.1 }
"#;

const FITTED: &str = r#"
name = "fitted"
seed = 1
runs_per_configuration = 1
[[configuration]]
label = "fitted"
algorithm = { kind = "casting", beta_deg = 10.0, d_lost_m = 0.5 }
plume = { from = "fit/PLUME.toml" }
odor_sensor = { rise_t90_s = 0.1, recovery_t90_s = 0.1 }
"#;

#[test]
fn a_scanned_drift_is_fitted_and_the_sweep_runs_in_the_fitted_plume() {
    let dir = tempfile::tempdir().unwrap();
    let tunnel = dir.path().join("tunnel.toml");
    std::fs::write(&tunnel, TUNNEL).unwrap();
    let scan = dir.path().join("scan.csv");
    let scanned = ok_json(&[
        "--json",
        "sim",
        "scan",
        "--config",
        s(&tunnel),
        "--out",
        s(&scan),
        "--grid",
        "3:15:1.5,1.3:3.5:0.05",
        "--wind-grid",
        "2:14:2,0.5:3.5:0.5",
        "--seed",
        "7",
    ]);
    assert_eq!(scanned["odor_points"], 9 * 45);
    assert_eq!(scanned["wind_points"], 7 * 7);

    std::fs::create_dir(dir.path().join("fit")).unwrap();
    let plume = dir.path().join("fit/PLUME.toml");
    let fit = ok_json(&[
        "--json",
        "tunnel",
        "fit",
        "--scan",
        s(&scan),
        "--out",
        s(&plume),
    ]);
    let parameter = |name: &str| {
        let p = fit["parameters"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["name"] == name)
            .unwrap();
        (p["value"].as_f64().unwrap(), p["sd"].as_f64())
    };
    for (name, known) in [("drift_per_m", 0.05), ("sigma_p_m_s", 0.12)] {
        let (value, sd) = parameter(name);
        let sd = sd.expect("fitted");
        assert!(
            (value - known).abs() < 2.0 * sd,
            "{name}: {value} +- {sd}, known {known}"
        );
    }
    assert!(
        (fit["wind_speed"]["value"].as_f64().unwrap() - 1.0).abs() < 0.01,
        "{fit}"
    );
    for file in [
        "PLUME.toml",
        "PLUME.residuals.csv",
        "PLUME.residual-map.png",
        "PLUME.residual-map.svg",
        "PLUME.residual-map.csv",
        "PLUME.wind.csv",
    ] {
        assert!(dir.path().join("fit").join(file).is_file(), "{file}");
    }
    let residuals = std::fs::read_to_string(dir.path().join("fit/PLUME.residuals.csv")).unwrap();
    assert_eq!(residuals.lines().count(), 1 + 9 * 45);

    // The sweep reads the plume file relative to itself; its run records numbers.
    let fitted = dir.path().join("fitted.toml");
    std::fs::write(&fitted, FITTED).unwrap();
    let runs = dir.path().join("runs");
    ok_json(&[
        "--json",
        "sim",
        "runs",
        "--config",
        s(&fitted),
        "--out",
        s(&runs),
    ]);
    let run = &sweep_runs(&runs, "fitted")[0];
    let (_, configuration) = run.metadata.notes.split_once("configuration: ").unwrap();
    let notes: serde_json::Value = serde_json::from_str(configuration).unwrap();
    let drift = notes["plume"]["drift_per_m"].as_f64().unwrap();
    assert!(
        (drift - parameter("drift_per_m").0).abs() < 1e-12,
        "{notes}"
    );
    assert!(!run.metadata.notes.contains("PLUME.toml"));

    let compare = dir.path().join("compare");
    let compared = ok_json(&[
        "--json",
        "tunnel",
        "compare",
        "--scan",
        s(&scan),
        "--config",
        s(&fitted),
        "--at",
        "2,11",
        "--averaging-s",
        "10",
        "--out",
        s(&compare),
    ]);
    assert_eq!(compared["sections"].as_array().unwrap().len(), 2);
    for f in [
        "compare-2m.svg",
        "compare-2m.png",
        "compare-11m.png",
        "compare.csv",
    ] {
        assert!(compare.join(f).is_file(), "{f}");
    }
}

/// `sim scan` of [`TUNNEL`] (written into `dir`) over `grid`, odor only,
/// `averaging_s` a point: the tunnel file and the scan file.
fn odor_scan(
    dir: &std::path::Path,
    grid: &str,
    averaging_s: &str,
) -> (std::path::PathBuf, std::path::PathBuf) {
    let tunnel = dir.join("tunnel.toml");
    std::fs::write(&tunnel, TUNNEL).unwrap();
    let scan = dir.join("scan.csv");
    ok_json(&[
        "--json",
        "sim",
        "scan",
        "--config",
        s(&tunnel),
        "--out",
        s(&scan),
        "--grid",
        grid,
        "--no-wind",
        "--averaging-s",
        averaging_s,
    ]);
    (tunnel, scan)
}

#[test]
fn a_parameter_the_scan_cannot_tell_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let (_, scan) = odor_scan(dir.path(), "4:13:3,1.5:3.4:0.1", "5");
    let out = dir.path().join("PLUME.toml");
    let e = fails(&[
        "tunnel",
        "fit",
        "--scan",
        s(&scan),
        "--out",
        s(&out),
        "--free",
        "sigma_p_m_s,gamma_m2_s,particles",
    ]);
    assert!(
        e.contains("gamma_m2_s: not identifiable") && e.contains("sigma_p_m_s"),
        "{e}"
    );
    assert!(!out.exists());
}

/// The rehearsal's world reads a plume file relative to the experiment file.
#[test]
fn a_rehearsal_reads_its_plume_from_a_plume_file_beside_it() {
    let dir = tempfile::tempdir().unwrap();
    let plume = sim::PlumeConfig::Filament {
        rate_hz: 100.0,
        initial_width_m: 0.1,
        sigma_p_m_s: 0.11,
        gamma_m2_s: 4e-7,
        particles: 9e9,
        drift_per_m: 0.03,
    };
    std::fs::write(
        dir.path().join("PLUME.toml"),
        sim::plume_file_text("fitted", &plume, toml::Table::new()),
    )
    .unwrap();
    let example = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("experiment/EXPERIMENT.example.toml"),
    )
    .unwrap();
    let text = example.replace(
        "plume = { model = \"straight\", width_m = 0.35 }",
        "plume = { from = \"PLUME.toml\" }",
    );
    assert_ne!(text, example);
    let path = dir.path().join("EXPERIMENT.toml");
    let config = experiment::ExperimentConfig::parse(&text, &path).unwrap();
    assert_eq!(config.simulate.unwrap().world.plume, plume);
    let missing = text.replace("PLUME.toml", "NONE.toml");
    let e = experiment::ExperimentConfig::parse(&missing, &path)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("simulate.world.plume") && e.contains("NONE.toml"),
        "{e}"
    );
}

/// `tunnel compare` on a scan with unevenly spaced points across the wind
/// and odor at two heights: it asks for the height, then compares every
/// point of the chosen layer's section (none dropped, no rms from nothing).
#[test]
fn compare_takes_uneven_spacing_and_asks_for_the_height() {
    let dir = tempfile::tempdir().unwrap();
    let (tunnel, grid) = odor_scan(dir.path(), "3:6:3,1.5:2.5:0.1", "2");
    let mut scan = datasets::Scan::read(&grid).unwrap();
    let kept = [1.5, 1.6, 1.8, 2.1, 2.5];
    scan.points
        .retain(|p| kept.iter().any(|y| (p.y_m - y).abs() < 1e-6));
    let upper: Vec<_> = scan
        .points
        .iter()
        .map(|p| datasets::ScanPoint {
            z_m: 0.3,
            ..p.clone()
        })
        .collect();
    scan.points.extend(upper);
    let path = dir.path().join("uneven.csv");
    scan.write(&path).unwrap();
    let compare = dir.path().join("compare");
    let args = |extra: &[&'static str]| {
        let mut a = vec![
            "--json",
            "tunnel",
            "compare",
            "--scan",
            s(&path),
            "--config",
            s(&tunnel),
            "--at",
            "2",
            "--averaging-s",
            "2",
            "--out",
            s(&compare),
        ];
        a.extend_from_slice(extra);
        a.into_iter().map(String::from).collect::<Vec<_>>()
    };
    fn strs(a: &[String]) -> Vec<&str> {
        a.iter().map(String::as_str).collect()
    }
    let e = fails(&strs(&args(&[])));
    assert!(
        e.contains("several heights (0, 0.3 m)") && e.contains("--height"),
        "{e}"
    );
    let compared = ok_json(&strs(&args(&["--height", "0"])));
    assert_eq!(compared["height_m"], 0.0);
    let section = &compared["sections"][0];
    assert!(section[2].as_f64().unwrap() > 0.0, "{compared}");
    let csv = std::fs::read_to_string(compare.join("compare.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), kept.len(), "{csv}");
    assert!(!csv.contains("NaN"), "{csv}");
    let ys: Vec<f64> = rows
        .iter()
        .map(|r| r.split(',').nth(2).unwrap().parse().unwrap())
        .collect();
    assert_eq!(ys, kept);
}
