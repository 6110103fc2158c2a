//! Camera calibration for plumelab: Tsai's model, fitted robustly to
//! image/world point pairs from overhead cameras that look almost straight
//! down.
//!
//! ```
//! use calib::tsai::{SensorConstants, TsaiCamera, TsaiParameters};
//! let camera = TsaiCamera {
//!     sensor: SensorConstants::square(0.0046, 1024, 768),
//!     params: TsaiParameters {
//!         rx: std::f64::consts::PI, ry: 0.0, rz: 0.0, // looking straight down
//!         tx: -2.0, ty: 1.0, tz: 1.7,                 // above (2, 1), 1.7 m high
//!         f: 1.8, kappa1: 0.03, cx: 512.0, cy: 384.0, sx: 1.0, kappa2: 0.0,
//!     },
//! };
//! let (u, v) = camera.world_to_image(2.3, 1.2, 0.1).unwrap();
//! let (x, y) = camera.image_to_world(u, v, 0.1).unwrap();
//! assert!((x - 2.3).abs() < 1e-9 && (y - 1.2).abs() < 1e-9);
//! ```
//!
//! - [`tsai`]: the model (`world_to_image`, `image_to_world` onto z = h),
//!   its fit [`tsai::fit_tsai`] (homography start, particle swarm,
//!   Levenberg-Marquardt, standard deviations, cross-validation, outliers;
//!   the solvers one by one in [`tsai::solvers`]) and its files
//!   ([`tsai::CalibrationFile`]: TOML calibration, SwisTrack XML).
//! - [`points`]: point-pair files (text, SwisTrack point lists).
//! - [`synthetic`]: point pairs from known parameters and a tilted camera to
//!   take them with, for tests and benchmarks.
//! - [`rose`]: the rose pattern: circles placed from their crossings and
//!   two or more references (on one line or not), the odometry calibrated
//!   on the way, every camera calibrated from the result.
//! - [`wind`]: the wind-direction boards (3..8 sensors, the estimator's
//!   resolution and prior term part of the board): table fitting, the
//!   estimator in floating and fixed point, the firmware export.

pub mod points;
#[deny(missing_docs)]
pub mod rose;
pub mod synthetic;
pub mod tsai;
pub mod wind;
