//! Circles of the odometry, re-integrated under the two global odometry
//! factors.
//!
//! A wheel-diameter mismatch does not only move a circle: it bends it and
//! changes its length. So each recorded step is turned back into wheel
//! travels (d_r = ds + b dtheta / 2, d_l = ds - b dtheta / 2), corrected by
//! a common scale `s` and a right/left imbalance `e`
//! (d_r' = s (1 + e) d_r, d_l' = s (1 - e) d_l) and integrated again. At
//! s = 1, e = 0 the recorded poses come back exactly, whatever integration
//! the robot used, because each step keeps its recorded direction relative
//! to the mid-step heading.

use serde::Serialize;

use super::files::OdometrySample;

/// The robot's odometry calibration as the solve estimates it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OdometryFactors {
    /// Common scale of both wheels' travels (1: the recorded scale is right).
    pub scale: f64,
    /// Right/left imbalance e: the right wheel travels s (1 + e) and the left
    /// s (1 - e) times what was recorded.
    pub imbalance: f64,
}

impl OdometryFactors {
    /// No correction.
    pub const IDENTITY: OdometryFactors = OdometryFactors {
        scale: 1.0,
        imbalance: 0.0,
    };

    /// The right wheel's radius over the left's, relative to what the
    /// odometry assumed: (1 + e) / (1 - e).
    pub fn right_left_radius_ratio(&self) -> f64 {
        (1.0 + self.imbalance) / (1.0 - self.imbalance)
    }
}

/// One recorded step between consecutive samples of a circle.
#[derive(Debug, Clone, Copy)]
struct Step {
    /// Signed distance along the heading, metres.
    ds: f64,
    /// Heading change, radians.
    dtheta: f64,
    /// Direction of the step relative to the mid-step heading, radians.
    side: f64,
}

/// One circle's samples, as recorded.
#[derive(Debug, Clone)]
pub struct Circle {
    /// Its index in the odometry file.
    pub id: i64,
    /// Sample times, seconds.
    pub t: Vec<f64>,
    steps: Vec<Step>,
}

/// A circle re-integrated: positions in its local frame (the first sample
/// at the origin, its heading along +x) and their derivatives by the two
/// factors.
#[derive(Debug, Clone)]
pub struct LocalTrack {
    /// Local positions, metres.
    pub q: Vec<[f64; 2]>,
    /// d q / d scale.
    pub dq_scale: Vec<[f64; 2]>,
    /// d q / d imbalance.
    pub dq_imbalance: Vec<[f64; 2]>,
}

/// A local position at some time with its derivatives by the factors.
#[derive(Debug, Clone, Copy)]
pub struct LocalPoint {
    /// Metres.
    pub q: [f64; 2],
    /// d q / d scale.
    pub dq_scale: [f64; 2],
    /// d q / d imbalance.
    pub dq_imbalance: [f64; 2],
}

fn wrap_pi(a: f64) -> f64 {
    let w = (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
    if w == -std::f64::consts::PI {
        std::f64::consts::PI
    } else {
        w
    }
}

/// Splits the odometry into circles (samples with circle -1 dropped),
/// in order of appearance.
pub fn circles_of(samples: &[OdometrySample]) -> Vec<Circle> {
    let mut out: Vec<(Circle, OdometrySample)> = Vec::new();
    for s in samples.iter().filter(|s| s.circle >= 0) {
        match out.last_mut() {
            Some((c, prev)) if c.id == s.circle => {
                let (dx, dy) = (s.x - prev.x, s.y - prev.y);
                let dtheta = wrap_pi(s.heading - prev.heading);
                let mid = prev.heading + dtheta / 2.0;
                let along = dx * mid.cos() + dy * mid.sin();
                let length = dx.hypot(dy);
                let ds = if along < 0.0 { -length } else { length };
                let side = if length > 0.0 {
                    let direction = if ds < 0.0 {
                        (-dy).atan2(-dx)
                    } else {
                        dy.atan2(dx)
                    };
                    wrap_pi(direction - mid)
                } else {
                    0.0
                };
                c.steps.push(Step { ds, dtheta, side });
                c.t.push(s.t);
                *prev = *s;
            }
            _ => out.push((
                Circle {
                    id: s.circle,
                    t: vec![s.t],
                    steps: Vec::new(),
                },
                *s,
            )),
        }
    }
    out.into_iter().map(|(c, _)| c).collect()
}

impl Circle {
    /// The first and last sample times.
    pub fn span(&self) -> (f64, f64) {
        (self.t[0], *self.t.last().expect("a circle has a sample"))
    }

    /// Path length as recorded, metres.
    pub fn length_m(&self) -> f64 {
        self.steps.iter().map(|s| s.ds.abs()).sum()
    }

    /// Re-integrates the circle under `factors` for a robot of wheel base
    /// `wheel_base_m`.
    pub fn integrate(&self, factors: OdometryFactors, wheel_base_m: f64) -> LocalTrack {
        let (s, e, b) = (factors.scale, factors.imbalance, wheel_base_m);
        let n = self.t.len();
        let mut track = LocalTrack {
            q: Vec::with_capacity(n),
            dq_scale: Vec::with_capacity(n),
            dq_imbalance: Vec::with_capacity(n),
        };
        let (mut q, mut qs, mut qe) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        // Heading and its derivatives.
        let (mut th, mut ths, mut the) = (0.0, 0.0, 0.0);
        track.q.push(q);
        track.dq_scale.push(qs);
        track.dq_imbalance.push(qe);
        for st in &self.steps {
            let dth = s * (st.dtheta + 2.0 * e * st.ds / b);
            let dth_s = st.dtheta + 2.0 * e * st.ds / b;
            let dth_e = 2.0 * s * st.ds / b;
            let dsc = s * (st.ds + e * b * st.dtheta / 2.0);
            let dsc_s = st.ds + e * b * st.dtheta / 2.0;
            let dsc_e = s * b * st.dtheta / 2.0;
            let a = th + dth / 2.0 + st.side;
            let (a_s, a_e) = (ths + dth_s / 2.0, the + dth_e / 2.0);
            let (sa, ca) = a.sin_cos();
            q = [q[0] + dsc * ca, q[1] + dsc * sa];
            qs = [
                qs[0] + dsc_s * ca - dsc * sa * a_s,
                qs[1] + dsc_s * sa + dsc * ca * a_s,
            ];
            qe = [
                qe[0] + dsc_e * ca - dsc * sa * a_e,
                qe[1] + dsc_e * sa + dsc * ca * a_e,
            ];
            th += dth;
            ths += dth_s;
            the += dth_e;
            track.q.push(q);
            track.dq_scale.push(qs);
            track.dq_imbalance.push(qe);
        }
        track
    }
}

impl LocalTrack {
    /// The local point at time `t` (linear between samples); `None` outside
    /// the circle's span.
    pub fn at(&self, times: &[f64], t: f64) -> Option<LocalPoint> {
        let i = segment_index(times, t)?;
        let lerp = |v: &[[f64; 2]]| -> [f64; 2] {
            if i + 1 == times.len() {
                return v[i];
            }
            let w = (t - times[i]) / (times[i + 1] - times[i]);
            [
                v[i][0] + w * (v[i + 1][0] - v[i][0]),
                v[i][1] + w * (v[i + 1][1] - v[i][1]),
            ]
        };
        Some(LocalPoint {
            q: lerp(&self.q),
            dq_scale: lerp(&self.dq_scale),
            dq_imbalance: lerp(&self.dq_imbalance),
        })
    }
}

/// The sample index i with times[i] <= t < times[i + 1] (the last index at
/// the end); `None` outside.
pub(crate) fn segment_index(times: &[f64], t: f64) -> Option<usize> {
    let (first, last) = (*times.first()?, *times.last()?);
    if !(t >= first && t <= last) {
        return None;
    }
    let i = times.partition_point(|&x| x <= t);
    Some(i.saturating_sub(1).min(times.len() - 1))
}
