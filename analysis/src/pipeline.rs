//! The executor of the metric queries: samples batch by batch through the
//! two aggregations ([`metrics::robot_paths_frame`], the one-pass form of
//! [`metrics::robot_paths`], and [`metrics::robot_odor`]),
//! whose small outputs are concatenated, then the per-run query
//! ([`metrics::run_metrics`]) on the runs table. Memory is one batch of
//! samples (see [`crate::BATCH_ROWS`]) whatever the size of the dataset.
//!
//! Why batches rather than polars' streaming engine: the path length is a
//! difference between consecutive poses within a group, which polars'
//! streaming group-by does not run out of core in this version (it falls
//! back to loading everything). Runs are contiguous in our files, so cutting
//! at a run boundary gives the same answer.

use std::collections::HashMap;
use std::path::PathBuf;

use polars::prelude::*;

use crate::input::{self, Progress, RunRecord};
use crate::metrics::{self, MetricOptions};
use crate::thresholds::{self, RobotThreshold, ThresholdSource};
use crate::AnalysisError;

/// What the metric queries compute, and on which runs.
#[derive(Debug, Clone, Default)]
pub struct MetricQuery {
    /// How the metrics are measured.
    pub options: MetricOptions,
    /// Group runs by this field (configuration by default).
    pub group_by: Option<String>,
    /// Only the runs this SQL condition selects.
    pub selection: Option<String>,
    /// More aggregations per run and robot over the poses (`t`, `x`, `y`,
    /// `finite`), carried into the per-run frame for the result robot.
    pub path_aggregates: Vec<Expr>,
    /// Samples per batch (0: [`crate::BATCH_ROWS`]).
    pub batch_rows: usize,
}

/// The per-run metrics of a set of datasets.
#[derive(Debug, Clone)]
pub struct RunMetricsFrame {
    /// The selected runs' records, in the frame's order.
    pub runs: Vec<RunRecord>,
    /// One row per selected run ([`run_metrics`](crate::run_metrics)),
    /// with `poses`: what its path was measured on.
    pub frame: DataFrame,
    /// Every selected run's robots' plume thresholds, run by run.
    pub thresholds: Vec<RobotThreshold>,
}

fn polars_error(what: &str) -> impl Fn(PolarsError) -> AnalysisError + '_ {
    move |e| AnalysisError::Table(format!("{what}: {e}"))
}

/// Reads `datasets` and computes every selected run's metrics;
/// `progress` is told how far reading has come.
pub fn compute_run_metrics(
    datasets: &[PathBuf],
    query: &MetricQuery,
    progress: &mut dyn FnMut(Progress),
) -> Result<RunMetricsFrame, AnalysisError> {
    let mut paths: Vec<LazyFrame> = Vec::new();
    let mut odor: Vec<LazyFrame> = Vec::new();
    let options = query.options;
    // Thresholds measured over a --baseline-window, by run and robot.
    let mut measured: HashMap<(String, u32), RobotThreshold> = HashMap::new();
    let mut pose_origins: HashMap<String, String> = HashMap::new();
    let mut on_batch = |batch: input::Batch| -> Result<(), AnalysisError> {
        pose_origins.extend(batch.pose_origins);
        if batch.poses.height() > 0 {
            let p =
                metrics::robot_paths_frame(&batch.poses, options.smoothing, &query.path_aggregates)
                    .map_err(polars_error("poses"))?;
            paths.push(p.lazy());
        }
        if batch.odor.height() > 0 {
            let mut stated: Vec<RobotThreshold> = batch
                .runs
                .iter()
                .flat_map(|r| thresholds::stated_thresholds(r, &options.threshold))
                .collect();
            thresholds::measure_baselines(&mut stated, &batch.odor, &options.threshold)
                .map_err(polars_error("odor"))?;
            let frame = thresholds::thresholds_frame(&stated);
            measured.extend(
                stated
                    .into_iter()
                    .filter(|t| t.source == ThresholdSource::Baseline)
                    .map(|t| ((t.run_id.clone(), t.robot), t)),
            );
            let searched =
                metrics::odor_after_release(batch.odor.lazy(), batch.poses.clone().lazy());
            let o = metrics::robot_odor(searched, frame.lazy())
                .collect()
                .map_err(polars_error("odor"))?;
            odor.push(o.lazy());
        }
        Ok(())
    };
    let (runs, keep) = input::read_batches(
        datasets,
        query.group_by.as_deref(),
        query.selection.as_deref(),
        options.poses,
        if query.batch_rows == 0 {
            input::BATCH_ROWS
        } else {
            query.batch_rows
        },
        &mut on_batch,
        progress,
    )?;
    let runs: Vec<RunRecord> = runs
        .into_iter()
        .zip(keep)
        .filter_map(|(r, k)| k.then_some(r))
        .collect();
    let runs_frame = input::runs_frame(&runs).map_err(polars_error("runs"))?;
    if paths.is_empty() {
        let none = input::empty_frame(&input::POSE_COLUMNS).lazy();
        paths.push(metrics::robot_paths(
            none,
            options.smoothing,
            &query.path_aggregates,
        ));
    }
    if odor.is_empty() {
        let none = input::empty_frame(&input::ODOR_COLUMNS).lazy();
        odor.push(metrics::robot_odor(
            none,
            thresholds::thresholds_frame(&[]).lazy(),
        ));
    }
    let thresholds: Vec<RobotThreshold> = runs
        .iter()
        .flat_map(|r| thresholds::stated_thresholds(r, &options.threshold))
        .map(|t| match t.source {
            ThresholdSource::Baseline => measured.remove(&(t.run_id.clone(), t.robot)).unwrap_or(t),
            _ => t,
        })
        .collect();
    let (ids, labels): (Vec<&str>, Vec<&str>) = runs
        .iter()
        .map(|r| {
            (
                r.run_id.as_str(),
                pose_origins.get(&r.run_id).map_or("none", String::as_str),
            )
        })
        .unzip();
    let poses_frame = DataFrame::new(
        ids.len(),
        vec![
            Column::new("run_id".into(), ids),
            Column::new("poses".into(), labels),
        ],
    )
    .map_err(polars_error("runs"))?;
    let runs_frame = runs_frame
        .lazy()
        .join(
            poses_frame.lazy(),
            [col("run_id")],
            [col("run_id")],
            JoinArgs::new(JoinType::Left),
        )
        .collect()
        .map_err(polars_error("runs"))?;
    let paths = concat(paths, UnionArgs::default())
        .and_then(|lf| lf.collect())
        .map_err(polars_error("poses"))?;
    check_contiguous(&paths)?;
    let frame = metrics::run_metrics(
        runs_frame.lazy(),
        paths.lazy(),
        concat(odor, UnionArgs::default()).map_err(polars_error("odor"))?,
        &options,
    )
    .collect()
    .map_err(polars_error("metrics"))?;
    Ok(RunMetricsFrame {
        runs,
        frame,
        thresholds,
    })
}

/// A run whose samples are split between places of a file (not contiguous)
/// would be aggregated twice: said rather than miscounted.
fn check_contiguous(paths: &DataFrame) -> Result<(), AnalysisError> {
    if paths.height() == 0 {
        return Ok(());
    }
    let duplicated = paths
        .clone()
        .lazy()
        .group_by([col("run_id"), col("robot")])
        .agg([len().alias("parts")])
        .filter(col("parts").gt(lit(1)))
        .limit(1)
        .collect()
        .map_err(polars_error("poses"))?;
    if duplicated.height() == 0 {
        return Ok(());
    }
    if let Some(id) = duplicated
        .column("run_id")
        .ok()
        .and_then(|c| c.str().ok()?.get(0).map(str::to_string))
    {
        return Err(AnalysisError::Table(format!(
            "the poses of run '{id}' are not contiguous in their file (a run's rows must follow each other, as `datasets export` writes them)"
        )));
    }
    Ok(())
}
