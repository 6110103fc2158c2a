//! The simulated tunnel of a rehearsed experiment session: the plume, the
//! wind and the robots' bodies stepped on demand, with each robot's
//! algorithm running as its firmware would, and the cameras' frames
//! rendered from where the robots truly are.
//!
//! Unlike [`crate::simulate_run`], the world does not record a run: what a
//! robot measures comes out as [`Telemetry`] (which the robot sends over the
//! network), and the heading its algorithm steers by is the one the tracker
//! sent back when there is a recent one, so the loop closes through the
//! cameras.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::algorithms::{Algorithm, Decision, Observation, RobotIo};
use crate::config::SimConfig;
use crate::error::SimError;
use crate::plume::Plume;
use crate::robot::Body;
use crate::wind::{WindField, WindSensor};

/// What a robot reports during a step.
#[derive(Debug, Clone, PartialEq)]
pub enum Telemetry {
    /// An odor sensor reading (the sensor's units).
    Odor {
        /// The robot's id.
        robot: u32,
        /// The reading.
        value: f64,
    },
    /// A wind direction reading: the direction the wind comes from in the
    /// robot's frame, radians.
    Wind {
        /// The robot's id.
        robot: u32,
        /// The angle.
        angle: f64,
        /// Its confidence, 0 to 1.
        confidence: f64,
    },
    /// The algorithm changed behaviour.
    Behaviour {
        /// The robot's id.
        robot: u32,
        /// The new behaviour.
        behaviour: String,
        /// Why.
        reason: String,
    },
    /// The robot stopped by itself (its algorithm gave up, or it touched a
    /// wall).
    Stopped {
        /// The robot's id.
        robot: u32,
        /// Why.
        reason: String,
    },
}

/// One simulated robot.
#[derive(Debug)]
struct LiveRobot {
    id: u32,
    body: Body,
    algorithm: Algorithm,
    heading_command: f64,
    sensed: f64,
    travelled: f64,
    stopped: bool,
}

/// A robot's services during one step, reporting into `out`.
struct LiveIo<'a> {
    robot: u32,
    heading: f64,
    wind: &'a WindField,
    sensor: &'a WindSensor,
    rng: &'a mut ChaCha8Rng,
    out: &'a mut Vec<Telemetry>,
}

impl RobotIo for LiveIo<'_> {
    fn measure_upwind(&mut self) -> f64 {
        let m = self.sensor.measure(self.wind, self.heading, self.rng);
        self.out.push(Telemetry::Wind {
            robot: self.robot,
            angle: m.from_robot_frame,
            confidence: 1.0,
        });
        m.upwind_world
    }

    fn behaviour(&mut self, behaviour: &'static str, reason: &'static str) {
        self.out.push(Telemetry::Behaviour {
            robot: self.robot,
            behaviour: behaviour.into(),
            reason: reason.into(),
        });
    }

    fn rng(&mut self) -> &mut ChaCha8Rng {
        self.rng
    }
}

/// The simulated tunnel: plume, wind and robots, stepped by `dt_s` of its
/// configuration.
#[derive(Debug)]
pub struct LiveWorld {
    config: SimConfig,
    rng: ChaCha8Rng,
    wind: WindField,
    plume: Plume,
    sensor: WindSensor,
    threshold: f64,
    robots: Vec<LiveRobot>,
    t: f64,
}

impl LiveWorld {
    /// The world of `config` (its plume warmed up) with robots `ids`
    /// released as a sweep's team would be (spread over the team's start
    /// interval on the plume's centre line, facing upwind).
    pub fn new(config: &SimConfig, ids: &[u32], seed: u64) -> Result<Self, SimError> {
        config.validate()?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let source = config.source_disc();
        let (wind, plume) = crate::engine::warmed_up(config, &mut rng);
        let threshold = plume.threshold(config.odor_sensor.threshold);
        let sensor = WindSensor::new(&config.wind_sensor);
        let upwind = wind.mean_direction() + std::f64::consts::PI;
        let team = crate::config::TeamConfig {
            size: ids.len().max(1) as u32,
            ..config.team
        };
        let mut robots = Vec::new();
        let mut ignored = Vec::new();
        for (i, &id) in ids.iter().enumerate() {
            let x = team.start_x(i as u32);
            let y = source.y + (x - source.x) * config.wind.drift_per_m;
            let body = Body::new(&config.robot, x, y, upwind);
            let mut io = LiveIo {
                robot: id,
                heading: body.heading,
                wind: &wind,
                sensor: &sensor,
                rng: &mut rng,
                out: &mut ignored,
            };
            let (algorithm, heading_command) = Algorithm::start(&config.algorithm, &mut io);
            robots.push(LiveRobot {
                id,
                body,
                algorithm,
                heading_command,
                sensed: 0.0,
                travelled: 0.0,
                stopped: false,
            });
        }
        Ok(LiveWorld {
            config: config.clone(),
            rng,
            wind,
            plume,
            sensor,
            threshold,
            robots,
            t: 0.0,
        })
    }

    /// The time step, seconds.
    pub fn dt(&self) -> f64 {
        self.config.dt_s
    }

    /// Simulated seconds since the robots were released.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// The odor level above which a reading is "in the plume".
    pub fn threshold(&self) -> f64 {
        self.threshold
    }

    /// Every robot's true pose: (id, x, y, heading).
    pub fn poses(&self) -> Vec<(u32, f64, f64, f64)> {
        self.robots
            .iter()
            .map(|r| (r.id, r.body.x, r.body.y, r.body.heading))
            .collect()
    }

    /// One step: every running robot senses, decides (steering by the
    /// heading in `tracked_headings` where it has one, its odometry's
    /// otherwise) and drives; then the plume moves on. Returns what the
    /// robots report.
    pub fn step(&mut self, tracked_headings: &[(u32, f64)]) -> Vec<Telemetry> {
        let dt = self.config.dt_s;
        let lag = (self.config.odor_sensor.lag_s > 0.0)
            .then(|| 1.0 - (-dt / self.config.odor_sensor.lag_s).exp());
        let ahead = self.config.odor_sensor.forward_offset_m;
        let mut out = Vec::new();
        for r in self.robots.iter_mut().filter(|r| !r.stopped) {
            let (sx, sy) = (
                r.body.x + ahead * r.body.heading.cos(),
                r.body.y + ahead * r.body.heading.sin(),
            );
            let c = self.plume.concentration(sx, sy, &self.wind, &mut self.rng);
            r.sensed = match lag {
                Some(k) => r.sensed + k * (c - r.sensed),
                None => c,
            };
            out.push(Telemetry::Odor {
                robot: r.id,
                value: r.sensed,
            });
            let heading = tracked_headings
                .iter()
                .find(|(id, _)| *id == r.id)
                .map_or(r.body.heading, |(_, h)| *h);
            let obs = Observation {
                in_plume: r.sensed > self.threshold,
                travelled_m: r.travelled,
                heading,
            };
            let mut io = LiveIo {
                robot: r.id,
                heading: r.body.heading,
                wind: &self.wind,
                sensor: &self.sensor,
                rng: &mut self.rng,
                out: &mut out,
            };
            match r.algorithm.step(&obs, &mut io) {
                Decision::Steer(h) => r.heading_command = h,
                Decision::GiveUp(why) => {
                    r.stopped = true;
                    out.push(Telemetry::Stopped {
                        robot: r.id,
                        reason: why.into(),
                    });
                }
            }
        }
        for r in self.robots.iter_mut().filter(|r| !r.stopped) {
            r.travelled = r.body.drive(r.heading_command, dt);
            if !self
                .config
                .arena_contains(r.body.x, r.body.y, r.body.radius())
            {
                r.stopped = true;
                out.push(Telemetry::Stopped {
                    robot: r.id,
                    reason: "touched wall".into(),
                });
            }
        }
        self.t += dt;
        self.wind.step(dt, &mut self.rng);
        self.plume.step(&self.wind, &mut self.rng);
        out
    }

    /// Stops a robot (the session ended, or it was told to).
    pub fn stop(&mut self, robot: u32) {
        if let Some(r) = self.robots.iter_mut().find(|r| r.id == robot) {
            r.stopped = true;
        }
    }
}
