//! What can go wrong writing synthetic lab data, in words a user can act on.

use std::path::{Path, PathBuf};

/// A file of synthetic lab data that cannot be read or written. Every
/// variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum SynthError {
    /// Reading or writing a file or folder failed.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// A camera session manifest cannot be read or written.
    #[error(transparent)]
    Session(#[from] lab::SessionError),
    /// A calibration file cannot be written.
    #[error(transparent)]
    Calibration(#[from] calib::tsai::files::CalibrationFileError),
    /// A rose-pattern file cannot be written.
    #[error(transparent)]
    Rose(#[from] calib::rose::RoseError),
    /// A wind-board recording cannot be written.
    #[error(transparent)]
    Recording(#[from] calib::wind::RecordingError),
}

impl SynthError {
    pub(crate) fn io(path: &Path) -> impl FnOnce(std::io::Error) -> SynthError + '_ {
        move |source| SynthError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}
