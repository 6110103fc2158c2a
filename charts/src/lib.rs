//! plumelab's charts, drawn with plotters: each a plain description (a
//! struct of titles and numbers) that [`Figure::write`] draws into
//! `STEM.svg` and `STEM.png`, so the two files always show the same thing.
//!
//! The principal types:
//! - [`Figure`]: the one `write` every chart has; [`FigureError`] when a
//!   description has nothing to draw or plotters fails ([`DrawError`]);
//! - [`LineChart`] (of [`Series`]), [`BarChart`] (with interval whiskers),
//!   [`ScatterChart`] (points and segments), [`BoxPlot`] (of given
//!   [`BoxSummary`]s), [`HistogramChart`] (bins counted by [`Histogram`]);
//! - [`TrajectoryChart`] (robot paths over the arena) and [`FloorPlan`]
//!   (paths, outlines and marks over a floor): both on one floor frame, the
//!   floor to scale with its walls.
//!
//! What the numbers mean is the caller's: the charts only draw.
//!
//! ```
//! use charts::{BarChart, Figure};
//!
//! let dir = tempfile::tempdir()?;
//! let chart = BarChart {
//!     title: "success rate".into(),
//!     y_label: "rate".into(),
//!     bars: vec![("A".into(), 0.9), ("B".into(), 0.4)],
//!     whiskers: vec![(0.7, 0.97), (f64::NAN, f64::NAN)],
//!     y_range: Some((0.0, 1.0)),
//! };
//! let files = chart.write(&dir.path().join("rate"))?;
//! assert_eq!(files, [dir.path().join("rate.svg"), dir.path().join("rate.png")]);
//! let svg = std::fs::read_to_string(&files[0])?;
//! assert!(svg.starts_with("<svg") && svg.contains("success rate"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]

mod bar;
mod box_plot;
mod distribution;
mod figure;
mod floor;
mod floor_plan;
mod histogram;
mod line;
mod scan_map;
mod scatter;
mod style;
mod sweep;
mod team_arrows;
mod trajectory;

pub use bar::BarChart;
pub use box_plot::{BoxPlot, BoxSummary};
pub use distribution::{DistributionChart, DistributionGroup};
pub use figure::{DrawError, Figure, FigureError};
pub use floor_plan::FloorPlan;
pub use histogram::{Histogram, HistogramChart};
pub use line::{LineChart, Series};
pub use scan_map::ScanMap;
pub use scatter::ScatterChart;
pub use floor::FloorObstacle;
pub use sweep::{MeanInterval, SweepChart, SweepPoint, SweepSeries};
pub use team_arrows::{TeamArrow, TeamArrowChart, TeamArrowGroup};
pub use trajectory::{Shading, TrajectoryChart};
