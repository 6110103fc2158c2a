use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::path::{Path, PathBuf};

use chrono::{DateTime, Utc};
use polars::prelude::*;

use super::export::polars_err;
use super::{
    unescape_partition_value, TablesError, BASELINES_TABLE, MANIFEST, PARTITION_COLUMN, RUNS_TABLE,
};
use crate::model::*;

/// Whether `dir` is a table export (has the manifest or a `runs` table folder).
pub fn looks_like_tables(dir: &Path) -> bool {
    dir.join(MANIFEST).is_file() || dir.join(RUNS_TABLE).is_dir()
}

/// One partition's file of one table.
pub(super) struct PartFile {
    pub(super) configuration: String,
    pub(super) path: PathBuf,
}

pub(super) fn partition_files(root: &Path, table: &str) -> Result<Vec<PartFile>, TablesError> {
    let dir = root.join(table);
    if !dir.is_dir() {
        return Ok(vec![]);
    }
    let read_err = |path: &Path| {
        let path = path.to_path_buf();
        move |source| TablesError::Read { path, source }
    };
    let mut out = vec![];
    let mut entries: Vec<_> = std::fs::read_dir(&dir)
        .map_err(read_err(&dir))?
        .collect::<Result<_, _>>()
        .map_err(read_err(&dir))?;
    entries.sort_by_key(|e| e.file_name());
    for entry in entries {
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some(value) = name.strip_prefix(&format!("{PARTITION_COLUMN}=")) else {
            continue;
        };
        let configuration =
            unescape_partition_value(value).ok_or_else(|| TablesError::NotAnExport {
                path: entry.path(),
                reason: format!("partition folder name '{name}' has a malformed %-escape"),
            })?;
        let mut files: Vec<_> = std::fs::read_dir(entry.path())
            .map_err(read_err(&entry.path()))?
            .filter_map(Result::ok)
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|e| e == "parquet"))
            .collect();
        files.sort();
        out.extend(files.into_iter().map(|path| PartFile {
            configuration: configuration.clone(),
            path,
        }));
    }
    // Configuration order, as the exporter writes them (escaping changes the
    // order of folder names).
    out.sort_by(|a, b| (&a.configuration, &a.path).cmp(&(&b.configuration, &b.path)));
    Ok(out)
}

pub(super) fn read_frame(path: &Path) -> Result<DataFrame, TablesError> {
    let file = File::open(path).map_err(|source| TablesError::Read {
        path: path.into(),
        source,
    })?;
    ParquetReader::new(file)
        .finish()
        .map_err(|e| polars_err(path, e))
}

/// Typed access to a frame's columns, with errors that name file and column.
pub(super) struct Frame<'a> {
    pub(super) df: &'a DataFrame,
    pub(super) path: &'a Path,
}

impl<'a> Frame<'a> {
    fn column(&self, name: &str) -> Result<&'a Column, TablesError> {
        self.df
            .column(name)
            .map_err(|_| TablesError::MissingColumn {
                path: self.path.into(),
                column: name.into(),
            })
    }

    pub(super) fn typed<T>(
        &self,
        name: &str,
        expected: &'static str,
        get: impl Fn(&'a Column) -> PolarsResult<T>,
    ) -> Result<T, TablesError> {
        let column = self.column(name)?;
        get(column).map_err(|_| TablesError::ColumnType {
            path: self.path.into(),
            column: name.into(),
            found: column.dtype().to_string(),
            expected,
        })
    }

    pub(super) fn f64(&self, name: &str) -> Result<Vec<Option<f64>>, TablesError> {
        Ok(self.typed(name, "f64", |c| c.f64())?.iter().collect())
    }

    pub(super) fn req_f64(&self, name: &str) -> Result<Vec<f64>, TablesError> {
        self.f64(name)?
            .into_iter()
            .enumerate()
            .map(|(row, v)| v.ok_or_else(|| self.null(row, name)))
            .collect()
    }

    pub(super) fn u32(&self, name: &str) -> Result<Vec<u32>, TablesError> {
        self.typed(name, "u32", |c| c.u32())?
            .iter()
            .enumerate()
            .map(|(row, v)| v.ok_or_else(|| self.null(row, name)))
            .collect()
    }

    pub(super) fn str(&self, name: &str) -> Result<Vec<Option<&'a str>>, TablesError> {
        Ok(self.typed(name, "string", |c| c.str())?.iter().collect())
    }

    pub(super) fn req_str(&self, name: &str) -> Result<Vec<&'a str>, TablesError> {
        self.str(name)?
            .into_iter()
            .enumerate()
            .map(|(row, v)| v.ok_or_else(|| self.null(row, name)))
            .collect()
    }

    /// A datetime column in whichever unit the file has (exports of format
    /// `plumelab.tables/2` write microseconds, `/1` nanoseconds).
    fn datetimes(&self, name: &str) -> Result<Vec<DateTime<Utc>>, TablesError> {
        let column = self.typed(name, "datetime", |c| c.datetime())?;
        let unit = column.time_unit();
        column
            .physical()
            .iter()
            .enumerate()
            .map(|(row, v)| {
                let v = v.ok_or_else(|| self.null(row, name))?;
                match unit {
                    TimeUnit::Nanoseconds => Some(DateTime::from_timestamp_nanos(v)),
                    TimeUnit::Microseconds => DateTime::from_timestamp_micros(v),
                    TimeUnit::Milliseconds => DateTime::from_timestamp_millis(v),
                }
                .ok_or_else(|| self.bad(row, name, format!("{v} {unit} is out of range")))
            })
            .collect()
    }

    fn null(&self, row: usize, column: &str) -> TablesError {
        self.bad(row, column, "value is missing (null)".into())
    }

    pub(super) fn bad(&self, row: usize, column: &str, reason: String) -> TablesError {
        TablesError::BadValue {
            path: self.path.into(),
            row,
            column: column.into(),
            reason,
        }
    }
}

/// Reads an export folder written with [`crate::tables::TableFormat::Parquet`]
/// back into runs (in the order of their partitions, then rows).
pub fn read_parquet_tables(root: &Path) -> Result<Vec<Run>, TablesError> {
    let (mut runs, by_id) = read_runs_table(root)?;
    read_streams(root, &mut runs, &by_id)?;
    Ok(runs)
}

/// Only the `runs` table: every run's metadata, no samples.
pub fn read_run_metadata(root: &Path) -> Result<Vec<RunMetadata>, TablesError> {
    Ok(read_runs_table(root)?
        .0
        .into_iter()
        .map(|r| r.metadata)
        .collect())
}

/// The Parquet files of one stream's table, in export order.
pub fn stream_partition_files(root: &Path, stream: Stream) -> Result<Vec<PathBuf>, TablesError> {
    Ok(partition_files(root, stream.name())?
        .into_iter()
        .map(|p| p.path)
        .collect())
}

/// One partition file with only `columns` read (for analyses of large
/// exports that need a few columns); a missing column is an error naming it.
pub fn read_partition_columns(path: &Path, columns: &[&str]) -> Result<DataFrame, TablesError> {
    read_columns(path, columns, None)
}

/// The number of rows of one partition file (from its footer, no data read).
pub fn partition_rows(path: &Path) -> Result<usize, TablesError> {
    let file = File::open(path).map_err(|source| TablesError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    ParquetReader::new(file)
        .num_rows()
        .map_err(|e| polars_err(path, e))
}

/// Rows `offset..offset + len` of one partition file with only `columns`
/// read: the row groups outside the slice are not decoded, so a large file
/// is read in bounded memory.
pub fn read_partition_slice(
    path: &Path,
    columns: &[&str],
    offset: usize,
    len: usize,
) -> Result<DataFrame, TablesError> {
    read_columns(path, columns, Some((offset, len)))
}

fn read_columns(
    path: &Path,
    columns: &[&str],
    slice: Option<(usize, usize)>,
) -> Result<DataFrame, TablesError> {
    let file = File::open(path).map_err(|source| TablesError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let df = ParquetReader::new(file)
        .with_columns(Some(columns.iter().map(|c| c.to_string()).collect()))
        .with_slice(slice)
        .finish()
        .map_err(|e| polars_err(path, e))?;
    for c in columns {
        if df.column(c).is_err() {
            return Err(TablesError::MissingColumn {
                path: path.to_path_buf(),
                column: c.to_string(),
            });
        }
    }
    Ok(df)
}

type RunsById = HashMap<String, usize>;

fn read_runs_table(root: &Path) -> Result<(Vec<Run>, RunsById), TablesError> {
    let runs_parts = partition_files(root, RUNS_TABLE)?;
    if runs_parts.is_empty() {
        return Err(TablesError::NotAnExport {
            path: root.into(),
            reason: format!("no {RUNS_TABLE}/{PARTITION_COLUMN}=*/ *.parquet files"),
        });
    }
    let mut runs: Vec<Run> = vec![];
    let mut by_id: HashMap<String, usize> = HashMap::new();
    for part in &runs_parts {
        let df = read_frame(&part.path)?;
        let f = Frame {
            df: &df,
            path: &part.path,
        };
        let run_id = f.req_str("run_id")?;
        let campaign = f.req_str("campaign")?;
        let algorithm = f.req_str("algorithm")?;
        let outcome = f.req_str("outcome")?;
        let outcome_reason = f.req_str("outcome_reason")?;
        let outcome_time = f.f64("outcome_time_s")?;
        let (sx, sy, sr) = (
            f.req_f64("source_x")?,
            f.req_f64("source_y")?,
            f.req_f64("source_radius")?,
        );
        let (al, aw) = (f.req_f64("arena_length_m")?, f.req_f64("arena_width_m")?);
        let (ws, wd) = (
            f.req_f64("wind_speed_m_s")?,
            f.req_f64("wind_direction_rad")?,
        );
        let robots = f.req_str("robots")?;
        let start = f.datetimes("start_time")?;
        let duration = f.req_f64("duration_s")?;
        let seed: Vec<Option<u64>> = f.typed("seed", "u64", |c| c.u64())?.iter().collect();
        let hardware = f.str("hardware")?;
        let notes = f.req_str("notes")?;
        let params = f.req_str("parameters_json")?;
        // Exports before the obstacles have no such column: none.
        let obstacles = match df.column("obstacles_json") {
            Ok(_) => f.str("obstacles_json")?,
            Err(_) => vec![None; df.height()],
        };
        // Likewise before the moving source: it stood still.
        let source_motion = match df.column("source_motion_json") {
            Ok(_) => f.str("source_motion_json")?,
            Err(_) => vec![None; df.height()],
        };
        for row in 0..df.height() {
            let kind = OutcomeKind::parse(outcome[row]).ok_or_else(|| {
                f.bad(
                    row,
                    "outcome",
                    format!("'{}' is not success, failure or aborted", outcome[row]),
                )
            })?;
            let parameters: BTreeMap<String, ParameterValue> = serde_json::from_str(params[row])
                .map_err(|e| f.bad(row, "parameters_json", e.to_string()))?;
            let robots = if robots[row].is_empty() {
                vec![]
            } else {
                robots[row]
                    .split(';')
                    .map(|s| s.parse::<u32>())
                    .collect::<Result<Vec<_>, _>>()
                    .map_err(|e| f.bad(row, "robots", format!("'{}': {e}", robots[row])))?
            };
            let metadata = RunMetadata {
                run_id: run_id[row].to_string(),
                campaign: campaign[row].to_string(),
                configuration: part.configuration.clone(),
                algorithm: algorithm[row].to_string(),
                parameters,
                arena: Arena {
                    length_m: al[row],
                    width_m: aw[row],
                },
                source: Source {
                    x: sx[row],
                    y: sy[row],
                    radius_m: sr[row],
                },
                wind: Wind {
                    speed_m_s: ws[row],
                    direction_rad: wd[row],
                },
                robots,
                start_time: start[row],
                duration_s: duration[row],
                outcome: Outcome {
                    kind,
                    reason: outcome_reason[row].to_string(),
                    time_s: outcome_time[row],
                },
                provenance: Provenance {
                    seed: seed[row],
                    hardware: hardware[row].map(str::to_string),
                },
                notes: notes[row].to_string(),
                odor_baselines: Vec::new(),
                obstacles: match obstacles[row] {
                    Some(text) => serde_json::from_str(text)
                        .map_err(|e| f.bad(row, "obstacles_json", e.to_string()))?,
                    None => Vec::new(),
                },
                source_motion: match source_motion[row] {
                    Some(text) => Some(
                        serde_json::from_str(text)
                            .map_err(|e| f.bad(row, "source_motion_json", e.to_string()))?,
                    ),
                    None => None,
                },
            };
            if by_id.insert(metadata.run_id.clone(), runs.len()).is_some() {
                return Err(f.bad(
                    row,
                    "run_id",
                    format!("run '{}' appears twice", metadata.run_id),
                ));
            }
            runs.push(Run::new(metadata));
        }
    }
    read_baselines(root, &mut runs, &by_id)?;
    Ok((runs, by_id))
}

/// The `baselines` table into the runs' metadata (exports before format
/// `/3` have none: their runs keep no baselines).
fn read_baselines(root: &Path, runs: &mut [Run], by_id: &RunsById) -> Result<(), TablesError> {
    for part in partition_files(root, BASELINES_TABLE)? {
        let df = read_frame(&part.path)?;
        let f = Frame {
            df: &df,
            path: &part.path,
        };
        let ids = f.req_str("run_id")?;
        let (robot, mean, sd, samples) = (
            f.u32("robot")?,
            f.req_f64("mean")?,
            f.req_f64("sd")?,
            f.u32("samples")?,
        );
        let (rule, threshold) = (f.req_str("rule")?, f.req_f64("threshold")?);
        for row in 0..df.height() {
            let i = *by_id.get(ids[row]).ok_or_else(|| TablesError::UnknownRun {
                path: part.path.clone(),
                row,
                run_id: ids[row].to_string(),
            })?;
            let rule: ThresholdRule = rule[row].parse().map_err(|e| f.bad(row, "rule", e))?;
            runs[i].metadata.odor_baselines.push(OdorBaseline {
                robot: robot[row],
                mean: mean[row],
                sd: sd[row],
                samples: samples[row],
                rule,
                threshold: threshold[row],
            });
        }
    }
    Ok(())
}

fn read_streams(root: &Path, runs: &mut [Run], by_id: &RunsById) -> Result<(), TablesError> {
    let run_index = |f: &Frame, ids: &[&str], row: usize| -> Result<usize, TablesError> {
        by_id
            .get(ids[row])
            .copied()
            .ok_or_else(|| TablesError::UnknownRun {
                path: f.path.into(),
                row,
                run_id: ids[row].to_string(),
            })
    };

    for part in partition_files(root, Stream::Poses.name())? {
        let df = read_frame(&part.path)?;
        let f = Frame {
            df: &df,
            path: &part.path,
        };
        let ids = f.req_str("run_id")?;
        let (robot, t, x, y, h) = (
            f.u32("robot")?,
            f.req_f64("t")?,
            f.req_f64("x")?,
            f.req_f64("y")?,
            f.req_f64("heading")?,
        );
        let origin = f.req_str("origin")?;
        let quality = f.f64("quality")?;
        for row in 0..df.height() {
            let origin = PoseOrigin::parse(origin[row]).ok_or_else(|| {
                f.bad(
                    row,
                    "origin",
                    format!("'{}' is not camera, odometry or simulation", origin[row]),
                )
            })?;
            let i = run_index(&f, &ids, row)?;
            runs[i].poses.push(Pose {
                t: t[row],
                robot: robot[row],
                x: x[row],
                y: y[row],
                heading: h[row],
                origin,
                quality: quality[row],
            });
        }
    }
    for part in partition_files(root, Stream::Odor.name())? {
        let df = read_frame(&part.path)?;
        let f = Frame {
            df: &df,
            path: &part.path,
        };
        let ids = f.req_str("run_id")?;
        let (robot, t, value) = (f.u32("robot")?, f.req_f64("t")?, f.req_f64("value")?);
        for row in 0..df.height() {
            let i = run_index(&f, &ids, row)?;
            runs[i].odor.push(OdorReading {
                t: t[row],
                robot: robot[row],
                value: value[row],
            });
        }
    }
    for part in partition_files(root, Stream::Wind.name())? {
        let df = read_frame(&part.path)?;
        let f = Frame {
            df: &df,
            path: &part.path,
        };
        let ids = f.req_str("run_id")?;
        let (robot, t, angle, confidence) = (
            f.u32("robot")?,
            f.req_f64("t")?,
            f.req_f64("angle")?,
            f.req_f64("confidence")?,
        );
        let raw: Vec<Vec<Option<f64>>> = (1..=6)
            .map(|k| f.f64(&format!("raw_{k}")))
            .collect::<Result<_, _>>()?;
        for row in 0..df.height() {
            let values: Vec<Option<f64>> = raw.iter().map(|c| c[row]).collect();
            // A board of n sensors fills raw_1..raw_n.
            let n = values.iter().take_while(|v| v.is_some()).count();
            let raw = if values[n..].iter().any(Option::is_some) {
                return Err(f.bad(
                    row,
                    "raw_1",
                    "raw_1..raw_6 must be present from raw_1 on, then missing".into(),
                ));
            } else if n == 0 {
                None
            } else {
                Some(values[..n].iter().flatten().copied().collect())
            };
            let i = run_index(&f, &ids, row)?;
            runs[i].wind.push(WindReading {
                t: t[row],
                robot: robot[row],
                angle: angle[row],
                confidence: confidence[row],
                raw,
            });
        }
    }
    for part in partition_files(root, Stream::DeviceEvents.name())? {
        let df = read_frame(&part.path)?;
        let f = Frame {
            df: &df,
            path: &part.path,
        };
        let ids = f.req_str("run_id")?;
        let t = f.req_f64("t")?;
        let (device, direction, sentence) = (
            f.req_str("device")?,
            f.req_str("direction")?,
            f.req_str("sentence")?,
        );
        for row in 0..df.height() {
            let direction = Direction::parse(direction[row]).ok_or_else(|| {
                f.bad(
                    row,
                    "direction",
                    format!("'{}' is not in or out", direction[row]),
                )
            })?;
            let i = run_index(&f, &ids, row)?;
            runs[i].device_events.push(DeviceEvent {
                t: t[row],
                device: device[row].to_string(),
                direction,
                sentence: sentence[row].to_string(),
            });
        }
    }
    for part in partition_files(root, Stream::Behaviour.name())? {
        let df = read_frame(&part.path)?;
        let f = Frame {
            df: &df,
            path: &part.path,
        };
        let ids = f.req_str("run_id")?;
        let (robot, t) = (f.u32("robot")?, f.req_f64("t")?);
        let (behaviour, reason) = (f.req_str("behaviour")?, f.req_str("reason")?);
        for row in 0..df.height() {
            let i = run_index(&f, &ids, row)?;
            runs[i].behaviour.push(BehaviourChange {
                t: t[row],
                robot: robot[row],
                behaviour: behaviour[row].to_string(),
                reason: reason[row].to_string(),
            });
        }
    }
    Ok(())
}
