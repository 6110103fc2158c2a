//! The crosswind formation (chapter 5, eqs. 5.1-5.8): robots on a line
//! across the wind that share their odor readings and relative positions
//! and keep the line centred on the plume while it drives upwind.
//!
//! Every loop a robot measures the wind and reads its odor sensor; from
//! its team mates' last shared readings and positions relative to it
//! ([`RobotIo::team`]) it computes, in the frame of the wind (y upwind, x
//! to the right facing upwind), an upwind force that keeps it level with
//! the others and a crosswind force that pulls it towards the readings'
//! weighted centre and pushes it away from each mate; the force, turned
//! into its own frame by the measured wind angle, sets its wheel speeds.

use super::{Decision, Observation, RobotIo};
use crate::angle::wrap_angle;
use crate::config::FormationParameters;

/// A mate this close across the wind (metres) repels as if it were this
/// far: eq. 5.4's 1/x_i has no bound, and two robots level across the wind
/// (one behind the other) would otherwise ask for infinite wheel speeds.
const MIN_CROSSWIND_M: f64 = 0.01;

/// What a robot knows of one team mate in a loop: its last shared odor
/// reading and where it is relative to the robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TeamMate {
    /// The mate's id.
    pub robot: u32,
    /// Its last shared reading above its own fresh-air baseline, counts.
    pub reading: f64,
    /// How far ahead of the robot it is, in the robot's frame, metres.
    pub forward_m: f64,
    /// How far to the robot's left it is, metres.
    pub left_m: f64,
}

impl TeamMate {
    /// Mate `robot` at arena point (x, y), its last shared reading
    /// `reading`, as a robot at `from` = (x, y, heading) sees it.
    pub fn seen_from(from: (f64, f64, f64), robot: u32, x: f64, y: f64, reading: f64) -> Self {
        let (dx, dy) = (x - from.0, y - from.1);
        let (sin, cos) = from.2.sin_cos();
        TeamMate {
            robot,
            reading,
            forward_m: dx * cos + dy * sin,
            left_m: -dx * sin + dy * cos,
        }
    }
}

/// One loop's forces (eqs. 5.1-5.6): `(f_u, f_c)` in the wind's frame and
/// `(f_v, f_h)` in the robot's (forward, to its right).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FormationForces {
    /// Upwind force f_u (5.1).
    pub f_u: f64,
    /// Crosswind force f_c (5.2), positive to the right facing upwind.
    pub f_c: f64,
    /// Forward force f_v (5.5).
    pub f_v: f64,
    /// Force to the robot's right f_h (5.6).
    pub f_h: f64,
}

impl FormationForces {
    /// The forces on a robot reading `own` (above its baseline) whose
    /// mates are `team`, the wind coming from `alpha` in its frame
    /// (radians counter-clockwise from its heading).
    pub fn new(p: &FormationParameters, own: f64, team: &[TeamMate], alpha: f64) -> Self {
        let n = (team.len() + 1) as f64;
        let (sin, cos) = alpha.sin_cos();
        let mut sum_y = 0.0;
        let (mut sum_xc, mut sum_c) = (0.0, own.max(0.0));
        let mut sum_inv_x = 0.0;
        for m in team {
            // The mate in the wind's frame: y upwind, x to the right.
            let y = m.forward_m * cos + m.left_m * sin;
            let x = m.forward_m * sin - m.left_m * cos;
            let c = m.reading.max(0.0);
            sum_y += y;
            sum_xc += x * c;
            sum_c += c;
            let x = if x.abs() < MIN_CROSSWIND_M {
                MIN_CROSSWIND_M.copysign(x)
            } else {
                x
            };
            sum_inv_x += 1.0 / x;
        }
        let f_u = p.u + sum_y / n;
        // Nobody smells anything: no pull (5.3 is 0 / 0).
        let f_a = if sum_c > 0.0 { sum_xc / sum_c } else { 0.0 };
        let f_r = sum_inv_x / n;
        let f_c = p.a * f_a - p.r * f_r;
        FormationForces {
            f_u,
            f_c,
            f_v: f_u * cos + f_c * sin,
            f_h: -f_u * sin + f_c * cos,
        }
    }

    /// The wheel speeds (left, right), m/s (eqs. 5.7-5.8).
    pub fn wheels(&self, p: &FormationParameters) -> (f64, f64) {
        (
            p.s_m_s * (p.k_v * self.f_v + p.k_h * self.f_h),
            p.s_m_s * (p.k_v * self.f_v - p.k_h * self.f_h),
        )
    }
}

/// The crosswind formation driving one robot.
#[derive(Debug, Clone)]
pub struct Formation {
    parameters: FormationParameters,
}

impl Formation {
    /// Starts the robot's loop: it drives by wheel speeds from the first
    /// step on; returns the heading it holds until then (the upwind it
    /// measured).
    pub fn start(parameters: FormationParameters, io: &mut dyn RobotIo) -> (Self, f64) {
        let upwind = io.measure_upwind();
        io.behaviour("formation", "start");
        (Formation { parameters }, upwind)
    }

    /// One loop: a wind measurement, the own reading and the mates' last
    /// shared ones, the forces and the wheel speeds.
    pub fn step(&mut self, obs: &Observation, io: &mut dyn RobotIo) -> Decision {
        let alpha = wrap_angle(io.measure_upwind() - obs.heading);
        let forces = FormationForces::new(&self.parameters, obs.above_baseline, io.team(), alpha);
        let (left_m_s, right_m_s) = forces.wheels(&self.parameters);
        Decision::Drive {
            left_m_s,
            right_m_s,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    fn mate(robot: u32, reading: f64, forward_m: f64, left_m: f64) -> TeamMate {
        TeamMate {
            robot,
            reading,
            forward_m,
            left_m,
        }
    }

    /// Robot 2 of three facing upwind (alpha = 0): robot 1 30 cm to its
    /// left and 10 cm ahead reading 80, robot 3 20 cm to its right level
    /// with it reading 20, itself 100. By hand, in the wind's frame
    /// (x to the right facing upwind): x_1 = -0.3, y_1 = 0.1; x_3 = 0.2,
    /// y_3 = 0. f_u = 1 + (0.1 + 0 + 0) / 3 = 1.033333;
    /// f_a = (-0.3 * 80 + 0.2 * 20 + 0 * 100) / 200 = -0.1;
    /// f_r = (1 / -0.3 + 1 / 0.2) / 3 = 0.555556; f_c = -0.1 - 0.1225 *
    /// 0.555556 = -0.168056. Facing upwind, f_v = f_u and f_h = f_c; the
    /// wheels s (f_v +- f_h) = 0.071 * (1.033333 -+ 0.168056):
    /// 0.061435 and 0.085299 m/s (the right wheel faster: it turns left,
    /// towards robot 1's stronger odor).
    #[test]
    fn one_update_facing_upwind_is_the_hand_worked_one() {
        let p = FormationParameters::thesis(0.1225);
        let team = [mate(1, 80.0, 0.1, 0.3), mate(3, 20.0, 0.0, -0.2)];
        let f = FormationForces::new(&p, 100.0, &team, 0.0);
        let close = |a: f64, b: f64| (a - b).abs() < 1e-6;
        assert!(close(f.f_u, 1.033_333), "{f:?}");
        assert!(close(f.f_c, -0.168_056), "{f:?}");
        assert!(close(f.f_v, f.f_u) && close(f.f_h, f.f_c), "{f:?}");
        let (l, r) = f.wheels(&p);
        assert!(close(l, 0.061_435) && close(r, 0.085_299), "{l} {r}");
    }

    /// The same robot turned 90 degrees to the left of upwind: the wind
    /// comes from its right (alpha = -90 degrees), robot 1 is now 30 cm
    /// ahead of it and 10 cm to its right (forward 0.3, left -0.1), robot
    /// 3 20 cm behind (forward -0.2). The wind's frame forces are the
    /// same; in its own frame (5.5-5.6 with alpha = -pi/2) f_v = -f_c =
    /// 0.168056 and f_h = f_u = 1.033333: it turns hard right, back
    /// towards upwind: wheels 0.071 * (0.168056 +- 1.033333) = 0.085299
    /// and -0.061435.
    #[test]
    fn one_update_turned_away_is_rotated_into_the_robot_frame() {
        let p = FormationParameters::thesis(0.1225);
        let team = [mate(1, 80.0, 0.3, -0.1), mate(3, 20.0, -0.2, 0.0)];
        let f = FormationForces::new(&p, 100.0, &team, -FRAC_PI_2);
        let close = |a: f64, b: f64| (a - b).abs() < 1e-6;
        assert!(close(f.f_u, 1.033_333) && close(f.f_c, -0.168_056), "{f:?}");
        assert!(close(f.f_v, 0.168_056) && close(f.f_h, 1.033_333), "{f:?}");
        let (l, r) = f.wheels(&p);
        assert!(close(l, 0.085_299) && close(r, -0.061_435), "{l} {r}");
    }

    #[test]
    fn nobody_smelling_anything_leaves_only_the_repulsion() {
        let p = FormationParameters::thesis(0.1225);
        // Equal spacing either side: the repulsions cancel too.
        let team = [mate(1, 0.0, 0.0, 0.25), mate(3, -1.0, 0.0, -0.25)];
        let f = FormationForces::new(&p, 0.0, &team, 0.0);
        assert_eq!((f.f_u, f.f_c), (1.0, 0.0));
        // A mate level across the wind repels finitely.
        let f = FormationForces::new(&p, 0.0, &[mate(1, 0.0, 0.5, 0.0)], 0.0);
        assert!(f.f_c.is_finite() && f.f_c.abs() > 1.0, "{f:?}");
    }
}
