//! The run-log data model of plumelab and its files.
//!
//! ```no_run
//! use datasets::{runlog, Dataset};
//!
//! // Every run of a folder (or a single .mcap file, or an exported Parquet folder).
//! let dataset = Dataset::open("runs/").unwrap();
//! for run in dataset.runs().unwrap() {
//!     let run = run.unwrap();
//!     println!("{}: {} poses", run.metadata.run_id, run.poses.len());
//! }
//! // One run file, tolerating a file cut short by a crash.
//! let file = runlog::read_run("runs/run-0001.mcap", runlog::ReadMode::Strict).unwrap();
//! if let Some(damage) = &file.damage {
//!     eprintln!("{damage}");
//! }
//! ```
//!
//! - [`model`]: the types of a run (metadata, poses, odor, wind, device events).
//! - [`runlog`]: one run as one MCAP file: writing while recording, reading,
//!   reading what survives of a damaged file.
//! - [`tables`]: export to long-format Parquet (Hive-partitioned by
//!   configuration) and CSV, and reading exported Parquet back.
//! - [`dataset`]: a folder of runs, whichever format it is in.
//! - [`inspect`]: `info` (what is in a dataset) and `validate` (is it sane).
//! - [`import`]: legacy formats (SwisTrack's NMEA logs, per-track and particles files).
//! - [`assignment`]: the optimal one-to-one matching with a gate that every
//!   pairing of the suite uses (SwisTrack identities, the tracker).
//!
//! The wind-tunnel simulator, which writes runs in this format, is its own
//! crate (`sim`).

pub mod assignment;
pub mod dataset;
pub mod float;
pub mod import;
pub mod inspect;
pub mod model;
pub mod runlog;
#[cfg(feature = "tables")]
pub mod tables;

pub use dataset::{Dataset, DatasetError};
pub use model::{
    Arena, BehaviourChange, DeviceEvent, Direction, OdorReading, Outcome, OutcomeKind,
    ParameterValue, Pose, PoseOrigin, Provenance, Run, RunMetadata, Source, Stream, Wind,
    WindReading,
};
