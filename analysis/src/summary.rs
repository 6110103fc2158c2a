//! Per-configuration statistics (the thesis's Table 3.1) with intervals,
//! pairwise comparisons and team expectations.

use std::collections::BTreeMap;

use rayon::prelude::*;
use serde::Serialize;

use crate::metrics::RunMetrics;
use crate::stats::{self, Interval};
use crate::teams::{self, TeamExpectation};

/// Which intervals of the mean distance overhead to compute.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IntervalMethods {
    T,
    Exponential,
    Bootstrap,
    All,
}

#[derive(Debug, Clone)]
pub struct SummaryOptions {
    pub level: f64,
    pub methods: IntervalMethods,
    pub resamples: usize,
    pub seed: u64,
    pub team_sizes: Vec<u32>,
    pub team_samples: usize,
}

impl Default for SummaryOptions {
    fn default() -> Self {
        SummaryOptions {
            level: 0.95,
            methods: IntervalMethods::All,
            resamples: 9999,
            seed: 0,
            team_sizes: vec![1, 2, 5],
            team_samples: 100_000,
        }
    }
}

/// One row of Table 3.1. Means other than the success rate are over the
/// successful runs only, as in the thesis.
#[derive(Debug, Clone, Serialize)]
pub struct ConfigurationSummary {
    pub configuration: String,
    pub runs: usize,
    pub successes: usize,
    pub success_rate: f64,
    pub success_rate_ci: Option<Interval>,
    pub success_rate_ci_clopper_pearson: Option<Interval>,
    /// Successful runs with a distance overhead (the sample of the intervals).
    pub distance_overhead_n: usize,
    pub distance_overhead_mean: Option<f64>,
    pub distance_overhead_sd: Option<f64>,
    pub distance_overhead_ci: Vec<Interval>,
    /// Requested intervals that could not be computed, with why.
    pub distance_overhead_ci_unavailable: Vec<Unavailable>,
    pub travelled_distance_mean_m: Option<f64>,
    pub time_to_target_mean_s: Option<f64>,
    pub ratio_in_plume_mean: Option<f64>,
    pub upwind_speed_mean_m_s: Option<f64>,
    pub mean_speed_m_s: Option<f64>,
    /// Runs whose metrics could not all be computed, with why.
    pub problems: Vec<String>,
    pub teams: Vec<TeamExpectation>,
    /// Measured team runs of this configuration (team size > 1), if any.
    pub measured_team_size: Option<usize>,
    /// The distance overheads of the interval sample, and their sorted
    /// bootstrap means (shared by the percentile, BCa and difference intervals).
    #[serde(skip)]
    pub distance_overheads: Vec<f64>,
    #[serde(skip)]
    pub bootstrap_means: Vec<f64>,
}

/// A requested interval that a configuration's sample cannot give.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Unavailable {
    pub method: &'static str,
    pub unavailable: String,
}

/// A sample too small for `method`.
fn too_few(method: &'static str, d_o: &[f64], needed: usize) -> Unavailable {
    Unavailable {
        method,
        unavailable: format!(
            "{} successful run(s) with a distance overhead; the {method} interval needs at least {needed}",
            d_o.len()
        ),
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    pub a: String,
    pub b: String,
    pub mean_difference: f64,
    pub difference_ci: Interval,
    /// The interval excludes 0.
    pub differs: bool,
}

fn mean_of(runs: &[&RunMetrics], get: impl Fn(&RunMetrics) -> Option<f64>) -> Option<f64> {
    let v: Vec<f64> = runs
        .iter()
        .filter(|r| r.success)
        .filter_map(|r| get(r))
        .collect();
    (!v.is_empty()).then(|| stats::mean(&v))
}

/// Groups runs by their group label (sorted) and summarises each.
pub fn summarise(
    metrics: &[RunMetrics],
    team_sizes_of_runs: &BTreeMap<String, usize>,
    options: &SummaryOptions,
) -> Vec<ConfigurationSummary> {
    let mut groups: BTreeMap<&str, Vec<&RunMetrics>> = BTreeMap::new();
    for m in metrics {
        groups.entry(m.group.as_str()).or_default().push(m);
    }
    let groups: Vec<(&str, Vec<&RunMetrics>)> = groups.into_iter().collect();
    groups
        .into_par_iter()
        .enumerate()
        .map(|(gi, (name, runs))| {
            let n = runs.len();
            let successes = runs.iter().filter(|r| r.success).count();
            let d_o: Vec<f64> = runs
                .iter()
                .filter(|r| r.success)
                .filter_map(|r| r.distance_overhead)
                .collect();
            let seed = options.seed.wrapping_add(gi as u64 * 7919);
            let mut ci = Vec::new();
            let mut unavailable = Vec::new();
            let want = |m: IntervalMethods| {
                options.methods == m || options.methods == IntervalMethods::All
            };
            if want(IntervalMethods::T) {
                match stats::t_interval(&d_o, options.level) {
                    Some(i) => ci.push(i),
                    None => unavailable.push(too_few("t", &d_o, 2)),
                }
            }
            if want(IntervalMethods::Exponential) {
                match stats::exponential_interval(&d_o, 1.0, options.level) {
                    Some(i) => ci.push(i),
                    None if d_o.is_empty() => unavailable.push(too_few("exponential", &d_o, 1)),
                    None => {
                        let below = d_o.iter().filter(|v| **v < 1.0).count();
                        unavailable.push(Unavailable {
                            method: "exponential",
                            unavailable: format!(
                                "{below} run(s) have d_o < 1; the exponential model needs d_o >= 1 (a success stops at the target's edge, so d_u to the source centre exceeds its straight path: --upwind-distance to-target-edge measures to the edge)"
                            ),
                        });
                    }
                }
            }
            let bootstrap_means = if d_o.len() >= 2 {
                stats::bootstrap_means(&d_o, options.resamples, seed)
            } else {
                vec![]
            };
            if want(IntervalMethods::Bootstrap) {
                match stats::percentile_of(&bootstrap_means, options.level) {
                    Some(i) => ci.push(i),
                    None => unavailable.push(too_few("bootstrap-percentile", &d_o, 2)),
                }
                match stats::bca_of(&d_o, &bootstrap_means, options.level) {
                    Some(i) => ci.push(i),
                    None => unavailable.push(too_few("bootstrap-bca", &d_o, 3)),
                }
            }
            // Failures are infinite; a success without a distance overhead
            // (a run with problems) is left out rather than counted as one.
            let results: Vec<Option<f64>> = runs
                .iter()
                .filter(|r| !r.success || r.distance_overhead.is_some())
                .map(|r| if r.success { r.distance_overhead } else { None })
                .collect();
            let teams = options
                .team_sizes
                .iter()
                .filter_map(|&k| teams::expected_team(&results, k, options.team_samples, seed))
                .collect();
            let problems = runs
                .iter()
                .flat_map(|r| r.problems.iter().map(move |p| format!("{}: {p}", r.run_id)))
                .collect();
            ConfigurationSummary {
                configuration: name.to_string(),
                runs: n,
                successes,
                success_rate: successes as f64 / n as f64,
                success_rate_ci: stats::wilson(successes, n, options.level),
                success_rate_ci_clopper_pearson: stats::clopper_pearson(
                    successes,
                    n,
                    options.level,
                ),
                distance_overhead_n: d_o.len(),
                distance_overhead_mean: (!d_o.is_empty()).then(|| stats::mean(&d_o)),
                distance_overhead_sd: (d_o.len() >= 2).then(|| stats::sd(&d_o)),
                distance_overhead_ci: ci,
                distance_overhead_ci_unavailable: unavailable,
                travelled_distance_mean_m: mean_of(&runs, |r| r.travelled_distance_m),
                time_to_target_mean_s: mean_of(&runs, |r| r.time_to_target_s),
                ratio_in_plume_mean: mean_of(&runs, |r| r.ratio_in_plume),
                upwind_speed_mean_m_s: mean_of(&runs, |r| r.upwind_speed_m_s),
                mean_speed_m_s: mean_of(&runs, |r| r.mean_speed_m_s),
                problems,
                teams,
                measured_team_size: team_sizes_of_runs.get(name).copied().filter(|s| *s > 1),
                distance_overheads: d_o,
                bootstrap_means,
            }
        })
        .collect()
}

/// Bootstrap intervals of the difference of mean distance overheads for
/// every pair of configurations (from each one's bootstrap means).
pub fn compare_all(
    configurations: &[ConfigurationSummary],
    options: &SummaryOptions,
) -> Vec<Comparison> {
    let mut out = Vec::new();
    for (i, a) in configurations.iter().enumerate() {
        for b in &configurations[i + 1..] {
            if let Some(ci) = stats::difference_of(
                &a.bootstrap_means,
                &b.bootstrap_means,
                options.level,
                options.seed,
            ) {
                out.push(Comparison {
                    a: a.configuration.clone(),
                    b: b.configuration.clone(),
                    mean_difference: stats::mean(&a.distance_overheads)
                        - stats::mean(&b.distance_overheads),
                    differs: ci.lower > 0.0 || ci.upper < 0.0,
                    difference_ci: ci,
                });
            }
        }
    }
    out
}
