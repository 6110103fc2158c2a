//! Tunnel scan files: written and read back exactly, the traversing
//! system's logs and grids imported, and every refusal naming its line.

use std::collections::BTreeMap;
use std::path::Path;

use datasets::{
    Obstacle, ObstacleHeight, Scan, ScanError, ScanMetadata, ScanPoint, ScanQuantity, ScanSource,
};
use proptest::prelude::*;

fn origin() -> &'static Path {
    Path::new("scan.csv")
}

fn parse_err(text: &str) -> ScanError {
    Scan::parse(text, origin()).expect_err("refused")
}

/// The refusal of a plain grid at 5 cm named `g`.
fn grid_err(text: &str) -> ScanError {
    Scan::import_grid(text, Path::new("g"), ScanQuantity::Odor, 0.05, &[]).expect_err("refused")
}

const HEADER: &str = "x,y,z,quantity,value\n";

/// A 2 x 2 odor grid at z = 0.05 (lines 2-5 after the header on line 1).
const GRID: &str =
    "2,1.9,0.05,odor,310\n2,2.1,0.05,odor,330\n3,1.9,0.05,odor,305\n3,2.1,0.05,odor,320\n";

#[test]
fn a_file_reads_with_its_metadata() {
    let text = "# format: plumelab.scan/1\n# date: 2009-06-12\n# sensor: MiCS-5521\n# averaging_s: 20\n# samples_per_point: 200\n# source: 1, 2, 0.05\n# flow: 1.2 l/min\n# wind_speed_m_s: 1\n# arena: 16, 4\n# obstacles: [{\"shape\":\"cylinder\",\"x_m\":5,\"y_m\":2,\"radius_m\":0.3,\"height\":\"tall\"}]\n# settle_s: 2\n# operator: tl\n# Note: probe cleaned\n# Note: twice is a comment\n# a plain comment\n\nx,y,z,quantity,value,sd,n\n2,1.9,0.05,odor,310,12.5,200\n2,2.1,0.05,odor,330,,\n";
    let scan = Scan::parse(text, origin()).unwrap();
    let m = &scan.metadata;
    assert_eq!(m.date.as_deref(), Some("2009-06-12"));
    assert_eq!(m.sensor.as_deref(), Some("MiCS-5521"));
    assert_eq!(m.averaging_s, Some(20.0));
    assert_eq!(m.samples_per_point, Some(200));
    assert_eq!(
        m.source,
        Some(ScanSource {
            x_m: 1.0,
            y_m: 2.0,
            z_m: 0.05
        })
    );
    assert_eq!(m.flow.as_deref(), Some("1.2 l/min"));
    assert_eq!(m.wind_speed_m_s, Some(1.0));
    assert_eq!(m.arena, Some((16.0, 4.0)));
    assert_eq!(
        m.obstacles,
        [Obstacle::Cylinder {
            x_m: 5.0,
            y_m: 2.0,
            radius_m: 0.3,
            height: ObstacleHeight::Tall
        }]
    );
    // Only the documented keys are metadata: `operator` and `Note` are
    // comments (and `Note` twice is no repeat).
    assert_eq!(m.other.get("settle_s").map(String::as_str), Some("2"));
    assert_eq!(m.other.len(), 1);
    // Set by hand (`tunnel import --meta`), an undocumented key is refused.
    let e = ScanMetadata::default().set("operator", "tl").unwrap_err();
    assert!(
        e.contains("not a metadata key") && e.contains("settle_s"),
        "{e}"
    );
    assert_eq!(
        scan.points[0],
        ScanPoint {
            x_m: 2.0,
            y_m: 1.9,
            z_m: 0.05,
            quantity: ScanQuantity::Odor,
            value: 310.0,
            sd: Some(12.5),
            n: Some(200)
        }
    );
    assert_eq!((scan.points[1].sd, scan.points[1].n), (None, None));
    assert_eq!(Scan::parse(&scan.to_csv(), origin()).unwrap(), scan);
}

#[test]
fn a_non_number_is_refused_naming_its_line() {
    let err = parse_err(&format!(
        "{HEADER}2,1.9,0.05,odor,310\n2,2.1,0.05,odor,high\n"
    ));
    assert_eq!(err.line(), Some(3));
    assert_eq!(err.to_string(), "scan.csv:3: value 'high' is not a number");
    assert!(matches!(err, ScanError::NotANumber { ref column, .. } if column == "value"));
    let err = parse_err(&format!("{HEADER}2,NaN,0.05,odor,310\n"));
    assert!(
        matches!(err, ScanError::NotANumber { line: 2, ref column, .. } if column == "y"),
        "{err}"
    );
}

#[test]
fn a_point_outside_the_arena_is_refused_naming_its_line() {
    let err = parse_err(&format!(
        "# arena: 16, 4\n{HEADER}2,1.9,0.05,odor,310\n16.5,1.9,0.05,odor,300\n"
    ));
    assert_eq!(err.line(), Some(4), "{err}");
    assert!(matches!(err, ScanError::OutsideArena { .. }), "{err}");
    // Without an arena key, the lab's 18 m x 4 m floor; and under the ceiling.
    assert!(Scan::parse(&format!("{HEADER}16.5,1.9,0.05,odor,300\n"), origin()).is_ok());
    let err = parse_err(&format!("{HEADER}2,-0.1,0.05,odor,300\n"));
    assert!(
        matches!(err, ScanError::OutsideArena { line: 2, .. }),
        "{err}"
    );
    let err = parse_err(&format!("{HEADER}2,1,2.5,odor,300\n"));
    assert!(
        matches!(err, ScanError::OutsideArena { line: 2, .. }),
        "{err}"
    );
}

#[test]
fn a_duplicated_point_is_refused_naming_both_lines() {
    let err = parse_err(&format!("{HEADER}{GRID}3,1.9000000001,0.05,odor,300\n"));
    assert!(
        matches!(
            err,
            ScanError::Duplicate {
                line: 6,
                first_line: 4,
                ..
            }
        ),
        "{err}"
    );
    assert!(
        err.to_string().starts_with("scan.csv:6: odor at x = 3 m"),
        "{err}"
    );
    // The same place with another quantity is no duplicate.
    assert!(Scan::parse(
        &format!("{HEADER}2,1.9,0.05,odor,310\n2,1.9,0.05,wind_speed_m_s,1.02\n"),
        origin()
    )
    .is_ok());
}

#[test]
fn a_hole_in_a_grid_is_refused_naming_the_row() {
    // Lines 2-4: the point (3, 2.1) is missing from the row starting on line 4.
    let text = format!("{HEADER}2,1.9,0.05,odor,310\n2,2.1,0.05,odor,330\n3,1.9,0.05,odor,305\n");
    let err = parse_err(&text);
    assert!(
        matches!(err, ScanError::MissingPoint { line: 4, x_m, y_m, .. } if x_m == 3.0 && y_m == 2.1),
        "{err}"
    );
    // Inside an obstacle the probe could not go: no hole.
    let post = "# obstacles: [{\"shape\":\"cylinder\",\"x_m\":3,\"y_m\":2.1,\"radius_m\":0.05,\"height\":\"tall\"}]\n";
    assert!(Scan::parse(&format!("{post}{text}"), origin()).is_ok());
    // Each height is its own grid.
    let two = format!("{HEADER}{GRID}2,1.9,0.3,odor,305\n3,2.1,0.3,odor,305\n");
    assert!(matches!(
        parse_err(&two),
        ScanError::MissingPoint { line: 6, .. }
    ));
}

#[test]
fn malformed_lines_and_metadata_are_refused_naming_their_line() {
    let cases: [(&str, usize, &str); 8] = [
        ("x,y,quantity,value\n2,1,odor,3\n", 1, "the header is"),
        (
            "x,y,z,quantity,value\n2,1,0.05,smell,3\n",
            2,
            "no scan quantity",
        ),
        (
            "x,y,z,quantity,value\n2,1,0.05,odor\n",
            2,
            "4 fields, the header names 5",
        ),
        (
            "x,y,z,quantity,value,sd,n\n2,1,0.05,odor,3,-1,4\n",
            2,
            "sd -1 is negative",
        ),
        (
            "x,y,z,quantity,value,sd,n\n2,1,0.05,odor,3,1,0\n",
            2,
            "not a positive whole number",
        ),
        (
            "# arena: 16\nx,y,z,quantity,value\n2,1,0.05,odor,3\n",
            1,
            "is not length, width",
        ),
        (
            "# date: a\n# date: b\nx,y,z,quantity,value\n2,1,0.05,odor,3\n",
            2,
            "given again (first on line 1)",
        ),
        (
            "# format: plumelab.scan/9\nx,y,z,quantity,value\n2,1,0.05,odor,3\n",
            1,
            "not plumelab.scan/1",
        ),
    ];
    for (text, line, says) in cases {
        let err = parse_err(text);
        assert_eq!(err.line(), Some(line), "{text}: {err}");
        assert!(err.to_string().contains(says), "{text}: {err}");
    }
    assert!(matches!(
        parse_err("# only a comment\n"),
        ScanError::Empty { .. }
    ));
    assert!(matches!(parse_err(HEADER), ScanError::Empty { .. }));
}

#[test]
fn a_traversing_log_is_averaged_per_point() {
    let log = "# sensor: Extech 407119\n# arena: 16, 4\n2 1.8 0.1 1.0 1.1 0.9 1.0\n2\t2.0\t0.1\t1.2 1.2 1.2 1.2\n2.2,1.8,0.1,1,1,1,1\n2.2 2.0 0.1 0.5 1.5 1.0 1.0\n";
    let scan =
        Scan::import_log(log, Path::new("hotwire.log"), ScanQuantity::WindSpeed, &[]).unwrap();
    assert_eq!(scan.points.len(), 4);
    let p = &scan.points[0];
    assert!((p.value - 1.0).abs() < 1e-12 && p.n == Some(4));
    // sd of 1.0, 1.1, 0.9, 1.0 with n - 1: sqrt(0.02 / 3).
    assert!((p.sd.unwrap() - (0.02f64 / 3.0).sqrt()).abs() < 1e-12);
    assert_eq!(scan.points[1].sd, Some(0.0));
    assert_eq!(scan.metadata.samples_per_point, Some(4));
    assert_eq!(scan.metadata.sensor.as_deref(), Some("Extech 407119"));
    // A cut line when the count is known, a non-number sample, overrides.
    let meta = [("samples_per_point".to_string(), "4".to_string())];
    let cut = "2 1.8 0.1 1.0 1.1 0.9 1.0\n2 2.0 0.1 1.2 1.2\n";
    let err = Scan::import_log(
        cut,
        Path::new("hotwire.log"),
        ScanQuantity::WindSpeed,
        &meta,
    )
    .unwrap_err();
    assert_eq!(err.line(), Some(2), "{err}");
    assert!(
        err.to_string()
            .contains("2 samples, samples_per_point says 4"),
        "{err}"
    );
    let err = Scan::import_log(
        "2 1.8 0.1 1.0 x\n",
        Path::new("hotwire.log"),
        ScanQuantity::WindSpeed,
        &[],
    )
    .unwrap_err();
    assert_eq!(
        err.to_string(),
        "hotwire.log:1: sample 2 'x' is not a number"
    );
    let arena = [("arena".to_string(), "1.5, 4".to_string())];
    let err = Scan::import_log(
        "2 1.8 0.1 1.0\n",
        Path::new("hotwire.log"),
        ScanQuantity::WindSpeed,
        &arena,
    )
    .unwrap_err();
    assert!(
        matches!(err, ScanError::OutsideArena { line: 1, .. }),
        "{err}"
    );
}

#[test]
fn a_plain_grid_is_read_with_its_headers() {
    let grid = "# sensor: MiCS-5521\ny\\x, 2, 2.3, 2.6\n1.9, 300, 301, 302\n1.95, 310, 311, 312\n";
    let scan =
        Scan::import_grid(grid, Path::new("odor.txt"), ScanQuantity::Odor, 0.05, &[]).unwrap();
    assert_eq!(scan.points.len(), 6);
    assert_eq!(scan.layer(ScanQuantity::Odor, 0.05).len(), 6);
    let p = scan
        .points
        .iter()
        .find(|p| p.x_m == 2.3 && p.y_m == 1.95)
        .unwrap();
    assert_eq!((p.value, p.z_m), (311.0, 0.05));
    // Spaces between, an unmeasured cell, a non-number.
    let spaced = "label 2 2.3\n1.9 300 301\n";
    assert_eq!(
        Scan::import_grid(spaced, Path::new("g"), ScanQuantity::Odor, 0.05, &[])
            .unwrap()
            .points
            .len(),
        2
    );
    let err = grid_err("y\\x,2,2.3\n1.9,300,\n");
    assert!(
        matches!(err, ScanError::MissingPoint { line: 2, .. }),
        "{err}"
    );
    let err = grid_err("y\\x,2,2.3\n1.9,300,3o1\n");
    assert_eq!(
        err.to_string(),
        "g:2: value of column 3 '3o1' is not a number"
    );
    let err = grid_err("y\\x,2,2.3\n1.9,300\n");
    assert_eq!(err.line(), Some(2));
    let err = grid_err("y\\x,2,2\n1.9,300,301\n");
    assert!(
        matches!(
            err,
            ScanError::Duplicate {
                line: 2,
                first_line: 2,
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn a_scan_built_in_memory_is_checked_before_it_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.csv");
    let point = ScanPoint {
        x_m: 2.0,
        y_m: 1.0,
        z_m: 0.05,
        quantity: ScanQuantity::Odor,
        value: 3.0,
        sd: None,
        n: None,
    };
    let scan = Scan {
        metadata: ScanMetadata::default(),
        points: vec![point.clone(), point],
    };
    // Line 2 is the header (after the format line); the points follow.
    assert!(matches!(
        scan.write(&path),
        Err(ScanError::Duplicate {
            line: 4,
            first_line: 3,
            ..
        })
    ));
    assert!(!path.exists());
    let mut m = ScanMetadata::default();
    m.sensor = Some("two\nlines".into());
    let scan = Scan {
        metadata: m,
        points: vec![],
    };
    assert!(matches!(scan.write(&path), Err(ScanError::Metadata { .. })));
}

fn metadata() -> impl Strategy<Value = ScanMetadata> {
    let text = "[A-Za-z0-9][A-Za-z0-9 ./:_-]{0,20}[A-Za-z0-9]";
    let number = prop_oneof![Just(0.0), 1e-3f64..1e3];
    (
        (
            proptest::option::of(text),
            proptest::option::of(text),
            proptest::option::of(number.clone()),
            proptest::option::of(1u32..1000),
            proptest::option::of((0.0f64..2.0, 0.0f64..4.0, 0.0f64..0.5)),
        ),
        (
            proptest::option::of(text),
            proptest::option::of(number),
            proptest::bool::ANY,
            proptest::collection::btree_map(
                proptest::sample::select(datasets::FURTHER_METADATA_KEYS.to_vec())
                    .prop_map(String::from),
                text,
                0..3,
            ),
        ),
    )
        .prop_map(
            |((date, sensor, averaging, samples, source), (flow, wind, obstacle, other))| {
                ScanMetadata {
                    date,
                    sensor,
                    averaging_s: averaging.filter(|&v| v > 0.0),
                    samples_per_point: samples,
                    source: source.map(|(x_m, y_m, z_m)| ScanSource { x_m, y_m, z_m }),
                    flow,
                    wind_speed_m_s: wind,
                    arena: Some((16.0, 4.0)),
                    obstacles: if obstacle {
                        vec![Obstacle::Rectangle {
                            x_m: 9.0,
                            y_m: 2.0,
                            length_m: 0.5,
                            width_m: 1.0,
                            angle_deg: 30.0,
                            height: ObstacleHeight::Surface,
                        }]
                    } else {
                        vec![]
                    },
                    other: other.into_iter().collect::<BTreeMap<_, _>>(),
                }
            },
        )
}

/// A regular grid of `nx` x `ny` points per quantity and height, at
/// arbitrary (not round) coordinates, with arbitrary values.
fn scan() -> impl Strategy<Value = Scan> {
    (
        metadata(),
        0.0f64..8.0,
        0.0f64..2.0,
        1usize..5,
        1usize..5,
        proptest::collection::btree_set(0u8..3, 1..3),
        proptest::collection::btree_set(0u8..3, 1..3),
        proptest::bool::ANY,
        proptest::collection::vec((-1e4f64..1e4, 0.0f64..50.0, 1u32..500), 64),
    )
        .prop_map(
            |(metadata, x0, y0, nx, ny, heights, quantities, spread, values)| {
                let mut points = Vec::new();
                for q in &quantities {
                    for h in &heights {
                        for i in 0..nx {
                            for j in 0..ny {
                                let (value, sd, n) =
                                    values[(points.len() * 7 + i + j) % values.len()];
                                points.push(ScanPoint {
                                    x_m: x0 + 0.3 * i as f64 + 1e-9,
                                    y_m: y0 + 0.05 * j as f64,
                                    z_m: 0.05 + 0.1 * *h as f64,
                                    quantity: ScanQuantity::ALL[*q as usize],
                                    value,
                                    sd: spread.then_some(sd),
                                    n: (spread && j % 2 == 0).then_some(n),
                                });
                            }
                        }
                    }
                }
                Scan { metadata, points }
            },
        )
}

proptest! {
    #[test]
    fn a_scan_written_reads_back_exactly(scan in scan()) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("scan.csv");
        scan.write(&path).unwrap();
        let back = Scan::read(&path).unwrap();
        prop_assert_eq!(&back, &scan);
        prop_assert_eq!(back.to_csv(), scan.to_csv());
    }
}

#[test]
fn scans_are_stored_beside_the_runs_and_read_back_exactly() {
    use datasets::tables::{read_scans, write_scans, StoredScan};
    let grid = Scan::parse("# sensor: MiCS-5521\n# source: 1, 2, 0.05\nx,y,z,quantity,value,sd,n\n2,1.9,0.05,odor,310,3.5,200\n2,2.1,0.05,odor,330,,\n", origin()).unwrap();
    let wind = Scan::parse(
        &format!("# arena: 16, 4\n{HEADER}2,1.9,0.1,wind_speed_m_s,1.02\n"),
        origin(),
    )
    .unwrap();
    let stored = vec![
        StoredScan {
            scan_id: "odor-A".into(),
            configuration: "obstacle A".into(),
            scan: grid,
        },
        StoredScan {
            scan_id: "wind".into(),
            configuration: String::new(),
            scan: wind,
        },
    ];
    let dir = tempfile::tempdir().unwrap();
    let files = write_scans(dir.path(), &stored).unwrap();
    assert!(
        files
            .iter()
            .any(|f| f.ends_with("scan_points/configuration=obstacle%20A/part-0.parquet")),
        "{files:?}"
    );
    let mut back = read_scans(dir.path()).unwrap();
    back.sort_by(|a, b| a.scan_id.cmp(&b.scan_id));
    assert_eq!(back, stored);
    assert!(read_scans(&dir.path().join("none")).unwrap().is_empty());
}
