//! Casting (3.1.1): upwind at an angle beta to the wind until the plume is
//! lost for d_lost, then cross-wind back until odor is hit, then upwind at
//! beta towards the other side. The wind is measured at each switch.

use std::f64::consts::FRAC_PI_2;

use super::{Decision, Observation, PlumeLostFilter, RobotIo};
use crate::wind::random_sign;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum State {
    Upwind,
    Crosswind,
}

/// The casting algorithm driving one robot.
#[derive(Debug, Clone)]
pub struct Casting {
    beta: f64,
    filter: PlumeLostFilter,
    state: State,
    /// +1: the upwind legs turn counter-clockwise of the wind direction.
    side: f64,
    heading: f64,
}

impl Casting {
    /// Starts in the plume: measures the wind, picks a side at random, and
    /// returns the first heading (`beta` in radians).
    pub fn start(beta: f64, d_lost: f64, io: &mut dyn RobotIo) -> (Self, f64) {
        let upwind = io.measure_upwind();
        let side = random_sign(io.rng());
        io.behaviour("upwind", "start");
        let c = Casting {
            beta,
            filter: PlumeLostFilter::new(d_lost),
            state: State::Upwind,
            side,
            heading: upwind + side * beta,
        };
        let heading = c.heading;
        (c, heading)
    }

    /// One step: what the robot sensed in, where to steer out.
    pub fn step(&mut self, obs: &Observation, io: &mut dyn RobotIo) -> Decision {
        match self.state {
            State::Upwind => {
                if self.filter.lost(obs) {
                    let upwind = io.measure_upwind();
                    // Back across the wind, towards where the plume was.
                    self.heading = upwind - self.side * FRAC_PI_2;
                    self.state = State::Crosswind;
                    io.behaviour("crosswind", "plume lost");
                }
            }
            State::Crosswind => {
                if obs.in_plume {
                    let upwind = io.measure_upwind();
                    self.side = -self.side;
                    self.heading = upwind + self.side * self.beta;
                    self.state = State::Upwind;
                    self.filter.reset();
                    io.behaviour("upwind", "odor hit");
                }
            }
        }
        Decision::Steer(self.heading)
    }
}
