//! One run, one MCAP file.
//!
//! Layout (readable by any MCAP tool, for example `mcap info` or Foxglove):
//! - profile empty, library `plumelab`;
//! - one channel per stream (`/poses`, `/odor`, `/wind`, `/device_events`, `/behaviour`),
//!   message encoding `json`, schema encoding `jsonschema`
//!   (see [`schema`]); one message per sample, its log time the run's start
//!   plus the sample's `t`;
//! - zstd-compressed chunks, closed at least every second while recording
//!   so that a crash loses at most the last second;
//! - run metadata in metadata records named [`METADATA_NAME`], written once
//!   when recording starts (outcome: aborted, "recording did not finish") and
//!   again by [`RunWriter::finish`]; the last one in the file is the
//!   authoritative one. Its key `json` holds [`RunMetadata`] as JSON; the
//!   other keys repeat a few fields for people browsing with MCAP tools.
//!
//! [`RunMetadata`]: crate::model::RunMetadata

mod read;
mod recover;
mod schema;
mod write;

pub use read::{read_run, read_run_bytes, Damage, DamageKind, ReadMode, RunFile, RunReadError};
pub use recover::{recover_run, RecoverError, Recovery};
pub use write::{write_run, write_samples, RunWriteError, RunWriter, WriterOptions};

/// Name of the metadata record that holds a run's metadata.
pub const METADATA_NAME: &str = "plumelab.run";
/// Version of the layout above, stored under the metadata key `format`.
pub const FORMAT: &str = "plumelab.run/1";
/// File extension of run files.
pub const EXTENSION: &str = "mcap";

/// The name of run `run_id`'s file (`RUN_ID.mcap`): every run file is
/// named by its run's id, whoever writes it.
///
/// ```
/// assert_eq!(datasets::runlog::run_file_name("A-001"), "A-001.mcap");
/// ```
pub fn run_file_name(run_id: &str) -> String {
    format!("{run_id}.{EXTENSION}")
}
