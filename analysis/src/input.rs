//! What the analysis reads: the runs table (one row per run, a DataFrame a
//! `--where` condition is evaluated on) and the pose and odor samples as
//! DataFrames of whole runs, batch by batch, from run files or exported
//! Parquet folders: only the columns the metrics need, only the partitions
//! of selected runs, and never more than one batch in memory.

use std::collections::{BTreeMap, BTreeSet, HashMap, HashSet};
use std::path::{Path, PathBuf};

use datasets::runlog::ReadMode;
use datasets::{Dataset, DatasetKind};
use datasets::{OdorBaseline, OutcomeKind, ParameterValue, PoseOrigin, Run, RunMetadata, Stream};
use polars::prelude::*;

use crate::AnalysisError;

/// The pose columns the metrics read.
pub const POSE_COLUMNS: [&str; 5] = ["run_id", "robot", "t", "x", "y"];
/// The odor columns the metrics read.
pub const ODOR_COLUMNS: [&str; 4] = ["run_id", "robot", "t", "value"];
/// The behaviour columns the metrics read (collisions, wall following).
pub const BEHAVIOUR_COLUMNS: [&str; 4] = ["run_id", "robot", "t", "behaviour"];

/// The pose columns read from an exported table: [`POSE_COLUMNS`] and the
/// poses' `origin`, which [`PoseSource`] chooses by.
const POSE_TABLE_COLUMNS: [&str; 6] = ["run_id", "robot", "t", "x", "y", "origin"];

/// Which of a run's poses the paths are measured on. A run may carry
/// poses of several origins (cameras and the robots' own odometry, say);
/// they are never mixed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PoseSource {
    /// The cameras' (or the simulator's) poses; a run with only odometry
    /// poses is measured on them, and says so.
    #[default]
    Tracked,
    /// The robots' odometry poses alone (a run without any has no path).
    Odometry,
}

impl PoseSource {
    /// The origins to measure on, of those a run has.
    fn choose(&self, present: &HashSet<PoseOrigin>) -> HashSet<PoseOrigin> {
        let odometry: HashSet<PoseOrigin> = present
            .iter()
            .copied()
            .filter(|o| *o == PoseOrigin::Odometry)
            .collect();
        match self {
            PoseSource::Odometry => odometry,
            PoseSource::Tracked => {
                let tracked: HashSet<PoseOrigin> = present
                    .iter()
                    .copied()
                    .filter(|o| *o != PoseOrigin::Odometry)
                    .collect();
                if tracked.is_empty() {
                    odometry
                } else {
                    tracked
                }
            }
        }
    }

    /// What a run's path was measured on, in words: the origins used
    /// (`camera`, `simulation`, `odometry`, joined by `+`), `odometry (the
    /// run has no camera poses)` when odometry stood in, `none` without.
    fn label(&self, used: &HashSet<PoseOrigin>) -> String {
        if used.is_empty() {
            return match self {
                PoseSource::Odometry => "none (no odometry poses)".into(),
                PoseSource::Tracked => "none".into(),
            };
        }
        let mut names: Vec<&str> = used.iter().map(PoseOrigin::as_str).collect();
        names.sort_unstable();
        let text = names.join("+");
        if *self == PoseSource::Tracked && used.contains(&PoseOrigin::Odometry) {
            format!("{text} (the run has no camera poses)")
        } else {
            text
        }
    }

    /// The choice in words, for reports.
    pub fn describe(&self) -> String {
        match self {
            PoseSource::Tracked => {
                "camera (or simulation) poses; a run with only odometry poses is measured on them"
                    .into()
            }
            PoseSource::Odometry => "odometry poses alone (--poses odometry)".into(),
        }
    }
}

/// Rows per batch of a Parquet stream: about 200 MB of pose columns.
pub const BATCH_ROWS: usize = 1 << 22;

/// One run's facts the metrics need.
#[derive(Debug, Clone)]
pub struct RunRecord {
    /// The run's id, unique across the analysed datasets.
    pub run_id: String,
    /// The campaign (sweep or session) the run belongs to.
    pub campaign: String,
    /// The odor-source-localization algorithm the robots ran, e.g. `casting`.
    pub algorithm: String,
    /// The configuration's name (a row of the paper's table).
    pub configuration: String,
    /// The value of the `--group-by` field (the configuration by default).
    pub group: String,
    /// How the run ended (success, failure or aborted).
    pub outcome: OutcomeKind,
    /// When the outcome was decided, seconds from the run's start.
    pub outcome_time_s: Option<f64>,
    /// The recorded length of the run, seconds.
    pub duration_s: f64,
    /// The odor source: centre x, y and radius of its target area, metres.
    pub source: (f64, f64, f64),
    /// The arena's length and width, metres.
    pub arena: (f64, f64),
    /// The ids of the robots in the run (more than one: a team).
    pub robots: Vec<u32>,
    /// The algorithm's parameters by name (`param_NAME` in the runs table).
    pub parameters: BTreeMap<String, ParameterValue>,
    /// Where the run's samples are (to read a few runs again for figures).
    pub location: RunLocation,
    /// How the run was made, in words (its provenance).
    pub made_by: String,
    /// Why the run ended, in words ([`datasets::Outcome::reason`]).
    pub outcome_reason: String,
    /// The direction the wind blew towards, radians counter-clockwise from +x.
    pub wind_direction_rad: f64,
    /// The mean wind speed the run records, m/s (the theory's eq. 3.4
    /// turns the wind sensor's noise into an angle with it).
    pub wind_speed_m_s: f64,
    /// Each robot's recorded fresh-air baseline and plume threshold.
    pub odor_baselines: Vec<OdorBaseline>,
    /// The obstacles on the floor (none: empty).
    pub obstacles: Vec<datasets::Obstacle>,
    /// How the source moved (thesis 5.3; `None`: it stood still).
    pub source_motion: Option<datasets::SourceMotion>,
}

/// Where a run's samples are stored.
#[derive(Debug, Clone, PartialEq)]
pub enum RunLocation {
    /// A run file.
    RunFile(PathBuf),
    /// An exported Parquet folder.
    Tables(PathBuf),
}

impl RunRecord {
    /// The odor threshold the run states (its `threshold` parameter).
    pub fn threshold(&self) -> Option<f64> {
        match self.parameters.get("threshold") {
            Some(ParameterValue::Number(t)) => Some(*t),
            _ => None,
        }
    }
}

pub(crate) fn parameter_text(v: &ParameterValue) -> String {
    match v {
        ParameterValue::Number(x) => format!("{x}"),
        ParameterValue::Flag(b) => b.to_string(),
        ParameterValue::Text(t) => t.clone(),
    }
}

/// A run's obstacle configuration in words, the `obstacles` field of the
/// runs table and of `--group-by`: `none`, or each obstacle's shape, size,
/// centre and height, ` + ` between two (for example `cylinder r 0.25 at
/// (5, 2) tall`), so that runs with the same obstacles share the text.
pub fn obstacles_text(obstacles: &[datasets::Obstacle]) -> String {
    use datasets::{Obstacle, ObstacleHeight};
    let height = |h: &ObstacleHeight| match h {
        ObstacleHeight::Tall => "tall",
        ObstacleHeight::Surface => "surface",
    };
    if obstacles.is_empty() {
        return "none".into();
    }
    let each: Vec<String> = obstacles
        .iter()
        .map(|o| match o {
            Obstacle::Cylinder {
                x_m,
                y_m,
                radius_m,
                height: h,
            } => format!("cylinder r {radius_m} at ({x_m}, {y_m}) {}", height(h)),
            Obstacle::Rectangle {
                x_m,
                y_m,
                length_m,
                width_m,
                angle_deg,
                height: h,
            } => {
                let turned = if *angle_deg == 0.0 {
                    String::new()
                } else {
                    format!(" turned {angle_deg} deg")
                };
                format!(
                    "rectangle {length_m} x {width_m}{turned} at ({x_m}, {y_m}) {}",
                    height(h)
                )
            }
        })
        .collect();
    each.join(" + ")
}

fn record(m: &RunMetadata, group_by: Option<&str>, location: RunLocation) -> RunRecord {
    let group = match group_by {
        None | Some("configuration") => m.configuration.clone(),
        Some("algorithm") => m.algorithm.clone(),
        Some("campaign") => m.campaign.clone(),
        Some("obstacles") => obstacles_text(&m.obstacles),
        Some(name) => m
            .parameters
            .get(name)
            .map(parameter_text)
            .unwrap_or_else(|| format!("({name} not set)")),
    };
    RunRecord {
        run_id: m.run_id.clone(),
        campaign: m.campaign.clone(),
        algorithm: m.algorithm.clone(),
        configuration: m.configuration.clone(),
        group,
        outcome: m.outcome.kind,
        outcome_time_s: m.outcome.time_s,
        duration_s: m.duration_s,
        source: (m.source.x, m.source.y, m.source.radius_m),
        arena: (m.arena.length_m, m.arena.width_m),
        robots: m.robots.clone(),
        parameters: m.parameters.clone(),
        location,
        made_by: match (&m.provenance.hardware, m.provenance.seed) {
            (Some(hardware), _) => hardware.clone(),
            (None, Some(_)) => "simulated (seeded: each run reproducible from its seed)".into(),
            (None, None) => "recorded (no provenance stated)".into(),
        },
        outcome_reason: m.outcome.reason.clone(),
        wind_direction_rad: m.wind.direction_rad,
        wind_speed_m_s: m.wind.speed_m_s,
        odor_baselines: m.odor_baselines.clone(),
        obstacles: m.obstacles.clone(),
        source_motion: m.source_motion,
    }
}

/// The runs table: one row per run, in the order the runs were read, with
/// `run_index` (that order), `run_id`, `campaign`, `configuration`,
/// `algorithm`, `group` (the `--group-by` value), `outcome`, `success`,
/// `outcome_time_s`, `duration_s`, `source_x`, `source_y`,
/// `source_radius`, `team_size`, `odor_threshold` (the run's `threshold`
/// parameter, null if it has none), `outcome_reason`, `failure` (a failed
/// run's [`datasets::FailureCause`], null otherwise), `obstacles` (the
/// obstacle configuration, [`obstacles_text`]), `source_crosswind_m` and
/// `source_speed_m_s` (a moving source's stroke and speed, null for a
/// still one) and `param_NAME` for
/// every algorithm parameter (a number, a flag or text; null where a run
/// does not have it).
pub fn runs_frame(runs: &[RunRecord]) -> PolarsResult<DataFrame> {
    let text = |f: fn(&RunRecord) -> &str| runs.iter().map(f).collect::<Vec<&str>>();
    let numbers = |f: fn(&RunRecord) -> f64| runs.iter().map(f).collect::<Vec<f64>>();
    let mut columns = vec![
        Column::new(
            "run_index".into(),
            (0..runs.len() as u32).collect::<Vec<u32>>(),
        ),
        Column::new("run_id".into(), text(|r| r.run_id.as_str())),
        Column::new("campaign".into(), text(|r| r.campaign.as_str())),
        Column::new("configuration".into(), text(|r| r.configuration.as_str())),
        Column::new("algorithm".into(), text(|r| r.algorithm.as_str())),
        Column::new("group".into(), text(|r| r.group.as_str())),
        Column::new("outcome".into(), text(|r| r.outcome.as_str())),
        Column::new(
            "success".into(),
            runs.iter()
                .map(|r| r.outcome == OutcomeKind::Success)
                .collect::<Vec<_>>(),
        ),
        Column::new(
            "outcome_time_s".into(),
            runs.iter().map(|r| r.outcome_time_s).collect::<Vec<_>>(),
        ),
        Column::new("duration_s".into(), numbers(|r| r.duration_s)),
        Column::new("source_x".into(), numbers(|r| r.source.0)),
        Column::new("source_y".into(), numbers(|r| r.source.1)),
        Column::new("source_radius".into(), numbers(|r| r.source.2)),
        Column::new(
            "team_size".into(),
            runs.iter()
                .map(|r| r.robots.len() as u32)
                .collect::<Vec<u32>>(),
        ),
        Column::new(
            "odor_threshold".into(),
            runs.iter().map(RunRecord::threshold).collect::<Vec<_>>(),
        ),
        Column::new("outcome_reason".into(), text(|r| r.outcome_reason.as_str())),
        Column::new(
            "failure".into(),
            runs.iter()
                .map(|r| {
                    datasets::FailureCause::of_run(r.outcome, &r.outcome_reason).map(|c| c.as_str())
                })
                .collect::<Vec<_>>(),
        ),
        Column::new(
            "obstacles".into(),
            runs.iter()
                .map(|r| obstacles_text(&r.obstacles))
                .collect::<Vec<_>>(),
        ),
        Column::new(
            "source_crosswind_m".into(),
            runs.iter()
                .map(|r| r.source_motion.map(|m| m.crosswind_m))
                .collect::<Vec<_>>(),
        ),
        Column::new(
            "source_speed_m_s".into(),
            runs.iter()
                .map(|r| r.source_motion.map(|m| m.speed_m_s))
                .collect::<Vec<_>>(),
        ),
    ];
    let names: BTreeSet<&String> = runs.iter().flat_map(|r| r.parameters.keys()).collect();
    for name in names {
        let values: Vec<Option<&ParameterValue>> =
            runs.iter().map(|r| r.parameters.get(name)).collect();
        let column = PlSmallStr::from(format!("param_{name}"));
        let all = |f: fn(&ParameterValue) -> bool| values.iter().flatten().all(|v| f(v));
        let column = if all(|v| matches!(v, ParameterValue::Number(_))) {
            let v: Vec<Option<f64>> = values
                .iter()
                .map(|v| match v {
                    Some(ParameterValue::Number(x)) => Some(*x),
                    _ => None,
                })
                .collect();
            Column::new(column, v)
        } else if all(|v| matches!(v, ParameterValue::Flag(_))) {
            let v: Vec<Option<bool>> = values
                .iter()
                .map(|v| match v {
                    Some(ParameterValue::Flag(b)) => Some(*b),
                    _ => None,
                })
                .collect();
            Column::new(column, v)
        } else {
            let v: Vec<Option<String>> = values.iter().map(|v| v.map(parameter_text)).collect();
            Column::new(column, v)
        };
        columns.push(column);
    }
    DataFrame::new(runs.len(), columns)
}

/// Which runs a SQL condition (polars SQL over [`runs_frame`], e.g.
/// `algorithm = 'casting' AND param_beta_deg > 20`) selects, by index.
pub fn select_runs(runs: &[RunRecord], condition: &str) -> Result<Vec<bool>, AnalysisError> {
    let bad = |e: PolarsError| {
        // polars appends its query plan; the user needs the first part.
        let text = e.to_string();
        let reason = text
            .split("\n\nResolved plan")
            .next()
            .unwrap_or(&text)
            .trim()
            .replace("\n\n", " ");
        AnalysisError::Selection {
            condition: condition.into(),
            reason,
        }
    };
    let frame = runs_frame(runs).map_err(bad)?;
    let mut context = polars::sql::SQLContext::new();
    context.register("runs", frame.lazy());
    let chosen = context
        .execute(&format!("SELECT run_index FROM runs WHERE {condition}"))
        .and_then(|q| q.collect())
        .map_err(bad)?;
    let mut keep = vec![false; runs.len()];
    for i in chosen
        .column("run_index")
        .map_err(bad)?
        .u32()
        .map_err(bad)?
        .iter()
        .flatten()
    {
        keep[i as usize] = true;
    }
    Ok(keep)
}

/// A batch of whole runs' samples: `poses` with [`POSE_COLUMNS`] (only
/// those of the [`PoseSource`]'s origins), `odor` with [`ODOR_COLUMNS`],
/// the records of the runs whose samples it holds, and which poses each
/// of those runs was measured on.
#[derive(Debug, Clone)]
pub struct Batch {
    /// Poses, one row per sample ([`POSE_COLUMNS`]; metres, seconds).
    pub poses: DataFrame,
    /// Odor readings, one row per sample ([`ODOR_COLUMNS`]).
    pub odor: DataFrame,
    /// Behaviour changes, one row per change ([`BEHAVIOUR_COLUMNS`]).
    pub behaviour: DataFrame,
    /// The records of the runs with samples in the batch.
    pub runs: Vec<RunRecord>,
    /// Per run with poses in the batch: run id and what its path is
    /// measured on (`camera`, `odometry (the run has no camera poses)`, ...).
    pub pose_origins: Vec<(String, String)>,
}

/// The runs of a frame whose rows of a run follow each other: per run its
/// id and its rows `start..end`, in order. One comparison with the row
/// before per row, so that nothing else looks at run ids row by row.
pub(crate) fn run_spans(frame: &DataFrame) -> PolarsResult<Vec<(&str, usize, usize)>> {
    let ids = frame.column("run_id")?.str()?;
    let mut spans: Vec<(&str, usize, usize)> = Vec::new();
    for (i, id) in ids.iter().enumerate() {
        let id = id.unwrap_or("");
        match spans.last_mut() {
            Some((last, _, end)) if *last == id => *end = i + 1,
            _ => spans.push((id, i, i + 1)),
        }
    }
    Ok(spans)
}

/// The records of the runs `frame` has rows of, in order of appearance.
fn records_of(
    frame: &DataFrame,
    by_id: &HashMap<&str, &RunRecord>,
) -> PolarsResult<Vec<RunRecord>> {
    let mut seen: HashSet<&str> = HashSet::new();
    let mut out = Vec::new();
    for (id, _, _) in run_spans(frame)? {
        if seen.insert(id) {
            if let Some(r) = by_id.get(id) {
                out.push((*r).clone());
            }
        }
    }
    Ok(out)
}

/// Only the poses of `frame` (with [`POSE_TABLE_COLUMNS`], runs
/// contiguous) that `source` chooses run by run, without the `origin`
/// column; and per run what it was measured on.
fn select_poses(
    frame: DataFrame,
    source: PoseSource,
) -> PolarsResult<(DataFrame, Vec<(String, String)>)> {
    let origins = frame.column("origin")?.str()?;
    // Parsed once per change of origin, not per row.
    let mut last: Option<(Option<&str>, Option<PoseOrigin>)> = None;
    let parsed: Vec<Option<PoseOrigin>> = origins
        .iter()
        .map(|o| match last {
            Some((text, parsed)) if text == o => parsed,
            _ => {
                let parsed = o.and_then(PoseOrigin::parse);
                last = Some((o, parsed));
                parsed
            }
        })
        .collect();
    let mut keep: Vec<bool> = vec![false; frame.height()];
    let mut labels = Vec::new();
    for (id, start, end) in run_spans(&frame)? {
        let present: HashSet<PoseOrigin> = parsed[start..end].iter().flatten().copied().collect();
        let used = source.choose(&present);
        for (k, o) in parsed[start..end].iter().enumerate() {
            keep[start + k] = o.is_some_and(|o| used.contains(&o));
        }
        labels.push((id.to_string(), source.label(&used)));
    }
    if keep.iter().all(|k| *k) {
        let mut chosen = frame;
        chosen.drop_in_place("origin")?;
        return Ok((chosen, labels));
    }
    let mask: BooleanChunked = keep.into_iter().map(Some).collect();
    let mut chosen = frame.filter(&mask)?;
    chosen.drop_in_place("origin")?;
    Ok((chosen, labels))
}

/// How far reading has come: `done` of `total` units (`unit` says which).
#[derive(Debug, Clone, Copy)]
pub struct Progress {
    /// Units read so far.
    pub done: u64,
    /// Units to read in all.
    pub total: u64,
    /// What is counted: `samples` (Parquet rows) or `run files`.
    pub unit: &'static str,
}

/// Reads the runs of `datasets` (folders of run files or exported Parquet
/// folders) and hands their samples to `on_batch`, batch by batch; returns
/// every run's record in reading order. Only the poses `poses` chooses are
/// handed on. Runs the `selection` leaves out may
/// still be in the batches of run files (their metadata is only known once
/// read); for Parquet folders the partitions of no selected run are not read
/// and their rows are dropped. A run id read twice is an error.
pub fn read_batches(
    datasets: &[PathBuf],
    group_by: Option<&str>,
    selection: Option<&str>,
    poses: PoseSource,
    batch_rows: usize,
    on_batch: &mut dyn FnMut(Batch) -> Result<(), AnalysisError>,
    progress: &mut dyn FnMut(Progress),
) -> Result<(Vec<RunRecord>, Vec<bool>), AnalysisError> {
    let opened: Vec<Dataset> = datasets
        .iter()
        .map(Dataset::open)
        .collect::<Result<_, _>>()?;
    let mut runs: Vec<RunRecord> = Vec::new();
    // Parquet folders: the metadata first, so that the selection can skip
    // partitions; run files: the metadata arrives with the samples.
    let mut tables: Vec<(PathBuf, usize)> = Vec::new();
    for dataset in &opened {
        if let DatasetKind::Tables(root) = &dataset.kind {
            tables.push((root.clone(), runs.len()));
            for m in datasets::tables::read_run_metadata(root)? {
                runs.push(record(&m, group_by, RunLocation::Tables(root.clone())));
            }
        }
    }
    // With run files too, the selection waits for their metadata (a
    // parameter only they have is a column of the runs table).
    let run_files = opened
        .iter()
        .any(|d| !matches!(d.kind, DatasetKind::Tables(_)));
    let table_keep = match selection {
        Some(condition) if !run_files => select_runs(&runs, condition)?,
        _ => vec![true; runs.len()],
    };
    let mut total: u64 = 0;
    let mut files: Vec<(PathBuf, Stream, usize)> = Vec::new();
    for (root, _) in &tables {
        let chosen: HashSet<String> = runs
            .iter()
            .zip(&table_keep)
            .filter(|(r, k)| **k && r.location == RunLocation::Tables(root.clone()))
            .map(|(r, _)| partition_name(&r.configuration))
            .collect();
        for stream in [Stream::Poses, Stream::Odor, Stream::Behaviour] {
            for path in datasets::tables::stream_partition_files(root, stream)? {
                let partition = path
                    .parent()
                    .and_then(|p| p.file_name())
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default();
                if !chosen.contains(&partition) {
                    continue;
                }
                let rows = datasets::tables::partition_rows(&path)?;
                total += rows as u64;
                files.push((path, stream, rows));
            }
        }
    }
    let run_file_count: usize = opened
        .iter()
        .map(|d| match &d.kind {
            DatasetKind::Tables(_) => 0,
            _ => d.file_count().unwrap_or(0),
        })
        .sum();
    let unit = if run_file_count > 0 && files.is_empty() {
        "run files"
    } else {
        "samples"
    };
    if unit == "run files" {
        total = run_file_count as u64;
    }
    let mut done = 0u64;
    progress(Progress { done, total, unit });

    if !files.is_empty() {
        let selected: HashSet<&str> = runs
            .iter()
            .zip(&table_keep)
            .filter(|(_, k)| **k)
            .map(|(r, _)| r.run_id.as_str())
            .collect();
        let filter_all = table_keep.iter().any(|k| !k);
        let empty_odor = empty_frame(&ODOR_COLUMNS);
        let empty_poses = empty_frame(&POSE_COLUMNS);
        let empty_behaviour = empty_frame(&BEHAVIOUR_COLUMNS);
        let by_id: HashMap<&str, &RunRecord> =
            runs.iter().map(|r| (r.run_id.as_str(), r)).collect();
        for (path, stream, rows) in &files {
            let columns: &[&str] = match stream {
                Stream::Poses => &POSE_TABLE_COLUMNS,
                Stream::Behaviour => &BEHAVIOUR_COLUMNS,
                _ => &ODOR_COLUMNS,
            };
            let mut carry: Option<DataFrame> = None;
            let mut offset = 0;
            while offset < *rows || carry.is_some() {
                let mut frame = if offset < *rows {
                    let len = batch_rows.max(1).min(rows - offset);
                    let slice = datasets::tables::read_partition_slice(path, columns, offset, len)?;
                    offset += len;
                    done += len as u64;
                    match carry.take() {
                        Some(mut c) => {
                            c.vstack_mut_owned(slice)
                                .map_err(|e| table_error(path, e))?;
                            c
                        }
                        None => slice,
                    }
                } else {
                    carry.take().expect("checked")
                };
                if offset < *rows {
                    // The last run of the slice may go on in the next one.
                    let keep = complete_runs(&frame).map_err(|e| table_error(path, e))?;
                    carry = Some(frame.slice(keep as i64, frame.height() - keep));
                    frame = frame.slice(0, keep);
                }
                if filter_all {
                    frame = only_runs(&frame, &selected).map_err(|e| table_error(path, e))?;
                }
                if frame.height() > 0 {
                    let records = records_of(&frame, &by_id).map_err(|e| table_error(path, e))?;
                    let batch = match stream {
                        Stream::Poses => {
                            let (frame, pose_origins) =
                                select_poses(frame, poses).map_err(|e| table_error(path, e))?;
                            Batch {
                                poses: frame,
                                odor: empty_odor.clone(),
                                behaviour: empty_behaviour.clone(),
                                runs: records,
                                pose_origins,
                            }
                        }
                        Stream::Behaviour => Batch {
                            poses: empty_poses.clone(),
                            odor: empty_odor.clone(),
                            behaviour: frame,
                            runs: records,
                            pose_origins: Vec::new(),
                        },
                        _ => Batch {
                            poses: empty_poses.clone(),
                            odor: frame,
                            behaviour: empty_behaviour.clone(),
                            runs: records,
                            pose_origins: Vec::new(),
                        },
                    };
                    on_batch(batch)?;
                }
                progress(Progress { done, total, unit });
            }
        }
    }

    // Run files, a batch of whole runs at a time.
    let mut builder = BatchBuilder::default();
    for dataset in &opened {
        if matches!(dataset.kind, DatasetKind::Tables(_)) {
            continue;
        }
        for loaded in dataset.load(ReadMode::Strict) {
            let loaded = loaded?;
            let run = record(
                &loaded.run.metadata,
                group_by,
                RunLocation::RunFile(loaded.source.clone()),
            );
            builder.add(&loaded.run, &run, poses);
            runs.push(run);
            if builder.poses.run.len() >= batch_rows {
                on_batch(builder.take())?;
            }
            if unit == "run files" {
                done += 1;
                progress(Progress { done, total, unit });
            }
        }
    }
    if !builder.records.is_empty() {
        on_batch(builder.take())?;
    }
    let mut seen: HashMap<&str, usize> = HashMap::new();
    for (i, r) in runs.iter().enumerate() {
        if let Some(first) = seen.insert(r.run_id.as_str(), i) {
            return Err(AnalysisError::Table(format!(
                "run '{}' is read twice ({} and {}): analyse each run once",
                r.run_id,
                location_text(&runs[first].location),
                location_text(&r.location)
            )));
        }
    }
    let keep = match selection {
        Some(condition) if run_files => select_runs(&runs, condition)?,
        Some(_) => table_keep,
        None => vec![true; runs.len()],
    };
    Ok((runs, keep))
}

fn location_text(l: &RunLocation) -> String {
    match l {
        RunLocation::RunFile(p) | RunLocation::Tables(p) => p.display().to_string(),
    }
}

fn partition_name(configuration: &str) -> String {
    format!(
        "{}={}",
        datasets::tables::PARTITION_COLUMN,
        datasets::tables::escape_partition_value(configuration)
    )
}

fn table_error(path: &Path, e: PolarsError) -> AnalysisError {
    AnalysisError::Table(format!("{}: {e}", path.display()))
}

/// A frame of no rows with the sample columns `columns` (of [`POSE_COLUMNS`],
/// [`ODOR_COLUMNS`] or [`BEHAVIOUR_COLUMNS`]).
pub(crate) fn empty_frame(columns: &[&str]) -> DataFrame {
    let column = |name: &str| -> Column {
        match name {
            "run_id" | "behaviour" => Column::new(name.into(), Vec::<&str>::new()),
            "robot" => Column::new(name.into(), Vec::<u32>::new()),
            _ => Column::new(name.into(), Vec::<f64>::new()),
        }
    };
    DataFrame::new(0, columns.iter().map(|c| column(c)).collect()).expect("columns of one length")
}

/// The number of leading rows that are not the frame's last run (rows of a
/// run are contiguous, so only the last one may go on in the next slice).
fn complete_runs(frame: &DataFrame) -> PolarsResult<usize> {
    let ids = frame.column("run_id")?.str()?;
    let n = frame.height();
    let Some(last) = ids.get(n.saturating_sub(1)) else {
        return Ok(0);
    };
    let mut k = n;
    while k > 0 && ids.get(k - 1) == Some(last) {
        k -= 1;
    }
    Ok(k)
}

fn only_runs(frame: &DataFrame, runs: &HashSet<&str>) -> PolarsResult<DataFrame> {
    let mut keep: Vec<bool> = vec![false; frame.height()];
    for (id, start, end) in run_spans(frame)? {
        if runs.contains(id) {
            keep[start..end].fill(true);
        }
    }
    let mask: BooleanChunked = keep.into_iter().map(Some).collect();
    frame.filter(&mask)
}

/// Samples of one stream as columns, filled run by run.
#[derive(Debug, Default)]
struct SampleColumns {
    run: Vec<u32>,
    robot: Vec<u32>,
    t: Vec<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
}

/// Whole runs' samples collected into a [`Batch`].
#[derive(Debug, Default)]
struct BatchBuilder {
    records: Vec<RunRecord>,
    pose_origins: Vec<(String, String)>,
    poses: SampleColumns,
    odor: SampleColumns,
    behaviour: BehaviourColumns,
}

/// Behaviour changes as columns, filled run by run.
#[derive(Debug, Default)]
struct BehaviourColumns {
    run: Vec<u32>,
    robot: Vec<u32>,
    t: Vec<f64>,
    behaviour: Vec<String>,
}

impl BatchBuilder {
    /// Adds `run` (whose record is `record`) with the poses `source` chooses.
    fn add(&mut self, run: &Run, record: &RunRecord, source: PoseSource) {
        let i = self.records.len() as u32;
        self.records.push(record.clone());
        let present: HashSet<PoseOrigin> = run.poses.iter().map(|p| p.origin).collect();
        let used = source.choose(&present);
        self.pose_origins
            .push((record.run_id.clone(), source.label(&used)));
        for p in run.poses.iter().filter(|p| used.contains(&p.origin)) {
            let c = &mut self.poses;
            c.run.push(i);
            c.robot.push(p.robot);
            c.t.push(p.t);
            c.a.push(p.x);
            c.b.push(p.y);
        }
        for o in &run.odor {
            let c = &mut self.odor;
            c.run.push(i);
            c.robot.push(o.robot);
            c.t.push(o.t);
            c.a.push(o.value);
        }
        for b in &run.behaviour {
            let c = &mut self.behaviour;
            c.run.push(i);
            c.robot.push(b.robot);
            c.t.push(b.t);
            c.behaviour.push(b.behaviour.clone());
        }
    }

    fn take(&mut self) -> Batch {
        let taken = std::mem::take(self);
        let ids: Vec<&str> = taken.records.iter().map(|r| r.run_id.as_str()).collect();
        let ids = &ids;
        let frame = |c: SampleColumns, names: &[&str]| -> DataFrame {
            let n = c.run.len();
            let mut columns = vec![
                Column::new(
                    names[0].into(),
                    c.run.iter().map(|&i| ids[i as usize]).collect::<Vec<_>>(),
                ),
                Column::new(names[1].into(), c.robot),
                Column::new(names[2].into(), c.t),
                Column::new(names[3].into(), c.a),
            ];
            if names.len() > 4 {
                columns.push(Column::new(names[4].into(), c.b));
            }
            DataFrame::new(n, columns).expect("columns of one length")
        };
        let b = taken.behaviour;
        let behaviour = DataFrame::new(
            b.run.len(),
            vec![
                Column::new(
                    BEHAVIOUR_COLUMNS[0].into(),
                    b.run.iter().map(|&i| ids[i as usize]).collect::<Vec<_>>(),
                ),
                Column::new(BEHAVIOUR_COLUMNS[1].into(), b.robot),
                Column::new(BEHAVIOUR_COLUMNS[2].into(), b.t),
                Column::new(BEHAVIOUR_COLUMNS[3].into(), b.behaviour),
            ],
        )
        .expect("columns of one length");
        Batch {
            poses: frame(taken.poses, &POSE_COLUMNS),
            odor: frame(taken.odor, &ODOR_COLUMNS),
            behaviour,
            pose_origins: taken.pose_origins,
            runs: taken.records,
        }
    }
}

/// The samples of a few runs (for the trajectory figure), read again from
/// where they are stored.
/// Only the poses `poses` chooses.
pub fn read_runs_samples(runs: &[&RunRecord], poses: PoseSource) -> Result<Batch, AnalysisError> {
    let mut builder = BatchBuilder::default();
    let mut by_export: BTreeMap<&Path, Vec<&RunRecord>> = BTreeMap::new();
    for r in runs {
        match &r.location {
            RunLocation::RunFile(path) => {
                let file = datasets::runlog::read_run(path, ReadMode::Strict)
                    .map_err(datasets::DatasetError::from)?;
                builder.add(&file.run, r, poses);
            }
            RunLocation::Tables(root) => by_export.entry(root.as_path()).or_default().push(r),
        }
    }
    let mut batch = builder.take();
    for (root, wanted) in by_export {
        let ids: HashSet<&str> = wanted.iter().map(|r| r.run_id.as_str()).collect();
        let partitions: HashSet<String> = wanted
            .iter()
            .map(|r| partition_name(&r.configuration))
            .collect();
        for (stream, columns, out) in [
            (Stream::Poses, &POSE_TABLE_COLUMNS[..], &mut batch.poses),
            (Stream::Odor, &ODOR_COLUMNS[..], &mut batch.odor),
        ] {
            let mut seen: HashSet<&str> = HashSet::new();
            for path in datasets::tables::stream_partition_files(root, stream)? {
                let in_partition = path
                    .parent()
                    .and_then(|p| p.file_name())
                    .is_some_and(|n| partitions.contains(n.to_string_lossy().as_ref()));
                if !in_partition {
                    continue;
                }
                let (mut frame, done) = read_only_runs(&path, columns, &ids, &mut seen)?;
                if matches!(stream, Stream::Poses) {
                    frame = select_poses(frame, poses)
                        .map_err(|e| table_error(&path, e))?
                        .0;
                }
                out.vstack_mut_owned(frame)
                    .map_err(|e| table_error(&path, e))?;
                if done {
                    break;
                }
            }
        }
    }
    Ok(batch)
}

/// The rows of the runs `ids` in the partition file `path`, read a slice
/// at a time from its start (a few runs are wanted: not the whole file);
/// `seen` collects the wanted runs met so far in this stream. Also says
/// whether every wanted run has been read whole (nothing further of the
/// stream need be read).
fn read_only_runs<'a>(
    path: &Path,
    columns: &[&str],
    ids: &HashSet<&'a str>,
    seen: &mut HashSet<&'a str>,
) -> Result<(DataFrame, bool), AnalysisError> {
    let rows = datasets::tables::partition_rows(path)?;
    let mut out: Option<DataFrame> = None;
    let (mut offset, mut len) = (0, 1 << 16);
    while offset < rows {
        let slice = datasets::tables::read_partition_slice(path, columns, offset, len)?;
        offset += slice.height().max(1);
        len = (len * 2).min(BATCH_ROWS);
        let spans = run_spans(&slice).map_err(|e| table_error(path, e))?;
        let last_wanted = spans.last().is_some_and(|(id, _, _)| ids.contains(*id));
        seen.extend(spans.iter().filter_map(|(id, _, _)| ids.get(*id).copied()));
        let chosen = only_runs(&slice, ids).map_err(|e| table_error(path, e))?;
        match out.as_mut() {
            Some(o) => {
                o.vstack_mut_owned(chosen)
                    .map_err(|e| table_error(path, e))?;
            }
            None => out = Some(chosen),
        }
        if seen.len() == ids.len() && !last_wanted {
            break;
        }
    }
    let done = seen.len() == ids.len();
    let frame = match out {
        Some(frame) => frame,
        None => datasets::tables::read_partition_slice(path, columns, 0, 0)?,
    };
    Ok((frame, done))
}
