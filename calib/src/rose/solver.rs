//! Levenberg-Marquardt for sparse problems made of 2-D residual blocks,
//! with a Cauchy loss on the blocks marked robust.
//!
//! Hand-written because the levenberg-marquardt crate factors the dense
//! m x n Jacobian every step: here m is ten thousand rows and more, n a few
//! hundred, and each block touches about ten parameters, so the normal
//! equations (n x n, built block by block) are a hundredth of the work.

use nalgebra::{DMatrix, DVector};

/// One 2-D residual (already divided by its standard deviation) and its
/// derivatives by the parameters it depends on.
#[derive(Debug, Clone, Default)]
pub struct Block {
    /// The residual.
    pub r: [f64; 2],
    /// (parameter index, d r / d parameter).
    pub jacobian: Vec<(usize, [f64; 2])>,
    /// Cauchy loss (crossings, which may be wrong) or squares (references).
    pub robust: bool,
}

/// A least-squares problem as the solver sees it.
pub trait BlockProblem {
    /// Number of parameters.
    fn parameters(&self) -> usize;
    /// The blocks at `x` (residuals only when `with_jacobian` is false).
    fn blocks(&self, x: &[f64], with_jacobian: bool) -> Vec<Block>;
}

/// Scale of the Cauchy loss in residual units (standard deviations).
const CAUCHY_SCALE: f64 = 3.0;

/// How a solve ended.
#[derive(Debug, Clone, Copy)]
pub struct Solution {
    /// Iterations done.
    pub iterations: usize,
}

fn loss(block: &Block) -> f64 {
    let r2 = block.r[0] * block.r[0] + block.r[1] * block.r[1];
    if block.robust {
        let c2 = CAUCHY_SCALE * CAUCHY_SCALE;
        0.5 * c2 * (r2 / c2).ln_1p()
    } else {
        0.5 * r2
    }
}

/// The total loss at `x`.
pub fn cost(problem: &impl BlockProblem, x: &[f64]) -> f64 {
    problem.blocks(x, false).iter().map(loss).sum()
}

/// Normal equations H = sum w J^T J, g = sum w J^T r (iteratively
/// reweighted: the Cauchy weight of each robust block).
pub fn normal_equations(
    problem: &impl BlockProblem,
    blocks: &[Block],
) -> (DMatrix<f64>, DVector<f64>) {
    let n = problem.parameters();
    let mut h = DMatrix::<f64>::zeros(n, n);
    let mut g = DVector::<f64>::zeros(n);
    for b in blocks {
        let w = if b.robust {
            let r2 = b.r[0] * b.r[0] + b.r[1] * b.r[1];
            1.0 / (1.0 + r2 / (CAUCHY_SCALE * CAUCHY_SCALE))
        } else {
            1.0
        };
        for &(i, ji) in &b.jacobian {
            g[i] += w * (ji[0] * b.r[0] + ji[1] * b.r[1]);
            for &(j, jj) in &b.jacobian {
                if j >= i {
                    h[(i, j)] += w * (ji[0] * jj[0] + ji[1] * jj[1]);
                }
            }
        }
    }
    for i in 0..n {
        for j in 0..i {
            h[(i, j)] = h[(j, i)];
        }
    }
    (h, g)
}

/// Minimises the problem's loss from `x`, in place.
pub fn solve(problem: &impl BlockProblem, x: &mut Vec<f64>, max_iterations: usize) -> Solution {
    let mut lambda = 1e-4;
    let mut current = cost(problem, x);
    let mut iterations = 0;
    while iterations < max_iterations {
        iterations += 1;
        let blocks = problem.blocks(x, true);
        let (h, g) = normal_equations(problem, &blocks);
        let mut improved = false;
        for _ in 0..12 {
            let mut damped = h.clone();
            for i in 0..damped.nrows() {
                damped[(i, i)] += lambda * (h[(i, i)] + 1e-12);
            }
            let Some(chol) = damped.cholesky() else {
                lambda *= 10.0;
                continue;
            };
            let step = chol.solve(&(-&g));
            let trial: Vec<f64> = x.iter().zip(step.iter()).map(|(a, d)| a + d).collect();
            let trial_cost = cost(problem, &trial);
            if trial_cost < current {
                let gain = current - trial_cost;
                *x = trial;
                let converged = gain <= 1e-12 * current.max(1e-300)
                    || step.amax() <= 1e-12 * (1.0 + x.iter().fold(0.0f64, |m, v| m.max(v.abs())));
                current = trial_cost;
                lambda = (lambda / 3.0).max(1e-12);
                improved = true;
                if converged {
                    return Solution { iterations };
                }
                break;
            }
            lambda *= 4.0;
        }
        if !improved {
            break;
        }
    }
    Solution { iterations }
}
