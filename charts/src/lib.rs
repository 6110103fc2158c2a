//! plumelab's charts, drawn with plotters: each a plain description (a
//! struct of titles and numbers) that [`Figure::write`] draws into
//! `STEM.svg` and `STEM.png`, so the two files always show the same thing,
//! with the data it was drawn from in `STEM.csv`; [`svg_to_pdf`] makes the
//! PDF of a figure, its fonts embedded.
//!
//! Every figure is in one journal style: printed 8.5 cm wide (a column;
//! the arena's figures and charts of many bars a page, 17.8 cm) its text
//! is 7 to 8 pt, the grid
//! has major lines only, category names wrap onto lines below the axis
//! where they fit, the colours are the Okabe-Ito palette, safe with every
//! common colour-vision deficiency, and the one font is DejaVu Sans.
//!
//! The principal types:
//! - [`Figure`]: the one `write` every chart has; [`FigureError`] when a
//!   description has nothing to draw or plotters fails ([`DrawError`]);
//!   [`FigureFormat`]: SVG, PNG or PDF;
//! - [`LineChart`] (of [`Series`]), [`BarChart`] (with interval whiskers
//!   and each run's value as a dot),
//!   [`ScatterChart`] (points and segments), [`BoxPlot`] (of given
//!   [`BoxSummary`]s), [`HistogramChart`] (bins counted by [`Histogram`]);
//! - [`SweepChart`] (a parameter sweep on a numeric axis) and
//!   [`CategoryPanelChart`] (configurations grouped by a category, d_o and
//!   the success rate in one panel with group means), each drawing a
//!   [`ConfigurationResult`] per configuration;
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
//!     dots: vec![],
//!     y_range: Some((0.0, 1.0)),
//! };
//! let files = chart.write(&dir.path().join("rate"))?;
//! let [svg, png, csv] = ["svg", "png", "csv"].map(|e| dir.path().join(format!("rate.{e}")));
//! assert_eq!(files, [svg.clone(), png, csv.clone()]);
//! assert!(std::fs::read_to_string(&svg)?.contains("success rate"));
//! assert_eq!(
//!     std::fs::read_to_string(&csv)?,
//!     "bar,height,whisker_low,whisker_high,dot\nA,0.9,0.7,0.97,\nB,0.4,,,\n"
//! );
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]

mod bar;
mod box_plot;
mod category_panel;
mod data;
mod distribution;
mod figure;
mod floor;
mod floor_plan;
mod histogram;
mod line;
mod pdf;
mod scan_map;
mod scatter;
mod style;
mod sweep;
mod team_arrows;
mod trajectory;

pub use bar::BarChart;
pub use box_plot::{BoxPlot, BoxSummary};
pub use category_panel::{CategoryGroup, CategoryPanelChart};
pub use distribution::{DistributionChart, DistributionGroup};
pub use figure::{figure_file, DrawError, Figure, FigureError, FigureFormat};
pub use floor::FloorObstacle;
pub use floor_plan::FloorPlan;
pub use histogram::{Histogram, HistogramChart};
pub use line::{LineChart, Series};
pub use pdf::svg_to_pdf;
pub use scan_map::ScanMap;
pub use scatter::ScatterChart;
pub use sweep::{ConfigurationResult, MeanInterval, SweepChart, SweepPoint, SweepSeries};
pub use team_arrows::{TeamArrow, TeamArrowChart, TeamArrowGroup};
pub use trajectory::{Shading, TrajectoryChart};
