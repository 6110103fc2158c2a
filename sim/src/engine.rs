//! One simulated run: plume, wind, robots and their algorithms stepped
//! together, recorded as a [`Run`].

use std::collections::BTreeMap;

use chrono::{DateTime, Utc};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::algorithms::{Algorithm, Decision, Observation, RobotIo};
use crate::config::{AlgorithmConfig, SimConfig};
use crate::error::SimError;
use crate::plume::Plume;
use crate::robot::Body;
use crate::wind::{WindField, WindSensor};
use datasets::model::*;

/// Robots closer than this (centre to centre, beyond their bodies) steer apart.
const AVOIDANCE_GAP_M: f64 = 0.1;

/// Where and when a run sits in its sweep.
#[derive(Debug, Clone)]
pub struct RunContext {
    /// The run's id (`LABEL-NNN` in a sweep).
    pub run_id: String,
    /// The campaign it belongs to.
    pub campaign: String,
    /// Its seed: the run is a pure function of the configuration and this.
    pub seed: u64,
    /// Its start time (a simulated run is placed on the calendar only to keep
    /// runs apart and ordered).
    pub start_time: DateTime<Utc>,
}

struct RobotSim {
    id: u32,
    body: Body,
    algorithm: Algorithm,
    heading_command: f64,
    sensed: f64,
    travelled: f64,
    /// Why the robot stopped, if it did.
    stopped: Option<String>,
}

/// The services a robot's algorithm uses during one step.
struct Io<'a> {
    t: f64,
    robot: u32,
    heading: f64,
    wind: &'a WindField,
    sensor: &'a WindSensor,
    rng: &'a mut ChaCha8Rng,
    run: &'a mut Run,
}

impl RobotIo for Io<'_> {
    fn measure_upwind(&mut self) -> f64 {
        let m = self.sensor.measure(self.wind, self.heading, self.rng);
        self.run.wind.push(WindReading {
            t: self.t,
            robot: self.robot,
            angle: m.from_robot_frame,
            confidence: 1.0,
            raw: None,
        });
        m.upwind_world
    }

    fn behaviour(&mut self, behaviour: &'static str, reason: &'static str) {
        self.run.behaviour.push(BehaviourChange {
            t: self.t,
            robot: self.robot,
            behaviour: behaviour.into(),
            reason: reason.into(),
        });
    }

    fn rng(&mut self) -> &mut ChaCha8Rng {
        self.rng
    }
}

/// The wind and the plume of `config`, stepped until the plume fills the
/// arena (the robots start then).
pub(crate) fn warmed_up(config: &SimConfig, rng: &mut ChaCha8Rng) -> (WindField, Plume) {
    let dt = config.dt_s;
    let mut wind = WindField::new(&config.wind, rng);
    let mut plume = Plume::from_config(config);
    for _ in 0..(config.warm_up_s() / dt).ceil() as u64 {
        wind.step(dt, rng);
        plume.step(&wind, rng);
    }
    (wind, plume)
}

/// Simulates one run of `config` with `ctx.seed`. The same configuration
/// and seed give the same run, bit for bit.
pub fn simulate_run(config: &SimConfig, ctx: &RunContext) -> Result<Run, SimError> {
    config.validate()?;
    let mut rng = ChaCha8Rng::seed_from_u64(ctx.seed);
    let dt = config.dt_s;
    let source = config.source_disc();
    let (mut wind, mut plume) = warmed_up(config, &mut rng);
    let threshold = plume.threshold(config.odor_sensor.threshold);
    let sensor = WindSensor::new(&config.wind_sensor);
    let mut run = Run::new(metadata(config, ctx, threshold));

    // Robots start on the plume's centre line, facing upwind.
    let upwind = wind.mean_direction() + std::f64::consts::PI;
    let mut robots = Vec::new();
    for i in 0..config.team.size {
        let x = config.team.start_x(i);
        let y = source.y + (x - source.x) * config.wind.drift_per_m;
        let body = Body::new(&config.robot, x, y, upwind);
        let mut io = Io {
            t: 0.0,
            robot: i,
            heading: body.heading,
            wind: &wind,
            sensor: &sensor,
            rng: &mut rng,
            run: &mut run,
        };
        let (algorithm, heading_command) = Algorithm::start(&config.algorithm, &mut io);
        robots.push(RobotSim {
            id: i,
            body,
            algorithm,
            heading_command,
            sensed: 0.0,
            travelled: 0.0,
            stopped: None,
        });
    }

    let log_every = ((config.log_interval_s / dt).round() as u64).max(1);
    let max_steps = (config.time_limit_s / dt).ceil() as u64;
    let lag =
        (config.odor_sensor.lag_s > 0.0).then(|| 1.0 - (-dt / config.odor_sensor.lag_s).exp());
    // Success is the robot's body touching the source area ("physical
    // vicinity of the source", 3.1), as the thesis's supervisor judged it; a
    // point robot must be on the disc.
    let reach_m = source.radius_m + config.source.reach_margin_m;
    let reach = |b: &Body| (b.x - source.x).hypot(b.y - source.y) <= reach_m + b.radius();
    let sensor_ahead = config.odor_sensor.forward_offset_m;
    let mut outcome = None;
    let mut step = 0u64;
    while outcome.is_none() {
        let t = step as f64 * dt;
        // Sense and decide.
        for r in robots.iter_mut().filter(|r| r.stopped.is_none()) {
            let (sx, sy) = (
                r.body.x + sensor_ahead * r.body.heading.cos(),
                r.body.y + sensor_ahead * r.body.heading.sin(),
            );
            let c = plume.concentration(sx, sy, &wind, &mut rng);
            r.sensed = match lag {
                Some(k) => r.sensed + k * (c - r.sensed),
                None => c,
            };
            let mut reading = r.sensed;
            if config.odor_sensor.noise_sd > 0.0 {
                let n: f64 = StandardNormal.sample(&mut rng);
                reading += config.odor_sensor.noise_sd * n;
            }
            if step % log_every == 0 {
                log_pose(&mut run, t, r);
                run.odor.push(OdorReading {
                    t,
                    robot: r.id,
                    value: reading,
                });
            }
            let obs = Observation {
                in_plume: reading > threshold,
                travelled_m: r.travelled,
                heading: r.body.heading,
            };
            let mut io = Io {
                t,
                robot: r.id,
                heading: r.body.heading,
                wind: &wind,
                sensor: &sensor,
                rng: &mut rng,
                run: &mut run,
            };
            match r.algorithm.step(&obs, &mut io) {
                Decision::Steer(h) => r.heading_command = h,
                Decision::GiveUp(why) => {
                    r.stopped = Some(why.to_string());
                    log_pose(&mut run, t, r);
                }
            }
        }
        // Move, steering around each other.
        let positions: Vec<(f64, f64, f64, bool)> = robots
            .iter()
            .map(|r| (r.body.x, r.body.y, r.body.radius(), r.stopped.is_none()))
            .collect();
        for (i, r) in robots.iter_mut().enumerate() {
            if r.stopped.is_some() {
                continue;
            }
            let heading = avoid(i, r.heading_command, &positions);
            r.travelled = r.body.drive(heading, dt);
        }
        step += 1;
        let t = step as f64 * dt;
        for r in robots.iter_mut().filter(|r| r.stopped.is_none()) {
            let b = &r.body;
            if !config.arena_contains(b.x, b.y, b.radius()) {
                r.stopped = Some("touched wall".into());
                log_pose(&mut run, t, r);
                run.behaviour.push(BehaviourChange {
                    t,
                    robot: r.id,
                    behaviour: "stopped".into(),
                    reason: "touched wall".into(),
                });
            }
        }
        if let Some(r) = robots
            .iter()
            .find(|r| r.stopped.is_none() && reach(&r.body))
        {
            outcome = Some(Outcome {
                kind: OutcomeKind::Success,
                reason: format!("robot {} reached the source", r.id),
                time_s: Some(t),
            });
        } else if robots.iter().all(|r| r.stopped.is_some()) {
            let reasons: Vec<String> = robots
                .iter()
                .map(|r| r.stopped.clone().unwrap_or_default())
                .collect();
            let reason = if robots.len() == 1 {
                reasons[0].clone()
            } else {
                format!("every robot stopped: {}", reasons.join("; "))
            };
            outcome = Some(Outcome {
                kind: OutcomeKind::Failure,
                reason,
                time_s: Some(t),
            });
        } else if step >= max_steps {
            outcome = Some(Outcome {
                kind: OutcomeKind::Failure,
                reason: "time limit".into(),
                time_s: Some(t),
            });
        }
        if outcome.is_some() {
            for r in robots.iter().filter(|r| r.stopped.is_none()) {
                log_pose(&mut run, t, r);
            }
            break;
        }
        wind.step(dt, &mut rng);
        plume.step(&wind, &mut rng);
    }
    let outcome = outcome.expect("loop ends with an outcome");
    run.metadata.duration_s = outcome.time_s.unwrap_or(0.0);
    run.metadata.outcome = outcome;
    // Samples were pushed robot by robot within a step; keep each stream in time order.
    run.poses
        .sort_by(|a, b| a.t.total_cmp(&b.t).then(a.robot.cmp(&b.robot)));
    Ok(run)
}

fn log_pose(run: &mut Run, t: f64, r: &RobotSim) {
    if run
        .poses
        .last()
        .is_some_and(|p| p.robot == r.id && p.t == t)
    {
        return;
    }
    run.poses.push(Pose {
        t,
        robot: r.id,
        x: r.body.x,
        y: r.body.y,
        heading: r.body.heading,
        origin: PoseOrigin::Simulation,
        quality: None,
    });
}

/// The commanded heading bent away from robots that are too close.
fn avoid(i: usize, heading: f64, robots: &[(f64, f64, f64, bool)]) -> f64 {
    let (x, y, radius, _) = robots[i];
    let (mut vx, mut vy) = (heading.cos(), heading.sin());
    let mut near = false;
    for (j, &(ox, oy, oradius, active)) in robots.iter().enumerate() {
        if j == i || !active {
            continue;
        }
        let range = radius + oradius + AVOIDANCE_GAP_M;
        let (dx, dy) = (x - ox, y - oy);
        let d = dx.hypot(dy);
        if d < range && d > 1e-9 {
            let push = 2.0 * (1.0 - d / range);
            vx += push * dx / d;
            vy += push * dy / d;
            near = true;
        }
    }
    if near {
        vy.atan2(vx)
    } else {
        heading
    }
}

fn metadata(config: &SimConfig, ctx: &RunContext, threshold: f64) -> RunMetadata {
    use ParameterValue::*;
    let mut parameters = BTreeMap::new();
    let mut number = |name: &str, v: f64| {
        parameters.insert(name.to_string(), Number(v));
    };
    match config.algorithm {
        AlgorithmConfig::Casting { beta_deg, d_lost_m } => {
            number("beta", beta_deg.to_radians());
            number("d_lost", d_lost_m);
        }
        AlgorithmConfig::SurgeSpiral { d_gap_m, d_lost_m } => {
            number("d_gap", d_gap_m);
            number("d_lost", d_lost_m);
        }
        AlgorithmConfig::SurgeCast { d_cast_m, d_lost_m } => {
            number("d_cast", d_cast_m);
            number("d_lost", d_lost_m);
        }
    }
    number("sigma_a", config.wind_sensor.sigma_a_m_s);
    number("threshold", threshold);
    number("speed", config.robot.speed_m_s);
    number("team_size", config.team.size as f64);
    if let crate::config::PlumeConfig::Straight { width_m } = config.plume {
        number("plume_width", width_m);
    }
    parameters.insert("plume".into(), Text(config.plume.name().into()));
    parameters.insert("robot".into(), Text(config.robot.kind.name().into()));
    RunMetadata {
        run_id: ctx.run_id.clone(),
        campaign: ctx.campaign.clone(),
        configuration: config.label.clone(),
        algorithm: config.algorithm.name().into(),
        parameters,
        arena: Arena {
            length_m: config.arena.length_m,
            width_m: config.arena.width_m,
        },
        source: config.source_disc(),
        wind: Wind {
            speed_m_s: config.wind.speed_m_s * (1.0 + config.wind.drift_per_m.powi(2)).sqrt(),
            direction_rad: config.wind.drift_per_m.atan(),
        },
        robots: (0..config.team.size).collect(),
        start_time: ctx.start_time,
        duration_s: 0.0,
        outcome: Outcome::unfinished(),
        provenance: Provenance {
            seed: Some(ctx.seed),
            hardware: None,
        },
        notes: run_notes(config),
    }
}

/// The notes of every run of `config`: the simulator and the configuration
/// in full (JSON), so a file tells how to simulate it again.
pub(crate) fn run_notes(config: &SimConfig) -> String {
    // "datasets::sim" is where the simulator lived when these words were
    // chosen; they are in every run file, and the files of a sweep stay
    // byte-identical across versions only while the words do.
    format!(
        "simulated by plumelab {} (datasets::sim); configuration: {}",
        env!("CARGO_PKG_VERSION"),
        serde_json::to_string(config).expect("a configuration is JSON")
    )
}
