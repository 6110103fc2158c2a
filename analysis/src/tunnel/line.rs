//! A weighted straight line through estimates that each carry their sd:
//! the plume's centre line (its slope the drift) and its width along the
//! tunnel.

use serde::Serialize;

/// `value(x) = at_reference + slope (x - reference_x_m)`, fitted by
/// weighted least squares (weights 1 / sd^2), each coefficient with its sd.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LineFit {
    /// Where `at_reference` is taken, metres along the tunnel (the source's x).
    pub reference_x_m: f64,
    /// The line's value there.
    pub at_reference: f64,
    /// Its standard deviation.
    pub at_reference_sd: f64,
    /// Change per metre along the tunnel.
    pub slope: f64,
    /// Its standard deviation.
    pub slope_sd: f64,
    /// Covariance of `at_reference` and `slope`.
    pub covariance: f64,
    /// Estimates the line went through.
    pub points: usize,
    /// Weighted squared residuals per degree of freedom (1 for estimates
    /// scattered as their sds say; the sds above are widened by its root
    /// where it is above 1). `None` for two points.
    pub reduced_chi2: Option<f64>,
}

/// The smallest sd a weight is taken from: an exact (noise-free) estimate
/// weighs a great deal, not infinitely.
const SD_FLOOR: f64 = 1e-12;

impl LineFit {
    /// Fits `(x, value, sd)` estimates; `None` for fewer than two distinct x.
    pub fn fit(points: &[(f64, f64, f64)], reference_x_m: f64) -> Option<LineFit> {
        let (mut s, mut sx, mut sxx, mut sy, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for &(x, y, sd) in points {
            let w = 1.0 / sd.max(SD_FLOOR).powi(2);
            let dx = x - reference_x_m;
            s += w;
            sx += w * dx;
            sxx += w * dx * dx;
            sy += w * y;
            sxy += w * dx * y;
        }
        let det = s * sxx - sx * sx;
        if points.len() < 2 || !(det > 0.0) || !det.is_finite() {
            return None;
        }
        let slope = (s * sxy - sx * sy) / det;
        let at_reference = (sxx * sy - sx * sxy) / det;
        let chi2: f64 = points
            .iter()
            .map(|&(x, y, sd)| {
                ((y - at_reference - slope * (x - reference_x_m)) / sd.max(SD_FLOOR)).powi(2)
            })
            .sum();
        let reduced_chi2 = (points.len() > 2).then(|| chi2 / (points.len() - 2) as f64);
        let widen = reduced_chi2.map_or(1.0, |r| r.max(1.0));
        Some(LineFit {
            reference_x_m,
            at_reference,
            at_reference_sd: (sxx / det * widen).sqrt(),
            slope,
            slope_sd: (s / det * widen).sqrt(),
            covariance: -sx / det * widen,
            points: points.len(),
            reduced_chi2,
        })
    }

    /// The line's value at `x` and its sd.
    pub fn at(&self, x: f64) -> (f64, f64) {
        let dx = x - self.reference_x_m;
        let var = self.at_reference_sd.powi(2)
            + dx * dx * self.slope_sd.powi(2)
            + 2.0 * dx * self.covariance;
        (self.at_reference + self.slope * dx, var.max(0.0).sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_exact_line_is_found_and_its_sd_follows_the_closed_form() {
        // y = 2 + 0.05 (x - 1), sd 0.01 at x = 2, 4, 6: slope sd =
        // sd / sqrt(sum (x - mean)^2) = 0.01 / sqrt(8).
        let pts: Vec<_> = [2.0, 4.0, 6.0]
            .iter()
            .map(|&x| (x, 2.0 + 0.05 * (x - 1.0), 0.01))
            .collect();
        let line = LineFit::fit(&pts, 1.0).unwrap();
        assert!((line.slope - 0.05).abs() < 1e-12 && (line.at_reference - 2.0).abs() < 1e-12);
        assert!((line.slope_sd - 0.01 / 8f64.sqrt()).abs() < 1e-12);
        let (v, sd) = line.at(4.0);
        // At the mean x the sd is sd / sqrt(n).
        assert!((v - 2.15).abs() < 1e-12 && (sd - 0.01 / 3f64.sqrt()).abs() < 1e-12);
        assert!(LineFit::fit(&pts[..1], 1.0).is_none());
    }
}
