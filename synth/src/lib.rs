//! The synthetic lab of plumelab: data of a plausible lab, with its truth,
//! for the tests, the benchmarks and the demo of the other rooms.
//!
//! The principal types:
//! - [`lab_cameras`] ([`NamedCamera`]): the lab's six overhead cameras
//!   ([`lab::LAB_CAMERAS`]) as true Tsai models, each mounted by hand;
//!   [`write_capture_manifest`] and [`read_capture_manifest`]: their
//!   calibrations with the capture manifest that names them.
//! - [`VideoPlan`], [`RobotPath`] (a run's: [`robot_paths`]; or
//!   [`random_walks`]), [`write_videos`]: camera video of robots'
//!   LEDs through those models (noise, bloom, wall reflections, static
//!   [`FloorReflection`]s), as FFV1
//!   MKV with the truth; [`render_frame`] one frame, [`render_live_frame`]
//!   a rehearsed session's frame of the simulated robots.
//! - [`RosePlan`], [`simulate_rose`], [`write_rose`]: a robot driving the
//!   rose pattern, its odometry with a calibrated robot's errors, the
//!   cameras' tracks, written as the files `calib rose` reads.
//! - [`WindBoardPlan`] ([`BoardDesign`]), [`record_wind_board`]: a wind-direction board
//!   with its own gains, offsets, noise and drift, recorded turning or held
//!   at fixed angles, as `calib wind` reads it.
//!
//! ```
//! use synth::{lab_cameras, record_wind_board, WindBoardPlan};
//!
//! let cameras = lab_cameras();
//! assert_eq!(cameras.len(), 6);
//! // The floor under cam1's lens is near its image centre.
//! let (u, v) = cameras[0].camera.world_to_image(1.5, 2.0, 0.1).unwrap();
//! assert!((u - 512.0).abs() < 40.0 && (v - 384.0).abs() < 40.0);
//!
//! // One slow turn (6 degrees per second) at 10 Hz: a minute of samples.
//! let recording = WindBoardPlan::turning(1, 2, 1.0);
//! let samples = record_wind_board(&recording).unwrap();
//! assert_eq!(samples.len(), 600);
//! assert_eq!(samples, record_wind_board(&recording).unwrap()); // seeded: the same
//!
//! // A plan the generator cannot carry out is an error naming the field.
//! let mut standing = recording.clone();
//! standing.motion = synth::BoardMotion::Turning { turns: 1.0, rate_deg_s: 0.0 };
//! let err = record_wind_board(&standing).unwrap_err().to_string();
//! assert!(err.contains("rate_deg_s must be non-zero"), "{err}");
//! ```
//!
//! Every generator is a pure function of its plan and seed, and checks its
//! plan first (`validate`: a [`SynthError`] naming the field and the values
//! allowed). The simulator
//! itself (plumes, wind, robots, algorithms, sweeps) is the `sim` crate,
//! which knows nothing of cameras or OpenCV; this crate uses its robot
//! geometry and angle arithmetic.
#![deny(missing_docs)]

mod cameras;
mod error;
mod rose;
mod video;
mod wind_board;

pub use cameras::{
    camera_above, lab_cameras, lens_kappa2, read_capture_manifest, resampled, tilted_lab_camera,
    write_capture_manifest, NamedCamera,
};
pub use error::SynthError;
pub use rose::{simulate_rose, write_rose, RosePlan, SimulatedRose};
pub use video::{
    random_walks, render_frame, render_live_frame, robot_paths, write_videos, FloorReflection,
    RobotPath, VideoPlan, MAX_RANDOM_WALKS,
};
pub use wind_board::{record_wind_board, BoardDesign, BoardMotion, WindBoardPlan, BOARD_COMMENT};
