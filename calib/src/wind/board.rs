//! What a board is, beyond its table: how many sensors it has and how its
//! estimator runs. The thesis built two (2.1.4, 2.1.4.2): the first had 4
//! thermistors around a star-shaped obstacle and ran the estimator in
//! floating point on the robot's main CPU at a 10 degree resolution,
//! without the prior term; the second has 6 thermistors in tubes and runs
//! it in fixed point on its own microcontroller down to 0.7 degrees, with
//! the prior sigma_A = 16 degrees.

use serde::{Deserialize, Serialize};

/// Table angles over the circle (the thesis's 64).
pub const TABLE_ANGLES: usize = 64;
/// Spacing of the table angles, degrees.
pub const TABLE_STEP_DEG: f64 = 360.0 / TABLE_ANGLES as f64;

/// A best sensor term above this (a chi-square of 5 degrees of freedom,
/// the second board's, exceeds it with probability ~1e-4) sends the
/// estimator round the circle; [`poor_fit`] for other boards.
pub const POOR_FIT: f64 = 25.0;

/// Fewest sensors a board may have: the shares of n sensors hold n - 1
/// independent values, and one value over the circle takes each level at
/// two angles (at least), so it cannot tell them apart.
pub const MIN_SENSORS: usize = 3;
/// Most sensors a board may have (the recording's and table's limit, and
/// the firmware's arrays).
pub const MAX_SENSORS: usize = 8;
/// The sensors of the thesis's second board, and of files that do not say.
pub const DEFAULT_SENSORS: usize = 6;

/// Finest resolution the estimator accepts, degrees (its binary angles
/// still hold 8 units a step).
pub const MIN_RESOLUTION_DEG: f64 = 0.05;
/// Coarsest resolution the estimator accepts, degrees.
pub const MAX_RESOLUTION_DEG: f64 = 90.0;

/// How a board's estimator runs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EstimatorOptions {
    /// The resolution of the search, degrees. Finer than the table's
    /// spacing (5.625 degrees): successive approximation down to the
    /// largest step 360/2^k not coarser than this, then a parabola between
    /// the last three costs (the second board's 0.7 asks for steps of
    /// 0.3515625). As coarse or coarser: every angle of a lattice of
    /// 360/n degrees, n the fewest steps not coarser than this, is
    /// evaluated and the best taken, as the first board's main CPU did at
    /// 10 degrees (36 evaluations).
    pub resolution_deg: f64,
    /// Whether the cost holds the prior term (a_prev - a)^2 / sigma_A^2
    /// and the search looks only within +-45 degrees of the previous
    /// estimate; without, every sample is estimated on its own over the
    /// whole circle.
    pub prior: bool,
}

impl Default for EstimatorOptions {
    fn default() -> Self {
        Self::SECOND_BOARD
    }
}

impl EstimatorOptions {
    /// The thesis's second (6-sensor) board: 0.7 degrees, with the prior.
    pub const SECOND_BOARD: Self = EstimatorOptions {
        resolution_deg: 0.7,
        prior: true,
    };
    /// The thesis's first (4-sensor) board: 10 degrees, no prior term.
    pub const FIRST_BOARD: Self = EstimatorOptions {
        resolution_deg: 10.0,
        prior: false,
    };

    /// True for the second board's estimator (what files that do not say hold).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// Checks the options; the error says which and what is allowed.
    pub fn validate(&self) -> Result<(), String> {
        let r = self.resolution_deg;
        if !(r.is_finite() && (MIN_RESOLUTION_DEG..=MAX_RESOLUTION_DEG).contains(&r)) {
            return Err(format!(
                "resolution_deg is {r}: it must be within {MIN_RESOLUTION_DEG}..{MAX_RESOLUTION_DEG} degrees"
            ));
        }
        Ok(())
    }

    /// True when the search evaluates a whole lattice (a resolution at
    /// least the table's spacing) rather than refining successively.
    pub fn exhaustive(&self) -> bool {
        self.resolution_deg >= TABLE_STEP_DEG
    }

    /// Search units per circle: the lattice every estimate lies on (before
    /// the fine search's final parabola).
    pub fn units_per_circle(&self) -> u32 {
        let wanted = 360.0 / self.resolution_deg;
        if self.exhaustive() {
            // A hair of slack so that 10 degrees is 36 steps, not 37.
            (wanted - 1e-9).ceil().max(1.0) as u32
        } else {
            // Table angles must stay on the lattice: a power of two from 64.
            let mut n = TABLE_ANGLES as u32;
            while 360.0 / (n as f64) > self.resolution_deg {
                n *= 2;
            }
            n
        }
    }

    /// One search unit, degrees.
    pub fn step_deg(&self) -> f64 {
        360.0 / self.units_per_circle() as f64
    }
}

/// Checks a board's sensor count; the error says what is allowed.
pub fn check_sensors(sensors: usize) -> Result<(), String> {
    if (MIN_SENSORS..=MAX_SENSORS).contains(&sensors) {
        Ok(())
    } else {
        Err(format!(
            "{sensors} sensors: a board has {MIN_SENSORS}..{MAX_SENSORS} (the thesis's boards 4 and 6)"
        ))
    }
}

/// The largest cost of the sensor terms that still counts as a fit, for
/// `terms` terms (sensors - 1): beyond, the estimator searches the whole
/// circle. A chi-square of 5 degrees of freedom exceeds 25 with
/// probability about 1e-4; its 1e-4 tail grows by about 2 per degree of
/// freedom nearby (21.1 at 3, 27.9 at 6, 29.9 at 7).
pub fn poor_fit(terms: usize) -> f64 {
    POOR_FIT + 2.0 * (terms as f64 - 5.0)
}
