//! Cameras checked against the trigger box, through the binary: a
//! rehearsed session (`experiment run --simulate`) whose camera loses one
//! frame (`--camera-faults`) reports the miss at that frame, in the run
//! file, the summary and the progress lines, and its poses after the miss
//! are still where the simulated robot was at each pulse (the frames are
//! paired by pulse, not by arrival).

use std::path::{Path, PathBuf};

use datasets::runlog::{self, ReadMode};
use serde_json::Value;

mod common;
use common::{plumelab, s};

/// The camera under the robot's start and the pulse whose frame it loses.
const CAMERA: &str = "cam3";
const DROPPED: u64 = 37;

/// A rehearsal of the shipped example on the lab's six cameras (true
/// calibrations), its robot released at x = 7 m, under cam3 (lens above
/// x = 7.5 m), for 7 s: long enough for the pulses after the drop.
fn session(dir: &Path) -> PathBuf {
    synth::write_capture_manifest(
        &dir.join("cameras"),
        &synth::lab_cameras(),
        10.0,
        0.1,
        |name| format!("/dev/null/{name}"),
    )
    .unwrap();
    std::fs::write(
        dir.join("pump.toml"),
        "points = [[0.0, 0.0], [100.0, 2.0]]\n",
    )
    .unwrap();
    let mut config: toml::Value = toml::from_str(experiment::EXAMPLE_CONFIG).unwrap();
    let set = |config: &mut toml::Value, path: &[&str], value: toml::Value| {
        let (last, parents) = path.split_last().unwrap();
        let table = parents.iter().fold(config, |t, key| &mut t[*key]);
        table
            .as_table_mut()
            .unwrap()
            .insert(last.to_string(), value);
    };
    set(&mut config, &["run", "time_limit_s"], 7.0.into());
    set(&mut config, &["pump", "settle_s"], 0.2.into());
    set(&mut config, &["telemetry", "listen"], "127.0.0.1:0".into());
    config["robot"][0]["address"] = "127.0.0.1:9".into();
    set(
        &mut config,
        &["simulate", "world", "team", "start_x_m"],
        vec![toml::Value::from(7.0), 7.0.into()].into(),
    );
    let path = dir.join("EXPERIMENT.toml");
    std::fs::write(&path, toml::to_string(&config).unwrap()).unwrap();
    path
}

/// `experiment run --simulate --json` with `extra`; its summary and stderr.
fn rehearse(config: &Path, extra: &[&str]) -> (Value, String) {
    let args = [
        &[
            "experiment",
            "run",
            "--simulate",
            "--json",
            "--config",
            s(config),
        ],
        extra,
    ]
    .concat();
    let out = plumelab(&args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "experiment run failed: {stderr}");
    let summary = serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{e}: {stderr}"));
    (summary, stderr)
}

#[test]
fn a_camera_that_lost_a_frame_is_reported_at_it_and_the_later_poses_are_right() {
    let dir = tempfile::tempdir().unwrap();
    let config = session(dir.path());
    let fault = format!("camera={CAMERA},drop-frame={DROPPED}");
    let (summary, stderr) = rehearse(&config, &["--camera-faults", &fault]);
    eprintln!("{summary:#}");

    // The summary: that camera, that frame, and nothing else.
    assert_eq!(
        summary["missed_frames"],
        serde_json::json!([{ "camera": CAMERA, "frame": DROPPED }]),
        "{summary}\n{stderr}"
    );
    // Its frames against the trigger's: one fewer than the other cameras'.
    let frames: Vec<(String, u64)> =
        serde_json::from_value(summary["camera_frames"].clone()).unwrap();
    let of = |name: &str| frames.iter().find(|(c, _)| c == name).unwrap().1;
    assert_eq!(of(CAMERA) + 1, of("cam1"), "{frames:?}");
    assert!(frames.iter().all(|(c, n)| c == CAMERA || *n == of("cam1")));
    assert!(summary["trigger_pulses"].as_u64().unwrap() > DROPPED);
    // The progress line.
    assert!(
        stderr.contains(&format!("camera {CAMERA} missed frame {DROPPED}")),
        "{stderr}"
    );
    // The run file: one device event of the camera, the frame and the
    // trigger's count when it was checked.
    let run = runlog::read_run(summary["run_file"].as_str().unwrap(), ReadMode::Strict)
        .unwrap()
        .run;
    let events: Vec<_> = run
        .device_events
        .iter()
        .filter(|e| e.device == CAMERA)
        .collect();
    assert_eq!(events.len(), 1, "{events:?}");
    let sentence =
        nmea::Sentence::parse(&events[0].sentence, nmea::ChecksumPolicy::Required).unwrap();
    assert_eq!(sentence.name, "FRAME_MISSED");
    assert_eq!(sentence.field::<u64>(0, "frame").unwrap(), DROPPED);
    assert!(sentence.field::<u64>(1, "pulses").unwrap() > DROPPED);
    // The devices are safe.
    assert_eq!(summary["trigger_after"]["safe"], true, "{summary}");
    assert_eq!(summary["pump_after"]["safe"], true, "{summary}");

    // The poses: every pulse but the lost one tracked, each where the
    // simulated robot was at that pulse. The robot moves about 1 cm a
    // pulse (0.106 m/s, 100 ms), so a camera paired one pulse off after
    // the miss would put it a centimetre from where it was.
    let accuracy = &summary["tracked_vs_simulated"];
    let (true_poses, tracked) = (
        accuracy["true_poses"].as_u64().unwrap(),
        accuracy["tracked"].as_u64().unwrap(),
    );
    assert!(true_poses > DROPPED + 10, "{accuracy}");
    // Untracked: the first two pulses (a robot is born after three frames
    // in a row) and the lost one, no camera but cam3 seeing the robot.
    assert_eq!(tracked + 3, true_poses, "{accuracy}");
    let max = accuracy["max_error_m"].as_f64().unwrap();
    assert!(max < 0.005, "{accuracy}");
}

#[test]
fn a_camera_fault_that_cannot_be_read_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let config = session(dir.path());
    for (fault, named) in [
        ("camera=cam3,drop-frame=soon", "drop-frame: 'soon'"),
        ("drop-frame=3", "camera is missing"),
        ("camera=cam3,skip=3", "unknown field 'skip'"),
        (
            "camera=cam9,drop-frame=3",
            "camera 'cam9' is none of the session's cameras",
        ),
    ] {
        let config = s(&config);
        let out = plumelab(&[
            "experiment",
            "run",
            "--simulate",
            "--config",
            config,
            "--camera-faults",
            fault,
        ]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{fault}");
        assert!(stderr.contains(named), "{fault}: {stderr}");
    }
    assert!(!dir.path().join("runs").exists(), "no run started");
}
