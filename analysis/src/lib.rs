//! Recorded runs to the numbers and figures of a paper.
//!
//! ```no_run
//! use analysis::{analyze, AnalysisOptions};
//! let result = analyze("runs/".as_ref(), &AnalysisOptions::default()).unwrap();
//! for c in &result.configurations {
//!     println!("{}: {}/{} successes, d_o {:?}", c.configuration, c.successes, c.runs, c.distance_overhead_mean);
//! }
//! ```
//!
//! - [`input`]: run metadata and pose/odor columns from run files or Parquet.
//! - [`metrics`]: per-run metrics (d_t, d_u, d_o, time, ratio in plume, speeds).
//! - [`stats`]: intervals (t, exponential, bootstrap percentile and BCa,
//!   Wilson, Clopper-Pearson, bootstrap difference); statrs underneath.
//! - [`teams`]: expected team performance Q_N and success 1 - (1 - s)^N.
//! - [`summary`]: the per-configuration table and comparisons.
//! - [`report`]: CSV, JSON, figures and the HTML report.
//! - [`figures`]: the charts (SVG and PNG from one description).

pub mod figures;
pub mod input;
pub mod metrics;
pub mod report;
pub mod stats;
pub mod summary;
mod table;
pub mod teams;

use std::collections::BTreeMap;
use std::path::Path;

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
    #[error("--where '{condition}': {reason} (the runs table has run_id, campaign, configuration, algorithm, outcome, success, duration_s and param_NAME per algorithm parameter)")]
    Selection { condition: String, reason: String },
    #[error(transparent)]
    Figure(#[from] figures::FigureError),
    #[error("cannot write {path}: {source}")]
    Write {
        path: std::path::PathBuf,
        source: std::io::Error,
    },
    /// Nothing to analyse, or an option out of range.
    #[error("{0}")]
    Empty(String),
}

#[derive(Debug, Clone, Default)]
pub struct AnalysisOptions {
    pub group_by: Option<String>,
    /// Only the runs this SQL condition selects (polars SQL over the runs
    /// table, see [`input::runs_frame`]).
    pub selection: Option<String>,
    pub metrics: MetricOptions,
    pub summary: SummaryOptions,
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
    #[serde(skip)]
    pub run_metrics: Vec<RunMetrics>,
    #[serde(skip)]
    pub input: input::AnalysisInput,
    pub seconds: f64,
}

/// Loads a dataset and computes metrics, the table and comparisons.
pub fn analyze(dataset: &Path, options: &AnalysisOptions) -> Result<Analysis, AnalysisError> {
    let started = std::time::Instant::now();
    let level = options.summary.level;
    if !(level > 0.0 && level < 1.0) {
        return Err(AnalysisError::Empty(format!(
            "the confidence level must be between 0 and 1, got {level}"
        )));
    }
    let input = input::load(
        dataset,
        options.group_by.as_deref(),
        options.selection.as_deref(),
    )?;
    if input.runs.is_empty() {
        return Err(AnalysisError::Empty(format!(
            "{}: no runs",
            dataset.display()
        )));
    }
    let run_metrics = metrics::compute_metrics(&input, &options.metrics);
    let mut team_sizes: BTreeMap<String, usize> = BTreeMap::new();
    for r in &input.runs {
        let e = team_sizes.entry(r.group.clone()).or_default();
        *e = (*e).max(r.robots.len());
    }
    let configurations = summary::summarise(&run_metrics, &team_sizes, &options.summary);
    let comparisons = summary::compare_all(&configurations, &options.summary);
    let team_checks = team_checks(&input, &configurations, &options.summary);
    Ok(Analysis {
        runs: input.runs.len(),
        smoothing: options.metrics.smoothing.describe(),
        upwind_distance: options.metrics.upwind_distance.describe(),
        level: options.summary.level,
        configurations,
        comparisons,
        team_checks,
        run_metrics,
        input,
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
    input: &input::AnalysisInput,
    configurations: &[ConfigurationSummary],
    options: &SummaryOptions,
) -> Vec<TeamCheck> {
    let mut signature: BTreeMap<&str, (String, usize)> = BTreeMap::new();
    for r in &input.runs {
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
