//! The thesis's theory beside the data: the laminar-flow performance of
//! casting, surge-spiral and surge-cast (3.3) and the closed-form Q_N of
//! teams (3.5.1.1).
//!
//! The principal types:
//! - [`LaminarModel`]: one configuration in the theory's straight plume
//!   ([`TheoryAlgorithm`], d_lost, plume width, the wind angle error,
//!   the upwind distance), with [`LaminarModel::ideal_overhead`] (eq. 3.5
//!   for casting, [`ideal_casting_overhead`]; eqs. 3.18 and 3.24 for the
//!   surge algorithms), one noisy [`Iteration`] (eqs. 3.7-3.11,
//!   3.19-3.23, 3.25-3.30) and [`LaminarModel::distribution`]: the
//!   [`OverheadDistribution`] of whole runs (Figures 3.13-3.17) computed on
//!   a [`Grid`] ([`Grid::THESIS`]: the thesis's lattice);
//! - [`ExponentialOverhead`]: an exponential Q_1 and its team's Q_N.
//!
//! The equations are the thesis's as printed, but for two of surge-cast's,
//! which contradict its own ideal case (eq. 3.24): eq. 3.29 without its
//! term `d_lost cos(alpha1)` (the surge's last `d_lost` counted twice),
//! and eq. 3.30's wrong-side cast counted out and back (`2 d_cast`). The
//! distribution's lattice is indexed by d_u and d_t - d_u (the same lattice
//! points as the thesis's (d_t, d_u)), an iteration's point shared among
//! its four nearest lattice points.
//!
//! ```
//! use analysis::theory::{ideal_casting_overhead, Grid, LaminarModel, TheoryAlgorithm};
//!
//! // Eq. 3.5 at the thesis's f = d_lost / w = 1.734.
//! let at = |deg: f64| ideal_casting_overhead(deg.to_radians(), 0.614, 0.354);
//! assert!((at(10.0) - 1.056).abs() < 5e-4 && (at(30.0) - 1.423).abs() < 5e-4);
//!
//! // Surge-cast with the thesis's noisy sensor: worse than ideal (eq. 3.24's 1).
//! let model = LaminarModel::thesis(TheoryAlgorithm::SurgeCast { d_cast_m: 0.27 });
//! let d = model.distribution(&Grid::REPORT)?;
//! assert!(d.mean.unwrap() > model.ideal_overhead());
//! assert!(d.success > 0.5 && d.success < 1.0);
//! # Ok::<(), analysis::theory::TheoryError>(())
//! ```

mod casting;
mod distribution;
mod exponential;
mod grid;
mod model;
mod surge_cast;
mod surge_spiral;

pub use casting::ideal_casting_overhead;
pub use distribution::OverheadDistribution;
pub use exponential::ExponentialOverhead;
pub use grid::Grid;
pub use model::{Iteration, LaminarModel, TheoryAlgorithm};
pub use surge_cast::ideal_surge_cast_overhead;
pub use surge_spiral::{ideal_surge_spiral_overhead, spiral_reacquisition, SpiralReacquisition};

use model::{surge_length, wrong_side};

/// A model or grid that cannot be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TheoryError {
    /// A number out of its range.
    #[error("{field} = {value}: {reason}")]
    Parameter {
        /// The field, as [`LaminarModel`] or [`Grid`] names it.
        field: &'static str,
        /// Its value.
        value: f64,
        /// Its range.
        reason: &'static str,
    },
}
