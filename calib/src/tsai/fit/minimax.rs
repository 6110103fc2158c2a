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
//! 3. A Nelder-Mead polish of the maximum itself.
//!
//! Every stage keeps the best maximum seen, so the result is never worse
//! than the least-squares start.

use super::lm;
use super::problem::WorldPlaneProblem;
use super::pso::ObjectiveCost;
use super::Objective;

/// Iterations of Lawson's algorithm.
const LAWSON_ITERATIONS: usize = 40;
/// Reweighting rounds per exponent of the continuation.
const ROUNDS_PER_EXPONENT: usize = 2;
/// Each weighted solve is warm-started and followed by a reweighting, so a
/// few Levenberg-Marquardt steps do: full convergence of every one made a
/// 3 500-point fit take minutes.
const PATIENCE: usize = 4;

fn max_error(problem: &WorldPlaneProblem, x: &[f64]) -> f64 {
    problem.errors(x).into_iter().fold(0.0, f64::max)
}

/// The parameters of (nearly) smallest maximum error, from `start`.
pub fn minimise_max_error(problem: &WorldPlaneProblem, start: &[f64]) -> Vec<f64> {
    let unweighted = WorldPlaneProblem {
        weights: None,
        ..problem.clone()
    };
    let mut best = (max_error(&unweighted, start), start.to_vec());
    let keep = |x: &[f64], best: &mut (f64, Vec<f64>)| {
        let m = max_error(&unweighted, x);
        if m < best.0 {
            *best = (m, x.to_vec());
        }
    };
    let mut x = start.to_vec();
    let mut weights = vec![1.0; problem.points.len()];
    for p in [4.0, 8.0, 16.0, 32.0, 64.0, 128.0] {
        for _ in 0..ROUNDS_PER_EXPONENT {
            let e = unweighted.errors(&x);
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
            x = lm::refine_within(&weighted, &x, PATIENCE);
            keep(&x, &mut best);
        }
    }
    // Lawson from the last weights.
    let total: f64 = weights.iter().sum();
    weights.iter_mut().for_each(|w| *w /= total);
    for _ in 0..LAWSON_ITERATIONS {
        let e = unweighted.errors(&x);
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
        x = lm::refine_within(&weighted, &x, PATIENCE);
        keep(&x, &mut best);
    }
    let polished = nelder_mead_polish(&unweighted, &best.1);
    keep(&polished, &mut best);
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
