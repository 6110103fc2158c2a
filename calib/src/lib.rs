//! Camera and wind-sensor calibration for plumelab (not built yet).
//!
//! This crate will own the Tsai camera model and its fitting, rose-pattern
//! reconstruction, joint multi-camera calibration and wind-sensor
//! calibration (see the crate README). It depends on no other plumelab crate.
