//! The executor of the metric queries: samples batch by batch through the
//! two aggregations ([`metrics::robot_paths_frame`] and
//! [`metrics::robot_odor_frame`], the one-pass forms of
//! [`metrics::robot_paths`] and [`metrics::robot_odor`]),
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
use std::time::Instant;

use polars::prelude::*;
use rayon::prelude::*;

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
    /// Runs left out by id (an annotations file's,
    /// [`crate::Annotations`]), after the selection.
    pub left_out: Vec<String>,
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
    /// One row per selected run and robot ([`metrics::robot_metrics`]
    /// with [`crate::robot_places`]: [`metrics::ROBOT_METRIC_COLUMNS`]).
    pub robots: DataFrame,
    /// The runs of [`MetricQuery::left_out`] that were read and selected
    /// (and so left out), by id in reading order.
    pub left_out: Vec<String>,
    /// Where the time went.
    pub seconds: MetricSeconds,
}

/// Where the time of [`compute_run_metrics`] went, wall-clock seconds.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MetricSeconds {
    /// Reading the samples (decoding Parquet or run files, choosing poses).
    pub reading: f64,
    /// The path aggregation ([`metrics::robot_paths_frame`]).
    pub paths: f64,
    /// The odor aggregation ([`metrics::robot_odor_frame`]) with the
    /// robots' thresholds.
    pub odor: f64,
    /// The runs table, the per-run join ([`metrics::run_metrics`]) and the
    /// contiguity check.
    pub join: f64,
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
    // Each (run, robot)'s release (its first pose time), kept from the pose
    // batches: an exported folder's odor arrives in batches of its own,
    // after the poses and without them.
    let mut released: HashMap<String, Vec<(u32, f64)>> = HashMap::new();
    let mut behaviours: Vec<LazyFrame> = Vec::new();
    let started = Instant::now();
    let (mut paths_s, mut odor_s) = (0.0, 0.0);
    let mut on_batch = |batch: input::Batch| -> Result<(), AnalysisError> {
        pose_origins.extend(batch.pose_origins);
        if batch.behaviour.height() > 0 {
            behaviours.push(
                metrics::robot_behaviour_frame(&batch.behaviour, &batch.runs)
                    .map_err(polars_error("behaviour"))?
                    .lazy(),
            );
        }
        if batch.poses.height() > 0 {
            let t = Instant::now();
            let parts = in_parallel(&batch.poses, |part| {
                metrics::robot_paths_frame(part, options.smoothing, &query.path_aggregates)
            })
            .map_err(polars_error("poses"))?;
            paths.extend(parts.into_iter().map(DataFrame::lazy));
            for ((run, robot), t) in
                metrics::release_times(&batch.poses).map_err(polars_error("poses"))?
            {
                released
                    .entry(run.to_string())
                    .or_default()
                    .push((robot, t));
            }
            paths_s += t.elapsed().as_secs_f64();
        }
        if batch.odor.height() > 0 {
            let t = Instant::now();
            let mut stated: Vec<RobotThreshold> = batch
                .runs
                .iter()
                .flat_map(|r| thresholds::stated_thresholds(r, &options.threshold))
                .collect();
            thresholds::measure_baselines(&mut stated, &batch.odor, &options.threshold)
                .map_err(polars_error("odor"))?;
            let releases = release_frame(&batch.runs, &released).map_err(polars_error("odor"))?;
            let parts = in_parallel(&batch.odor, |part| {
                metrics::robot_odor_frame(part, &releases, &stated)
            })
            .map_err(polars_error("odor"))?;
            odor.extend(parts.into_iter().map(DataFrame::lazy));
            measured.extend(
                stated
                    .into_iter()
                    .filter(|t| t.source == ThresholdSource::Baseline)
                    .map(|t| ((t.run_id.clone(), t.robot), t)),
            );
            odor_s += t.elapsed().as_secs_f64();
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
    let read = started.elapsed().as_secs_f64();
    let joined = Instant::now();
    let leave_out: std::collections::HashSet<&str> =
        query.left_out.iter().map(String::as_str).collect();
    let mut left_out = Vec::new();
    let runs: Vec<RunRecord> = runs
        .into_iter()
        .zip(keep)
        .filter(|(r, k)| {
            let listed = *k && leave_out.contains(r.run_id.as_str());
            if listed {
                left_out.push(r.run_id.clone());
            }
            *k && !listed
        })
        .map(|(r, _)| r)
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
    if behaviours.is_empty() {
        let none = input::empty_frame(&input::BEHAVIOUR_COLUMNS);
        behaviours.push(
            metrics::robot_behaviour_frame(&none, &[])
                .map_err(polars_error("behaviour"))?
                .lazy(),
        );
    }
    let paths = paths
        .lazy()
        .join(
            concat(behaviours, UnionArgs::default()).map_err(polars_error("behaviour"))?,
            [col("run_id"), col("robot")],
            [col("run_id"), col("robot")],
            JoinArgs::new(JoinType::Left),
        )
        .collect()
        .map_err(polars_error("behaviour"))?;
    let frame = metrics::run_metrics(
        runs_frame.clone().lazy(),
        paths.clone().lazy(),
        concat(odor, UnionArgs::default()).map_err(polars_error("odor"))?,
        &options,
    )
    .collect()
    .map_err(polars_error("metrics"))?;
    let robots = metrics::robot_metrics(
        runs_frame.lazy(),
        paths.lazy(),
        frame.clone().lazy(),
        &options,
    )
    .collect()
    .and_then(|robots| crate::teams::robot_places(&robots, &runs))
    .map_err(polars_error("robots"))?;
    Ok(RunMetricsFrame {
        runs,
        frame,
        thresholds,
        robots,
        left_out,
        seconds: MetricSeconds {
            reading: read - paths_s - odor_s,
            paths: paths_s,
            odor: odor_s,
            join: joined.elapsed().as_secs_f64(),
        },
    })
}

/// The release times of `runs`' robots as a pose frame (`run_id`,
/// `robot`, `t`: one row per robot with poses), which
/// [`metrics::robot_odor_frame`] takes the releases from as it would from
/// all the poses.
fn release_frame(
    runs: &[RunRecord],
    released: &HashMap<String, Vec<(u32, f64)>>,
) -> PolarsResult<DataFrame> {
    let (mut ids, mut robots, mut times) = (Vec::new(), Vec::new(), Vec::new());
    for r in runs {
        for &(robot, t) in released.get(&r.run_id).into_iter().flatten() {
            ids.push(r.run_id.as_str());
            robots.push(robot);
            times.push(t);
        }
    }
    DataFrame::new(
        ids.len(),
        vec![
            Column::new("run_id".into(), ids),
            Column::new("robot".into(), robots),
            Column::new("t".into(), times),
        ],
    )
}

/// `aggregate` over pieces of `samples` cut at run boundaries, one piece per
/// thread, in parallel; the outputs in the samples' order. A run is never
/// cut, so the outputs are those of `aggregate(samples)`, in pieces.
fn in_parallel(
    samples: &DataFrame,
    aggregate: impl Fn(&DataFrame) -> PolarsResult<DataFrame> + Sync,
) -> PolarsResult<Vec<DataFrame>> {
    let threads = rayon::current_num_threads().max(1);
    let height = samples.height();
    if threads == 1 || height < 1 << 16 {
        return Ok(vec![aggregate(samples)?]);
    }
    let mut cuts = vec![0];
    for (_, start, _) in input::run_spans(samples)? {
        if start >= cuts.len() * height / threads {
            cuts.push(start);
        }
    }
    cuts.push(height);
    cuts.dedup();
    cuts.par_windows(2)
        .map(|w| aggregate(&samples.slice(w[0] as i64, w[1] - w[0])))
        .collect()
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
