//! Per-run metrics against a second, deliberately simple implementation on
//! generated runs with known answers, through run files and Parquet.

use analysis::{analyze, AnalysisOptions, RunMetrics, Smoothing};
use datasets::*;

#[path = "common/samples.rs"]
mod samples;

use samples::metadata;

fn run_from(
    id: &str,
    configuration: &str,
    success: bool,
    points: &[(f64, f64)],
    in_plume: &[bool],
) -> Run {
    let dt = 0.5;
    let mut run = Run::new(metadata(
        id,
        configuration,
        success,
        dt * (points.len() - 1) as f64,
    ));
    for (i, &(x, y)) in points.iter().enumerate() {
        let t = i as f64 * dt;
        run.poses.push(Pose {
            t,
            robot: 0,
            x,
            y,
            heading: 0.0,
            origin: PoseOrigin::Simulation,
            quality: None,
        });
        run.odor.push(OdorReading {
            t,
            robot: 0,
            value: if in_plume[i % in_plume.len()] {
                1.0
            } else {
                0.0
            },
        });
    }
    run
}

/// The simple implementation: sum of segment lengths; d_u from the
/// notes' definition; ratio = share of readings above 0.5.
fn simple(points: &[(f64, f64)], success: bool, in_plume: &[bool], n: usize) -> (f64, f64, f64) {
    let mut d_t = 0.0;
    for i in 1..points.len() {
        let (a, b) = (points[i - 1], points[i]);
        d_t += ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
    }
    let d = |p: (f64, f64)| ((p.0 - 1.0).powi(2) + (p.1 - 2.0).powi(2)).sqrt();
    let d_u = d(points[0])
        - if success {
            0.0
        } else {
            d(points[points.len() - 1])
        };
    let hits = (0..n).filter(|i| in_plume[i % in_plume.len()]).count();
    (d_t, d_u, hits as f64 / n as f64)
}

fn find<'a>(m: &'a [RunMetrics], id: &str) -> &'a RunMetrics {
    m.iter().find(|r| r.run_id == id).unwrap()
}

#[test]
fn metrics_match_a_simple_implementation_on_known_runs() {
    let dir = tempfile::tempdir().unwrap();
    let runs_dir = dir.path().join("runs");
    std::fs::create_dir_all(&runs_dir).unwrap();
    // A straight line from 15 m to the source's edge: d_o = 13.88 / 14.
    let straight: Vec<(f64, f64)> = (0..=139).map(|i| (15.0 - 0.1 * i as f64, 2.0)).collect();
    // A zigzag at +-45 degrees: every 0.2 m upwind takes 0.2 sqrt(2) m.
    let zigzag: Vec<(f64, f64)> = (0..=69)
        .map(|i| (15.0 - 0.2 * i as f64, if i % 2 == 0 { 2.0 } else { 2.2 }))
        .collect();
    // Stops short: failure 5 m from the source.
    let short: Vec<(f64, f64)> = (0..=90).map(|i| (15.0 - 0.1 * i as f64, 2.0)).collect();
    let plume = [true, true, false, true];
    let cases = [
        ("straight", "A", true, &straight),
        ("zigzag", "A", true, &zigzag),
        ("short", "B", false, &short),
    ];
    for (id, cfg, success, pts) in cases {
        let run = run_from(id, cfg, success, pts, &plume);
        runlog::write_run(
            runs_dir.join(format!("{id}.mcap")),
            &run,
            runlog::WriterOptions::default(),
        )
        .unwrap();
    }
    let result = analyze(&runs_dir, &AnalysisOptions::default()).unwrap();
    for (id, _, success, pts) in cases {
        let m = find(&result.run_metrics, id);
        let (d_t, d_u, ratio) = simple(pts, success, &plume, pts.len());
        assert!((m.travelled_distance_m.unwrap() - d_t).abs() < 1e-9, "{id}");
        assert!((m.upwind_distance_m.unwrap() - d_u).abs() < 1e-9, "{id}");
        assert!(
            (m.distance_overhead.unwrap() - d_t / d_u).abs() < 1e-9,
            "{id}"
        );
        assert!((m.ratio_in_plume.unwrap() - ratio).abs() < 1e-12, "{id}");
        assert!(m.problems.is_empty(), "{id}: {:?}", m.problems);
    }
    // Known answers by hand.
    let z = find(&result.run_metrics, "zigzag");
    let seg = (0.2f64 * 0.2 + 0.2 * 0.2).sqrt();
    assert!((z.travelled_distance_m.unwrap() - 69.0 * seg).abs() < 1e-9);
    let s = find(&result.run_metrics, "straight");
    assert!((s.distance_overhead.unwrap() - 13.9 / 14.0).abs() < 1e-9);
    assert!((s.time_to_target_s.unwrap() - 69.5).abs() < 1e-12);
    let short = find(&result.run_metrics, "short");
    assert!((short.upwind_distance_m.unwrap() - 9.0).abs() < 1e-9);
    assert!(short.time_to_target_s.is_none());
    // Table: A has 2 successes of 2, B 0 of 1 (its d_o is not averaged).
    let a = result
        .configurations
        .iter()
        .find(|c| c.configuration == "A")
        .unwrap();
    assert_eq!((a.runs, a.successes, a.distance_overhead_n), (2, 2, 2));
    let b = result
        .configurations
        .iter()
        .find(|c| c.configuration == "B")
        .unwrap();
    assert_eq!((b.successes, b.distance_overhead_n), (0, 0));
    assert!(b.distance_overhead_mean.is_none());
    // Every requested interval is accounted for.
    let missing: Vec<&str> = b
        .distance_overhead_ci_unavailable
        .iter()
        .map(|u| u.method)
        .collect();
    assert_eq!(
        missing,
        ["t", "exponential", "bootstrap-percentile", "bootstrap-bca"]
    );
    assert!(b.distance_overhead_ci_unavailable[0]
        .unavailable
        .contains("0 successful run(s)"));

    // The same through an exported Parquet folder.
    let loaded: Vec<Run> = Dataset::open(&runs_dir)
        .unwrap()
        .runs()
        .unwrap()
        .map(|r| r.unwrap())
        .collect();
    let parquet = dir.path().join("parquet");
    tables::export_runs(loaded.iter(), tables::TableFormat::Parquet, &parquet).unwrap();
    let from_parquet = analyze(&parquet, &AnalysisOptions::default()).unwrap();
    for (id, ..) in cases {
        let (a, b) = (
            find(&result.run_metrics, id),
            find(&from_parquet.run_metrics, id),
        );
        assert_eq!(a.distance_overhead, b.distance_overhead, "{id}");
        assert_eq!(a.ratio_in_plume, b.ratio_in_plume, "{id}");
    }
    // Cut into batches of 7 rows (runs split across slices of a file, and
    // across batches of run files), the figures are the same.
    let small = AnalysisOptions {
        batch_rows: 7,
        ..Default::default()
    };
    for dataset in [&parquet, &runs_dir] {
        let batched = analyze(dataset, &small).unwrap();
        for (id, ..) in cases {
            let (a, b) = (
                find(&result.run_metrics, id),
                find(&batched.run_metrics, id),
            );
            assert_eq!(a.robot, b.robot, "{id}");
            for (x, y) in [
                (a.travelled_distance_m, b.travelled_distance_m),
                (a.distance_overhead, b.distance_overhead),
                (a.ratio_in_plume, b.ratio_in_plume),
                (a.mean_speed_m_s, b.mean_speed_m_s),
            ] {
                assert!((x.unwrap() - y.unwrap()).abs() < 1e-12, "{id}");
            }
        }
    }
    // The same dataset twice is refused (a run id read twice).
    let twice = analysis::analyze_datasets(
        &[parquet.clone(), runs_dir.clone()],
        &AnalysisOptions::default(),
        &mut |_| {},
    )
    .unwrap_err()
    .to_string();
    assert!(twice.contains("is read twice"), "{twice}");
    // A metric of one's own: an extra aggregation over the poses lands in
    // the per-run frame, for the result robot.
    let extra = AnalysisOptions {
        path_aggregates: vec![polars::prelude::col("x").min().alias("x_min")],
        ..Default::default()
    };
    let with_extra = analyze(&parquet, &extra).unwrap();
    let frame = &with_extra.metrics;
    let ids = frame.column("run_id").unwrap().str().unwrap().clone();
    let x_min = frame.column("x_min").unwrap().f64().unwrap().clone();
    for (id, x) in ids.iter().zip(x_min.iter()) {
        let pts = cases.iter().find(|c| Some(c.0) == id).unwrap().3;
        let want = pts.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
        assert!((x.unwrap() - want).abs() < 1e-12, "{id:?}");
    }

    // Smoothing shortens the jittery zigzag and says so.
    let mut o = AnalysisOptions::default();
    o.metrics.smoothing = Smoothing::MovingAverage(2);
    let smooth = analyze(&runs_dir, &o).unwrap();
    assert!(
        find(&smooth.run_metrics, "zigzag")
            .travelled_distance_m
            .unwrap()
            < 14.0
    );
    assert!(smooth.smoothing.contains("moving average over 2"));

    // The report files.
    let files = analysis::write_report(&result, &dir.path().join("out")).unwrap();
    let html = std::fs::read_to_string(dir.path().join("out/report.html")).unwrap();
    assert!(
        html.contains("<svg")
            && html.contains("Clopper-Pearson")
            && html.contains("successful runs only")
    );
    assert!(files.iter().any(|f| f.ends_with("configurations.csv")));
}

#[test]
fn bad_runs_are_reported_not_averaged() {
    let dir = tempfile::tempdir().unwrap();
    let line: Vec<(f64, f64)> = (0..50).map(|i| (10.0 - 0.1 * i as f64, 2.0)).collect();
    let mut runs = vec![];
    let mut nan = run_from("nan", "A", true, &line, &[true]);
    nan.poses[10].x = f64::NAN;
    runs.push(nan);
    runs.push(run_from("single", "A", true, &line[..1], &[true]));
    let still: Vec<(f64, f64)> = (0..20).map(|_| (10.0, 2.0)).collect();
    runs.push(run_from("still", "A", false, &still, &[true]));
    let inside: Vec<(f64, f64)> = (0..20).map(|i| (1.0 + 0.001 * i as f64, 2.0)).collect();
    runs.push(run_from("inside", "A", true, &inside, &[true]));
    let mut no_odor = run_from("no-odor", "A", true, &line, &[true]);
    no_odor.odor.clear();
    runs.push(no_odor);
    let mut no_poses = run_from("no-poses", "A", true, &line, &[true]);
    no_poses.poses.clear();
    runs.push(no_poses);
    runs.push(run_from("good", "A", true, &line, &[true]));
    for r in &runs {
        runlog::write_run(
            dir.path().join(format!("{}.mcap", r.metadata.run_id)),
            r,
            runlog::WriterOptions::default(),
        )
        .unwrap();
    }
    let result = analyze(dir.path(), &AnalysisOptions::default()).unwrap();
    let expect = [
        ("nan", "non-finite pose"),
        ("single", "1 pose sample"),
        ("still", "no upwind progress"),
        ("inside", "inside the source area"),
        ("no-odor", "no odor readings"),
        ("no-poses", "no poses"),
    ];
    for (id, what) in expect {
        let m = find(&result.run_metrics, id);
        assert!(
            m.problems.iter().any(|p| p.contains(what)),
            "{id}: {:?}",
            m.problems
        );
        if id != "no-odor" {
            assert!(m.distance_overhead.is_none(), "{id}");
        }
    }
    let a = &result.configurations[0];
    // Only "good" and "no-odor" have a distance overhead.
    assert_eq!(a.distance_overhead_n, 2);
    assert!(a.problems.len() >= 6);
    assert!(find(&result.run_metrics, "good").problems.is_empty());
}

#[test]
fn an_interval_that_cannot_be_computed_is_reported_with_why_and_d_u_can_end_at_the_target_edge() {
    use analysis::UpwindDistance;
    let dir = tempfile::tempdir().unwrap();
    let runs_dir = dir.path().join("runs");
    std::fs::create_dir_all(&runs_dir).unwrap();
    // Straight from 15 m until the body (6 cm) touches the 12 cm source
    // disc at x = 1.18: to the centre d_u = 14 m > d_t = 13.82 m.
    let straight: Vec<(f64, f64)> = (0..=1382).map(|i| (15.0 - 0.01 * i as f64, 2.0)).collect();
    let zigzag: Vec<(f64, f64)> = (0..=69)
        .map(|i| (15.0 - 0.2 * i as f64, if i % 2 == 0 { 2.0 } else { 2.2 }))
        .collect();
    let plume = [true, false];
    for (id, pts) in [
        ("straight", &straight),
        ("zigzag", &zigzag),
        ("zigzag2", &zigzag),
    ] {
        let run = run_from(id, "A", true, pts, &plume);
        runlog::write_run(
            runs_dir.join(format!("{id}.mcap")),
            &run,
            runlog::WriterOptions::default(),
        )
        .unwrap();
    }
    let result = analyze(&runs_dir, &AnalysisOptions::default()).unwrap();
    let a = &result.configurations[0];
    let methods: Vec<&str> = a.distance_overhead_ci.iter().map(|i| i.method).collect();
    assert_eq!(methods, ["t", "bootstrap-percentile", "bootstrap-bca"]);
    assert_eq!(a.distance_overhead_ci_unavailable.len(), 1);
    let why = &a.distance_overhead_ci_unavailable[0];
    assert_eq!(why.method, "exponential");
    assert!(
        why.unavailable.contains("1 run(s) have d_o < 1"),
        "{}",
        why.unavailable
    );
    assert!(why.unavailable.contains("needs d_o >= 1"));
    // Said in the JSON, the CSV and the report, with the d_u definition.
    let json = serde_json::to_value(&result).unwrap();
    let listed = &json["configurations"][0]["distance_overhead_ci_unavailable"][0];
    assert_eq!(listed["method"], "exponential");
    assert!(listed["unavailable"].as_str().unwrap().contains("d_o < 1"));
    let out = dir.path().join("out");
    analysis::write_report(&result, &out).unwrap();
    let csv = std::fs::read_to_string(out.join("configurations.csv")).unwrap();
    assert!(csv.lines().next().unwrap().ends_with(",ci_unavailable"));
    let row = csv
        .lines()
        .find(|l| l.contains(",exponential,"))
        .expect("a row for the exponential interval");
    assert!(row.contains("d_o < 1"), "{row}");
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(
        html.contains("exponential: unavailable (1 run(s) have d_o &lt; 1")
            || html.contains("exponential: unavailable (1 run(s) have d_o < 1"),
        "{html}"
    );
    assert!(html.contains("|start - source centre| - |end - source centre|"));

    // Measured to the target's edge, the straight run has d_o = 1 and
    // every interval is there.
    let mut o = AnalysisOptions::default();
    o.metrics.upwind_distance = UpwindDistance::ToTargetEdge {
        robot_radius_m: 0.06,
    };
    let edge = analyze(&runs_dir, &o).unwrap();
    let s = find(&edge.run_metrics, "straight");
    assert!(
        (s.distance_overhead.unwrap() - 1.0).abs() < 1e-9,
        "{:?}",
        s.distance_overhead
    );
    assert!((s.upwind_distance_m.unwrap() - 13.82).abs() < 1e-9);
    let a = &edge.configurations[0];
    assert!(
        a.distance_overhead_ci_unavailable.is_empty(),
        "{:?}",
        a.distance_overhead_ci_unavailable
    );
    assert_eq!(a.distance_overhead_ci.len(), 4);
    assert!(edge.upwind_distance.contains("target's edge"));
}

/// A per-(run, robot) frame in that order (the aggregations' row order is
/// their own).
fn sorted(frame: polars::prelude::DataFrame) -> polars::prelude::DataFrame {
    use polars::prelude::*;
    frame
        .lazy()
        .sort(["run_id", "robot"], Default::default())
        .collect()
        .unwrap()
}

mod paths {
    use super::sorted;
    use analysis::{robot_paths, robot_paths_frame, Smoothing};
    use polars::prelude::*;
    use proptest::prelude::*;

    /// Poses of up to 3 runs of up to 3 robots, interleaved within a run
    /// (as a team's are), some values not finite.
    fn poses() -> impl Strategy<Value = DataFrame> {
        proptest::collection::vec(
            (0u32..3, 0u32..3, -5.0f64..5.0, -5.0f64..5.0, 0u8..20),
            1..120,
        )
        .prop_map(|rows| {
            let mut rows = rows;
            // Runs contiguous, in time order within a robot.
            rows.sort_by_key(|r| r.0);
            let ids: Vec<String> = rows.iter().map(|r| format!("run-{}", r.0)).collect();
            let robots: Vec<u32> = rows.iter().map(|r| r.1).collect();
            let t: Vec<f64> = (0..rows.len()).map(|i| i as f64 * 0.1).collect();
            let nan = |v: f64, flag: u8| if flag == 0 { f64::NAN } else { v };
            let x: Vec<f64> = rows.iter().map(|r| nan(r.2, r.4)).collect();
            let y: Vec<f64> = rows.iter().map(|r| r.3).collect();
            df!("run_id" => ids, "robot" => robots, "t" => t, "x" => x, "y" => y).unwrap()
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]
        /// The one-pass loop gives what the polars expression gives.
        #[test]
        fn the_loop_and_the_expression_agree(frame in poses(), k in 2usize..5, smooth in any::<bool>()) {
            let smoothing = if smooth { Smoothing::MovingAverage(k) } else { Smoothing::None };
            let by_loop = sorted(robot_paths_frame(&frame, smoothing, &[]).unwrap());
            let by_expression = sorted(robot_paths(frame.lazy(), smoothing, &[]).collect().unwrap());
            prop_assert_eq!(by_loop.get_column_names(), by_expression.get_column_names());
            prop_assert_eq!(by_loop.height(), by_expression.height());
            for name in by_loop.get_column_names() {
                let (a, b) = (by_loop.column(name).unwrap(), by_expression.column(name).unwrap());
                if let (Ok(a), Ok(b)) = (a.f64(), b.f64()) {
                    for (u, v) in a.iter().zip(b.iter()) {
                        match (u, v) {
                            (Some(u), Some(v)) => prop_assert!((u - v).abs() <= 1e-9 * v.abs().max(1.0), "{name}: {u} vs {v}"),
                            (u, v) => prop_assert_eq!(u, v, "{}", name),
                        }
                    }
                } else {
                    prop_assert!(a.equals_missing(b), "{name}: {a:?} vs {b:?}");
                }
            }
        }
    }
}

mod odor {
    use super::sorted;
    use analysis::{
        odor_after_release, robot_odor, robot_odor_frame, thresholds_frame, RobotThreshold,
        ThresholdSource,
    };
    use polars::prelude::*;
    use proptest::prelude::*;

    /// Readings (or poses) of up to 3 runs of up to 3 robots, interleaved
    /// within a run, runs contiguous; some times and values not finite.
    fn samples(rows: Vec<(u32, u32, f64, f64, u8)>, value: &str) -> DataFrame {
        let mut rows = rows;
        rows.sort_by_key(|r| r.0);
        let ids: Vec<String> = rows.iter().map(|r| format!("run-{}", r.0)).collect();
        let robots: Vec<u32> = rows.iter().map(|r| r.1).collect();
        let odd = |v: f64, flag: u8| match flag {
            0 => f64::NAN,
            1 => f64::INFINITY,
            _ => v,
        };
        let t: Vec<f64> = rows.iter().map(|r| odd(r.2, r.4 % 7)).collect();
        let v: Vec<f64> = rows.iter().map(|r| odd(r.3, r.4 / 7)).collect();
        df!("run_id" => ids, "robot" => robots, "t" => t, value => v).unwrap()
    }

    fn rows() -> impl Strategy<Value = Vec<(u32, u32, f64, f64, u8)>> {
        proptest::collection::vec(
            (0u32..3, 0u32..3, 0.0f64..10.0, 0.0f64..10.0, 0u8..49),
            0..80,
        )
    }

    /// Thresholds for some (run, robot) pairs, some without a value.
    fn thresholds() -> impl Strategy<Value = Vec<RobotThreshold>> {
        proptest::collection::btree_map(
            (0u32..3, 0u32..3),
            proptest::option::of(0.0f64..10.0),
            0..9,
        )
        .prop_map(|m| {
            m.into_iter()
                .map(|((run, robot), threshold)| RobotThreshold {
                    run_id: format!("run-{run}"),
                    robot,
                    threshold,
                    source: ThresholdSource::Parameter,
                    baseline: None,
                    missing: threshold.is_none().then(|| "none stated".to_string()),
                })
                .collect()
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]
        /// The one-pass loop gives what the join and group-by give.
        #[test]
        fn the_loop_and_the_queries_agree(odor in rows(), poses in rows(), with_poses in any::<bool>(), thresholds in thresholds()) {
            let odor = samples(odor, "value");
            let poses = samples(if with_poses { poses } else { Vec::new() }, "x");
            let by_loop = sorted(robot_odor_frame(&odor, &poses, &thresholds).unwrap());
            let searched = odor_after_release(odor.lazy(), poses.lazy());
            let by_queries = sorted(robot_odor(searched, thresholds_frame(&thresholds).lazy()).collect().unwrap());
            prop_assert_eq!(by_loop.get_column_names(), by_queries.get_column_names());
            prop_assert_eq!(by_loop.height(), by_queries.height());
            for name in by_loop.get_column_names() {
                let (a, b) = (by_loop.column(name).unwrap(), by_queries.column(name).unwrap());
                prop_assert_eq!(a.dtype(), b.dtype(), "{}", name);
                if let (Ok(a), Ok(b)) = (a.f64(), b.f64()) {
                    for (u, v) in a.iter().zip(b.iter()) {
                        match (u, v) {
                            (Some(u), Some(v)) => prop_assert!((u - v).abs() <= 1e-12 || (u.is_nan() && v.is_nan()), "{name}: {u} vs {v}"),
                            (u, v) => prop_assert_eq!(u, v, "{}", name),
                        }
                    }
                } else {
                    prop_assert!(a.equals_missing(b), "{name}: {a:?} vs {b:?}");
                }
            }
        }
    }
}

/// A run of 60 samples 0.5 s apart along a straight line from x = 15 m
/// (d_t = 59 * 0.1 m), odor readings 0, 1, ..., 9, 0, 1, ... (so the share
/// above a threshold between k and k + 1 is (9 - k) / 10), with the
/// `threshold` parameter and the recorded baselines given.
fn protocol_run(id: &str, parameter: Option<f64>, recorded: Option<f64>) -> Run {
    let mut m = metadata(id, "A", true, 29.5);
    m.parameters.clear();
    if let Some(t) = parameter {
        m.parameters
            .insert("threshold".into(), ParameterValue::Number(t));
    }
    if let Some(t) = recorded {
        m.odor_baselines = vec![OdorBaseline {
            robot: 0,
            mean: t - 30.0,
            sd: 2.0,
            samples: 50,
            rule: ThresholdRule::Delta(30.0),
            threshold: t,
        }];
    }
    let mut run = Run::new(m);
    samples::straight_with_odor_ramp(&mut run, 60);
    run
}

fn write_runs(dir: &std::path::Path, runs: &[Run]) -> (std::path::PathBuf, std::path::PathBuf) {
    let files = dir.join("runs");
    std::fs::create_dir_all(&files).unwrap();
    for r in runs {
        runlog::write_run(
            files.join(format!("{}.mcap", r.metadata.run_id)),
            r,
            runlog::WriterOptions::default(),
        )
        .unwrap();
    }
    let parquet = dir.join("parquet");
    tables::export_runs(runs, tables::TableFormat::Parquet, &parquet).unwrap();
    (files, parquet)
}

#[test]
fn each_robot_is_judged_against_its_recorded_threshold_and_a_run_without_one_says_so() {
    use analysis::{ThresholdFallback, ThresholdSource};
    let dir = tempfile::tempdir().unwrap();
    let runs = [
        protocol_run("recorded", Some(2.5), Some(6.5)),
        protocol_run("parameter", Some(2.5), None),
        protocol_run("none", None, None),
    ];
    let (files, parquet) = write_runs(dir.path(), &runs);
    // Readings 0..9 in every 10: above 6.5 are 7, 8, 9; above 2.5 are 3..9.
    for dataset in [&files, &parquet] {
        let result = analyze(dataset, &AnalysisOptions::default()).unwrap();
        let r = find(&result.run_metrics, "recorded");
        assert!((r.ratio_in_plume.unwrap() - 0.3).abs() < 1e-12, "{r:?}");
        assert_eq!(
            (r.plume_threshold, r.threshold_source.as_str()),
            (Some(6.5), "recorded")
        );
        let p = find(&result.run_metrics, "parameter");
        assert!((p.ratio_in_plume.unwrap() - 0.7).abs() < 1e-12);
        assert_eq!(p.threshold_source, "threshold parameter");
        // No threshold anywhere: no ratio, the reason stated, the other
        // metrics still there, and the analysis does not fail.
        let n = find(&result.run_metrics, "none");
        assert_eq!(n.ratio_in_plume, None);
        assert_eq!(n.threshold_source, "none");
        assert!(
            n.problems
                .iter()
                .any(|p| p.contains("no odor threshold") && p.contains("--threshold")),
            "{:?}",
            n.problems
        );
        assert!((n.travelled_distance_m.unwrap() - 5.9).abs() < 1e-9);
        assert_eq!(result.threshold_sources["none"], 1);
        assert_eq!(result.threshold_sources["recorded"], 1);
        let t = result
            .thresholds
            .iter()
            .find(|t| t.run_id == "recorded")
            .unwrap();
        assert_eq!(t.source, ThresholdSource::Recorded);
        assert_eq!(
            t.baseline.as_ref().unwrap().rule,
            ThresholdRule::Delta(30.0)
        );
        // The mean over successes leaves the run without a ratio out.
        assert!((result.configurations[0].ratio_in_plume_mean.unwrap() - 0.5).abs() < 1e-12);
    }

    // --threshold only for the run without one: above 4.5 are 5..9.
    let mut o = AnalysisOptions::default();
    o.metrics.threshold = ThresholdFallback::Fixed(4.5);
    let fixed = analyze(&parquet, &o).unwrap();
    let n = find(&fixed.run_metrics, "none");
    assert!((n.ratio_in_plume.unwrap() - 0.5).abs() < 1e-12);
    assert_eq!(n.threshold_source, "--threshold");
    assert!(n.problems.is_empty(), "{:?}", n.problems);
    assert!((find(&fixed.run_metrics, "recorded").ratio_in_plume.unwrap() - 0.3).abs() < 1e-12);

    // --baseline over a stated window: t in [0, 2.25] holds readings
    // 0, 1, 2, 3, 4: mean 2, sd sqrt(2.5); sd:2 gives 2 + 2 sqrt(2.5) =
    // 5.16, above which are 6..9.
    let window_mean = 2.0;
    let window_sd = ((4.0 + 1.0 + 0.0 + 1.0 + 4.0) / 4.0f64).sqrt();
    let want = window_mean + 2.0 * window_sd;
    for dataset in [&files, &parquet] {
        for batch_rows in [0, 7] {
            let mut o = AnalysisOptions {
                batch_rows,
                ..Default::default()
            };
            o.metrics.threshold = ThresholdFallback::Baseline {
                rule: ThresholdRule::Sd(2.0),
                window_s: (0.0, 2.25),
            };
            let measured = analyze(dataset, &o).unwrap();
            let n = find(&measured.run_metrics, "none");
            assert!((n.plume_threshold.unwrap() - want).abs() < 1e-12);
            assert!((n.ratio_in_plume.unwrap() - 0.4).abs() < 1e-12);
            assert_eq!(n.threshold_source, "--baseline");
            let t = measured
                .thresholds
                .iter()
                .find(|t| t.run_id == "none")
                .unwrap();
            assert_eq!(t.baseline.as_ref().unwrap().samples, 5);
            // The recorded threshold still wins where there is one.
            assert_eq!(
                find(&measured.run_metrics, "recorded").threshold_source,
                "recorded"
            );
        }
    }
    // A window the run has no readings in: no threshold, and why.
    o.metrics.threshold = ThresholdFallback::Baseline {
        rule: ThresholdRule::Delta(1.0),
        window_s: (100.0, 200.0),
    };
    let empty = analyze(&files, &o).unwrap();
    let n = find(&empty.run_metrics, "none");
    assert_eq!(n.ratio_in_plume, None);
    assert!(
        n.problems
            .iter()
            .any(|p| p.contains("no finite odor readings in --baseline-window 100:200 s")),
        "{:?}",
        n.problems
    );

    // The report says where each threshold came from.
    let out = dir.path().join("out");
    analysis::write_report(&fixed, &out).unwrap();
    let csv = std::fs::read_to_string(out.join("thresholds.csv")).unwrap();
    assert!(csv.starts_with("run_id,robot,threshold,source,"));
    assert!(
        csv.contains("recorded,0,6.5,recorded,-23.5,2,50,delta:30,"),
        "{csv}"
    );
    assert!(csv.contains("none,0,4.5,--threshold,"), "{csv}");
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("Odor thresholds") && html.contains("--threshold 4.5"));
    let runs_csv = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    assert!(runs_csv
        .lines()
        .next()
        .unwrap()
        .contains(",plume_threshold,threshold_source,"));
}

#[test]
fn failures_are_counted_by_cause_and_the_success_rate_counts_every_run() {
    let dir = tempfile::tempdir().unwrap();
    let mut runs = Vec::new();
    for (id, kind, reason) in [
        ("ok", OutcomeKind::Success, "robot 0 reached the source"),
        ("late", OutcomeKind::Failure, "time limit"),
        ("late2", OutcomeKind::Failure, "time limit"),
        ("wall", OutcomeKind::Failure, "touched wall"),
        ("wall2", OutcomeKind::Failure, "robot 0 touched a wall"),
        (
            "gave",
            OutcomeKind::Failure,
            "gave up: no odor on either cast",
        ),
        ("odd", OutcomeKind::Failure, "battery flat"),
        ("cut", OutcomeKind::Aborted, "recording did not finish"),
    ] {
        let mut r = protocol_run(id, Some(2.5), None);
        r.metadata.outcome.kind = kind;
        r.metadata.outcome.reason = reason.into();
        runs.push(r);
    }
    let (files, parquet) = write_runs(dir.path(), &runs);
    for dataset in [&files, &parquet] {
        let result = analyze(dataset, &AnalysisOptions::default()).unwrap();
        let a = &result.configurations[0];
        assert_eq!(
            a.failures,
            datasets::FailureCounts {
                time_limit: 2,
                touched_wall: 2,
                gave_up: 1,
                other: 1,
                aborted: 1,
            }
        );
        assert_eq!((a.runs, a.successes), (8, 1));
        assert!((a.success_rate - 1.0 / 8.0).abs() < 1e-15);
        assert_eq!(find(&result.run_metrics, "late").failure, "time limit");
        assert_eq!(find(&result.run_metrics, "ok").failure, "");
        assert_eq!(find(&result.run_metrics, "cut").failure, "");
    }
    let result = analyze(&files, &AnalysisOptions::default()).unwrap();
    let out = dir.path().join("out");
    analysis::write_report(&result, &out).unwrap();
    let csv = std::fs::read_to_string(out.join("configurations.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let row: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    let at = |name: &str| row[header.iter().position(|h| *h == name).unwrap()];
    assert_eq!(
        [
            at("failures_time_limit"),
            at("failures_touched_wall"),
            at("failures_gave_up"),
            at("failures_other"),
            at("aborted")
        ],
        ["2", "2", "1", "1", "1"]
    );
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(
        html.contains("failures: time limit / wall / gave up / other")
            && html.contains("<td>2 / 2 / 1 / 1</td>")
    );
}

#[test]
fn camera_and_odometry_poses_are_never_mixed() {
    use analysis::PoseSource;
    let dir = tempfile::tempdir().unwrap();
    // Cameras: straight, 5.9 m. Odometry: the same run drifting sideways
    // 0.1 m per 0.1 m forward (sqrt(2) longer), between the camera poses.
    let mut both = protocol_run("both", Some(2.5), None);
    for i in 0..60 {
        both.poses.push(Pose {
            t: i as f64 * 0.5 + 0.25,
            robot: 0,
            x: 15.0 - 0.1 * i as f64,
            y: 2.0 + 0.1 * i as f64 / 3.0,
            heading: 0.0,
            origin: PoseOrigin::Odometry,
            quality: None,
        });
    }
    both.poses.sort_by(|a, b| a.t.total_cmp(&b.t));
    let mut odometry_only = both.clone();
    odometry_only.metadata.run_id = "odometry-only".into();
    odometry_only
        .poses
        .retain(|p| p.origin == PoseOrigin::Odometry);
    let camera_only = protocol_run("camera-only", Some(2.5), None);
    let (files, parquet) = write_runs(dir.path(), &[both, odometry_only, camera_only]);
    let odometry_length = 59.0 * (0.1f64.powi(2) + (0.1f64 / 3.0).powi(2)).sqrt();
    for dataset in [&files, &parquet] {
        let tracked = analyze(dataset, &AnalysisOptions::default()).unwrap();
        let b = find(&tracked.run_metrics, "both");
        assert!(
            (b.travelled_distance_m.unwrap() - 5.9).abs() < 1e-9,
            "{b:?}"
        );
        assert_eq!(b.poses, "camera");
        let o = find(&tracked.run_metrics, "odometry-only");
        assert!((o.travelled_distance_m.unwrap() - odometry_length).abs() < 1e-9);
        assert_eq!(o.poses, "odometry (the run has no camera poses)");
        assert_eq!(tracked.pose_origins["camera"], 2);

        let mut options = AnalysisOptions::default();
        options.metrics.poses = PoseSource::Odometry;
        let odometry = analyze(dataset, &options).unwrap();
        let b = find(&odometry.run_metrics, "both");
        assert!((b.travelled_distance_m.unwrap() - odometry_length).abs() < 1e-9);
        assert_eq!(b.poses, "odometry");
        let c = find(&odometry.run_metrics, "camera-only");
        assert_eq!(c.travelled_distance_m, None);
        assert_eq!(c.poses, "none (no odometry poses)");
        assert!(
            c.problems.iter().any(|p| p.contains("no poses")),
            "{:?}",
            c.problems
        );
    }
}
