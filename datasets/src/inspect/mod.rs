//! Looking at a dataset: [`info`] (what is in it) and [`validate`] (is it
//! physically sane).

pub mod info;
pub mod validate;

pub use info::{dataset_info, run_info, DatasetInfo, RunInfo, StreamInfo};
pub use validate::{validate_dataset, validate_run, Finding, Limits, Severity, ValidationReport};
