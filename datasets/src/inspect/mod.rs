//! Looking at a dataset: [`info`] (what is in it) and [`validate`] (is it
//! physically sane).

/// What a dataset holds: runs, robots, configurations, samples and rates.
mod info;
/// Physical sanity checks of runs, each finding located by file, run, stream and sample.
mod validate;

pub use info::{dataset_info, run_info, DatasetInfo, RunInfo, StreamInfo};
pub use validate::{validate_dataset, validate_run, Finding, Limits, Severity, ValidationReport};
