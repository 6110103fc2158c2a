//! Recorded runs to the numbers and figures of a paper (not built yet).
//!
//! This crate will own the polars pipeline from runs to per-run metrics,
//! per-configuration statistics with confidence intervals, multi-robot
//! expectations, plots and reports. It reads datasets through `datasets`.
