//! Per-configuration statistics (the thesis's Table 3.1) with intervals,
//! pairwise comparisons and team expectations: the grouping and the means
//! in polars ([`group_table`]), the intervals and the team Monte Carlo in
//! [`crate::stats`] and [`crate::teams`], fed from its columns.

use polars::prelude::*;
use rayon::prelude::*;
use serde::Serialize;

use crate::stats::{self, Interval};
use crate::teams::{self, TeamExpectation};

/// Which intervals of the mean distance overhead to compute.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IntervalMethods {
    /// Student t (normal data).
    T,
    /// d_o - 1 as exponential (chi-square with 2n degrees of freedom).
    Exponential,
    /// Bootstrap percentile and BCa.
    Bootstrap,
    /// All of the above.
    All,
}

/// How the per-configuration statistics are computed.
#[derive(Debug, Clone)]
pub struct SummaryOptions {
    /// The confidence level of every interval, between 0 and 1.
    pub level: f64,
    /// Which intervals of the mean distance overhead.
    pub methods: IntervalMethods,
    /// Bootstrap resamples (at least 100).
    pub resamples: usize,
    /// Seed of the bootstrap and the team Monte Carlo.
    pub seed: u64,
    /// Team sizes N whose expected performance is computed.
    pub team_sizes: Vec<u32>,
    /// Monte Carlo teams drawn per team size.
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

/// One configuration's statistics over its runs: its row of the thesis's
/// Table 3.1 with the intervals, and its team expectations. Means other
/// than the success rate are over the successful runs only, as in the
/// thesis. (Not the simulator's per-configuration success tally of a sweep,
/// `sim::ConfigurationSummary`.)
#[derive(Debug, Clone, Serialize)]
pub struct ConfigurationStatistics {
    /// The configuration's name (the `--group-by` value).
    pub configuration: String,
    /// Runs of the configuration.
    pub runs: usize,
    /// Runs that reached the source.
    pub successes: usize,
    /// Successes over runs, 0 to 1 (every run counts, aborted ones too).
    pub success_rate: f64,
    /// The runs that did not succeed, by why: time limit, wall, gave up,
    /// other, and the aborted runs apart.
    pub failures: datasets::FailureCounts,
    /// The success rate's Wilson score interval.
    pub success_rate_ci: Option<Interval>,
    /// The success rate's Clopper-Pearson (exact binomial) interval.
    pub success_rate_ci_clopper_pearson: Option<Interval>,
    /// Successful runs with a distance overhead (the sample of the intervals).
    pub distance_overhead_n: usize,
    /// Mean distance overhead d_o of that sample (dimensionless).
    pub distance_overhead_mean: Option<f64>,
    /// Its sample standard deviation (n - 1).
    pub distance_overhead_sd: Option<f64>,
    /// The requested intervals of the mean d_o that the sample gives.
    pub distance_overhead_ci: Vec<Interval>,
    /// Requested intervals that could not be computed, with why.
    pub distance_overhead_ci_unavailable: Vec<Unavailable>,
    /// Mean travelled distance d_t, metres.
    pub travelled_distance_mean_m: Option<f64>,
    /// Mean time to target, seconds.
    pub time_to_target_mean_s: Option<f64>,
    /// Mean ratio in plume, 0 to 1.
    pub ratio_in_plume_mean: Option<f64>,
    /// Mean upwind speed, metres per second.
    pub upwind_speed_mean_m_s: Option<f64>,
    /// Mean of the runs' mean robot speeds, metres per second.
    pub mean_speed_m_s: Option<f64>,
    /// Runs whose metrics could not all be computed, with why.
    pub problems: Vec<String>,
    /// The expected performance of teams of this configuration's robots
    /// without collaboration, one per requested team size.
    pub teams: Vec<TeamExpectation>,
    /// Measured team runs of this configuration (team size > 1), if any.
    pub measured_team_size: Option<usize>,
    /// The distance overheads of the interval sample, and their sorted
    /// bootstrap means (shared by the percentile, BCa and difference intervals).
    #[serde(skip)]
    pub distance_overheads: Vec<f64>,
    /// The sorted bootstrap means of `distance_overheads`.
    #[serde(skip)]
    pub bootstrap_means: Vec<f64>,
}

/// A requested interval that a configuration's sample cannot give.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Unavailable {
    /// The interval's method, as [`Interval::method`] names it.
    pub method: &'static str,
    /// Why the sample cannot give it.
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

/// Two configurations' mean distance overheads compared.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    /// The first configuration.
    pub a: String,
    /// The second configuration.
    pub b: String,
    /// Mean d_o of `a` less mean d_o of `b`.
    pub mean_difference: f64,
    /// The bootstrap percentile interval of that difference.
    pub difference_ci: Interval,
    /// The interval excludes 0.
    pub differs: bool,
}

/// Per group of the per-run metrics frame ([`run_metrics`](crate::run_metrics)),
/// sorted by group: the counts, the lists the intervals need, and the means
/// over the successful runs, as one polars query.
pub fn group_table(metrics: LazyFrame) -> LazyFrame {
    let success = col("success");
    let d_o = col("distance_overhead");
    let of_successes =
        |name: &str, alias: &str| col(name).filter(success.clone()).mean().alias(alias);
    // The failure column holds FailureCause::as_str of a failed run.
    let failures = |cause: &str, alias: &str| {
        col("failure")
            .eq(lit(cause.to_string()))
            .fill_null(lit(false))
            .sum()
            .cast(DataType::UInt64)
            .alias(alias)
    };
    metrics
        .group_by([col("group")])
        .agg([
            len().cast(DataType::UInt64).alias("runs"),
            success
                .clone()
                .sum()
                .cast(DataType::UInt64)
                .alias("successes"),
            d_o.clone()
                .filter(success.clone().and(d_o.clone().is_not_null()))
                .alias("distance_overheads"),
            // Failures are infinite (null); a success without a distance
            // overhead (a run with problems) is left out rather than
            // counted as one.
            when(success.clone())
                .then(d_o.clone())
                .otherwise(lit(NULL))
                .filter(success.clone().not().or(d_o.is_not_null()))
                .alias("team_results"),
            of_successes("travelled_distance_m", "travelled_distance_mean_m"),
            of_successes("time_to_target_s", "time_to_target_mean_s"),
            of_successes("ratio_in_plume", "ratio_in_plume_mean"),
            of_successes("upwind_speed_m_s", "upwind_speed_mean_m_s"),
            of_successes("mean_speed_m_s", "mean_speed_m_s"),
            col("run_id")
                .filter(col("problems").neq(lit("")))
                .alias("problem_runs"),
            col("problems")
                .filter(col("problems").neq(lit("")))
                .alias("problem_texts"),
            col("team_size").max().alias("team_size"),
            failures("time limit", "failures_time_limit"),
            failures("touched wall", "failures_touched_wall"),
            failures("gave up", "failures_gave_up"),
            failures("other", "failures_other"),
            col("outcome")
                .eq(lit("aborted"))
                .sum()
                .cast(DataType::UInt64)
                .alias("aborted"),
        ])
        .sort(["group"], Default::default())
}

/// The per-configuration table (the thesis's Table 3.1) from the per-run
/// metrics frame: [`group_table`], then per group the intervals, team
/// expectations and problems (in parallel over groups).
pub fn summarise(
    metrics: &DataFrame,
    options: &SummaryOptions,
) -> Result<Vec<ConfigurationStatistics>, crate::AnalysisError> {
    let failed = |e: PolarsError| crate::AnalysisError::Table(format!("configurations: {e}"));
    let groups = group_table(metrics.clone().lazy())
        .collect()
        .map_err(failed)?;
    let text = |name: &str| -> PolarsResult<Vec<String>> {
        Ok(groups
            .column(name)?
            .str()?
            .iter()
            .map(|v| v.unwrap_or("").to_string())
            .collect())
    };
    let count = |name: &str| -> PolarsResult<Vec<usize>> {
        Ok(groups
            .column(name)?
            .u64()?
            .iter()
            .map(|v| v.unwrap_or(0) as usize)
            .collect())
    };
    let mean = |name: &str| -> PolarsResult<Vec<Option<f64>>> {
        Ok(groups.column(name)?.f64()?.iter().collect())
    };
    let list = |name: &str| -> PolarsResult<Vec<Series>> {
        let lists = groups.column(name)?.list()?;
        Ok((0..lists.len())
            .map(|i| lists.get_as_series(i).unwrap_or_default())
            .collect())
    };
    let floats = |s: &Series| -> PolarsResult<Vec<Option<f64>>> { Ok(s.f64()?.iter().collect()) };
    let strings = |s: &Series| -> PolarsResult<Vec<String>> {
        Ok(s.str()?
            .iter()
            .map(|v| v.unwrap_or("").to_string())
            .collect())
    };
    let names = text("group").map_err(failed)?;
    let runs = count("runs").map_err(failed)?;
    let causes: Vec<Vec<usize>> = [
        "failures_time_limit",
        "failures_touched_wall",
        "failures_gave_up",
        "failures_other",
        "aborted",
    ]
    .iter()
    .map(|c| count(c))
    .collect::<PolarsResult<_>>()
    .map_err(failed)?;
    let successes = count("successes").map_err(failed)?;
    let means: Vec<Vec<Option<f64>>> = [
        "travelled_distance_mean_m",
        "time_to_target_mean_s",
        "ratio_in_plume_mean",
        "upwind_speed_mean_m_s",
        "mean_speed_m_s",
    ]
    .iter()
    .map(|c| mean(c))
    .collect::<PolarsResult<_>>()
    .map_err(failed)?;
    let overheads: Vec<Vec<f64>> = list("distance_overheads")
        .and_then(|l| {
            l.iter()
                .map(|s| Ok(floats(s)?.into_iter().flatten().collect()))
                .collect()
        })
        .map_err(failed)?;
    let results: Vec<Vec<Option<f64>>> = list("team_results")
        .and_then(|l| l.iter().map(floats).collect())
        .map_err(failed)?;
    let problem_runs: Vec<Vec<String>> = list("problem_runs")
        .and_then(|l| l.iter().map(strings).collect())
        .map_err(failed)?;
    let problem_texts: Vec<Vec<String>> = list("problem_texts")
        .and_then(|l| l.iter().map(strings).collect())
        .map_err(failed)?;
    let team_size: Vec<Option<u32>> = groups
        .column("team_size")
        .and_then(|c| Ok(c.u32()?.iter().collect()))
        .map_err(failed)?;
    Ok((0..names.len())
        .into_par_iter()
        .map(|gi| {
            let n = runs[gi];
            let successes = successes[gi];
            let d_o = overheads[gi].clone();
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
            let teams = options
                .team_sizes
                .iter()
                .filter_map(|&k| teams::expected_team(&results[gi], k, options.team_samples, seed))
                .collect();
            let problems = problem_runs[gi]
                .iter()
                .zip(&problem_texts[gi])
                .flat_map(|(run, texts)| texts.split("; ").map(move |p| format!("{run}: {p}")))
                .collect();
            ConfigurationStatistics {
                configuration: names[gi].clone(),
                runs: n,
                successes,
                success_rate: successes as f64 / n as f64,
                failures: datasets::FailureCounts {
                    time_limit: causes[0][gi],
                    touched_wall: causes[1][gi],
                    gave_up: causes[2][gi],
                    other: causes[3][gi],
                    aborted: causes[4][gi],
                },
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
                travelled_distance_mean_m: means[0][gi],
                time_to_target_mean_s: means[1][gi],
                ratio_in_plume_mean: means[2][gi],
                upwind_speed_mean_m_s: means[3][gi],
                mean_speed_m_s: means[4][gi],
                problems,
                teams,
                measured_team_size: team_size[gi].map(|s| s as usize).filter(|s| *s > 1),
                distance_overheads: d_o,
                bootstrap_means,
            }
        })
        .collect())
}

/// Bootstrap intervals of the difference of mean distance overheads for
/// every pair of configurations (from each one's bootstrap means).
pub fn compare_all(
    configurations: &[ConfigurationStatistics],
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
