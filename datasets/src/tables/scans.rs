//! Tunnel scans stored beside a campaign's runs, in the export's Hive
//! layout: `scans/configuration=C/part-0.parquet` (a row per scan: its id,
//! a few columns to query by and the whole metadata as JSON) and
//! `scan_points/configuration=C/part-0.parquet` (a row per point).

use std::fs::{self, File};
use std::path::{Path, PathBuf};

use polars::prelude::*;

use super::export::polars_err;
use super::import::{partition_files, read_frame, Frame};
use super::{escape_partition_value, TablesError, PARTITION_COLUMN};
use crate::{Scan, ScanMetadata, ScanPoint, ScanQuantity};

/// The table of scans, a row per scan.
pub const SCANS_TABLE: &str = "scans";
/// The table of their points.
pub const SCAN_POINTS_TABLE: &str = "scan_points";

/// A scan as stored: its id and the configuration it belongs to (the
/// partition: the runs it characterises, say an obstacle's configuration;
/// empty for none).
#[derive(Debug, Clone, PartialEq)]
pub struct StoredScan {
    /// Unique within the export.
    pub scan_id: String,
    /// The configuration it belongs to.
    pub configuration: String,
    /// The scan.
    pub scan: Scan,
}

/// Writes `scans` into the export folder `out_dir` (created if missing),
/// one part per configuration, in place of the scans stored there before
/// (to add one, read them with [`read_scans`] and write them all). The new
/// tables are written beside the old ones first (`.scans.new`,
/// `.scan_points.new`) and swapped in only once both are complete, so a
/// failed write leaves the stored scans as they were. Returns the files
/// written.
pub fn write_scans(out_dir: &Path, scans: &[StoredScan]) -> Result<Vec<PathBuf>, TablesError> {
    let staged = |table: &str| out_dir.join(format!(".{table}.new"));
    let written = write_tables(out_dir, scans, &staged);
    if written.is_err() {
        for table in [SCANS_TABLE, SCAN_POINTS_TABLE] {
            let _ = fs::remove_dir_all(staged(table));
        }
    }
    let written = written?;
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source: std::io::Error| TablesError::Write { path, source }
    };
    restore_interrupted(out_dir).map_err(io(out_dir))?;
    for table in [SCANS_TABLE, SCAN_POINTS_TABLE] {
        let (dir, old) = (out_dir.join(table), out_dir.join(format!(".{table}.old")));
        if old.exists() {
            fs::remove_dir_all(&old).map_err(io(&old))?;
        }
        if dir.exists() {
            fs::rename(&dir, &old).map_err(io(&dir))?;
        }
        let new = staged(table);
        if new.exists() {
            if let Err(e) = fs::rename(&new, &dir) {
                // The old table back in its place: nothing lost.
                let _ = fs::rename(&old, &dir);
                return Err(io(&new)(e));
            }
        }
        if old.exists() {
            fs::remove_dir_all(&old).map_err(io(&old))?;
        }
    }
    Ok(written
        .into_iter()
        .map(|(table, rest)| out_dir.join(table).join(rest))
        .collect())
}

/// A store cut between its renames (a crash, a full disk) leaves a table
/// only as `.TABLE.old`: put it back, so the next read or store sees it.
fn restore_interrupted(out_dir: &Path) -> std::io::Result<()> {
    for table in [SCANS_TABLE, SCAN_POINTS_TABLE] {
        let (dir, old) = (out_dir.join(table), out_dir.join(format!(".{table}.old")));
        if old.exists() && !dir.exists() {
            fs::rename(&old, &dir)?;
        }
    }
    Ok(())
}

/// Writes the tables of `scans` into `staged(table)`; returns each file as
/// (its table, its path inside the table).
fn write_tables(
    out_dir: &Path,
    scans: &[StoredScan],
    staged: &dyn Fn(&str) -> PathBuf,
) -> Result<Vec<(&'static str, PathBuf)>, TablesError> {
    for table in [SCANS_TABLE, SCAN_POINTS_TABLE] {
        let dir = staged(table);
        if dir.exists() {
            fs::remove_dir_all(&dir).map_err(|source| TablesError::Write { path: dir, source })?;
        }
    }
    let mut configurations: Vec<&str> = scans.iter().map(|s| s.configuration.as_str()).collect();
    configurations.sort_unstable();
    configurations.dedup();
    let mut files = Vec::new();
    for configuration in configurations {
        let these: Vec<&StoredScan> = scans
            .iter()
            .filter(|s| s.configuration == configuration)
            .collect();
        let [mut scans_df, mut points_df] = frames(&these).map_err(|e| polars_err(out_dir, e))?;
        for (table, df) in [
            (SCANS_TABLE, &mut scans_df),
            (SCAN_POINTS_TABLE, &mut points_df),
        ] {
            let partition = PathBuf::from(format!(
                "{PARTITION_COLUMN}={}",
                escape_partition_value(configuration)
            ));
            let dir = staged(table).join(&partition);
            fs::create_dir_all(&dir).map_err(|source| TablesError::Write {
                path: dir.clone(),
                source,
            })?;
            let path = dir.join("part-0.parquet");
            let file = File::create(&path).map_err(|source| TablesError::Write {
                path: path.clone(),
                source,
            })?;
            ParquetWriter::new(file)
                .with_compression(ParquetCompression::Zstd(None))
                .finish(df)
                .map_err(|e| polars_err(&path, e))?;
            files.push((table, partition.join("part-0.parquet")));
        }
    }
    Ok(files)
}

fn frames(scans: &[&StoredScan]) -> PolarsResult<[DataFrame; 2]> {
    let m = |f: fn(&ScanMetadata) -> Option<f64>| {
        scans
            .iter()
            .map(|s| f(&s.scan.metadata))
            .collect::<Vec<_>>()
    };
    let scans_df = DataFrame::new_infer_height(vec![
        Column::new(
            "scan_id".into(),
            scans.iter().map(|s| s.scan_id.as_str()).collect::<Vec<_>>(),
        ),
        Column::new(
            "date".into(),
            scans
                .iter()
                .map(|s| s.scan.metadata.date.as_deref())
                .collect::<Vec<_>>(),
        ),
        Column::new(
            "sensor".into(),
            scans
                .iter()
                .map(|s| s.scan.metadata.sensor.as_deref())
                .collect::<Vec<_>>(),
        ),
        Column::new("averaging_s".into(), m(|m| m.averaging_s)),
        Column::new("wind_speed_m_s".into(), m(|m| m.wind_speed_m_s)),
        Column::new("source_x".into(), m(|m| m.source.map(|s| s.x_m))),
        Column::new("source_y".into(), m(|m| m.source.map(|s| s.y_m))),
        Column::new("source_z".into(), m(|m| m.source.map(|s| s.z_m))),
        Column::new(
            "metadata_json".into(),
            scans
                .iter()
                .map(|s| serde_json::to_string(&s.scan.metadata).expect("scan metadata is JSON"))
                .collect::<Vec<_>>(),
        ),
    ])?;
    let points: Vec<(&str, &ScanPoint)> = scans
        .iter()
        .flat_map(|s| s.scan.points.iter().map(move |p| (s.scan_id.as_str(), p)))
        .collect();
    let col = |name: &str, f: fn(&ScanPoint) -> f64| {
        Column::new(
            name.into(),
            points.iter().map(|(_, p)| f(p)).collect::<Vec<_>>(),
        )
    };
    let points_df = DataFrame::new_infer_height(vec![
        Column::new(
            "scan_id".into(),
            points.iter().map(|(id, _)| *id).collect::<Vec<_>>(),
        ),
        col("x", |p| p.x_m),
        col("y", |p| p.y_m),
        col("z", |p| p.z_m),
        Column::new(
            "quantity".into(),
            points
                .iter()
                .map(|(_, p)| p.quantity.as_str())
                .collect::<Vec<_>>(),
        ),
        col("value", |p| p.value),
        Column::new(
            "sd".into(),
            points.iter().map(|(_, p)| p.sd).collect::<Vec<_>>(),
        ),
        Column::new(
            "n".into(),
            points.iter().map(|(_, p)| p.n).collect::<Vec<_>>(),
        ),
    ])?;
    Ok([scans_df, points_df])
}

/// Every scan stored in the export folder `root`, in the order of their
/// partitions, then rows; none where it holds no scans.
pub fn read_scans(root: &Path) -> Result<Vec<StoredScan>, TablesError> {
    restore_interrupted(root).map_err(|source| TablesError::Write {
        path: root.to_path_buf(),
        source,
    })?;
    let mut out: Vec<StoredScan> = Vec::new();
    for part in partition_files(root, SCANS_TABLE)? {
        let df = read_frame(&part.path)?;
        let f = Frame {
            df: &df,
            path: &part.path,
        };
        let ids = f.req_str("scan_id")?;
        for (row, (id, json)) in ids.iter().zip(f.req_str("metadata_json")?).enumerate() {
            let metadata: ScanMetadata = serde_json::from_str(json)
                .map_err(|e| f.bad(row, "metadata_json", e.to_string()))?;
            out.push(StoredScan {
                scan_id: id.to_string(),
                configuration: part.configuration.clone(),
                scan: Scan {
                    metadata,
                    points: Vec::new(),
                },
            });
        }
    }
    for part in partition_files(root, SCAN_POINTS_TABLE)? {
        let df = read_frame(&part.path)?;
        let f = Frame {
            df: &df,
            path: &part.path,
        };
        let (x, y, z, value) = (
            f.req_f64("x")?,
            f.req_f64("y")?,
            f.req_f64("z")?,
            f.req_f64("value")?,
        );
        let (sd, quantity, ids) = (f.f64("sd")?, f.req_str("quantity")?, f.req_str("scan_id")?);
        let n: Vec<Option<u32>> = f.typed("n", "u32", |c| c.u32())?.iter().collect();
        for row in 0..df.height() {
            let stored = out
                .iter_mut()
                .find(|s| s.scan_id == ids[row] && s.configuration == part.configuration)
                .ok_or_else(|| {
                    f.bad(
                        row,
                        "scan_id",
                        format!("'{}' is not in the {SCANS_TABLE} table", ids[row]),
                    )
                })?;
            let quantity: ScanQuantity = quantity[row]
                .parse()
                .map_err(|e| f.bad(row, "quantity", e))?;
            stored.scan.points.push(ScanPoint {
                x_m: x[row],
                y_m: y[row],
                z_m: z[row],
                quantity,
                value: value[row],
                sd: sd[row],
                n: n[row],
            });
        }
    }
    Ok(out)
}
