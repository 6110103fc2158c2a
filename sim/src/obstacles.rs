//! Obstacles in the tunnel (thesis 3.4): which ones a configuration may
//! have, and what a robot's body does when it drives into one.
//!
//! A body cannot enter an obstacle: after each step's move it is pushed out
//! along the obstacle's outward normal, so that the part of its motion into
//! the obstacle is lost and the rest slides it along the edge (a Khepera
//! pressed against a wall at an angle scrapes along it; head on, it stays).
//! Each new contact is a collision the run records (a behaviour change
//! `collision`, its reason the obstacle's index).

use datasets::Obstacle;

use crate::robot::Body;

/// Pushes `body` out of every obstacle it overlaps (see the module's
/// docs); returns the first obstacle it touched, by index.
pub(crate) fn push_out(body: &mut Body, obstacles: &[Obstacle]) -> Option<usize> {
    let mut touched = None;
    // A body wedged where two obstacles meet (the V of obstacle C) may be
    // pushed from one into the other: a few passes settle it.
    for _ in 0..4 {
        let mut moved = false;
        for (i, o) in obstacles.iter().enumerate() {
            let depth = body.radius() - o.signed_distance(body.x, body.y);
            if depth > 0.0 {
                let (nx, ny) = o.outward_normal(body.x, body.y);
                body.x += nx * depth;
                body.y += ny * depth;
                touched.get_or_insert(i);
                moved = true;
            }
        }
        if !moved {
            break;
        }
    }
    touched
}

#[cfg(test)]
mod tests {
    use super::*;
    use datasets::ObstacleHeight;

    fn wall() -> Obstacle {
        // A wall across the tunnel whose downwind face is at x = 5.
        Obstacle::Rectangle {
            x_m: 4.9,
            y_m: 2.0,
            length_m: 0.2,
            width_m: 2.0,
            angle_deg: 0.0,
            height: ObstacleHeight::Surface,
        }
    }

    fn khepera(x: f64, y: f64, heading: f64) -> Body {
        Body::new(&crate::config::RobotConfig::default(), x, y, heading)
    }

    #[test]
    fn a_body_driving_into_a_wall_at_an_angle_slides_along_it() {
        // 45 degrees into the face: the x part of the motion is lost, the y part kept.
        let mut b = khepera(5.06, 2.0, 0.75 * std::f64::consts::PI);
        let (x, y) = (b.x, b.y);
        b.x -= 0.01;
        b.y += 0.01;
        assert_eq!(push_out(&mut b, &[wall()]), Some(0));
        assert!((b.x - x).abs() < 1e-9, "{}", b.x);
        assert!((b.y - (y + 0.01)).abs() < 1e-12);
        // Clear of it: untouched.
        let mut far = khepera(6.0, 2.0, 0.0);
        assert_eq!(push_out(&mut far, &[wall()]), None);
        assert_eq!((far.x, far.y), (6.0, 2.0));
    }
}
