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
//! ## Solving it: the fastest exact path first
//!
//! [`QpMethod::Fast`] (the default) tries, per sample, and reports in [`MpcOutcome::path`]:
//! 1. the unconstrained optimum by a Riccati recursion on the `NX x NX` blocks
//!    (`crate::riccati`, no condensing), accepted when every row holds: then it is the QP's
//!    optimum (the constraints are inactive, the problem strictly convex);
//! 2. otherwise the condensed QP, and a guess of the active input bounds (the previous
//!    sample's working set one step later, and the bounds the unconstrained optimum violates)
//!    improved by primal-dual steps (`crate::bounded`), accepted by the KKT conditions;
//! 3. otherwise the dual active-set method of Goldfarb and Idnani (`crate::active_set`) with
//!    the obstacle rows hard, accepted when each constrained step's multipliers stay within
//!    the slack's penalty;
//! 4. otherwise the softened QP with its slacks from a working set (`crate::soft`);
//! 5. otherwise Clarabel at sharp tolerances; only if that fails too, the saturated LQR.
//!
//! Each accepted path meets the KKT conditions of the whole QP, so every path gives the same
//! optimum (`tests/fast_mpc.rs` checks every QP of seven flights against Clarabel at sharp
//! tolerances, and flights flown with each). [`QpMethod::Clarabel`] solves every sample with
//! Clarabel (the reference).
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

use crate::active_set::{ActiveSet, ActiveSetError, Rows, FEASIBILITY};
use crate::bounded::Bounded;
use crate::obstacles::{constrained_steps, row_sample, ROWS_PER_STEP};
use crate::offset_free::{Disturbance, Target};
use crate::riccati::{Riccati, Step};
use crate::schedule::Schedule;
use crate::soft::{self, Slacks};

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
    /// Which path solved the QP.
    pub path: QpPath,
}

/// How the MPC solves its QPs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum QpMethod {
    /// The unconstrained optimum by a Riccati recursion when it satisfies every row, else the
    /// dual active-set method on the condensed QP, else Clarabel: each exact at its optimum.
    #[default]
    Fast,
    /// Clarabel on every sample (the reference the fast paths are tested against).
    Clarabel,
}

/// The path that solved one sample's QP (the MPC FMU's output `qp_path`), fastest first.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum QpPath {
    /// The unconstrained optimum (Riccati recursion) satisfied every row.
    Unconstrained = 0,
    /// A guess of the active input bounds, verified by the KKT conditions (`crate::bounded`).
    GuessedBounds = 1,
    /// The dual active-set method on the condensed QP (`crate::active_set`).
    ActiveSet = 2,
    /// The obstacle rows' slacks active: a working set on the softened QP (`crate::soft`).
    Softened = 3,
    /// Clarabel's interior-point method.
    Clarabel = 4,
    /// Every path failed: the saturated LQR input was applied.
    #[default]
    Fallback = 5,
}

impl QpPath {
    /// Every path, in the order of their numbers.
    pub const ALL: [QpPath; 6] = [
        Self::Unconstrained,
        Self::GuessedBounds,
        Self::ActiveSet,
        Self::Softened,
        Self::Clarabel,
        Self::Fallback,
    ];

    /// The path's name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::Unconstrained => "unconstrained",
            Self::GuessedBounds => "guessed bounds",
            Self::ActiveSet => "active set",
            Self::Softened => "softened rows",
            Self::Clarabel => "Clarabel",
            Self::Fallback => "fallback",
        }
    }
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

/// Working-set updates of the softened QP from the bounds' optimum (`soft::solve`) before
/// the better but dearer guess of the dual method: on the window flight with tight limits
/// the updates that succeed take 1 to 15, and 8 more cost about 80 us.
const FIRST_SOFT_UPDATES: usize = 8;

/// The room `b` of an unused obstacle row (all its input coefficients zero): never binding
/// (its slack is at least 0). Not larger: rows far from binding slow the interior-point
/// iterations (1e6 took 11.6 iterations per QP on the window flight, 1 m 8.4 to 10).
const INACTIVE_ROOM: f64 = 1.0;

pub struct Mpc<const NX: usize = 8, const NU: usize = 2> {
    n: usize,
    /// How the QPs are solved ([`QpMethod::Fast`] unless a caller wants Clarabel alone).
    pub method: QpMethod,
    riccati: Riccati<NX, NU>,
    active_set: ActiveSet,
    bounded: Bounded,
    /// Scratch: the guessed bound rows.
    guess: Vec<usize>,
    /// The condensed Hessian, dense with both triangles (active-set path).
    hessian: Vec<f64>,
    /// The rows with input entries, CSR (active-set path).
    rows: Rows,
    /// `A`'s CSC pattern, fixed once the constrained steps are known.
    pattern: (Vec<usize>, Vec<usize>),
    /// Scratch for the CSR transpose.
    row_fill: Vec<usize>,
    /// The previous sample's working set one step later (rows likely active now).
    hint: Vec<usize>,
    /// The free response `e_0 .. e_N` (no input deviation).
    e_free: Vec<SVector<f64, NX>>,
    /// The condensing recursions' vectors, kept between samples.
    recursion: Recursion<NX, NU>,
    /// The predicted steps with obstacle rows (decided at the QP's first sample: empty unless
    /// the schedule has a corridor and the settings ask for it).
    constrained: Vec<usize>,
    solver: Option<DefaultSolver<f64>>,
    /// Clarabel's settings ([`clarabel_settings`] unless a caller sets sharper ones: the
    /// solver is set up with them at its first use).
    pub clarabel: DefaultSettings<f64>,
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
    /// The last sample's solution: every input deviation `du_0 .. du_{N-1}` (empty after a
    /// fallback).
    pub solution: Vec<f64>,
    /// The last sample's obstacle slacks, one per constrained step (zeros where every row
    /// holds; empty without obstacle rows or after a fallback).
    pub slacks: Vec<f64>,
    /// When set, every sample's QP is appended to [`Mpc::recorded`].
    pub record: bool,
    pub recorded: Vec<Qp>,
}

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
    pub fn new(horizon: usize) -> Self {
        let settings = clarabel_settings();
        Self {
            n: horizon,
            method: QpMethod::Fast,
            riccati: Riccati::default(),
            active_set: ActiveSet::default(),
            bounded: Bounded::default(),
            guess: Vec::new(),
            hessian: Vec::new(),
            rows: Rows::default(),
            pattern: (Vec::new(), Vec::new()),
            row_fill: Vec::new(),
            hint: Vec::new(),
            e_free: Vec::with_capacity(horizon + 1),
            recursion: Recursion::default(),
            solution: Vec::with_capacity(NU * horizon),
            slacks: Vec::new(),
            constrained: Vec::new(),
            solver: None,
            clarabel: settings,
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

    /// The horizon `N` (samples).
    pub fn horizon(&self) -> usize {
        self.n
    }

    /// The rows of the QP the next sample starts from: this sample's working set one step
    /// later (empty after an unconstrained sample, a fallback, or none yet). Beside the
    /// fallback count it is all a sample leaves for the next one (Clarabel's solver, kept
    /// between samples, gives the same iterates when set up again), so a controller restored
    /// with it continues bit for bit.
    pub fn warm_start(&self) -> &[usize] {
        &self.hint
    }

    /// Starts the next sample's QP from `rows` (what [`Mpc::warm_start`] gave).
    pub fn set_warm_start(&mut self, rows: &[usize]) {
        self.hint.clear();
        self.hint.extend_from_slice(rows);
    }

    /// `Gamma_{i,l}` (effect of `du_l` on `e_i`, `1 <= i <= N`, `l < i`), row-major by `i`.
    fn gamma_index(&self, i: usize, l: usize) -> usize {
        (i - 1) * self.n + l
    }

    /// The parts of sample `j`'s QP that every solution path needs: the shifted targets,
    /// the free response, every row's bound `b` and the obstacle rows' samples.
    fn prepare<V: Vehicle<NX, NU>>(
        &mut self,
        s: &Schedule<V, NX, NU>,
        j: usize,
        x: &SVector<f64, NX>,
        disturbance: &Disturbance,
    ) {
        let n = self.n;
        let last = s.len() - 1;
        let at = |i: usize| (j + i).min(last);
        if self.solver.is_none() && self.constrained.is_empty() {
            self.constrained = if s.has_obstacle_rows() {
                constrained_steps(n).collect()
            } else {
                Vec::new()
            };
        }
        // Free response e_free_i (no input deviation), i = 0..N.
        // The error is taken from the reference shifted, at every predicted sample, to the
        // equilibrium under the estimated force (`offset_free`): then the shifted error obeys
        // the same dynamics with the residual `r_i + dx_s(i) - dx_s(i + 1)`.
        self.targets.clear();
        for i in 0..=n {
            self.targets.push(disturbance.target(s, at(i)));
        }
        self.e_free.clear();
        self.e_free.push(x - s.x[at(0)] - self.targets[0].dx);
        for i in 0..n {
            let next = s.a[at(i)] * self.e_free[i] + self.step_residual(s, j, i);
            self.e_free.push(next);
        }
        // Bounds: input bounds, then the optional pitch bounds, the obstacle rows and the
        // slacks' own rows.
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
        if let Some(phi_max) = set.phi_q_max {
            for (i, e) in self.e_free.iter().enumerate().skip(1) {
                let phi_ref = s.x[at(i)][V::PITCH] + self.targets[i].dx[V::PITCH] + e[V::PITCH];
                self.b.push(phi_max - phi_ref);
                self.b.push(phi_max + phi_ref);
            }
        }
        // The rows of each constrained step come from the reference sample nearest in space
        // to the step's predicted load position (`obstacles::row_sample`): where the vehicle
        // lags its reference, the rows of where it is, not of where the reference is.
        self.row_samples.clear();
        for &i in &self.constrained {
            let predicted = s.x[at(i)] + self.e_free[i] + self.targets[i].dx;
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
        self.b
            .extend(std::iter::repeat_n(0.0, self.constrained.len()));
    }

    /// The affine term of predicted step `i` of sample `j`: the model's residual, and the
    /// move of the shifted reference (offset-free tracking).
    fn step_residual<V: Vehicle<NX, NU>>(
        &self,
        s: &Schedule<V, NX, NU>,
        j: usize,
        i: usize,
    ) -> SVector<f64, NX> {
        let at = (j + i).min(s.len() - 1);
        s.residual[at] + self.targets[i].dx - self.targets[i + 1].dx
    }

    /// The condensed QP of sample `j` (after [`Mpc::prepare`]): Hessian, gradient and the
    /// constraint matrix's values, as Clarabel and the active-set solver take them.
    fn condense<V: Vehicle<NX, NU>>(&mut self, s: &Schedule<V, NX, NU>, j: usize) {
        let n = self.n;
        let last = s.len() - 1;
        let at = |i: usize| (j + i).min(last);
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
        let e_free = &self.e_free;
        // Backward recursions: M_i (cost-to-go of e_i) and lambda_i = M-weighted free response.
        let p_term = s.p[at(n)];
        // The recursions' vectors are kept between samples (no allocation per sample).
        let Recursion {
            mut m,
            mut lambda,
            mut mb,
        } = std::mem::take(&mut self.recursion);
        m.resize(n + 1, SMatrix::zeros());
        lambda.resize(n + 1, SVector::zeros());
        m[n] = p_term;
        lambda[n] = p_term * e_free[n];
        for i in (1..n).rev() {
            m[i] = s.q + s.a[at(i)].transpose() * m[i + 1] * s.a[at(i)];
            lambda[i] = s.q * e_free[i] + s.a[at(i)].transpose() * lambda[i + 1];
        }
        // Hessian (upper triangle, column-major) and gradient of 0.5 du' P du + q' du.
        let nv = NU * n;
        self.p_values.clear();
        mb.clear();
        mb.extend((0..n).map(|mm| m[mm + 1] * s.b[at(mm)]));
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
        self.recursion = Recursion { m, lambda, mb };
        let constrained = std::mem::take(&mut self.constrained);
        self.q.extend(std::iter::repeat_n(
            s.settings.obstacle_penalty,
            constrained.len(),
        ));
        // A in CSC order: column v has its +1 and -1 bound rows, then pitch rows i > l, then
        // obstacle rows i > l; a slack column its obstacle rows, then its own bound row.
        let set = &s.settings;
        self.a_values.clear();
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

    /// Where each kind of row starts in `A x <= b`.
    fn layout<V: Vehicle<NX, NU>>(&self, s: &Schedule<V, NX, NU>) -> Layout {
        let n = self.n;
        let nu = NU * n;
        let pitch = s.settings.phi_q_max.is_some();
        let obstacle = 2 * nu + if pitch { 2 * n } else { 0 };
        let slack = obstacle + ROWS_PER_STEP * self.constrained.len();
        Layout {
            pitch: pitch.then_some(2 * nu),
            obstacle,
            slack,
            rows: slack + self.constrained.len(),
        }
    }

    /// The CSC pattern (column pointers, row indices) of `A`, in the order of
    /// [`Mpc::condense`]'s values.
    fn constraint_pattern<V: Vehicle<NX, NU>>(
        &self,
        s: &Schedule<V, NX, NU>,
    ) -> (Vec<usize>, Vec<usize>) {
        let n = self.n;
        let nu = NU * n;
        let layout = self.layout(s);
        let mut colptr = vec![0];
        let mut rowval = Vec::new();
        for col in 0..nu {
            let l = col / NU;
            rowval.push(col);
            rowval.push(nu + col);
            if let Some(pitch) = layout.pitch {
                for i in l + 1..=n {
                    rowval.push(pitch + 2 * (i - 1));
                    rowval.push(pitch + 2 * (i - 1) + 1);
                }
            }
            for (q, _) in self.constrained.iter().enumerate().filter(|(_, &i)| i > l) {
                rowval.extend((0..ROWS_PER_STEP).map(|k| layout.obstacle + ROWS_PER_STEP * q + k));
            }
            colptr.push(rowval.len());
        }
        for q in 0..self.constrained.len() {
            rowval.extend((0..ROWS_PER_STEP).map(|k| layout.obstacle + ROWS_PER_STEP * q + k));
            rowval.push(layout.slack + q);
            colptr.push(rowval.len());
        }
        (colptr, rowval)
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
        let Layout { rows: m, .. } = self.layout(s);
        let (colptr, rowval) = self.constraint_pattern(s);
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
        self.prepare(s, j, x, disturbance);
        let fast = self.method == QpMethod::Fast;
        let mut solved = None;
        let mut solving = Instant::now();
        self.solution.clear();
        self.slacks.clear();
        if fast && self.riccati_accepts(s, j) {
            self.solution
                .extend(self.riccati.du.iter().flat_map(|d| d.iter().copied()));
            solved = Some(Solved {
                du: self.riccati.du[0],
                path: QpPath::Unconstrained,
                iterations: 0,
                obstacle_slack: 0.0,
            });
            self.hint.clear();
        }
        if solved.is_none() || self.record {
            let condensing = Instant::now();
            self.condense(s, j);
            solving = Instant::now();
            self.last_build_seconds = (condensing - started).as_secs_f64();
        } else {
            self.last_build_seconds = (solving - started).as_secs_f64();
        }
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
        if solved.is_none() && fast {
            solved = self.active_set_solution(s);
        }
        if solved.is_none() {
            solved = self.clarabel_solution(s);
        }
        self.last_solve_seconds = solving.elapsed().as_secs_f64();
        let target = self.targets[0];
        let mut outcome = MpcOutcome {
            u: s.lqr_to(j, x, &target),
            iterations: 0,
            solve_seconds: 0.0,
            fallback: true,
            obstacle_slack: 0.0,
            path: QpPath::Fallback,
        };
        match solved {
            Some(solved) => {
                // The fast paths other than the softened one hold every slack at zero.
                if self.slacks.is_empty() {
                    self.slacks.resize(self.constrained.len(), 0.0);
                }
                outcome.u = s.settings.saturate(s.u[j] + target.du + solved.du);
                outcome.iterations = solved.iterations;
                outcome.obstacle_slack = solved.obstacle_slack;
                outcome.path = solved.path;
                outcome.fallback = false;
            }
            None => {
                self.fallbacks += 1;
                // A failed solver may hold a bad state: start the next sample afresh.
                self.solver = None;
            }
        }
        outcome.solve_seconds = started.elapsed().as_secs_f64();
        outcome
    }

    /// The unconstrained optimum by the Riccati recursion (`crate::riccati`), kept in
    /// `self.riccati` when it satisfies every row of the QP (then it is the QP's exact
    /// optimum, with every slack zero).
    fn riccati_accepts<V: Vehicle<NX, NU>>(&mut self, s: &Schedule<V, NX, NU>, j: usize) -> bool {
        let n = self.n;
        let last = s.len() - 1;
        let at = |i: usize| (j + i).min(last);
        let mut riccati = std::mem::take(&mut self.riccati);
        let solved = riccati.solve(
            n,
            |i| Step {
                a: &s.a[at(i)],
                b: &s.b[at(i)],
                c: self.step_residual(s, j, i),
            },
            &s.q,
            &s.r,
            &s.p[at(n)],
            &self.e_free[0],
        );
        self.riccati = riccati;
        if solved.is_none() {
            return false;
        }
        let (du, e) = (&self.riccati.du, &self.riccati.e);
        let b = &self.b;
        let nu = NU * n;
        let holds = |value: f64, row: usize| value <= b[row] + FEASIBILITY;
        for (i, d) in du.iter().enumerate() {
            for c in 0..NU {
                if !(holds(d[c], i * NU + c) && holds(-d[c], nu + i * NU + c)) {
                    return false;
                }
            }
        }
        let layout = self.layout(s);
        if let Some(pitch) = layout.pitch {
            for (i, (e, free)) in e.iter().zip(&self.e_free).enumerate().skip(1) {
                let moved = e[V::PITCH] - free[V::PITCH];
                let row = pitch + 2 * (i - 1);
                if !(holds(moved, row) && holds(-moved, row + 1)) {
                    return false;
                }
            }
        }
        for (q, (&i, &m)) in self.constrained.iter().zip(&self.row_samples).enumerate() {
            let moved = e[i] - self.e_free[i];
            for (k, row) in s.obstacles[m].iter().take(ROWS_PER_STEP).enumerate() {
                if !holds(
                    row.gradient.dot(&moved),
                    layout.obstacle + ROWS_PER_STEP * q + k,
                ) {
                    return false;
                }
            }
        }
        true
    }

    /// The condensed QP's optimum by the dual active-set method (`crate::active_set`), with
    /// the obstacle rows held hard: that is the optimum of the softened QP too when each
    /// constrained step's multipliers sum to at most the slack's penalty (then a zero slack
    /// satisfies the slack's KKT condition). `None` otherwise, or when the method fails.
    fn active_set_solution<V: Vehicle<NX, NU>>(
        &mut self,
        s: &Schedule<V, NX, NU>,
    ) -> Option<Solved<NU>> {
        let nv = NU * self.n;
        let layout = self.layout(s);
        // The Hessian, both triangles (`p_values` is the upper one, column by column).
        self.hessian.clear();
        self.hessian.resize(nv * nv, 0.0);
        let mut k = 0;
        for col in 0..nv {
            for row in 0..=col {
                self.hessian[col * nv + row] = self.p_values[k];
                self.hessian[row * nv + col] = self.p_values[k];
                k += 1;
            }
        }
        // The rows with input entries, CSR; the slacks' own rows (`-s <= 0`) drop out with
        // the slacks held at zero.
        if self.pattern.0.is_empty() {
            self.pattern = self.constraint_pattern(s);
        }
        let (colptr, rowval) = &self.pattern;
        let rows = &mut self.rows;
        rows.clear();
        let m = layout.slack;
        let count = &mut self.row_fill;
        count.clear();
        count.resize(m + 1, 0);
        for &r in &rowval[..colptr[nv]] {
            count[r + 1] += 1;
        }
        for r in 0..m {
            count[r + 1] += count[r];
        }
        rows.start.clone_from(count);
        rows.column.resize(colptr[nv], 0);
        rows.value.resize(colptr[nv], 0.0);
        for col in 0..nv {
            let entries = colptr[col]..colptr[col + 1];
            for (&r, &value) in rowval[entries.clone()].iter().zip(&self.a_values[entries]) {
                let at = count[r];
                rows.column[at] = col;
                rows.value[at] = value;
                count[r] += 1;
            }
        }
        rows.bound.extend_from_slice(&self.b[..m]);
        // The guess: the previous working set's bound rows one step later, and the bounds the
        // unconstrained optimum violates.
        self.guess.clear();
        self.guess
            .extend(self.hint.iter().copied().filter(|&r| r < 2 * nv));
        if self.riccati.du.len() == self.n {
            for (i, du) in self.riccati.du.iter().flat_map(|d| d.iter()).enumerate() {
                let taken = self.guess.contains(&i) || self.guess.contains(&(nv + i));
                if !taken && *du > self.b[i] + FEASIBILITY {
                    self.guess.push(i);
                } else if !taken && -du > self.b[nv + i] + FEASIBILITY {
                    self.guess.push(nv + i);
                }
            }
        }
        if self
            .bounded
            .solve(&self.hessian, &self.q[..nv], &self.rows, &self.guess)
        {
            self.hint.clear();
            self.guess.clear();
            self.bounded.active_rows(&mut self.guess);
            self.hint.extend(
                self.guess
                    .iter()
                    .filter_map(|&r| shift_row(r, nv, &layout, NU)),
            );
            self.solution.extend_from_slice(&self.bounded.x);
            return Some(Solved {
                du: SVector::from_fn(|i, _| self.bounded.x[i]),
                path: QpPath::GuessedBounds,
                iterations: self.bounded.guesses,
                obstacle_slack: 0.0,
            });
        }
        // The bounds' optimum violates only obstacle rows: the softened QP from the bounds'
        // working set with those rows held (slacks at zero to start).
        let steps = self.constrained.len();
        let obstacle_rows = layout.obstacle..layout.slack;
        if steps > 0
            && !self.bounded.violated.is_empty()
            && self
                .bounded
                .violated
                .iter()
                .all(|r| obstacle_rows.contains(r))
        {
            self.guess.clear();
            self.bounded.active_rows(&mut self.guess);
            // The most violated row only: the updates add the others where needed (all at
            // once can leave the working set without a solution).
            let rows = &self.rows;
            let x = &self.bounded.x;
            let excess = |r: usize| rows.dot(r, x) - rows.bound[r];
            if let Some(&worst) = self
                .bounded
                .violated
                .iter()
                .max_by(|&&a, &&b| excess(a).total_cmp(&excess(b)))
            {
                self.guess.push(worst);
            }
            let guess = std::mem::take(&mut self.guess);
            let no_free = vec![false; steps];
            let solved = self.soft_solution(
                &layout,
                nv,
                s.settings.obstacle_penalty,
                &guess,
                &no_free,
                FIRST_SOFT_UPDATES,
            );
            self.guess = guess;
            self.hint.clear();
            if solved.is_some() {
                return solved;
            }
            // The softened QP from the dual method's working set on it (the hard rows cannot
            // be the answer: the bounds' optimum already violates them).
            return self.softened_from_regularized(&layout, nv, s.settings.obstacle_penalty);
        }
        let solved = self
            .active_set
            .solve(&self.hessian, &self.q[..nv], &self.rows, &self.hint);
        // The next sample's hint: this working set one step later.
        self.hint.clear();
        let penalty = s.settings.obstacle_penalty;
        // The hard rows' optimum is the softened QP's when each constrained step's
        // multipliers sum to at most the penalty (a zero slack then meets its KKT condition).
        let exceeded = match solved {
            Ok(()) => (0..steps).any(|q| {
                let base = layout.obstacle + ROWS_PER_STEP * q;
                let pull: f64 = (base..base + ROWS_PER_STEP)
                    .map(|r| self.active_set.multiplier(r))
                    .sum();
                pull > penalty
            }),
            Err(ActiveSetError::Infeasible { .. }) if steps > 0 => true,
            Err(_) => return None,
        };
        if exceeded {
            return self.softened_from_regularized(&layout, nv, penalty);
        }
        self.hint.extend(
            self.active_set
                .working
                .iter()
                .filter_map(|&r| shift_row(r, nv, &layout, NU)),
        );
        self.solution.extend_from_slice(&self.active_set.x);
        Some(Solved {
            du: SVector::from_fn(|i, _| self.active_set.x[i]),
            path: QpPath::ActiveSet,
            iterations: self.active_set.iterations,
            obstacle_slack: 0.0,
        })
    }

    /// The softened QP from the working set of the dual method on it with a tiny slack
    /// curvature (`soft::guess`).
    fn softened_from_regularized(
        &mut self,
        layout: &Layout,
        nv: usize,
        penalty: f64,
    ) -> Option<Solved<NU>> {
        let of_row = self.slack_of_row(layout);
        let slacks = Slacks {
            of_row: &of_row,
            count: self.constrained.len(),
            penalty,
        };
        let (held, free) = soft::guess(
            &self.hessian,
            &self.q[..nv],
            &self.rows,
            &slacks,
            &mut self.active_set,
        )?;
        self.soft_solution(layout, nv, penalty, &held, &free, soft::MAX_UPDATES)
    }

    /// For each row of the QP (CSR, without the slacks' own rows), the slack it has.
    fn slack_of_row(&self, layout: &Layout) -> Vec<Option<usize>> {
        (0..self.rows.len())
            .map(|r| {
                (layout.obstacle..layout.slack)
                    .contains(&r)
                    .then(|| (r - layout.obstacle) / ROWS_PER_STEP)
            })
            .collect()
    }

    /// The softened QP (`crate::soft`) from the working set `held` with the slacks of `free`
    /// off their bounds.
    fn soft_solution(
        &mut self,
        layout: &Layout,
        nv: usize,
        penalty: f64,
        held: &[usize],
        free: &[bool],
        max_updates: usize,
    ) -> Option<Solved<NU>> {
        let of_row = self.slack_of_row(layout);
        let slacks = Slacks {
            of_row: &of_row,
            count: free.len(),
            penalty,
        };
        let solution = soft::solve(
            &self.hessian,
            &self.q[..nv],
            &self.rows,
            &slacks,
            held,
            free,
            max_updates,
        )?;
        self.solution.extend_from_slice(&solution.x);
        self.slacks.extend_from_slice(&solution.s);
        Some(Solved {
            du: SVector::from_fn(|i, _| solution.x[i]),
            path: QpPath::Softened,
            iterations: solution.updates,
            obstacle_slack: solution.s.iter().copied().fold(0.0, f64::max),
        })
    }

    /// The QP by Clarabel (the robust path and the reference): its solver keeps the symbolic
    /// factorization between samples.
    fn clarabel_solution<V: Vehicle<NX, NU>>(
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

/// Row `r` of a sample's QP one step later (the next sample's row for the same constraint),
/// `None` for the first step's rows and the obstacle rows (they hold at every second step).
fn shift_row(r: usize, nv: usize, layout: &Layout, nu: usize) -> Option<usize> {
    if r < 2 * nv {
        (r % nv >= nu).then(|| r - nu)
    } else {
        match layout.pitch {
            Some(pitch) if r < layout.obstacle && r >= pitch + 2 => Some(r - 2),
            _ => None,
        }
    }
}

/// The condensing recursions' `M_i` (cost-to-go of `e_i`), `lambda_i` (the `M`-weighted free
/// response) and `M_{i+1} B_i`.
struct Recursion<const NX: usize, const NU: usize> {
    m: Vec<SMatrix<f64, NX, NX>>,
    lambda: Vec<SVector<f64, NX>>,
    mb: Vec<SMatrix<f64, NX, NU>>,
}

impl<const NX: usize, const NU: usize> Default for Recursion<NX, NU> {
    fn default() -> Self {
        Self {
            m: Vec::new(),
            lambda: Vec::new(),
            mb: Vec::new(),
        }
    }
}

/// Where each kind of row starts in the QP's `A x <= b` (bound rows `+du`, `-du` first).
struct Layout {
    pitch: Option<usize>,
    obstacle: usize,
    slack: usize,
    rows: usize,
}

/// A sample's solution from one path.
struct Solved<const NU: usize> {
    du: SVector<f64, NU>,
    path: QpPath,
    iterations: u32,
    obstacle_slack: f64,
}
