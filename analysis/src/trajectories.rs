//! The few runs the report draws as paths shaded by odor. The metric
//! pipeline keeps no samples (it streams batches, and with run files the
//! `--where` selection is only known once every run is read), so these
//! runs' samples are read once more, here, when the analysis is made.

use polars::prelude::{DataFrame, PolarsError};

use crate::input::{read_runs_samples, PoseSource, RunRecord};
use crate::AnalysisError;

/// Runs shown in the trajectory figure, at most.
pub const TRAJECTORY_RUNS: usize = 5;

/// Up to [`TRAJECTORY_RUNS`] runs of one configuration as paths shaded by
/// the odor their robots sensed.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectories {
    /// The configuration (the `--group-by` value) the runs belong to: the
    /// first in the report's order.
    pub configuration: String,
    /// The first run's arena, length (x) and width (y), metres.
    pub arena: (f64, f64),
    /// The first run's source: centre x, y and radius, metres.
    pub source: (f64, f64, f64),
    /// The direction the wind blew towards in each shown run, radians
    /// counter-clockwise from +x (as the runs recorded it).
    pub wind_directions_rad: Vec<f64>,
    /// One path per run, its poses as (x m, y m, shade): the shade is
    /// sqrt(c / c_max) of the run's first odor reading at or after the pose
    /// (its last reading past the end), c_max the largest reading of all
    /// the shown runs.
    pub paths: Vec<Vec<(f64, f64, f64)>>,
}

/// The trajectories of the first [`TRAJECTORY_RUNS`] runs of
/// `configuration` in `runs`, their samples (the poses `poses` chooses)
/// read from where they are stored; `None` if it has no run.
pub(crate) fn read_trajectories(
    configuration: &str,
    runs: &[RunRecord],
    poses: PoseSource,
) -> Result<Option<Trajectories>, AnalysisError> {
    let picked: Vec<&RunRecord> = runs
        .iter()
        .filter(|r| r.group == configuration)
        .take(TRAJECTORY_RUNS)
        .collect();
    let Some(r0) = picked.first() else {
        return Ok(None);
    };
    let samples = read_runs_samples(&picked, poses)?;
    let odor = columns(&samples.odor, ["t", "value"])?;
    let poses = columns(&samples.poses, ["x", "y"])?;
    let t = samples
        .poses
        .column("t")
        .and_then(|c| Ok(c.f64()?.clone()))
        .map_err(failed)?;
    let max_odor = odor
        .iter()
        .map(|o| o.2)
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max)
        .max(1e-300);
    let paths = picked
        .iter()
        .map(|r| {
            let readings: Vec<(f64, f64)> = odor
                .iter()
                .filter(|o| o.0 == r.run_id)
                .map(|o| (o.1, o.2))
                .collect();
            poses
                .iter()
                .zip(t.iter())
                .filter(|(p, _)| p.0 == r.run_id)
                .map(|(p, t)| {
                    let t = t.unwrap_or(f64::NAN);
                    let k = readings.partition_point(|o| o.0 < t);
                    let c = readings
                        .get(k)
                        .or(readings.last())
                        .map(|o| o.1)
                        .unwrap_or(0.0);
                    (p.1, p.2, (c / max_odor).sqrt())
                })
                .collect()
        })
        .collect();
    Ok(Some(Trajectories {
        configuration: configuration.to_string(),
        arena: r0.arena,
        source: r0.source,
        wind_directions_rad: picked.iter().map(|r| r.wind_direction_rad).collect(),
        paths,
    }))
}

fn failed(e: PolarsError) -> AnalysisError {
    AnalysisError::Table(format!("trajectories: {e}"))
}

/// Rows of `frame` as (run_id, a, b) for its f64 columns `names`, a missing
/// value NaN.
fn columns(frame: &DataFrame, names: [&str; 2]) -> Result<Vec<(String, f64, f64)>, AnalysisError> {
    let ids = frame
        .column("run_id")
        .and_then(|c| Ok(c.str()?.clone()))
        .map_err(failed)?;
    let a = frame
        .column(names[0])
        .and_then(|c| Ok(c.f64()?.clone()))
        .map_err(failed)?;
    let b = frame
        .column(names[1])
        .and_then(|c| Ok(c.f64()?.clone()))
        .map_err(failed)?;
    Ok(ids
        .iter()
        .zip(a.iter())
        .zip(b.iter())
        .map(|((id, a), b)| {
            (
                id.unwrap_or("").to_string(),
                a.unwrap_or(f64::NAN),
                b.unwrap_or(f64::NAN),
            )
        })
        .collect())
}
