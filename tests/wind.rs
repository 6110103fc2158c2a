//! The wind-direction board end to end: `sim wind` records synthetic
//! boards, `calib wind fit` calibrates one, `eval` and `estimate` judge it
//! on held-out recordings, `export` writes the firmware files. The errors
//! are recomputed here from the written files, apart from `eval`.

use std::path::Path;

use serde_json::Value;

mod common;
use common::{fails, ok_json, s};

/// Wrapped difference in degrees.
fn wrapped(a: f64) -> f64 {
    (a + 180.0).rem_euclid(360.0) - 180.0
}

/// `angle_deg` of every sample of a recording CSV.
fn true_angles(path: &Path) -> Vec<f64> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('t'))
        .map(|l| l.rsplit(',').next().unwrap().parse().unwrap())
        .collect()
}

/// `calib wind estimate` of `recording` with `table` (in fixed point or
/// not): the estimated angles read back from its file, and the RMS of
/// their wrapped errors against `truth`.
fn estimated(
    table: &Path,
    recording: &Path,
    fixed_point: bool,
    out: &Path,
    truth: &[f64],
) -> (Vec<f64>, f64) {
    let mut args = vec![
        "calib",
        "wind",
        "estimate",
        "--calibration",
        s(table),
        "--recording",
        s(recording),
        "--out",
        s(out),
        "--json",
    ];
    if fixed_point {
        args.push("--fixed-point");
    }
    ok_json(&args);
    let text = std::fs::read_to_string(out).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,angle_deg,confidence"));
    let angles: Vec<f64> = lines
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    assert_eq!(angles.len(), truth.len());
    let rms = (angles
        .iter()
        .zip(truth)
        .map(|(a, t)| wrapped(a - t).powi(2))
        .sum::<f64>()
        / truth.len() as f64)
        .sqrt();
    (angles, rms)
}

/// `calib wind fit` of a recording `name` in `dir` holding `text`, which must
/// fail: its error text.
fn fit_fails_on(dir: &Path, name: &str, text: &str) -> String {
    let recording = dir.join(name);
    std::fs::write(&recording, text).unwrap();
    let table = dir.join("refused.toml");
    calib_wind_fails(&["fit", "--recording", s(&recording), "--out", s(&table)])
}

/// `plumelab calib wind ARGS` that must fail: its error text.
fn calib_wind_fails(args: &[&str]) -> String {
    fails(&[&["calib", "wind"][..], args].concat())
}

fn record(dir: &Path, name: &str, args: &[&str]) -> std::path::PathBuf {
    let out = dir.join(name);
    let mut all = vec!["sim", "wind", "--out", s(&out), "--json"];
    all.extend_from_slice(args);
    ok_json(&all);
    out
}

#[test]
fn a_synthetic_board_is_calibrated_and_judged_on_held_out_recordings() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for board in ["1", "2", "3"] {
        let cal = record(
            d,
            &format!("cal-{board}.csv"),
            &["--board", board, "--seed", "1"],
        );
        let held = record(
            d,
            &format!("held-{board}.csv"),
            &[
                "--board",
                board,
                "--seed",
                "2",
                "--turns",
                "3",
                "--start-angle-deg",
                "17",
            ],
        );
        let fixed = record(
            d,
            &format!("fixed-{board}.csv"),
            &[
                "--board",
                board,
                "--seed",
                "3",
                "--fixed-angles",
                "0,30,75,120,200,260,333",
            ],
        );
        let table = d.join(format!("wind-{board}.toml"));
        let plots = d.join(format!("plots-{board}"));
        let fit = ok_json(&[
            "calib",
            "wind",
            "fit",
            "--recording",
            s(&cal),
            "--out",
            s(&table),
            "--plot",
            s(&plots),
            "--json",
        ]);
        assert_eq!(fit["samples"], 6000, "{fit}");
        assert!(plots.join("wind-s3.png").is_file() && plots.join("wind-s6.svg").is_file());
        for recording in [&held, &fixed] {
            let eval = ok_json(&[
                "calib",
                "wind",
                "eval",
                "--calibration",
                s(&table),
                "--recording",
                s(recording),
                "--json",
            ]);
            // The thesis's good board: below 4 degrees, 95 % within 8.
            let se = eval["standard_error_deg"].as_f64().unwrap();
            assert!(se < 4.0, "board {board}: {eval}");
            assert!(
                eval["within_8_deg"].as_f64().unwrap() >= 0.95,
                "board {board}: {eval}"
            );
            // Fixed point within 0.7 degrees of floating point, but where the
            // cost has two near-equal minima (see the test below).
            assert!(
                eval["fixed_point_beyond_0_7_deg"].as_u64().unwrap() <= 1,
                "{eval}"
            );
            assert_eq!(eval["bias_deg"].as_array().unwrap().len(), 64);
            assert!(eval["estimates_per_second"]["fixed"].as_f64().unwrap() > 0.0);

            // The same errors, from the estimates file and the recording alone.
            let truth = true_angles(recording);
            for fixed_point in [false, true] {
                let out = d.join("angles.csv");
                let (_, rms) = estimated(&table, recording, fixed_point, &out, &truth);
                let key = if fixed_point {
                    "fixed_point_standard_error_deg"
                } else {
                    "standard_error_deg"
                };
                // The file holds angles to 1e-4 degrees.
                assert!(
                    (rms - eval[key].as_f64().unwrap()).abs() < 1e-3,
                    "{key}: {rms} vs {eval}"
                );
            }
        }
    }
}

#[test]
fn recordings_are_reproducible_and_firmware_files_are_written() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let a = record(d, "a.csv", &["--board", "4", "--seed", "9", "--turns", "4"]);
    let b = record(d, "b.csv", &["--board", "4", "--seed", "9", "--turns", "4"]);
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    let c = record(
        d,
        "c.csv",
        &["--board", "4", "--seed", "10", "--turns", "4"],
    );
    assert_ne!(std::fs::read(&a).unwrap(), std::fs::read(&c).unwrap());

    let table = d.join("wind.toml");
    ok_json(&[
        "calib",
        "wind",
        "fit",
        "--recording",
        s(&a),
        "--out",
        s(&table),
        "--json",
    ]);
    let fw = d.join("fw");
    let export: Value = ok_json(&[
        "calib",
        "wind",
        "export",
        "--calibration",
        s(&table),
        "--out",
        s(&fw),
        "--json",
    ]);
    assert_eq!(export["binary_bytes"], 3088);
    let bin = std::fs::read(fw.join("wind_table.bin")).unwrap();
    assert_eq!(&bin[..4], b"PWND");
    let back = calib::wind::from_binary(&bin).unwrap();
    let table = calib::wind::WindTable::read(&table).unwrap();
    assert_eq!(back, calib::wind::FixedTable::from_table(&table));
    let header = std::fs::read_to_string(fw.join("wind_table.h")).unwrap();
    assert!(header.contains("plumelab_wind_sigma_q28"), "{header}");
}

#[test]
fn bad_recordings_are_refused_naming_file_and_reason() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let short = record(d, "short.csv", &["--turns", "2"]);
    let err = fails(&[
        "calib",
        "wind",
        "fit",
        "--recording",
        s(&short),
        "--out",
        s(&d.join("w.toml")),
    ]);
    assert!(
        err.contains("short.csv") && err.contains("2.00 full turns"),
        "{err}"
    );

    let err = fit_fails_on(
        d,
        "bad.csv",
        "t,s1,s2,s3,s4,s5,s6\n0,1,2,3,4,5,6\n0.1,1,2,-3,4,5,6\n",
    );
    assert!(
        err.contains("bad.csv:3") && err.contains("s3 is -3"),
        "{err}"
    );

    let no_angles = d.join("no-angles.csv");
    std::fs::write(&no_angles, "t,s1,s2,s3,s4,s5,s6\n0,1,2,3,4,5,6\n").unwrap();
    let err = fails(&[
        "calib",
        "wind",
        "fit",
        "--recording",
        s(&no_angles),
        "--out",
        s(&d.join("w.toml")),
    ]);
    assert!(err.contains("--turn-rate-deg-s"), "{err}");

    let err = fails(&[
        "calib",
        "wind",
        "eval",
        "--calibration",
        s(&d.join("missing.toml")),
        "--recording",
        s(&short),
    ]);
    assert!(err.contains("missing.toml"), "{err}");
}

/// Fixed point agrees with floating point within 0.7 degrees in all but a
/// few estimates in ten thousand (where the cost has two nearly equal
/// minima and the arithmetics' last digits chose differently), and is as
/// accurate.
#[test]
fn fixed_point_agrees_with_floating_point_on_many_boards() {
    use calib::wind::*;
    use synth::{record_wind_board, BoardDesign, BoardMotion, WindBoardPlan, BOARD_COMMENT};
    let dir = tempfile::tempdir().unwrap();
    let to_recording = |samples: &[BoardSample], name: &str| {
        let path = dir.path().join(name);
        write_wind_board_recording(&path, BOARD_COMMENT, EstimatorOptions::default(), samples)
            .unwrap();
        WindBoardRecording::read(&path).unwrap()
    };
    let (mut estimates, mut beyond) = (0usize, 0usize);
    for board in 1..=12u64 {
        let cal = to_recording(
            &record_wind_board(&WindBoardPlan::turning(board, 1, 10.0)).unwrap(),
            "cal.csv",
        );
        let table = fit_wind_table(&cal, AngleSource::Recorded).unwrap();
        let held = to_recording(
            &record_wind_board(&WindBoardPlan {
                board,
                seed: 2,
                sample_rate_hz: 10.0,
                motion: BoardMotion::Fixed {
                    angles_deg: (0..36).map(|i| i as f64 * 10.0 + 3.0).collect(),
                    seconds_each: 10.0,
                },
                start_angle_deg: 0.0,
                design: BoardDesign::SECOND_BOARD,
            })
            .unwrap(),
            "held.csv",
        );
        let truth = held.angle_deg.clone().unwrap();
        let float = estimate_recording(&table, &held, Arithmetic::Float).unwrap();
        let fixed = estimate_recording(&table, &held, Arithmetic::Fixed).unwrap();
        let rms = |e: &[EstimatedSample]| {
            (e.iter()
                .zip(&truth)
                .map(|(e, t)| wrap_deg(e.angle_deg - t).powi(2))
                .sum::<f64>()
                / truth.len() as f64)
                .sqrt()
        };
        let (float_se, fixed_se) = (rms(&float), rms(&fixed));
        assert!(
            (float_se - fixed_se).abs() < 0.05,
            "board {board}: {float_se} vs {fixed_se}"
        );
        estimates += float.len();
        beyond += float
            .iter()
            .zip(&fixed)
            .filter(|(a, b)| wrap_deg(a.angle_deg - b.angle_deg).abs() > 0.7)
            .count();
    }
    eprintln!("{beyond} of {estimates} estimates differ by more than 0.7 degrees");
    assert!(
        beyond * 1000 < estimates,
        "{beyond} of {estimates} beyond 0.7 degrees"
    );
}

/// The thesis's first board (2.1.4.2: 4 thermistors around a star, the
/// estimator at 10 degrees without the prior term), recorded, fitted,
/// judged and exported through the binary. The 10-degree lattice rounds
/// each estimate by up to 5 degrees: for true angles spread evenly over
/// the lattice that adds an independent error uniform on +-5 degrees,
/// variance 10^2 / 12, to the estimator's own (measured with the same
/// table searched at 0.7 degrees).
#[test]
fn the_first_four_sensor_board_is_calibrated_at_its_ten_degree_resolution() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let first = ["--first-board", "--board", "7"];
    let cal = record(d, "cal.csv", &[&first[..], &["--seed", "1"]].concat());
    let held = record(
        d,
        "held.csv",
        &[
            &first[..],
            &["--seed", "2", "--turns", "3", "--start-angle-deg", "17"],
        ]
        .concat(),
    );
    let text = std::fs::read_to_string(&held).unwrap();
    assert!(
        text.contains("\nt,s1,s2,s3,s4,angle_deg\n"),
        "{}",
        &text[..200]
    );
    let table = d.join("first.toml");
    let fit = ok_json(&[
        "calib",
        "wind",
        "fit",
        "--recording",
        s(&cal),
        "--out",
        s(&table),
        "--json",
    ]);
    assert_eq!(fit["sensors"], 4, "{fit}");
    assert_eq!(fit["estimator"]["resolution_deg"], 10.0, "{fit}");
    assert_eq!(fit["estimator"]["prior"], false, "{fit}");
    let eval = |table: &Path| {
        ok_json(&[
            "calib",
            "wind",
            "eval",
            "--calibration",
            s(table),
            "--recording",
            s(&held),
            "--json",
        ])
    };
    let coarse = eval(&table);
    assert_eq!(coarse["sensors"], 4, "{coarse}");
    // The same table searched finely: the estimator's own error.
    let fine_table = d.join("fine.toml");
    let toml = std::fs::read_to_string(&table).unwrap();
    assert!(toml.contains("resolution_deg = 10.0"), "{toml}");
    std::fs::write(
        &fine_table,
        toml.replace("resolution_deg = 10.0", "resolution_deg = 0.7"),
    )
    .unwrap();
    let fine = eval(&fine_table);
    let (se, se_fine) = (
        coarse["standard_error_deg"].as_f64().unwrap(),
        fine["standard_error_deg"].as_f64().unwrap(),
    );
    let expected = (se_fine.powi(2) + 100.0 / 12.0).sqrt();
    eprintln!("first board: {se} deg at 10 degrees, {se_fine} at 0.7, expected {expected}");
    assert!(
        se <= 1.1 * expected && se >= 0.8 * expected,
        "{se} vs {expected}"
    );
    // The thesis: about +-10 degrees.
    assert!(se < 10.0 && se_fine < 10.0, "{coarse}");

    // Every estimate lies on the 10-degree lattice (the fixed point's to
    // its binary angle, 0.0055 degrees), and the file gives eval's error.
    let truth = true_angles(&held);
    for fixed_point in [false, true] {
        let out = d.join("angles.csv");
        let (angles, rms) = estimated(&table, &held, fixed_point, &out, &truth);
        for a in &angles {
            let off = (a / 10.0 - (a / 10.0).round()).abs() * 10.0;
            assert!(off < 0.006, "{a} is not on the 10-degree lattice");
        }
        let key = if fixed_point {
            "fixed_point_standard_error_deg"
        } else {
            "standard_error_deg"
        };
        assert!(
            (rms - coarse[key].as_f64().unwrap()).abs() < 1e-3,
            "{key}: {rms}"
        );
    }

    // The firmware files say the board's sensors and search.
    let fw = d.join("fw");
    let export = ok_json(&[
        "calib",
        "wind",
        "export",
        "--calibration",
        s(&table),
        "--out",
        s(&fw),
        "--json",
    ]);
    assert_eq!(export["binary_bytes"], 12 + 2 * 4 * 64 * 4 + 4);
    let bin = std::fs::read(fw.join("wind_table.bin")).unwrap();
    assert_eq!(u16::from_le_bytes([bin[8], bin[9]]), 4);
    assert_eq!(u16::from_le_bytes([bin[10], bin[11]]), 0x8000 | 36);
    let back = calib::wind::from_binary(&bin).unwrap();
    assert_eq!(
        back,
        calib::wind::FixedTable::from_table(&calib::wind::WindTable::read(&table).unwrap())
    );
    let header = std::fs::read_to_string(fw.join("wind_table.h")).unwrap();
    assert!(header.contains("#define PLUMELAB_WIND_SENSORS 4\n#define PLUMELAB_WIND_SEARCH_UNITS 36\n#define PLUMELAB_WIND_PRIOR 0\n"), "{header}");

    // Another board's recording is refused, naming it.
    let six = record(d, "six.csv", &["--turns", "1"]);
    let err = calib_wind_fails(&["eval", "--calibration", s(&table), "--recording", s(&six)]);
    assert!(
        err.contains("six.csv") && err.contains("6 sensors, the table's board 4"),
        "{err}"
    );
    // A row with another count than its header, named with file and line.
    let err = fit_fails_on(
        d,
        "short.csv",
        "# board: resolution_deg=10 prior=off\nt,s1,s2,s3,s4\n0,1,2,3,4\n0.1,1,2,3\n",
    );
    assert!(
        err.contains("short.csv:4") && err.contains("4 fields, the header has 5"),
        "{err}"
    );
}
