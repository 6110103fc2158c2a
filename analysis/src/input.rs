//! What the analysis reads: run metadata and the pose and odor columns,
//! from run files or an exported Parquet folder (only the needed columns).

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use datasets::dataset::{Dataset, DatasetKind};
use datasets::runlog::ReadMode;
use datasets::{OutcomeKind, ParameterValue, RunMetadata, Stream};
use polars::prelude::*;

use crate::AnalysisError;

/// One run's facts the metrics need.
#[derive(Debug, Clone)]
pub struct RunRecord {
    pub run_id: String,
    pub campaign: String,
    pub algorithm: String,
    pub configuration: String,
    /// The value of the `--group-by` field (the configuration by default).
    pub group: String,
    pub outcome: OutcomeKind,
    pub outcome_time_s: Option<f64>,
    pub duration_s: f64,
    pub source: (f64, f64, f64),
    pub robots: Vec<u32>,
    pub parameters: BTreeMap<String, ParameterValue>,
}

/// Samples of one stream as columns; `run` indexes [`AnalysisInput::runs`].
/// Rows of a run are contiguous and in time order per robot.
#[derive(Debug, Clone, Default)]
pub struct Columns {
    pub run: Vec<u32>,
    pub robot: Vec<u32>,
    pub t: Vec<f64>,
    pub a: Vec<f64>,
    pub b: Vec<f64>,
}

#[derive(Debug, Clone, Default)]
pub struct AnalysisInput {
    pub runs: Vec<RunRecord>,
    /// a = x, b = y.
    pub poses: Columns,
    /// a = value (b unused).
    pub odor: Columns,
}

fn parameter_text(v: &ParameterValue) -> String {
    match v {
        ParameterValue::Number(x) => format!("{x}"),
        ParameterValue::Flag(b) => b.to_string(),
        ParameterValue::Text(t) => t.clone(),
    }
}

fn record(m: &RunMetadata, group_by: Option<&str>) -> RunRecord {
    let group = match group_by {
        None | Some("configuration") => m.configuration.clone(),
        Some("algorithm") => m.algorithm.clone(),
        Some("campaign") => m.campaign.clone(),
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
        robots: m.robots.clone(),
        parameters: m.parameters.clone(),
    }
}

/// The runs table a `--where` condition is evaluated on: one row per run
/// with `run_id`, `campaign`, `configuration`, `algorithm`, `outcome`,
/// `success`, `duration_s` and `param_NAME` for every algorithm parameter
/// (a number, a flag or text; null where a run does not have it).
pub fn runs_frame(runs: &[RunRecord]) -> PolarsResult<DataFrame> {
    let text = |f: fn(&RunRecord) -> &str| runs.iter().map(f).collect::<Vec<&str>>();
    let mut columns = vec![
        Column::new("run_id".into(), text(|r| r.run_id.as_str())),
        Column::new("campaign".into(), text(|r| r.campaign.as_str())),
        Column::new("configuration".into(), text(|r| r.configuration.as_str())),
        Column::new("algorithm".into(), text(|r| r.algorithm.as_str())),
        Column::new(
            "outcome".into(),
            runs.iter().map(|r| r.outcome.as_str()).collect::<Vec<_>>(),
        ),
        Column::new(
            "success".into(),
            runs.iter()
                .map(|r| r.outcome == OutcomeKind::Success)
                .collect::<Vec<_>>(),
        ),
        Column::new(
            "duration_s".into(),
            runs.iter().map(|r| r.duration_s).collect::<Vec<_>>(),
        ),
    ];
    let names: std::collections::BTreeSet<&String> =
        runs.iter().flat_map(|r| r.parameters.keys()).collect();
    for name in names {
        let values: Vec<Option<&ParameterValue>> =
            runs.iter().map(|r| r.parameters.get(name)).collect();
        let column = format!("param_{name}");
        let column = if values
            .iter()
            .flatten()
            .all(|v| matches!(v, ParameterValue::Number(_)))
        {
            Column::new(
                column.into(),
                values
                    .iter()
                    .map(|v| match v {
                        Some(ParameterValue::Number(x)) => Some(*x),
                        _ => None,
                    })
                    .collect::<Vec<Option<f64>>>(),
            )
        } else if values
            .iter()
            .flatten()
            .all(|v| matches!(v, ParameterValue::Flag(_)))
        {
            Column::new(
                column.into(),
                values
                    .iter()
                    .map(|v| match v {
                        Some(ParameterValue::Flag(b)) => Some(*b),
                        _ => None,
                    })
                    .collect::<Vec<Option<bool>>>(),
            )
        } else {
            Column::new(
                column.into(),
                values
                    .iter()
                    .map(|v| v.map(parameter_text))
                    .collect::<Vec<Option<String>>>(),
            )
        };
        columns.push(column);
    }
    DataFrame::new(runs.len(), columns)
}

/// Which runs a SQL condition (polars SQL, `algorithm = 'casting' AND
/// param_beta_deg > 20`) selects, by index.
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
        .execute(&format!("SELECT run_id FROM runs WHERE {condition}"))
        .and_then(|q| q.collect())
        .map_err(bad)?;
    let ids = chosen.column("run_id").map_err(bad)?.str().map_err(bad)?;
    let set: std::collections::HashSet<&str> = ids.iter().flatten().collect();
    Ok(runs
        .iter()
        .map(|r| set.contains(r.run_id.as_str()))
        .collect())
}

/// Loads a dataset (run files or exported Parquet), only the runs the
/// `selection` condition chooses (for Parquet, partitions of no chosen run
/// are not read).
pub fn load(
    path: &Path,
    group_by: Option<&str>,
    selection: Option<&str>,
) -> Result<AnalysisInput, AnalysisError> {
    let dataset = Dataset::open(path)?;
    match &dataset.kind {
        DatasetKind::Tables(root) => load_tables(root, group_by, selection),
        _ => {
            let mut input = AnalysisInput::default();
            for loaded in dataset.load(ReadMode::Strict) {
                let run = loaded?.run;
                let i = input.runs.len() as u32;
                input.runs.push(record(&run.metadata, group_by));
                for p in &run.poses {
                    push(&mut input.poses, i, p.robot, p.t, p.x, p.y);
                }
                for o in &run.odor {
                    push(&mut input.odor, i, o.robot, o.t, o.value, 0.0);
                }
            }
            match selection {
                Some(condition) => {
                    let keep = select_runs(&input.runs, condition)?;
                    Ok(retain(input, &keep))
                }
                None => Ok(input),
            }
        }
    }
}

/// The input with only the runs `keep` marks (columns renumbered).
fn retain(input: AnalysisInput, keep: &[bool]) -> AnalysisInput {
    let mut index = vec![u32::MAX; keep.len()];
    let mut runs = Vec::new();
    for (i, r) in input.runs.into_iter().enumerate() {
        if keep[i] {
            index[i] = runs.len() as u32;
            runs.push(r);
        }
    }
    let filter = |c: Columns| {
        let mut out = Columns::default();
        for k in 0..c.run.len() {
            let i = index[c.run[k] as usize];
            if i != u32::MAX {
                push(&mut out, i, c.robot[k], c.t[k], c.a[k], c.b[k]);
            }
        }
        out
    };
    AnalysisInput {
        runs,
        poses: filter(input.poses),
        odor: filter(input.odor),
    }
}

fn push(c: &mut Columns, run: u32, robot: u32, t: f64, a: f64, b: f64) {
    c.run.push(run);
    c.robot.push(robot);
    c.t.push(t);
    c.a.push(a);
    c.b.push(b);
}

fn load_tables(
    root: &Path,
    group_by: Option<&str>,
    selection: Option<&str>,
) -> Result<AnalysisInput, AnalysisError> {
    let mut metadata = datasets::tables::read_run_metadata(root)?;
    if let Some(condition) = selection {
        let records: Vec<RunRecord> = metadata.iter().map(|m| record(m, group_by)).collect();
        let keep = select_runs(&records, condition)?;
        let mut k = keep.iter();
        metadata.retain(|_| *k.next().expect("one flag per run"));
    }
    // Partitions (one per configuration) of no chosen run are not read.
    let partitions: std::collections::HashSet<String> = metadata
        .iter()
        .map(|m| {
            format!(
                "{}={}",
                datasets::tables::PARTITION_COLUMN,
                datasets::tables::escape_partition_value(&m.configuration)
            )
        })
        .collect();
    let by_id: HashMap<&str, u32> = metadata
        .iter()
        .enumerate()
        .map(|(i, m)| (m.run_id.as_str(), i as u32))
        .collect();
    let mut input = AnalysisInput {
        runs: metadata.iter().map(|m| record(m, group_by)).collect(),
        ..Default::default()
    };
    let read = |stream: Stream, columns: &[&str], out: &mut Columns| -> Result<(), AnalysisError> {
        // Partition by partition, each frame dropped before the next is
        // read: the decoder reuses memory instead of faulting in fresh pages.
        for path in datasets::tables::stream_partition_files(root, stream)? {
            let partition = path
                .parent()
                .and_then(|p| p.file_name())
                .map(|n| n.to_string_lossy().into_owned());
            if selection.is_some() && partition.is_some_and(|p| !partitions.contains(&p)) {
                continue;
            }
            let df = datasets::tables::read_partition_columns(&path, columns)?;
            append_frame(&df, stream, columns, &by_id, selection.is_some(), out)?;
        }
        Ok(())
    };
    read(
        Stream::Poses,
        &["run_id", "robot", "t", "x", "y"],
        &mut input.poses,
    )?;
    read(
        Stream::Odor,
        &["run_id", "robot", "t", "value"],
        &mut input.odor,
    )?;
    Ok(input)
}

/// Appends one partition's frame to `out`; run ids mapped to run indices.
fn append_frame(
    df: &DataFrame,
    stream: Stream,
    columns: &[&str],
    by_id: &HashMap<&str, u32>,
    selected: bool,
    out: &mut Columns,
) -> Result<(), AnalysisError> {
    if selected {
        // Rows of runs left out by the selection are dropped here.
        let ids = df
            .column("run_id")
            .and_then(|c| c.str().cloned())
            .map_err(|e| AnalysisError::Table(format!("{stream}: run_id: {e}")))?;
        let mask: BooleanChunked = ids
            .iter()
            .map(|id| Some(id.is_some_and(|id| by_id.contains_key(id))))
            .collect();
        let kept = df
            .filter(&mask)
            .map_err(|e| AnalysisError::Table(format!("{stream}: {e}")))?;
        return append_frame(&kept, stream, columns, by_id, false, out);
    }
    let err = |name: &str, e: PolarsError| AnalysisError::Table(format!("{stream}: {name}: {e}"));
    let col = |name: &str| df.column(name).map_err(|e| err(name, e));
    let floats = |name: &str, out: &mut Vec<f64>| -> Result<(), AnalysisError> {
        let c = col(name)?.f64().map_err(|e| err(name, e))?;
        // Whole chunks at a time; nulls (none in our exports) become NaN.
        if c.null_count() == 0 {
            for arr in c.downcast_iter() {
                out.extend_from_slice(arr.values().as_slice());
            }
        } else {
            out.extend(c.iter().map(|v| v.unwrap_or(f64::NAN)));
        }
        Ok(())
    };
    let ids = col("run_id")?.str().map_err(|e| err("run_id", e))?;
    let robots = col("robot")?.u32().map_err(|e| err("robot", e))?;
    // Rows of a run are contiguous: look the id up only when it changes.
    let mut last: Option<(&str, u32)> = None;
    for id in ids.iter() {
        let id = id.unwrap_or("");
        let index = match last {
            Some((l, i)) if l == id => i,
            _ => {
                let i = *by_id.get(id).ok_or_else(|| {
                    AnalysisError::Table(format!("{stream}: run '{id}' is not in the runs table"))
                })?;
                last = Some((id, i));
                i
            }
        };
        out.run.push(index);
    }
    if robots.null_count() == 0 {
        for arr in robots.downcast_iter() {
            out.robot.extend_from_slice(arr.values().as_slice());
        }
    } else {
        out.robot
            .extend(robots.iter().map(|r| r.unwrap_or(u32::MAX)));
    }
    floats("t", &mut out.t)?;
    floats(columns[3], &mut out.a)?;
    if columns.len() > 4 {
        floats(columns[4], &mut out.b)?;
    } else {
        out.b.resize(out.t.len(), 0.0);
    }
    Ok(())
}
