//! Lab devices over serial NMEA for plumelab (not built yet).
//!
//! This crate will own the serial transport, the drivers of the camera
//! trigger box and the odor-source pump, and their emulators on
//! pseudo-terminals. Sentence framing lives in the `nmea` crate.
