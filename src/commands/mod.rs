pub mod analyze;
pub mod calib;
pub mod datasets;
pub mod demo;
pub mod devices;
pub mod rose;
pub mod sim;
pub mod wind;
