//! The exact unconstrained path of the MPC QP (issue 12, groundwork): the optimum of
//! `0.5 x' P x + q' x` without constraints, by a Cholesky factorization of the condensed
//! Hessian, accepted only when it satisfies every inequality row `A x <= b`; then it is the
//! exact optimum of the constrained QP too (the constraints are inactive and the problem is
//! strictly convex). QPs with obstacle slacks (a linear cost, singular Hessian) are not
//! handled here.

use nalgebra::{DMatrix, DVector};

use crate::mpc::Qp;

/// The unconstrained optimum of `qp` when it satisfies every row of `A x <= b`, else `None`
/// (also `None` for a QP with slack variables or a Hessian that is not positive definite).
pub fn unconstrained_optimum(qp: &Qp) -> Option<DVector<f64>> {
    let n = qp.inputs;
    if qp.p.n != n || qp.a.n != n {
        return None;
    }
    // P is the upper triangle in CSC order.
    let mut h = DMatrix::<f64>::zeros(n, n);
    for col in 0..n {
        for k in qp.p.colptr[col]..qp.p.colptr[col + 1] {
            let row = qp.p.rowval[k];
            h[(row, col)] = qp.p.nzval[k];
            h[(col, row)] = qp.p.nzval[k];
        }
    }
    let chol = h.cholesky()?;
    let x = chol.solve(&-DVector::from_column_slice(&qp.q));
    // A x <= b, A in CSC order.
    let mut ax = vec![0.0; qp.a.m];
    for (col, xc) in x.iter().enumerate() {
        for k in qp.a.colptr[col]..qp.a.colptr[col + 1] {
            ax[qp.a.rowval[k]] += qp.a.nzval[k] * xc;
        }
    }
    ax.iter().zip(&qp.b).all(|(ax, b)| ax <= b).then_some(x)
}
