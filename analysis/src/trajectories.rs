//! The few runs the report draws as paths shaded by odor (chosen with
//! `--trajectories RUN_ID,...`, or the first configuration's first few). The metric
//! pipeline keeps no samples (it streams batches, and with run files the
//! `--where` selection is only known once every run is read), so these
//! runs' samples are read once more, here, when the analysis is made.

use std::collections::BTreeMap;

use datasets::runlog::ReadMode;
use datasets::{Obstacle, RunMetadata, SourceMotion};
use polars::prelude::{DataFrame, PolarsError};

use crate::input::{read_runs_samples, PoseSource, RunRecord};
use crate::thresholds::RobotThreshold;
use crate::AnalysisError;

/// Runs shown in the trajectory figure when none are chosen, at most.
pub const TRAJECTORY_RUNS: usize = 5;

/// A few runs as paths shaded by the odor their robots sensed, with what
/// was on the floor: the runs chosen by id (`--trajectories`), else the
/// first [`TRAJECTORY_RUNS`] of the first configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectories {
    /// The configurations (the `--group-by` values) the shown runs belong
    /// to, each once in the runs' order, joined by ", ".
    pub configuration: String,
    /// The shown runs' ids, in order (one path each).
    pub run_ids: Vec<String>,
    /// The first run's arena, length (x) and width (y), metres.
    pub arena: (f64, f64),
    /// The first run's source: centre x, y and radius, metres (where it
    /// was at the release).
    pub source: (f64, f64, f64),
    /// The direction the wind blew towards in each shown run, radians
    /// counter-clockwise from +x (as the runs recorded it).
    pub wind_directions_rad: Vec<f64>,
    /// One path per run, its poses as (x m, y m, odor): the run's first
    /// odor reading at or after the pose (its last reading past the end),
    /// in sensor counts as recorded (NaN: the run has no reading).
    pub paths: Vec<Vec<(f64, f64, f64)>>,
    /// The smallest and largest odor reading of the shown runs (the
    /// colour bar's ends); (NaN, NaN) without a reading.
    pub odor_range: (f64, f64),
    /// The plume thresholds of the shown runs' robots, sensor counts,
    /// each once (sorted).
    pub thresholds: Vec<f64>,
    /// The obstacles on the floor in any shown run, each once.
    pub obstacles: Vec<Obstacle>,
    /// Where a moving source's centre was, sampled every second over each
    /// shown run with a moving source (one polyline per such run).
    pub source_paths: Vec<Vec<(f64, f64)>>,
}

impl Trajectories {
    /// The figure: the paths shaded by odor on a square-root scale from
    /// the smallest to the largest reading, the colour bar under the floor
    /// with the thresholds marked, the obstacles and a moving source's
    /// path.
    pub fn chart(&self) -> charts::TrajectoryChart {
        // The thresholds on the bar even where no reading reached them.
        let (low, high) = self
            .thresholds
            .iter()
            .fold(self.odor_range, |(lo, hi), t| (lo.min(*t), hi.max(*t)));
        let shading = (low.is_finite() && high.is_finite()).then(|| charts::Shading {
            label: "odor [sensor counts as recorded], square-root scale".into(),
            low,
            high,
            sqrt: true,
            thresholds: self.thresholds.clone(),
        });
        let runs = if self.run_ids.len() == 1 {
            format!("run {}", self.run_ids[0])
        } else {
            format!("{} runs", self.run_ids.len())
        };
        charts::TrajectoryChart {
            title: format!(
                "{}: {runs}, trajectories shaded by odor",
                self.configuration
            ),
            arena: self.arena,
            source: self.source,
            paths: self.paths.clone(),
            wind_rad: self.wind_directions_rad.clone(),
            shading,
            obstacles: self.obstacles.iter().map(floor_obstacle).collect(),
            source_path: self.source_paths.iter().flatten().copied().collect(),
        }
    }
}

/// An obstacle for the floor: its outline (a cylinder as a 48-gon) and
/// whether it is tall.
fn floor_obstacle(o: &Obstacle) -> charts::FloorObstacle {
    charts::FloorObstacle {
        outline: o.outline(48),
        tall: o.height() == datasets::ObstacleHeight::Tall,
    }
}

/// Which runs the trajectory figure shows.
pub(crate) enum TrajectoryChoice<'a> {
    /// The first [`TRAJECTORY_RUNS`] runs of this configuration.
    FirstOf(&'a str),
    /// These runs, by id (an id no analysed run has is an error).
    Runs(&'a [String]),
}

/// The trajectories of the runs `choice` picks from `runs`, their samples
/// (the poses `poses` chooses) and metadata read from where they are
/// stored, the robots' thresholds from `thresholds`; `None` if it picks
/// no run.
pub(crate) fn read_trajectories(
    choice: TrajectoryChoice<'_>,
    runs: &[RunRecord],
    thresholds: &[RobotThreshold],
    poses: PoseSource,
) -> Result<Option<Trajectories>, AnalysisError> {
    let picked: Vec<&RunRecord> = match choice {
        TrajectoryChoice::FirstOf(configuration) => runs
            .iter()
            .filter(|r| r.group == configuration)
            .take(TRAJECTORY_RUNS)
            .collect(),
        TrajectoryChoice::Runs(ids) => ids
            .iter()
            .map(|id| {
                runs.iter()
                    .find(|r| &r.run_id == id)
                    .ok_or_else(|| AnalysisError::Option {
                        option: "--trajectories",
                        reason: format!(
                            "names run '{id}', which is not among the {} analysed runs",
                            runs.len()
                        ),
                    })
            })
            .collect::<Result<_, _>>()?,
    };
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
    let finite = || odor.iter().map(|o| o.2).filter(|v| v.is_finite());
    let odor_range = match (finite().reduce(f64::min), finite().reduce(f64::max)) {
        (Some(lo), Some(hi)) => (lo, hi),
        _ => (f64::NAN, f64::NAN),
    };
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
                        .unwrap_or(f64::NAN);
                    (p.1, p.2, c)
                })
                .collect()
        })
        .collect();
    let mut shown_thresholds: Vec<f64> = thresholds
        .iter()
        .filter(|t| picked.iter().any(|r| r.run_id == t.run_id))
        .filter_map(|t| t.threshold)
        .filter(|t| t.is_finite())
        .collect();
    shown_thresholds.sort_by(f64::total_cmp);
    shown_thresholds.dedup();
    let metadata = read_metadata(&picked)?;
    let mut obstacles: Vec<Obstacle> = Vec::new();
    let mut source_paths = Vec::new();
    for (r, m) in picked.iter().zip(&metadata) {
        for o in &m.obstacles {
            if !obstacles.contains(o) {
                obstacles.push(*o);
            }
        }
        if let Some(motion) = m.source_motion {
            source_paths.push(source_path(&motion, m, r.duration_s));
        }
    }
    let mut configurations: Vec<&str> = Vec::new();
    for r in &picked {
        if !configurations.contains(&r.group.as_str()) {
            configurations.push(r.group.as_str());
        }
    }
    Ok(Some(Trajectories {
        configuration: configurations.join(", "),
        run_ids: picked.iter().map(|r| r.run_id.clone()).collect(),
        arena: r0.arena,
        source: r0.source,
        wind_directions_rad: picked.iter().map(|r| r.wind_direction_rad).collect(),
        paths,
        odor_range,
        thresholds: shown_thresholds,
        obstacles,
        source_paths,
    }))
}

/// Where a moving source's centre was over a run of `duration_s`, every
/// second (and at the end).
fn source_path(motion: &SourceMotion, m: &RunMetadata, duration_s: f64) -> Vec<(f64, f64)> {
    let end = if duration_s.is_finite() {
        duration_s.max(0.0)
    } else {
        0.0
    };
    let steps = end.ceil() as usize;
    (0..=steps)
        .map(|k| motion.position_at(&m.source, (k as f64).min(end)))
        .collect()
}

/// The picked runs' metadata (their obstacles and a moving source are not
/// in the runs' records), in the runs' order: from each run file, or from
/// the runs table of each exported folder.
fn read_metadata(picked: &[&RunRecord]) -> Result<Vec<RunMetadata>, AnalysisError> {
    let mut tables: BTreeMap<&std::path::Path, Vec<RunMetadata>> = BTreeMap::new();
    picked
        .iter()
        .map(|r| match &r.location {
            crate::RunLocation::RunFile(path) => {
                let file = datasets::runlog::read_run(path, ReadMode::Strict)
                    .map_err(datasets::DatasetError::from)?;
                Ok(file.run.metadata)
            }
            crate::RunLocation::Tables(root) => {
                if !tables.contains_key(root.as_path()) {
                    tables.insert(root, datasets::tables::read_run_metadata(root)?);
                }
                tables[root.as_path()]
                    .iter()
                    .find(|m| m.run_id == r.run_id)
                    .cloned()
                    .ok_or_else(|| {
                        AnalysisError::Table(format!(
                            "trajectories: run {} is not in {}",
                            r.run_id,
                            root.display()
                        ))
                    })
            }
        })
        .collect()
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
