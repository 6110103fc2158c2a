//! The wind-direction board: recording files, the table fit, both
//! estimators and the firmware export, on boards given in closed form.

use std::path::Path;

use calib::wind::*;

/// A board in closed form: sensor i's reading for wind from `a` degrees.
fn reading(i: usize, a: f64) -> f64 {
    let d = (a - 60.0 * i as f64).to_radians();
    100.0 * (1.0 + 0.3 * i as f64 / 6.0) * (1.0 + 0.6 * (0.15 + 0.85 * d.cos().max(0.0).powf(1.5)))
}

/// A deterministic, noise-like wobble in [-1, 1] (no generator needed).
fn wobble(k: usize, i: usize) -> f64 {
    ((k as f64 * 12.9898 + i as f64 * 78.233).sin() * 43758.5453).fract() * 2.0 - 1.0
}

/// Recording text: `turns` turns at 6 deg/s and 10 Hz, 1 % wobble, angle_deg.
fn recording_text(turns: f64, edit: impl Fn(usize, f64, &mut [f64; 6])) -> String {
    let n = (turns * 600.0) as usize;
    let mut text = String::from("# closed-form board\nt,s1,s2,s3,s4,s5,s6,angle_deg\n");
    for k in 0..n {
        let t = k as f64 * 0.1;
        let a = -6.0 * t;
        let mut s: [f64; 6] = std::array::from_fn(|i| reading(i, a) * (1.0 + 0.01 * wobble(k, i)));
        edit(k, a, &mut s);
        text.push_str(&format!(
            "{t:.1},{},{},{},{},{},{},{a}\n",
            s[0], s[1], s[2], s[3], s[4], s[5]
        ));
    }
    text
}

fn parse(text: &str) -> WindBoardRecording {
    WindBoardRecording::parse(text, Path::new("rec.csv")).unwrap()
}

fn fit_text(text: &str) -> Result<WindTable, FitError> {
    fit_wind_table(&parse(text), AngleSource::Recorded)
}

#[test]
fn bad_lines_are_named_with_file_and_line() {
    let cases = [
        ("t,a,b\n", 1, "header"),
        ("t,s1,s2,s3,s4,s5,s6\n0,1,1,1,1,1\n", 2, "6 fields"),
        (
            "t,s1,s2,s3,s4,s5,s6\n0,1,1,x,1,1,1\n",
            2,
            "s3 'x' is not a number",
        ),
        ("t,s1,s2,s3,s4,s5,s6\n# note\n0,1,1,1,1,1,inf\n", 3, "s6"),
        ("t,s1,s2,s3,s4,s5,s6\n0,1,1,1,0,1,1\n", 2, "s4 is 0"),
        (
            "t,s1,s2,s3,s4,s5,s6,angle_deg\n0,1,1,1,1,1,1,NaN\n",
            2,
            "angle_deg",
        ),
        (
            "t,s1,s2,s3,s4,s5,s6\n1,1,1,1,1,1,1\n1,1,1,1,1,1,1\n",
            3,
            "does not come after",
        ),
    ];
    for (text, line, needle) in cases {
        let err = WindBoardRecording::parse(text, Path::new("rec.csv")).unwrap_err();
        let msg = err.to_string();
        assert!(msg.starts_with(&format!("rec.csv:{line}:")), "{msg}");
        assert!(msg.contains(needle), "{needle}: {msg}");
    }
    let empty = WindBoardRecording::parse("# nothing\n", Path::new("rec.csv")).unwrap_err();
    assert!(matches!(empty, RecordingError::Empty { .. }));
}

#[test]
fn the_table_is_the_kernel_weighted_mean_and_sd() {
    let rec = parse(&recording_text(4.0, |_, _, _| {}));
    let table = fit_wind_table(&rec, AngleSource::Recorded).unwrap();
    assert_eq!(table.samples, 2400);
    assert!((table.turns - 4.0).abs() < 0.01, "{}", table.turns);
    // Eq. 2.5-2.6 written out again, with angles compared through their
    // sines and cosines rather than the crate's wrapping.
    for (k, i) in [(0, 0), (13, 2), (40, 4), (63, 5)] {
        let centre = (k as f64 * 5.625).to_radians();
        let (mut w_sum, mut wq, mut wqq) = (0.0, 0.0, 0.0);
        for (raw, a) in rec.raw.iter().zip(rec.angle_deg.as_ref().unwrap()) {
            let a = a.to_radians();
            let d = (a - centre).sin().atan2((a - centre).cos()).to_degrees() / 5.625;
            let w = (-d * d / 2.0).exp();
            let q = raw[i] / raw.iter().sum::<f64>();
            w_sum += w;
            wq += w * q;
            wqq += w * q * q;
        }
        let mean = wq / w_sum;
        let sd = (wqq / w_sum - mean * mean).sqrt();
        assert!((table.mu[k][i] - mean).abs() < 1e-12, "mu[{k}][{i}]");
        assert!((table.sigma[k][i] - sd).abs() < 1e-9, "sigma[{k}][{i}]");
    }
}

#[test]
fn a_turn_rate_gives_the_same_table_as_recorded_angles() {
    let text = recording_text(4.0, |_, _, _| {});
    let without: String = text
        .lines()
        .map(|l| l.rsplit_once(',').map_or(l, |(head, _)| head).to_string() + "\n")
        .collect::<String>()
        .replacen("# closed-form board\n", "", 1);
    let recorded = fit_text(&text).unwrap();
    let rate = fit_wind_table(
        &parse(&without),
        AngleSource::TurnRate {
            rate_deg_s: 6.0,
            start_deg: 0.0,
        },
    )
    .unwrap();
    for k in 0..TABLE_ANGLES {
        for i in 0..6 {
            assert!((recorded.mu[k][i] - rate.mu[k][i]).abs() < 1e-9);
        }
    }
    let no_angles = fit_wind_table(&parse(&without), AngleSource::Recorded).unwrap_err();
    assert!(
        no_angles.reason.contains("--turn-rate-deg-s"),
        "{no_angles}"
    );
}

#[test]
fn bad_recordings_are_refused_with_their_reason() {
    let refused = |text: String, needle: &str| {
        let err = fit_text(&text).unwrap_err();
        assert!(err.to_string().contains(needle), "{needle}: {err}");
    };
    refused(recording_text(2.5, |_, _, _| {}), "2.50 full turns");
    refused(
        recording_text(4.0, |_, _, s| s[2] = 123.0),
        "sensor s3 is stuck",
    );
    refused(
        recording_text(4.0, |_, _, s| s[3] = s[3].min(0.95 * reading(3, 180.0))),
        "sensor s4 is saturated",
    );
    refused(
        recording_text(4.0, |k, _, s| s[1] = 150.0 * (1.0 + 0.01 * wobble(k, 1))),
        "sensor s2 does not respond",
    );
    // The robot stalls at one angle: the same 4 turns, but every sample
    // between 90 and 180 degrees is replaced by a reading at 100 degrees.
    let mut stalled = String::from("t,s1,s2,s3,s4,s5,s6,angle_deg\n");
    for k in 0..2400 {
        let t = k as f64 * 0.1;
        let mut a = -6.0 * t;
        if (90.0..180.0).contains(&a.rem_euclid(360.0)) {
            a = 100.0;
        }
        let s: [f64; 6] = std::array::from_fn(|i| reading(i, a) * (1.0 + 0.01 * wobble(k, i)));
        stalled.push_str(&format!(
            "{t:.1},{},{},{},{},{},{},{a}\n",
            s[0], s[1], s[2], s[3], s[4], s[5]
        ));
    }
    let err = fit_wind_table(&parse(&stalled), AngleSource::Recorded).unwrap_err();
    assert!(
        err.reason.contains("do not cover the circle evenly"),
        "{err}"
    );
    // A logger hiccup: 3 s missing after line 1000 of the file.
    let text = recording_text(4.0, |_, _, _| {});
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    for line in lines.iter_mut().skip(1000) {
        if let Some((t, rest)) = line.split_once(',') {
            if let Ok(t) = t.parse::<f64>() {
                *line = format!("{:.1},{rest}", t + 3.0);
            }
        }
    }
    let err = fit_text(&(lines.join("\n") + "\n")).unwrap_err();
    assert!(
        err.reason.contains("gap of 3.100 s") && err.reason.contains("lines 1000 and 1001"),
        "{err}"
    );
}

/// The closed-form board's exact table (no noise: sigma a constant).
fn exact_table(sigma: f64) -> WindTable {
    let share = |i: usize, a: f64| reading(i, a) / (0..6).map(|j| reading(j, a)).sum::<f64>();
    WindTable {
        format: FORMAT.into(),
        sensors: 6,
        angles_deg: (0..TABLE_ANGLES)
            .map(|k| k as f64 * TABLE_STEP_DEG)
            .collect(),
        mu: (0..TABLE_ANGLES)
            .map(|k| {
                (0..6)
                    .map(|i| share(i, k as f64 * TABLE_STEP_DEG))
                    .collect()
            })
            .collect(),
        sigma: vec![vec![sigma; 6]; TABLE_ANGLES],
        samples: 0,
        turns: 0.0,
        created_by: "test".into(),
        estimator: EstimatorOptions::default(),
    }
}

#[test]
fn both_estimators_find_the_minimum_a_fine_grid_finds() {
    let table = exact_table(0.003);
    let fixed = FixedTable::from_table(&table);
    for k in 0..72 {
        let truth = k as f64 * 5.0 + 0.37;
        let raw: [f64; 6] =
            std::array::from_fn(|i| reading(i, truth) * (1.0 + 0.01 * wobble(k, i)));
        let q = normalise(&raw);
        // The brute-force minimum of the sensor term over a 0.01 degree grid,
        // computed here from the table's interpolation alone.
        let cost = |a: f64| {
            let (mu, sd) = table.at(a);
            (0..5)
                .map(|i| ((q[i] - mu[i]) / sd[i]).powi(2))
                .sum::<f64>()
        };
        let grid = (0..36_000)
            .map(|j| j as f64 * 0.01)
            .min_by(|a, b| cost(*a).total_cmp(&cost(*b)))
            .unwrap();
        let float = WindEstimator::new(&table).estimate(&q);
        let fixed_estimate = FixedEstimator::new(&fixed).estimate(&quantise_shares(&q));
        // A first sample goes round the circle without a prior: it lands
        // within the last search step of the grid's minimum.
        assert!(
            wrap_deg(float.angle_deg - grid).abs() <= FINAL_STEP_DEG,
            "{truth}: {float:?} vs {grid}"
        );
        assert!(
            wrap_deg(fixed_estimate.angle_deg() - float.angle_deg).abs() <= 0.7,
            "{truth}: fixed {} float {}",
            fixed_estimate.angle_deg(),
            float.angle_deg
        );
        assert!((float.confidence - cost(float.angle_deg)).abs() < 1e-9);
    }
}

#[test]
fn the_estimators_follow_a_turning_board() {
    let table = fit_text(&recording_text(10.0, |_, _, _| {})).unwrap();
    let rec = parse(&recording_text(3.0, |_, _, _| {}));
    let eval = evaluate(&table, &rec, rec.angle_deg.as_ref().unwrap()).unwrap();
    let summary = format!(
        "standard error {}, within 8 {}, fixed differs by {}",
        eval.standard_error_deg, eval.within_8_deg, eval.fixed_point_max_difference_deg
    );
    // 1 % wobble on every reading: about 1.6 degrees.
    assert!(eval.standard_error_deg < 2.5, "{summary}");
    assert!(eval.within_8_deg >= 0.99, "{summary}");
    assert!(eval.fixed_point_max_difference_deg <= 0.7, "{summary}");
    assert_eq!(eval.bias_deg.len(), TABLE_ANGLES);
}

#[test]
fn tables_round_trip_through_toml_and_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("wind.toml");
    let table = exact_table(0.002);
    table.write(&path).unwrap();
    assert_eq!(WindTable::read(&path).unwrap(), table);
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.starts_with("format = \"plumelab.wind/1\""), "{text}");
    let bad = text.replacen("0.002", "-0.002", 1);
    let err = WindTable::parse(&bad, Path::new("w.toml")).unwrap_err();
    assert!(err.to_string().contains("sigma[0] sensor 1"), "{err}");
    let err = WindTable::parse(
        &text.replace("plumelab.wind/1", "plumelab.wind/9"),
        Path::new("w.toml"),
    )
    .unwrap_err();
    assert!(err.to_string().contains("format"), "{err}");
}

#[test]
fn the_firmware_files_hold_the_documented_layout() {
    let fixed = FixedTable::from_table(&exact_table(0.0025));
    let bytes = to_binary(&fixed);
    assert_eq!(bytes.len(), 3088);
    // Read as the layout table in calib/src/wind/export.rs says, by hand.
    assert_eq!(&bytes[..4], b"PWND");
    assert_eq!(u16::from_le_bytes([bytes[4], bytes[5]]), 1);
    assert_eq!(u16::from_le_bytes([bytes[6], bytes[7]]), 64);
    assert_eq!(u16::from_le_bytes([bytes[8], bytes[9]]), 6);
    let u32_at = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap());
    assert_eq!(u32_at(12 + 4 * (6 * 17 + 3)), fixed.mu[17][3]);
    assert_eq!(u32_at(1548 + 4 * (6 * 63 + 5)), fixed.sigma[63][5]);
    assert_eq!(
        fixed.sigma[0][0],
        (0.0025f64 * (1u64 << 28) as f64).round() as u32
    );
    assert_eq!(u32_at(3084), crc32fast::hash(&bytes[..3084]));
    assert_eq!(from_binary(&bytes).unwrap(), fixed);
    let mut flipped = bytes.clone();
    flipped[500] ^= 0x10;
    assert!(from_binary(&flipped)
        .unwrap_err()
        .to_string()
        .contains("checksum"));
    assert!(from_binary(&bytes[..100]).is_err());
    let header = to_c_header(&fixed);
    assert!(header.contains(
        "static const uint32_t plumelab_wind_mu_q24[PLUMELAB_WIND_ANGLES][PLUMELAB_WIND_SENSORS]"
    ));
    let first_row: Vec<String> = fixed.mu[0].iter().map(|v| v.to_string()).collect();
    assert!(
        header.contains(&format!("{{{}}}", first_row.join(", "))),
        "{header}"
    );
}

#[test]
fn board_shares_from_adc_counts() {
    let q = normalise_fixed(&[1000, 1000, 1000, 1000, 2000, 2000]);
    assert_eq!(q[0], (1u32 << 24) / 8);
    assert_eq!(q[5], (1u32 << 24) / 4);
}

#[test]
fn a_share_curve_closes_the_circle() {
    let table = exact_table(0.01);
    let curve = table.share_curve(2, 1.0);
    assert_eq!(curve.len(), TABLE_ANGLES + 1);
    let share = |a: f64| reading(2, a) / (0..6).map(|j| reading(j, a)).sum::<f64>();
    for (k, &(angle, q)) in curve.iter().enumerate() {
        assert!((angle - k as f64 * TABLE_STEP_DEG).abs() < 1e-12, "{angle}");
        assert!((q - (share(angle) + 0.01)).abs() < 1e-12, "{k}: {q}");
    }
}
