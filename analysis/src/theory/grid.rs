//! The lattice the noisy-sensor distributions are computed on (3.3.3.2,
//! "Implementation Issues").

use serde::Serialize;

use super::TheoryError;

/// The discretisation of the wind angle errors and of the (d_t, d_u)
/// space: fixed particles on a regular grid, as the thesis computed it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Grid {
    /// Step between the wind angle errors alpha_1, alpha_2 considered, radians.
    pub angle_step_rad: f64,
    /// The errors are cut off beyond plus and minus this, radians.
    pub angle_cutoff_rad: f64,
    /// The (d_t, d_u) lattice's spacing in each direction, metres.
    pub cell_m: f64,
    /// The lattice's size in each direction, metres; a farther iteration
    /// counts as one to (extent, extent) (a d_t / d_u of about 1).
    pub extent_m: f64,
}

impl Grid {
    /// The thesis's: 0.02 degrees, cut off at 25 degrees, 1 cm over a 30
    /// m by 30 m square.
    pub const THESIS: Grid = Grid {
        angle_step_rad: 0.02 * std::f64::consts::PI / 180.0,
        angle_cutoff_rad: 25.0 * std::f64::consts::PI / 180.0,
        cell_m: 0.01,
        extent_m: 30.0,
    };

    /// The report's: the thesis's cut-off and square, 0.1 degrees and 5 cm,
    /// some hundred times faster; the means agree with [`Grid::THESIS`]'s
    /// to a few thousandths (tested).
    pub const REPORT: Grid = Grid {
        angle_step_rad: 0.1 * std::f64::consts::PI / 180.0,
        angle_cutoff_rad: 25.0 * std::f64::consts::PI / 180.0,
        cell_m: 0.05,
        extent_m: 30.0,
    };

    /// Checks the grid's numbers, naming the field out of range.
    pub fn validate(&self) -> Result<(), TheoryError> {
        let check = |field, value: f64, ok: bool| {
            if ok && value.is_finite() {
                Ok(())
            } else {
                Err(TheoryError::Parameter {
                    field,
                    value,
                    reason: "out of range",
                })
            }
        };
        check(
            "angle_step_rad",
            self.angle_step_rad,
            self.angle_step_rad > 0.0 && self.angle_step_rad <= self.angle_cutoff_rad,
        )?;
        check(
            "angle_cutoff_rad",
            self.angle_cutoff_rad,
            self.angle_cutoff_rad > 0.0 && self.angle_cutoff_rad < 1.5,
        )?;
        check("cell_m", self.cell_m, self.cell_m > 0.0)?;
        check(
            "extent_m",
            self.extent_m,
            self.extent_m > 2.0 * self.cell_m && self.extent_m / self.cell_m < 1e6,
        )
    }

    /// The angle errors and their probabilities: N(0, sigma^2) on the
    /// grid, cut off and normalised; a single error of 0 for `sigma = 0`.
    pub(super) fn angles(&self, sigma_rad: f64) -> Vec<(f64, f64)> {
        if sigma_rad == 0.0 {
            return vec![(0.0, 1.0)];
        }
        let k = (self.angle_cutoff_rad / self.angle_step_rad).floor() as i64;
        let mut angles: Vec<(f64, f64)> = (-k..=k)
            .map(|i| {
                let a = i as f64 * self.angle_step_rad;
                (a, (-0.5 * (a / sigma_rad).powi(2)).exp())
            })
            .collect();
        let total: f64 = angles.iter().map(|a| a.1).sum();
        for a in &mut angles {
            a.1 /= total;
        }
        angles
    }
}
