pub mod analyze;
mod args;
pub mod calib;
pub mod datasets;
pub mod demo;
pub mod devices;
pub mod experiment;
pub mod sim;
pub mod track;
