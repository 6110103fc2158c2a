//! `plumelab tunnel import` and `tunnel map` end to end: a hot-wire log
//! and an odor grid of a known plume (a closed form: Gaussian sections
//! drifting 5 cm/m) imported, merged into one scan, mapped, the figures
//! checked against the closed form, and the page opened in headless
//! Chromium; refusals name their line.

use std::fmt::Write as _;
use std::path::Path;

use datasets::Scan;

mod common;
use common::chromium::renders_cleanly;
use common::{fails, ok_json, s};

/// The known wind: 1 m/s, 0.1 m/s faster towards the far wall.
fn speed(_x: f64, y: f64) -> f64 {
    0.95 + 0.1 * y / 4.0
}

/// The known plume's mean reading: a Gaussian section of sd 6 cm + 0.4 cm
/// per metre, its centre drifting 5 cm/m from the source at (1, 2).
fn odor(x: f64, y: f64) -> f64 {
    let sd = 0.06 + 0.004 * (x - 1.0);
    let centre = 2.0 + 0.05 * (x - 1.0);
    200.0 + 300.0 * (-(y - centre).powi(2) / (2.0 * sd * sd)).exp()
}

/// A traversing-system log: 25 readings a point on a 40 cm grid, spread
/// about the known speed by a fixed pattern of mean zero.
fn hot_wire_log() -> String {
    let mut log = String::from("# sensor: Extech 407119 hot-wire\n# averaging_s: 5\n");
    for i in 0..26 {
        for j in 0..10 {
            let (x, y) = (2.0 + 0.4 * i as f64, 0.2 + 0.4 * j as f64);
            let _ = write!(log, "{x} {y} 0.1");
            for k in 0..25 {
                let _ = write!(log, " {}", speed(x, y) + 0.01 * (k as f64 - 12.0) / 12.0);
            }
            log.push('\n');
        }
    }
    log
}

/// A plain grid of the odor, 30 cm downwind by 5 cm across, 2 m to 13 m.
fn odor_grid() -> String {
    let xs: Vec<f64> = (0..=36).map(|i| 2.0 + 0.3 * i as f64).collect();
    let mut grid = String::from("# sensor: MiCS-5521\n# source: 1, 2, 0.05\ny\\x");
    for x in &xs {
        let _ = write!(grid, ",{x}");
    }
    grid.push('\n');
    for j in 0..=60 {
        let y = 0.5 + 0.05 * j as f64;
        let _ = write!(grid, "{y}");
        for &x in &xs {
            let _ = write!(grid, ",{}", odor(x, y));
        }
        grid.push('\n');
    }
    grid
}

#[test]
fn scans_are_imported_mapped_and_their_page_renders() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("hotwire.log"), hot_wire_log()).unwrap();
    std::fs::write(d.join("odor.txt"), odor_grid()).unwrap();
    let wind = ok_json(&[
        "tunnel",
        "import",
        "--log",
        s(&d.join("hotwire.log")),
        "--quantity",
        "wind_speed_m_s",
        "--meta",
        "arena=16,4",
        "--out",
        s(&d.join("wind.csv")),
        "--json",
    ]);
    assert_eq!(wind["points"], 260, "{wind}");
    // The second height off the centimetre (34.5 cm): names with a dot.
    for z in ["0.05", "0.345"] {
        ok_json(&[
            "tunnel",
            "import",
            "--grid",
            s(&d.join("odor.txt")),
            "--quantity",
            "odor",
            "--z",
            z,
            "--meta",
            "arena=16,4",
            "--out",
            s(&d.join(format!("odor-{z}.csv"))),
            "--json",
        ]);
    }
    // One scan of both quantities and both odor heights.
    let mut scan = Scan::read(&d.join("odor-0.05.csv")).unwrap();
    for other in ["odor-0.345.csv", "wind.csv"] {
        scan.points
            .extend(Scan::read(&d.join(other)).unwrap().points);
    }
    let wind_scan = Scan::read(&d.join("wind.csv")).unwrap();
    assert_eq!(wind_scan.metadata.samples_per_point, Some(25));
    scan.metadata.samples_per_point = None;
    scan.write(&d.join("tunnel.csv")).unwrap();

    let out = d.join("map");
    let report = ok_json(&[
        "tunnel",
        "map",
        "--scan",
        s(&d.join("tunnel.csv")),
        "--out",
        s(&out),
        "--json",
    ]);
    // The wind: the points' mean, sd and range as the closed form gives them.
    let h = &report["homogeneity"][0];
    let speeds: Vec<f64> = (0..26)
        .flat_map(|_| (0..10).map(|j| speed(0.0, 0.2 + 0.4 * j as f64)))
        .collect();
    let mean = speeds.iter().sum::<f64>() / speeds.len() as f64;
    assert!((h["mean_m_s"].as_f64().unwrap() - mean).abs() < 1e-9, "{h}");
    assert!(
        (h["range_m_s"].as_f64().unwrap() - 0.1 * 3.6 / 4.0).abs() < 1e-9,
        "{h}"
    );
    // The plume, at both heights: the drift and each row's width.
    assert_eq!(report["plume"].as_array().unwrap().len(), 2);
    for p in report["plume"].as_array().unwrap() {
        let line = &p["centre_line"];
        assert!(
            (line["slope"].as_f64().unwrap() - 0.05).abs() < 1e-6,
            "{line}"
        );
        assert!(
            (line["at_reference"].as_f64().unwrap() - 2.0).abs() < 1e-5,
            "{line}"
        );
        for section in p["sections"].as_array().unwrap() {
            let x = section["x_m"].as_f64().unwrap();
            let width = section["fit"]["spread_m"].as_f64().unwrap();
            assert!(
                (width - 4.0 * (0.06 + 0.004 * (x - 1.0))).abs() < 1e-6,
                "{section}"
            );
        }
    }
    for file in [
        "wind_speed_m_s-z10cm",
        "odor-z5cm",
        "odor-z34.5cm",
        "plume-centre-z5cm",
        "plume-spread-z34.5cm",
    ] {
        let png = std::fs::read(out.join(format!("{file}.png"))).unwrap();
        assert!(png.starts_with(b"\x89PNG"), "{file}");
        assert!(std::fs::read_to_string(out.join(format!("{file}.svg")))
            .unwrap()
            .starts_with("<svg"));
    }
    let data = std::fs::read_to_string(out.join("odor-z5cm.csv")).unwrap();
    assert_eq!(data.lines().count(), 1 + 37 * 61);
    let data = std::fs::read_to_string(out.join("odor-z34.5cm.csv")).unwrap();
    assert_eq!(data.lines().count(), 1 + 37 * 61);
    let page = out.join("index.html");
    let dom = renders_cleanly(&page, 7);
    assert!(
        dom.contains("sideways drift [cm/m]") && dom.contains("5.00 ± 0.00"),
        "drift on the page"
    );
    assert!(dom.contains("Wind homogeneity"));

    // Stored beside a campaign's runs; the same name again is refused
    // unless --replace, which replaces it.
    let export = d.join("export");
    let tunnel_csv = d.join("tunnel.csv");
    let store = |configuration: &str, extra: &[&str]| {
        let mut args = vec![
            "tunnel",
            "store",
            "--scan",
            s(&tunnel_csv),
            "--export",
            s(&export),
            "--configuration",
            configuration,
            "--json",
        ];
        args.extend_from_slice(extra);
        args.into_iter().map(String::from).collect::<Vec<_>>()
    };
    fn run(args: &[String]) -> Vec<&str> {
        args.iter().map(String::as_str).collect()
    }
    let stored = ok_json(&run(&store("A", &[])));
    assert_eq!(stored["scans_stored"], 1, "{stored}");
    let e = fails(&run(&store("B", &[])));
    assert!(
        e.contains("'tunnel' is stored already") && e.contains("--replace"),
        "{e}"
    );
    let stored = ok_json(&run(&store("B", &["--replace"])));
    assert_eq!(
        (&stored["scans_stored"], &stored["replaced"]),
        (&serde_json::json!(1), &serde_json::json!(true)),
        "{stored}"
    );
    // A store that fails (a partition name too long for the file system)
    // loses none of the scans stored before.
    let long = "c".repeat(300);
    fails(&run(&store(&long, &["--id", "other"])));
    let back = datasets::tables::read_scans(&export).unwrap();
    assert_eq!(back.len(), 1);
    assert_eq!(
        (back[0].scan_id.as_str(), back[0].configuration.as_str()),
        ("tunnel", "B")
    );
    assert_eq!(back[0].scan, Scan::read(&d.join("tunnel.csv")).unwrap());
}

#[test]
fn refusals_name_the_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let log = d.join("cut.log");
    std::fs::write(&log, "2 1 0.1 1.0 1.1\n2 1.2 0.1 1.0 l.1\n").unwrap();
    let err = fails(&[
        "tunnel",
        "import",
        "--log",
        s(&log),
        "--quantity",
        "wind_speed_m_s",
        "--out",
        s(&d.join("w.csv")),
    ]);
    assert!(
        err.contains("cut.log:2: sample 2 'l.1' is not a number"),
        "{err}"
    );
    assert!(!d.join("w.csv").exists());
    let holed = d.join("holed.csv");
    std::fs::write(
        &holed,
        "x,y,z,quantity,value\n2,1,0.1,odor,300\n2,1.2,0.1,odor,300\n3,1,0.1,odor,300\n",
    )
    .unwrap();
    let err = fails(&[
        "tunnel",
        "map",
        "--scan",
        s(&holed),
        "--out",
        s(&d.join("map")),
    ]);
    assert!(
        err.contains("holed.csv:4: the odor grid at z = 0.1 m has no point at x = 3 m, y = 1.2 m"),
        "{err}"
    );
    let err = fails(&[
        "tunnel",
        "import",
        "--grid",
        s(&holed),
        "--quantity",
        "odor",
        "--out",
        s(&d.join("g.csv")),
    ]);
    assert!(err.contains("--z"), "{err}");
    let quantity = fails(&[
        "tunnel",
        "import",
        "--log",
        s(&log),
        "--quantity",
        "smell",
        "--out",
        s(&d.join("w.csv")),
    ]);
    assert!(quantity.contains("no scan quantity"), "{quantity}");
    assert!(
        Path::new(&d.join("map")).read_dir().is_err(),
        "nothing written for a refused scan"
    );
}
