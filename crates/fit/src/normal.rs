//! The linear algebra of one Levenberg-Marquardt epoch: the damped normal equations and the
//! evidence terms, solved directly (`J'J`) or through the Gram matrix `J J'` (Woodbury's
//! identity), whichever is smaller.

use nalgebra::{DMatrix, DVector};

/// The linear algebra of one epoch, on whichever side is smaller.
pub(crate) enum Normal {
    /// `J'J`, `N_p x N_p`.
    Parameters(DMatrix<f64>),
    /// `J J'`, `N_e x N_e`, with J kept for the Woodbury products.
    Errors(DMatrix<f64>),
}

impl Normal {
    /// The smaller of `J'J` and `J J'`.
    pub(crate) fn new(jac: &DMatrix<f64>) -> Self {
        if jac.nrows() >= jac.ncols() {
            Normal::Parameters(jac.tr_mul(jac))
        } else {
            Normal::Errors(jac * jac.transpose())
        }
    }

    /// `(c I + beta J'J)^-1 v`, or None if the system is not positive definite.
    pub(crate) fn solve(
        &self,
        jac: &DMatrix<f64>,
        beta: f64,
        c: f64,
        v: &DVector<f64>,
    ) -> Option<DVector<f64>> {
        match self {
            Normal::Parameters(jtj) => {
                let a = jtj * beta + DMatrix::identity(jtj.nrows(), jtj.ncols()) * c;
                a.cholesky().map(|ch| ch.solve(v))
            }
            Normal::Errors(g) => {
                // (cI + beta J'J)^-1 = (1/c) (I - beta J' (cI + beta J J')^-1 J)
                let k = g * beta + DMatrix::identity(g.nrows(), g.ncols()) * c;
                let ch = k.cholesky()?;
                let inner = ch.solve(&(jac * v));
                Some((v - jac.tr_mul(&inner) * beta) / c)
            }
        }
    }

    /// `(gamma, ln det H)` for `H = beta J'J + alpha I`.
    pub(crate) fn evidence_terms(
        &self,
        beta: f64,
        alpha: f64,
        parameters: usize,
    ) -> Option<(f64, f64)> {
        let (k, extra) = match self {
            Normal::Parameters(jtj) => (
                jtj * beta + DMatrix::identity(jtj.nrows(), jtj.ncols()) * alpha,
                0,
            ),
            Normal::Errors(g) => (
                g * beta + DMatrix::identity(g.nrows(), g.ncols()) * alpha,
                parameters - g.nrows(),
            ),
        };
        let ch = k.clone().cholesky()?;
        let trace_inv = ch.inverse().trace();
        let log_det = 2.0 * ch.l_dirty().diagonal().iter().map(|d| d.ln()).sum::<f64>()
            + extra as f64 * alpha.ln();
        // Direct: gamma = N_p - alpha tr(H^-1). Gram side: gamma = N_e - alpha tr((alpha I + beta J J')^-1).
        let n = k.nrows() as f64;
        Some((n - alpha * trace_inv, log_det))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::tests::toy_problem;
    use crate::problem::{Problem, initial_parameters};

    #[test]
    fn both_sides_of_woodbury_give_the_same_step_and_gamma() {
        let (shape, x, t) = toy_problem();
        let problem = Problem {
            shape: &shape,
            x,
            t,
            rows: 5,
        };
        let theta = initial_parameters(&shape, 5);
        let (r, jac) = problem.jacobian(&theta); // 10 errors, 33 parameters
        assert!(jac.nrows() < jac.ncols());
        let v = jac.tr_mul(&r);
        let direct = Normal::Parameters(jac.tr_mul(&jac));
        let gram = Normal::Errors(&jac * jac.transpose());
        let (a, b) = (
            direct.solve(&jac, 2.0, 0.3, &v).unwrap(),
            gram.solve(&jac, 2.0, 0.3, &v).unwrap(),
        );
        assert!((a - b).amax() < 1e-10);
        let (ga, la) = direct.evidence_terms(2.0, 0.3, shape.parameters()).unwrap();
        let (gb, lb) = gram.evidence_terms(2.0, 0.3, shape.parameters()).unwrap();
        assert!(
            (ga - gb).abs() < 1e-9 && (la - lb).abs() < 1e-9,
            "gamma {ga} vs {gb}, ln det {la} vs {lb}"
        );
        assert!(
            ga > 0.0 && ga < 10.0,
            "gamma cannot exceed the number of errors: {ga}"
        );
    }
}
