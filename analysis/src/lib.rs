//! Recorded runs to the numbers and figures of a paper, as polars queries.
//!
//! The principal types:
//! - [`analyze`] / [`analyze_datasets`] read datasets (folders of run files
//!   or exported Parquet folders) under [`AnalysisOptions`] and return an
//!   [`Analysis`]: the per-run frame (`metrics`, rows as [`RunMetrics`]),
//!   one [`ConfigurationStatistics`] per configuration (the row of the
//!   thesis's Table 3.1 with its intervals), [`Comparison`]s and
//!   [`TeamCheck`]s;
//! - [`write_report`] writes it as CSV, Parquet, JSON, figures (SVG/PNG,
//!   drawn by `charts`) and `report.html`, which opens with a [`Preamble`]
//!   and sets a Table 3.1 sweep beside [`THESIS_TABLE_3_1`]; each figure
//!   beside the CSV of its data; [`write_figures`] writes the figures
//!   alone, for a manuscript, in the [`FigureFormat`]s asked (PDF with its
//!   fonts embedded);
//! - the per-run metrics are `LazyFrame` to `LazyFrame` functions
//!   ([`robot_paths`], [`robot_odor`], [`run_metrics`]): d_t raw or
//!   smoothed, d_u, d_o, time, ratio in plume, speeds and the problems that
//!   stopped a metric; [`compute_run_metrics`] runs them over datasets batch
//!   by batch (data larger than memory), with a `--where` selection;
//! - every robot of a team by its place in it ([`robot_metrics`],
//!   `robots.csv`: the thesis's Figure 5.4), a moving source's d_u to
//!   where it was at arrival, collisions and wall-following time, and
//!   runs left out by the experimenter's [`Annotations`]
//!   (`analyze --annotations FILE`);
//! - the intervals ([`t_interval`], [`exponential_interval`],
//!   [`bootstrap_bca`], [`wilson`], ...) and the team expectations
//!   ([`expected_team`]) are plain functions over samples.
//!
//! A metric of one's own is one more expression. Here the path table of
//! two robots gets each robot's largest y beside the path length:
//!
//! ```
//! use analysis::{robot_paths, Smoothing};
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

#![deny(missing_docs)]

mod annotations;
mod input;
mod metrics;
mod pipeline;
mod report;
mod stats;
mod summary;
mod table;
mod teams;
pub mod theory;
mod thresholds;
mod trajectories;
pub mod tunnel;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use polars::prelude::DataFrame;
use serde::Serialize;

pub use annotations::{Annotations, AnnotationsError, LeftOutRun, ANNOTATIONS_HEADER};
pub use charts::FigureFormat;
pub use input::{
    obstacles_text, read_batches, read_runs_samples, runs_frame, select_runs, Batch, PoseSource,
    Progress, RunLocation, RunRecord, BATCH_ROWS, BEHAVIOUR_COLUMNS, ODOR_COLUMNS, POSE_COLUMNS,
};
pub use metrics::{
    odor_after_release, robot_behaviour_frame, robot_metrics, robot_metrics_rows, robot_odor,
    robot_odor_frame, robot_paths, robot_paths_frame, run_metrics, run_metrics_rows, MetricOptions,
    RobotMetrics, RunMetrics, Smoothing, UpwindDistance, COLLISION_BEHAVIOUR, ROBOT_METRIC_COLUMNS,
    RUN_METRIC_COLUMNS, WALL_FOLLOWING_BEHAVIOUR,
};
pub use pipeline::{compute_run_metrics, MetricQuery, MetricSeconds, RunMetricsFrame};
pub use report::{
    write_figures, write_report, Preamble, PreambleStep, PreambleSteps, ThesisRow, PREAMBLE_FORMAT,
    THESIS_CAMPAIGN, THESIS_TABLE_3_1,
};
pub use stats::{
    bootstrap_bca, bootstrap_difference, bootstrap_percentile, chi_square_quantile,
    clopper_pearson, exponential_interval, t_interval, t_quantile, tukey_box, wilson, Interval,
};
pub use summary::{
    compare_all, group_table, summarise, Comparison, ConfigurationStatistics, IntervalMethods,
    SummaryOptions, Unavailable,
};
pub use teams::{expected_team, expected_team_success, robot_places, TeamExpectation};
pub use thresholds::{
    measure_baselines, stated_thresholds, thresholds_frame, RobotThreshold, ThresholdFallback,
    ThresholdSource,
};
pub use trajectories::{Trajectories, TRAJECTORY_RUNS};

/// Why an analysis or its report could not be made.
#[derive(Debug, thiserror::Error)]
pub enum AnalysisError {
    /// A dataset that cannot be opened or a run file that cannot be read.
    #[error(transparent)]
    Dataset(#[from] datasets::DatasetError),
    /// An exported Parquet folder that cannot be read.
    #[error(transparent)]
    Tables(#[from] datasets::tables::TablesError),
    /// A polars query over the samples or the tables failed (what, and
    /// polars' message).
    #[error("table: {0}")]
    Table(String),
    /// A `--where` condition that cannot be evaluated on the runs table.
    #[error("--where '{condition}': {reason} (the runs table has run_id, campaign, configuration, algorithm, group, outcome, success, outcome_time_s, duration_s, source_x, source_y, source_radius, team_size, odor_threshold, outcome_reason, failure, obstacles, source_crosswind_m, source_speed_m_s and param_NAME per algorithm parameter)")]
    Selection {
        /// The condition as given.
        condition: String,
        /// polars' reason, without its query plan.
        reason: String,
    },
    /// A figure that could not be drawn.
    #[error(transparent)]
    Figure(#[from] charts::FigureError),
    /// A report file that could not be written.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file or folder.
        path: std::path::PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// A file that could not be read (a preamble).
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file.
        path: std::path::PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// A preamble steps file that is not one.
    #[error("{path}: not a preamble steps file ({reason})")]
    Preamble {
        /// The file.
        path: std::path::PathBuf,
        /// What is wrong, e.g. serde's message with line and column.
        reason: String,
    },
    /// An annotations file (`--annotations`) that cannot be read or is
    /// not one (with its path and line).
    #[error(transparent)]
    Annotations(#[from] AnnotationsError),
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

/// What an analysis computes and on which runs.
#[derive(Debug, Clone, Default)]
pub struct AnalysisOptions {
    /// Group runs by this field: `configuration` (the default when `None`),
    /// `algorithm`, `campaign`, `obstacles` (the obstacle configuration,
    /// [`obstacles_text`]) or an algorithm parameter's name.
    pub group_by: Option<String>,
    /// Only the runs this SQL condition selects (polars SQL over the runs
    /// table, see [`runs_frame`]).
    pub selection: Option<String>,
    /// How the per-run metrics are measured (smoothing, d_u, the plume
    /// threshold of runs that record none, which poses).
    pub metrics: MetricOptions,
    /// The per-configuration statistics' intervals, level, seed and teams.
    pub summary: SummaryOptions,
    /// More aggregations per run and robot over the poses, carried into
    /// the per-run frame ([`MetricQuery::path_aggregates`]).
    pub path_aggregates: Vec<polars::prelude::Expr>,
    /// Samples read per batch (0: [`BATCH_ROWS`]); the results do
    /// not depend on it.
    pub batch_rows: usize,
    /// The runs the trajectory figure shows, by id (`--trajectories`);
    /// empty: the first [`TRAJECTORY_RUNS`] of the first configuration.
    pub trajectory_runs: Vec<String>,
    /// Runs the experimenter leaves out (`--annotations FILE`, thesis
    /// 3.3.3.3: detrimental wind readings), after the selection; the
    /// report lists those it left out.
    pub annotations: Option<Annotations>,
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
        match self.metrics.threshold {
            ThresholdFallback::Fixed(v) if !v.is_finite() => {
                return bad("--threshold", format!("must be finite, got {v}"));
            }
            ThresholdFallback::Baseline {
                window_s: (a, b), ..
            } if !(a.is_finite() && b.is_finite() && a <= b) => {
                return bad(
                    "--baseline-window",
                    format!("must be START:END seconds with START <= END, got {a}:{b}"),
                );
            }
            _ => {}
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
    /// Runs analysed (after the selection).
    pub runs: usize,
    /// How the path length d_t is measured, in words ([`Smoothing::describe`]).
    pub smoothing: String,
    /// How d_u is measured, in words.
    pub upwind_distance: String,
    /// The plume threshold of robots whose run records none and states no
    /// `threshold` parameter, in words ([`ThresholdFallback::describe`]).
    pub threshold_fallback: String,
    /// How many robots' thresholds came from where
    /// ([`ThresholdSource::as_str`]; `none`: no ratio in plume).
    pub threshold_sources: BTreeMap<String, usize>,
    /// Which poses the paths are measured on, in words ([`PoseSource::describe`]).
    pub poses: String,
    /// How many runs were measured on which poses (`camera`, `odometry
    /// (the run has no camera poses)`, ...).
    pub pose_origins: BTreeMap<String, usize>,
    /// The confidence level of every interval, 0 to 1.
    pub level: f64,
    /// One row per configuration (group), in the group table's order.
    pub configurations: Vec<ConfigurationStatistics>,
    /// Every pair of configurations' difference of mean distance overhead.
    pub comparisons: Vec<Comparison>,
    /// Measured team configurations set against the expectation from the
    /// matching single-robot configuration (same parameters but team size).
    pub team_checks: Vec<TeamCheck>,
    /// The per-run metrics frame ([`run_metrics`]): one row per
    /// run with [`RUN_METRIC_COLUMNS`] and the runs table's columns.
    #[serde(skip)]
    pub metrics: DataFrame,
    /// Its rows as structs.
    #[serde(skip)]
    pub run_metrics: Vec<RunMetrics>,
    /// Every analysed robot's plume threshold and where it came from, run
    /// by run (`thresholds.csv`).
    #[serde(skip)]
    pub thresholds: Vec<RobotThreshold>,
    /// The analysed runs' records, in the frame's order.
    #[serde(skip)]
    pub records: Vec<RunRecord>,
    /// The datasets read.
    #[serde(skip)]
    pub sources: Vec<String>,
    /// The trajectories of the report's figure: the runs chosen by
    /// [`AnalysisOptions::trajectory_runs`], else the first configuration's
    /// (their samples read once, when the analysis was made).
    #[serde(skip)]
    pub trajectories: Option<Trajectories>,
    /// What the report opens with (for example what made the data, by the
    /// demo); none by default.
    #[serde(skip)]
    pub preamble: Preamble,
    /// Wall-clock time of the analysis, seconds.
    pub seconds: f64,
    /// The annotated runs left out (read and selected, then left out by
    /// [`AnalysisOptions::annotations`]), in reading order; not in the
    /// JSON while none are.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub left_out: Vec<LeftOutRun>,
    /// The annotations file the runs were left out by, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub annotations: Option<std::path::PathBuf>,
    /// Annotated run ids that are in none of the analysed datasets (or
    /// that the selection left out): listed so that a typo is seen.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub annotations_unmatched: Vec<String>,
    /// One row per analysed run and robot ([`robot_metrics`]:
    /// [`ROBOT_METRIC_COLUMNS`], `robots.csv`).
    #[serde(skip)]
    pub robots: DataFrame,
    /// Its rows as structs.
    #[serde(skip)]
    pub robot_metrics: Vec<RobotMetrics>,
}

impl Analysis {
    /// The per-configuration table as `configurations.csv` has it: one row
    /// per configuration and interval.
    pub fn configurations_frame(&self) -> Result<DataFrame, AnalysisError> {
        report::configurations_table(self)
            .frame()
            .map_err(|e| AnalysisError::Table(format!("configurations: {e}")))
    }

    /// The configurations' names in the figures' order: numerically if
    /// every name is a number (a sweep over a parameter), else as in
    /// [`Analysis::configurations`].
    pub(crate) fn figure_order(&self) -> Vec<String> {
        figure_order(&self.configurations)
    }
}

/// See [`Analysis::figure_order`].
fn figure_order(configurations: &[ConfigurationStatistics]) -> Vec<String> {
    let mut names: Vec<String> = configurations
        .iter()
        .map(|c| c.configuration.clone())
        .collect();
    if names.iter().all(|n| n.parse::<f64>().is_ok()) {
        names.sort_by(|a, b| {
            a.parse::<f64>()
                .unwrap()
                .total_cmp(&b.parse::<f64>().unwrap())
        });
    }
    names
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
    progress: &mut dyn FnMut(Progress),
) -> Result<Analysis, AnalysisError> {
    let started = std::time::Instant::now();
    options.validate()?;
    let query = pipeline::MetricQuery {
        options: options.metrics,
        group_by: options.group_by.clone(),
        selection: options.selection.clone(),
        path_aggregates: options.path_aggregates.clone(),
        batch_rows: options.batch_rows,
        left_out: options
            .annotations
            .iter()
            .flat_map(|a| a.runs.iter().map(|r| r.run_id.clone()))
            .collect(),
    };
    let computed = pipeline::compute_run_metrics(datasets, &query, progress)?;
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
    let robot_metrics = metrics::robot_metrics_rows(&computed.robots)
        .map_err(|e| AnalysisError::Table(format!("robots: {e}")))?;
    let (left_out, annotations_unmatched) = match &options.annotations {
        None => (Vec::new(), Vec::new()),
        Some(a) => {
            let out: Vec<LeftOutRun> = computed
                .left_out
                .iter()
                .filter_map(|id| a.runs.iter().find(|r| &r.run_id == id).cloned())
                .collect();
            let unmatched = a
                .runs
                .iter()
                .filter(|r| !computed.left_out.contains(&r.run_id))
                .map(|r| r.run_id.clone())
                .collect();
            (out, unmatched)
        }
    };
    let configurations = summary::summarise(&computed.frame, &options.summary)?;
    let comparisons = summary::compare_all(&configurations, &options.summary);
    let team_checks = team_checks(&computed.runs, &configurations, &options.summary);
    let first = figure_order(&configurations).into_iter().next();
    let choice = match (&options.trajectory_runs, &first) {
        (ids, _) if !ids.is_empty() => Some(trajectories::TrajectoryChoice::Runs(ids)),
        (_, Some(first)) => Some(trajectories::TrajectoryChoice::FirstOf(first)),
        _ => None,
    };
    let trajectories = match choice {
        Some(choice) => trajectories::read_trajectories(
            choice,
            &computed.runs,
            &computed.thresholds,
            options.metrics.poses,
        )?,
        None => None,
    };
    let mut threshold_sources: BTreeMap<String, usize> = BTreeMap::new();
    for t in &computed.thresholds {
        let source = match t.threshold {
            Some(_) => t.source.as_str(),
            None => ThresholdSource::Missing.as_str(),
        };
        *threshold_sources.entry(source.into()).or_default() += 1;
    }
    let mut pose_origins: BTreeMap<String, usize> = BTreeMap::new();
    for r in &run_metrics {
        *pose_origins.entry(r.poses.clone()).or_default() += 1;
    }
    Ok(Analysis {
        runs: computed.runs.len(),
        smoothing: options.metrics.smoothing.describe(),
        upwind_distance: options.metrics.upwind_distance.describe(),
        threshold_fallback: options.metrics.threshold.describe(),
        threshold_sources,
        poses: options.metrics.poses.describe(),
        pose_origins,
        level: options.summary.level,
        configurations,
        comparisons,
        team_checks,
        metrics: computed.frame,
        run_metrics,
        thresholds: computed.thresholds,
        records: computed.runs,
        sources: datasets.iter().map(|d| d.display().to_string()).collect(),
        trajectories,
        preamble: Preamble::None,
        seconds: started.elapsed().as_secs_f64(),
        left_out,
        annotations: options.annotations.as_ref().map(|a| a.origin.clone()),
        annotations_unmatched,
        robots: computed.robots,
        robot_metrics,
    })
}

/// A measured team configuration against its single-robot expectation.
#[derive(Debug, Clone, Serialize)]
pub struct TeamCheck {
    /// The single-robot configuration the expectation comes from.
    pub single: String,
    /// The configuration run with teams.
    pub team: String,
    /// Robots per team in the measured runs.
    pub team_size: u32,
    /// 1 - (1 - s)^N from the single configuration's success rate s, 0 to 1.
    pub expected_success: f64,
    /// The team configuration's success rate, 0 to 1.
    pub measured_success: f64,
    /// Mean Q_N of the Monte Carlo from the single configuration's runs.
    pub expected_mean_distance_overhead: Option<f64>,
    /// The team configuration's mean distance overhead.
    pub measured_mean_distance_overhead: Option<f64>,
}

/// Pairs each configuration run with teams with the single-robot
/// configuration whose parameters are the same apart from `team_size`.
fn team_checks(
    runs: &[RunRecord],
    configurations: &[ConfigurationStatistics],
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
fn single_results(c: &ConfigurationStatistics) -> Vec<Option<f64>> {
    let failures = c.runs - c.successes;
    c.distance_overheads
        .iter()
        .map(|d| Some(*d))
        .chain(std::iter::repeat_n(None, failures))
        .collect()
}
