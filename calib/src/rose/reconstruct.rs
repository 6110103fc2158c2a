//! The reconstruction: every circle's rigid placement in the world and the
//! two odometry factors, from the crossings and the references.
//!
//! A circle's local positions q(t) (see [`super::odometry`]) map to the
//! world as w = P + R(theta) q. Each crossing asks that its two passages
//! are one point, each reference that the circle passes through it. First
//! a linear solve with the factors at 1 (unknowns P and (cos, sin) of
//! theta, so no starting guess is needed, and circles that nothing ties
//! show up as a null space of the normal equations); then
//! Levenberg-Marquardt on placements and factors together, with a Cauchy
//! loss on the crossings.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::crossings::{assign_to_circles, find_crossings, CircleSample, Crossing};
use super::error::RoseError;
use super::files::{write_text, Reference, RoseRecording};
use super::odometry::{circles_of, Circle, LocalTrack, OdometryFactors};
use super::solver::{self, Block, BlockProblem};
use crate::points::PointPair;

/// Standard deviation of a crossing's two passages, metres, at a right
/// angle (about a pixel of image noise on either track); flatter crossings
/// are trusted less, by 1 / sin(angle).
pub const CROSSING_SD_M: f64 = 0.004;
/// Standard deviation of a reference position (a marked point), metres.
pub const REFERENCE_SD_M: f64 = 0.002;

/// References closer together than this are one point to the
/// reconstruction: ten times a reference's own standard deviation. Two
/// marks 2 cm apart, each known to 2 mm, leave the pattern's heading
/// uncertain by about 0.14 rad, metres at the far end of the tunnel:
/// nearer marks do not fix it at all.
pub const MIN_REFERENCE_SEPARATION_M: f64 = 10.0 * REFERENCE_SD_M;

/// The most circles one reconstruction places (the start's null-space check
/// is an eigen decomposition of a 4n x 4n matrix).
pub const MAX_CIRCLES: usize = 500;

/// How to reconstruct.
#[derive(Debug, Clone, Copy)]
pub struct RoseOptions {
    /// Wheel base of the robot, metres.
    pub wheel_base_m: f64,
    /// Estimate the odometry's scale and right/left imbalance (default);
    /// without, circles are placed rigidly as recorded.
    pub estimate_odometry: bool,
    /// Crossings of the same two circles within this many seconds on both
    /// passages are one crossing made several by noise.
    pub merge_s: f64,
    /// Iterations of the nonlinear solve.
    pub max_iterations: usize,
}

impl RoseOptions {
    /// Defaults for a robot of wheel base `wheel_base_m`.
    pub fn new(wheel_base_m: f64) -> Self {
        RoseOptions {
            wheel_base_m,
            estimate_odometry: true,
            merge_s: 1.0,
            max_iterations: 100,
        }
    }
}

/// Where one circle lies: the world position of its first sample and the
/// world heading of its local x axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Placement {
    /// Metres.
    pub x: f64,
    /// Metres.
    pub y: f64,
    /// Radians.
    pub theta: f64,
}

/// A reference resolved to a circle index and a time.
#[derive(Debug, Clone, Copy)]
pub struct ResolvedReference {
    /// Index in the circle list.
    pub circle: usize,
    /// Odometry time.
    pub t: f64,
    /// World position, metres.
    pub world: (f64, f64),
}

/// How well one reference agrees with the reconstruction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ReferenceResidual {
    /// The reference's circle (its id in the odometry).
    pub circle: i64,
    /// The odometry time of the reference, seconds.
    pub t: f64,
    /// The marked point, metres.
    pub x: f64,
    /// The marked point, metres.
    pub y: f64,
    /// Distance from the marked point to the reconstructed circle at `t`, metres.
    pub residual_m: f64,
}

/// How well the references agree with the reconstruction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReferenceAgreement {
    /// Each reference, in the file's order.
    pub references: Vec<ReferenceResidual>,
    /// Root mean square of the residuals, metres.
    pub rms_m: f64,
    /// The largest residual, metres.
    pub max_m: f64,
    /// Equations the references give beyond what fixing the placement
    /// needs: two per reference, less 4 (position, heading and the
    /// odometry's scale) or 3 with the odometry as recorded. At 0 the
    /// references are matched exactly whatever their marks' errors: their
    /// residuals check nothing.
    pub redundancy: usize,
}

/// The reconstructed pattern.
#[derive(Debug, Clone)]
pub struct Reconstruction {
    /// The circles, in order of appearance.
    pub circles: Vec<Circle>,
    /// Their placements.
    pub placements: Vec<Placement>,
    /// The estimated odometry factors.
    pub factors: OdometryFactors,
    /// The circles re-integrated under the factors.
    pub tracks: Vec<LocalTrack>,
    /// Every crossing used, from every camera.
    pub crossings: Vec<Crossing>,
    /// The references.
    pub references: Vec<ResolvedReference>,
    /// Per camera, its samples that fall inside a circle.
    pub camera_samples: Vec<Vec<CircleSample>>,
    /// Distance between the two passages of each crossing, metres.
    pub crossing_residuals_m: Vec<f64>,
    /// Distance of each reference from the reconstructed circle, metres.
    pub reference_residuals_m: Vec<f64>,
    /// Whether the odometry's scale and imbalance were estimated (then the
    /// references fix a similarity: placement and scale; else a rigid
    /// placement).
    pub odometry_estimated: bool,
    /// Iterations of the nonlinear solve.
    pub iterations: usize,
    /// Wall time, seconds.
    pub seconds: f64,
}

fn rotate(theta: f64, q: [f64; 2]) -> [f64; 2] {
    let (s, c) = theta.sin_cos();
    [c * q[0] - s * q[1], s * q[0] + c * q[1]]
}

impl Reconstruction {
    /// The world position on circle `circle` (index) at odometry time `t`.
    pub fn world_at(&self, circle: usize, t: f64) -> Option<(f64, f64)> {
        let p = self.tracks[circle].at(&self.circles[circle].t, t)?;
        let pl = self.placements[circle];
        let w = rotate(pl.theta, p.q);
        Some((pl.x + w[0], pl.y + w[1]))
    }

    /// World positions of every odometry sample inside a circle:
    /// (t, circle id, x, y).
    pub fn odometry_world(&self) -> Vec<(f64, i64, f64, f64)> {
        let mut out = Vec::new();
        for (k, c) in self.circles.iter().enumerate() {
            let pl = self.placements[k];
            for (i, &t) in c.t.iter().enumerate() {
                let w = rotate(pl.theta, self.tracks[k].q[i]);
                out.push((t, c.id, pl.x + w[0], pl.y + w[1]));
            }
        }
        out
    }

    /// The image/world pairs of camera `camera`: each of its samples inside
    /// a circle with the reconstructed world position at that time.
    pub fn point_pairs(&self, camera: usize) -> Vec<PointPair> {
        self.camera_samples[camera]
            .iter()
            .filter_map(|s| {
                let world = self.world_at(s.circle, s.sample.t)?;
                Some(PointPair {
                    image: (s.sample.x_image, s.sample.y_image),
                    world,
                })
            })
            .collect()
    }

    /// Each reference's residual, their RMS and largest, and how many
    /// equations beyond the placement's they give.
    pub fn reference_agreement(&self) -> ReferenceAgreement {
        let references: Vec<ReferenceResidual> = self
            .references
            .iter()
            .zip(&self.reference_residuals_m)
            .map(|(r, &residual_m)| ReferenceResidual {
                circle: self.circles[r.circle].id,
                t: r.t,
                x: r.world.0,
                y: r.world.1,
                residual_m,
            })
            .collect();
        let gauge = if self.odometry_estimated { 4 } else { 3 };
        ReferenceAgreement {
            rms_m: crate::tsai::solvers::rms(&self.reference_residuals_m),
            max_m: self
                .reference_residuals_m
                .iter()
                .copied()
                .fold(0.0, f64::max),
            redundancy: (2 * references.len()).saturating_sub(gauge),
            references,
        }
    }

    /// Root mean square of the crossing and reference residuals, metres.
    pub fn residual_rms_m(&self) -> f64 {
        let all: Vec<f64> = self
            .crossing_residuals_m
            .iter()
            .chain(&self.reference_residuals_m)
            .copied()
            .collect();
        crate::tsai::solvers::rms(&all)
    }
}

/// The references as the user wrote them, for messages.
fn list_references(references: &[Reference]) -> String {
    references
        .iter()
        .map(|r| format!("circle {} at ({}, {})", r.circle, r.x, r.y))
        .collect::<Vec<_>>()
        .join("; ")
}

/// The largest distance between two of `points`, metres.
fn largest_separation(points: &[(f64, f64)]) -> f64 {
    let mut largest = 0.0f64;
    for (i, a) in points.iter().enumerate() {
        for b in &points[i + 1..] {
            largest = largest.max((a.0 - b.0).hypot(a.1 - b.1));
        }
    }
    largest
}

/// Checks the references and ties them to circles and times.
///
/// What the references must fix: the crossings tie the circles into one
/// pattern, but leave it free as a whole to move, turn and (with the
/// odometry's scale estimated) grow: a similarity of 4 unknowns, 3 without
/// the scale. A reference gives two equations, its circle's point at its
/// time equal to the marked point. Two references at distinct points give
/// four, and fix the similarity: the vector between them fixes heading and
/// scale, either one the position. Whether the points lie on one line
/// matters not at all (two points always do). What does not fix it:
/// - fewer than two distinct points: one point leaves the pattern free to
///   turn about it (and to grow);
/// - references that all lie on one circle are no less good in general:
///   that circle's placement is fixed by two of its points, and the
///   crossings carry it to the others. Degenerate only when they are one
///   point of the circle, too (the circle passing the same place at
///   their times, as where a circle closes on itself): then the circle's
///   own two points coincide and the pattern turns about them. Checked
///   here on the odometry as recorded (the factors change its shape by
///   parts in a thousand, far below the separation asked for).
fn resolve_references(
    references: &[Reference],
    circles: &[Circle],
    wheel_base_m: f64,
    path: &std::path::Path,
) -> Result<Vec<ResolvedReference>, RoseError> {
    let bad = |reason: String| RoseError::References {
        path: path.to_path_buf(),
        reason,
    };
    let mut out = Vec::new();
    for (i, r) in references.iter().enumerate() {
        let Some(k) = circles.iter().position(|c| c.id == r.circle) else {
            let ids: Vec<i64> = circles.iter().map(|c| c.id).collect();
            let range = match (ids.iter().min(), ids.iter().max()) {
                (Some(a), Some(b)) => format!("the odometry has circles {a}..{b}"),
                _ => "the odometry has no circles".into(),
            };
            return Err(bad(format!(
                "reference {} names circle {}, which is not in the odometry ({range})",
                i + 1,
                r.circle
            )));
        };
        let (start, end) = circles[k].span();
        let t = r.t.unwrap_or(start);
        if !(t >= start && t <= end) {
            return Err(bad(format!(
                "reference {} (circle {}) at t = {t}: the circle runs from {start} to {end} s",
                i + 1,
                r.circle
            )));
        }
        out.push(ResolvedReference {
            circle: k,
            t,
            world: (r.x, r.y),
        });
    }
    let world: Vec<(f64, f64)> = out.iter().map(|r| r.world).collect();
    if largest_separation(&world) < MIN_REFERENCE_SEPARATION_M {
        return Err(bad(format!(
            "{} reference(s) ({}) make fewer than two distinct points: at least two points \
             more than {:.0} cm apart fix the pattern's placement (and its odometry's scale); \
             mark a second reference point",
            references.len(),
            list_references(references),
            MIN_REFERENCE_SEPARATION_M * 100.0
        )));
    }
    if let Some(first) = out
        .first()
        .filter(|f| out.iter().all(|r| r.circle == f.circle))
    {
        let circle = &circles[first.circle];
        let track = circle.integrate(OdometryFactors::IDENTITY, wheel_base_m);
        let local: Vec<(f64, f64)> = out
            .iter()
            .filter_map(|r| track.at(&circle.t, r.t).map(|p| (p.q[0], p.q[1])))
            .collect();
        if largest_separation(&local) < MIN_REFERENCE_SEPARATION_M {
            return Err(bad(format!(
                "the references ({}) all lie on circle {} and at one point of it (the circle \
                 passes there at each of their times): the pattern could turn about that point; \
                 mark a reference on another circle or elsewhere on this one",
                list_references(references),
                circle.id
            )));
        }
    }
    Ok(out)
}

/// The placement problem: 3 unknowns per circle, then scale and imbalance.
pub(crate) struct PlacementProblem<'a> {
    pub(crate) circles: &'a [Circle],
    pub(crate) crossings: &'a [Crossing],
    pub(crate) references: &'a [ResolvedReference],
    pub(crate) wheel_base_m: f64,
    pub(crate) estimate_odometry: bool,
}

impl PlacementProblem<'_> {
    pub(crate) fn factors(&self, x: &[f64]) -> OdometryFactors {
        let n = 3 * self.circles.len();
        if self.estimate_odometry {
            OdometryFactors {
                scale: x[n],
                imbalance: x[n + 1],
            }
        } else {
            OdometryFactors::IDENTITY
        }
    }

    pub(crate) fn tracks(&self, x: &[f64]) -> Vec<LocalTrack> {
        let f = self.factors(x);
        self.circles
            .iter()
            .map(|c| c.integrate(f, self.wheel_base_m))
            .collect()
    }

    /// World point of circle k at t with its Jacobian entries (scaled by `sign`).
    pub(crate) fn point(
        &self,
        x: &[f64],
        tracks: &[LocalTrack],
        k: usize,
        t: f64,
        sign: f64,
        jac: Option<&mut Vec<(usize, [f64; 2])>>,
    ) -> [f64; 2] {
        let p = tracks[k]
            .at(&self.circles[k].t, t)
            .expect("crossing and reference times lie inside their circles");
        let (px, py, th) = (x[3 * k], x[3 * k + 1], x[3 * k + 2]);
        let w = rotate(th, p.q);
        if let Some(jac) = jac {
            jac.push((3 * k, [sign, 0.0]));
            jac.push((3 * k + 1, [0.0, sign]));
            jac.push((3 * k + 2, [-sign * w[1], sign * w[0]]));
            if self.estimate_odometry {
                let n = 3 * self.circles.len();
                let ws = rotate(th, p.dq_scale);
                let we = rotate(th, p.dq_imbalance);
                jac.push((n, [sign * ws[0], sign * ws[1]]));
                jac.push((n + 1, [sign * we[0], sign * we[1]]));
            }
        }
        [px + w[0], py + w[1]]
    }
}

impl BlockProblem for PlacementProblem<'_> {
    fn parameters(&self) -> usize {
        3 * self.circles.len() + if self.estimate_odometry { 2 } else { 0 }
    }

    fn blocks(&self, x: &[f64], with_jacobian: bool) -> Vec<Block> {
        let tracks = self.tracks(x);
        let mut out = Vec::with_capacity(self.crossings.len() + self.references.len());
        for c in self.crossings {
            let sd = CROSSING_SD_M / c.angle_rad.sin();
            let mut jac = Vec::new();
            let wa = self.point(
                x,
                &tracks,
                c.a.0,
                c.a.1,
                1.0 / sd,
                with_jacobian.then_some(&mut jac),
            );
            let wb = self.point(
                x,
                &tracks,
                c.b.0,
                c.b.1,
                -1.0 / sd,
                with_jacobian.then_some(&mut jac),
            );
            out.push(Block {
                r: [(wa[0] - wb[0]) / sd, (wa[1] - wb[1]) / sd],
                jacobian: jac,
                robust: true,
            });
        }
        for r in self.references {
            let mut jac = Vec::new();
            let s = 1.0 / REFERENCE_SD_M;
            let w = self.point(
                x,
                &tracks,
                r.circle,
                r.t,
                s,
                with_jacobian.then_some(&mut jac),
            );
            out.push(Block {
                r: [(w[0] - r.world.0) * s, (w[1] - r.world.1) * s],
                jacobian: jac,
                robust: false,
            });
        }
        out
    }
}

/// The linear start: unknowns (Px, Py, cos theta, sin theta) per circle,
/// factors at 1. Residuals are linear, so one Gauss-Newton step is exact.
struct LinearProblem<'a> {
    circles: &'a [Circle],
    tracks: &'a [LocalTrack],
    crossings: &'a [Crossing],
    references: &'a [ResolvedReference],
}

impl LinearProblem<'_> {
    fn point(
        &self,
        x: &[f64],
        k: usize,
        t: f64,
        sign: f64,
        jac: &mut Vec<(usize, [f64; 2])>,
    ) -> [f64; 2] {
        let q = self.tracks[k]
            .at(&self.circles[k].t, t)
            .expect("times lie inside their circles")
            .q;
        let (px, py, a, b) = (x[4 * k], x[4 * k + 1], x[4 * k + 2], x[4 * k + 3]);
        jac.push((4 * k, [sign, 0.0]));
        jac.push((4 * k + 1, [0.0, sign]));
        jac.push((4 * k + 2, [sign * q[0], sign * q[1]]));
        jac.push((4 * k + 3, [-sign * q[1], sign * q[0]]));
        [px + a * q[0] - b * q[1], py + b * q[0] + a * q[1]]
    }
}

impl BlockProblem for LinearProblem<'_> {
    fn parameters(&self) -> usize {
        4 * self.circles.len()
    }

    fn blocks(&self, x: &[f64], _with_jacobian: bool) -> Vec<Block> {
        let mut out = Vec::new();
        for c in self.crossings {
            let sd = CROSSING_SD_M / c.angle_rad.sin();
            let mut jac = Vec::new();
            let wa = self.point(x, c.a.0, c.a.1, 1.0 / sd, &mut jac);
            let wb = self.point(x, c.b.0, c.b.1, -1.0 / sd, &mut jac);
            out.push(Block {
                r: [(wa[0] - wb[0]) / sd, (wa[1] - wb[1]) / sd],
                jacobian: jac,
                robust: false,
            });
        }
        for r in self.references {
            let s = 1.0 / REFERENCE_SD_M;
            let mut jac = Vec::new();
            let w = self.point(x, r.circle, r.t, s, &mut jac);
            out.push(Block {
                r: [(w[0] - r.world.0) * s, (w[1] - r.world.1) * s],
                jacobian: jac,
                robust: false,
            });
        }
        out
    }
}

/// Circles the normal equations leave undetermined: no equation at all,
/// or a share of a (near) null direction.
fn loose_circles(h: &DMatrix<f64>, per_circle: usize) -> Vec<usize> {
    let n = h.nrows();
    let circles = n / per_circle;
    let diag: Vec<f64> = (0..n).map(|i| h[(i, i)]).collect();
    let mut loose: Vec<usize> = (0..circles)
        .filter(|&k| (0..per_circle).any(|j| diag[per_circle * k + j] <= 0.0))
        .collect();
    // Jacobi scaling, so that the eigenvalues compare across units.
    let scale: Vec<f64> = diag
        .iter()
        .map(|d| if *d > 0.0 { 1.0 / d.sqrt() } else { 0.0 })
        .collect();
    let scaled = DMatrix::from_fn(n, n, |i, j| h[(i, j)] * scale[i] * scale[j]);
    let eigen = scaled.symmetric_eigen();
    for (c, &value) in eigen.eigenvalues.iter().enumerate() {
        if value > 1e-9 {
            continue;
        }
        let v = eigen.eigenvectors.column(c);
        for k in 0..circles {
            let share: f64 = (0..per_circle).map(|j| v[per_circle * k + j].powi(2)).sum();
            if share > 0.01 && diag[per_circle * k] > 0.0 {
                loose.push(k);
            }
        }
    }
    loose.sort_unstable();
    loose.dedup();
    loose
}

/// Reconstructs the pattern of a rose recording.
pub fn reconstruct(
    session: &RoseRecording,
    options: &RoseOptions,
) -> Result<Reconstruction, RoseError> {
    let started = Instant::now();
    let circles = circles_of(&session.odometry);
    if circles.is_empty() {
        return Err(RoseError::Invalid {
            path: session.odometry_path.clone(),
            reason: "no sample belongs to a circle (all have circle -1)".into(),
        });
    }
    if circles.len() > MAX_CIRCLES {
        return Err(RoseError::Invalid {
            path: session.odometry_path.clone(),
            reason: format!(
                "{} circles: the reconstruction places at most {MAX_CIRCLES} at once (is the circle column an index per circle?)",
                circles.len()
            ),
        });
    }
    let references = resolve_references(
        &session.references,
        &circles,
        options.wheel_base_m,
        &session.references_path,
    )?;
    let (odo_start, odo_end) = (
        session.odometry[0].t,
        session.odometry.last().expect("non-empty").t,
    );
    let mut crossings = Vec::new();
    let mut camera_samples = Vec::new();
    for (ci, cam) in session.cameras.iter().enumerate() {
        let (start, end) = (cam.samples[0].t, cam.samples.last().expect("non-empty").t);
        if end < odo_start || start > odo_end {
            return Err(RoseError::ClocksDisjoint {
                camera: cam.camera.name.clone(),
                path: cam.path.clone(),
                track_start: start,
                track_end: end,
                odometry_start: odo_start,
                odometry_end: odo_end,
            });
        }
        let assigned = assign_to_circles(&cam.samples, &circles);
        if assigned.is_empty() {
            return Err(RoseError::CameraSawNoCircle {
                camera: cam.camera.name.clone(),
                path: cam.path.clone(),
                samples: cam.samples.len(),
            });
        }
        crossings.extend(find_crossings(ci, &assigned, options.merge_s));
        camera_samples.push(assigned);
    }
    let crossing_count = |k: usize| {
        crossings
            .iter()
            .filter(|c| c.a.0 == k || c.b.0 == k)
            .count()
    };

    // The linear start, and the circles nothing ties.
    let plain: Vec<LocalTrack> = circles
        .iter()
        .map(|c| c.integrate(OdometryFactors::IDENTITY, options.wheel_base_m))
        .collect();
    let linear = LinearProblem {
        circles: &circles,
        tracks: &plain,
        crossings: &crossings,
        references: &references,
    };
    let zero = vec![0.0; linear.parameters()];
    let blocks = linear.blocks(&zero, true);
    let (h, g) = solver::normal_equations(&linear, &blocks);
    let loose = loose_circles(&h, 4);
    if !loose.is_empty() {
        return Err(RoseError::LooseCircles {
            circles: loose
                .iter()
                .map(|&k| (circles[k].id, crossing_count(k)))
                .collect(),
        });
    }
    let start = h
        .cholesky()
        .map(|c| c.solve(&(-g)))
        .unwrap_or_else(|| DVector::zeros(zero.len()));
    let mut x = Vec::with_capacity(3 * circles.len() + 2);
    for k in 0..circles.len() {
        x.extend([
            start[4 * k],
            start[4 * k + 1],
            start[4 * k + 3].atan2(start[4 * k + 2]),
        ]);
    }
    if options.estimate_odometry {
        x.extend([1.0, 0.0]);
    }
    let problem = PlacementProblem {
        circles: &circles,
        crossings: &crossings,
        references: &references,
        wheel_base_m: options.wheel_base_m,
        estimate_odometry: options.estimate_odometry,
    };
    let solution = solver::solve(&problem, &mut x, options.max_iterations);
    let factors = problem.factors(&x);
    let tracks = problem.tracks(&x);
    let placements: Vec<Placement> = (0..circles.len())
        .map(|k| Placement {
            x: x[3 * k],
            y: x[3 * k + 1],
            theta: x[3 * k + 2],
        })
        .collect();
    let mut rec = Reconstruction {
        circles,
        placements,
        factors,
        tracks,
        crossings,
        references,
        camera_samples,
        crossing_residuals_m: Vec::new(),
        reference_residuals_m: Vec::new(),
        odometry_estimated: options.estimate_odometry,
        iterations: solution.iterations,
        seconds: 0.0,
    };
    rec.update_residuals();
    rec.seconds = started.elapsed().as_secs_f64();
    Ok(rec)
}

impl Reconstruction {
    /// Recomputes the crossing and reference residuals.
    pub(crate) fn update_residuals(&mut self) {
        let rec = &*self;
        let distance =
            |a: Option<(f64, f64)>, b: (f64, f64)| a.map(|a| (a.0 - b.0).hypot(a.1 - b.1));
        let crossing = rec
            .crossings
            .iter()
            .filter_map(|c| distance(rec.world_at(c.a.0, c.a.1), rec.world_at(c.b.0, c.b.1)?))
            .collect();
        let reference = rec
            .references
            .iter()
            .filter_map(|r| distance(rec.world_at(r.circle, r.t), r.world))
            .collect();
        self.crossing_residuals_m = crossing;
        self.reference_residuals_m = reference;
    }

    /// The placement problem of this reconstruction and its parameters.
    pub(crate) fn placement_problem(
        &self,
        wheel_base_m: f64,
        estimate_odometry: bool,
    ) -> (PlacementProblem<'_>, Vec<f64>) {
        let mut x: Vec<f64> = self
            .placements
            .iter()
            .flat_map(|p| [p.x, p.y, p.theta])
            .collect();
        if estimate_odometry {
            x.extend([self.factors.scale, self.factors.imbalance]);
        }
        (
            PlacementProblem {
                circles: &self.circles,
                crossings: &self.crossings,
                references: &self.references,
                wheel_base_m,
                estimate_odometry,
            },
            x,
        )
    }
}

/// Writes the reconstruction: every odometry sample's world position
/// (`t,circle,x,y`).
pub fn write_reconstruction(path: &Path, rec: &Reconstruction) -> Result<(), RoseError> {
    let mut text = String::from("t,circle,x,y\n");
    for (t, circle, x, y) in rec.odometry_world() {
        let _ = writeln!(text, "{t},{circle},{x:.6},{y:.6}");
    }
    write_text(path, text)
}
