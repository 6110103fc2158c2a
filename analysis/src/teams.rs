//! Teams without collaboration (thesis 3.5.1): the team's result is its
//! first robot to arrive, q = min(q_1..q_N).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// 1 - (1 - s)^N: a team fails only if every robot fails.
pub fn expected_team_success(single: f64, n: u32) -> f64 {
    1.0 - (1.0 - single).powi(n as i32)
}

/// Monte Carlo estimate of Q_N from single-robot results.
#[derive(Debug, Clone, Serialize)]
pub struct TeamExpectation {
    /// Robots per team, N.
    pub team_size: u32,
    /// Monte Carlo teams drawn.
    pub samples: usize,
    /// 1 - (1 - s)^N, s the single robots' success rate, 0 to 1.
    pub expected_success: f64,
    /// Share of Monte Carlo teams with a finite result.
    pub monte_carlo_success: f64,
    /// Mean of the finite samples.
    pub mean: Option<f64>,
    /// The finite samples (for histograms), sorted.
    #[serde(skip)]
    pub values: Vec<f64>,
}

/// `results`: one value per single-robot run, `None` for a failure
/// (counted as infinite). Draws `samples` teams of `n` with replacement.
pub fn expected_team(
    results: &[Option<f64>],
    n: u32,
    samples: usize,
    seed: u64,
) -> Option<TeamExpectation> {
    if results.is_empty() || n == 0 {
        return None;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ n as u64);
    let mut values = Vec::with_capacity(samples);
    for _ in 0..samples {
        let best = (0..n)
            .filter_map(|_| results[rng.random_range(0..results.len())])
            .fold(f64::INFINITY, f64::min);
        if best.is_finite() {
            values.push(best);
        }
    }
    values.sort_by(f64::total_cmp);
    let single = results.iter().filter(|r| r.is_some()).count() as f64 / results.len() as f64;
    Some(TeamExpectation {
        team_size: n,
        samples,
        expected_success: expected_team_success(single, n),
        monte_carlo_success: values.len() as f64 / samples as f64,
        mean: (!values.is_empty()).then(|| crate::stats::compensated_mean(&values)),
        values,
    })
}
