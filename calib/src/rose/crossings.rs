//! Where the image tracks of two different circles cross.
//!
//! Both passages of a crossing went over the same physical point, so the
//! crossing ties the two circles' placements together. A camera's track is
//! cut into polylines, one per circle and without gaps (a robot leaving the
//! view and coming back is not joined by a straight segment), and every
//! pair of segments from different circles is tested, through a grid over
//! the image so that only neighbours are compared.

use std::collections::HashMap;

use super::files::TrackSample;
use super::odometry::Circle;

/// Crossings flatter than this are left out: along a near-tangent crossing
/// a pixel of noise moves the crossing by many pixels.
pub const MIN_CROSSING_ANGLE_RAD: f64 = 0.26; // 15 degrees

/// One crossing of two circles' tracks in one camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossing {
    /// Index of the camera in the session.
    pub camera: usize,
    /// Index (in the circle list) and passage time of the first circle.
    pub a: (usize, f64),
    /// Index and passage time of the second circle.
    pub b: (usize, f64),
    /// Where in the image, pixels.
    pub image: (f64, f64),
    /// Angle between the two passages, radians in (0, pi/2].
    pub angle_rad: f64,
}

/// A sample of a camera track assigned to a circle.
#[derive(Debug, Clone, Copy)]
pub struct CircleSample {
    /// Index in the circle list.
    pub circle: usize,
    /// The track sample.
    pub sample: TrackSample,
}

/// The track's samples that fall inside a circle's time span, with their
/// circle (the others: the robot was between circles).
pub fn assign_to_circles(track: &[TrackSample], circles: &[Circle]) -> Vec<CircleSample> {
    let spans: Vec<(f64, f64)> = circles.iter().map(Circle::span).collect();
    let mut out = Vec::new();
    let mut k = 0;
    for s in track {
        while k < spans.len() && spans[k].1 < s.t {
            k += 1;
        }
        if k < spans.len() && spans[k].0 <= s.t {
            out.push(CircleSample {
                circle: k,
                sample: *s,
            });
        }
    }
    out
}

/// Consecutive samples of one circle, without a gap.
fn polylines(samples: &[CircleSample]) -> Vec<&[CircleSample]> {
    let mut gaps: Vec<f64> = samples
        .windows(2)
        .filter(|w| w[0].circle == w[1].circle)
        .map(|w| w[1].sample.t - w[0].sample.t)
        .collect();
    if gaps.is_empty() {
        return Vec::new();
    }
    let mid = gaps.len() / 2;
    let typical = *gaps.select_nth_unstable_by(mid, f64::total_cmp).1;
    // A missed frame or two is still one passage; longer is a dropout.
    let max_gap = 3.5 * typical;
    let mut out = Vec::new();
    let mut start = 0;
    for i in 1..=samples.len() {
        let cut = i == samples.len()
            || samples[i].circle != samples[i - 1].circle
            || samples[i].sample.t - samples[i - 1].sample.t > max_gap;
        if cut {
            if i - start >= 2 {
                out.push(&samples[start..i]);
            }
            start = i;
        }
    }
    out
}

/// Intersection parameters (along p, along q) of segments p0-p1 and q0-q1.
fn intersect(p0: (f64, f64), p1: (f64, f64), q0: (f64, f64), q1: (f64, f64)) -> Option<(f64, f64)> {
    let r = (p1.0 - p0.0, p1.1 - p0.1);
    let s = (q1.0 - q0.0, q1.1 - q0.1);
    let denom = r.0 * s.1 - r.1 * s.0;
    if denom.abs() < 1e-12 {
        return None;
    }
    let d = (q0.0 - p0.0, q0.1 - p0.1);
    let u = (d.0 * s.1 - d.1 * s.0) / denom;
    let v = (d.0 * r.1 - d.1 * r.0) / denom;
    // Half-open on both segments, so a crossing at a shared vertex counts once.
    ((0.0..1.0).contains(&u) && (0.0..1.0).contains(&v)).then_some((u, v))
}

/// All crossings of different circles in one camera's assigned samples.
/// Noise can make two tracks cross three times within a few samples; such
/// bursts (same pair, both passages within `merge_s` seconds) become one
/// crossing, the middle one.
pub fn find_crossings(camera: usize, samples: &[CircleSample], merge_s: f64) -> Vec<Crossing> {
    const CELL_PX: f64 = 24.0;
    let lines = polylines(samples);
    // Grid cell -> segments (line index, segment index) touching it.
    let mut grid: HashMap<(i64, i64), Vec<(usize, usize)>> = HashMap::new();
    for (li, line) in lines.iter().enumerate() {
        for si in 0..line.len() - 1 {
            let (a, b) = (line[si].sample, line[si + 1].sample);
            let cell = |v: f64| (v / CELL_PX).floor() as i64;
            for cx in cell(a.x_image.min(b.x_image))..=cell(a.x_image.max(b.x_image)) {
                for cy in cell(a.y_image.min(b.y_image))..=cell(a.y_image.max(b.y_image)) {
                    grid.entry((cx, cy)).or_default().push((li, si));
                }
            }
        }
    }
    let mut found: Vec<Crossing> = Vec::new();
    let mut seen = std::collections::HashSet::new();
    let mut cells: Vec<_> = grid.into_iter().collect();
    cells.sort_by_key(|(k, _)| *k);
    for (_, members) in &cells {
        for (i, &(la, sa)) in members.iter().enumerate() {
            for &(lb, sb) in &members[i + 1..] {
                let (ca, cb) = (lines[la][0].circle, lines[lb][0].circle);
                if ca == cb || !seen.insert((la, sa, lb, sb)) {
                    continue;
                }
                let (a0, a1) = (lines[la][sa].sample, lines[la][sa + 1].sample);
                let (b0, b1) = (lines[lb][sb].sample, lines[lb][sb + 1].sample);
                let Some((u, v)) = intersect(
                    (a0.x_image, a0.y_image),
                    (a1.x_image, a1.y_image),
                    (b0.x_image, b0.y_image),
                    (b1.x_image, b1.y_image),
                ) else {
                    continue;
                };
                let da = (a1.x_image - a0.x_image, a1.y_image - a0.y_image);
                let db = (b1.x_image - b0.x_image, b1.y_image - b0.y_image);
                let cos = ((da.0 * db.0 + da.1 * db.1) / (da.0.hypot(da.1) * db.0.hypot(db.1)))
                    .abs()
                    .min(1.0);
                let angle = cos.acos();
                let ta = a0.t + u * (a1.t - a0.t);
                let tb = b0.t + v * (b1.t - b0.t);
                let image = (a0.x_image + u * da.0, a0.y_image + u * da.1);
                let (first, second) = if ca < cb {
                    ((ca, ta), (cb, tb))
                } else {
                    ((cb, tb), (ca, ta))
                };
                found.push(Crossing {
                    camera,
                    a: first,
                    b: second,
                    image,
                    angle_rad: angle,
                });
            }
        }
    }
    found.sort_by(|x, y| {
        (x.a.0, x.b.0)
            .cmp(&(y.a.0, y.b.0))
            .then(x.a.1.total_cmp(&y.a.1))
    });
    let mut merged = Vec::new();
    let mut i = 0;
    while i < found.len() {
        let mut j = i + 1;
        while j < found.len()
            && (found[j].a.0, found[j].b.0) == (found[i].a.0, found[i].b.0)
            && (found[j].a.1 - found[j - 1].a.1).abs() <= merge_s
            && (found[j].b.1 - found[j - 1].b.1).abs() <= merge_s
        {
            j += 1;
        }
        let burst = &found[i..j];
        // An odd burst is one real crossing; an even one is a touch that
        // noise made into crossings and back: no crossing at all.
        if burst.len() % 2 == 1 {
            let middle = burst[burst.len() / 2];
            if middle.angle_rad >= MIN_CROSSING_ANGLE_RAD {
                merged.push(middle);
            }
        }
        i = j;
    }
    merged
}
