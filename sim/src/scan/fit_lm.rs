//! The plume fit's solver: Levenberg-Marquardt (the levenberg-marquardt
//! crate, a MINPACK port) on [`PlumeFitProblem`]'s residuals.

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Dyn, Owned};

use super::fit::PlumeFitProblem;

struct Adapter<'a> {
    problem: &'a PlumeFitProblem,
    theta: DVector<f64>,
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Adapter<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, theta: &DVector<f64>) {
        self.theta.copy_from(theta);
    }

    fn params(&self) -> DVector<f64> {
        self.theta.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        let r = self.problem.residuals(self.theta.as_slice());
        r.iter()
            .all(|v| v.is_finite())
            .then(|| DVector::from_vec(r))
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let n = self.theta.len();
        let jac = self.problem.jacobian(self.theta.as_slice());
        jac.iter()
            .all(|v| v.is_finite())
            .then(|| DMatrix::from_row_slice(jac.len() / n.max(1), n, &jac))
    }
}

/// Minimises the sum of squared residuals from `start` (the problem's
/// scaled unknowns); returns the unknowns at the optimum.
pub fn solve(problem: &PlumeFitProblem, start: &[f64]) -> Vec<f64> {
    let adapter = Adapter {
        problem,
        theta: DVector::from_column_slice(start),
    };
    let (adapter, _report) = LevenbergMarquardt::new()
        .with_ftol(1e-12)
        .with_xtol(1e-12)
        .with_patience(200)
        .minimize(adapter);
    adapter.theta.as_slice().to_vec()
}
