//! A tunnel scan's figures (thesis 2.1.7): how homogeneous the wind is
//! over the working area, and where the plume goes: its width, centre line
//! and sideways drift per metre, each with its uncertainty; and the report
//! of a scan, its maps (Figures 2.10, 2.11, 3.20) on a page.
//!
//! - [`wind_homogeneity`]: per height, the mean, sd and range (max - min)
//!   of the wind speed over a [`WorkingArea`] ([`WindHomogeneity`]).
//! - [`plume_estimates`]: per height of an odor scan, a Gaussian section
//!   `b + A exp(-(y - mu)^2 / (2 sigma^2))` fitted across the wind at each
//!   downwind row (Levenberg-Marquardt, weighted by the readings' own sds
//!   where the scan has them, the covariance scaled by the residuals), then
//!   a weighted line through the rows' centres: its slope is the drift
//!   ([`PlumeEstimate`], [`LineFit`]). The plume's width (the thesis's w)
//!   is the band above the threshold, where one is given; its spread is
//!   [`SPREAD_IN_SD`] sigma.
//! - [`write_scan_report`]: the maps, the figures and `index.html`.

mod homogeneity;
mod line;
mod lm;
mod plume;
mod profile;
mod report;

pub use homogeneity::{wind_homogeneity, WindHomogeneity};
pub use line::LineFit;
pub use plume::{
    plume_estimates, CrossSection, PlumeEstimate, PlumeOptions, SectionFit, SPREAD_IN_SD,
};
pub use report::{write_scan_report, ScanReport, ScanReportOptions, TunnelError};

use serde::Serialize;

/// A rectangle of the floor the figures are taken over, metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WorkingArea {
    /// Upwind edge.
    pub x_min_m: f64,
    /// Downwind edge.
    pub x_max_m: f64,
    /// One side.
    pub y_min_m: f64,
    /// The other.
    pub y_max_m: f64,
}

impl WorkingArea {
    /// Whether (x, y) is inside or on the edge.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        (self.x_min_m..=self.x_max_m).contains(&x) && (self.y_min_m..=self.y_max_m).contains(&y)
    }
}

/// `X_MIN,X_MAX,Y_MIN,Y_MAX` in metres, as the command line takes it.
impl std::str::FromStr for WorkingArea {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let v: Vec<f64> = s
            .split(',')
            .map(|p| p.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| format!("'{s}' is not X_MIN,X_MAX,Y_MIN,Y_MAX in metres"))?;
        match v[..] {
            [x0, x1, y0, y1] if x0 < x1 && y0 < y1 && v.iter().all(|c| c.is_finite()) => {
                Ok(WorkingArea {
                    x_min_m: x0,
                    x_max_m: x1,
                    y_min_m: y0,
                    y_max_m: y1,
                })
            }
            _ => Err(format!(
                "'{s}' is not X_MIN,X_MAX,Y_MIN,Y_MAX with X_MIN < X_MAX and Y_MIN < Y_MAX"
            )),
        }
    }
}
