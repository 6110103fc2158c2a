//! Rose-pattern calibration (thesis 2.1.8.3): every camera calibrated at
//! once, in one world frame, from one robot's odometry.
//!
//! A robot drives about 49 overlapping circles over the floor while its
//! odometry records each circle's shape and the cameras record its image
//! track. Where two circles' image tracks cross, both passages went over
//! one physical point; those crossings, and two or more reference points
//! (the thesis marks three; on one line is as good), place every circle in
//! the world and calibrate the odometry itself (a common
//! scale and the right/left wheel imbalance, which bends circles). Every
//! image sample then has a world position for each camera's Tsai fit.
//!
//! ```
//! use calib::rose::{circles_of, OdometryFactors, OdometrySample};
//! // A robot on a circle of radius 0.5 m, its odometry sampled 100 times.
//! let samples: Vec<OdometrySample> = (0..=100)
//!     .map(|k| {
//!         let a = k as f64 / 100.0 * std::f64::consts::TAU;
//!         OdometrySample { t: k as f64, circle: 0, x: 0.5 * a.sin(), y: 0.5 - 0.5 * a.cos(), heading: a }
//!     })
//!     .collect();
//! let circle = &circles_of(&samples)[0];
//! // As recorded: the circle closes on itself.
//! let recorded = circle.integrate(OdometryFactors::IDENTITY, 0.0884);
//! let end = recorded.q[100];
//! assert!(end[0].hypot(end[1]) < 1e-9);
//! // A right wheel 0.1 % larger than the odometry thought bends it open.
//! let corrected = circle.integrate(OdometryFactors { scale: 1.0, imbalance: 5e-4 }, 0.0884);
//! let end = corrected.q[100];
//! assert!(end[0].hypot(end[1]) > 0.01);
//! ```
//!
//! - [`RoseRecording`]: the manifest (`plumelab.rose/1`) and the files it
//!   names (odometry, camera tracks, references), checked line by line;
//!   their writers ([`RoseManifest::write`], [`write_odometry`], ...) and
//!   those of a calibration's results ([`write_reconstruction`],
//!   [`write_camera_calibration`]) beside the readers.
//! - [`reconstruct`] with [`RoseOptions`]: crossings ([`Crossing`]), the
//!   linear start, the sparse Levenberg-Marquardt solve (`solver.rs`);
//!   a [`Reconstruction`] with each circle's [`Placement`], the
//!   [`OdometryFactors`], the world positions of every sample and how
//!   well the references agree with it ([`ReferenceAgreement`]).
//! - [`calibrate_cameras`]: each camera's Tsai fit from its samples;
//!   [`refine_jointly`]: cameras and placements together, so that positions
//!   in the cameras' overlaps agree.
//! - [`compare_with_truth`], [`cameras_against_truth`]: the accuracy of a
//!   synthetic pattern's reconstruction and calibrations.

mod accuracy;
mod calibrate;
mod crossings;
mod error;
mod files;
mod joint;
mod odometry;
mod reconstruct;
mod solver;

pub use accuracy::{
    cameras_against_truth, compare_with_truth, truth_at, CameraTruth, TruthComparison,
    LOCAL_DISTANCE_M,
};
pub use calibrate::{
    calibrate_cameras, camera_fit_options, write_camera_calibration, CameraCalibration,
};
pub use crossings::{
    assign_to_circles, find_crossings, CircleSample, Crossing, MIN_CROSSING_ANGLE_RAD,
};
pub use error::RoseError;
pub use files::{
    parse_manifest, parse_odometry, parse_references, parse_track, read_odometry, read_truth,
    write_odometry, write_references, write_track, write_truth, CameraInput, OdometrySample,
    Reference, RoseCamera, RoseManifest, RoseRecording, TrackSample, KHEPERA_III_WHEEL_BASE_M,
    MAX_COORDINATE_M, ROSE_FORMAT,
};
pub use joint::{refine_jointly, JointReport};
pub use odometry::{circles_of, Circle, LocalPoint, LocalTrack, OdometryFactors};
pub use reconstruct::{
    reconstruct, write_reconstruction, Placement, Reconstruction, ReferenceAgreement,
    ReferenceResidual, ResolvedReference, RoseOptions, CROSSING_SD_M, MAX_CIRCLES,
    MIN_REFERENCE_SEPARATION_M, REFERENCE_SD_M,
};
