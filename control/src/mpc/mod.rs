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
//! The module's files: this one the types, the MPC's state and a sample's order of the paths
//! ([`Mpc::command_to`]); `condense` the QP of a sample (the free response, the bounds, the
//! condensed Hessian and gradient, the constraint rows and their fixed pattern); `paths` the
//! fast exact paths; `clarabel_qp` Clarabel's settings and solve.
//!
//! Condensing keeps the QP at `NU N` variables (issue 4 measured 0.34 ms condensed against
//! 0.84 ms sparse, states as variables, for N = 20; `benches/trackers.rs` measures ours). The Hessian is built in
//! `O(N^2)` with the backward recursion `M_i = Q + A_i' M_{i+1} A_i`. Clarabel keeps its
//! symbolic factorization between samples: the sparsity patterns are fixed at the first
//! sample (every upper-triangle entry of the Hessian, every lower-block-triangular entry of
//! the state-bound rows) and only values are updated afterwards.

use std::time::Instant;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, SupportedConeT};
use nalgebra::{SMatrix, SVector};
use quadload_physics::Vehicle;

use crate::active_set::{ActiveSet, Rows};
use crate::bounded::Bounded;
use crate::offset_free::{Disturbance, Target};
use crate::riccati::Riccati;
use crate::schedule::Schedule;

mod clarabel_qp;
mod condense;
mod paths;

pub use self::clarabel_qp::{clarabel_settings, clarabel_settings_1e8};
use self::condense::Recursion;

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
