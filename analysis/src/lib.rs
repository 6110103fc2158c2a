//! Recorded runs to the numbers and figures of a paper.
//!
//! Built so far: [`figures`], the charts every command draws (SVG and PNG
//! from one description). The metrics, intervals and report of the open
//! analysis issue will live beside it.
//!
//! ```
//! use analysis::figures::{LineChart, Series};
//! let dir = tempfile::tempdir().unwrap();
//! let chart = LineChart {
//!     title: "odor".into(),
//!     x_label: "time [s]".into(),
//!     y_label: "concentration".into(),
//!     series: vec![Series { name: "robot 0".into(), points: vec![(0.0, 1.0), (1.0, 3.0)] }],
//!     horizontal_line: Some(("threshold".into(), 2.0)),
//!     log_y: false,
//! };
//! let files = chart.write(&dir.path().join("odor")).unwrap();
//! assert_eq!(files.len(), 2); // odor.svg, odor.png
//! ```

pub mod figures;
