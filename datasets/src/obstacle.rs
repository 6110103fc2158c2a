//! Obstacles on the arena's floor (thesis 3.4, Figures 3.18-3.21): tall ones
//! that the wind flows around (the hexagonal obstacle at A and B, written
//! as a cylinder) and surface ones the wind passes over (the V-shaped
//! obstacle C, written as two rectangles). Arena frame, metres.

use serde::{Deserialize, Serialize};

/// Whether an obstacle changes the wind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ObstacleHeight {
    /// Taller than the plume: the wind (and the plume with it) flows around
    /// it, turbulent behind it (obstacles A and B, 3.4.1).
    Tall,
    /// Low enough that the wind passes over it unchanged; only the robots
    /// meet it (obstacle C, 3.4.1).
    Surface,
}

/// One obstacle: a cylinder or a rectangle (turned by `angle_deg`).
///
/// ```
/// use datasets::{Obstacle, ObstacleHeight};
/// let post = Obstacle::Cylinder { x_m: 5.0, y_m: 2.0, radius_m: 0.25, height: ObstacleHeight::Tall };
/// assert!(post.contains(5.1, 2.0));
/// assert!((post.distance(5.0, 3.0) - 0.75).abs() < 1e-12);
/// assert_eq!(post.ray(4.0, 2.0, 0.0), Some(0.75));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Obstacle {
    /// An upright cylinder.
    Cylinder {
        /// Centre, along the tunnel.
        x_m: f64,
        /// Centre, across the tunnel.
        y_m: f64,
        /// Radius.
        radius_m: f64,
        /// Whether the wind flows around it.
        height: ObstacleHeight,
    },
    /// A rectangle centred on (`x_m`, `y_m`), `length_m` along its own x
    /// axis and `width_m` across it, the axis turned `angle_deg`
    /// counter-clockwise from the arena's +x.
    Rectangle {
        /// Centre, along the tunnel.
        x_m: f64,
        /// Centre, across the tunnel.
        y_m: f64,
        /// Side along the rectangle's own axis.
        length_m: f64,
        /// Side across it.
        width_m: f64,
        /// The axis's angle from +x, degrees counter-clockwise (0: along the tunnel).
        #[serde(default)]
        angle_deg: f64,
        /// Whether the wind flows around it.
        height: ObstacleHeight,
    },
}

impl Obstacle {
    /// Whether the wind flows around it (tall) or over it (surface).
    pub fn height(&self) -> ObstacleHeight {
        match *self {
            Obstacle::Cylinder { height, .. } | Obstacle::Rectangle { height, .. } => height,
        }
    }

    /// Its centre.
    pub fn centre(&self) -> (f64, f64) {
        match *self {
            Obstacle::Cylinder { x_m, y_m, .. } | Obstacle::Rectangle { x_m, y_m, .. } => {
                (x_m, y_m)
            }
        }
    }

    /// Whether (x, y) is inside it or on its edge.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        self.signed_distance(x, y) <= 0.0
    }

    /// Distance from (x, y) to its edge; 0 inside.
    pub fn distance(&self, x: f64, y: f64) -> f64 {
        self.signed_distance(x, y).max(0.0)
    }

    /// Distance from (x, y) to its edge, negative inside (how deep).
    pub fn signed_distance(&self, x: f64, y: f64) -> f64 {
        match *self {
            Obstacle::Cylinder {
                x_m, y_m, radius_m, ..
            } => (x - x_m).hypot(y - y_m) - radius_m,
            Obstacle::Rectangle {
                length_m, width_m, ..
            } => {
                let (u, v) = self.local(x, y);
                let (dx, dy) = (u.abs() - length_m / 2.0, v.abs() - width_m / 2.0);
                let outside = dx.max(0.0).hypot(dy.max(0.0));
                outside + dx.max(dy).min(0.0)
            }
        }
    }

    /// The unit vector at (x, y) pointing away from the obstacle, across
    /// its nearest edge (the gradient of [`Obstacle::signed_distance`]):
    /// the way out for a body pressed against it.
    pub fn outward_normal(&self, x: f64, y: f64) -> (f64, f64) {
        // Central differences of the signed distance: exact on flat sides
        // and on a cylinder, the bisector at a rectangle's corner.
        const H: f64 = 1e-7;
        let gx = self.signed_distance(x + H, y) - self.signed_distance(x - H, y);
        let gy = self.signed_distance(x, y + H) - self.signed_distance(x, y - H);
        let n = gx.hypot(gy);
        if n > 0.0 {
            (gx / n, gy / n)
        } else {
            // At the very centre every way is out: away from the centre's +x.
            (1.0, 0.0)
        }
    }

    /// Why its numbers describe no obstacle (a size that is not a positive
    /// number, a position or angle that is not a number), if they do not.
    pub fn check(&self) -> Result<(), String> {
        let (x, y) = self.centre();
        let (angle, sizes) = match *self {
            Obstacle::Cylinder { radius_m, .. } => {
                (0.0, [("radius_m", radius_m), ("radius_m", radius_m)])
            }
            Obstacle::Rectangle {
                length_m,
                width_m,
                angle_deg,
                ..
            } => (angle_deg, [("length_m", length_m), ("width_m", width_m)]),
        };
        let position = [x, y, angle];
        if let Some(v) = position.iter().find(|v| !v.is_finite()) {
            return Err(format!("its position and angle must be numbers, got {v}"));
        }
        for (name, v) in sizes {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} must be a positive number, got {v}"));
            }
        }
        Ok(())
    }

    /// Its outline as a polygon, corners counter-clockwise and not
    /// repeated at the end: a rectangle's four turned corners, a
    /// cylinder's circle as `segments` corners (what a figure draws).
    ///
    /// ```
    /// use datasets::{Obstacle, ObstacleHeight};
    /// let wall = Obstacle::Rectangle { x_m: 5.0, y_m: 2.0, length_m: 2.0, width_m: 1.0, angle_deg: 90.0, height: ObstacleHeight::Surface };
    /// let corners = wall.outline(48);
    /// assert_eq!(corners.len(), 4);
    /// // Turned a quarter: 1 m along x, 2 m along y.
    /// assert!((corners[0].0 - 5.5).abs() < 1e-12 && (corners[0].1 - 1.0).abs() < 1e-12);
    /// let post = Obstacle::Cylinder { x_m: 0.0, y_m: 0.0, radius_m: 0.5, height: ObstacleHeight::Tall };
    /// assert!(post.outline(8).iter().all(|(x, y)| (x.hypot(*y) - 0.5).abs() < 1e-12));
    /// ```
    pub fn outline(&self, segments: usize) -> Vec<(f64, f64)> {
        match *self {
            Obstacle::Cylinder {
                x_m, y_m, radius_m, ..
            } => (0..segments.max(3))
                .map(|k| {
                    let a = k as f64 / segments.max(3) as f64 * std::f64::consts::TAU;
                    (x_m + radius_m * a.cos(), y_m + radius_m * a.sin())
                })
                .collect(),
            Obstacle::Rectangle {
                x_m,
                y_m,
                length_m,
                width_m,
                angle_deg,
                ..
            } => {
                let (s, c) = angle_deg.to_radians().sin_cos();
                [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                    .iter()
                    .map(|(u, v)| {
                        let (a, b) = (u * length_m / 2.0, v * width_m / 2.0);
                        (x_m + a * c - b * s, y_m + a * s + b * c)
                    })
                    .collect()
            }
        }
    }

    /// The smallest axis-aligned box holding it: (x_min, y_min, x_max, y_max).
    pub fn bounds(&self) -> (f64, f64, f64, f64) {
        match *self {
            Obstacle::Cylinder {
                x_m, y_m, radius_m, ..
            } => (
                x_m - radius_m,
                y_m - radius_m,
                x_m + radius_m,
                y_m + radius_m,
            ),
            Obstacle::Rectangle {
                x_m,
                y_m,
                length_m,
                width_m,
                angle_deg,
                ..
            } => {
                let a = angle_deg.to_radians();
                let (c, s) = (a.cos().abs(), a.sin().abs());
                let hx = (length_m * c + width_m * s) / 2.0;
                let hy = (length_m * s + width_m * c) / 2.0;
                (x_m - hx, y_m - hy, x_m + hx, y_m + hy)
            }
        }
    }

    /// How far a ray from (x, y) heading `direction` (radians from +x)
    /// travels before it meets the obstacle's edge; `None` if it misses.
    /// A ray from inside meets the edge on its way out.
    pub fn ray(&self, x: f64, y: f64, direction: f64) -> Option<f64> {
        let (dx, dy) = (direction.cos(), direction.sin());
        let hit = match *self {
            Obstacle::Cylinder {
                x_m, y_m, radius_m, ..
            } => {
                // |p + t d - c|^2 = r^2 with |d| = 1.
                let (px, py) = (x - x_m, y - y_m);
                let b = px * dx + py * dy;
                let c = px * px + py * py - radius_m * radius_m;
                let disc = b * b - c;
                if disc < 0.0 {
                    return None;
                }
                let root = disc.sqrt();
                [-b - root, -b + root].into_iter().find(|t| *t >= 0.0)
            }
            Obstacle::Rectangle {
                length_m,
                width_m,
                angle_deg,
                ..
            } => {
                // Slabs in the rectangle's own frame.
                let (u, v) = self.local(x, y);
                let a = angle_deg.to_radians();
                let (du, dv) = (dx * a.cos() + dy * a.sin(), -dx * a.sin() + dy * a.cos());
                let mut enter = f64::NEG_INFINITY;
                let mut leave = f64::INFINITY;
                for (p, d, half) in [(u, du, length_m / 2.0), (v, dv, width_m / 2.0)] {
                    if d.abs() < 1e-15 {
                        if p.abs() > half {
                            return None;
                        }
                    } else {
                        let (t0, t1) = ((-half - p) / d, (half - p) / d);
                        enter = enter.max(t0.min(t1));
                        leave = leave.min(t0.max(t1));
                    }
                }
                if enter > leave || leave < 0.0 {
                    None
                } else if enter >= 0.0 {
                    Some(enter)
                } else {
                    Some(leave)
                }
            }
        };
        hit
    }

    /// (x, y) in the rectangle's own frame (centre at 0, axis along u);
    /// for a cylinder, relative to its centre.
    fn local(&self, x: f64, y: f64) -> (f64, f64) {
        match *self {
            Obstacle::Cylinder { x_m, y_m, .. } => (x - x_m, y - y_m),
            Obstacle::Rectangle {
                x_m,
                y_m,
                angle_deg,
                ..
            } => {
                let a = angle_deg.to_radians();
                let (px, py) = (x - x_m, y - y_m);
                (px * a.cos() + py * a.sin(), -px * a.sin() + py * a.cos())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn turned_square() -> Obstacle {
        // A 1 m square turned 45 degrees: its corners on the axes at sqrt(0.5).
        Obstacle::Rectangle {
            x_m: 0.0,
            y_m: 0.0,
            length_m: 1.0,
            width_m: 1.0,
            angle_deg: 45.0,
            height: ObstacleHeight::Surface,
        }
    }

    #[test]
    fn a_turned_rectangles_corner_lies_on_the_axis() {
        let sq = turned_square();
        let corner = 0.5f64.sqrt();
        assert!(sq.signed_distance(corner, 0.0).abs() < 1e-12);
        assert!(sq.contains(corner - 0.01, 0.0));
        assert!(!sq.contains(corner + 0.01, 0.0));
        // Straight at the corner from 2 m out along +x, looking back.
        let t = sq.ray(2.0, 0.0, std::f64::consts::PI).unwrap();
        assert!((t - (2.0 - corner)).abs() < 1e-12, "{t}");
        // Looking away misses.
        assert_eq!(sq.ray(2.0, 0.0, 0.0), None);
    }

    #[test]
    fn inside_a_rectangle_the_distance_is_negative_and_the_ray_leaves() {
        let r = Obstacle::Rectangle {
            x_m: 1.0,
            y_m: 1.0,
            length_m: 2.0,
            width_m: 0.5,
            angle_deg: 0.0,
            height: ObstacleHeight::Tall,
        };
        assert!((r.signed_distance(1.0, 1.0) + 0.25).abs() < 1e-12);
        assert!((r.ray(1.0, 1.0, 0.0).unwrap() - 1.0).abs() < 1e-12);
        assert!((r.distance(3.0, 2.25) - 2f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn a_ray_that_passes_beside_a_cylinder_misses_it() {
        let c = Obstacle::Cylinder {
            x_m: 0.0,
            y_m: 0.0,
            radius_m: 0.1,
            height: ObstacleHeight::Tall,
        };
        assert_eq!(c.ray(-1.0, 0.2, 0.0), None);
        assert!((c.ray(-1.0, 0.0, 0.0).unwrap() - 0.9).abs() < 1e-12);
    }

    #[test]
    fn a_turned_squares_box_and_normals() {
        let sq = turned_square();
        let corner = 0.5f64.sqrt();
        let (x0, y0, x1, y1) = sq.bounds();
        for (got, want) in [(x0, -corner), (y0, -corner), (x1, corner), (y1, corner)] {
            assert!((got - want).abs() < 1e-12, "{got} {want}");
        }
        // Beside the side facing (+x, +y): the normal is that side's, (1, 1)/sqrt(2).
        let (nx, ny) = sq.outward_normal(0.5, 0.5);
        assert!((nx - 0.5f64.sqrt()).abs() < 1e-6 && (ny - 0.5f64.sqrt()).abs() < 1e-6);
        let c = Obstacle::Cylinder {
            x_m: 1.0,
            y_m: 1.0,
            radius_m: 0.5,
            height: ObstacleHeight::Tall,
        };
        let (nx, ny) = c.outward_normal(1.0, 0.2);
        assert!(nx.abs() < 1e-6 && (ny + 1.0).abs() < 1e-6);
    }

    #[test]
    fn obstacles_read_as_a_sweep_writes_them() {
        let text = r#"{"shape": "rectangle", "x_m": 10.0, "y_m": 2.0, "length_m": 1.0,
            "width_m": 0.1, "angle_deg": 30.0, "height": "surface"}"#;
        let o: Obstacle = serde_json::from_str(text).unwrap();
        assert_eq!(o.height(), ObstacleHeight::Surface);
        let json = serde_json::to_string(&o).unwrap();
        assert_eq!(serde_json::from_str::<Obstacle>(&json).unwrap(), o);
    }
}
