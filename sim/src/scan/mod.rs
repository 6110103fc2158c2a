//! The simulator against the tunnel's scans (thesis 2.1.7): a synthetic
//! scan of a simulated tunnel by the traversing system
//! ([`synthetic_scan`]), the filament plume's time-averaged concentration
//! in closed form ([`MeanPlume`]), the plume fitted to a scan
//! ([`fit_plume`]: the problem [`PlumeFitProblem`] apart from its solver),
//! the plume file it writes and sweeps read (`plume = { from = ... }`),
//! and a scan's wind points as a wind grid file.

mod fit;
mod fit_lm;
mod mean_field;
mod plume_file;
mod synthetic;
mod wind_map;

use datasets::{Scan, ScanMetadata, ScanPoint, ScanQuantity, ScanSource};
pub use fit::{
    FitError, FitOptions, FitParameter, FitResidual, FittedValue, PlumeFit, PlumeFitProblem,
};
pub use mean_field::MeanPlume;
pub use plume_file::{
    plume_file_text, resolve_plume_from, resolve_plume_from_at, PlumeFileError, PLUME_FORMAT,
};
pub use synthetic::{synthetic_scan, GridAxis, ScanGrid, ScanPlan};
pub use wind_map::wind_grid_text;

/// Fits the filament plume to `scan`'s odor points: checks at the start
/// that the scan can tell every free parameter, solves, and checks again
/// at the optimum (see [`PlumeFitProblem`]).
pub fn fit_plume(scan: &Scan, options: &FitOptions) -> Result<PlumeFit, FitError> {
    let problem = PlumeFitProblem::new(scan, options)?;
    let start = problem.start();
    problem.check_identifiable(&start)?;
    let optimum = fit_lm::solve(&problem, &start);
    problem.result(&optimum)
}
