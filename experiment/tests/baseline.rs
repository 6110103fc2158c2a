//! The fresh-air baseline of a session against the device emulators and a
//! robot played by the test over UDP: the threshold the robot is told and
//! the run records follow from the readings it sent (recounted here), and a
//! robot that sends nothing stops the session, naming it.

use std::net::UdpSocket;
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use datasets::runlog::{self, ReadMode};
use datasets::{OutcomeKind, ThresholdRule};
use devices::{Applied, EmulatedDevice, Emulator, Faults};
use experiment::{
    run_experiment, CameraRig, ExperimentConfig, ExperimentError, Rig, RobotSentence,
    TelemetryListener, EXAMPLE_CONFIG,
};
use tracker::FrameOutput;

/// Cameras that start and deliver nothing: the run ends as a camera fault
/// right after the baseline, pump and trigger.
struct NoCameras;

impl CameraRig for NoCameras {
    fn start(&mut self, _timeout: Duration) -> Result<(), String> {
        Ok(())
    }
    fn triggered(&mut self, _interval: Duration) {}
    fn next_frame(&mut self) -> Option<FrameOutput> {
        None
    }
    fn names(&self) -> Vec<String> {
        Vec::new()
    }
}

/// The shipped example with a half-second baseline by `rule`, no settling,
/// its files in `dir`.
fn config(dir: &Path, rule: &str) -> ExperimentConfig {
    std::fs::write(
        dir.join("pump.toml"),
        "points = [[0.0, 0.0], [50.0, 1.0], [100.0, 2.1]]\n",
    )
    .unwrap();
    let text = EXAMPLE_CONFIG
        .replace("duration_s = 10.0", "duration_s = 0.5")
        .replace("rule = { delta = 100.0 }", &format!("rule = {rule}"))
        .replace("settle_s = 2.0", "settle_s = 0.0");
    ExperimentConfig::parse(&text, &dir.join("EXPERIMENT.toml")).unwrap()
}

/// The emulated devices and `robot` at robot 1's address.
fn rig(robot: &UdpSocket) -> (Rig, Emulator, Emulator) {
    let trigger = Emulator::spawn(EmulatedDevice::TriggerBox, Faults::default()).unwrap();
    let pump = Emulator::spawn(EmulatedDevice::Pump, Faults::default()).unwrap();
    let rig = Rig {
        trigger_port: trigger.path().display().to_string(),
        pump_port: pump.path().display().to_string(),
        cameras: Box::new(NoCameras),
        robots: vec![(1, robot.local_addr().unwrap())],
        telemetry: TelemetryListener::bind("127.0.0.1:0".parse().unwrap()).unwrap(),
        hardware: "test".into(),
    };
    (rig, trigger, pump)
}

#[test]
fn the_threshold_the_robot_is_told_follows_from_its_fresh_air_readings() {
    let dir = tempfile::tempdir().unwrap();
    let config = config(dir.path(), "{ sd = 2.0 }");
    let robot = UdpSocket::bind("127.0.0.1:0").unwrap();
    robot.set_nonblocking(true).unwrap();
    let (rig, trigger, pump) = rig(&robot);
    let to = rig.telemetry.address().unwrap();
    // The robot: fresh-air readings 40, 60, 40, ... until told its
    // threshold, which it hands back.
    let player = std::thread::spawn(move || {
        let started = Instant::now();
        let mut buf = [0u8; 512];
        for seq in 1u64.. {
            if let Ok(n) = robot.recv(&mut buf) {
                return Some(String::from_utf8_lossy(&buf[..n]).into_owned());
            }
            if started.elapsed() > Duration::from_secs(30) {
                return None;
            }
            let value = if seq % 2 == 1 { 40.0 } else { 60.0 };
            let s = RobotSentence::Odor {
                robot: 1,
                seq,
                value,
            };
            let _ = robot.send_to(s.encode().as_bytes(), to);
            std::thread::sleep(Duration::from_millis(10));
        }
        None
    });
    let summary = run_experiment(&config, rig, &AtomicBool::new(false), &mut |_| {}).unwrap();
    let told = player
        .join()
        .unwrap()
        .expect("the robot was told its threshold");
    let _ = (trigger.stop(), pump.stop());
    assert_eq!(summary.outcome, "aborted", "{summary:?}");

    let run = runlog::read_run(&summary.run_file, ReadMode::Strict)
        .unwrap()
        .run;
    // Every reading the robot sent before it was told is in the odor
    // stream; the baseline is theirs (mean and sample sd recounted).
    let fresh: Vec<f64> = run.odor.iter().map(|o| o.value).collect();
    let b = &run.metadata.odor_baselines[..];
    assert_eq!(b.len(), 1, "{b:?}");
    let b = &b[0];
    assert_eq!((b.robot, b.rule), (1, ThresholdRule::Sd(2.0)));
    assert_eq!(b.samples as usize, fresh.len());
    assert!(fresh.len() >= 10, "{}", fresh.len());
    let n = fresh.len() as f64;
    let mean = fresh.iter().sum::<f64>() / n;
    let sd = (fresh.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    assert!(
        (b.mean - mean).abs() < 1e-9 && (b.sd - sd).abs() < 1e-9,
        "{b:?}"
    );
    // About 50 +- 10 (alternating 40 and 60).
    assert!(
        (b.mean - 50.0).abs() < 1.5 && (b.sd - 10.0).abs() < 0.6,
        "{b:?}"
    );
    assert!((b.threshold - (mean + 2.0 * sd)).abs() < 1e-9);
    assert_eq!(summary.baselines, run.metadata.odor_baselines);
    // The sentence of experiment/PROTOCOL.md, with the recorded threshold.
    let s = nmea::Sentence::parse(told.trim_end(), nmea::ChecksumPolicy::Required).unwrap();
    assert_eq!(s.name, "THRESHOLD");
    assert_eq!(s.field::<u32>(0, "robot").unwrap(), 1);
    assert_eq!(s.field::<f64>(1, "threshold").unwrap(), b.threshold);
}

#[test]
fn a_robot_silent_during_the_baseline_stops_the_session_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let config = config(dir.path(), "{ delta = 30.0 }");
    let robot = UdpSocket::bind("127.0.0.1:0").unwrap();
    let (rig, trigger, pump) = rig(&robot);
    let err = run_experiment(&config, rig, &AtomicBool::new(false), &mut |_| {}).unwrap_err();
    let pump_log = pump.stop();
    let _ = trigger.stop();
    let ExperimentError::NoBaseline {
        robots, run_file, ..
    } = &err
    else {
        panic!("{err}");
    };
    assert_eq!(robots, &[1]);
    assert!(err.to_string().contains("robot(s) [1]"), "{err}");
    // The run file says why; the pump never ran.
    let file = runlog::read_run(run_file, ReadMode::Strict).unwrap();
    assert!(file.finished);
    let outcome = &file.run.metadata.outcome;
    assert_eq!(outcome.kind, OutcomeKind::Aborted);
    assert!(outcome.reason.contains("fresh-air baseline"), "{outcome:?}");
    assert!(file.run.metadata.odor_baselines.is_empty());
    assert!(
        !pump_log
            .applied
            .iter()
            .any(|a| matches!(a, Applied::Executed { changed: true, .. })),
        "{:?}",
        pump_log.applied
    );
}

#[test]
fn a_recording_cut_after_the_baseline_keeps_it() {
    // The writer the session's recorder uses: the baselines written at
    // once, then the process gone without a word (SIGKILL: nothing after
    // the last flush, no end of the file).
    let dir = tempfile::tempdir().unwrap();
    let config = config(dir.path(), "{ delta = 30.0 }");
    let path = dir.path().join("cut.mcap");
    let metadata = config.run_metadata("cut", chrono::Utc::now(), "test");
    let baseline =
        datasets::OdorBaseline::from_readings(1, &[10.0, 12.0], ThresholdRule::Delta(30.0))
            .unwrap();
    {
        let mut writer = runlog::RunWriter::create(&path, metadata).unwrap();
        writer
            .write_odor(&datasets::OdorReading {
                t: 0.5,
                robot: 1,
                value: 10.0,
            })
            .unwrap();
        writer.set_odor_baselines(vec![baseline.clone()]).unwrap();
        writer
            .write_odor(&datasets::OdorReading {
                t: 2.5,
                robot: 1,
                value: 80.0,
            })
            .unwrap();
        writer.flush().unwrap();
        std::mem::forget(writer);
    }
    let file = runlog::read_run(&path, ReadMode::Salvage).unwrap();
    assert!(!file.finished);
    let m = &file.run.metadata;
    assert_eq!(m.odor_baselines, vec![baseline]);
    assert_eq!(m.outcome, datasets::Outcome::unfinished());
    // As a cut recording without the update: its length from its samples.
    assert_eq!(m.duration_s, 2.5);
}
