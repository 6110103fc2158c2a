//! The metrics of the experiments beyond Table 3.1, on small constructed
//! runs whose answers are worked out by hand here (not by the code under
//! test): each robot of a crosswind line by its place (Figure 5.4), a
//! moving source (5.3), obstacles (3.4: grouping, collisions, wall
//! following), annotated runs left out (3.3.3.3), and the odor readings
//! before a robot's release dropped alike from run files and from their
//! Parquet export.

use std::path::Path;

use analysis::{analyze, AnalysisOptions, Annotations, RobotMetrics, RunMetrics};
use datasets::*;

#[path = "common/samples.rs"]
mod samples;

/// A run of `robots` (id, straight path of (t, x, y) poses) in a tunnel
/// with the source at (1, 2), wind along +x, threshold 0.5.
fn run(
    id: &str,
    configuration: &str,
    success: bool,
    end_s: f64,
    robots: &[(u32, &[(f64, f64, f64)])],
) -> Run {
    let mut metadata = samples::metadata(id, configuration, success, end_s);
    metadata.algorithm = "formation".into();
    metadata.robots = robots.iter().map(|r| r.0).collect();
    let mut run = Run::new(metadata);
    for &(robot, poses) in robots {
        for &(t, x, y) in poses {
            run.poses.push(Pose {
                t,
                robot,
                x,
                y,
                heading: 0.0,
                origin: PoseOrigin::Simulation,
                quality: None,
            });
            run.odor.push(OdorReading {
                t,
                robot,
                value: 1.0,
            });
        }
    }
    run.poses
        .sort_by(|a, b| a.t.total_cmp(&b.t).then(a.robot.cmp(&b.robot)));
    run.odor
        .sort_by(|a, b| a.t.total_cmp(&b.t).then(a.robot.cmp(&b.robot)));
    run
}

fn write(dir: &Path, runs: &[Run]) {
    std::fs::create_dir_all(dir).unwrap();
    for r in runs {
        let path = dir.join(format!("{}.mcap", r.metadata.run_id));
        runlog::write_run(path, r, runlog::WriterOptions::default()).unwrap();
    }
}

/// The runs written as run files in `dir/runs` and exported to Parquet in
/// `dir/parquet`, each folder analysed with `options`.
fn both(dir: &Path, runs: &[Run], options: &AnalysisOptions) -> [analysis::Analysis; 2] {
    let files = dir.join("runs");
    write(&files, runs);
    let parquet = dir.join("parquet");
    tables::export_runs(runs.iter(), tables::TableFormat::Parquet, &parquet).unwrap();
    [
        analyze(&files, options).unwrap(),
        analyze(&parquet, options).unwrap(),
    ]
}

fn run_row<'a>(a: &'a analysis::Analysis, id: &str) -> &'a RunMetrics {
    a.run_metrics.iter().find(|r| r.run_id == id).unwrap()
}

fn robot_row<'a>(a: &'a analysis::Analysis, id: &str, robot: u32) -> &'a RobotMetrics {
    a.robot_metrics
        .iter()
        .find(|r| r.run_id == id && r.robot == robot)
        .unwrap()
}

fn close(a: Option<f64>, b: f64) -> bool {
    a.is_some_and(|a| (a - b).abs() < 1e-9)
}

#[test]
fn each_robot_of_a_crosswind_line_has_its_place_and_its_own_distance_overhead() {
    // Three robots 25 cm apart across the wind at x = 15, each straight
    // upwind to x = 1.12; robot 5 on the centre line reaches the source.
    // Ids are not in place order: 3 starts leftmost facing upwind (lowest y).
    let left: &[(f64, f64, f64)] = &[(0.0, 15.0, 1.75), (10.0, 8.0, 1.75), (20.0, 1.12, 1.75)];
    let middle: &[(f64, f64, f64)] = &[(0.0, 15.0, 2.0), (10.0, 8.0, 2.0), (20.0, 1.12, 2.0)];
    let right: &[(f64, f64, f64)] = &[(0.0, 15.0, 2.25), (10.0, 8.0, 2.25), (20.0, 1.12, 2.25)];
    let mut line = run(
        "line",
        "B",
        true,
        20.0,
        &[(7, right), (3, left), (5, middle)],
    );
    line.metadata.parameters.insert(
        "formation_start".into(),
        ParameterValue::Text("middle".into()),
    );
    // A team along the wind (no formation): places from upwind.
    let along = run(
        "along",
        "T",
        true,
        20.0,
        &[
            (0, &[(0.0, 14.0, 2.0), (20.0, 1.12, 2.0)]),
            (1, &[(0.0, 15.0, 2.0), (20.0, 3.0, 2.0)]),
        ],
    );
    let dir = tempfile::tempdir().unwrap();
    for a in both(dir.path(), &[line, along], &AnalysisOptions::default()) {
        // By hand: every robot travelled 13.88 m; the middle one's d_u is
        // its 14 m start distance (it reached the source), a side one's is
        // |(15, 1.75) - (1, 2)| - |(1.12, 1.75) - (1, 2)|.
        let side_du =
            (14.0f64.powi(2) + 0.25f64.powi(2)).sqrt() - (0.12f64.powi(2) + 0.25f64.powi(2)).sqrt();
        for (robot, place, index, result, d_u, left_m) in [
            (3, "left", 0, false, side_du, 0.25),
            (5, "middle", 1, true, 14.0, 0.0),
            (7, "right", 2, false, side_du, -0.25),
        ] {
            let r = robot_row(&a, "line", robot);
            assert_eq!(
                (r.place.as_str(), r.place_index, r.result),
                (place, Some(index), result),
                "robot {robot}"
            );
            assert_eq!(r.formation_start.as_deref(), Some("middle"));
            assert!(close(r.travelled_distance_m, 13.88), "robot {robot}");
            assert!(
                close(r.upwind_distance_m, d_u),
                "robot {robot}: {:?}",
                r.upwind_distance_m
            );
            assert!(close(r.distance_overhead, 13.88 / d_u), "robot {robot}");
            assert!(close(r.start_left_m, left_m), "robot {robot}");
        }
        // The run's row is its result robot's.
        let run = run_row(&a, "line");
        assert_eq!(run.robot, Some(5));
        assert!(close(run.distance_overhead, 13.88 / 14.0));
        // Along the wind: robot 0 started nearest the source.
        let first = robot_row(&a, "along", 0);
        let second = robot_row(&a, "along", 1);
        assert_eq!(
            (first.place.as_str(), second.place.as_str()),
            ("1 of 2", "2 of 2")
        );
        assert!(first.result && !second.result);
        // Robot 1: 12 m travelled, from 14 m to 2 m off the source.
        assert!(close(second.distance_overhead, 12.0 / 12.0));
        assert!(close(first.distance_overhead, 12.88 / 13.0));
    }
}

#[test]
fn a_moving_sources_upwind_distance_ends_where_the_source_was_at_arrival() {
    // The source sweeps 0.92 m across the wind at 1 cm/s, first towards
    // +y: 46 s after the release it is at the end of its stroke, y = 2.46.
    // The robot drives straight from (15, 2) to (1.12, 2.46) in 46 s.
    let mut moving = run(
        "moving",
        "M",
        true,
        46.0,
        &[(
            0,
            &[(0.0, 15.0, 2.0), (23.0, 8.06, 2.23), (46.0, 1.12, 2.46)],
        )],
    );
    moving.metadata.source_motion = Some(SourceMotion {
        crosswind_m: 0.92,
        speed_m_s: 0.01,
    });
    // Failing after 92 s, back at the middle of the stroke (y = 2): its
    // end term is |(8, 2) - (1, 2)| = 7 m.
    let mut short = run(
        "short",
        "M",
        false,
        92.0,
        &[(0, &[(0.0, 15.0, 2.0), (92.0, 8.0, 2.0)])],
    );
    short.metadata.source_motion = moving.metadata.source_motion;
    let dir = tempfile::tempdir().unwrap();
    for a in both(dir.path(), &[moving, short], &AnalysisOptions::default()) {
        let m = run_row(&a, "moving");
        let d_t = (13.88f64.powi(2) + 0.46f64.powi(2)).sqrt();
        let d_u = (14.0f64.powi(2) + 0.46f64.powi(2)).sqrt();
        assert!(
            close(m.source_y_at_end_m, 2.46),
            "{:?}",
            m.source_y_at_end_m
        );
        assert!(close(m.travelled_distance_m, d_t));
        assert!(close(m.upwind_distance_m, d_u), "{:?}", m.upwind_distance_m);
        assert!(close(m.distance_overhead, d_t / d_u));
        let s = run_row(&a, "short");
        assert!(close(s.source_y_at_end_m, 2.0));
        assert!(close(s.upwind_distance_m, 14.0 - 7.0));
    }
}

#[test]
fn obstacle_runs_group_by_their_obstacles_and_count_collisions_and_wall_following() {
    let post = Obstacle::Cylinder {
        x_m: 5.0,
        y_m: 2.0,
        radius_m: 0.25,
        height: ObstacleHeight::Tall,
    };
    let path: &[(f64, f64, f64)] = &[(0.0, 15.0, 2.0), (40.0, 1.12, 2.0)];
    let mut with = run("with", "A", true, 40.0, &[(0, path)]);
    with.metadata.obstacles = vec![post];
    // surge from 0; wall following 10-15 s with a collision at 12 s (an
    // event, not an end of following); again from 30 s to the run's end
    // at 40 s: 5 + 10 = 15 s, 1 collision.
    for (t, b) in [
        (0.0, "surge"),
        (10.0, "wall-following"),
        (12.0, "collision"),
        (15.0, "surge"),
        (30.0, "wall-following"),
    ] {
        with.behaviour.push(BehaviourChange {
            t,
            robot: 0,
            behaviour: b.into(),
            reason: "test".into(),
        });
    }
    let mut failed = run(
        "failed",
        "B",
        false,
        40.0,
        &[(0, &[(0.0, 15.0, 2.0), (40.0, 5.5, 2.0)])],
    );
    failed.metadata.obstacles = vec![post];
    for (t, b) in [(0.0, "surge"), (20.0, "collision"), (21.0, "collision")] {
        failed.behaviour.push(BehaviourChange {
            t,
            robot: 0,
            behaviour: b.into(),
            reason: "test".into(),
        });
    }
    let plain = run("plain", "C", true, 40.0, &[(0, path)]);
    let options = AnalysisOptions {
        group_by: Some("obstacles".into()),
        ..Default::default()
    };
    let dir = tempfile::tempdir().unwrap();
    for a in both(dir.path(), &[with, failed, plain], &options) {
        let groups: Vec<(&str, usize, usize)> = a
            .configurations
            .iter()
            .map(|c| (c.configuration.as_str(), c.runs, c.successes))
            .collect();
        assert!(
            groups.contains(&("cylinder r 0.25 at (5, 2) tall", 2, 1)),
            "{groups:?}"
        );
        assert!(groups.contains(&("none", 1, 1)), "{groups:?}");
        let w = run_row(&a, "with");
        assert_eq!(
            (w.collisions, w.obstacles.as_str()),
            (Some(1), "cylinder r 0.25 at (5, 2) tall")
        );
        assert!(close(w.wall_following_s, 15.0), "{:?}", w.wall_following_s);
        let f = run_row(&a, "failed");
        assert_eq!(f.collisions, Some(2));
        assert!(close(f.wall_following_s, 0.0));
        // No behaviour recorded: unknown, not zero.
        let p = run_row(&a, "plain");
        assert_eq!(
            (p.collisions, p.wall_following_s, p.obstacles.as_str()),
            (None, None, "none")
        );
    }
}

#[test]
fn annotated_runs_are_left_out_and_listed() {
    let path: &[(f64, f64, f64)] = &[(0.0, 15.0, 2.0), (40.0, 1.12, 2.0)];
    let runs: Vec<Run> = ["r1", "r2", "r3"]
        .iter()
        .map(|id| run(id, "A", true, 40.0, &[(0, path)]))
        .collect();
    let text = "# wind misread in front of the source\nrun_id,reason\nr2,\"wind sensor misread, turbulence at the source\"\nnot-a-run,typo\n";
    let annotations = Annotations::parse(text, Path::new("notes.csv")).unwrap();
    let options = AnalysisOptions {
        annotations: Some(annotations),
        ..Default::default()
    };
    let dir = tempfile::tempdir().unwrap();
    for a in both(dir.path(), &runs, &options) {
        assert_eq!(a.runs, 2);
        assert!(a.run_metrics.iter().all(|r| r.run_id != "r2"));
        assert_eq!(a.left_out.len(), 1);
        assert_eq!(a.left_out[0].run_id, "r2");
        assert_eq!(
            a.left_out[0].reason,
            "wind sensor misread, turbulence at the source"
        );
        assert_eq!(a.annotations_unmatched, ["not-a-run"]);
        assert_eq!(a.configurations[0].runs, 2);
    }
    // The report says how many and which.
    let [a, _] = both(&dir.path().join("again"), &runs, &options);
    let out = dir.path().join("report");
    analysis::write_report(&a, &out).unwrap();
    let page = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(page.contains("1 run(s) left out"), "{page}");
    assert!(page.contains("r2") && page.contains("not-a-run"));
    let csv = std::fs::read_to_string(out.join("left-out.csv")).unwrap();
    assert_eq!(
        csv,
        "run_id,reason\nr2,\"wind sensor misread, turbulence at the source\"\n"
    );
}

#[test]
fn a_bad_annotations_file_is_refused_with_its_line() {
    let origin = Path::new("notes.csv");
    let error = |text: &str| Annotations::parse(text, origin).unwrap_err().to_string();
    assert_eq!(
        error("run,why\n"),
        "notes.csv:1: the header must be 'run_id,reason', got 'run,why'"
    );
    assert_eq!(
        error("run_id,reason\n\nr1,\n"),
        "notes.csv:3: 'r1': the reason is empty"
    );
    assert_eq!(
        error("run_id,reason\nr1,a\n# c\nr1,b\n"),
        "notes.csv:4: run 'r1' is listed twice (first on line 2)"
    );
    assert_eq!(
        error("run_id,reason\n,why\n"),
        "notes.csv:2: no run id before the comma"
    );
    assert!(error("run_id,reason\nr1,\"open\n").starts_with("notes.csv:2: the quoted reason"));
    assert!(error("# only a comment\n").starts_with("notes.csv:1: no header"));
    let missing = Annotations::read(Path::new("/nonexistent/notes.csv"))
        .unwrap_err()
        .to_string();
    assert!(
        missing.starts_with("cannot read /nonexistent/notes.csv"),
        "{missing}"
    );
}

#[test]
fn odor_before_the_release_is_dropped_from_run_files_and_parquet_alike() {
    // Poses from 5 s; odor from 0 s: the five readings at 0..4 s (fresh
    // air before the release, all above the threshold) are dropped, then
    // of the readings at 5..14 s, three of ten are above it: 0.3.
    let mut r = run("late", "A", true, 14.0, &[]);
    r.metadata.robots = vec![0];
    for i in 0..15 {
        let t = i as f64;
        if i >= 5 {
            let x = 15.0 - (i - 5) as f64;
            r.poses.push(Pose {
                t,
                robot: 0,
                x,
                y: 2.0,
                heading: 0.0,
                origin: PoseOrigin::Simulation,
                quality: None,
            });
        }
        let above = i < 5 || [6, 9, 12].contains(&i);
        r.odor.push(OdorReading {
            t,
            robot: 0,
            value: if above { 1.0 } else { 0.0 },
        });
    }
    let dir = tempfile::tempdir().unwrap();
    let [files, parquet] = both(dir.path(), &[r], &AnalysisOptions::default());
    assert!(
        close(run_row(&files, "late").ratio_in_plume, 0.3),
        "{:?}",
        run_row(&files, "late").ratio_in_plume
    );
    assert!(
        close(run_row(&parquet, "late").ratio_in_plume, 0.3),
        "{:?}",
        run_row(&parquet, "late").ratio_in_plume
    );
    // Cut into batches of 4 rows, the same.
    let small = AnalysisOptions {
        batch_rows: 4,
        ..Default::default()
    };
    let batched = analyze(&dir.path().join("parquet"), &small).unwrap();
    assert!(close(run_row(&batched, "late").ratio_in_plume, 0.3));
}
