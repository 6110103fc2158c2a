//! The rehearsal's tunnel is the sweeps' tunnel: given the same
//! configuration and seed, and the poses the robots truly have (the true
//! headings fed back, as a perfect tracker would send them), the live world
//! reports step for step what the batch simulator records.

use std::collections::BTreeMap;

use datasets::Run;
use sim::{simulate_run, LiveWorld, RunContext, SimConfig, Telemetry};

/// A team started closer than the robots' avoidance range (20 cm apart),
/// a noisy, lagging odor sensor ahead of the centre, a drifting and
/// fluctuating wind, and an algorithm that may give up: every part of the
/// step. Poses and odor are logged every step.
fn config() -> SimConfig {
    toml::from_str(
        r#"
        label = "rehearsal"
        algorithm = { kind = "surge-cast", d_cast_m = 0.3, d_lost_m = 0.4 }
        team = { size = 3, start_x_m = [14.8, 15.4] }
        odor_sensor = { noise_sd = 5.0, rise_t90_s = 0.2, recovery_t90_s = 0.5, forward_offset_m = 0.07 }
        wind = { direction_sd_deg = 5.0, drift_per_m = 0.05 }
        log_interval_s = 0.032
        "#,
    )
    .unwrap()
}

const SEED: u64 = 2112;

fn batch() -> Run {
    let ctx = RunContext {
        run_id: "rehearsal-001".into(),
        campaign: "tests".into(),
        seed: SEED,
        start_time: chrono::DateTime::UNIX_EPOCH,
    };
    simulate_run(&config(), &ctx).unwrap()
}

/// What a run's streams hold, in their order: odor (t, robot, value), wind
/// (t, robot, angle, confidence), behaviour (t, robot, behaviour, reason).
#[derive(Debug, Default, PartialEq)]
struct Streams {
    odor: Vec<(f64, u32, f64)>,
    wind: Vec<(f64, u32, f64, f64)>,
    behaviour: Vec<(f64, u32, String, String)>,
}

fn recorded(run: &Run) -> Streams {
    Streams {
        odor: run.odor.iter().map(|o| (o.t, o.robot, o.value)).collect(),
        wind: run
            .wind
            .iter()
            .map(|w| (w.t, w.robot, w.angle, w.confidence))
            .collect(),
        behaviour: run
            .behaviour
            .iter()
            .map(|b| (b.t, b.robot, b.behaviour.clone(), b.reason.clone()))
            .collect(),
    }
}

/// The live world stepped as long as the batch run lasted, the tracker
/// sending back each robot's true heading turned by `tracker_error`.
/// Returns the telemetry as a run would hold it (a wall touch is the
/// behaviour "stopped" at the end of its step, as the session records a
/// robot's "stopped"), and the robots' poses before every step while they
/// ran, and the step at which each gave up.
fn rehearsed(
    run: &Run,
    tracker_error: f64,
) -> (
    Streams,
    BTreeMap<(u64, u32), (f64, f64, f64)>,
    Vec<(u64, u32)>,
) {
    let config = config();
    let dt = config.dt_s;
    let steps = (run.metadata.duration_s / dt).round() as u64;
    let mut world = LiveWorld::new(&config, &[0, 1, 2], SEED).unwrap();
    let mut streams = Streams::default();
    let mut poses = BTreeMap::new();
    let mut stopped = Vec::new();
    let mut gave_up = Vec::new();
    for k in 0..steps {
        let t = world.t();
        assert_eq!(t, k as f64 * dt);
        let truth = world.poses();
        for &(id, x, y, heading) in &truth {
            if !stopped.contains(&id) {
                poses.insert((k, id), (x, y, heading));
            }
        }
        let tracked: Vec<(u32, f64)> = truth
            .iter()
            .map(|&(id, _, _, h)| (id, h + tracker_error))
            .collect();
        for report in world.step(&tracked) {
            match report {
                Telemetry::Odor { robot, value } => streams.odor.push((t, robot, value)),
                Telemetry::Wind {
                    robot,
                    angle,
                    confidence,
                } => streams.wind.push((t, robot, angle, confidence)),
                Telemetry::Behaviour {
                    robot,
                    behaviour,
                    reason,
                } => streams.behaviour.push((t, robot, behaviour, reason)),
                Telemetry::Stopped { robot, reason } => {
                    stopped.push(robot);
                    if reason == "touched wall" {
                        let end = world.t();
                        streams
                            .behaviour
                            .push((end, robot, "stopped".into(), reason));
                    } else {
                        gave_up.push((k, robot));
                    }
                }
            }
        }
    }
    (streams, poses, gave_up)
}

#[test]
fn the_live_world_reports_what_the_batch_simulator_records() {
    let run = batch();
    let dt = config().dt_s;
    let recorded = recorded(&run);
    // The noise is in the compared readings: odor cannot take a sensor
    // below its fresh-air baseline, noise can.
    let baseline = run.metadata.odor_baselines[0].mean;
    assert!(recorded.odor.iter().any(|&(_, _, v)| v < baseline - 2.0));
    assert!(recorded.behaviour.len() > 3, "{:?}", recorded.behaviour);

    let (live, poses, gave_up) = rehearsed(&run, 0.0);
    assert_eq!(live.odor.len(), recorded.odor.len());
    for (a, b) in live.odor.iter().zip(&recorded.odor) {
        assert_eq!(a, b, "odor reading (t, robot, value)");
    }
    assert_eq!(live.wind, recorded.wind, "wind readings");
    assert_eq!(live.behaviour, recorded.behaviour, "behaviour switches");

    // The bodies went the same way: every pose the batch logged before a
    // step is the live world's at that step.
    let logged: BTreeMap<(u64, u32), (f64, f64, f64)> = run
        .poses
        .iter()
        .map(|p| (((p.t / dt).round() as u64, p.robot), (p.x, p.y, p.heading)))
        .collect();
    for (key, pose) in &poses {
        assert_eq!(logged.get(key), Some(pose), "pose at (step, robot) {key:?}");
    }
    // A robot that gave up has no pose in the run after that step.
    for &(k, robot) in &gave_up {
        let last = run.poses.iter().rev().find(|p| p.robot == robot).unwrap();
        assert_eq!((last.t / dt).round() as u64, k, "robot {robot} gave up");
    }
}

#[test]
fn a_tracker_that_is_off_gives_another_rehearsal() {
    // The comparison above can tell: steering by headings 0.3 rad off, the
    // algorithms judge the plume's side otherwise and the robots go
    // elsewhere.
    let run = batch();
    let (live, _, _) = rehearsed(&run, 0.3);
    assert_ne!(live, recorded(&run));
}
