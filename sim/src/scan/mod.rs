//! The simulator against the tunnel's scans (thesis 2.1.7): a synthetic
//! scan of a simulated tunnel by the traversing system
//! ([`synthetic_scan`]), the filament plume's time-averaged concentration
//! in closed form ([`MeanPlume`]), the plume fitted to a scan
//! ([`fit_plume`]: the problem [`PlumeFitProblem`] apart from its solver),
//! the plume file it writes and sweeps read (`plume = { from = ... }`),
//! and a scan's wind points as a wind grid file.

mod board;
mod fit;
mod fit_lm;
mod mean_field;
mod plume_file;
mod synthetic;
mod wind_map;

pub use board::{ScanBoard, SENSOR_RECOVERY_KEY, SENSOR_RISE_KEY, SETTLE_KEY};
use datasets::{Scan, ScanMetadata, ScanPoint, ScanQuantity, ScanSource};
pub use fit::{
    FitError, FitOptions, FitParameter, FitResidual, FittedValue, PlumeFit, PlumeFitProblem,
};
pub use mean_field::MeanPlume;
pub use plume_file::{
    plume_file_text, resolve_plume_from, resolve_plume_from_at, PlumeFileError, PLUME_FORMAT,
};
pub use synthetic::{synthetic_scan, synthetic_scan_along, GridAxis, ScanGrid, ScanPlan};
pub use wind_map::{wind_grid_text, wind_layer_height, WindMapLayer};

/// Fits the filament plume to `scan`'s odor points: checks at the start
/// that the scan can tell every free parameter, solves, and checks again
/// at the optimum (see [`PlumeFitProblem`]).
/// With the scan's odor board, the fit is repeated with the board's
/// rectification taken at each optimum until the free parameters move by
/// less than a thousandth (at most [`RECTIFICATION_ROUNDS`] times).
pub fn fit_plume(scan: &Scan, options: &FitOptions) -> Result<PlumeFit, FitError> {
    let mut problem = PlumeFitProblem::new(scan, options)?;
    let start = problem.start();
    problem.check_identifiable(&start)?;
    let mut optimum = fit_lm::solve(&problem, &start);
    for _ in 0..RECTIFICATION_ROUNDS {
        if !problem.rectify_at(&optimum) {
            break;
        }
        let next = fit_lm::solve(&problem, &optimum);
        let moved = next
            .iter()
            .zip(&optimum)
            .map(|(a, b)| (a - b).abs() / b.abs().max(1e-3))
            .fold(0.0, f64::max);
        optimum = next;
        if moved < 1e-3 {
            break;
        }
    }
    problem.result(&optimum)
}

/// How many times the fit at most retakes the board's rectification.
pub const RECTIFICATION_ROUNDS: usize = 4;
