//! The simulated wind tunnel, one step at a time: the plume and the wind,
//! the robots' bodies, their odor sensors (lag and noise) and wind sensors,
//! their algorithms, how they steer around each other, the walls, and
//! whether the run has succeeded or failed.
//!
//! This is the one step that both drivers share: [`crate::simulate_run`]
//! steps a [`Tunnel`] to its outcome and records what happened into a run;
//! [`crate::LiveWorld`] steps it in real time for a rehearsed session and
//! sends what happened as the robots' telemetry, its algorithms steering by
//! the heading the tracker sent back. What happens comes out as
//! [`TunnelEvent`]s, in the order it happened.
//!
//! Runs are pure functions of their configuration and seed, and the shipped
//! sweeps' files are pinned byte for byte (`tests/sim_sweeps.rs`), so the
//! order of the random draws is part of this module's contract: the wind's
//! start and the plume's warm-up; each robot's algorithm started, in team
//! order; then every step, robot by robot, its odor reading (the plume's
//! concentration) and its algorithm's decision (wind readings, a random
//! side); the moves, walls and outcome draw nothing; then the wind and the
//! plume move on, at the start of the next step. The odor sensors' noise
//! (fresh-air baselines before the release, in team order, then every
//! reading) comes from a stream of its own, so that the sensor model
//! leaves the tunnel's stream as it was; so do the robot-centric
//! algorithm's particles and odor hits (stream 3: its start, in team
//! order, then every loop robot by robot).

use datasets::{OdorBaseline, Outcome, OutcomeKind};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::algorithms::{Algorithm, Decision, Observation, RobotIo, TeamMate};
use crate::config::{Contact, LowConfidence, OdorThreshold, SimConfig, TeamConfig};
use crate::contact::{separate_bodies, Disc};
use crate::error::SimError;
use crate::infrared::{InfraredRing, Surroundings, IR_SENSORS};
use crate::obstacle_handling::Handler;
use crate::odor_sensor::OdorSensor;
use crate::odor_threshold::AdaptiveThreshold;
use crate::plume::Plume;
use crate::robot::Body;
use crate::wind::{WindField, WindSensor};

/// The stream of a tunnel's seed its odor sensors draw from (the tunnel's
/// own is stream 0).
const ODOR_STREAM: u64 = 1;

/// The stream the probabilistic algorithms' beliefs and odor hits draw
/// from (the robot-centric algorithm's particles, 4.4).
const BELIEF_STREAM: u64 = 3;

/// Robots closer than this (centre to centre, beyond their bodies) steer apart.
const AVOIDANCE_GAP_M: f64 = 0.1;

/// A run without a time limit that has not ended after this many simulated
/// seconds is aborted: every algorithm's run should end at the source, a
/// wall or a give-up within minutes (the thesis's runs took one to five),
/// so an hour means a configuration that never ends, and a sweep must not
/// hang on it.
const RUNAWAY_GUARD_S: f64 = 3_600.0;

/// Something that happened in the tunnel, at simulated time `t` (seconds
/// since the robots were released).
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum TunnelEvent {
    /// A robot's odor sensor read `value` (sensor counts: what its
    /// algorithm judged "in plume" by).
    Odor { t: f64, robot: u32, value: f64 },
    /// A robot measured the wind: where it comes from in the robot's frame.
    Wind {
        t: f64,
        robot: u32,
        angle: f64,
        confidence: f64,
    },
    /// A robot's algorithm changed behaviour.
    Behaviour {
        t: f64,
        robot: u32,
        behaviour: &'static str,
        reason: &'static str,
    },
    /// A robot's algorithm gave up; the robot stopped where it was.
    GaveUp {
        t: f64,
        robot: u32,
        reason: &'static str,
    },
    /// A robot's body left the arena during the step ending at `t`; it stopped.
    TouchedWall { t: f64, robot: u32 },
    /// A robot's body ran into obstacle `obstacle` (its index in the
    /// configuration) during the step ending at `t`, after being clear of
    /// obstacles; it stays against it or slides along it.
    Collision { t: f64, robot: u32, obstacle: usize },
}

/// One robot in the tunnel.
#[derive(Debug)]
pub(crate) struct TunnelRobot {
    /// Its id (the team index in a sweep, the lab's id in a rehearsal).
    pub(crate) id: u32,
    /// Where it truly is.
    pub(crate) body: Body,
    algorithm: Algorithm,
    heading_command: f64,
    /// Wheel speeds instead of a heading: the differential of an algorithm
    /// that drives its wheels ([`Decision::Drive`]).
    wheels_command: Option<f64>,
    /// The odor sensor's response above its baseline, before noise.
    response: f64,
    travelled: f64,
    /// Its fresh-air baseline, taken before the release.
    pub(crate) baseline: OdorBaseline,
    /// Readings above this are "in the plume" for its algorithm (its
    /// baseline's, until a session tells the robot its own).
    threshold: f64,
    /// Why the robot stopped, if it did.
    stopped: Option<String>,
    /// The wheel speeds its algorithm drives by (the formation), if any.
    wheels: Option<(f64, f64)>,
    /// Its last reading above its baseline, as it shares it with its team.
    shared: f64,
    /// Its obstacle handling, when it drives by its infrared ring.
    handler: Option<Handler>,
    /// What its ring read at the step's start (when it has a handler).
    ring: [f64; IR_SENSORS],
    /// Its adaptive "in plume" threshold, when the configuration has one.
    adaptive: Option<AdaptiveThreshold>,
    /// True while its body is against an obstacle.
    in_contact: bool,
}

impl TunnelRobot {
    /// True while the robot senses, decides and drives.
    pub(crate) fn running(&self) -> bool {
        self.stopped.is_none()
    }
}

/// The tunnel of one configuration and seed: plume, wind and robots.
#[derive(Debug)]
pub(crate) struct Tunnel {
    config: SimConfig,
    rng: ChaCha8Rng,
    wind: WindField,
    plume: Plume,
    sensor: WindSensor,
    odor_sensor: OdorSensor,
    /// The odor sensors' own random stream (see the module's docs).
    odor_rng: ChaCha8Rng,
    /// The probabilistic algorithms' own random stream.
    belief_rng: ChaCha8Rng,
    robots: Vec<TunnelRobot>,
    /// Steps completed since the robots were released.
    steps: u64,
    /// What a rehearsed session relayed to each robot of its team mates
    /// (see [`Tunnel::relay_team`]); `None`: the tunnel shares itself.
    relayed: Option<Vec<(u32, Vec<TeamMate>)>>,
}

/// A robot's services to its algorithm during one step, reporting into `events`.
struct Io<'a> {
    t: f64,
    robot: u32,
    /// Where the robot is (its wind sensor on top of it).
    at: [f64; 2],
    /// The robot's pose (odometry is perfect in simulation).
    pose: (f64, f64, f64),
    /// The robot's true heading: its wind sensor's frame.
    heading: f64,
    /// The heading its odometry believes: what it turns a wind reading
    /// into the arena frame with (`robot.wheel_mismatch_m`).
    odometry_heading: f64,
    belief_rng: &'a mut ChaCha8Rng,
    wind: &'a WindField,
    sensor: &'a WindSensor,
    /// Repeat readings of low confidence (3.4.2), if the configuration does.
    low_confidence: Option<LowConfidence>,
    rng: &'a mut ChaCha8Rng,
    events: &'a mut Vec<TunnelEvent>,
    team: &'a [TeamMate],
}

impl RobotIo for Io<'_> {
    fn measure_upwind(&mut self) -> f64 {
        let mut repeats = 0;
        loop {
            let m = self
                .sensor
                .measure(self.wind, self.at, self.heading, self.rng);
            self.events.push(TunnelEvent::Wind {
                t: self.t,
                robot: self.robot,
                angle: m.from_robot_frame,
                confidence: m.confidence,
            });
            if self
                .low_confidence
                .is_none_or(|low| low.accepts(m.confidence, repeats))
            {
                return if self.odometry_heading == self.heading {
                    m.upwind_world
                } else {
                    crate::angle::wrap_angle(m.from_robot_frame + self.odometry_heading)
                };
            }
            repeats += 1;
        }
    }

    fn behaviour(&mut self, behaviour: &'static str, reason: &'static str) {
        self.events.push(TunnelEvent::Behaviour {
            t: self.t,
            robot: self.robot,
            behaviour,
            reason,
        });
    }

    fn rng(&mut self) -> &mut ChaCha8Rng {
        self.rng
    }

    fn team(&self) -> &[TeamMate] {
        self.team
    }

    fn odometry(&self) -> (f64, f64, f64) {
        self.pose
    }

    fn time_s(&self) -> f64 {
        self.t
    }

    fn belief_rng(&mut self) -> &mut ChaCha8Rng {
        self.belief_rng
    }
}

impl Tunnel {
    /// The tunnel of `config` seeded with `seed`, its plume warmed up, and
    /// its robots released on the plume's centre line facing upwind, their
    /// algorithms started (what they measured doing so goes to `events`),
    /// each after its fresh-air baseline.
    /// The robots are the configuration's team (ids 0 to size - 1), or
    /// `ids`, spread over the team's start interval as a team of that many.
    pub(crate) fn new(
        config: &SimConfig,
        ids: Option<&[u32]>,
        seed: u64,
        events: &mut Vec<TunnelEvent>,
    ) -> Result<Self, SimError> {
        let team: Vec<u32> = match ids {
            Some(ids) => ids.to_vec(),
            None => (0..config.team.size).collect(),
        };
        // The team released is checked, not the configuration's size: a
        // rehearsal's robots are the session's (their release points, a
        // formation's size). Before the ids are counted out: a size is
        // bounded only then.
        match ids {
            Some(ids) => {
                let mut released = config.clone();
                released.team.size = ids.len().max(1) as u32;
                released.validate()?;
            }
            None => config.validate()?,
        }
        let spread = TeamConfig {
            size: team.len().max(1) as u32,
            ..config.team
        };
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let dt = config.dt_s;
        let mut wind = WindField::from_config(config, &mut rng)?;
        let mut plume = Plume::from_config(config);
        // The robots start once the plume fills the arena.
        for _ in 0..(wind.warm_up_s(config) / dt).ceil() as u64 {
            wind.step(dt, &mut rng);
            plume.step(&wind, &mut rng);
        }
        let odor_sensor = OdorSensor::new(&config.odor_sensor, plume.default_threshold(), dt);
        let mut odor_rng = ChaCha8Rng::seed_from_u64(seed);
        odor_rng.set_stream(ODOR_STREAM);
        let baseline_samples = (config.odor_sensor.baseline_s / dt).round() as usize;
        let mut belief_rng = ChaCha8Rng::seed_from_u64(seed);
        belief_rng.set_stream(BELIEF_STREAM);
        let sensor = WindSensor::new(&config.wind_sensor);
        let upwind = wind.mean_direction() + std::f64::consts::PI;
        let mut robots = Vec::with_capacity(team.len());
        for (i, &id) in team.iter().enumerate() {
            let x = spread.start_x(i as u32);
            let y = config.release_y(x) + spread.start_offset_y(i as u32);
            let body = Body::new(&config.robot, x, y, upwind);
            let mut io = Io {
                t: 0.0,
                robot: id,
                at: [body.x, body.y],
                pose: (body.x, body.y, body.heading),
                heading: body.heading,
                belief_rng: &mut belief_rng,
                odometry_heading: body.odometry_heading(),
                wind: &wind,
                sensor: &sensor,
                low_confidence: config.wind_sensor.low_confidence,
                rng: &mut rng,
                events: &mut *events,
                team: &[],
            };
            let baseline = odor_sensor.baseline(id, baseline_samples, &mut odor_rng);
            let (algorithm, heading_command) = Algorithm::start(&config.algorithm, &mut io);
            let adaptive = match config.odor_threshold {
                OdorThreshold::Fixed => None,
                OdorThreshold::Adaptive { alpha, beta, delta } => {
                    Some(AdaptiveThreshold::new(alpha, beta, delta, baseline.mean))
                }
            };
            robots.push(TunnelRobot {
                id,
                body,
                algorithm,
                heading_command,
                wheels_command: None,
                response: 0.0,
                travelled: 0.0,
                threshold: baseline.threshold,
                baseline,
                stopped: None,
                wheels: None,
                shared: 0.0,
                handler: Handler::new(config),
                ring: [0.0; IR_SENSORS],
                adaptive,
                in_contact: false,
            });
        }
        Ok(Tunnel {
            config: config.clone(),
            rng,
            wind,
            plume,
            sensor,
            odor_sensor,
            odor_rng,
            belief_rng,
            robots,
            steps: 0,
            relayed: None,
        })
    }

    /// From now on each robot knows its team mates only as `relay_team`
    /// tells it (a rehearsed session relays their readings and tracked
    /// positions), not from the tunnel.
    pub(crate) fn relay_team(&mut self, robot: u32, mates: Vec<TeamMate>) {
        let relayed = self.relayed.get_or_insert_with(Vec::new);
        match relayed.iter_mut().find(|(id, _)| *id == robot) {
            Some((_, m)) => *m = mates,
            None => relayed.push((robot, mates)),
        }
    }

    /// The source disc at `t` (it moves with the configuration's motion).
    pub(crate) fn source_at(&self, t: f64) -> datasets::Source {
        let mut source = self.config.source_disc();
        if let Some(motion) = self.config.source.motion {
            (source.x, source.y) = motion.position_at(&source, t);
        }
        source
    }

    /// The configuration the tunnel runs.
    pub(crate) fn config(&self) -> &SimConfig {
        &self.config
    }

    /// Steps completed since the robots were released.
    pub(crate) fn steps(&self) -> u64 {
        self.steps
    }

    /// Simulated seconds since the robots were released.
    pub(crate) fn t(&self) -> f64 {
        self.steps as f64 * self.config.dt_s
    }

    /// The reading above which `robot` is "in the plume" (its baseline's
    /// threshold, or the one a session told it); `None` for an unknown robot.
    pub(crate) fn threshold(&self, robot: u32) -> Option<f64> {
        Some(self.robots.iter().find(|r| r.id == robot)?.threshold)
    }

    /// The robots' odor sensor.
    pub(crate) fn odor_sensor(&self) -> &OdorSensor {
        &self.odor_sensor
    }

    /// Sets the "in plume" threshold of `robot`'s algorithm (a session
    /// told it the one its fresh-air baseline gave); false for an unknown robot.
    pub(crate) fn set_threshold(&mut self, robot: u32, threshold: f64) -> bool {
        match self.robots.iter_mut().find(|r| r.id == robot) {
            Some(r) => {
                r.threshold = threshold;
                true
            }
            None => false,
        }
    }

    /// One reading of `robot`'s odor sensor in fresh air (no odor at the
    /// sensor, the pump off), as its fresh-air baseline takes them;
    /// `None` for an unknown robot.
    pub(crate) fn fresh_air_reading(&mut self, robot: u32) -> Option<f64> {
        self.robots.iter().find(|r| r.id == robot)?;
        Some(self.odor_sensor.fresh_air_reading(&mut self.odor_rng))
    }

    /// The robots, in team order.
    pub(crate) fn robots(&self) -> &[TunnelRobot] {
        &self.robots
    }

    /// Stops a robot from outside (a rehearsed session ended or told it to).
    pub(crate) fn stop(&mut self, robot: u32, reason: &str) {
        if let Some(r) = self.robots.iter_mut().find(|r| r.id == robot) {
            r.stopped.get_or_insert_with(|| reason.to_string());
        }
    }

    /// One step of `config.dt_s`: every running robot senses and decides
    /// (its algorithm steering by the heading `steering_headings` gives
    /// for it, its true heading otherwise, as perfect odometry would), then
    /// they all drive, steering around each other, and those whose bodies
    /// left the arena stop. What happened goes to `events`. Returns the
    /// run's outcome once it has one: a robot at the source, every robot
    /// stopped, or the time limit (where the configuration has one).
    pub(crate) fn step(
        &mut self,
        steering_headings: &[(u32, f64)],
        events: &mut Vec<TunnelEvent>,
    ) -> Option<Outcome> {
        let dt = self.config.dt_s;
        if self.steps > 0 {
            // The air of the previous step moves on only now, so that a
            // driver that stops at an outcome draws nothing after it.
            self.wind.step(dt, &mut self.rng);
            if self.config.source.motion.is_some() {
                let source = self.source_at(self.t());
                self.plume.move_source(source.x, source.y);
            }
            self.plume.step(&self.wind, &mut self.rng);
        }
        let t = self.t();
        let odor = self.config.odor_sensor;
        // What each robot broadcast last (the formation's shared state).
        let shares = self.relayed.is_none()
            && matches!(
                self.config.algorithm,
                crate::config::AlgorithmConfig::Formation(_)
            );
        let broadcasts: Vec<(u32, f64, f64, f64)> = if shares {
            self.robots
                .iter()
                .filter(|r| r.running())
                .map(|r| (r.id, r.body.x, r.body.y, r.shared))
                .collect()
        } else {
            Vec::new()
        };
        self.read_rings();
        for r in self.robots.iter_mut().filter(|r| r.running()) {
            let (sx, sy) = (
                r.body.x + odor.forward_offset_m * r.body.heading.cos(),
                r.body.y + odor.forward_offset_m * r.body.heading.sin(),
            );
            let c = self.plume.concentration(sx, sy, &self.wind, &mut self.rng);
            self.odor_sensor.respond(&mut r.response, c);
            let reading = self.odor_sensor.reading(r.response, &mut self.odor_rng);
            events.push(TunnelEvent::Odor {
                t,
                robot: r.id,
                value: reading,
            });
            let heading = steering_headings
                .iter()
                .find(|(id, _)| *id == r.id)
                .map_or(r.body.odometry_heading(), |&(_, h)| h);
            let in_plume = match &mut r.adaptive {
                Some(adaptive) => adaptive.judge(reading),
                None => reading > r.threshold,
            };
            let obs = Observation {
                in_plume,
                travelled_m: r.travelled,
                heading,
                above_baseline: reading - r.baseline.mean,
            };
            r.shared = obs.above_baseline;
            let team: Vec<TeamMate> = match &self.relayed {
                Some(relayed) => relayed
                    .iter()
                    .find(|(id, _)| *id == r.id)
                    .map(|(_, mates)| mates.clone())
                    .unwrap_or_default(),
                None => broadcasts
                    .iter()
                    .filter(|b| b.0 != r.id)
                    .map(|&(id, x, y, c)| {
                        TeamMate::seen_from((r.body.x, r.body.y, heading), id, x, y, c)
                    })
                    .collect(),
            };
            let mut io = Io {
                t,
                robot: r.id,
                at: [r.body.x, r.body.y],
                pose: (r.body.x, r.body.y, r.body.heading),
                heading: r.body.heading,
                belief_rng: &mut self.belief_rng,
                odometry_heading: r.body.odometry_heading(),
                wind: &self.wind,
                sensor: &self.sensor,
                low_confidence: self.config.wind_sensor.low_confidence,
                rng: &mut self.rng,
                events: &mut *events,
                team: &team,
            };
            let decision = match &mut r.handler {
                Some(h) => h.decide(
                    &r.ring,
                    &obs,
                    dt,
                    &mut r.algorithm,
                    &self.config.algorithm,
                    &mut io,
                ),
                None => r.algorithm.step(&obs, &mut io),
            };
            match decision {
                // One way of driving at a time: the latest decision's.
                Decision::Steer(h) => {
                    r.heading_command = h;
                    (r.wheels, r.wheels_command) = (None, None);
                }
                Decision::Drive {
                    left_m_s,
                    right_m_s,
                } => (r.wheels, r.wheels_command) = (Some((left_m_s, right_m_s)), None),
                Decision::Turn { differential_m_s } => {
                    (r.wheels, r.wheels_command) = (None, Some(differential_m_s))
                }
                Decision::GiveUp(why) => {
                    r.stopped = Some(why.to_string());
                    events.push(TunnelEvent::GaveUp {
                        t,
                        robot: r.id,
                        reason: why,
                    });
                }
            }
        }
        // Every robot steers around where the others were before anyone moved.
        let positions: Vec<(f64, f64, f64, bool)> = self
            .robots
            .iter()
            .map(|r| (r.body.x, r.body.y, r.body.radius(), r.running()))
            .collect();
        for (i, r) in self.robots.iter_mut().enumerate() {
            if !r.running() {
                continue;
            }
            if let Some((left, right)) = r.wheels {
                // The formation keeps its own distances (its repulsion, 5.1).
                r.travelled = r.body.drive_wheels(left, right, dt);
            } else if let Some(differential) = r.wheels_command {
                r.travelled = r.body.drive_turning(differential, dt);
            } else if let Some(h) = &r.handler {
                let (left, right) = h.wheels(&r.body, r.heading_command, &r.ring, dt);
                r.travelled = r.body.drive_wheels(left, right, dt);
            } else {
                let heading = avoid(i, r.heading_command, &positions);
                r.travelled = r.body.drive(heading, dt);
            }
        }
        if self.config.team.contact == Contact::Rigid {
            separate_robots(&mut self.robots);
        }
        self.steps += 1;
        let t = self.t();
        self.collide(t, events);
        for r in self.robots.iter_mut().filter(|r| r.running()) {
            if !self
                .config
                .arena_contains(r.body.x, r.body.y, r.body.radius())
            {
                r.stopped = Some(Outcome::TOUCHED_WALL.into());
                events.push(TunnelEvent::TouchedWall { t, robot: r.id });
            }
        }
        self.outcome(t)
    }

    /// Every ring-driven robot's ring reading, of where everything is at
    /// the step's start (other robots, stopped ones too, are bodies).
    fn read_rings(&mut self) {
        if !self.robots.iter().any(|r| r.handler.is_some()) {
            return;
        }
        let bodies: Vec<(f64, f64, f64)> = self
            .robots
            .iter()
            .map(|r| (r.body.x, r.body.y, r.body.radius()))
            .collect();
        let arena = (self.config.arena.length_m, self.config.arena.width_m);
        for i in 0..self.robots.len() {
            if self.robots[i].handler.is_none() || !self.robots[i].running() {
                continue;
            }
            let others: Vec<(f64, f64, f64)> = bodies
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != i)
                .map(|(_, &b)| b)
                .collect();
            let around = Surroundings {
                arena,
                obstacles: &self.config.obstacles,
                bodies: &others,
            };
            self.robots[i].ring = InfraredRing.read(&self.robots[i].body, &around);
        }
    }

    /// Bodies that moved into an obstacle are pushed out of it (see
    /// [`crate::obstacles`]); a new contact is a [`TunnelEvent::Collision`].
    fn collide(&mut self, t: f64, events: &mut Vec<TunnelEvent>) {
        if self.config.obstacles.is_empty() {
            return;
        }
        for r in self.robots.iter_mut().filter(|r| r.running()) {
            let touched = crate::obstacles::push_out(&mut r.body, &self.config.obstacles);
            if let (Some(obstacle), false) = (touched, r.in_contact) {
                events.push(TunnelEvent::Collision {
                    t,
                    robot: r.id,
                    obstacle,
                });
            }
            r.in_contact = touched.is_some();
        }
    }

    /// The run's outcome at `t`, if it has one.
    fn outcome(&self, t: f64) -> Option<Outcome> {
        let source = self.source_at(t);
        // Success is the robot's body touching the source area ("physical
        // vicinity of the source", 3.1), as the thesis's supervisor judged
        // it; a point robot must be on the disc.
        let reach_m = source.radius_m + self.config.source.reach_margin_m;
        let reach = |b: &Body| (b.x - source.x).hypot(b.y - source.y) <= reach_m + b.radius();
        let (kind, reason) = if let Some(r) =
            self.robots.iter().find(|r| r.running() && reach(&r.body))
        {
            (
                OutcomeKind::Success,
                format!("robot {} reached the source", r.id),
            )
        } else if self.robots.iter().all(|r| !r.running()) {
            let reasons: Vec<String> = self
                .robots
                .iter()
                .map(|r| r.stopped.clone().unwrap_or_default())
                .collect();
            let reason = if self.robots.len() == 1 {
                reasons[0].clone()
            } else {
                format!("{}{}", Outcome::EVERY_ROBOT_STOPPED, reasons.join("; "))
            };
            (OutcomeKind::Failure, reason)
        } else if self
            .config
            .time_limit_s
            .is_some_and(|limit| self.steps >= (limit / self.config.dt_s).ceil() as u64)
        {
            (OutcomeKind::Failure, Outcome::TIME_LIMIT.into())
        } else if self.config.time_limit_s.is_none() && t >= RUNAWAY_GUARD_S {
            (
                    OutcomeKind::Aborted,
                    format!(
                        "no end after {RUNAWAY_GUARD_S} s simulated (the simulator's guard against a run that never ends; not a time limit of the algorithm)"
                    ),
                )
        } else {
            return None;
        };
        Some(Outcome {
            kind,
            reason,
            time_s: Some(t),
        })
    }
}

/// Pushes the robots' bodies apart where they overlap (`team.contact`;
/// the rule is [`separate_bodies`]'s), stopped robots staying put.
fn separate_robots(robots: &mut [TunnelRobot]) {
    let mut discs: Vec<Disc> = robots
        .iter()
        .map(|r| Disc {
            x: r.body.x,
            y: r.body.y,
            radius: r.body.radius(),
            movable: r.running(),
        })
        .collect();
    if separate_bodies(&mut discs) > 0 {
        for (r, d) in robots.iter_mut().zip(&discs) {
            (r.body.x, r.body.y) = (d.x, d.y);
        }
    }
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
