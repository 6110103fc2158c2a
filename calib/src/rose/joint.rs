//! Cameras and circle placements refined together (`--joint`).
//!
//! After the separate fits each camera agrees with the reconstruction but
//! not exactly with its neighbours where their views overlap. The joint
//! problem adds, for every camera sample, the distance between the
//! camera's mapping of it and the reconstructed position, with the
//! camera's free parameters as unknowns beside the placements and the
//! odometry factors: the cameras' smooth models and the crossings then
//! correct each other.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::calibrate::CameraCalibration;
use super::files::RoseRecording;
use super::reconstruct::{Reconstruction, RoseOptions};
use super::solver::{self, Block, BlockProblem};
use crate::points::PointPair;
use crate::tsai::solvers::{rms, WorldPlaneProblem};
use crate::tsai::{TsaiCamera, TsaiParameters};

/// Standard deviation of a camera sample against the reconstruction,
/// metres. Half a pixel of detection noise alone is about 2 mm on the
/// floor, but the reconstructed positions carry the odometry's random
/// errors (slip) along each circle: weighted at 2-3 mm, the cameras pulled
/// the pattern towards their own first fits and the global error grew by a
/// third on synthetic patterns; at 1 cm it shrinks slightly.
pub const CAMERA_SAMPLE_SD_M: f64 = 0.01;
/// At most this many samples per camera enter the joint problem (evenly
/// spread in time): neighbouring samples of a track say nearly the same.
const SAMPLES_PER_CAMERA: usize = 1500;

/// What the joint refinement did.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct JointReport {
    /// Iterations of the solve.
    pub iterations: usize,
    /// Wall time, seconds.
    pub seconds: f64,
    /// Pairs of simultaneous samples of one robot in two cameras.
    pub overlap_pairs: usize,
    /// RMS distance between the two cameras' positions of those pairs
    /// before, metres.
    pub overlap_rms_before_m: f64,
    /// The same after.
    pub overlap_rms_after_m: f64,
}

struct CameraBlock {
    /// The camera in its fit's centred frame and that frame's origin.
    camera: TsaiCamera,
    origin: (f64, f64),
    free: Vec<usize>,
    offset: usize,
    /// (circle, t, u, v) of the samples used.
    samples: Vec<(usize, f64, f64, f64)>,
}

struct JointProblem<'a> {
    placement: super::reconstruct::PlacementProblem<'a>,
    placement_parameters: usize,
    cameras: Vec<CameraBlock>,
    plane_z_m: f64,
}

impl JointProblem<'_> {
    fn camera(&self, k: usize, x: &[f64]) -> TsaiCamera {
        let block = &self.cameras[k];
        let mut p = block.camera.params.to_array();
        for (j, &i) in block.free.iter().enumerate() {
            p[i] = x[block.offset + j];
        }
        TsaiCamera {
            sensor: block.camera.sensor,
            params: TsaiParameters::from_array(&p),
        }
    }

    fn map(&self, camera: &TsaiCamera, origin: (f64, f64), u: f64, v: f64) -> [f64; 2] {
        match camera.image_to_world(u, v, self.plane_z_m) {
            Some((x, y)) => [x + origin.0, y + origin.1],
            None => [f64::NAN, f64::NAN],
        }
    }
}

impl BlockProblem for JointProblem<'_> {
    fn parameters(&self) -> usize {
        self.placement_parameters + self.cameras.iter().map(|c| c.free.len()).sum::<usize>()
    }

    fn blocks(&self, x: &[f64], with_jacobian: bool) -> Vec<Block> {
        let px = &x[..self.placement_parameters];
        let mut out = self.placement.blocks(px, with_jacobian);
        let tracks = self.placement.tracks(px);
        let s = 1.0 / CAMERA_SAMPLE_SD_M;
        for (k, block) in self.cameras.iter().enumerate() {
            let camera = self.camera(k, x);
            let varied: Vec<(usize, f64, TsaiCamera)> = if with_jacobian {
                block
                    .free
                    .iter()
                    .enumerate()
                    .map(|(j, &i)| {
                        let mut p = camera.params.to_array();
                        let h = 1e-7 * WorldPlaneProblem::scale(i).max(p[i].abs());
                        p[i] += h;
                        let c = TsaiCamera {
                            sensor: camera.sensor,
                            params: TsaiParameters::from_array(&p),
                        };
                        (block.offset + j, h, c)
                    })
                    .collect()
            } else {
                Vec::new()
            };
            for &(circle, t, u, v) in &block.samples {
                let mut jac = Vec::new();
                let target = self.placement.point(
                    px,
                    &tracks,
                    circle,
                    t,
                    -s,
                    with_jacobian.then_some(&mut jac),
                );
                let mapped = self.map(&camera, block.origin, u, v);
                if !(mapped[0].is_finite() && mapped[1].is_finite()) {
                    // The camera no longer sees the point: a large, finite
                    // residual that no step prefers.
                    out.push(Block {
                        r: [1e3, 1e3],
                        jacobian: Vec::new(),
                        robust: true,
                    });
                    continue;
                }
                for (col, h, c) in &varied {
                    let m = self.map(c, block.origin, u, v);
                    jac.push((
                        *col,
                        [s * (m[0] - mapped[0]) / h, s * (m[1] - mapped[1]) / h],
                    ));
                }
                out.push(Block {
                    r: [s * (mapped[0] - target[0]), s * (mapped[1] - target[1])],
                    jacobian: jac,
                    robust: true,
                });
            }
        }
        out
    }
}

/// RMS distance between simultaneous positions of the robot in two cameras.
fn overlap_disagreement(session: &RoseRecording, cameras: &[TsaiCamera]) -> (usize, f64) {
    let h = session.manifest.marker_height_m;
    let mut distances = Vec::new();
    for a in 0..session.cameras.len() {
        for b in a + 1..session.cameras.len() {
            let (sa, sb) = (&session.cameras[a].samples, &session.cameras[b].samples);
            let mut j = 0;
            for p in sa {
                while j < sb.len() && sb[j].t < p.t - 1e-6 {
                    j += 1;
                }
                if j < sb.len() && (sb[j].t - p.t).abs() <= 1e-6 {
                    let q = sb[j];
                    if let (Some(wa), Some(wb)) = (
                        cameras[a].image_to_world(p.x_image, p.y_image, h),
                        cameras[b].image_to_world(q.x_image, q.y_image, h),
                    ) {
                        distances.push((wa.0 - wb.0).hypot(wa.1 - wb.1));
                    }
                }
            }
        }
    }
    (distances.len(), rms(&distances))
}

/// Refines placements, odometry factors and every camera together, in
/// place; the calibrations' points and error figures follow.
pub fn refine_jointly(
    session: &RoseRecording,
    reconstruction: &mut Reconstruction,
    calibrations: &mut [CameraCalibration],
    options: &RoseOptions,
) -> JointReport {
    let started = Instant::now();
    let before: Vec<TsaiCamera> = calibrations.iter().map(|c| c.fit.camera).collect();
    let (overlap_pairs, overlap_rms_before_m) = overlap_disagreement(session, &before);
    let (placement, mut x) =
        reconstruction.placement_problem(options.wheel_base_m, options.estimate_odometry);
    let placement_parameters = x.len();
    let mut cameras = Vec::new();
    for (k, cal) in calibrations.iter().enumerate() {
        let n = cal.points.len().max(1) as f64;
        let origin = cal.points.iter().fold((0.0, 0.0), |(a, b), p| {
            (a + p.world.0 / n, b + p.world.1 / n)
        });
        let camera = cal.fit.camera.with_world_origin_at(origin.0, origin.1);
        let free: Vec<usize> = TsaiParameters::NAMES
            .iter()
            .enumerate()
            .filter(|(_, name)| {
                cal.fit
                    .report
                    .parameters
                    .get(**name)
                    .is_some_and(|p| !p.fixed)
            })
            .map(|(i, _)| i)
            .collect();
        let all = &reconstruction.camera_samples[k];
        let stride = all.len().div_ceil(SAMPLES_PER_CAMERA).max(1);
        let samples = all
            .iter()
            .step_by(stride)
            .map(|s| (s.circle, s.sample.t, s.sample.x_image, s.sample.y_image))
            .collect();
        let params = camera.params.to_array();
        let offset = x.len();
        x.extend(free.iter().map(|&i| params[i]));
        cameras.push(CameraBlock {
            camera,
            origin,
            free,
            offset,
            samples,
        });
    }
    let problem = JointProblem {
        placement,
        placement_parameters,
        cameras,
        plane_z_m: session.manifest.marker_height_m,
    };
    let solution = solver::solve(&problem, &mut x, 30);
    let fitted: Vec<TsaiCamera> = (0..calibrations.len())
        .map(|k| {
            let origin = problem.cameras[k].origin;
            problem
                .camera(k, &x)
                .with_world_origin_at(-origin.0, -origin.1)
        })
        .collect();
    let factors = problem.placement.factors(&x);
    let tracks = problem.placement.tracks(&x);
    drop(problem);
    reconstruction.factors = factors;
    reconstruction.tracks = tracks;
    for (k, p) in reconstruction.placements.iter_mut().enumerate() {
        (p.x, p.y, p.theta) = (x[3 * k], x[3 * k + 1], x[3 * k + 2]);
    }
    reconstruction.update_residuals();
    let h = session.manifest.marker_height_m;
    for (k, cal) in calibrations.iter_mut().enumerate() {
        cal.fit.camera = fitted[k];
        cal.points = reconstruction.point_pairs(k);
        update_report(cal, h);
    }
    let (_, overlap_rms_after_m) = overlap_disagreement(session, &fitted);
    JointReport {
        iterations: solution.iterations,
        seconds: started.elapsed().as_secs_f64(),
        overlap_pairs,
        overlap_rms_before_m,
        overlap_rms_after_m,
    }
}

/// The fit's error figures and parameter values for its (new) camera and points.
fn update_report(cal: &mut CameraCalibration, plane_z_m: f64) {
    let camera = cal.fit.camera;
    let errors: Vec<(usize, f64)> = cal
        .points
        .iter()
        .enumerate()
        .map(|(i, p): (usize, &PointPair)| {
            let e = camera
                .image_to_world(p.image.0, p.image.1, plane_z_m)
                .map_or(f64::INFINITY, |w| (w.0 - p.world.0).hypot(w.1 - p.world.1));
            (i, e)
        })
        .collect();
    let values: Vec<f64> = errors.iter().map(|e| e.1).collect();
    let reprojection: Vec<f64> = cal
        .points
        .iter()
        .filter_map(|p| {
            camera
                .world_to_image(p.world.0, p.world.1, plane_z_m)
                .map(|(u, v)| (u - p.image.0).hypot(v - p.image.1))
        })
        .collect();
    let r = &mut cal.fit.report;
    r.points = values.len();
    r.points_used = values.len();
    r.rejected.clear();
    r.mean_world_error_m = values.iter().sum::<f64>() / values.len().max(1) as f64;
    r.rms_world_error_m = rms(&values);
    r.max_world_error_m = values.iter().copied().fold(0.0, f64::max);
    r.rms_reprojection_px = rms(&reprojection);
    r.errors_m = errors;
    let params = camera.params.to_array();
    for (i, name) in TsaiParameters::NAMES.iter().enumerate() {
        if let Some(p) = r.parameters.get_mut(*name) {
            p.value = params[i];
        }
    }
    r.warnings.push(
        "jointly refined: standard deviations and cross-validation are those of the separate fit"
            .into(),
    );
}
