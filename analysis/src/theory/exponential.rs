//! Q_N in closed form (3.5.1.1): the team of N robots without
//! collaboration, its result the first to arrive, when one robot's
//! distance overhead Q_1 is exponential.

use serde::Serialize;

/// An exponential distribution of the distance overhead from `location`
/// on (the straight path's 1 for a d_o; 0 for the thesis's "exponentially
/// distributed with mean 1 / lambda"): `P(q > x) = exp(-rate (x -
/// location))`.
///
/// ```
/// use analysis::theory::ExponentialOverhead;
/// let q1 = ExponentialOverhead { location: 1.0, rate: 2.0 };
/// // Five robots: still exponential, five times the rate (3.5.1.1).
/// let q5 = q1.team(5);
/// assert_eq!(q5.rate, 10.0);
/// assert!((q5.mean() - 1.1).abs() < 1e-12);
/// assert!((q5.survival(1.3) - q1.survival(1.3).powi(5)).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ExponentialOverhead {
    /// Where the distribution starts.
    pub location: f64,
    /// Its rate lambda (1 / the mean beyond `location`).
    pub rate: f64,
}

impl ExponentialOverhead {
    /// The maximum-likelihood fit to `values` from a known `location`:
    /// rate = 1 / (mean - location); `None` without values, or if they are
    /// not all beyond `location`.
    pub fn fit(values: &[f64], location: f64) -> Option<Self> {
        if values.is_empty() || values.iter().any(|v| !v.is_finite() || *v < location) {
            return None;
        }
        let excess = values.iter().map(|v| v - location).sum::<f64>() / values.len() as f64;
        (excess > 0.0).then(|| ExponentialOverhead {
            location,
            rate: 1.0 / excess,
        })
    }

    /// Q_N of a team of `n` robots: the minimum of `n` independent draws,
    /// exponential with `n` times the rate.
    pub fn team(&self, n: u32) -> Self {
        ExponentialOverhead {
            location: self.location,
            rate: self.rate * n as f64,
        }
    }

    /// The mean, `location + 1 / rate`.
    pub fn mean(&self) -> f64 {
        self.location + 1.0 / self.rate
    }

    /// The density at `q`.
    pub fn density(&self, q: f64) -> f64 {
        if q < self.location {
            0.0
        } else {
            self.rate * (-self.rate * (q - self.location)).exp()
        }
    }

    /// `P(q' > q)`.
    pub fn survival(&self, q: f64) -> f64 {
        if q < self.location {
            1.0
        } else {
            (-self.rate * (q - self.location)).exp()
        }
    }

    /// The `p`-quantile, 0 <= p < 1.
    pub fn quantile(&self, p: f64) -> f64 {
        self.location - (1.0 - p).ln() / self.rate
    }
}
