//! The robots' wind-direction boards (thesis 2.1.4): heated thermistors
//! around the robot, six in tubes 60 degrees apart on the thesis's second
//! board, four around a star-shaped obstacle on its first (2.1.4.2). A
//! calibration table is fitted from a turning recording; the board then
//! estimates the wind angle from each sample. How many sensors a board has
//! and how its estimator runs ([`EstimatorOptions`]: resolution, prior
//! term) travel with its recording and its table.
//!
//! ```
//! use calib::wind::{normalise, EstimatorOptions, WindEstimator, WindTable, TABLE_ANGLES};
//! // A made-up 4-sensor board: each sensor's share peaks when the wind blows at it.
//! let share = |i: usize, a: f64| {
//!     let lobe = |j: usize| 1.0 + 0.5 * (a - 90.0 * j as f64).to_radians().cos().max(0.0);
//!     lobe(i) / (0..4).map(lobe).sum::<f64>()
//! };
//! let angles: Vec<f64> = (0..TABLE_ANGLES).map(|k| k as f64 * 5.625).collect();
//! let mut table = WindTable {
//!     format: calib::wind::FORMAT.into(),
//!     sensors: 4,
//!     mu: angles.iter().map(|&a| (0..4).map(|i| share(i, a)).collect()).collect(),
//!     sigma: vec![vec![0.002; 4]; TABLE_ANGLES],
//!     angles_deg: angles,
//!     samples: 0,
//!     turns: 0.0,
//!     created_by: "doc".into(),
//!     estimator: EstimatorOptions::SECOND_BOARD,
//! };
//! let raw: Vec<f64> = (0..4).map(|i| 100.0 * share(i, 100.0)).collect();
//! let estimate = WindEstimator::new(&table).estimate(&normalise(&raw));
//! assert!((estimate.angle_deg - 100.0).abs() < 1.0);
//! // The first board's estimator: every 10 degrees, no prior.
//! table.estimator = EstimatorOptions::FIRST_BOARD;
//! let estimate = WindEstimator::new(&table).estimate(&normalise(&raw));
//! assert_eq!(estimate.angle_deg, 100.0);
//! ```
//!
//! - [`EstimatorOptions`], [`MIN_SENSORS`]..[`MAX_SENSORS`]: what a board
//!   is beyond its table.
//! - [`WindBoardRecording`]: the recording file (`t,s1..sN[,angle_deg]`), and
//!   [`write_wind_board_recording`] of [`BoardSample`]s; [`write_estimates`]: a
//!   recording's estimates (`t,angle_deg,confidence`).
//! - [`fit_wind_table`]: the table (64 angles, kernel-weighted mean and
//!   standard deviation per sensor), refusing recordings that cannot make
//!   one; [`WindTable`]: the versioned TOML file.
//! - [`WindEstimator`]: the board's estimator in floating point;
//!   [`FixedEstimator`] over a [`FixedTable`]: the same in the board's
//!   integer arithmetic.
//! - [`estimate_recording`] and [`evaluate`]: a whole recording, and how
//!   well a table does on one of known angles.
//! - [`to_binary`], [`to_c_header`]: the table for the firmware.

mod board;
mod estimate;
mod eval;
mod export;
mod fit;
mod fixed;
mod recording;
mod search;
mod table;

pub use board::{
    check_sensors, poor_fit, EstimatorOptions, DEFAULT_SENSORS, MAX_RESOLUTION_DEG, MAX_SENSORS,
    MIN_RESOLUTION_DEG, MIN_SENSORS, POOR_FIT, TABLE_ANGLES, TABLE_STEP_DEG,
};
pub use estimate::{Estimate, WindEstimator, FINAL_STEP_DEG, SIGMA_A_DEG};
pub use eval::{
    estimate_recording, evaluate, write_estimates, Arithmetic, EstimatedSample, EstimatesPerSecond,
    WindEvaluation,
};
pub use export::{
    binary_len, from_binary, to_binary, to_c_header, BinaryTableError, BINARY_LEN, MAGIC, VERSION,
};
pub use fit::{fit_wind_table, sample_angles, AngleSource, FitError, MIN_TURNS, SIGMA_FLOOR};
pub use fixed::{
    normalise_fixed, quantise_shares, FixedEstimate, FixedEstimator, FixedTable, BAM_PER_DEG,
    Q24_ONE, Q28_ONE,
};
pub use recording::{
    normalise, wrap_deg, write_wind_board_recording, BoardSample, RecordingError,
    WindBoardRecording,
};
pub use table::{TableError, WindTable, FORMAT};
