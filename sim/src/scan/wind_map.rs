//! A scan's wind points as the simulator's wind field: the measured map
//! written as a wind grid file (`wind.field = { from = "..." }`).

use std::path::Path;

use super::{Scan, ScanQuantity};
use crate::wind_grid::{GridError, WindGrid};

/// The grid file of `scan`'s wind points, `None` without any: at each
/// point its speed, along its direction where the scan measured one (a
/// hot wire gives the speed only: along +x, the tunnel's axis), checked by
/// reading it back as the simulator will (a regular grid, each node once).
pub fn wind_grid_text(scan: &Scan, comment: &str) -> Option<Result<String, GridError>> {
    let directions: Vec<_> = scan.points_of(ScanQuantity::WindDirection).collect();
    let nodes: Vec<[f64; 4]> = scan
        .points_of(ScanQuantity::WindSpeed)
        .map(|p| {
            let theta = directions
                .iter()
                .find(|d| (d.x_m - p.x_m).abs() < 1e-6 && (d.y_m - p.y_m).abs() < 1e-6)
                .map_or(0.0, |d| d.value);
            [p.x_m, p.y_m, p.value * theta.cos(), p.value * theta.sin()]
        })
        .collect();
    if nodes.is_empty() {
        return None;
    }
    let text = WindGrid::csv_of(comment, &nodes);
    Some(WindGrid::parse(&text, Path::new("wind grid of the scan"), None).map(|_| text))
}
