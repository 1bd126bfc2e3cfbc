//! Clarabel, the robust path and the reference the fast paths are tested against: its
//! settings, and the QP in its form (the solver keeps the symbolic factorization between
//! samples: the sparsity patterns are fixed at the first sample).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::SVector;
use quadload_physics::Vehicle;

use super::{Layout, Mpc, QpPath, Solved};
use crate::schedule::Schedule;

/// The Clarabel settings the MPC solves with: Clarabel is the fallback of the fast paths
/// (samples where an obstacle slack is active or the active set fails) and the reference
/// they are tested against, so it solves to sharp tolerances. At the former 1e-8 its inputs
/// missed the optimum by up to 1.8e-3 on the tight-limit QPs of the window flight
/// (`control/MPC_SPEED.md`); at these by at most about 1e-6. Presolve and equilibration stay
/// off (no gain on these QPs, measured), iterative refinement on (off, the inputs moved by
/// up to 9e-4).
pub fn clarabel_settings() -> DefaultSettings<f64> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .presolve_enable(false)
        .max_iter(200)
        .equilibrate_enable(false)
        .tol_gap_abs(1e-12)
        .tol_gap_rel(1e-12)
        .tol_feas(1e-12)
        .tol_ktratio(1e-10)
        .build()
        .unwrap_or_default()
}

/// The settings the MPC solved with before the fast paths (tolerances 1e-8), kept for
/// the benchmark's and the tests' comparison.
pub fn clarabel_settings_1e8() -> DefaultSettings<f64> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .presolve_enable(false)
        .max_iter(100)
        .equilibrate_enable(false)
        .build()
        .unwrap_or_default()
}

impl<const NX: usize, const NU: usize> Mpc<NX, NU> {
    pub(super) fn structure<V: Vehicle<NX, NU>>(
        &self,
        s: &Schedule<V, NX, NU>,
    ) -> (CscMatrix<f64>, CscMatrix<f64>, Vec<SupportedConeT<f64>>) {
        let n = self.n;
        let nu = NU * n;
        let constrained = &self.constrained;
        let slacks = constrained.len();
        let nv = nu + slacks;
        let mut colptr = vec![0];
        let mut rowval = Vec::new();
        for col in 0..nu {
            rowval.extend(0..=col);
            colptr.push(rowval.len());
        }
        // The slacks enter the cost linearly only.
        colptr.extend(std::iter::repeat_n(rowval.len(), slacks));
        let p = CscMatrix::new(nv, nv, colptr, rowval, self.p_values.clone());
        let Layout { rows: m, .. } = self.layout(s);
        let (colptr, rowval) = self.constraint_pattern(s);
        let a = CscMatrix::new(m, nv, colptr, rowval, self.a_values.clone());
        (p, a, vec![SupportedConeT::NonnegativeConeT(m)])
    }

    /// The QP by Clarabel (the robust path and the reference): its solver keeps the symbolic
    /// factorization between samples.
    pub(super) fn clarabel_solution<V: Vehicle<NX, NU>>(
        &mut self,
        s: &Schedule<V, NX, NU>,
    ) -> Option<Solved<NU>> {
        let solved = match &mut self.solver {
            Some(solver) => {
                let ok = solver.update_P(&self.p_values).is_ok()
                    && solver.update_q(&self.q).is_ok()
                    && solver.update_b(&self.b).is_ok()
                    && (self.a_values.is_empty() || solver.update_A(&self.a_values).is_ok());
                if ok {
                    solver.solve();
                }
                ok
            }
            None => {
                let (p, a, cones) = self.structure(s);
                match DefaultSolver::new(&p, &self.q, &a, &self.b, &cones, self.clarabel.clone()) {
                    Ok(mut solver) => {
                        solver.solve();
                        self.solver = Some(solver);
                        true
                    }
                    Err(_) => false,
                }
            }
        };
        let solver = self.solver.as_ref().filter(|_| solved)?;
        let solution = &solver.solution;
        let ok = matches!(
            solution.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        ) && solution.x.iter().all(|v| v.is_finite());
        if !ok {
            return None;
        }
        self.solution.extend_from_slice(&solution.x[..NU * self.n]);
        self.slacks.extend_from_slice(&solution.x[NU * self.n..]);
        Some(Solved {
            du: SVector::from_fn(|i, _| solution.x[i]),
            path: QpPath::Clarabel,
            iterations: solver.info.iterations,
            obstacle_slack: solution.x[NU * self.n..]
                .iter()
                .copied()
                .fold(0.0, f64::max),
        })
    }
}
