//! The board's direction estimator in floating point (thesis 2.1.4, eq. 2.2
//! with its squares restored): minimise over the angle a
//!
//! `L(a) = (a - a_prev)^2 / sigma_A^2 + sum_{i=1..n-1} (q_i - mu_i(a))^2 / sigma_i(a)^2`
//!
//! with sigma_A = 16 degrees, the table linearly interpolated, n the
//! board's sensors (the last share is redundant: the shares sum to 1).
//! The table's [`EstimatorOptions`] say whether the prior term is there
//! and how fine the search goes. The second board's search
//! (in [`super::search`], shared with the fixed-point estimator) looks
//! within a_prev +- 45 degrees by successive approximation, the best of
//! centre and centre +- h with h halved from 22.5 degrees until the
//! estimate is resolved to 0.7 degrees, then places the minimum between
//! grid points with a parabola; the first sample, and any sample whose best
//! sensor term is poor (the wind turned faster than the prior allows), get
//! a full-circle search. Without the prior term every sample gets a
//! full-circle search; at a resolution at least the table's spacing the
//! whole lattice is evaluated (see [`super::search`]). The confidence is L
//! at the estimate: small is good.

use super::board::poor_fit;
#[cfg(doc)]
use super::board::EstimatorOptions;
use super::recording::wrap_deg;
use super::search::{search, Grid, Landscape};
use super::table::WindTable;

/// The prior's standard deviation on the change between samples, degrees.
pub const SIGMA_A_DEG: f64 = 16.0;
/// The last step of the second board's refinement (one search unit, 1/1024
/// of the circle); [`EstimatorOptions::step_deg`] in general.
pub const FINAL_STEP_DEG: f64 = 360.0 / 1024.0;

/// One estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// The wind angle, degrees in [0, 360).
    pub angle_deg: f64,
    /// L at the estimate: small is a confident estimate.
    pub confidence: f64,
}

/// The estimator running over a sequence of samples, as the board does.
#[derive(Debug, Clone)]
pub struct WindEstimator<'a> {
    table: &'a WindTable,
    grid: Grid,
    step_deg: f64,
    poor_fit: f64,
    previous: Option<f64>,
}

impl<'a> WindEstimator<'a> {
    /// An estimator that has seen no sample yet, run as the table's
    /// options say.
    pub fn new(table: &'a WindTable) -> Self {
        WindEstimator {
            table,
            grid: Grid::new(&table.estimator),
            step_deg: table.estimator.step_deg(),
            poor_fit: poor_fit(table.sensors - 1),
            previous: None,
        }
    }

    /// The angle the next sample's search starts from (`None`: round the
    /// whole circle), as after an estimate of `previous`.
    pub fn set_previous(&mut self, previous: Option<f64>) {
        self.previous = previous;
    }

    /// The sensor term of L at `a`: how well the normalised sample `q`
    /// matches the table there (sensors 1..n-1; q_n is redundant).
    pub fn sensor_term(&self, q: &[f64], a: f64) -> f64 {
        (0..self.table.sensors - 1)
            .map(|i| {
                let (mu, sigma) = self.table.at_sensor(a, i);
                ((q[i] - mu) / sigma).powi(2)
            })
            .sum()
    }

    /// Estimates the wind angle of normalised sample `q` (shares summing
    /// to 1, one per sensor of the table's board), given the samples
    /// before it.
    pub fn estimate(&mut self, q: &[f64]) -> Estimate {
        let (angle, confidence) = search(
            &FloatLandscape { estimator: self, q },
            &self.grid,
            self.previous,
        );
        self.previous = Some(angle);
        Estimate {
            angle_deg: angle,
            confidence,
        }
    }
}

/// One sample's cost in floating point.
struct FloatLandscape<'e, 't> {
    estimator: &'e WindEstimator<'t>,
    q: &'e [f64],
}

impl Landscape for FloatLandscape<'_, '_> {
    type Angle = f64;
    type Cost = f64;

    fn zero(&self) -> f64 {
        0.0
    }

    fn moved(&self, a: f64, units: i32) -> f64 {
        a + units as f64 * self.estimator.step_deg
    }

    fn cost(&self, a: f64, prior: Option<f64>) -> f64 {
        let p = prior.map_or(0.0, |p| (wrap_deg(a - p) / SIGMA_A_DEG).powi(2));
        p + self.estimator.sensor_term(self.q, a)
    }

    fn poor(&self, a: f64) -> bool {
        self.estimator.sensor_term(self.q, a) > self.estimator.poor_fit
    }

    fn vertex(&self, centre: f64, left: f64, at: f64, right: f64) -> f64 {
        let curvature = left - 2.0 * at + right;
        let offset = if curvature > 0.0 {
            ((left - right) / (2.0 * curvature)).clamp(-1.0, 1.0)
        } else {
            0.0
        };
        (centre + offset * self.estimator.step_deg).rem_euclid(360.0)
    }
}
