//! `plumelab analyze` on run files as a session records them: the plume
//! threshold of a run that records none is asked for, never assumed; the
//! trajectory figure labels the wind as the runs recorded it.

use chrono::TimeZone;
use datasets::*;

mod common;
#[path = "../analysis/tests/common/samples.rs"]
mod samples;
use common::{analyze_quickly as analyze, plumelab, s};

/// A run of 40 samples 0.5 s apart along a straight line, odor readings
/// 0, 1, ..., 9 repeating, no threshold parameter, no baseline; the wind
/// blowing towards `wind_rad`.
fn run(id: &str, wind_rad: f64) -> Run {
    let mut run = Run::new(RunMetadata {
        run_id: id.into(),
        campaign: "session".into(),
        configuration: "A".into(),
        algorithm: "casting".into(),
        parameters: Default::default(),
        arena: Arena::THESIS,
        source: Source::THESIS,
        wind: Wind {
            speed_m_s: 1.0,
            direction_rad: wind_rad,
        },
        robots: vec![0],
        start_time: chrono::Utc.with_ymd_and_hms(2026, 1, 1, 0, 0, 0).unwrap(),
        duration_s: 19.5,
        outcome: Outcome {
            kind: OutcomeKind::Failure,
            reason: "time limit".into(),
            time_s: Some(19.5),
        },
        provenance: Provenance::default(),
        notes: String::new(),
        odor_baselines: Vec::new(),
        obstacles: Vec::new(),
        source_motion: None,
    });
    samples::straight_with_odor_ramp(&mut run, 40);
    run
}

#[test]
fn a_run_without_a_threshold_is_said_and_the_wind_is_labelled_as_recorded() {
    let dir = tempfile::tempdir().unwrap();
    let runs = dir.path().join("runs");
    std::fs::create_dir_all(&runs).unwrap();
    for r in [
        run("towards-plus-x", 0.0),
        run("towards-minus-x", std::f64::consts::PI),
    ] {
        runlog::write_run(
            runs.join(format!("{}.mcap", r.metadata.run_id)),
            &r,
            Default::default(),
        )
        .unwrap();
    }
    let out = dir.path().join("plain");
    let result = analyze(&runs, &out, &[]);
    assert_eq!(result["threshold_sources"]["none"], 2, "{result}");
    assert_eq!(result["configurations"][0]["failures"]["time_limit"], 2);
    let runs_csv = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    assert!(runs_csv.contains("no odor threshold"), "{runs_csv}");
    // Two directions in one figure: said, each with its arrow.
    let svg = std::fs::read_to_string(out.join("figures/trajectories.svg")).unwrap();
    let said: Vec<&str> = svg.split('>').filter(|t| t.contains("wind")).collect();
    assert!(
        svg.contains("runs with different wind directions: towards -x, towards +x")
            && svg.contains("wind towards +x")
            && svg.contains("wind towards -x"),
        "{said:?}"
    );
    assert!(!svg.contains("x = 0"));

    // --threshold: 4.5 leaves readings 5..9 of every 10 in the plume.
    let out = dir.path().join("fixed");
    let result = analyze(&runs, &out, &["--threshold", "4.5"]);
    assert_eq!(result["threshold_sources"]["--threshold"], 2, "{result}");
    let thresholds = std::fs::read_to_string(out.join("thresholds.csv")).unwrap();
    assert!(
        thresholds.contains("towards-plus-x,0,4.5,--threshold,"),
        "{thresholds}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("analysis.json")).unwrap()).unwrap();
    for r in json["runs"].as_array().unwrap() {
        assert_eq!(r["ratio_in_plume"], 0.5, "{r}");
    }

    // --baseline needs its window stated; a window must be START <= END.
    let refused = |extra: &[&str]| {
        let mut args = vec![
            "analyze",
            s(&runs),
            "--out",
            s(&out),
            "--baseline",
            "delta:1",
        ];
        args.extend_from_slice(extra);
        let out = plumelab(&args);
        assert!(!out.status.success(), "{extra:?}");
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    assert!(refused(&[]).contains("--baseline-window"));
    assert!(refused(&["--baseline-window", "5:1"]).contains("START:END"));
    // 0:2 s holds 0..4: mean 2 + 1 = 3, above which are 4..9.
    let result = analyze(
        &runs,
        &dir.path().join("baseline"),
        &["--baseline", "delta:1", "--baseline-window", "0:2"],
    );
    assert_eq!(result["threshold_sources"]["--baseline"], 2, "{result}");
}

#[test]
fn annotated_runs_are_left_out_and_a_bad_annotations_file_names_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let runs = dir.path().join("runs");
    std::fs::create_dir_all(&runs).unwrap();
    for id in ["kept", "misread"] {
        let r = run(id, 0.0);
        runlog::write_run(runs.join(format!("{id}.mcap")), &r, Default::default()).unwrap();
    }
    let notes = dir.path().join("left-out.csv");
    std::fs::write(
        &notes,
        "run_id,reason\nmisread,wind readings detrimental in front of the source\n",
    )
    .unwrap();
    let out = dir.path().join("annotated");
    let result = analyze(&runs, &out, &["--annotations", s(&notes)]);
    assert_eq!(result["runs"], 1, "{result}");
    assert_eq!(result["left_out"][0]["run_id"], "misread", "{result}");
    let page = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(page.contains("1 run(s) left out"));
    // Without the flag the JSON has no such field (as before).
    let plain = analyze(&runs, &dir.path().join("plain"), &[]);
    assert!(plain.get("left_out").is_none(), "{plain}");

    std::fs::write(&notes, "run_id,reason\nmisread\n").unwrap();
    let out = plumelab(&[
        "analyze",
        s(&runs),
        "--out",
        s(&dir.path().join("bad")),
        "--annotations",
        s(&notes),
    ]);
    assert!(!out.status.success());
    let said = String::from_utf8_lossy(&out.stderr);
    assert!(
        said.contains(&format!("{}:2:", notes.display())) && said.contains("no reason"),
        "{said}"
    );
}
