//! The exact unconstrained optimum of the MPC's QP by a backward Riccati recursion on the
//! horizon's fixed-size blocks (`NX x NX`, `NX x NU`), without condensing.
//!
//! The QP (`crate::mpc`) minimizes `sum_{i=1}^{N-1} e_i' Q e_i + e_N' P_N e_N +
//! sum_{i=0}^{N-1} du_i' R du_i` subject to the affine error dynamics
//! `e_{i+1} = A_i e_i + B_i du_i + c_i` from a known `e_0`. Its cost-to-go is quadratic,
//! `V_i(e) = e' P_i e + 2 p_i' e + const`, and one backward pass gives every stage's
//! affine law `du_i = K_i e_i + k_i`:
//!
//! ```text
//! S_i = R + B_i' P_{i+1} B_i              L_i = B_i' P_{i+1} A_i     w_i = P_{i+1} c_i + p_{i+1}
//! K_i = -S_i^-1 L_i                       k_i = -S_i^-1 B_i' w_i
//! P_i = Q + A_i' P_{i+1} A_i + L_i' K_i   p_i = A_i' (w_i + P_{i+1} B_i k_i)
//! ```
//!
//! A forward pass then gives the optimal `du_i` and the predicted `e_i`. The cost is
//! `O(N NX^3)` against the condensed Hessian's `O(N^2 NX^2 NU)` build and `O((N NU)^3)`
//! factorization.
//!
//! What must hold (tests/fast_mpc.rs): the inputs equal the condensed Hessian's Cholesky
//! solution (`crate::unconstrained`) to round-off on every QP of a flight; the predicted
//! errors follow the dynamics exactly.

use nalgebra::{SMatrix, SVector};

/// The blocks of one predicted step: `e_{i+1} = a e_i + b du_i + c`.
pub struct Step<'a, const NX: usize, const NU: usize> {
    pub a: &'a SMatrix<f64, NX, NX>,
    pub b: &'a SMatrix<f64, NX, NU>,
    pub c: SVector<f64, NX>,
}

/// The recursion's work space and result; kept between samples so that a sample allocates
/// nothing.
#[derive(Clone, Debug, Default)]
pub struct Riccati<const NX: usize, const NU: usize> {
    gains: Vec<SMatrix<f64, NU, NX>>,
    offsets: Vec<SVector<f64, NU>>,
    /// The optimal input deviations `du_0 .. du_{N-1}`.
    pub du: Vec<SVector<f64, NU>>,
    /// The predicted errors `e_0 .. e_N` under them.
    pub e: Vec<SVector<f64, NX>>,
}

impl<const NX: usize, const NU: usize> Riccati<NX, NU> {
    /// Solves the horizon of `n` steps (`step(i)` gives step `i`'s blocks) from `e0` (stage
    /// weights `q`, `r`, terminal weight `p_terminal`). `None` when some `S_i` is not
    /// positive definite (then the QP is not strictly convex in that input: the caller
    /// solves it otherwise) or the result is not finite.
    pub fn solve<'a>(
        &mut self,
        n: usize,
        step: impl Fn(usize) -> Step<'a, NX, NU>,
        q: &SMatrix<f64, NX, NX>,
        r: &SMatrix<f64, NU, NU>,
        p_terminal: &SMatrix<f64, NX, NX>,
        e0: &SVector<f64, NX>,
    ) -> Option<()> {
        // A failed solve leaves no optimum behind: callers read `du` as this sample's.
        self.du.clear();
        self.e.clear();
        self.gains.resize(n, SMatrix::zeros());
        self.offsets.resize(n, SVector::zeros());
        let mut p = *p_terminal;
        let mut p_lin = SVector::<f64, NX>::zeros();
        for i in (0..n).rev() {
            let step = step(i);
            let pb = p * step.b;
            let s = r + step.b.transpose() * pb;
            let l = pb.transpose() * step.a;
            let w = p * step.c + p_lin;
            let chol = s.cholesky()?;
            let gain = -chol.solve(&l);
            let offset = -chol.solve(&(step.b.transpose() * w));
            self.gains[i] = gain;
            self.offsets[i] = offset;
            if i > 0 {
                let pa = p * step.a;
                let next = q + step.a.transpose() * pa + l.transpose() * gain;
                // Round-off makes `next` drift from symmetry over a long horizon.
                p = (next + next.transpose()) * 0.5;
                p_lin = step.a.transpose() * (w + pb * offset);
            }
        }
        self.du.clear();
        self.e.clear();
        self.e.push(*e0);
        for i in 0..n {
            let step = step(i);
            let e = self.e[i];
            let du = self.gains[i] * e + self.offsets[i];
            self.du.push(du);
            self.e.push(step.a * e + step.b * du + step.c);
        }
        let finite = self.du.iter().all(|d| d.iter().all(|v| v.is_finite()));
        finite.then_some(())
    }
}
