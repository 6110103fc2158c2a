//! `plumelab experiment run --simulate` end to end, through real processes:
//! the binary, its device emulators on pseudo-terminals, simulated robots
//! over UDP on localhost and rendered frames through the tracker. A
//! successful run (its fresh-air baseline, the threshold the simulated
//! robot took, the wind that blew, the robot's odometry), a run out of
//! its time limit, a run stopped with Ctrl-C (SIGINT), a pump unplugged
//! mid-run, a recording killed with SIGKILL then recovered, and the
//! sessions the arena frame refuses.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use datasets::runlog::{self, ReadMode};
use datasets::OutcomeKind;
use serde_json::Value;

mod common;
use common::{rehearsal_fixture, s, send_signal};

fn spawn(config: &Path, extra: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_plumelab"))
        .args([
            "experiment",
            "run",
            "--config",
            s(config),
            "--simulate",
            "--json",
        ])
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("plumelab runs")
}

/// Waits for the child; its JSON summary and its stderr.
fn finish(child: Child) -> (Value, String) {
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "experiment run failed: {stderr}");
    (
        serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{e}: {stderr}")),
        stderr,
    )
}

/// Reads stderr lines until one contains `what` (or the child ends).
fn wait_for(
    lines: &mut impl Iterator<Item = String>,
    what: &str,
    limit: Duration,
) -> Option<String> {
    let started = Instant::now();
    for line in lines {
        if line.contains(what) {
            return Some(line);
        }
        if started.elapsed() > limit {
            break;
        }
    }
    None
}

/// The run file: valid, finished, with the expected outcome.
fn check_run(summary: &Value, outcome: OutcomeKind) -> datasets::Run {
    let path = summary["run_file"].as_str().unwrap();
    let file = runlog::read_run(path, ReadMode::Strict).unwrap();
    assert!(file.finished && file.damage.is_none(), "{path}");
    let run = file.run;
    assert_eq!(
        run.metadata.outcome.kind, outcome,
        "{:?}",
        run.metadata.outcome
    );
    let findings = datasets::inspect::validate_run(&run, Path::new(path), Default::default());
    let errors: Vec<_> = findings
        .iter()
        .filter(|f| f.severity == datasets::inspect::Severity::Error)
        .collect();
    assert!(errors.is_empty(), "{errors:?}");
    assert_eq!(summary["trigger_after"]["safe"], true, "{summary}");
    run
}

#[test]
fn a_rehearsed_run_reaches_the_source_with_everything_recorded() {
    let dir = tempfile::tempdir().unwrap();
    let config = rehearsal_fixture(dir.path(), 1.0, Some(60.0));
    let (summary, stderr) = finish(spawn(&config, &[]));
    eprintln!("{summary:#}");
    assert_eq!(summary["outcome"], "success", "{summary}\n{stderr}");
    let run = check_run(&summary, OutcomeKind::Success);
    assert_eq!(summary["pump_after"]["safe"], true, "{summary}");
    assert_eq!(summary["pump_after"]["state"], "stopped");
    // Poses from the cameras (the tracker) and the robot's odometry,
    // telemetry from the robot, the devices' sentences both ways.
    let (camera, odometry): (Vec<_>, Vec<_>) = run
        .poses
        .iter()
        .partition(|p| p.origin == datasets::PoseOrigin::Camera);
    assert!(camera.len() > 20, "{}", camera.len());
    assert!(run.poses.iter().all(|p| p.robot == 1));
    check_odometry(&camera, &odometry);
    check_baseline(&run, &summary);
    check_ratio_in_plume(&run, &summary);
    // The wind that blew: the session's, towards +x.
    assert_eq!(
        (run.metadata.wind.speed_m_s, run.metadata.wind.direction_rad),
        (1.0, 0.0)
    );
    assert!(run.odor.len() > 100);
    assert!(!run.wind.is_empty() && !run.behaviour.is_empty());
    for (device, command) in [
        ("pump", "SPEED"),
        ("trigger-box", "ENABLE"),
        ("trigger-box", "DISABLE"),
    ] {
        assert!(
            run.device_events
                .iter()
                .any(|e| e.device.contains(device.split('-').next().unwrap())
                    && e.sentence.contains(command)),
            "no {device} {command} in {:?}",
            run.device_events
                .iter()
                .map(|e| &e.sentence)
                .collect::<Vec<_>>()
        );
    }
    // The tracked robot ends at the target area, and its distance overhead
    // is that of a casting run (at least the straight line's).
    let last = camera.last().unwrap();
    assert!(
        (last.x - 1.0).hypot(last.y - 2.0) < 0.12 + 0.06 + 0.05,
        "{last:?}"
    );
    let d_o = summary["distance_overhead"].as_f64().unwrap();
    assert!((0.8..4.0).contains(&d_o), "{d_o}");
    assert!(summary["frames"].as_u64().unwrap() > 20);
    // On localhost nothing is lost or garbled.
    assert_eq!(
        (
            summary["telemetry_lost"].as_u64(),
            summary["telemetry_rejected"].as_u64()
        ),
        (Some(0), Some(0))
    );
}

/// The robot's odometry: poses of origin `odometry` (about 10 Hz, the
/// rehearsal's rate) where the cameras saw the robot, within the tracker's
/// accuracy (the simulated odometry is the true pose).
fn check_odometry(camera: &[&datasets::Pose], odometry: &[&datasets::Pose]) {
    assert!(
        odometry
            .iter()
            .all(|p| p.origin == datasets::PoseOrigin::Odometry),
        "{odometry:?}"
    );
    let span = camera.last().unwrap().t - camera[0].t;
    assert!(
        odometry.len() as f64 > 5.0 * span,
        "{} odometry poses over {span} s",
        odometry.len()
    );
    for o in odometry {
        let nearest = camera
            .iter()
            .min_by(|a, b| (a.t - o.t).abs().total_cmp(&(b.t - o.t).abs()))
            .unwrap();
        if (nearest.t - o.t).abs() < 0.05 {
            // At most 10.6 cm/s times the camera interval plus the tracker's error.
            let apart = (nearest.x - o.x).hypot(nearest.y - o.y);
            assert!(apart < 0.08, "{o:?} vs {nearest:?}");
        }
    }
}

/// Ratio in plume: the share of the robot's readings from its release on
/// (recounted here against its recorded threshold) is above 0 for a robot
/// that found the source, and `plumelab analyze` reports that share, from
/// the recorded threshold.
fn check_ratio_in_plume(run: &datasets::Run, summary: &Value) {
    let b = &run.metadata.odor_baselines[0];
    let released = run.poses.iter().map(|p| p.t).fold(f64::INFINITY, f64::min);
    let searched: Vec<f64> = run
        .odor
        .iter()
        .filter(|o| o.t >= released)
        .map(|o| o.value)
        .collect();
    let ratio =
        searched.iter().filter(|&&v| v > b.threshold).count() as f64 / searched.len() as f64;
    assert!(ratio > 0.0, "no reading above {b:?}");
    let file = summary["run_file"].as_str().unwrap();
    let out = tempfile::tempdir().unwrap();
    let analyzed = Command::new(env!("CARGO_BIN_EXE_plumelab"))
        .args([
            "analyze",
            Path::new(file).parent().unwrap().to_str().unwrap(),
            "--out",
        ])
        .arg(out.path())
        .output()
        .unwrap();
    assert!(
        analyzed.status.success(),
        "{}",
        String::from_utf8_lossy(&analyzed.stderr)
    );
    let runs = common::runs_csv(&out.path().join("runs.csv"));
    let row = runs.values().next().unwrap();
    let reported: f64 = row["ratio_in_plume"].parse().unwrap();
    assert!((reported - ratio).abs() < 1e-9, "{reported} vs {ratio}");
    assert_eq!(row["threshold_source"], "recorded");
    // The report's trajectories say the wind the run recorded: towards +x.
    let figures: Vec<String> = walk(out.path())
        .into_iter()
        .filter(|p| p.extension().is_some_and(|e| e == "svg"))
        .map(|p| std::fs::read_to_string(p).unwrap())
        .collect();
    assert!(
        figures.iter().any(|f| f.contains("wind towards +x")),
        "no figure labels the wind towards +x"
    );
    assert!(!figures.iter().any(|f| f.contains("towards x = 0")));
}

/// Every file below `dir`.
fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            files.extend(walk(&path));
        } else {
            files.push(path);
        }
    }
    files
}

/// The fresh-air baseline: one per robot, from the odor readings it sent
/// before its release (recounted here from the odor stream), the
/// threshold by the example's rule (baseline + 100 units), and the
/// simulated robot took exactly that threshold.
fn check_baseline(run: &datasets::Run, summary: &Value) {
    let baselines = &run.metadata.odor_baselines;
    assert_eq!(baselines.len(), 1, "{baselines:?}");
    let b = &baselines[0];
    assert_eq!(b.robot, 1);
    // The example's rule, the thesis's: 100 units above fresh air.
    assert_eq!(b.rule, datasets::ThresholdRule::Delta(100.0));
    let released = run.poses.iter().map(|p| p.t).fold(f64::INFINITY, f64::min);
    let fresh: Vec<f64> = run
        .odor
        .iter()
        .filter(|o| o.t < released)
        .map(|o| o.value)
        .collect();
    assert_eq!(b.samples as usize, fresh.len(), "{b:?}");
    assert!(fresh.len() > 10, "{}", fresh.len());
    let mean = fresh.iter().sum::<f64>() / fresh.len() as f64;
    assert!(
        (b.mean - mean).abs() <= 1e-9 * mean.abs().max(1.0),
        "{b:?} {mean}"
    );
    assert!((b.threshold - (b.mean + 100.0)).abs() < 1e-9, "{b:?}");
    let told = &summary["simulated_robots_told"];
    assert_eq!(told[0][0], 1, "{summary}");
    assert_eq!(told[0][1].as_f64(), Some(b.threshold), "{summary}");
    assert_eq!(told.as_array().map(Vec::len), Some(1), "{summary}");
}

#[test]
fn a_run_out_of_its_time_limit_fails_for_that_reason() {
    let dir = tempfile::tempdir().unwrap();
    let config = rehearsal_fixture(dir.path(), 6.0, Some(2.0));
    let (summary, stderr) = finish(spawn(&config, &[]));
    assert_eq!(summary["outcome"], "failure", "{summary}\n{stderr}");
    assert_eq!(summary["reason"], "time limit", "{summary}");
    let run = check_run(&summary, OutcomeKind::Failure);
    assert_eq!(run.metadata.outcome.reason, "time limit");
}

/// `EXPERIMENT.toml` with one field of the fixture's changed.
fn refused(change: impl FnOnce(&mut toml::Value)) -> String {
    let dir = tempfile::tempdir().unwrap();
    let path = rehearsal_fixture(dir.path(), 2.0, None);
    let mut config: toml::Value =
        toml::Value::Table(toml::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap());
    change(&mut config);
    std::fs::write(&path, toml::to_string(&config).unwrap()).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_plumelab"))
        .args(["experiment", "run", "--config", s(&path), "--simulate"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(!dir.path().join("runs").exists(), "a refused session ran");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn a_wind_that_is_not_the_frames_is_refused_naming_the_field() {
    // The old example's wind, "towards x = 0".
    let stderr = refused(|c| c["wind"]["direction_rad"] = std::f64::consts::PI.into());
    assert!(stderr.contains("wind.direction_rad is 3.14159"), "{stderr}");
    assert!(stderr.contains("towards +x"), "{stderr}");
}

#[test]
fn a_source_off_the_arena_is_refused_naming_the_fields() {
    // Its disc reaches past the inlet end.
    let stderr = refused(|c| c["source"]["x_m"] = 0.05.into());
    assert!(
        stderr.contains("source.x_m, source.y_m: the source (0.05, 2)"),
        "{stderr}"
    );
    assert!(stderr.contains("arena.length_m"), "{stderr}");
}

#[test]
fn robots_released_upwind_of_the_source_are_refused_naming_the_field() {
    let stderr = refused(|c| {
        c["simulate"]["world"]["team"]["start_x_m"] =
            toml::Value::Array(vec![0.5.into(), 0.5.into()])
    });
    assert!(
        stderr.contains("simulate.world.team.start_x_m = 0.5 is not downwind of the source's disc (source.x_m = 1,"),
        "{stderr}"
    );
}

#[test]
fn ctrl_c_aborts_the_run_and_leaves_the_devices_safe() {
    let dir = tempfile::tempdir().unwrap();
    let config = rehearsal_fixture(dir.path(), 6.0, Some(120.0));
    let mut child = spawn(&config, &[]);
    let stderr = child.stderr.take().unwrap();
    let mut lines = BufReader::new(stderr).lines().map_while(Result::ok);
    wait_for(&mut lines, "tracking the robots", Duration::from_secs(60)).expect("the run starts");
    wait_for(&mut lines, "recorded up to", Duration::from_secs(30)).expect("it records");
    std::thread::sleep(Duration::from_millis(1500));
    send_signal(&child, "INT");
    let rest: Vec<String> = lines.collect();
    let (summary, _) = finish(child);
    assert_eq!(summary["outcome"], "aborted", "{summary}\n{rest:?}");
    assert!(summary["reason"].as_str().unwrap().contains("Ctrl-C"));
    check_run(&summary, OutcomeKind::Aborted);
    assert_eq!(summary["pump_after"]["state"], "stopped", "{summary}");
}

#[test]
fn an_unplugged_pump_ends_the_run_as_a_device_fault_with_the_trigger_disabled() {
    let dir = tempfile::tempdir().unwrap();
    let config = rehearsal_fixture(dir.path(), 6.0, Some(120.0));
    // Setting the flow and its check take a few commands, then one status
    // poll a second: the pump goes after about 5 s of the run.
    let child = spawn(&config, &["--pump-faults", "unplug-after=8"]);
    let (summary, stderr) = finish(child);
    assert_eq!(summary["outcome"], "aborted", "{summary}\n{stderr}");
    let reason = summary["reason"].as_str().unwrap();
    assert!(reason.contains("pump"), "{reason}");
    check_run(&summary, OutcomeKind::Aborted);
    assert!(summary["pump_after"]["state"]
        .as_str()
        .unwrap()
        .contains("cannot be read"));
}

#[test]
fn a_recording_killed_with_sigkill_is_recovered_but_for_the_last_second() {
    let dir = tempfile::tempdir().unwrap();
    let config = rehearsal_fixture(dir.path(), 6.0, Some(120.0));
    let mut child = spawn(&config, &[]);
    let stderr = child.stderr.take().unwrap();
    let mut lines = BufReader::new(stderr).lines().map_while(Result::ok);
    wait_for(&mut lines, "tracking the robots", Duration::from_secs(60)).expect("the run starts");
    // Let it record a few seconds, then kill it without warning, a moment
    // after a flush it reported.
    let mut flushed = None;
    let started = Instant::now();
    while started.elapsed() < Duration::from_secs(4) {
        flushed = wait_for(&mut lines, "recorded up to", Duration::from_secs(10)).or(flushed);
    }
    let flushed = flushed.expect("it reports flushes");
    send_signal(&child, "KILL");
    let _ = child.wait();
    let flushed_t: f64 = flushed
        .split("t = ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|v| v.parse().ok())
        .unwrap();
    let run_file = std::fs::read_dir(dir.path().join("runs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|e| e == "mcap"))
        .unwrap();
    let recovered = dir.path().join("recovered.mcap");
    let out = Command::new(env!("CARGO_BIN_EXE_plumelab"))
        .args(["datasets", "recover", s(&run_file), s(&recovered), "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let run = runlog::read_run(&recovered, ReadMode::Strict).unwrap().run;
    let last_pose = run.poses.last().map_or(0.0, |p| p.t);
    let last_odor = run.odor.last().map_or(0.0, |o| o.t);
    // Everything up to the reported flush is there, and the flush before
    // the kill was less than a second before it.
    assert!(
        last_pose >= flushed_t - 0.15 && last_odor >= flushed_t - 0.15,
        "{last_pose} {last_odor} < {flushed_t}"
    );
    assert!(run.poses.len() > 10 && run.device_events.len() > 4);
}

#[test]
fn a_missing_device_is_named_and_leaves_no_run_file() {
    let dir = tempfile::tempdir().unwrap();
    let config = rehearsal_fixture(dir.path(), 2.0, None);
    // Not rehearsed: the configured ports (/dev/ttyACM0 ...) do not exist here.
    let out = Command::new(env!("CARGO_BIN_EXE_plumelab"))
        .args(["experiment", "run", "--config", s(&config)])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("trigger box on /dev/ttyACM0"), "{stderr}");
    let runs = dir.path().join("runs");
    let left: Vec<_> = std::fs::read_dir(&runs)
        .map(|d| d.filter_map(Result::ok).collect())
        .unwrap_or_default();
    assert!(left.is_empty(), "{left:?}");
}

/// A rehearsal with an obstacle in its simulated world (a post beside the
/// plume, Braitenberg avoidance on the robot's infrared ring): the run
/// is recorded whole, its metadata saying where the obstacle stood.
#[test]
fn a_rehearsed_run_with_an_obstacle_records_it() {
    let dir = tempfile::tempdir().unwrap();
    let path = rehearsal_fixture(dir.path(), 1.0, Some(60.0));
    let mut config: toml::Value = toml::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let post: toml::Value = toml::from_str(
        r#"shape = "cylinder"
x_m = 1.5
y_m = 2.3
radius_m = 0.08
height = "tall""#,
    )
    .unwrap();
    let world = config["simulate"]["world"].as_table_mut().unwrap();
    world.insert("obstacles".into(), toml::Value::Array(vec![post]));
    world.insert(
        "obstacle_handling".into(),
        toml::Value::String("braitenberg".into()),
    );
    world.insert(
        "robot".into(),
        toml::from_str("kind = \"khepera3\"").unwrap(),
    );
    std::fs::write(&path, toml::to_string(&config).unwrap()).unwrap();
    let (summary, stderr) = finish(spawn(&path, &[]));
    let outcome = match summary["outcome"].as_str() {
        Some("success") => OutcomeKind::Success,
        _ => OutcomeKind::Failure,
    };
    let run = check_run(&summary, outcome);
    assert_eq!(
        run.metadata.obstacles,
        vec![datasets::Obstacle::Cylinder {
            x_m: 1.5,
            y_m: 2.3,
            radius_m: 0.08,
            height: datasets::ObstacleHeight::Tall,
        }],
        "{summary}\n{stderr}"
    );
    assert!(!run.poses.is_empty(), "{summary}");
}
