//! Local refinement: Levenberg-Marquardt (the levenberg-marquardt crate, a
//! MINPACK port) on the world-plane residuals.

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Dyn, Owned};

use super::problem::WorldPlaneProblem;

struct Adapter<'a, 'p> {
    problem: &'a WorldPlaneProblem<'p>,
    x: DVector<f64>,
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Adapter<'_, '_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.x.copy_from(x);
    }

    fn params(&self) -> DVector<f64> {
        self.x.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        let mut r = Vec::new();
        self.problem.residuals_into(self.x.as_slice(), &mut r);
        Some(DVector::from_vec(r))
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let (cols, jac) = self.problem.jacobian(self.x.as_slice());
        Some(DMatrix::from_row_slice(jac.len() / cols.max(1), cols, &jac))
    }
}

/// Minimises the sum of squared world-plane residuals from `start`;
/// returns the free parameters at the optimum.
pub fn refine(problem: &WorldPlaneProblem, start: &[f64]) -> Vec<f64> {
    refine_within(problem, start, 200)
}

/// [`refine`] with at most `patience` x (parameters + 1) evaluations: for
/// the warm-started steps of an outer iteration, which need no full
/// convergence each.
pub fn refine_within(problem: &WorldPlaneProblem, start: &[f64], patience: usize) -> Vec<f64> {
    let adapter = Adapter {
        problem,
        x: DVector::from_column_slice(start),
    };
    let (adapter, _report) = LevenbergMarquardt::new()
        .with_ftol(1e-15)
        .with_xtol(1e-15)
        .with_gtol(1e-15)
        .with_patience(patience)
        .minimize(adapter);
    adapter.x.as_slice().to_vec()
}
