//! Experiment sessions in the wind tunnel, and their rehearsal.
//!
//! An experiment run is the lab's workflow in one call ([`run_experiment`]):
//! the run file opened, the pump on and the plume settled, the trigger box
//! synchronised with the cameras, the robots tracked by the tracker's
//! recording loop (their poses into the run, `$POSITION` to them over
//! UDP), their telemetry and the devices' sentences into the run, until
//! success, abort or fault; then the safe state and an
//! [`ExperimentSummary`]. The recording is flushed at least every second,
//! so a crash loses at most the last second (`datasets recover` restores
//! the rest).
//!
//! The principal types:
//! - [`ExperimentConfig`]: `EXPERIMENT.toml` (`plumelab.experiment/1`);
//! - [`Rig`]: where the devices, cameras ([`CameraRig`]: the lab's
//!   [`LabCameras`], or rendered ones) and robots are ([`Rig::lab`]: the
//!   tunnel's, from the configuration);
//! - [`Rehearsal`]: `--simulate`'s stand-ins: the device emulators on
//!   pseudo-terminals, simulated robots over UDP on localhost, rendered
//!   camera frames;
//! - [`RobotSentence`], [`TelemetryListener`]: the robots' protocol
//!   (`experiment/PROTOCOL.md`).
//!
//! ```
//! use experiment::{ExperimentConfig, EXAMPLE_CONFIG};
//! // The shipped example (experiment/EXPERIMENT.example.toml), every field explained.
//! let config = ExperimentConfig::parse(EXAMPLE_CONFIG, "lab/EXPERIMENT.toml".as_ref()).unwrap();
//! assert_eq!(config.robot_ids(), [1]);
//! assert_eq!(config.resolve(&config.cameras), std::path::Path::new("lab/cameras/session.toml"));
//! // A mistake is named with its file and field.
//! let wrong = EXAMPLE_CONFIG.replace("settle_s = 2.0", "settle_s = -1.0");
//! let err = ExperimentConfig::parse(&wrong, "lab/EXPERIMENT.toml".as_ref()).unwrap_err();
//! assert!(err.to_string().contains("lab/EXPERIMENT.toml: pump.settle_s"), "{err}");
//! ```
#![deny(missing_docs)]

mod cameras;
mod config;
mod error;
mod run;
mod simulate;
mod telemetry;

pub use cameras::{CameraRig, LabCameras};
pub use config::{
    ArenaSection, BaselineSection, ExperimentConfig, PumpAfter, PumpSection, RobotSection,
    RunSection, SimulateSection, SourceSection, TelemetrySection, TriggerSection, WindSection,
    EXPERIMENT_FORMAT,
};
pub use error::{ExperimentError, FrameError};

/// A complete, commented `EXPERIMENT.toml` (`experiment/EXPERIMENT.example.toml`),
/// with a `[simulate]` section, to start from.
pub const EXAMPLE_CONFIG: &str = include_str!("../EXPERIMENT.example.toml");
pub use run::{
    run_experiment, run_experiment_watched, DeviceAfter, ExperimentEvent, ExperimentSummary, Rig,
};
pub use simulate::{CameraFaults, CameraFaultsError, Rehearsal, RehearsalFaults, RehearsalReport};
pub use telemetry::{
    read_team_odor, stop_sentence, team_odor_sentence, threshold_sentence, RobotSentence,
    TelemetryError, TelemetryListener,
};
