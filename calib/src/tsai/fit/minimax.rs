//! The maximum-error objective: the parameters whose largest world error
//! over the points is smallest.
//!
//! A minimax problem has a kink at its optimum (several points share the
//! largest error), where a simplex search from the least-squares optimum
//! stalls early. So the maximum is approached through smooth problems:
//! 1. L_p continuation: minimise sum e_i^p for p = 4, 8, ..., 128 by
//!    iteratively reweighted least squares (weights (e_i / e_max)^(p-2),
//!    each a Levenberg-Marquardt solve from the previous optimum); the
//!    L_p optimum tends to the minimax one as p grows.
//! 2. Lawson's algorithm: weights w_i <- w_i e_i / sum w_j e_j, from the
//!    last L_p weights; the weighted least-squares optimum converges to the
//!    minimax one, the weight gathering on the points that share the
//!    largest error.
//! 3. A Nelder-Mead polish of the maximum itself, restarted where it
//!    stops (a simplex collapses on a kink).
//!
//! Only the worst points can hold the maximum, so these stages can run on
//! an active set ([`MinimaxSettings::ACTIVE_SET`]; not yet the fit's), as
//! the exchange of Remez's algorithm does: the points of
//! largest error, solved as if they were all; then every point is
//! measured, and those that came near the active set's maximum join it and
//! it is solved again, until none outside does. The active set's minimax
//! is a lower bound of the whole one, the maximum over every point an upper
//! bound: they meet when the exchange ends. On a few hundred points
//! instead of thousands, each stage can afford to converge.
//!
//! Every stage keeps the best maximum seen over every point, so the result
//! is never worse than the least-squares start.

use super::lm;
use super::problem::WorldPlaneProblem;
use super::pso::ObjectiveCost;
use super::Objective;

/// How the minimax refinement works: on which points, and how long each
/// stage runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MinimaxSettings {
    /// Points of the first active set (the worst of the start); `None`:
    /// every point at once, no exchange.
    pub active_points: Option<usize>,
    /// Reweighting rounds per exponent of the L_p continuation.
    pub rounds_per_exponent: usize,
    /// Iterations of Lawson's algorithm.
    pub lawson_iterations: usize,
    /// Levenberg-Marquardt evaluations per step, x (parameters + 1): each
    /// weighted solve is warm-started and followed by a reweighting, so it
    /// needs no full convergence.
    pub patience: usize,
    /// Nelder-Mead polishes at most, each from where the last stopped.
    pub polishes: usize,
}

impl MinimaxSettings {
    /// An active set of 150 points, each stage run long: on a lens the
    /// model cannot fit (calib's bench) 0.1 mm below the earlier method,
    /// but the active set grows to most of the border and it takes twice
    /// as long, so the fit does not use it yet.
    pub const ACTIVE_SET: MinimaxSettings = MinimaxSettings {
        active_points: Some(150),
        rounds_per_exponent: 3,
        lawson_iterations: 120,
        patience: 8,
        polishes: 3,
    };
    /// The fit's: every point at once, short stages (full convergence of
    /// every step over 3 500 points took minutes), one polish.
    pub const EVERY_POINT: MinimaxSettings = MinimaxSettings {
        active_points: None,
        rounds_per_exponent: 2,
        lawson_iterations: 40,
        patience: 4,
        polishes: 1,
    };
}

/// A point outside the active set joins it when its error comes within
/// this fraction of the active set's maximum (0.95 or 1: the exchange
/// needs more rounds than it has, each moving the maximum to the next
/// points outside, and stops centimetres above the limit).
const JOIN_FRACTION: f64 = 0.9;
/// Exchange rounds at most (each adds every point that came near).
const EXCHANGE_ROUNDS: usize = 8;

fn max_error(problem: &WorldPlaneProblem, x: &[f64]) -> f64 {
    problem.errors(x).into_iter().fold(0.0, f64::max)
}

/// The parameters of (nearly) smallest maximum error, from `start`
/// ([`MinimaxSettings::EVERY_POINT`]).
pub fn minimise_max_error(problem: &WorldPlaneProblem, start: &[f64]) -> Vec<f64> {
    minimise_max_error_with(problem, start, &MinimaxSettings::EVERY_POINT)
}

/// [`minimise_max_error`] as `settings` say.
pub fn minimise_max_error_with(
    problem: &WorldPlaneProblem,
    start: &[f64],
    settings: &MinimaxSettings,
) -> Vec<f64> {
    let unweighted = WorldPlaneProblem {
        weights: None,
        ..problem.clone()
    };
    let Some(active_points) = settings.active_points else {
        return smooth_minimax(&unweighted, start, settings);
    };
    let mut errors = unweighted.errors(start);
    let mut best = (errors.iter().copied().fold(0.0, f64::max), start.to_vec());
    let mut by_error: Vec<usize> = (0..errors.len()).collect();
    by_error.sort_by(|&a, &b| errors[b].total_cmp(&errors[a]));
    let mut active = vec![false; errors.len()];
    for &i in by_error.iter().take(active_points) {
        active[i] = true;
    }
    let mut x = start.to_vec();
    for _ in 0..EXCHANGE_ROUNDS {
        let points: Vec<_> = (0..errors.len())
            .filter(|&i| active[i])
            .map(|i| unweighted.points[i])
            .collect();
        let subset = WorldPlaneProblem {
            points: &points,
            ..unweighted.clone()
        };
        x = smooth_minimax(&subset, &x, settings);
        let active_max = max_error(&subset, &x);
        errors = unweighted.errors(&x);
        let all_max = errors.iter().copied().fold(0.0, f64::max);
        if all_max < best.0 {
            best = (all_max, x.clone());
        }
        let mut joined = false;
        for (i, e) in errors.iter().enumerate() {
            if !active[i] && *e > JOIN_FRACTION * active_max {
                active[i] = true;
                joined = true;
            }
        }
        if !joined {
            break;
        }
    }
    best.1
}

/// The minimax stages on `problem` (every point of it active), from
/// `start`: the best maximum they reach over its points.
fn smooth_minimax(
    problem: &WorldPlaneProblem,
    start: &[f64],
    settings: &MinimaxSettings,
) -> Vec<f64> {
    let mut best = (max_error(problem, start), start.to_vec());
    let keep = |x: &[f64], best: &mut (f64, Vec<f64>)| {
        let m = max_error(problem, x);
        if m < best.0 {
            *best = (m, x.to_vec());
        }
    };
    let mut x = start.to_vec();
    let mut weights = vec![1.0; problem.points.len()];
    for p in [4.0, 8.0, 16.0, 32.0, 64.0, 128.0] {
        for _ in 0..settings.rounds_per_exponent {
            let e = problem.errors(&x);
            let top = e.iter().copied().fold(0.0, f64::max).max(1e-300);
            // (e / e_max)^(p - 2): normalised so that e^126 does not underflow.
            weights = e
                .iter()
                .map(|v| (v / top).powf(p - 2.0).max(1e-300))
                .collect();
            let weighted = WorldPlaneProblem {
                weights: Some(weights.clone()),
                ..problem.clone()
            };
            x = lm::refine_within(&weighted, &x, settings.patience);
            keep(&x, &mut best);
        }
    }
    // Lawson from the last weights.
    let total: f64 = weights.iter().sum();
    weights.iter_mut().for_each(|w| *w /= total);
    for _ in 0..settings.lawson_iterations {
        let e = problem.errors(&x);
        let norm: f64 = weights.iter().zip(&e).map(|(w, e)| w * e).sum();
        if !(norm > 0.0) {
            break;
        }
        for (w, e) in weights.iter_mut().zip(&e) {
            *w = (*w * e / norm).max(1e-300);
        }
        let weighted = WorldPlaneProblem {
            weights: Some(weights.clone()),
            ..problem.clone()
        };
        x = lm::refine_within(&weighted, &x, settings.patience);
        keep(&x, &mut best);
    }
    for _ in 0..settings.polishes {
        let before = best.0;
        let polished = nelder_mead_polish(problem, &best.1);
        keep(&polished, &mut best);
        if !(best.0 < before) {
            break;
        }
    }
    best.1
}

/// Nelder-Mead on the maximum error from `start` (kept if no better).
fn nelder_mead_polish(problem: &WorldPlaneProblem, start: &[f64]) -> Vec<f64> {
    use argmin::core::{Executor, State};
    use argmin::solver::neldermead::NelderMead;
    let idx = problem.parameterization.free_indices();
    let mut simplex = vec![start.to_vec()];
    for (c, &i) in idx.iter().enumerate() {
        let mut v = start.to_vec();
        v[c] += 1e-4 * WorldPlaneProblem::scale(i).max(start[c].abs());
        simplex.push(v);
    }
    let cost = ObjectiveCost {
        problem,
        objective: Objective::Max,
    };
    let Ok(solver) = NelderMead::new(simplex).with_sd_tolerance(1e-12) else {
        return start.to_vec();
    };
    match Executor::new(cost, solver)
        .configure(|s| s.max_iters(3000))
        .run()
    {
        Ok(r) => r
            .state()
            .get_best_param()
            .cloned()
            .unwrap_or_else(|| start.to_vec()),
        _ => start.to_vec(),
    }
}
