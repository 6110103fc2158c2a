//! The plume-tracking algorithms of the thesis's chapter 3, its
//! robot-centric probabilistic one (4.4) and chapter 5's crosswind
//! formation, one file each.
//!
//! An algorithm sees what a robot senses (binary odor after the threshold,
//! the distance it moved) and may measure the wind through [`RobotIo`]; it
//! answers with a heading to steer to, or gives up. The three of chapter 3
//! share the plume-lost filter ([`PlumeLostFilter`]); the formation also
//! reads its team mates' shared readings and positions ([`RobotIo::team`]),
//! the robot-centric one its odor sensor's counts and its odometry, and
//! both answer with wheel speeds.

mod casting;
mod formation;
mod robot_centric;
mod surge_cast;
mod surge_spiral;

pub use casting::Casting;
pub use formation::{Formation, FormationForces, TeamMate};
pub use robot_centric::{RobotCentric, TARGETS};
pub use surge_cast::SurgeCast;
pub use surge_spiral::SurgeSpiral;

use rand_chacha::ChaCha8Rng;

use crate::angle::wrap_angle;
use crate::config::AlgorithmConfig;

/// What the algorithm knows at a step.
#[derive(Debug, Clone, Copy)]
pub struct Observation {
    /// Concentration above the threshold.
    pub in_plume: bool,
    /// Distance travelled since the previous step.
    pub travelled_m: f64,
    /// The robot's heading (odometry is perfect in simulation).
    pub heading: f64,
    /// The reading above the robot's fresh-air baseline, sensor counts
    /// (what the formation shares and weighs, the c - b of the
    /// robot-centric algorithm's eq. 4.29).
    pub above_baseline: f64,
}

/// What the algorithm decided.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Decision {
    /// Steer to this heading (arena frame).
    Steer(f64),
    /// Drive the wheels at these speeds, m/s (the formation's eqs. 5.7-5.8).
    Drive {
        /// The left wheel's speed.
        left_m_s: f64,
        /// The right wheel's speed.
        right_m_s: f64,
    },
    /// Stop: the algorithm cannot go on (why, in words).
    GiveUp(&'static str),
    /// Drive at the robot's forward speed, turning: the right wheel at
    /// the forward speed plus this, the left at the forward speed minus
    /// this (positive turns left, 0 drives straight), as the robot-centric
    /// algorithm commands its wheels.
    Turn {
        /// Half the difference between the right and the left wheel, m/s.
        differential_m_s: f64,
    },
}

/// The robot's services to its algorithm.
pub trait RobotIo {
    /// Measures the wind; returns the measured upwind direction in the
    /// arena frame (the reading is recorded).
    fn measure_upwind(&mut self) -> f64;
    /// Records a behaviour change.
    fn behaviour(&mut self, behaviour: &'static str, reason: &'static str);
    /// Randomness for choices the thesis leaves open.
    fn rng(&mut self) -> &mut ChaCha8Rng;
    /// The robot's team mates as it knows them this loop: each one's last
    /// shared odor reading and its position relative to the robot (the
    /// thesis's readings over WLAN and relative positions from the camera
    /// system, 5.1-5.2); empty for an algorithm that does not share.
    fn team(&self) -> &[TeamMate];
    /// Where the robot's odometry puts it: x, y and heading (arena frame;
    /// odometry is perfect in simulation). The robot-centric algorithm
    /// uses only its differences.
    fn odometry(&self) -> (f64, f64, f64);
    /// Simulated seconds since the robots were released (the clock of
    /// the robot-centric algorithm's loop).
    fn time_s(&self) -> f64;
    /// Randomness of the probabilistic algorithms (particles, odor hits),
    /// a stream of its own, so that the other algorithms' draws stay
    /// where they were.
    fn belief_rng(&mut self) -> &mut ChaCha8Rng;
}

/// "Plume lost" once the robot has been out of the plume for `d_lost`
/// along its path (the filter of the thesis's Figure 3.10).
#[derive(Debug, Clone, Copy)]
pub struct PlumeLostFilter {
    d_lost: f64,
    out_for: f64,
}

impl PlumeLostFilter {
    /// A filter that declares the plume lost after `d_lost` metres out of it.
    pub fn new(d_lost: f64) -> Self {
        PlumeLostFilter {
            d_lost,
            out_for: 0.0,
        }
    }

    /// Feeds one step; true once the plume counts as lost.
    pub fn lost(&mut self, obs: &Observation) -> bool {
        if obs.in_plume {
            self.out_for = 0.0;
        } else {
            self.out_for += obs.travelled_m;
        }
        self.out_for >= self.d_lost
    }

    /// Back in the plume: the distance out of it starts again from 0.
    pub fn reset(&mut self) {
        self.out_for = 0.0;
    }
}

/// Which side the plume most likely is, from the heading the robot drove
/// and a fresh upwind measurement: +1 counter-clockwise (to the left when
/// facing upwind), -1 clockwise. Driving counter-clockwise of the true
/// upwind direction drifts the robot to its left, leaving the plume on its
/// right, and vice versa.
pub fn plume_side(heading: f64, measured_upwind: f64, io: &mut dyn RobotIo) -> f64 {
    let drift = wrap_angle(heading - measured_upwind);
    if drift > 0.0 {
        -1.0
    } else if drift < 0.0 {
        1.0
    } else {
        crate::wind::random_sign(io.rng())
    }
}

/// The upwind surge that surge-spiral and surge-cast share: straight
/// upwind (as last measured) until the plume is lost for d_lost, and back
/// to it on an odor hit; only how they search for the plume differs.
#[derive(Debug, Clone, Copy)]
struct Surge {
    filter: PlumeLostFilter,
}

impl Surge {
    /// Starts surging (the robot is in the plume): measures the wind and
    /// returns the upwind heading.
    fn start(d_lost: f64, io: &mut dyn RobotIo) -> (Self, f64) {
        let heading = io.measure_upwind();
        io.behaviour("surge", "start");
        let surge = Surge {
            filter: PlumeLostFilter::new(d_lost),
        };
        (surge, heading)
    }

    /// One surging step: once the plume counts as lost, a fresh upwind
    /// measurement and the side the plume most likely is ([`plume_side`]).
    fn lost(&mut self, obs: &Observation, io: &mut dyn RobotIo) -> Option<(f64, f64)> {
        if !self.filter.lost(obs) {
            return None;
        }
        let upwind = io.measure_upwind();
        Some((upwind, plume_side(obs.heading, upwind, io)))
    }

    /// Odor hit while searching: surge again, on a fresh upwind heading.
    fn resume(&mut self, io: &mut dyn RobotIo) -> f64 {
        let heading = io.measure_upwind();
        self.filter.reset();
        io.behaviour("surge", "odor hit");
        heading
    }
}

/// An algorithm instance driving one robot.
#[derive(Debug, Clone)]
pub enum Algorithm {
    /// Casting (3.1.1).
    Casting(Casting),
    /// Surge-spiral (3.1.2).
    SurgeSpiral(SurgeSpiral),
    /// Surge-cast (3.1.3).
    SurgeCast(SurgeCast),
    /// The crosswind formation (5.1).
    Formation(Formation),
    /// The robot-centric probabilistic algorithm (4.4).
    RobotCentric(Box<RobotCentric>),
}

impl Algorithm {
    /// Starts the algorithm (the robot is in the plume): measures the wind
    /// and returns the first heading to steer to.
    pub fn start(config: &AlgorithmConfig, io: &mut dyn RobotIo) -> (Self, f64) {
        match *config {
            AlgorithmConfig::Casting { beta_deg, d_lost_m } => {
                let (a, d) = Casting::start(beta_deg.to_radians(), d_lost_m, io);
                (Algorithm::Casting(a), d)
            }
            AlgorithmConfig::SurgeSpiral { d_gap_m, d_lost_m } => {
                let (a, d) = SurgeSpiral::start(d_gap_m, d_lost_m, io);
                (Algorithm::SurgeSpiral(a), d)
            }
            AlgorithmConfig::SurgeCast { d_cast_m, d_lost_m } => {
                let (a, d) = SurgeCast::start(d_cast_m, d_lost_m, io);
                (Algorithm::SurgeCast(a), d)
            }
            AlgorithmConfig::Formation(p) => {
                let (a, d) = Formation::start(p, io);
                (Algorithm::Formation(a), d)
            }
            AlgorithmConfig::RobotCentric(ref c) => {
                let (a, d) = RobotCentric::start(c, io);
                (Algorithm::RobotCentric(Box::new(a)), d)
            }
        }
    }

    /// One step: what the robot sensed in, where to steer out.
    pub fn step(&mut self, obs: &Observation, io: &mut dyn RobotIo) -> Decision {
        match self {
            Algorithm::Casting(a) => a.step(obs, io),
            Algorithm::SurgeSpiral(a) => a.step(obs, io),
            Algorithm::SurgeCast(a) => a.step(obs, io),
            Algorithm::Formation(a) => a.step(obs, io),
            Algorithm::RobotCentric(a) => a.step(obs, io),
        }
    }
}
