//! The run-log data model of plumelab and its files.
//!
//! - [`Run`]: one experiment trial, its [`RunMetadata`] (arena, source, wind,
//!   algorithm, [`Outcome`], ...) and its streams: [`Pose`]s,
//!   [`OdorReading`]s, [`WindReading`]s, [`DeviceEvent`]s and
//!   [`BehaviourChange`]s. SI units, arena frame (see [`model`]).
//! - [`runlog::RunWriter`] records a run into one MCAP file while it
//!   happens; [`runlog::read_run`] reads one back, with a [`runlog::Damage`]
//!   report for a file cut short by a crash.
//! - [`Dataset`]: a folder of run files, one run file or an exported table
//!   folder, loaded run by run.
//!
//! ```
//! use datasets::runlog::{self, ReadMode, RunWriter};
//! use datasets::{Arena, Dataset, Outcome, OutcomeKind, Pose, PoseOrigin, Provenance};
//! use datasets::{RunMetadata, Source, Wind};
//!
//! let metadata = RunMetadata {
//!     run_id: "run-0001".into(),
//!     campaign: "docs".into(),
//!     configuration: "A".into(),
//!     algorithm: "casting".into(),
//!     parameters: Default::default(),
//!     arena: Arena::THESIS,
//!     source: Source { x: 1.0, y: 2.0, radius_m: 0.12 },
//!     wind: Wind { speed_m_s: 1.0, direction_rad: 0.0 },
//!     robots: vec![1],
//!     start_time: chrono::DateTime::UNIX_EPOCH,
//!     duration_s: 0.0,
//!     outcome: Outcome::unfinished(),
//!     provenance: Provenance::default(),
//!     notes: String::new(),
//!     odor_baselines: Vec::new(),
//!     obstacles: Vec::new(),
//!     source_motion: None,
//! };
//! let dir = tempfile::tempdir()?;
//! let path = dir.path().join(format!("run-0001.{}", runlog::EXTENSION));
//!
//! // Record while the run happens: samples as they arrive, the outcome at the end.
//! let mut writer = RunWriter::create(&path, metadata)?;
//! for i in 0..3 {
//!     let t = 0.1 * i as f64;
//!     let x = 14.5 - 0.106 * t; // driving upwind (towards -x) at 10.6 cm/s
//!     writer.write_pose(&Pose {
//!         t, robot: 1, x, y: 2.0, heading: std::f64::consts::PI,
//!         origin: PoseOrigin::Camera, quality: None,
//!     })?;
//! }
//! let outcome = Outcome { kind: OutcomeKind::Failure, reason: "time limit".into(), time_s: Some(0.2) };
//! writer.finish(outcome, 0.2)?;
//!
//! // Read the folder back.
//! let dataset = Dataset::open(dir.path())?;
//! let runs: Vec<_> = dataset.load(ReadMode::Strict).collect::<Result<_, _>>()?;
//! assert_eq!(runs.len(), 1);
//! assert!(runs[0].finished && runs[0].damage.is_none());
//! assert_eq!(runs[0].run.poses.len(), 3);
//! assert_eq!(runs[0].run.metadata.outcome.kind, OutcomeKind::Failure);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Modules:
//! - [`model`]: the types of a run (metadata, poses, odor, wind, device events, behaviour).
//! - [`runlog`]: one run as one MCAP file: writing while recording, reading,
//!   reading what survives of a damaged file.
//! - [`tables`]: export to long-format Parquet (Hive-partitioned by
//!   configuration) and CSV, and reading exported Parquet back (feature
//!   `tables`, on by default: polars).
//! - [`dataset`]: a folder of runs, whichever format it is in.
//! - [`inspect`]: `info` (what is in a dataset) and `validate` (is it sane).
//! - [`Scan`]: a tunnel scan (wind speed or odor over a grid, measured by
//!   the traversing system), its CSV file and the import of the
//!   traversing system's logs and plain grids.
//! - [`import`]: legacy formats (SwisTrack's NMEA logs, per-track and particles files).
//! - [`assignment`]: the optimal one-to-one matching with a gate that every
//!   pairing of the suite uses (SwisTrack identities, the tracker).
//! - [`float`]: how non-finite numbers are written in JSON (`"NaN"`, `"Infinity"`).
//!
//! The wind-tunnel simulator, which writes runs in this format, is its own
//! crate (`sim`).

#![deny(missing_docs)]

mod assignment;
mod dataset;
mod float;
pub mod import;
pub mod inspect;
mod model;
mod obstacle;
pub mod runlog;
mod scan;
mod source_motion;
#[cfg(feature = "tables")]
pub mod tables;

pub use assignment::optimal_assignment;
pub use dataset::{Dataset, DatasetError, DatasetKind, LoadedRun};
pub use model::{
    Arena, BehaviourChange, DeviceEvent, Direction, FailureCause, FailureCounts, OdorBaseline,
    OdorReading, Outcome, OutcomeKind, ParameterValue, Pose, PoseOrigin, Provenance, Run,
    RunMetadata, Source, Stream, ThresholdRule, TooManyRawValues, Wind, WindReading, MAX_WIND_RAW,
};
pub use obstacle::{Obstacle, ObstacleHeight};
pub use scan::{
    Scan, ScanError, ScanMetadata, ScanPoint, ScanQuantity, ScanSource, FURTHER_METADATA_KEYS,
    SCAN_FORMAT, TUNNEL_HEIGHT_M,
};
pub use source_motion::SourceMotion;
