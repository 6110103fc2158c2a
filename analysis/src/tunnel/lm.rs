//! Levenberg-Marquardt (the `levenberg-marquardt` crate) on a cross-wind
//! profile, and the parameters' covariance at its optimum.

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Dyn, Owned};

use super::profile::{CrossWindProblem, PARAMETERS};

struct Adapter<'a> {
    problem: &'a CrossWindProblem,
    p: DVector<f64>,
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Adapter<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, p: &DVector<f64>) {
        self.p.copy_from(p);
    }

    fn params(&self) -> DVector<f64> {
        self.p.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        Some(DVector::from_vec(self.problem.residuals(self.p.as_slice())))
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let rows = self.problem.ys.len();
        Some(DMatrix::from_row_slice(
            rows,
            PARAMETERS,
            &self.problem.jacobian(self.p.as_slice()),
        ))
    }
}

/// The fitted parameters and their covariance.
pub(super) struct Solution {
    /// Parameters at the optimum.
    pub p: [f64; PARAMETERS],
    /// Their covariance: (J^T J)^-1 scaled by the residuals' variance per
    /// degree of freedom (the weights are relative).
    pub covariance: [[f64; PARAMETERS]; PARAMETERS],
    /// Root mean square of the unweighted residuals.
    pub rms: f64,
    /// Degrees of freedom, readings minus parameters.
    pub dof: usize,
}

/// Fits the profile from its moments' start; `Err` where the solver does
/// not converge or the covariance is singular (a flat profile).
pub(super) fn solve(problem: &CrossWindProblem) -> Result<Solution, String> {
    let m = problem.ys.len();
    if m <= PARAMETERS {
        return Err(format!(
            "{m} readings across: a profile of {PARAMETERS} parameters needs at least {}",
            PARAMETERS + 1
        ));
    }
    let adapter = Adapter {
        problem,
        p: DVector::from_column_slice(&problem.start()),
    };
    let (adapter, report) = LevenbergMarquardt::new()
        .with_patience(400)
        .minimize(adapter);
    if !report.termination.was_successful() {
        return Err(format!(
            "the fit did not converge ({:?})",
            report.termination
        ));
    }
    let mut p = [0.0; PARAMETERS];
    p.copy_from_slice(adapter.p.as_slice());
    p[super::profile::SIGMA] = p[super::profile::SIGMA].abs();
    let r = problem.residuals(&p);
    let dof = m - PARAMETERS;
    let scale = r.iter().map(|v| v * v).sum::<f64>() / dof as f64;
    let j = DMatrix::from_row_slice(m, PARAMETERS, &problem.jacobian(&p));
    let inverse = (j.transpose() * &j)
        .try_inverse()
        .ok_or("the readings do not determine the profile (a flat row?)")?;
    let mut covariance = [[0.0; PARAMETERS]; PARAMETERS];
    for (a, row) in covariance.iter_mut().enumerate() {
        for (b, c) in row.iter_mut().enumerate() {
            *c = inverse[(a, b)] * scale;
        }
    }
    let rms = (problem
        .ys
        .iter()
        .zip(&problem.values)
        .map(|(&y, &v)| (v - CrossWindProblem::model(&p, y)).powi(2))
        .sum::<f64>()
        / m as f64)
        .sqrt();
    Ok(Solution {
        p,
        covariance,
        rms,
        dof,
    })
}
