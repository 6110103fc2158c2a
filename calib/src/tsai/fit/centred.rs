//! The fit on points centred under the camera, in three stages on one
//! state ([`CentredFit`]): prepare (options and points checked, the initial
//! estimate and the search bounds), rounds (the global search, the local
//! refinement, a stated height range held, outliers rejected), report (the
//! camera and the honest figures of the fit).

use std::time::Instant;

use nalgebra::DMatrix;
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::init::{initial_parameters, ScaleHint};
use super::problem::{self, Parameterization, WorldPlaneProblem};
use super::pso::{self, ObjectiveCost};
use super::{
    lm, minimax, Distortion, FitError, FitOptions, FitReport, Height, Objective, ParameterEstimate,
    RejectedPoint, TsaiFit,
};
use crate::points::PointPair;
use crate::tsai::TsaiParameters;

/// [`super::fit_tsai`] on points centred under the camera.
pub(super) fn fit_centred(points: &[PointPair], options: &FitOptions) -> Result<TsaiFit, FitError> {
    let mut fit = CentredFit::prepare(points, options)?;
    fit.rounds()?;
    Ok(fit.report())
}

/// Rounds of refinement and outlier rejection at most (the first with the
/// global search).
const ROUNDS: usize = 4;

/// A stated height bound that costs less RMS world error than this (and
/// 1 %) is not worth a warning: the points do not tell the heights apart.
const HEIGHT_INDIFFERENCE_M: f64 = 1e-4;

/// The fit between its stages.
struct CentredFit<'a> {
    points: &'a [PointPair],
    options: &'a FitOptions,
    started: Instant,
    /// The initial estimate; the search bounds lie around it.
    start: TsaiParameters,
    /// Which parameters are free (a stated height range that costs nothing
    /// may fix Tz during the rounds).
    parameterization: Parameterization,
    /// Search bounds of the free parameters.
    lower: Vec<f64>,
    upper: Vec<f64>,
    /// The points in use, by index into `points` (outlier rejection shrinks it).
    used: Vec<usize>,
    rejected: Vec<RejectedPoint>,
    /// The best free parameters so far.
    best: Vec<f64>,
    warnings: Vec<String>,
}

impl<'a> CentredFit<'a> {
    /// Checks the options and points; the initial estimate from the plane
    /// homography and the search bounds around it.
    fn prepare(points: &'a [PointPair], options: &'a FitOptions) -> Result<Self, FitError> {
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
        let parameterization = Parameterization {
            base: start.to_array(),
            free,
            lens_height: match options.height {
                Height::Fixed(h) => Some(h),
                _ => None,
            },
        };
        let (lower, upper) = bounds(&start, options, &parameterization);
        let best = parameterization.free_values(&start.to_array());
        Ok(CentredFit {
            points,
            options,
            started,
            start,
            parameterization,
            lower,
            upper,
            used: (0..points.len()).collect(),
            rejected: Vec::new(),
            best,
            warnings,
        })
    }

    /// The points in use.
    fn subset(&self) -> Vec<PointPair> {
        self.used.iter().map(|&i| self.points[i]).collect()
    }

    /// The problem on `subset` with the current parameterization.
    fn problem<'p>(&self, subset: &'p [PointPair]) -> WorldPlaneProblem<'p> {
        WorldPlaneProblem {
            points: subset,
            sensor: self.options.sensor,
            plane_z_m: self.options.plane_z_m,
            parameterization: self.parameterization.clone(),
            weights: None,
        }
    }

    /// The global search in the first round, then in every round the local
    /// refinement, a stated height range held, and outliers rejected, until
    /// none is left.
    fn rounds(&mut self) -> Result<(), FitError> {
        for round in 0..ROUNDS {
            let subset = self.subset();
            let problem = self.problem(&subset);
            if round == 0 {
                self.global_search(&problem)?;
            }
            self.best = local_refinement(&problem, &self.best, self.options);
            self.hold_height_range(&problem);
            // The round's problem: after the height range was held above,
            // it still has Tz free, which `best` no longer has.
            if !self.reject_outliers(&problem)? {
                break;
            }
        }
        self.rejected.sort_by_key(|r| r.index);
        Ok(())
    }

    /// The particle swarm within the bounds; keeps the better of its result
    /// and the current estimate.
    fn global_search(&mut self, problem: &WorldPlaneProblem) -> Result<(), FitError> {
        let cost = ObjectiveCost {
            problem,
            objective: self.options.objective,
        };
        let start_cost = cost.value(&self.best);
        let (found, found_cost) = pso::search(
            cost,
            (self.lower.clone(), self.upper.clone()),
            self.options.particles,
            self.options.iterations,
            self.options.seed,
        )
        .map_err(|e| FitError::Search(e.to_string()))?;
        if found_cost < start_cost {
            self.best = found;
        }
        Ok(())
    }

    /// Least squares is unbounded; a stated height range is not. Seen from
    /// straight above, the lens height and the focal length trade off
    /// almost freely, so the search may leave the range at no gain: then
    /// the bound is kept quietly. Only a bound that costs accuracy is worth
    /// a warning.
    fn hold_height_range(&mut self, problem: &WorldPlaneProblem) {
        let options = self.options;
        let Height::Range(lo, hi) = options.height else {
            return;
        };
        if !self.parameterization.free[5] {
            return;
        }
        let full = self.parameterization.full(&self.best);
        let wanted = TsaiParameters::from_array(&full).lens_height();
        if !(wanted < lo || wanted > hi) {
            return;
        }
        let bound = wanted.clamp(lo, hi);
        let free_rms = problem::rms(&problem.errors(&self.best));
        let p = &mut self.parameterization;
        p.base = full;
        p.free[5] = false;
        p.lens_height = Some(bound);
        let full = p.full(&p.free_values(&full));
        (self.lower, self.upper) = bounds(&self.start, options, &self.parameterization);
        let fixed = WorldPlaneProblem {
            parameterization: self.parameterization.clone(),
            ..problem.clone()
        };
        self.best = local_refinement(&fixed, &self.parameterization.free_values(&full), options);
        let bound_rms = problem::rms(&fixed.errors(&self.best));
        if bound_rms > 1.01 * free_rms + HEIGHT_INDIFFERENCE_M {
            self.warnings.push(format!(
                "the points put the lens {wanted:.4} m above the floor (rms {:.1} mm), outside the stated range {lo}..{hi} m; at {bound} m the rms is {:.1} mm: check the range and the marker height ({} m), or state only the focal length",
                free_rms * 1e3,
                bound_rms * 1e3,
                options.plane_z_m
            ));
        }
    }

    /// Leaves out the points whose error exceeds the stated multiple of the
    /// RMS error; whether any was left out (then another round follows).
    fn reject_outliers(&mut self, problem: &WorldPlaneProblem) -> Result<bool, FitError> {
        let Some(k) = self.options.reject_beyond_rms else {
            return Ok(false);
        };
        let errors = problem.errors(&self.best);
        let rms = problem::rms(&errors);
        let keep: Vec<bool> = errors.iter().map(|e| *e <= k * rms).collect();
        if keep.iter().all(|k| *k) {
            return Ok(false);
        }
        let mut next_used = Vec::new();
        for (j, &i) in self.used.iter().enumerate() {
            if keep[j] {
                next_used.push(i);
            } else {
                self.rejected.push(RejectedPoint {
                    index: i,
                    error_m: errors[j],
                });
            }
        }
        let needed = self.parameterization.free_indices().len().max(6);
        if next_used.len() < needed {
            return Err(FitError::TooFewPoints(next_used.len(), needed));
        }
        self.used = next_used;
        Ok(true)
    }

    /// The camera and the figures of the fit: errors, standard deviations,
    /// parameters at their bounds, reprojection, cross-validation.
    fn report(mut self) -> TsaiFit {
        let options = self.options;
        let subset = self.subset();
        let problem = self.problem(&subset);
        let best = &self.best;
        let camera = problem.camera(best);
        let errors = problem.errors(best);
        let n = errors.len() as f64;
        let rms = problem::rms(&errors);
        let sds = standard_deviations(&problem, best);
        let mut parameters = std::collections::BTreeMap::new();
        let full = self.parameterization.full(best);
        let free_idx = self.parameterization.free_indices();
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
                    fixed: !self.parameterization.free[i],
                },
            );
        }
        if sds.is_none() {
            self.warnings.push("the Jacobian at the optimum is singular: parameters are not all determined; standard deviations are 0".into());
        }
        // At a bound: the local refinement is unbounded, the stated priors are not.
        for (c, &i) in free_idx.iter().enumerate() {
            let (lo, hi) = (self.lower[c], self.upper[c]);
            let v = full[i];
            let tol = 1e-6 * (hi - lo);
            if v <= lo + tol || v >= hi - tol {
                self.warnings.push(format!(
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
            .then(|| cross_validate(&subset, &self.parameterization, best, options));
        let report = FitReport {
            points: self.points.len(),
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
            rejected: self.rejected,
            warnings: self.warnings,
            errors_m: self
                .used
                .iter()
                .copied()
                .zip(errors.iter().copied())
                .collect(),
            seconds: self.started.elapsed().as_secs_f64(),
        };
        TsaiFit { camera, report }
    }
}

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
