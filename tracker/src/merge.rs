//! Particles of overlapping cameras merged into one detection per robot.
//!
//! Closest pairs first: two groups of particles join when their closest
//! members are nearer than the merge distance (the thesis: 13 cm, one
//! robot's diameter) and no camera is in both (a camera never sees one
//! robot twice, so two particles of one camera are two robots). A merged
//! position is weighted by each particle's expected accuracy (the image
//! centre counts more than the border).

use crate::world::Particle;

/// One robot seen in one frame, by one camera or several.
#[derive(Debug, Clone, PartialEq)]
pub struct Detection {
    /// World position, metres.
    pub x: f64,
    /// World position, metres.
    pub y: f64,
    /// World heading, radians (accuracy-weighted circular mean).
    pub heading: f64,
    /// Expected standard deviation of the merged position, metres.
    pub sd_m: f64,
    /// The particles it was made of (indices into the input).
    pub particles: Vec<usize>,
}

/// Merges the particles of one frame (all cameras).
pub fn merge_cameras(particles: &[Particle], merge_distance_m: f64) -> Vec<Detection> {
    let n = particles.len();
    let mut group: Vec<usize> = (0..n).collect();
    let mut members: Vec<Vec<usize>> = (0..n).map(|i| vec![i]).collect();
    let mut close: Vec<(f64, usize, usize)> = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            let (a, b) = (&particles[i], &particles[j]);
            let d = (a.x - b.x).hypot(a.y - b.y);
            if a.camera != b.camera && d < merge_distance_m {
                close.push((d, i, j));
            }
        }
    }
    close.sort_by(|a, b| a.0.total_cmp(&b.0).then((a.1, a.2).cmp(&(b.1, b.2))));
    for (_, i, j) in close {
        let (gi, gj) = (group[i], group[j]);
        if gi == gj {
            continue;
        }
        let shares_camera = members[gi].iter().any(|&a| {
            members[gj]
                .iter()
                .any(|&b| particles[a].camera == particles[b].camera)
        });
        if shares_camera {
            continue;
        }
        let moved = std::mem::take(&mut members[gj]);
        for &k in &moved {
            group[k] = gi;
        }
        members[gi].extend(moved);
    }
    members
        .into_iter()
        .filter(|m| !m.is_empty())
        .map(|m| {
            let weights: Vec<f64> = m.iter().map(|&k| 1.0 / particles[k].sd_m.powi(2)).collect();
            let total: f64 = weights.iter().sum();
            let (mut x, mut y, mut c, mut s) = (0.0, 0.0, 0.0, 0.0);
            for (&k, w) in m.iter().zip(&weights) {
                let p = &particles[k];
                x += w * p.x / total;
                y += w * p.y / total;
                c += w * p.heading.cos();
                s += w * p.heading.sin();
            }
            Detection {
                x,
                y,
                heading: s.atan2(c),
                sd_m: total.sqrt().recip(),
                particles: m,
            }
        })
        .collect()
}
