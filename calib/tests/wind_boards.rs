//! Boards of any allowed sensor count (3..=8) and estimator options: their
//! recordings, tables and firmware files read back what was written, and
//! rows of another count than their header are refused at their line.

use std::path::Path;

use calib::wind::*;
use proptest::prelude::*;

fn options() -> impl Strategy<Value = EstimatorOptions> {
    (MIN_RESOLUTION_DEG..=MAX_RESOLUTION_DEG, any::<bool>()).prop_map(|(resolution_deg, prior)| {
        EstimatorOptions {
            resolution_deg,
            prior,
        }
    })
}

fn table(sensors: usize) -> impl Strategy<Value = WindTable> {
    let row = move || proptest::collection::vec(1e-6..0.999f64, sensors);
    (
        proptest::collection::vec(row(), TABLE_ANGLES),
        proptest::collection::vec(row(), TABLE_ANGLES),
        options(),
        0usize..100_000,
        0.0..50.0f64,
    )
        .prop_map(move |(mu, sigma, estimator, samples, turns)| WindTable {
            created_by: "proptest".into(),
            estimator,
            ..WindTable::new(mu, sigma, samples, turns)
        })
}

/// Samples as the writer prints them (milliseconds, readings to 1e-3,
/// angles to 1e-4), so that reading them back is exact.
fn samples(sensors: usize) -> impl Strategy<Value = Vec<BoardSample>> {
    proptest::collection::vec(
        (
            1u64..5_000,
            proptest::collection::vec(1u64..10_000_000, sensors),
            0u64..3_600_000,
        ),
        1..40,
    )
    .prop_map(|rows| {
        let mut t_ms = 0;
        rows.into_iter()
            .map(|(dt, raw, angle)| {
                t_ms += dt;
                BoardSample {
                    t: t_ms as f64 / 1000.0,
                    raw: raw.into_iter().map(|v| v as f64 / 1000.0).collect(),
                    angle_deg: angle as f64 / 10_000.0,
                }
            })
            .collect()
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn tables_round_trip(t in (MIN_SENSORS..=MAX_SENSORS).prop_flat_map(table)) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("w.toml");
        t.write(&path).unwrap();
        prop_assert_eq!(WindTable::read(&path).unwrap(), t.clone());
        let fixed = FixedTable::from_table(&t);
        let bytes = to_binary(&fixed);
        prop_assert_eq!(bytes.len(), binary_len(t.sensors));
        prop_assert_eq!(from_binary(&bytes).unwrap(), fixed.clone());
        // The lattice the firmware runs on is the table's.
        prop_assert_eq!(fixed.estimator().units_per_circle(), t.estimator.units_per_circle());
        prop_assert_eq!(fixed.estimator().exhaustive(), t.estimator.exhaustive());
    }

    #[test]
    fn recordings_round_trip(
        (s, estimator) in (MIN_SENSORS..=MAX_SENSORS).prop_flat_map(samples).prop_flat_map(|s| (Just(s), options()))
    ) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("r.csv");
        write_wind_board_recording(&path, "proptest", estimator, &s).unwrap();
        let rec = WindBoardRecording::read(&path).unwrap();
        prop_assert_eq!(rec.sensors, s[0].raw.len());
        prop_assert_eq!(rec.estimator, estimator);
        prop_assert_eq!(&rec.t, &s.iter().map(|s| s.t).collect::<Vec<_>>());
        prop_assert_eq!(&rec.raw, &s.iter().map(|s| s.raw.clone()).collect::<Vec<_>>());
        prop_assert_eq!(rec.angle_deg.unwrap(), s.iter().map(|s| s.angle_deg).collect::<Vec<_>>());
    }
}

#[test]
fn boards_outside_three_to_eight_sensors_are_refused() {
    for n in [2, 9] {
        let header: String = (1..=n).map(|i| format!(",s{i}")).collect();
        let ones: String = (1..=n).map(|_| ",1").collect();
        let text = format!("t{header}\n0{ones}\n");
        let err = WindBoardRecording::parse(&text, Path::new("r.csv")).unwrap_err();
        assert!(
            err.to_string().starts_with("r.csv:1:")
                && err.to_string().contains(&format!("{n} sensors")),
            "{err}"
        );
        let sample = BoardSample {
            t: 0.0,
            raw: vec![1.0; n],
            angle_deg: 0.0,
        };
        let dir = tempfile::tempdir().unwrap();
        let err = write_wind_board_recording(
            &dir.path().join("r.csv"),
            "x",
            EstimatorOptions::default(),
            &[sample],
        )
        .unwrap_err();
        assert!(matches!(err, RecordingError::Board { .. }), "{err}");
    }
    let err = WindBoardRecording::parse(
        "# board: resolution_deg=0 prior=on\nt,s1,s2,s3\n0,1,1,1\n",
        Path::new("r.csv"),
    )
    .unwrap_err();
    assert!(
        err.to_string().starts_with("r.csv:1:") && err.to_string().contains("resolution_deg"),
        "{err}"
    );
}

#[test]
fn a_table_row_of_another_count_is_named_with_its_line() {
    // Rows one a line, so that each row's line is known here.
    let row = |n: usize| format!("[{}],", vec!["0.25"; n].join(", "));
    let mut text = String::from("format = \"plumelab.wind/1\"\nsensors = 4\nangles_deg = [");
    let angles: Vec<String> = (0..64).map(|k| format!("{}", k as f64 * 5.625)).collect();
    text.push_str(&angles.join(", "));
    text.push_str("]\nmu = [\n");
    for k in 0..64 {
        text.push_str(&row(if k == 9 { 3 } else { 4 }));
        text.push('\n');
    }
    text.push_str("]\nsigma = [\n");
    for _ in 0..64 {
        text.push_str(&row(4));
        text.push('\n');
    }
    text.push_str("]\nsamples = 0\nturns = 0.0\ncreated_by = \"test\"\n");
    let err = WindTable::parse(&text, Path::new("w.toml")).unwrap_err();
    // Lines: format, sensors, angles_deg, "mu = [", then rows 0.. from line 5.
    assert_eq!(
        err.to_string(),
        "w.toml:14: mu[9] has 3 values, the table's board has 4 sensors"
    );
    let good = text.replace(&format!("{}\n", row(3)), &format!("{}\n", row(4)));
    let table = WindTable::parse(&good, Path::new("w.toml")).unwrap();
    assert_eq!(
        (table.sensors, table.estimator),
        (4, EstimatorOptions::default())
    );
}
