//! `plumelab experiment run --simulate` end to end, through real processes:
//! the binary, its device emulators on pseudo-terminals, simulated robots
//! over UDP on localhost and rendered frames through the tracker. A
//! successful run, a run stopped with Ctrl-C (SIGINT), a pump unplugged
//! mid-run, and a recording killed with SIGKILL then recovered.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use datasets::runlog::{self, ReadMode};
use datasets::OutcomeKind;
use serde_json::Value;

mod common;
use common::s;

/// A rehearsal's files: the lab's six cameras (true calibrations), a pump
/// calibration, and `EXPERIMENT.toml` with a straight plume and one robot
/// released `start_m` downwind of the source.
fn fixture(dir: &Path, start_m: f64, time_limit_s: f64) -> PathBuf {
    let cameras = dir.join("cameras");
    synth::write_capture_manifest(&cameras, &synth::lab_cameras(), 10.0, 0.1, |name| {
        format!("/dev/null/{name}")
    })
    .unwrap();
    std::fs::write(
        dir.join("pump.toml"),
        "points = [[0.0, 0.0], [50.0, 1.0], [100.0, 2.1]]\n",
    )
    .unwrap();
    // The shipped example, rehearsal-sized: the robot `start_m` downwind,
    // half a second of settling, loopback addresses.
    let table: toml::Table = toml::from_str(experiment::EXAMPLE_CONFIG).unwrap();
    let mut config = toml::Value::Table(table);
    let x = 1.0 + start_m;
    config["run"]["time_limit_s"] = toml::Value::Float(time_limit_s);
    config["pump"]["settle_s"] = toml::Value::Float(0.5);
    config["telemetry"]["listen"] = toml::Value::String("127.0.0.1:0".into());
    config["robot"][0]["address"] = toml::Value::String("127.0.0.1:9".into());
    config["simulate"]["seed"] = toml::Value::Integer(5);
    config["simulate"]["world"]["team"]["start_x_m"] =
        toml::Value::Array(vec![toml::Value::Float(x), toml::Value::Float(x)]);
    let config = toml::to_string(&config).unwrap();
    let path = dir.join("EXPERIMENT.toml");
    std::fs::write(&path, config).unwrap();
    path
}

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
    let config = fixture(dir.path(), 1.0, 60.0);
    let (summary, stderr) = finish(spawn(&config, &[]));
    eprintln!("{summary:#}");
    assert_eq!(summary["outcome"], "success", "{summary}\n{stderr}");
    let run = check_run(&summary, OutcomeKind::Success);
    assert_eq!(summary["pump_after"]["safe"], true, "{summary}");
    assert_eq!(summary["pump_after"]["state"], "stopped");
    // Poses from the cameras (the tracker), telemetry from the robot, the
    // devices' sentences both ways.
    assert!(run.poses.len() > 20, "{}", run.poses.len());
    assert!(run
        .poses
        .iter()
        .all(|p| p.origin == datasets::PoseOrigin::Camera && p.robot == 1));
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
    let last = run.poses.last().unwrap();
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

#[test]
fn ctrl_c_aborts_the_run_and_leaves_the_devices_safe() {
    let dir = tempfile::tempdir().unwrap();
    let config = fixture(dir.path(), 6.0, 120.0);
    let mut child = spawn(&config, &[]);
    let stderr = child.stderr.take().unwrap();
    let mut lines = BufReader::new(stderr).lines().map_while(Result::ok);
    wait_for(&mut lines, "tracking the robots", Duration::from_secs(60)).expect("the run starts");
    wait_for(&mut lines, "recorded up to", Duration::from_secs(30)).expect("it records");
    std::thread::sleep(Duration::from_millis(1500));
    nix_kill(&child, "INT");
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
    let config = fixture(dir.path(), 6.0, 120.0);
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
    let config = fixture(dir.path(), 6.0, 120.0);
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
    nix_kill(&child, "KILL");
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

/// Sends `signal` (INT, KILL) to the child by its pid.
fn nix_kill(child: &Child, signal: &str) {
    let status = Command::new("kill")
        .args([format!("-{signal}"), child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
}

#[test]
fn a_missing_device_is_named_and_leaves_no_run_file() {
    let dir = tempfile::tempdir().unwrap();
    let config = fixture(dir.path(), 2.0, 30.0);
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
