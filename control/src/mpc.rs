//! Model predictive tracking (paper eq. 10) as a condensed QP: the decision variables are the
//! input deviations `du_0 .. du_{N-1}` from the reference, the error dynamics
//! `e_{i+1} = A_i e_i + B_i du_i + r_i` are the linearization along the reference (with the
//! residual `r_i` of the controller's model), the cost is `sum e' Q e + du' R du` with the
//! infinite-horizon Riccati matrix as terminal weight, and the constraints are the rotor
//! limits and, optionally, the pitch bound `|x[V::PITCH]| <= phi_q_max` (`phi_Q` of the load
//! vehicle, `phi` of the plain quadrotor).
//!
//! Written once for any vehicle (`Mpc<NX, NU>` over a `Schedule<V, NX, NU>`): the blocks are
//! `NX x NU` matrices known at compile time; nothing here names a vehicle's states.
//!
//! Beyond the paper: with a [`Disturbance`] estimate (`crate::offset_free`) the error is
//! taken from the reference shifted, at every predicted sample, to the equilibrium under the
//! disturbance (offset-free tracking); with the schedule's obstacle rows
//! (`crate::obstacles`) the QP gets one slack per constrained step (cost
//! `obstacle_penalty * s_i`, `s_i >= 0`) and [`crate::obstacles::ROWS_PER_STEP`] rows per
//! constrained step (`crate::obstacles::constrained_steps`)
//! `g (e_i + dx_s(i)) - s_i <= room` on the predicted error; unused rows have zero
//! coefficients, so the sparsity pattern stays fixed.
//!
//! Condensing keeps the QP at `NU N` variables (issue 4 measured 0.34 ms condensed against
//! 0.84 ms sparse, states as variables, for N = 20; `benches/trackers.rs` measures ours). The Hessian is built in
//! `O(N^2)` with the backward recursion `M_i = Q + A_i' M_{i+1} A_i`. Clarabel keeps its
//! symbolic factorization between samples: the sparsity patterns are fixed at the first
//! sample (every upper-triangle entry of the Hessian, every lower-block-triangular entry of
//! the state-bound rows) and only values are updated afterwards.

use std::time::Instant;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::{SMatrix, SVector};
use quadload_physics::Vehicle;

use crate::obstacles::{constrained_steps, row_sample, ROWS_PER_STEP};
use crate::offset_free::{Disturbance, Target};
use crate::schedule::Schedule;

/// What one MPC sample did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MpcOutcome<const NU: usize = 2> {
    pub u: SVector<f64, NU>,
    /// Clarabel iterations (0 when the QP was not solved).
    pub iterations: u32,
    /// Time to build and solve the QP (s).
    pub solve_seconds: f64,
    /// The QP failed and the saturated LQR input was applied.
    pub fallback: bool,
    /// The largest obstacle slack of the solution over the horizon (m; 0 without obstacle
    /// rows or when every row holds).
    pub obstacle_slack: f64,
}

/// One sample's QP as Clarabel gets it: minimize `0.5 x' P x + q' x` subject to
/// `A x + s = b`, `s` in `cones` (`P` upper triangle). The first `NU N` variables are the
/// input deviations, the rest the obstacle slacks. Recorded by [`Mpc::record`] to replay a
/// flight's QPs (`benches/mpc_replay.rs`).
#[derive(Clone)]
pub struct Qp {
    pub p: CscMatrix<f64>,
    pub q: Vec<f64>,
    pub a: CscMatrix<f64>,
    pub b: Vec<f64>,
    pub cones: Vec<SupportedConeT<f64>>,
    /// The number of input-deviation variables (`NU N`).
    pub inputs: usize,
}

/// The room `b` of an unused obstacle row (all its input coefficients zero): never binding
/// (its slack is at least 0). Not larger: rows far from binding slow the interior-point
/// iterations (1e6 took 11.6 iterations per QP on the window flight, 1 m 8.4 to 10).
const INACTIVE_ROOM: f64 = 1.0;

pub struct Mpc<const NX: usize = 8, const NU: usize = 2> {
    n: usize,
    /// The predicted steps with obstacle rows (decided at the QP's first sample: empty unless
    /// the schedule has a corridor and the settings ask for it).
    constrained: Vec<usize>,
    solver: Option<DefaultSolver<f64>>,
    settings: DefaultSettings<f64>,
    /// Count of samples where the QP failed.
    pub fallbacks: u64,
    gamma: Vec<SMatrix<f64, NX, NU>>,
    p_values: Vec<f64>,
    a_values: Vec<f64>,
    q: Vec<f64>,
    b: Vec<f64>,
    /// The shifted reference of each predicted sample (offset-free tracking).
    targets: Vec<Target<NX, NU>>,
    /// The schedule sample whose obstacle rows each constrained step takes.
    row_samples: Vec<usize>,
    /// Time of the last sample's QP build (s).
    pub last_build_seconds: f64,
    /// Time of the last sample's Clarabel data update and solve (s; the first sample's
    /// includes the solver's set-up).
    pub last_solve_seconds: f64,
    /// When set, every sample's QP is appended to [`Mpc::recorded`].
    pub record: bool,
    pub recorded: Vec<Qp>,
}

/// The Clarabel settings the MPC solves with (`benches/mpc_replay.rs` measures others).
pub fn clarabel_settings() -> DefaultSettings<f64> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .presolve_enable(false)
        .max_iter(100)
        .equilibrate_enable(false)
        .build()
        .unwrap_or_default()
}

impl<const NX: usize, const NU: usize> Mpc<NX, NU> {
    pub fn new(horizon: usize) -> Self {
        let settings = clarabel_settings();
        Self {
            n: horizon,
            constrained: Vec::new(),
            solver: None,
            settings,
            fallbacks: 0,
            gamma: vec![SMatrix::zeros(); horizon * horizon],
            p_values: Vec::new(),
            a_values: Vec::new(),
            q: Vec::new(),
            b: Vec::new(),
            targets: Vec::new(),
            row_samples: Vec::new(),
            last_build_seconds: 0.0,
            last_solve_seconds: 0.0,
            record: false,
            recorded: Vec::new(),
        }
    }

    /// `Gamma_{i,l}` (effect of `du_l` on `e_i`, `1 <= i <= N`, `l < i`), row-major by `i`.
    fn gamma_index(&self, i: usize, l: usize) -> usize {
        (i - 1) * self.n + l
    }

    /// Builds the QP data at sample `j` for measured state `x`, tracking the reference
    /// shifted to hold under the estimated disturbance.
    fn build<V: Vehicle<NX, NU>>(
        &mut self,
        s: &Schedule<V, NX, NU>,
        j: usize,
        x: &SVector<f64, NX>,
        disturbance: &Disturbance,
    ) {
        let n = self.n;
        let last = s.len() - 1;
        let at = |i: usize| (j + i).min(last);
        if self.solver.is_none() {
            self.constrained = if s.has_obstacle_rows() {
                constrained_steps(n).collect()
            } else {
                Vec::new()
            };
        }
        // Gamma blocks.
        for l in 0..n {
            let mut g = s.b[at(l)];
            for i in l + 1..=n {
                let gi = self.gamma_index(i, l);
                self.gamma[gi] = g;
                if i < n {
                    g = s.a[at(i)] * g;
                }
            }
        }
        // Free response e_free_i (no input deviation), i = 0..N.
        // The error is taken from the reference shifted, at every predicted sample, to the
        // equilibrium under the estimated force (`offset_free`): then the shifted error obeys
        // the same dynamics with the residual `r_i + dx_s(i) - dx_s(i + 1)`.
        let shifted = !disturbance.is_none();
        self.targets.clear();
        for i in 0..=n {
            self.targets.push(disturbance.target(s, at(i)));
        }
        let mut e_free = Vec::with_capacity(n + 1);
        e_free.push(x - s.x[at(0)] - self.targets[0].dx);
        for i in 0..n {
            let mut next = s.a[at(i)] * e_free[i] + s.residual[at(i)];
            if shifted {
                next += self.targets[i].dx - self.targets[i + 1].dx;
            }
            e_free.push(next);
        }
        // Backward recursions: M_i (cost-to-go of e_i) and lambda_i = M-weighted free response.
        let p_term = s.p[at(n)];
        let mut m = vec![SMatrix::<f64, NX, NX>::zeros(); n + 1];
        let mut lambda = vec![SVector::<f64, NX>::zeros(); n + 1];
        m[n] = p_term;
        lambda[n] = p_term * e_free[n];
        for i in (1..n).rev() {
            m[i] = s.q + s.a[at(i)].transpose() * m[i + 1] * s.a[at(i)];
            lambda[i] = s.q * e_free[i] + s.a[at(i)].transpose() * lambda[i + 1];
        }
        // Hessian (upper triangle, column-major) and gradient of 0.5 du' P du + q' du.
        let nv = NU * n;
        self.p_values.clear();
        let mb: Vec<SMatrix<f64, NX, NU>> = (0..n).map(|mm| m[mm + 1] * s.b[at(mm)]).collect();
        for col in 0..nv {
            let (mcol, ccol) = (col / NU, col % NU);
            for row in 0..=col {
                let (l, crow) = (row / NU, row % NU);
                // H_{l, mcol} with l <= mcol: Gamma_{mcol+1, l}' M_{mcol+1} B_mcol.
                let g = &self.gamma[self.gamma_index(mcol + 1, l)];
                let mut v = 0.0;
                for k in 0..NX {
                    v += g[(k, crow)] * mb[mcol][(k, ccol)];
                }
                if l == mcol && crow == ccol {
                    v += s.r[(crow, crow)];
                }
                self.p_values.push(2.0 * v);
            }
        }
        self.q.clear();
        for l in 0..n {
            let g = s.b[at(l)].transpose() * lambda[l + 1];
            self.q.extend(g.iter().map(|v| 2.0 * v));
        }
        let constrained = std::mem::take(&mut self.constrained);
        self.q.extend(std::iter::repeat_n(
            s.settings.obstacle_penalty,
            constrained.len(),
        ));
        // Constraints: input bounds, then the optional pitch bounds.
        let set = &s.settings;
        self.b.clear();
        for i in 0..n {
            for c in 0..NU {
                self.b
                    .push(set.f_max - (s.u[at(i)][c] + self.targets[i].du[c]));
            }
        }
        for i in 0..n {
            for c in 0..NU {
                self.b
                    .push((s.u[at(i)][c] + self.targets[i].du[c]) - set.f_min);
            }
        }
        self.a_values.clear();
        if let Some(phi_max) = set.phi_q_max {
            for (i, e) in e_free.iter().enumerate().skip(1) {
                let phi_ref = s.x[at(i)][V::PITCH] + self.targets[i].dx[V::PITCH] + e[V::PITCH];
                self.b.push(phi_max - phi_ref);
                self.b.push(phi_max + phi_ref);
            }
        }
        // The rows of each constrained step come from the reference sample nearest in space
        // to the step's predicted load position (`obstacles::row_sample`): where the vehicle
        // lags its reference, the rows of where it is, not of where the reference is.
        self.row_samples.clear();
        for &i in &constrained {
            let predicted = s.x[at(i)] + e_free[i] + self.targets[i].dx;
            let m = row_sample(s, at(i), &predicted);
            self.row_samples.push(m);
            let rows = &s.obstacles[m];
            // The rows are linearized at x_ref(m): the error is taken from there.
            let error = predicted - s.x[m];
            for k in 0..ROWS_PER_STEP {
                self.b.push(match rows.get(k) {
                    Some(row) => row.bound - row.gradient.dot(&error),
                    None => INACTIVE_ROOM,
                });
            }
        }
        self.b.extend(std::iter::repeat_n(0.0, constrained.len()));
        // A in CSC order: column v has its +1 and -1 bound rows, then pitch rows i > l, then
        // obstacle rows i > l; a slack column its obstacle rows, then its own bound row.
        for col in 0..nv {
            let (l, c) = (col / NU, col % NU);
            self.a_values.push(1.0);
            self.a_values.push(-1.0);
            if set.phi_q_max.is_some() {
                for i in l + 1..=n {
                    let g = self.gamma[self.gamma_index(i, l)][(V::PITCH, c)];
                    self.a_values.push(g);
                    self.a_values.push(-g);
                }
            }
            for (&i, &m) in constrained
                .iter()
                .zip(&self.row_samples)
                .filter(|(&i, _)| i > l)
            {
                let rows = &s.obstacles[m];
                let gamma = self.gamma[self.gamma_index(i, l)].column(c);
                for k in 0..ROWS_PER_STEP {
                    self.a_values
                        .push(rows.get(k).map_or(0.0, |row| row.gradient.dot(&gamma)));
                }
            }
        }
        for _ in &constrained {
            self.a_values
                .extend(std::iter::repeat_n(-1.0, ROWS_PER_STEP + 1));
        }
        self.constrained = constrained;
    }

    fn structure<V: Vehicle<NX, NU>>(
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
        let pitch = s.settings.phi_q_max.is_some();
        let obstacle_base = 2 * nu + if pitch { 2 * n } else { 0 };
        let slack_base = obstacle_base + ROWS_PER_STEP * slacks;
        let m = slack_base + slacks;
        let mut colptr = vec![0];
        let mut rowval = Vec::new();
        for col in 0..nu {
            let l = col / NU;
            rowval.push(col);
            rowval.push(nu + col);
            if pitch {
                for i in l + 1..=n {
                    rowval.push(2 * nu + 2 * (i - 1));
                    rowval.push(2 * nu + 2 * (i - 1) + 1);
                }
            }
            for (q, _) in constrained.iter().enumerate().filter(|(_, &i)| i > l) {
                rowval.extend((0..ROWS_PER_STEP).map(|k| obstacle_base + ROWS_PER_STEP * q + k));
            }
            colptr.push(rowval.len());
        }
        for q in 0..slacks {
            rowval.extend((0..ROWS_PER_STEP).map(|k| obstacle_base + ROWS_PER_STEP * q + k));
            rowval.push(slack_base + q);
            colptr.push(rowval.len());
        }
        let a = CscMatrix::new(m, nv, colptr, rowval, self.a_values.clone());
        (p, a, vec![SupportedConeT::NonnegativeConeT(m)])
    }

    /// The MPC command at sample `j` for measured state `x` (the paper's MPC).
    pub fn command<V: Vehicle<NX, NU>>(
        &mut self,
        s: &Schedule<V, NX, NU>,
        j: usize,
        x: &SVector<f64, NX>,
    ) -> MpcOutcome<NU> {
        self.command_to(s, j, x, &Disturbance::none())
    }

    /// The MPC command at sample `j` for measured state `x`, with the prediction and the
    /// reference shifted to hold under `disturbance` (offset-free tracking).
    pub fn command_to<V: Vehicle<NX, NU>>(
        &mut self,
        s: &Schedule<V, NX, NU>,
        j: usize,
        x: &SVector<f64, NX>,
        disturbance: &Disturbance,
    ) -> MpcOutcome<NU> {
        let started = Instant::now();
        let j = j.min(s.len() - 1);
        self.build(s, j, x, disturbance);
        let built = Instant::now();
        self.last_build_seconds = (built - started).as_secs_f64();
        if self.record {
            let (p, a, cones) = self.structure(s);
            self.recorded.push(Qp {
                p,
                q: self.q.clone(),
                a,
                b: self.b.clone(),
                cones,
                inputs: NU * self.n,
            });
        }
        let solving = Instant::now();
        let target = self.targets[0];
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
                match DefaultSolver::new(&p, &self.q, &a, &self.b, &cones, self.settings.clone()) {
                    Ok(mut solver) => {
                        solver.solve();
                        self.solver = Some(solver);
                        true
                    }
                    Err(_) => false,
                }
            }
        };
        self.last_solve_seconds = solving.elapsed().as_secs_f64();
        let mut outcome = MpcOutcome {
            u: s.lqr_to(j, x, &target),
            iterations: 0,
            solve_seconds: 0.0,
            fallback: true,
            obstacle_slack: 0.0,
        };
        if let (true, Some(solver)) = (solved, &self.solver) {
            outcome.iterations = solver.info.iterations;
            if matches!(
                solver.solution.status,
                SolverStatus::Solved | SolverStatus::AlmostSolved
            ) && solver.solution.x.iter().all(|v| v.is_finite())
            {
                let du = SVector::<f64, NU>::from_fn(|i, _| solver.solution.x[i]);
                outcome.obstacle_slack = solver.solution.x[NU * self.n..]
                    .iter()
                    .copied()
                    .fold(0.0, f64::max);
                outcome.u = s.settings.saturate(s.u[j] + target.du + du);
                outcome.fallback = false;
            }
        }
        if outcome.fallback {
            self.fallbacks += 1;
            // A failed solver may hold a bad state: start the next sample afresh.
            self.solver = None;
        }
        outcome.solve_seconds = started.elapsed().as_secs_f64();
        outcome
    }
}
