//! What can go wrong writing synthetic lab data, in words a user can act on.

use std::path::{Path, PathBuf};

/// A plan a generator cannot carry out, or a file of synthetic lab data
/// that cannot be read or written. Every variant names the plan's field or
/// the file.
#[derive(Debug, thiserror::Error)]
pub enum SynthError {
    /// A plan's value is outside what its generator can do.
    #[error("{plan}: {field} must be {allowed}, got {got}")]
    OutOfRange {
        /// The plan (`rose plan`, `video plan`, ...).
        plan: &'static str,
        /// The field, as the plan's type names it.
        field: &'static str,
        /// The values allowed, in words (`within 0..200`).
        allowed: String,
        /// The value given.
        got: String,
    },
    /// Reading or writing a file or folder failed.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// A capture manifest cannot be read or written.
    #[error(transparent)]
    CaptureManifest(#[from] lab::CaptureManifestError),
    /// A calibration file cannot be written.
    #[error(transparent)]
    Calibration(#[from] calib::tsai::CalibrationFileError),
    /// A rose-pattern file cannot be written.
    #[error(transparent)]
    Rose(#[from] calib::rose::RoseError),
    /// A wind-board recording cannot be written.
    #[error(transparent)]
    Recording(#[from] calib::wind::RecordingError),
}

impl SynthError {
    /// Checks one field of a plan: `Ok` if `ok`, else the field, the
    /// values allowed and the value given.
    pub(crate) fn check(
        ok: bool,
        plan: &'static str,
        field: &'static str,
        allowed: impl Into<String>,
        got: impl std::fmt::Display,
    ) -> Result<(), SynthError> {
        if ok {
            Ok(())
        } else {
            Err(SynthError::OutOfRange {
                plan,
                field,
                allowed: allowed.into(),
                got: got.to_string(),
            })
        }
    }

    /// Checks a duration, rate or amount of a plan: above 0, at most `max`.
    pub(crate) fn check_up_to(
        plan: &'static str,
        field: &'static str,
        value: f64,
        max: f64,
    ) -> Result<(), SynthError> {
        Self::check(
            value > 0.0 && value <= max,
            plan,
            field,
            format!("within 0..{max}"),
            value,
        )
    }

    pub(crate) fn io(path: &Path) -> impl FnOnce(std::io::Error) -> SynthError + '_ {
        move |source| SynthError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}
