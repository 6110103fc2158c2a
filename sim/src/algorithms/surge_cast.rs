//! Surge-cast (3.1.3): straight upwind until the plume is lost for d_lost,
//! then cross-wind d_cast towards the side the plume most likely is, then
//! back and d_cast beyond to the other side; gives up if neither finds odor.

use std::f64::consts::FRAC_PI_2;

use super::{Decision, Observation, RobotIo, Surge};

#[derive(Debug, Clone, Copy)]
enum State {
    Surge,
    /// Cross-wind towards `side` for `length`, `done` so far.
    Cast {
        heading: f64,
        length: f64,
        done: f64,
        first: bool,
    },
}

/// The surge-cast algorithm driving one robot.
#[derive(Debug, Clone)]
pub struct SurgeCast {
    d_cast: f64,
    surge: Surge,
    state: State,
    heading: f64,
}

impl SurgeCast {
    /// Starts in the plume: measures the wind and returns the first heading.
    pub fn start(d_cast: f64, d_lost: f64, io: &mut dyn RobotIo) -> (Self, f64) {
        let (surge, heading) = Surge::start(d_lost, io);
        let s = SurgeCast {
            d_cast,
            surge,
            state: State::Surge,
            heading,
        };
        (s, heading)
    }

    /// One step: what the robot sensed in, where to steer out.
    pub fn step(&mut self, obs: &Observation, io: &mut dyn RobotIo) -> Decision {
        match &mut self.state {
            State::Surge => {
                if let Some((upwind, side)) = self.surge.lost(obs, io) {
                    self.heading = upwind + side * FRAC_PI_2;
                    self.state = State::Cast {
                        heading: self.heading,
                        length: self.d_cast,
                        done: 0.0,
                        first: true,
                    };
                    io.behaviour("cast", "plume lost");
                }
            }
            State::Cast {
                heading,
                length,
                done,
                first,
            } => {
                if obs.in_plume {
                    self.heading = self.surge.resume(io);
                    self.state = State::Surge;
                } else {
                    *done += obs.travelled_m;
                    if *done >= *length {
                        if !*first {
                            io.behaviour("gave-up", "cast ended without odor on both sides");
                            return Decision::GiveUp("gave up: no odor on either cast");
                        }
                        // Back through the start and as far beyond it.
                        let back = *heading + std::f64::consts::PI;
                        self.heading = back;
                        self.state = State::Cast {
                            heading: back,
                            length: 2.0 * self.d_cast,
                            done: 0.0,
                            first: false,
                        };
                        io.behaviour("cast", "cast ended without odor");
                    }
                }
            }
        }
        Decision::Steer(self.heading)
    }
}
