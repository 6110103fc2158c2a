//! What can go wrong with a rose-pattern recording, in the user's words.

use std::path::PathBuf;

use crate::tsai::FitError;

/// A rose-pattern recording that cannot be read or reconstructed.
#[derive(Debug, thiserror::Error)]
pub enum RoseError {
    /// A file cannot be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// A file cannot be written.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// A camera's point pairs cannot be written.
    #[error(transparent)]
    Points(#[from] crate::points::PointsError),
    /// A camera's calibration file cannot be written.
    #[error(transparent)]
    Calibration(#[from] crate::tsai::CalibrationFileError),
    /// A line of a CSV file is not what its format says.
    #[error("{path}:{line}: {reason}")]
    Line {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong there.
        reason: String,
    },
    /// A TOML file (manifest, references) is not what its format says.
    #[error("{path}: {reason}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// References that cannot fix the pattern's placement: fewer than two
    /// distinct points, or all at one point of one circle (named with
    /// the references).
    #[error("{path}: {reason}")]
    References {
        /// The references file.
        path: PathBuf,
        /// What is missing.
        reason: String,
    },
    /// The odometry and a camera's track share no time.
    #[error("camera {camera} ({path}): its track covers t = {track_start}..{track_end} s, the odometry {odometry_start}..{odometry_end} s: the clocks do not overlap (is it the same recording, on the same clock?)")]
    ClocksDisjoint {
        /// The camera's name.
        camera: String,
        /// Its track file.
        path: PathBuf,
        /// First and last track time.
        track_start: f64,
        /// Last track time.
        track_end: f64,
        /// First odometry time.
        odometry_start: f64,
        /// Last odometry time.
        odometry_end: f64,
    },
    /// A camera's track has no sample while the robot drove a circle.
    #[error("camera {camera} ({path}) saw no circle: none of its {samples} samples falls inside a circle's odometry time span")]
    CameraSawNoCircle {
        /// The camera's name.
        camera: String,
        /// Its track file.
        path: PathBuf,
        /// Samples in the track.
        samples: usize,
    },
    /// Circles that the crossings and references do not tie into the pattern.
    #[error("too few crossings to tie circle(s) {}: each circle needs at least two well-separated crossings with circles that are tied (or reference points); add circles that cross them, or drop them from the odometry", list_circles(.circles))]
    LooseCircles {
        /// The loose circles with their crossing counts.
        circles: Vec<(i64, usize)>,
    },
    /// The Tsai fit of one camera failed.
    #[error("camera {camera}: cannot calibrate from the reconstructed points: {source}")]
    Fit {
        /// The camera's name.
        camera: String,
        /// Why the fit failed.
        source: FitError,
    },
}

fn list_circles(circles: &[(i64, usize)]) -> String {
    circles
        .iter()
        .map(|(c, n)| format!("{c} ({n} crossing{})", if *n == 1 { "" } else { "s" }))
        .collect::<Vec<_>>()
        .join(", ")
}

impl RoseError {
    pub(crate) fn write(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> RoseError + '_ {
        move |source| RoseError::Write {
            path: path.to_path_buf(),
            source,
        }
    }

    pub(crate) fn read(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> RoseError + '_ {
        move |source| RoseError::Read {
            path: path.to_path_buf(),
            source,
        }
    }
}
