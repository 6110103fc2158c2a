//! The problem of one cross-wind profile: odor readings across the tunnel
//! at one distance downwind, and the Gaussian plume section
//! `c(y) = b + A exp(-(y - mu)^2 / (2 sigma^2))` that fits them by
//! weighted least squares. The solver is apart ([`super::lm`]).

/// Parameters in the order the solver sees them.
pub(super) const BASELINE: usize = 0;
pub(super) const AMPLITUDE: usize = 1;
pub(super) const CENTRE: usize = 2;
pub(super) const SIGMA: usize = 3;

/// How many parameters the profile has.
pub(super) const PARAMETERS: usize = 4;

/// Readings across the tunnel and their weights.
pub(super) struct CrossWindProblem {
    /// Across the tunnel, metres.
    pub ys: Vec<f64>,
    /// The readings' means.
    pub values: Vec<f64>,
    /// Square roots of the readings' relative weights (n / sd^2 of each
    /// mean where every reading has them, else 1).
    pub root_weights: Vec<f64>,
}

impl CrossWindProblem {
    /// The profile's value at `y`.
    pub fn model(p: &[f64], y: f64) -> f64 {
        p[BASELINE] + p[AMPLITUDE] * Self::shape(p, y)
    }

    fn shape(p: &[f64], y: f64) -> f64 {
        let d = (y - p[CENTRE]) / p[SIGMA];
        (-0.5 * d * d).exp()
    }

    /// Weighted residuals, reading minus model.
    pub fn residuals(&self, p: &[f64]) -> Vec<f64> {
        self.ys
            .iter()
            .zip(&self.values)
            .zip(&self.root_weights)
            .map(|((&y, &v), &w)| w * (v - Self::model(p, y)))
            .collect()
    }

    /// The residuals' derivatives, a row per reading (row-major, m x 4).
    pub fn jacobian(&self, p: &[f64]) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.ys.len() * PARAMETERS);
        for (&y, &w) in self.ys.iter().zip(&self.root_weights) {
            let e = Self::shape(p, y);
            let (a, mu, s) = (p[AMPLITUDE], p[CENTRE], p[SIGMA]);
            let d = y - mu;
            out.extend([
                -w,
                -w * e,
                -w * a * e * d / (s * s),
                -w * a * e * d * d / (s * s * s),
            ]);
        }
        out
    }

    /// A start from the readings' moments: the lowest reading as the
    /// baseline, the excess's centroid and spread, no narrower than the
    /// readings' spacing.
    pub fn start(&self) -> [f64; PARAMETERS] {
        let base = self.values.iter().copied().fold(f64::INFINITY, f64::min);
        let peak = self
            .values
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        let excess: Vec<f64> = self.values.iter().map(|v| v - base).collect();
        let total: f64 = excess.iter().sum();
        let (lo, hi) = self
            .ys
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &y| {
                (l.min(y), h.max(y))
            });
        let spacing = (hi - lo) / (self.ys.len().max(2) - 1) as f64;
        if total <= 0.0 {
            return [base, 0.0, (lo + hi) / 2.0, (hi - lo).max(spacing) / 4.0];
        }
        let centre = self.ys.iter().zip(&excess).map(|(y, e)| y * e).sum::<f64>() / total;
        let var = self
            .ys
            .iter()
            .zip(&excess)
            .map(|(y, e)| (y - centre).powi(2) * e)
            .sum::<f64>()
            / total;
        [base, peak - base, centre, var.sqrt().max(spacing)]
    }
}
