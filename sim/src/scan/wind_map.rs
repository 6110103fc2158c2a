//! A scan's wind points as the simulator's wind field: the measured map at
//! one height written as a wind grid file (`wind.field = { from = "..." }`).
//! The simulator's wind is the air at the robots' sensors, one plane: of a
//! scan with wind at several heights, one layer is taken, never a mixture.

use std::path::Path;

use super::{Scan, ScanQuantity};
use crate::wind_grid::{GridError, WindGrid};

/// A scan's wind layer as a wind grid file.
#[derive(Debug, Clone, PartialEq)]
pub struct WindMapLayer {
    /// The grid file's text.
    pub text: String,
    /// The height of the layer it holds, metres.
    pub height_m: f64,
    /// Every height the scan has wind speeds at, ascending.
    pub heights_m: Vec<f64>,
}

/// The height of `scan`'s wind-speed layer nearest `height_m`, `None`
/// without wind points.
pub fn wind_layer_height(scan: &Scan, height_m: f64) -> Option<f64> {
    scan.heights(ScanQuantity::WindSpeed)
        .into_iter()
        .min_by(|a, b| (a - height_m).abs().total_cmp(&(b - height_m).abs()))
}

/// The grid file of `scan`'s wind points at the height nearest `height_m`
/// (the plume's, the robots' sensors'), `None` without any: at each point
/// its speed, along its direction where the scan measured one at that
/// point and height (a hot wire gives the speed only: along +x, the
/// tunnel's axis), checked by reading it back as the simulator will (a
/// regular grid, each node once).
pub fn wind_grid_text(
    scan: &Scan,
    height_m: f64,
    comment: &str,
) -> Option<Result<WindMapLayer, GridError>> {
    let z = wind_layer_height(scan, height_m)?;
    let directions = scan.layer(ScanQuantity::WindDirection, z);
    let nodes: Vec<[f64; 4]> = scan
        .layer(ScanQuantity::WindSpeed, z)
        .into_iter()
        .map(|p| {
            let theta = directions
                .iter()
                .find(|d| (d.x_m - p.x_m).abs() < 1e-6 && (d.y_m - p.y_m).abs() < 1e-6)
                .map_or(0.0, |d| d.value);
            [p.x_m, p.y_m, p.value * theta.cos(), p.value * theta.sin()]
        })
        .collect();
    let text = WindGrid::csv_of(comment, &nodes);
    Some(
        WindGrid::parse(&text, Path::new("wind grid of the scan"), None).map(|_| WindMapLayer {
            text,
            height_m: z,
            heights_m: scan.heights(ScanQuantity::WindSpeed),
        }),
    )
}
