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

/// Each robot's place in its team, from where it started (thesis 5.2,
/// Figure 5.4): on a crosswind line (a run with a `formation_start`
/// parameter) its rank across the wind, 0 the leftmost facing upwind;
/// otherwise its rank along the wind, 0 the nearest the source. Adds
/// `formation_start` (the parameter, null without), `place_index`,
/// `place` (`single`; on a line `left`, `middle`, `right` or `K of N`
/// counted from the left; along the wind `K of N` counted from upwind) and `start_left_m` (how
/// far left of the source it started, facing upwind) to the per-robot
/// frame of [`crate::robot_metrics`] and keeps [`crate::ROBOT_METRIC_COLUMNS`].
pub fn robot_places(
    robots: &polars::prelude::DataFrame,
    runs: &[crate::RunRecord],
) -> polars::prelude::PolarsResult<polars::prelude::DataFrame> {
    use polars::prelude::*;
    let by_id: std::collections::HashMap<&str, &crate::RunRecord> =
        runs.iter().map(|r| (r.run_id.as_str(), r)).collect();
    let n = robots.height();
    let (x, y) = (
        robots.column("x_first")?.f64()?,
        robots.column("y_first")?.f64()?,
    );
    let mut formation: Vec<Option<String>> = vec![None; n];
    let mut index: Vec<Option<u32>> = vec![None; n];
    let mut place: Vec<Option<String>> = vec![None; n];
    let mut left: Vec<Option<f64>> = vec![None; n];
    for (id, start, end) in crate::input::run_spans(robots)? {
        let Some(run) = by_id.get(id) else { continue };
        let start_param = match run.parameters.get("formation_start") {
            Some(datasets::ParameterValue::Text(t)) => Some(t.clone()),
            _ => None,
        };
        // Facing upwind (against the wind's direction w), left is w turned
        // clockwise: (sin w, -cos w); upwind is (-cos w, -sin w).
        let (sin, cos) = run.wind_direction_rad.sin_cos();
        let (sx, sy) = (run.source.0, run.source.1);
        let mut ranked: Vec<(usize, f64, f64)> = (start..end)
            .filter_map(|i| {
                let (px, py) = (x.get(i)? - sx, y.get(i)? - sy);
                Some((i, px * sin - py * cos, -(px * cos + py * sin)))
            })
            .collect();
        let crosswind = start_param.is_some();
        // Leftmost first on a line; nearest the source (most upwind) first along the wind.
        ranked.sort_by(|a, b| {
            if crosswind {
                b.1.total_cmp(&a.1)
            } else {
                b.2.total_cmp(&a.2)
            }
        });
        let size = ranked.len();
        for (k, (i, l, _)) in ranked.into_iter().enumerate() {
            formation[i] = start_param.clone();
            index[i] = Some(k as u32);
            left[i] = Some(l);
            place[i] = Some(place_name(k, size, crosswind));
        }
    }
    let mut out = robots.clone();
    out.with_column(Column::new("formation_start".into(), formation))?;
    out.with_column(Column::new("place_index".into(), index))?;
    out.with_column(Column::new("place".into(), place))?;
    out.with_column(Column::new("start_left_m".into(), left))?;
    out.select(crate::ROBOT_METRIC_COLUMNS)
}

/// The name of place `k` (from 0) of `size` robots, across the wind or along it.
fn place_name(k: usize, size: usize, crosswind: bool) -> String {
    match (size, crosswind) {
        (1, _) => "single".into(),
        (_, false) => format!("{} of {size}", k + 1),
        _ if k == 0 => "left".into(),
        _ if k + 1 == size => "right".into(),
        _ if size % 2 == 1 && k == size / 2 => "middle".into(),
        _ => format!("{} of {size}", k + 1),
    }
}
