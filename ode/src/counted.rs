//! [`Counted`]: a right-hand side that counts its evaluations and can hide its exact
//! Jacobian, so that a test or a benchmark measures what an integrator costs with it and with
//! the forward differences it falls back to.

use crate::Rhs;
use nalgebra::{DMatrix, DVector};

/// `rhs` with its evaluations counted in `evals`; without `exact`, it offers no Jacobian (and
/// claims no autonomy, so that a Rosenbrock method differentiates in time as well).
pub struct Counted<F> {
    pub rhs: F,
    pub exact: bool,
    pub evals: usize,
}

impl<F> Counted<F> {
    pub fn new(rhs: F, exact: bool) -> Self {
        Counted {
            rhs,
            exact,
            evals: 0,
        }
    }
}

impl<F: Rhs> Rhs for Counted<F> {
    type Error = F::Error;
    fn eval(&mut self, t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) -> Result<(), F::Error> {
        self.evals += 1;
        self.rhs.eval(t, y, dy)
    }
    fn jacobian(
        &mut self,
        t: f64,
        y: &DVector<f64>,
        jac: &mut DMatrix<f64>,
    ) -> Option<Result<(), F::Error>> {
        self.exact.then(|| self.rhs.jacobian(t, y, jac))?
    }
    fn autonomous(&self) -> bool {
        self.exact && self.rhs.autonomous()
    }
}
