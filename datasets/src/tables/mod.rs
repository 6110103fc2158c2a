//! Long-format tables of a dataset, for pandas, DuckDB, Spark and polars.
//!
//! An export folder holds one table per stream plus the `runs` table:
//!
//! | table | columns |
//! |---|---|
//! | `runs` | run_id, campaign, configuration, algorithm, outcome, success, outcome_reason, outcome_time_s, source_x, source_y, source_radius, arena_length_m, arena_width_m, wind_speed_m_s, wind_direction_rad, robots, start_time, duration_s, seed, hardware, notes, parameters_json, obstacles_json, source_motion_json, then `param_<name>` per algorithm parameter |
//! | `poses` | run_id, configuration, robot, t, x, y, heading, origin, quality |
//! | `odor` | run_id, configuration, robot, t, value |
//! | `wind` | run_id, configuration, robot, t, angle, confidence, raw_1 .. raw_6 |
//! | `device_events` | run_id, configuration, t, device, direction, sentence |
//! | `behaviour` | run_id, configuration, robot, t, behaviour, reason |
//! | `baselines` | run_id, configuration, robot, mean, sd, samples, rule, threshold |
//! | `scans` | scan_id, configuration, date, sensor, averaging_s, wind_speed_m_s, source_x, source_y, source_z, metadata_json |
//! | `scan_points` | scan_id, configuration, x, y, z, quantity, value, sd, n |
//!
//! `scans` and `scan_points` hold tunnel scans ([`crate::Scan`]) stored
//! beside the runs by [`write_scans`] (not by the run export), partitioned
//! by the configuration they characterise; [`read_scans`] reads them back
//! exactly, the metadata from `metadata_json`.
//!
//! `baselines` holds each robot's fresh-air odor baseline and the plume
//! threshold derived from it ([`crate::OdorBaseline`]; `rule` as its text,
//! `delta:30` or `sd:5`), one row per run and robot, none for a run that
//! recorded none.
//!
//! `obstacles_json` holds the run's obstacles ([`crate::Obstacle`], the
//! run file's JSON), null for a run without; exports written before it
//! existed lack the column, and their runs read back without obstacles.
//! `source_motion_json` likewise holds a moving source's motion
//! ([`crate::SourceMotion`]), null while the source stood still.
//!
//! `t` is seconds from the run's start, positions metres in the arena frame,
//! angles radians (see [`crate::model`]). `robots` is the run's robot ids
//! separated by `;`. `parameters_json` holds the exact parameter map, so
//! that a round trip through the tables loses nothing; the `param_` columns
//! are there for querying (numbers as Float64, flags as Boolean, anything
//! mixed as text).
//!
//! Parquet: `TABLE/configuration=VALUE/part-0.parquet` (Hive partitioning;
//! the configuration column lives in the folder name, percent-encoded),
//! zstd-compressed. CSV: `TABLE.csv`, with the configuration as a column.
//! A manifest `plumelab-tables.json` names the format version ([`FORMAT`]).
//!
//! The Parquet types are those that pandas (pyarrow), DuckDB and Spark 4
//! read without options: text is `STRING`, numbers `DOUBLE`, flags
//! `BOOLEAN`, `robot` `INT32 (UINT_32)` (Spark: bigint), `seed` `INT64
//! (UINT_64)` (Spark: decimal(20,0)), and `start_time`, the only
//! timestamp, `TIMESTAMP(MICROS, UTC)`. Microseconds because Spark refuses
//! `TIMESTAMP(NANOS)` unless told to read it as a number (and Hive, Athena
//! and BigQuery timestamps hold microseconds); a run's wall-clock start
//! needs no finer, so a round trip keeps it to the microsecond (everything
//! else exactly). No column needs nanoseconds: sample times `t` are seconds
//! as doubles. Exports of format `plumelab.tables/1` wrote `start_time` in
//! nanoseconds; they read back as before. Exports of `/1` and `/2` have no
//! `baselines` table; their runs read back without baselines.

mod export;
mod import;
mod scans;

use std::path::PathBuf;

pub use export::{export_runs, ExportSummary, TableExporter};
pub use import::{
    looks_like_tables, partition_rows, read_parquet_tables, read_partition_columns,
    read_partition_slice, read_run_metadata, stream_partition_files,
};
pub use scans::{read_scans, write_scans, StoredScan, SCANS_TABLE, SCAN_POINTS_TABLE};

use crate::model::Stream;

/// The manifest file of an export folder.
pub const MANIFEST: &str = "plumelab-tables.json";
/// Format version written into the manifest: `/3` adds the `baselines`
/// table, `/2` wrote `start_time` in microseconds, `/1` in nanoseconds
/// (all three are read).
pub const FORMAT: &str = "plumelab.tables/3";
/// The Hive partition column.
pub const PARTITION_COLUMN: &str = "configuration";
/// Name of the runs table.
pub const RUNS_TABLE: &str = "runs";
/// Name of the fresh-air baselines table (format `/3` on).
pub const BASELINES_TABLE: &str = "baselines";

/// Table names in export order.
pub fn table_names() -> [&'static str; 7] {
    [
        RUNS_TABLE,
        Stream::Poses.name(),
        Stream::Odor.name(),
        Stream::Wind.name(),
        Stream::DeviceEvents.name(),
        Stream::Behaviour.name(),
        BASELINES_TABLE,
    ]
}

/// The file format of an export.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TableFormat {
    /// `TABLE/configuration=VALUE/part-N.parquet`, zstd; the only format read back.
    Parquet,
    /// `TABLE.csv`, with the configuration as a column.
    Csv,
}

/// A table export could not be written or read back.
#[derive(Debug, thiserror::Error)]
pub enum TablesError {
    /// A folder or file of the export could not be created or written.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The folder or file.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// A folder or file of the export could not be opened or listed.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The folder or file.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// polars failed to build, write or read a table (a damaged Parquet file, a full disk).
    #[error("{path}: {message}")]
    Polars {
        /// The file.
        path: PathBuf,
        /// What polars said.
        message: String,
    },
    /// The folder is not laid out as an export (no `runs` table, a malformed
    /// partition folder name); or, when writing, a part of a CSV export was
    /// asked for or a parameter changed its kind between parts.
    #[error("{path} is not a plumelab table export: {reason}")]
    NotAnExport {
        /// The folder.
        path: PathBuf,
        /// What is missing or wrong.
        reason: String,
    },
    /// A table file lacks a column the format requires.
    #[error("{path}: column '{column}' is missing")]
    MissingColumn {
        /// The file.
        path: PathBuf,
        /// The column's name.
        column: String,
    },
    /// A column has another type than the format's (say, written by another tool).
    #[error("{path}: column '{column}' has type {found}, expected {expected}")]
    ColumnType {
        /// The file.
        path: PathBuf,
        /// The column's name.
        column: String,
        /// Its type in the file.
        found: String,
        /// The format's type.
        expected: &'static str,
    },
    /// A value is missing or invalid where a run needs one (a null id, an
    /// unknown outcome, unparsable parameters JSON).
    #[error("{path}: row {row}, column '{column}': {reason}")]
    BadValue {
        /// The file.
        path: PathBuf,
        /// Row index in the file, 0-based.
        row: usize,
        /// The column's name.
        column: String,
        /// What is wrong with the value.
        reason: String,
    },
    /// A sample row names a run that the `runs` table does not have.
    #[error("{path}: row {row} belongs to run '{run_id}', which is not in the runs table")]
    UnknownRun {
        /// The file.
        path: PathBuf,
        /// Row index in the file, 0-based.
        row: usize,
        /// The run id the row gives.
        run_id: String,
    },
}

/// Percent-encodes a partition value the way Hive, pyarrow and DuckDB read
/// it back: everything but ASCII letters, digits and `-_.` is `%XX`.
pub fn escape_partition_value(value: &str) -> String {
    if value.is_empty() {
        return "__HIVE_DEFAULT_PARTITION__".to_string();
    }
    let mut out = String::with_capacity(value.len());
    for b in value.bytes() {
        if b.is_ascii_alphanumeric() || matches!(b, b'-' | b'_' | b'.') {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

/// Inverse of [`escape_partition_value`]; `None` for malformed escapes.
pub fn unescape_partition_value(text: &str) -> Option<String> {
    if text == "__HIVE_DEFAULT_PARTITION__" {
        return Some(String::new());
    }
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = text.get(i + 1..i + 3)?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn escaping_matches_hive_examples() {
        assert_eq!(escape_partition_value("A"), "A");
        assert_eq!(
            escape_partition_value("beta=10 deg/2"),
            "beta%3D10%20deg%2F2"
        );
        assert_eq!(escape_partition_value(""), "__HIVE_DEFAULT_PARTITION__");
    }

    proptest! {
        #[test]
        fn partition_values_round_trip(value in ".*") {
            let escaped = escape_partition_value(&value);
            prop_assert!(escaped.bytes().all(|b| b.is_ascii_alphanumeric() || b"-_.%".contains(&b)));
            prop_assert_eq!(unescape_partition_value(&escaped), Some(value));
        }
    }
}
