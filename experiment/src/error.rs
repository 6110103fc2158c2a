//! What can stop a session before or while it runs, in the operator's words.

use std::path::PathBuf;

/// Why a session could not run (a run that ends early for a reason of the
/// lab, a fault included, is not an error: its run file says why).
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    /// A file could not be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A file or folder could not be written.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The experiment configuration is wrong.
    #[error("{path}: {reason}")]
    Config {
        /// The configuration file.
        path: PathBuf,
        /// What is wrong, naming the field.
        reason: String,
    },
    /// The configuration breaks the arena frame (names the fields).
    #[error("{path}: {error}")]
    Frame {
        /// The configuration file.
        path: PathBuf,
        /// Which fields, and why.
        error: FrameError,
    },
    /// A robot sent no odor reading during the fresh-air baseline: the run
    /// cannot get its threshold (the run file says so, the devices are safe).
    #[error("robot(s) {robots:?} sent no odor reading during the {duration_s} s fresh-air baseline (check they are on and send to telemetry.listen); the run {} was aborted", run_file.display())]
    NoBaseline {
        /// The silent robots.
        robots: Vec<u32>,
        /// The baseline's duration, seconds.
        duration_s: f64,
        /// The run file (aborted, with why).
        run_file: PathBuf,
    },
    /// A device could not be opened or did not answer.
    #[error("{device} on {port}: {reason}")]
    Device {
        /// `trigger box` or `pump`.
        device: String,
        /// Its serial port.
        port: String,
        /// What went wrong.
        reason: String,
    },
    /// A socket could not be opened.
    #[error("{what}: {source}")]
    Network {
        /// Which socket.
        what: String,
        /// Why.
        source: std::io::Error,
    },
    /// The run file (or the positions socket) could not be opened or
    /// written.
    #[error(transparent)]
    Record(#[from] tracker::RecordError),
    /// The rehearsal could not be set up.
    #[error("--simulate: {0}")]
    Simulate(String),
}

/// A session that breaks the arena frame (wind towards +x, the source on
/// the floor, the robots released downwind of it), by field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FrameError {
    /// `wind.direction_rad` is not the frame's 0.
    #[error("wind.direction_rad is {direction_rad}: the arena frame's wind blows towards +x (direction_rad = 0, the source at the inlet end, small x); put the tunnel's inlet at x = 0 instead")]
    WindDirection {
        /// The configured direction.
        direction_rad: f64,
    },
    /// The source's disc is not on the arena.
    #[error("source.x_m, source.y_m: the source ({x_m}, {y_m}) with source.radius_m {radius_m} does not lie on the {length_m} x {width_m} m arena (arena.length_m, arena.width_m)")]
    SourceOffArena {
        /// `source.x_m`.
        x_m: f64,
        /// `source.y_m`.
        y_m: f64,
        /// `source.radius_m`.
        radius_m: f64,
        /// `arena.length_m`.
        length_m: f64,
        /// `arena.width_m`.
        width_m: f64,
    },
    /// A robot starts upwind of (or at) the source.
    #[error("{field} = {start_x_m} is not downwind of the source's disc (source.x_m = {source_x_m}, source.radius_m = {radius_m}): the robots are released downwind of the source (larger x), the wind blowing towards +x")]
    StartUpwind {
        /// The field of the start (`simulate.world.team.start_x_m`).
        field: String,
        /// The start's x, metres.
        start_x_m: f64,
        /// `source.x_m`.
        source_x_m: f64,
        /// `source.radius_m`.
        radius_m: f64,
    },
}
