//! Fitting a [`TsaiCamera`] to image/world point pairs.
//!
//! The problem ([`problem`]) is separate from the solvers: an initial
//! estimate from a plane homography ([`init`]), a seeded particle swarm
//! within the stated bounds ([`pso`]), and Levenberg-Marquardt on the
//! world-plane residuals ([`lm`]); for the maximum-error objective the
//! minimax refinement follows ([`minimax`]: L_p continuation, Lawson's
//! algorithm, a Nelder-Mead polish). Same points, options and seed give
//! the same parameters to the last bit.

pub mod init;
pub mod lm;
pub mod minimax;
pub mod problem;
pub mod pso;

use std::time::Instant;

use nalgebra::DMatrix;
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use self::init::{initial_parameters, ScaleHint};
use self::problem::{Parameterization, WorldPlaneProblem};
use self::pso::ObjectiveCost;
use crate::points::PointPair;
use crate::tsai::{SensorConstants, TsaiCamera, TsaiParameters};

/// What the fit minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Objective {
    /// Root-mean-square world-plane error (least squares).
    Rms,
    /// Maximum world-plane error over all points (the lab's 2009 PSO).
    Max,
}

/// The lens distortion model to fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Distortion {
    /// Tsai's single radial term (kappa1), as SwisTrack reads it.
    K1,
    /// Two radial terms: undistorted = distorted (1 + kappa1 r^2 + kappa2 r^4).
    K1k2,
}

/// The camera's mounting height above the floor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Height {
    /// Known: Tz is fixed at it (the lab's convention: for a camera looking
    /// nearly straight down, Tz is its height above the floor).
    Fixed(f64),
    /// Bounded: Tz is searched within [lo, hi] and kept there.
    Range(f64, f64),
    Unknown,
}

#[derive(Debug, Clone)]
pub struct FitOptions {
    pub sensor: SensorConstants,
    /// Height of the calibrated markers above the floor (the plane z = h).
    pub plane_z_m: f64,
    pub height: Height,
    /// Focal length from the lens's datasheet; the search stays within 20 % of it.
    pub focal_mm: Option<f64>,
    pub objective: Objective,
    /// The lens model (default: Tsai's single radial term).
    pub distortion: Distortion,
    /// Huber loss with this scale (metres) instead of squares.
    pub huber_m: Option<f64>,
    /// Reject points whose error exceeds this many RMS errors (repeatedly).
    pub reject_beyond_rms: Option<f64>,
    pub seed: u64,
    pub particles: usize,
    pub iterations: u64,
    /// Folds of the cross-validation (0 or 1: none).
    pub folds: usize,
}

impl FitOptions {
    pub fn new(sensor: SensorConstants) -> Self {
        FitOptions {
            sensor,
            plane_z_m: 0.0,
            height: Height::Unknown,
            focal_mm: None,
            objective: Objective::Rms,
            distortion: Distortion::K1,
            huber_m: None,
            reject_beyond_rms: None,
            seed: 0,
            particles: 40,
            iterations: 150,
            folds: 5,
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum FitError {
    #[error("{0} point pairs; the fit needs at least {1}")]
    TooFewPoints(usize, usize),
    #[error("the world points lie on a line; a plane's calibration needs points spread in two directions")]
    Collinear,
    #[error("point {index}: {what} is not a finite number")]
    NotFinite { index: usize, what: &'static str },
    #[error("state the camera height (--camera-height-m or a range) or the focal length (--focal-mm): looking almost straight down, the two cannot be told apart")]
    NeedScale,
    #[error("bad option: {0}")]
    Option(String),
    #[error("no initial estimate: the points do not fit a plane seen by a camera ({0})")]
    NoInitialEstimate(&'static str),
    #[error("the particle swarm failed: {0}")]
    Search(String),
}

/// One parameter with its standard deviation.
#[derive(Debug, Clone, Serialize)]
pub struct ParameterEstimate {
    pub value: f64,
    /// From the Jacobian at the optimum; 0 for a fixed parameter.
    pub sd: f64,
    pub fixed: bool,
}

/// A point left out of the fit.
#[derive(Debug, Clone, Serialize)]
pub struct RejectedPoint {
    pub index: usize,
    pub error_m: f64,
}

/// The honest figures of a fit.
#[derive(Debug, Clone, Serialize)]
pub struct FitReport {
    pub points: usize,
    pub points_used: usize,
    pub objective: Objective,
    /// The lens model fitted.
    pub distortion: Distortion,
    pub mean_world_error_m: f64,
    pub rms_world_error_m: f64,
    pub max_world_error_m: f64,
    pub rms_reprojection_px: f64,
    /// Mean RMS world error on held-out points over the folds.
    pub cross_validation_rms_m: Option<f64>,
    pub folds: usize,
    pub parameters: std::collections::BTreeMap<String, ParameterEstimate>,
    pub rejected: Vec<RejectedPoint>,
    pub warnings: Vec<String>,
    /// World error of every used point, in input order (for plots).
    #[serde(skip)]
    pub errors_m: Vec<(usize, f64)>,
    pub seconds: f64,
}

#[derive(Debug, Clone)]
pub struct TsaiFit {
    pub camera: TsaiCamera,
    pub report: FitReport,
}

/// One used point's world-plane residual.
#[derive(Debug, Clone, Copy)]
pub struct Residual {
    pub index: usize,
    pub image: (f64, f64),
    /// Mapped minus true world position, metres (`None` if it did not map).
    pub world_error: Option<(f64, f64)>,
    pub error_m: f64,
}

impl TsaiFit {
    /// The residual of every point the fit used, in input order.
    pub fn residuals(&self, points: &[PointPair], plane_z_m: f64) -> Vec<Residual> {
        self.report
            .errors_m
            .iter()
            .map(|&(index, error_m)| {
                let p = points[index];
                let world_error = self
                    .camera
                    .image_to_world(p.image.0, p.image.1, plane_z_m)
                    .map(|(x, y)| (x - p.world.0, y - p.world.1));
                Residual {
                    index,
                    image: p.image,
                    world_error,
                    error_m,
                }
            })
            .collect()
    }
}

/// Refuses non-finite values, fewer pairs than free parameters (at least
/// 6) and collinear world points.
fn check_input(points: &[PointPair], free: usize) -> Result<(), FitError> {
    for (index, p) in points.iter().enumerate() {
        for (what, v) in [
            ("x_image", p.image.0),
            ("y_image", p.image.1),
            ("x_world", p.world.0),
            ("y_world", p.world.1),
        ] {
            if !v.is_finite() {
                return Err(FitError::NotFinite { index, what });
            }
        }
    }
    // Each pair gives two equations; ask for one pair per parameter so the
    // fit is overdetermined and the standard deviations mean something.
    let needed = free.max(6);
    if points.len() < needed {
        return Err(FitError::TooFewPoints(points.len(), needed));
    }
    let (l1, l2) = crate::points::principal_spread(points.iter().map(|p| p.world));
    if !(l1 > 0.0) || l2 / l1 < 1e-8 {
        return Err(FitError::Collinear);
    }
    Ok(())
}

/// Fits Tsai's model to `points`.
///
/// The fit runs in a frame whose origin lies under the points' centroid and
/// the camera is then moved back to the points' frame. There Tz is the
/// camera's height above the floor for a camera looking nearly straight
/// down at its points, which is what a stated height (`Height`) means; in
/// the points' own frame a tilt of a degree moves Tz of a camera 16 m from
/// the origin by 28 cm. The standard deviations of tx, ty, tz are those of
/// the centred frame.
pub fn fit_tsai(points: &[PointPair], options: &FitOptions) -> Result<TsaiFit, FitError> {
    let n = points.len().max(1) as f64;
    let origin = points.iter().fold((0.0, 0.0), |(a, b), p| {
        (a + p.world.0 / n, b + p.world.1 / n)
    });
    let origin = if origin.0.is_finite() && origin.1.is_finite() {
        origin
    } else {
        (0.0, 0.0) // the check of the points names the bad one
    };
    let centred: Vec<PointPair> = points
        .iter()
        .map(|p| PointPair {
            image: p.image,
            world: (p.world.0 - origin.0, p.world.1 - origin.1),
        })
        .collect();
    let mut fit = fit_centred(&centred, options)?;
    fit.camera = fit.camera.with_world_origin_at(-origin.0, -origin.1);
    for (name, value) in [
        ("tx", fit.camera.params.tx),
        ("ty", fit.camera.params.ty),
        ("tz", fit.camera.params.tz),
    ] {
        if let Some(p) = fit.report.parameters.get_mut(name) {
            p.value = value;
        }
    }
    Ok(fit)
}

/// [`fit_tsai`] on points centred under the camera.
fn fit_centred(points: &[PointPair], options: &FitOptions) -> Result<TsaiFit, FitError> {
    let started = Instant::now();
    let s = options.sensor;
    if !(s.dx_mm > 0.0
        && s.dy_mm > 0.0
        && s.ncx > 0.0
        && s.nfx > 0.0
        && s.width_px > 0
        && s.height_px > 0)
    {
        return Err(FitError::Option(
            "sensor constants (pixel size, image size) must be positive".into(),
        ));
    }
    if let Some(f) = options.focal_mm {
        if !(f > 0.0 && f.is_finite()) {
            return Err(FitError::Option(format!("focal length {f} mm")));
        }
    }
    let mut free = [true; TsaiParameters::COUNT];
    free[TsaiParameters::KAPPA2] = options.distortion == Distortion::K1k2;
    let mut warnings = Vec::new();
    let hint_height = match options.height {
        Height::Fixed(h) => {
            free[5] = false;
            Some(h)
        }
        Height::Range(lo, hi) => {
            if !(lo < hi && lo > options.plane_z_m) {
                return Err(FitError::Option(format!(
                    "camera height range {lo}..{hi} m (must be increasing and above the marker plane)"
                )));
            }
            Some((lo + hi) / 2.0)
        }
        Height::Unknown => None,
    };
    if let Some(h) = hint_height {
        if !(h > options.plane_z_m && h.is_finite()) {
            return Err(FitError::Option(format!(
                "camera height {h} m must be above the marker plane at {} m",
                options.plane_z_m
            )));
        }
    }
    if hint_height.is_none() && options.focal_mm.is_none() {
        return Err(FitError::NeedScale);
    }
    check_input(points, free.iter().filter(|f| **f).count())?;

    let (w, h) = (s.width_px as f64, s.height_px as f64);
    let outside = points
        .iter()
        .filter(|p| !(p.image.0 >= 0.0 && p.image.0 <= w && p.image.1 >= 0.0 && p.image.1 <= h))
        .count();
    if outside > 0 {
        warnings.push(format!(
            "{outside} point(s) lie outside the {}x{} image",
            s.width_px, s.height_px
        ));
    }

    let hint = ScaleHint {
        focal_mm: options.focal_mm,
        height_m: hint_height,
    };
    let mut start = initial_parameters(points, s, options.plane_z_m, hint)
        .ok_or(FitError::NoInitialEstimate("degenerate homography"))?;
    if let Height::Fixed(height) = options.height {
        start.tz = height;
    }
    let mut parameterization = Parameterization {
        base: start.to_array(),
        free,
        lens_height: match options.height {
            Height::Fixed(h) => Some(h),
            _ => None,
        },
    };
    let (mut lower, mut upper) = bounds(&start, options, &parameterization);

    // Points in use (outlier rejection shrinks this set).
    let mut used: Vec<usize> = (0..points.len()).collect();
    let mut rejected: Vec<RejectedPoint> = Vec::new();
    let mut subset: Vec<PointPair> = points.to_vec();
    let mut best = parameterization.free_values(&start.to_array());

    for round in 0..4 {
        let problem = WorldPlaneProblem {
            points: &subset,
            sensor: s,
            plane_z_m: options.plane_z_m,
            parameterization: parameterization.clone(),
            weights: None,
        };
        if round == 0 {
            // Global search, then keep the better of it and the estimate.
            let cost = ObjectiveCost {
                problem: &problem,
                objective: options.objective,
            };
            let start_cost = cost.value(&best);
            let (found, found_cost) = pso::search(
                cost,
                (lower.clone(), upper.clone()),
                options.particles,
                options.iterations,
                options.seed,
            )
            .map_err(|e| FitError::Search(e.to_string()))?;
            if found_cost < start_cost {
                best = found;
            }
        }
        best = local_refinement(&problem, &best, options);
        // Least squares is unbounded; a stated height range is not. Seen
        // from straight above, the lens height and the focal length trade
        // off almost freely, so the search may leave the range at no gain:
        // then the bound is kept quietly. Only a bound that costs accuracy
        // is worth a warning.
        if let (Height::Range(lo, hi), true) = (options.height, parameterization.free[5]) {
            let full = parameterization.full(&best);
            let wanted = TsaiParameters::from_array(&full).lens_height();
            if wanted < lo || wanted > hi {
                let bound = wanted.clamp(lo, hi);
                let free_rms = problem::rms(&problem.errors(&best));
                parameterization.base = full;
                parameterization.free[5] = false;
                parameterization.lens_height = Some(bound);
                free[5] = false;
                let full = parameterization.full(&parameterization.free_values(&full));
                (lower, upper) = bounds(&start, options, &parameterization);
                let fixed = WorldPlaneProblem {
                    parameterization: parameterization.clone(),
                    ..problem.clone()
                };
                best = local_refinement(&fixed, &parameterization.free_values(&full), options);
                let bound_rms = problem::rms(&fixed.errors(&best));
                if bound_rms > 1.01 * free_rms + HEIGHT_INDIFFERENCE_M {
                    warnings.push(format!(
                        "the points put the lens {wanted:.4} m above the floor (rms {:.1} mm), outside the stated range {lo}..{hi} m; at {bound} m the rms is {:.1} mm: check the range and the marker height ({} m), or state only the focal length",
                        free_rms * 1e3,
                        bound_rms * 1e3,
                        options.plane_z_m
                    ));
                }
            }
        }
        let Some(k) = options.reject_beyond_rms else {
            break;
        };
        let errors = problem.errors(&best);
        let rms = problem::rms(&errors);
        let keep: Vec<bool> = errors.iter().map(|e| *e <= k * rms).collect();
        if keep.iter().all(|k| *k) {
            break;
        }
        let mut next_used = Vec::new();
        for (j, &i) in used.iter().enumerate() {
            if keep[j] {
                next_used.push(i);
            } else {
                rejected.push(RejectedPoint {
                    index: i,
                    error_m: errors[j],
                });
            }
        }
        let needed = parameterization.free_indices().len().max(6);
        if next_used.len() < needed {
            return Err(FitError::TooFewPoints(next_used.len(), needed));
        }
        used = next_used;
        subset = used.iter().map(|&i| points[i]).collect();
    }
    rejected.sort_by_key(|r| r.index);

    let problem = WorldPlaneProblem {
        points: &subset,
        sensor: s,
        plane_z_m: options.plane_z_m,
        parameterization: parameterization.clone(),
        weights: None,
    };
    let camera = problem.camera(&best);
    let errors = problem.errors(&best);
    let n = errors.len() as f64;
    let rms = problem::rms(&errors);
    let sds = standard_deviations(&problem, &best);
    let mut parameters = std::collections::BTreeMap::new();
    let full = parameterization.full(&best);
    let free_idx = parameterization.free_indices();
    for (i, name) in TsaiParameters::NAMES.iter().enumerate() {
        if i == TsaiParameters::KAPPA2 && options.distortion == Distortion::K1 {
            continue; // not part of the single-term model
        }
        let sd = free_idx
            .iter()
            .position(|&j| j == i)
            .and_then(|c| sds.as_ref().map(|s| s[c]))
            .unwrap_or(0.0);
        parameters.insert(
            name.to_string(),
            ParameterEstimate {
                value: full[i],
                sd,
                fixed: !free[i],
            },
        );
    }
    if sds.is_none() {
        warnings.push("the Jacobian at the optimum is singular: parameters are not all determined; standard deviations are 0".into());
    }
    // At a bound: the local refinement is unbounded, the stated priors are not.
    for (c, &i) in free_idx.iter().enumerate() {
        let (lo, hi) = (lower[c], upper[c]);
        let v = full[i];
        let tol = 1e-6 * (hi - lo);
        if v <= lo + tol || v >= hi - tol {
            warnings.push(format!(
                "{} = {v} is at or beyond its search bound [{lo}, {hi}]: check the stated priors",
                TsaiParameters::NAMES[i]
            ));
        }
    }
    let reprojection: Vec<f64> = subset
        .iter()
        .filter_map(|p| {
            camera
                .world_to_image(p.world.0, p.world.1, options.plane_z_m)
                .map(|(u, v)| (u - p.image.0).hypot(v - p.image.1))
        })
        .collect();
    let cross_validation_rms_m = (options.folds >= 2 && subset.len() >= 2 * options.folds)
        .then(|| cross_validate(&subset, &parameterization, &best, options));
    let report = FitReport {
        points: points.len(),
        points_used: subset.len(),
        objective: options.objective,
        distortion: options.distortion,
        mean_world_error_m: errors.iter().sum::<f64>() / n,
        rms_world_error_m: rms,
        max_world_error_m: errors.iter().cloned().fold(0.0, f64::max),
        rms_reprojection_px: problem::rms(&reprojection),
        cross_validation_rms_m,
        folds: options.folds,
        parameters,
        rejected,
        warnings,
        errors_m: used.iter().copied().zip(errors.iter().copied()).collect(),
        seconds: started.elapsed().as_secs_f64(),
    };
    Ok(TsaiFit { camera, report })
}

/// The closest single-term (Tsai, SwisTrack) camera to `camera` on the
/// plane z = `plane_z_m`: fitted to a 48 x 36 grid of its image mapped
/// through it, lens height and focal length kept. Returns it with the
/// largest world distance between the two mappings over a finer grid,
/// metres: what a SwisTrack export of a two-term calibration costs.
pub fn single_term_approximation(
    camera: &TsaiCamera,
    plane_z_m: f64,
) -> Result<(TsaiCamera, f64), FitError> {
    let (w, h) = (
        camera.sensor.width_px as f64,
        camera.sensor.height_px as f64,
    );
    let grid = |nu: usize, nv: usize| -> Vec<(f64, f64)> {
        (0..=nu)
            .flat_map(|i| {
                (0..=nv).map(move |j| (w * i as f64 / nu as f64, h * j as f64 / nv as f64))
            })
            .collect()
    };
    let points: Vec<PointPair> = grid(48, 36)
        .into_iter()
        .filter_map(|image| {
            let world = camera.image_to_world(image.0, image.1, plane_z_m)?;
            Some(PointPair { image, world })
        })
        .collect();
    let mut options = FitOptions::new(camera.sensor);
    options.plane_z_m = plane_z_m;
    options.height = Height::Fixed(camera.params.lens_height());
    options.focal_mm = Some(camera.params.f);
    options.folds = 0;
    let fit = fit_tsai(&points, &options)?;
    let worst = grid(96, 72)
        .into_iter()
        .filter_map(|(u, v)| {
            let a = camera.image_to_world(u, v, plane_z_m)?;
            let b = fit.camera.image_to_world(u, v, plane_z_m)?;
            Some((a.0 - b.0).hypot(a.1 - b.1))
        })
        .fold(0.0, f64::max);
    Ok((fit.camera, worst))
}

/// A stated height bound that costs less RMS world error than this (and
/// 1 %) is not worth a warning: the points do not tell the heights apart.
const HEIGHT_INDIFFERENCE_M: f64 = 1e-4;

/// Search bounds of the free parameters around the initial estimate.
fn bounds(
    start: &TsaiParameters,
    options: &FitOptions,
    parameterization: &Parameterization,
) -> (Vec<f64>, Vec<f64>) {
    let s = options.sensor;
    let half_diag_mm = (s.dpx() * s.width_px as f64).hypot(s.dy_mm * s.height_px as f64) / 2.0;
    let r2 = half_diag_mm * half_diag_mm;
    let tz = start.tz.abs().max(0.1);
    let f_range = match options.focal_mm {
        Some(f) => (0.8 * f, 1.2 * f),
        None => (0.6 * start.f, 1.6 * start.f),
    };
    let tz_range = match options.height {
        // Tz is the camera's height above the floor (z = 0), wherever the
        // markers are: the stated range is searched as stated.
        Height::Range(lo, hi) => (lo, hi),
        _ => (0.5 * tz, 1.5 * tz),
    };
    let all: [(f64, f64); TsaiParameters::COUNT] = [
        (start.rx - 0.15, start.rx + 0.15),
        (start.ry - 0.15, start.ry + 0.15),
        (start.rz - 0.15, start.rz + 0.15),
        (start.tx - 0.25 * tz, start.tx + 0.25 * tz),
        (start.ty - 0.25 * tz, start.ty + 0.25 * tz),
        tz_range,
        f_range,
        // Distortion factor 1 + kappa r^2 at the image corner within [0.7, 2].
        (-0.3 / r2, 1.0 / r2),
        (
            start.cx - 0.1 * s.width_px as f64,
            start.cx + 0.1 * s.width_px as f64,
        ),
        (
            start.cy - 0.1 * s.height_px as f64,
            start.cy + 0.1 * s.height_px as f64,
        ),
        (0.97, 1.03),
        // The r^4 term alone within +-0.3 at the corner.
        (-0.3 / (r2 * r2), 0.3 / (r2 * r2)),
    ];
    let idx = parameterization.free_indices();
    (
        idx.iter().map(|&i| all[i].0).collect(),
        idx.iter().map(|&i| all[i].1).collect(),
    )
}

/// Least squares (optionally Huber by reweighting), then for the maximum
/// objective the minimax refinement ([`minimax`]).
fn local_refinement(problem: &WorldPlaneProblem, start: &[f64], options: &FitOptions) -> Vec<f64> {
    let mut x = lm::refine(problem, start);
    if let Some(delta) = options.huber_m {
        for _ in 0..5 {
            let weights = problem
                .errors(&x)
                .iter()
                .map(|e| if *e <= delta { 1.0 } else { delta / e })
                .collect();
            let weighted = WorldPlaneProblem {
                weights: Some(weights),
                ..problem.clone()
            };
            x = lm::refine(&weighted, &x);
        }
    }
    if options.objective == Objective::Max {
        x = minimax::minimise_max_error(problem, &x);
    }
    x
}

/// sd_j = sqrt(s^2 (J^T J)^-1_jj), s^2 = RSS / (2N - p).
fn standard_deviations(problem: &WorldPlaneProblem, x: &[f64]) -> Option<Vec<f64>> {
    let (cols, jac) = problem.jacobian(x);
    let rows = jac.len() / cols.max(1);
    let j = DMatrix::from_row_slice(rows, cols, &jac);
    let mut r = Vec::new();
    problem.residuals_into(x, &mut r);
    let dof = rows as f64 - cols as f64;
    if dof <= 0.0 {
        return None;
    }
    let s2 = r.iter().map(|v| v * v).sum::<f64>() / dof;
    let cov = (j.transpose() * &j).try_inverse()?;
    let sds: Vec<f64> = (0..cols)
        .map(|c| (s2 * cov[(c, c)]).max(0.0).sqrt())
        .collect();
    sds.iter().all(|v| v.is_finite()).then_some(sds)
}

/// k-fold cross-validation: refit (from the full fit) without each fold,
/// measure the RMS world error on it.
fn cross_validate(
    points: &[PointPair],
    parameterization: &Parameterization,
    best: &[f64],
    options: &FitOptions,
) -> f64 {
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.shuffle(&mut ChaCha8Rng::seed_from_u64(options.seed ^ 0x5eed));
    let k = options.folds;
    let mut total = 0.0;
    for fold in 0..k {
        let (test, train): (Vec<(usize, &usize)>, Vec<(usize, &usize)>) = order
            .iter()
            .enumerate()
            .partition(|(pos, _)| pos % k == fold);
        let test: Vec<usize> = test.into_iter().map(|(_, &i)| i).collect();
        let train: Vec<usize> = train.into_iter().map(|(_, &i)| i).collect();
        let train_pts: Vec<PointPair> = train.iter().map(|&i| points[i]).collect();
        let test_pts: Vec<PointPair> = test.iter().map(|&i| points[i]).collect();
        let problem = WorldPlaneProblem {
            points: &train_pts,
            sensor: options.sensor,
            plane_z_m: options.plane_z_m,
            parameterization: parameterization.clone(),
            weights: None,
        };
        let x = lm::refine(&problem, best);
        let held_out = WorldPlaneProblem {
            points: &test_pts,
            ..problem
        };
        let e = held_out.errors(&x);
        total += problem::rms(&e);
    }
    total / k as f64
}
