//! The fitting problem: world-plane residuals of point pairs for a vector
//! of free parameters (the solvers never see which ones are fixed).

use crate::points::PointPair;
use crate::tsai::{SensorConstants, TsaiCamera, TsaiParameters};

/// Which of the 11 parameters are free, and the values of the fixed ones.
#[derive(Debug, Clone)]
pub struct Parameterization {
    pub base: [f64; TsaiParameters::COUNT],
    pub free: [bool; TsaiParameters::COUNT],
    /// A stated lens height (metres above the floor): Tz (not free) then
    /// follows the other parameters so that the lens stays at it.
    pub lens_height: Option<f64>,
}

impl Parameterization {
    pub fn free_indices(&self) -> Vec<usize> {
        (0..TsaiParameters::COUNT)
            .filter(|&i| self.free[i])
            .collect()
    }

    pub fn full(&self, free_values: &[f64]) -> [f64; TsaiParameters::COUNT] {
        let mut p = self.base;
        for (v, i) in free_values.iter().zip(self.free_indices()) {
            p[i] = *v;
        }
        if let Some(h) = self.lens_height {
            p[5] = TsaiParameters::from_array(&p).tz_for_lens_height(h);
        }
        p
    }

    pub fn free_values(&self, full: &[f64; TsaiParameters::COUNT]) -> Vec<f64> {
        self.free_indices().iter().map(|&i| full[i]).collect()
    }
}

/// Points and everything needed to evaluate a parameter vector.
#[derive(Debug, Clone)]
pub struct WorldPlaneProblem<'a> {
    pub points: &'a [PointPair],
    pub sensor: SensorConstants,
    pub plane_z_m: f64,
    pub parameterization: Parameterization,
    /// Per-point weights (robust loss); residuals are scaled by sqrt(w).
    pub weights: Option<Vec<f64>>,
}

/// Root mean square of `values` (0 for none).
pub fn rms(values: &[f64]) -> f64 {
    (values.iter().map(|v| v * v).sum::<f64>() / values.len().max(1) as f64).sqrt()
}

/// A world error that stands for "this point does not map at all", large
/// enough that no optimiser prefers it, finite so the solvers keep going.
pub const UNMAPPED_ERROR_M: f64 = 100.0;

impl WorldPlaneProblem<'_> {
    pub fn camera(&self, free_values: &[f64]) -> TsaiCamera {
        TsaiCamera {
            sensor: self.sensor,
            params: TsaiParameters::from_array(&self.parameterization.full(free_values)),
        }
    }

    /// World-plane error vector (dx, dy) of every point, metres.
    pub fn residuals_into(&self, free_values: &[f64], out: &mut Vec<f64>) {
        out.clear();
        let camera = self.camera(free_values);
        let r = camera.params.rotation();
        for (i, p) in self.points.iter().enumerate() {
            let (xd, yd) = camera.image_to_sensor(p.image.0, p.image.1);
            let (xu, yu) = camera.undistort(xd, yd);
            let (ex, ey) = match camera.ray_to_plane(&r, xu, yu, self.plane_z_m) {
                Some((x, y)) if x.is_finite() && y.is_finite() => (x - p.world.0, y - p.world.1),
                _ => (UNMAPPED_ERROR_M, UNMAPPED_ERROR_M),
            };
            let w = self.weights.as_ref().map_or(1.0, |w| w[i].sqrt());
            out.push(w * ex);
            out.push(w * ey);
        }
    }

    /// Euclidean world error of every point, metres (unweighted).
    pub fn errors(&self, free_values: &[f64]) -> Vec<f64> {
        let unweighted = WorldPlaneProblem {
            weights: None,
            ..self.clone()
        };
        let mut r = Vec::with_capacity(2 * self.points.len());
        unweighted.residuals_into(free_values, &mut r);
        r.chunks(2).map(|c| c[0].hypot(c[1])).collect()
    }

    /// A typical magnitude of each parameter, for finite-difference steps
    /// and search widths.
    pub fn scale(index: usize) -> f64 {
        match index {
            0..=2 => 1.0,   // radians
            3..=5 => 1.0,   // metres
            6 => 1.0,       // mm
            7 => 0.01,      // 1/mm^2
            8 | 9 => 100.0, // pixels
            10 => 1.0,      // sx
            _ => 1e-3,      // kappa2, 1/mm^4
        }
    }

    /// Central-difference Jacobian of the residuals (2N x free), row major.
    pub fn jacobian(&self, free_values: &[f64]) -> (usize, Vec<f64>) {
        let idx = self.parameterization.free_indices();
        let n = 2 * self.points.len();
        let mut jac = vec![0.0; n * idx.len()];
        let (mut plus, mut minus) = (Vec::new(), Vec::new());
        let mut x = free_values.to_vec();
        for (col, &i) in idx.iter().enumerate() {
            let h = 1e-6 * Self::scale(i).max(free_values[col].abs());
            let x0 = x[col];
            x[col] = x0 + h;
            self.residuals_into(&x, &mut plus);
            x[col] = x0 - h;
            self.residuals_into(&x, &mut minus);
            x[col] = x0;
            for row in 0..n {
                jac[row * idx.len() + col] = (plus[row] - minus[row]) / (2.0 * h);
            }
        }
        (idx.len(), jac)
    }
}
