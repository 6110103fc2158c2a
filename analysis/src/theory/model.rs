//! The theory's model of a run (3.3.1-3.3.2): a point robot in a straight
//! plume of constant width in laminar wind, its wind readings off by a
//! Gaussian angle, one algorithm's basic pattern repeated until the robot
//! has come the run's upwind distance.

use serde::Serialize;

use super::casting::{casting_iteration, ideal_casting_overhead};
use super::surge_cast::{ideal_surge_cast_overhead, surge_cast_iteration};
use super::surge_spiral::{ideal_surge_spiral_overhead, surge_spiral_iteration};
use super::TheoryError;

/// The algorithm whose basic pattern (Figure 3.11) the model repeats, with
/// its own parameter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "algorithm", rename_all = "kebab-case")]
pub enum TheoryAlgorithm {
    /// Casting at upwind angle beta (3.3.3).
    Casting {
        /// The upwind angle, radians.
        beta_rad: f64,
    },
    /// Surge-spiral with spiral gap d_gap (3.3.4).
    SurgeSpiral {
        /// The spiral gap, metres.
        d_gap_m: f64,
    },
    /// Surge-cast with cast distance d_cast (3.3.5).
    SurgeCast {
        /// The cast distance, metres.
        d_cast_m: f64,
    },
}

impl TheoryAlgorithm {
    /// The algorithm's name as runs record it (`casting`, `surge-spiral`, `surge-cast`).
    pub fn name(&self) -> &'static str {
        match self {
            TheoryAlgorithm::Casting { .. } => "casting",
            TheoryAlgorithm::SurgeSpiral { .. } => "surge-spiral",
            TheoryAlgorithm::SurgeCast { .. } => "surge-cast",
        }
    }
}

/// What one iteration of the basic pattern added to a run: the thesis's
/// `d_t` and `d_u` of one iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Iteration {
    /// Distance driven, metres (infinite where the robot never leaves the plume).
    pub travelled_m: f64,
    /// Distance gained towards the source, metres.
    pub upwind_m: f64,
}

/// The theory's set-up of one configuration (Table 3.2's "theory" column).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LaminarModel {
    /// The algorithm and its parameter.
    pub algorithm: TheoryAlgorithm,
    /// The plume lost distance d_lost, metres.
    pub d_lost_m: f64,
    /// The plume's width w, metres.
    pub plume_width_m: f64,
    /// The standard deviation of a wind reading's angle error, radians
    /// (eq. 3.4: sigma_a over the wind speed).
    pub sigma_rad: f64,
    /// How far upwind the robot starts from the source, metres; a run ends
    /// with the iteration that takes it there (eq. 3.17).
    pub upwind_m: f64,
}

impl LaminarModel {
    /// Table 3.2's plume width, metres.
    pub const THESIS_PLUME_WIDTH_M: f64 = 0.354;
    /// Table 3.2's plume lost distance, metres.
    pub const THESIS_D_LOST_M: f64 = 0.614;
    /// Eq. 3.4's wind angle error, radians (5.7 degrees).
    pub const THESIS_SIGMA_RAD: f64 = 0.1;
    /// Eq. 3.17's upwind distance of a run, metres.
    pub const THESIS_UPWIND_M: f64 = 14.0;

    /// The thesis's set-up (Table 3.2, eq. 3.4, eq. 3.17) for `algorithm`.
    pub fn thesis(algorithm: TheoryAlgorithm) -> Self {
        LaminarModel {
            algorithm,
            d_lost_m: Self::THESIS_D_LOST_M,
            plume_width_m: Self::THESIS_PLUME_WIDTH_M,
            sigma_rad: Self::THESIS_SIGMA_RAD,
            upwind_m: Self::THESIS_UPWIND_M,
        }
    }

    /// Checks every number's range, naming the field that is out of it.
    pub fn validate(&self) -> Result<(), TheoryError> {
        let positive = |field: &'static str, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(TheoryError::Parameter {
                    field,
                    value,
                    reason: "must be positive and finite",
                })
            }
        };
        match self.algorithm {
            TheoryAlgorithm::Casting { beta_rad } => {
                positive("beta_rad", beta_rad)?;
                if beta_rad >= std::f64::consts::FRAC_PI_2 {
                    return Err(TheoryError::Parameter {
                        field: "beta_rad",
                        value: beta_rad,
                        reason: "must be below pi / 2 (upwind)",
                    });
                }
            }
            TheoryAlgorithm::SurgeSpiral { d_gap_m } => positive("d_gap_m", d_gap_m)?,
            TheoryAlgorithm::SurgeCast { d_cast_m } => positive("d_cast_m", d_cast_m)?,
        }
        positive("d_lost_m", self.d_lost_m)?;
        positive("plume_width_m", self.plume_width_m)?;
        positive("upwind_m", self.upwind_m)?;
        if !(self.sigma_rad.is_finite() && self.sigma_rad >= 0.0) {
            return Err(TheoryError::Parameter {
                field: "sigma_rad",
                value: self.sigma_rad,
                reason: "must be zero or positive and finite",
            });
        }
        Ok(())
    }

    /// The distance overhead with an ideal wind sensor: eq. 3.5 for
    /// casting, eqs. 3.18 and 3.24 (exactly 1) for the surge algorithms.
    pub fn ideal_overhead(&self) -> f64 {
        match self.algorithm {
            TheoryAlgorithm::Casting { beta_rad } => {
                ideal_casting_overhead(beta_rad, self.d_lost_m, self.plume_width_m)
            }
            TheoryAlgorithm::SurgeSpiral { d_gap_m } => ideal_surge_spiral_overhead(d_gap_m),
            TheoryAlgorithm::SurgeCast { d_cast_m } => ideal_surge_cast_overhead(d_cast_m),
        }
    }

    /// One iteration of the basic pattern with the wind readings off by
    /// `alpha1` (the surge's, or the upwind leg's) and `alpha2` (the
    /// reacquisition's), radians; `None` where the robot loses the plume
    /// for good (eqs. 3.9, 3.27).
    ///
    /// ```
    /// use analysis::theory::{LaminarModel, TheoryAlgorithm};
    /// let m = LaminarModel::thesis(TheoryAlgorithm::Casting { beta_rad: 0.5 });
    /// let it = m.iteration(0.0, 0.0).unwrap();
    /// // With ideal readings one iteration already has eq. 3.5's ratio.
    /// assert!((it.travelled_m / it.upwind_m - m.ideal_overhead()).abs() < 1e-12);
    /// // A cross-wind reading beyond the upwind angle turns the robot away.
    /// assert!(m.iteration(0.0, 0.6).is_none());
    /// ```
    pub fn iteration(&self, alpha1: f64, alpha2: f64) -> Option<Iteration> {
        let (d_lost, w) = (self.d_lost_m, self.plume_width_m);
        match self.algorithm {
            TheoryAlgorithm::Casting { beta_rad } => {
                casting_iteration(beta_rad, d_lost, w, alpha1, alpha2)
            }
            TheoryAlgorithm::SurgeSpiral { d_gap_m } => {
                Some(surge_spiral_iteration(d_gap_m, d_lost, w, alpha1, alpha2))
            }
            TheoryAlgorithm::SurgeCast { d_cast_m } => {
                surge_cast_iteration(d_cast_m, d_lost, w, alpha1, alpha2)
            }
        }
    }

    /// Whether one iteration depends on `alpha2` only through the side it
    /// picks (surge-spiral: eq. 3.23), so that it can be computed once per
    /// `alpha1` and side.
    pub(super) fn side_only(&self) -> bool {
        matches!(self.algorithm, TheoryAlgorithm::SurgeSpiral { .. })
    }
}

/// The surge's length (eq. 3.22): across the plume and `d_lost` beyond
/// when it heads into it (`alpha1 > 0`), else `d_lost` from the edge;
/// infinite straight up the plume (`alpha1 = 0`).
pub(super) fn surge_length(d_lost: f64, w: f64, alpha1: f64) -> f64 {
    if alpha1 < 0.0 {
        d_lost
    } else {
        w / alpha1.sin() + d_lost
    }
}

/// Eq. 3.23: the reading `alpha2` puts the plume on the wrong side.
pub(super) fn wrong_side(alpha1: f64, alpha2: f64) -> bool {
    (alpha2 < alpha1 && alpha1 < 0.0) || (0.0 < alpha1 && alpha1 < alpha2)
}
