//! Robot bodies and how they move: a Khepera III (differential drive) or a
//! holonomic point.

use crate::angle::wrap_angle;
use crate::config::{
    RobotConfig, RobotKind, KHEPERA3_TOP_SPEED_M_S, KHEPERA3_WHEEL_BASE_M,
    KHEPERA3_WHEEL_DIAMETER_M,
};

/// Heading-error gain of the Khepera's steering controller, 1/s.
const STEERING_GAIN: f64 = 6.0;

/// A robot's body in the arena.
#[derive(Debug, Clone, Copy)]
pub struct Body {
    /// Centre, arena frame (m).
    pub x: f64,
    /// Centre, arena frame (m).
    pub y: f64,
    /// Radians counter-clockwise from +x.
    pub heading: f64,
    /// The heading its odometry believes (nominal wheels): the true one
    /// unless its wheels differ.
    odometry_heading: f64,
    kind: RobotKind,
    speed: f64,
    /// Right wheel's true diameter over the nominal minus 1, and the
    /// left's 1 minus it: each wheel takes half the mismatch.
    half_mismatch: f64,
}

impl Body {
    /// A body of `config`'s kind at (x, y), facing `heading`.
    pub fn new(config: &RobotConfig, x: f64, y: f64, heading: f64) -> Self {
        Body {
            x,
            y,
            heading,
            odometry_heading: heading,
            kind: config.kind,
            speed: config.speed_m_s,
            half_mismatch: config.wheel_mismatch_m / (2.0 * KHEPERA3_WHEEL_DIAMETER_M),
        }
    }

    /// The heading the robot believes it has (its odometry's, with the
    /// nominal wheel diameter): what it steers by and turns its wind
    /// readings into the arena frame with. The true heading while its
    /// wheels are equal.
    pub fn odometry_heading(&self) -> f64 {
        self.odometry_heading
    }

    /// Radius of the body (0 for a point).
    pub fn radius(&self) -> f64 {
        self.kind.radius_m()
    }

    /// Moves for `dt` towards `target_heading` (as its odometry sees
    /// headings); returns the distance the centre travelled by its
    /// odometry (the true one while its wheels are equal).
    pub fn drive(&mut self, target_heading: f64, dt: f64) -> f64 {
        match self.kind {
            RobotKind::Point => {
                self.heading = wrap_angle(target_heading);
                self.odometry_heading = self.heading;
                let d = self.speed * dt;
                self.x += d * self.heading.cos();
                self.y += d * self.heading.sin();
                d
            }
            RobotKind::Khepera3 if self.half_mismatch == 0.0 => {
                let d = self.drive_differential(target_heading, dt);
                self.odometry_heading = self.heading;
                d
            }
            RobotKind::Khepera3 => self.drive_mismatched(target_heading, dt),
        }
    }

    /// Moves for `dt` on wheel speeds: the right wheel at the forward
    /// speed plus `differential`, the left at it minus `differential`, on
    /// the Khepera III's wheel base (4.4.2's point robot has the same
    /// wheels and axis); returns the distance the centre travelled.
    pub fn drive_turning(&mut self, differential: f64, dt: f64) -> f64 {
        let omega = 2.0 * differential / KHEPERA3_WHEEL_BASE_M;
        let v = self.speed;
        self.move_on_arc(v, omega, dt);
        // Wheel-commanded algorithms drive with equal wheels.
        self.odometry_heading = self.heading;
        v.abs() * dt
    }

    /// The Khepera's wheel speeds (left, right; m/s) that steer it towards
    /// `target_heading` during the next `dt`, by the heading its odometry
    /// believes: its heading controller's answer, what a Braitenberg
    /// controller takes as bias speeds (eq. 3.31).
    pub fn wheel_speeds(&self, target_heading: f64, dt: f64) -> (f64, f64) {
        self.controller_speeds(self.odometry_heading, target_heading, dt)
    }

    /// The wheel speeds (left, right) the Khepera's motor controller
    /// commands to turn from `heading` towards `target_heading` during
    /// `dt`: a proportional heading controller on wheel speeds limited to
    /// the robot's forward speed, so that it slows down while turning and
    /// turns on the spot for large errors.
    fn controller_speeds(&self, heading: f64, target_heading: f64, dt: f64) -> (f64, f64) {
        let l = KHEPERA3_WHEEL_BASE_M;
        let err = wrap_angle(target_heading - heading);
        let mut omega = STEERING_GAIN * err;
        if (omega * dt).abs() > err.abs() {
            omega = err / dt;
        }
        let v = self.speed * err.cos().max(0.0);
        let (mut left, mut right) = (v - omega * l / 2.0, v + omega * l / 2.0);
        let scale = left.abs().max(right.abs()) / self.speed;
        if scale > 1.0 {
            left /= scale;
            right /= scale;
        }
        (left, right)
    }

    /// The robot's forward speed on straight lines, m/s.
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// Drives the wheels at `left` and `right` m/s for `dt` (each limited to
    /// [`KHEPERA3_TOP_SPEED_M_S`], the pair scaled together; the exact arc
    /// of constant wheel speeds); returns the distance the centre
    /// travelled. A point robot rolls as a Khepera's axle would.
    /// Wheel-commanded algorithms drive with equal wheels.
    pub fn drive_wheels(&mut self, left: f64, right: f64, dt: f64) -> f64 {
        let scale = (left.abs().max(right.abs()) / KHEPERA3_TOP_SPEED_M_S).max(1.0);
        let (left, right) = (left / scale, right / scale);
        let v = (left + right) / 2.0;
        self.move_on_arc(v, (right - left) / KHEPERA3_WHEEL_BASE_M, dt);
        self.odometry_heading = self.heading;
        v.abs() * dt
    }

    /// The same controller by the odometry's heading, the true pose moved
    /// by the true wheels: the right one `1 + half_mismatch` times the
    /// commanded speed, the left `1 - half_mismatch`.
    fn drive_mismatched(&mut self, target_heading: f64, dt: f64) -> f64 {
        let l = KHEPERA3_WHEEL_BASE_M;
        let (left, right) = self.controller_speeds(self.odometry_heading, target_heading, dt);
        self.odometry_heading = wrap_angle(self.odometry_heading + (right - left) / l * dt);
        let (true_left, true_right) = (
            left * (1.0 - self.half_mismatch),
            right * (1.0 + self.half_mismatch),
        );
        self.move_on_arc(
            (true_left + true_right) / 2.0,
            (true_right - true_left) / l,
            dt,
        );
        (left + right).abs() / 2.0 * dt
    }

    /// Equal wheels: the odometry's heading is the true one.
    fn drive_differential(&mut self, target_heading: f64, dt: f64) -> f64 {
        let l = KHEPERA3_WHEEL_BASE_M;
        let (left, right) = self.controller_speeds(self.heading, target_heading, dt);
        let v = (left + right) / 2.0;
        self.move_on_arc(v, (right - left) / l, dt);
        v.abs() * dt
    }

    /// Moves the true pose at forward speed `v` and turn rate `omega` for `dt`.
    fn move_on_arc(&mut self, v: f64, omega: f64, dt: f64) {
        if omega.abs() < 1e-12 {
            self.x += v * dt * self.heading.cos();
            self.y += v * dt * self.heading.sin();
        } else {
            let h1 = self.heading + omega * dt;
            let r = v / omega;
            self.x += r * (h1.sin() - self.heading.sin());
            self.y -= r * (h1.cos() - self.heading.cos());
            self.heading = wrap_angle(h1);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn khepera(mismatch: f64) -> Body {
        let config = RobotConfig {
            wheel_mismatch_m: mismatch,
            ..RobotConfig::default()
        };
        Body::new(&config, 15.5, 2.0, std::f64::consts::PI)
    }

    /// Drives "straight upwind" by odometry for `metres`; returns the
    /// odometry's distance.
    fn drive_upwind(body: &mut Body, metres: f64) -> f64 {
        let dt = 0.032;
        let steps = (metres / (0.106 * dt)).round() as usize;
        (0..steps)
            .map(|_| body.drive(std::f64::consts::PI, dt))
            .sum()
    }

    #[test]
    fn equal_wheels_drive_straight_and_know_their_heading() {
        let mut body = khepera(0.0);
        drive_upwind(&mut body, 14.0);
        assert!((body.y - 2.0).abs() < 1e-9, "{}", body.y);
        assert_eq!(body.odometry_heading(), body.heading);
    }

    #[test]
    fn figure_3_5s_mismatch_bends_a_straight_leg_on_a_45_m_circle() {
        // 0.08 mm on 41 mm wheels: the right wheel 1 + 0.08/82 times as
        // fast as commanded, the left 1 - 0.08/82, so the robot turns at
        // v (0.08/41) / 8.84 cm while its odometry sees no turn: a circle
        // of radius 8.84 cm x 41 mm / 0.08 mm = 45.3 m, counter-clockwise.
        let mut body = khepera(8e-5);
        let s = drive_upwind(&mut body, 14.0);
        let radius = KHEPERA3_WHEEL_BASE_M * KHEPERA3_WHEEL_DIAMETER_M / 8e-5;
        assert!((radius - 45.305).abs() < 1e-3, "{radius}");
        // The odometry believes it drove 14 m straight upwind.
        assert!((s - 14.0).abs() < 0.01, "{s}");
        assert!((body.odometry_heading() - std::f64::consts::PI).abs() < 1e-12);
        // Truly it drove an arc of 14 m (the mean wheel speed is the
        // commanded one) on that circle: turned by s / R, and off the
        // straight line by R (1 - cos(s / R)), 2.15 m, to the robot's left
        // (facing -x, its left is -y).
        let turned = s / radius;
        let off = radius * (1.0 - turned.cos());
        let along = radius * turned.sin();
        assert!((wrap_angle(body.heading - std::f64::consts::PI) - turned).abs() < 1e-9);
        assert!(
            (2.0 - body.y - off).abs() < 1e-6,
            "{} vs {off}",
            2.0 - body.y
        );
        assert!((15.5 - body.x - along).abs() < 1e-6);
        assert!((off - 2.146).abs() < 0.001, "{off}");
        // A 2 m leg, as casting drives between its wind readings, bends
        // 4.4 cm off its chord's end.
        let two = radius * (1.0 - (2.0 / radius).cos());
        assert!((two - 0.044).abs() < 0.001, "{two}");
    }

    #[test]
    fn the_smaller_right_wheel_bends_the_other_way() {
        let (mut left, mut right) = (khepera(8e-5), khepera(-8e-5));
        drive_upwind(&mut left, 5.0);
        drive_upwind(&mut right, 5.0);
        assert!(((left.y - 2.0) + (right.y - 2.0)).abs() < 1e-9);
        assert!(left.y < 2.0 && right.y > 2.0);
    }
}
