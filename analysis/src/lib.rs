//! Recorded runs to the numbers and figures of a paper, as polars queries.
//!
//! The principal pieces:
//! - [`metrics`]: the per-run metrics as `LazyFrame` to `LazyFrame`
//!   functions ([`metrics::robot_paths`], [`metrics::robot_odor`],
//!   [`metrics::run_metrics`]): d_t raw or smoothed, d_u, d_o, time, ratio
//!   in plume, speeds and the problems that stopped a metric;
//! - [`pipeline`]: their executor over run files or Parquet exports, batch
//!   by batch (data larger than memory), with a `--where` selection;
//! - [`summary`]: the per-configuration table (grouping and means in polars,
//!   intervals in [`stats`], team Monte Carlo in [`teams`]);
//! - [`analyze`] / [`analyze_datasets`]: all of it, returning an
//!   [`Analysis`] with the per-run frame (`metrics`) and the table;
//! - [`report`]: CSV, Parquet, JSON, the figures (SVG/PNG, drawn by
//!   `charts`) and HTML.
//!
//! A metric of one's own is one more expression. Here the path table of
//! two robots gets each robot's largest y beside the path length:
//!
//! ```
//! use analysis::metrics::{robot_paths, Smoothing};
//! use polars::prelude::*;
//!
//! let poses = df!(
//!     "run_id" => ["a", "a", "a", "a"],
//!     "robot" => [0u32, 1, 0, 1],
//!     "t" => [0.0, 0.0, 1.0, 1.0],
//!     "x" => [0.0, 5.0, 3.0, 5.0],
//!     "y" => [0.0, 1.0, 4.0, 2.5],
//! )?;
//! let paths = robot_paths(poses.lazy(), Smoothing::None, &[col("y").max().alias("y_max")])
//!     .sort(["robot"], Default::default())
//!     .collect()?;
//! let length = paths.column("path_length_m")?.f64()?;
//! assert_eq!((length.get(0), length.get(1)), (Some(5.0), Some(1.5)));
//! assert_eq!(paths.column("y_max")?.f64()?.get(1), Some(2.5));
//! # Ok::<(), PolarsError>(())
//! ```
//!
//! and a per-run one goes on the per-run frame of an analysis
//! (`analysis.metrics.lazy().with_column(...)`).

pub mod input;
pub mod metrics;
pub mod pipeline;
pub mod report;
pub mod stats;
pub mod summary;
mod table;
pub mod teams;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use polars::prelude::DataFrame;
use serde::Serialize;

pub use metrics::{MetricOptions, RunMetrics, Smoothing, UpwindDistance};
pub use summary::{Comparison, ConfigurationSummary, IntervalMethods, SummaryOptions, Unavailable};

#[derive(Debug, thiserror::Error)]
pub enum AnalysisError {
    #[error(transparent)]
    Dataset(#[from] datasets::dataset::DatasetError),
    #[error(transparent)]
    Tables(#[from] datasets::tables::TablesError),
    #[error("table: {0}")]
    Table(String),
    /// A `--where` condition that cannot be evaluated on the runs table.
    #[error("--where '{condition}': {reason} (the runs table has run_id, campaign, configuration, algorithm, group, outcome, success, outcome_time_s, duration_s, source_x, source_y, source_radius, team_size, odor_threshold and param_NAME per algorithm parameter)")]
    Selection { condition: String, reason: String },
    #[error(transparent)]
    Figure(#[from] charts::FigureError),
    #[error("cannot write {path}: {source}")]
    Write {
        path: std::path::PathBuf,
        source: std::io::Error,
    },
    /// Nothing to analyse.
    #[error("{0}")]
    Empty(String),
    /// An option out of its range (named as the command line names it).
    #[error("{option} {reason}")]
    Option {
        /// The option, e.g. `--level`.
        option: &'static str,
        /// What is wrong with its value.
        reason: String,
    },
}

#[derive(Debug, Clone, Default)]
pub struct AnalysisOptions {
    pub group_by: Option<String>,
    /// Only the runs this SQL condition selects (polars SQL over the runs
    /// table, see [`input::runs_frame`]).
    pub selection: Option<String>,
    pub metrics: MetricOptions,
    pub summary: SummaryOptions,
    /// More aggregations per run and robot over the poses, carried into
    /// the per-run frame ([`pipeline::MetricQuery::path_aggregates`]).
    pub path_aggregates: Vec<polars::prelude::Expr>,
    /// Samples read per batch (0: [`input::BATCH_ROWS`]); the results do
    /// not depend on it.
    pub batch_rows: usize,
}

impl AnalysisOptions {
    /// Checks every option's range, so that a bad value is refused before
    /// any data is read.
    pub fn validate(&self) -> Result<(), AnalysisError> {
        let bad = |option, reason: String| Err(AnalysisError::Option { option, reason });
        let level = self.summary.level;
        if !(level > 0.0 && level < 1.0) {
            return bad("--level", format!("must be between 0 and 1, got {level}"));
        }
        if self.summary.resamples < 100 {
            return bad(
                "--resamples",
                format!("must be at least 100, got {}", self.summary.resamples),
            );
        }
        if self.summary.team_sizes.contains(&0) {
            return bad("--teams", "team sizes must be at least 1".into());
        }
        if let metrics::UpwindDistance::ToTargetEdge { robot_radius_m } =
            self.metrics.upwind_distance
        {
            if !(robot_radius_m.is_finite() && robot_radius_m >= 0.0) {
                return bad(
                    "--robot-radius-m",
                    format!("must be zero or positive, got {robot_radius_m}"),
                );
            }
        }
        Ok(())
    }
}

/// Everything an analysis found.
#[derive(Debug, Clone, Serialize)]
pub struct Analysis {
    pub runs: usize,
    pub smoothing: String,
    /// How d_u is measured, in words.
    pub upwind_distance: String,
    pub level: f64,
    pub configurations: Vec<ConfigurationSummary>,
    pub comparisons: Vec<Comparison>,
    /// Measured team configurations set against the expectation from the
    /// matching single-robot configuration (same parameters but team size).
    pub team_checks: Vec<TeamCheck>,
    /// The per-run metrics frame ([`metrics::run_metrics`]): one row per
    /// run with [`metrics::RUN_METRIC_COLUMNS`] and the runs table's columns.
    #[serde(skip)]
    pub metrics: DataFrame,
    /// Its rows as structs.
    #[serde(skip)]
    pub run_metrics: Vec<RunMetrics>,
    /// The analysed runs' records, in the frame's order.
    #[serde(skip)]
    pub records: Vec<input::RunRecord>,
    /// The datasets read.
    #[serde(skip)]
    pub sources: Vec<String>,
    /// HTML placed at the top of the report (for example what made the
    /// data, by the demo); empty by default.
    #[serde(skip)]
    pub preamble: String,
    pub seconds: f64,
}

impl Analysis {
    /// The per-configuration table as `configurations.csv` has it: one row
    /// per configuration and interval.
    pub fn configurations_frame(&self) -> Result<DataFrame, AnalysisError> {
        report::configurations_table(self)
            .frame()
            .map_err(|e| AnalysisError::Table(format!("configurations: {e}")))
    }
}

/// Loads a dataset and computes metrics, the table and comparisons.
pub fn analyze(dataset: &Path, options: &AnalysisOptions) -> Result<Analysis, AnalysisError> {
    analyze_datasets(&[dataset.to_path_buf()], options, &mut |_| {})
}

/// [`analyze`] over several datasets at once (the shards of a cluster
/// sweep, say: a run id must not be in two), telling `progress` how far
/// reading has come.
pub fn analyze_datasets(
    datasets: &[PathBuf],
    options: &AnalysisOptions,
    progress: &mut dyn FnMut(input::Progress),
) -> Result<Analysis, AnalysisError> {
    let started = std::time::Instant::now();
    options.validate()?;
    let query = pipeline::MetricQuery {
        options: options.metrics,
        group_by: options.group_by.clone(),
        selection: options.selection.clone(),
        path_aggregates: options.path_aggregates.clone(),
        batch_rows: options.batch_rows,
    };
    let computed = pipeline::run_metrics(datasets, &query, progress)?;
    if computed.runs.is_empty() {
        let names: Vec<String> = datasets.iter().map(|d| d.display().to_string()).collect();
        return Err(AnalysisError::Empty(format!(
            "{}: no runs{}",
            names.join(", "),
            if options.selection.is_some() {
                " selected"
            } else {
                ""
            }
        )));
    }
    let run_metrics = metrics::run_metrics_rows(&computed.frame)
        .map_err(|e| AnalysisError::Table(format!("metrics: {e}")))?;
    let configurations = summary::summarise(&computed.frame, &options.summary)?;
    let comparisons = summary::compare_all(&configurations, &options.summary);
    let team_checks = team_checks(&computed.runs, &configurations, &options.summary);
    Ok(Analysis {
        runs: computed.runs.len(),
        smoothing: options.metrics.smoothing.describe(),
        upwind_distance: options.metrics.upwind_distance.describe(),
        level: options.summary.level,
        configurations,
        comparisons,
        team_checks,
        metrics: computed.frame,
        run_metrics,
        records: computed.runs,
        sources: datasets.iter().map(|d| d.display().to_string()).collect(),
        preamble: String::new(),
        seconds: started.elapsed().as_secs_f64(),
    })
}

/// A measured team configuration against its single-robot expectation.
#[derive(Debug, Clone, Serialize)]
pub struct TeamCheck {
    pub single: String,
    pub team: String,
    pub team_size: u32,
    pub expected_success: f64,
    pub measured_success: f64,
    pub expected_mean_distance_overhead: Option<f64>,
    pub measured_mean_distance_overhead: Option<f64>,
}

/// Pairs each configuration run with teams with the single-robot
/// configuration whose parameters are the same apart from `team_size`.
fn team_checks(
    runs: &[input::RunRecord],
    configurations: &[ConfigurationSummary],
    options: &SummaryOptions,
) -> Vec<TeamCheck> {
    let mut signature: BTreeMap<&str, (String, usize)> = BTreeMap::new();
    for r in runs {
        let mut p = r.parameters.clone();
        p.remove("team_size");
        let sig = serde_json::to_string(&p).unwrap_or_default();
        let e = signature.entry(r.group.as_str()).or_insert((sig, 0));
        e.1 = e.1.max(r.robots.len());
    }
    let mut out = Vec::new();
    for team in configurations {
        let Some((sig, n)) = signature.get(team.configuration.as_str()) else {
            continue;
        };
        if *n <= 1 {
            continue;
        }
        let single = configurations.iter().find(|c| {
            signature
                .get(c.configuration.as_str())
                .is_some_and(|(s, k)| s == sig && *k == 1)
        });
        let Some(single) = single else { continue };
        let results: Vec<Option<f64>> = single_results(single);
        let expectation =
            teams::expected_team(&results, *n as u32, options.team_samples, options.seed);
        out.push(TeamCheck {
            single: single.configuration.clone(),
            team: team.configuration.clone(),
            team_size: *n as u32,
            expected_success: teams::expected_team_success(single.success_rate, *n as u32),
            measured_success: team.success_rate,
            expected_mean_distance_overhead: expectation.and_then(|e| e.mean),
            measured_mean_distance_overhead: team.distance_overhead_mean,
        });
    }
    out
}

/// A configuration's single-robot results for the team Monte Carlo: the
/// successful runs' distance overheads, failures as `None`.
fn single_results(c: &ConfigurationSummary) -> Vec<Option<f64>> {
    let failures = c.runs - c.successes;
    c.distance_overheads
        .iter()
        .map(|d| Some(*d))
        .chain(std::iter::repeat_n(None, failures))
        .collect()
}
