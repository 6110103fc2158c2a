pub mod datasets;
pub mod demo;
