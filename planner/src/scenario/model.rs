//! The validated scenario: what the planner works from, with the defaults of the omitted
//! fields applied.

use quadload_physics::{Link, Params, State};

use crate::geometry::{BoxBody, Point};
use crate::world::{Obstacle, World};

/// Default `bounds.phi_Q_max` (rad).
pub const DEFAULT_PHI_Q_MAX: f64 = 1.5;
/// Default `bounds.T_min` as a fraction of the load's weight `m_L g`.
pub const DEFAULT_T_MIN_FRACTION: f64 = 0.05;
/// Default `bodies.link.diameter` (m): the link's collision box is this wide.
pub const DEFAULT_LINK_DIAMETER: f64 = 0.01;
/// Default `solver.max_iter`.
pub const DEFAULT_MAX_ITER: i32 = 3000;
/// Default `solver.tol`.
pub const DEFAULT_TOL: f64 = 1e-8;
/// Default `solver.print_level`.
pub const DEFAULT_PRINT_LEVEL: i32 = 0;

/// A validated planning scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Short name (`name`).
    pub name: String,
    /// Free text (`description`, empty when omitted).
    pub description: String,
    /// Vehicle parameters (`[vehicle]`, defaults [`Params::default`]).
    pub params: Params,
    /// Box centred at the quadrotor `(y_Q, z_Q)`, rotated by `phi_Q`.
    pub quad_body: BoxBody,
    /// Box centred at the load `(y_L, z_L)`, rotated by `phi_L`.
    pub load_body: BoxBody,
    /// The link's collision box: `bodies.link.diameter` wide (default
    /// [`DEFAULT_LINK_DIAMETER`]) and `l` long, centred halfway between the load and the
    /// quadrotor, along the link (rotated by `phi_L`).
    pub link_body: BoxBody,
    /// Convex obstacles, in file order.
    pub obstacles: Vec<Obstacle>,
    /// Initial state (omitted components are 0).
    pub start: State,
    /// Final state (omitted components are 0).
    pub goal: State,
    /// State and input bounds.
    pub bounds: Bounds,
    /// Discretization, cost and clearance.
    pub problem: ProblemSettings,
    /// Intermediate load positions `[y_L, z_L]` for the warm start, in order. The full
    /// initial path is start load position, these points, goal load position. `None`: the
    /// planner searches a path itself.
    pub waypoints: Option<Vec<Point>>,
    /// IPOPT options.
    pub solver: SolverSettings,
    /// FNV-1a 64-bit hash of the file's bytes, 16 lowercase hex digits.
    pub hash: String,
}

/// Bounds on the inputs and the state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// Minimum thrust per rotor (N), `F_min >= 0`.
    pub f_min: f64,
    /// Maximum thrust per rotor (N), `F_max > F_min`.
    pub f_max: f64,
    /// `|phi_Q| <= phi_q_max` (rad); default 1.5.
    pub phi_q_max: f64,
    /// `|dphi_Q| <= dphi_q_max` (rad/s); `f64::INFINITY` (no bound) when omitted.
    pub dphi_q_max: f64,
    /// `|phi_L| <= phi_l_max` (rad) when given.
    pub phi_l_max: Option<f64>,
    /// Minimum cable tension (N); default `0.05 m_L g`. Meaningless for a rod (the planner
    /// ignores it when `params.link` is [`Link::RigidRod`]).
    pub t_min: f64,
    /// `[y_min, y_max]` of the world box that both the load and the quadrotor stay inside.
    pub world_y: [f64; 2],
    /// `[z_min, z_max]` of the world box.
    pub world_z: [f64; 2],
}

impl Bounds {
    /// `true` when `p` lies in the world box (closed).
    pub fn world_contains(&self, p: Point) -> bool {
        (self.world_y[0]..=self.world_y[1]).contains(&p[0])
            && (self.world_z[0]..=self.world_z[1]).contains(&p[1])
    }
}

/// Discretization, cost weights and clearance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProblemSettings {
    /// Number of knots `N >= 2` (the time step is `h = T / N`).
    pub n: usize,
    /// Weight of the final time `T` in the cost.
    pub q1: f64,
    /// Weight of `T^2`.
    pub q2: f64,
    /// Input weight: cost term `sum_k (u_k - u_hover)' R (u_k - u_hover)`; symmetric PSD.
    pub r: [[f64; 2]; 2],
    /// Minimum distance between each body and each obstacle (m).
    pub d_min: f64,
    /// Lower bound on the time step `h` (s), `> 0`.
    pub h_min: f64,
    /// Upper bound on the time step `h` (s), `> h_min`.
    pub h_max: f64,
}

/// IPOPT options.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverSettings {
    /// `max_iter` (default 3000).
    pub max_iter: i32,
    /// `tol` (default 1e-8).
    pub tol: f64,
    /// `print_level`, 0 to 12 (default 0).
    pub print_level: i32,
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self {
            max_iter: DEFAULT_MAX_ITER,
            tol: DEFAULT_TOL,
            print_level: DEFAULT_PRINT_LEVEL,
        }
    }
}

impl Scenario {
    /// Where the bodies and the obstacles are (placed boxes, link, clearance).
    pub fn world(&self) -> World<'_> {
        World {
            params: &self.params,
            quad_body: &self.quad_body,
            load_body: &self.load_body,
            link_body: &self.link_body,
            obstacles: &self.obstacles,
        }
    }
}

/// A short human-readable summary (name, hash, sizes), for logs.
impl std::fmt::Display for Scenario {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} ({}): {} obstacle(s), N = {}, link = {}",
            self.name,
            self.hash,
            self.obstacles.len(),
            self.problem.n,
            match self.params.link {
                Link::Cable => "cable",
                Link::RigidRod => "rod",
            }
        )
    }
}
