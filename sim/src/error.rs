//! What can go wrong in the simulator, in words a user can act on.

use std::path::{Path, PathBuf};

use datasets::runlog::RunWriteError;

/// A configuration, sweep or output problem. Every variant names what was
/// wrong: the configuration and field, the sweep file, or the output path.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A configuration value is out of range or inconsistent.
    #[error("configuration '{configuration}': {field}: {reason}")]
    Config {
        /// The configuration's label.
        configuration: String,
        /// The field, as written in a sweep file (`algorithm.d_gap_m`).
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A sweep file cannot be read as a sweep.
    #[error("{}{reason}", path.as_ref().map(|p| format!("{}: ", p.display())).unwrap_or_default())]
    Sweep {
        /// The sweep file, when the sweep came from one.
        path: Option<PathBuf>,
        /// What is wrong, with the configuration it is in.
        reason: String,
    },
    /// Reading or writing a file or folder failed.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// A configuration's wind field file cannot be used (the error names
    /// the file and line).
    #[error("configuration '{configuration}': wind.field: {source}")]
    WindGrid {
        /// The configuration's label.
        configuration: String,
        /// What is wrong with the file.
        source: crate::wind_grid::GridError,
    },
    /// Writing a run file failed.
    #[error(transparent)]
    Write(#[from] RunWriteError),
}

impl SimError {
    /// The same error, told as an error in the sweep file `file`.
    pub(crate) fn in_file(self, file: &Path) -> Self {
        match self {
            SimError::Sweep { path: None, reason } => SimError::Sweep {
                path: Some(file.to_path_buf()),
                reason,
            },
            SimError::Config {
                configuration,
                field,
                reason,
            } => SimError::Sweep {
                path: Some(file.to_path_buf()),
                reason: format!("configuration '{configuration}': {field}: {reason}"),
            },
            other => other,
        }
    }

    pub(crate) fn io(path: &Path) -> impl FnOnce(std::io::Error) -> SimError + '_ {
        move |source| SimError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}
