//! Surge-spiral (3.1.2): straight upwind until the plume is lost for
//! d_lost, then an Archimedean spiral of gap d_gap, started upwind and
//! turning towards the side the plume most likely is, until odor is hit.

use super::{Decision, Observation, RobotIo, Surge};

#[derive(Debug, Clone, Copy)]
enum State {
    Surge,
    /// Spiral r = b theta about the point where it started; the tangent
    /// there points upwind (`start_heading`).
    Spiral {
        start_heading: f64,
        turn: f64,
        theta: f64,
    },
}

/// The surge-spiral algorithm driving one robot.
#[derive(Debug, Clone)]
pub struct SurgeSpiral {
    /// Spiral parameter b = d_gap / (2 pi): the radius grows by d_gap per turn.
    b: f64,
    surge: Surge,
    state: State,
    heading: f64,
}

impl SurgeSpiral {
    /// Starts in the plume: measures the wind and returns the first heading.
    pub fn start(d_gap: f64, d_lost: f64, io: &mut dyn RobotIo) -> (Self, f64) {
        let (surge, heading) = Surge::start(d_lost, io);
        let s = SurgeSpiral {
            b: d_gap / std::f64::consts::TAU,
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
                if let Some((upwind, turn)) = self.surge.lost(obs, io) {
                    self.state = State::Spiral {
                        start_heading: upwind,
                        turn,
                        theta: 0.0,
                    };
                    self.heading = upwind;
                    io.behaviour("spiral", "plume lost");
                }
            }
            State::Spiral {
                start_heading,
                turn,
                theta,
            } => {
                if obs.in_plume {
                    self.heading = self.surge.resume(io);
                    self.state = State::Surge;
                } else {
                    // Arc length of the spiral: ds = b sqrt(1 + theta^2) dtheta.
                    *theta += obs.travelled_m / (self.b * (1.0 + *theta * *theta).sqrt());
                    // Tangent of (b theta cos(phi), b theta sin(phi)),
                    // phi = start + turn theta: at theta = 0 it is the start heading.
                    self.heading = *start_heading + *turn * (*theta + theta.atan());
                }
            }
        }
        Decision::Steer(self.heading)
    }
}
