//! Frames to robots for plumelab (not built yet).
//!
//! This crate will own camera input (OpenCV videoio), red/green LED blob
//! detection, pairing, image-to-world mapping through `calib`, the
//! multi-camera merge, identity tracking and live position output, writing
//! poses into `datasets` run files.
