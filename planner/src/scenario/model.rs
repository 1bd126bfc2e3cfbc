//! The validated scenario: what the planner works from, with the defaults of the omitted
//! fields applied.

use nalgebra::SVector;
use quadload_physics::bodies::BodyKind;
use quadload_physics::quadrotor::QuadrotorParams;
use quadload_physics::vehicle::Vehicle;
use quadload_physics::{Link, Params};

use crate::geometry::{BoxBody, Point};
use crate::robust::{Envelope, PlanMargins};
use crate::vehicle::PlannedVehicle;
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

/// A validated planning scenario of vehicle `V` (by default the quadrotor with a load).
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario<V = Params, const NX: usize = 8, const NU: usize = 2> {
    /// Short name (`name`).
    pub name: String,
    /// Free text (`description`, empty when omitted).
    pub description: String,
    /// Vehicle parameters (`[vehicle]`, defaults those of the vehicle's `Default`).
    pub params: V,
    /// The vehicle's bodies, in its order ([`Vehicle::BODIES`]), each a box in its own frame
    /// (a point is a box of no extent). For the load vehicle: the quadrotor's box (centred
    /// at `(y_Q, z_Q)`, rotated by `phi_Q`), the load's (at `(y_L, z_L)`, rotated by
    /// `phi_L`) and the link's, `bodies.link.diameter` wide (default
    /// [`DEFAULT_LINK_DIAMETER`]) and `l` long, centred halfway between the load and the
    /// quadrotor, along the link.
    pub bodies: Vec<(BodyKind, BoxBody)>,
    /// Convex obstacles, in file order.
    pub obstacles: Vec<Obstacle>,
    /// Initial state (omitted components are 0).
    pub start: SVector<f64, NX>,
    /// Final state (omitted components are 0).
    pub goal: SVector<f64, NX>,
    /// State and input bounds.
    pub bounds: Bounds,
    /// Discretization, cost and clearance.
    pub problem: ProblemSettings,
    /// Intermediate positions (of the load, for the load vehicle) `[y, z]` for the warm start, in order. The full
    /// initial path is start load position, these points, goal load position. `None`: the
    /// planner searches a path itself.
    pub waypoints: Option<Vec<Point>>,
    /// IPOPT options.
    pub solver: SolverSettings,
    /// FNV-1a 64-bit hash of the file's bytes, 16 lowercase hex digits.
    pub hash: String,
    /// Margins beyond `d_min` and `T_min` (`[margins]`, or picked by the rule from
    /// `[envelope]`, or set by `quadload plan --clearance-margin/--tension-margin/--envelope`;
    /// zero when the file has neither table): [`crate::robust`].
    pub margins: PlanMargins,
    /// The disturbance envelope the margins were picked for, when they were.
    pub envelope: Option<Envelope>,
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
    /// ignores it when `params.link` is [`Link::RigidRod`]) and for a vehicle without a
    /// cable (0 there).
    pub t_min: f64,
    /// `[y_min, y_max]` of the world box that every body stays inside.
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

impl<V: Vehicle<NX, NU>, const NX: usize, const NU: usize> Scenario<V, NX, NU> {
    /// Where the bodies and the obstacles are (placed boxes, clearance).
    pub fn world(&self) -> World<'_, V, NX, NU> {
        World {
            params: &self.params,
            bodies: &self.bodies,
            obstacles: &self.obstacles,
        }
    }

    /// The box of `body`, if the vehicle has it.
    pub fn body(&self, body: BodyKind) -> Option<&BoxBody> {
        self.bodies.iter().find(|(b, _)| *b == body).map(|(_, b)| b)
    }
}

/// A scenario of any vehicle the planner knows, as `vehicle.kind` in the file chooses it.
#[derive(Clone, Debug, PartialEq)]
pub enum AnyScenario {
    /// `kind = "load"` (the default): the quadrotor with a cable-suspended load.
    Load(Scenario),
    /// `kind = "quadrotor"`: the plain planar quadrotor.
    Quadrotor(Scenario<QuadrotorParams, 6, 2>),
}

/// Something done with a scenario of whichever vehicle: the one place that turns the
/// file's vehicle into a type ([`AnyScenario::run`]).
pub trait ForVehicle {
    type Output;
    fn run<V: PlannedVehicle<NX, NU, NR>, const NX: usize, const NU: usize, const NR: usize>(
        self,
        scenario: Scenario<V, NX, NU>,
    ) -> Self::Output;
}

impl AnyScenario {
    /// Runs `task` on the scenario, typed by its vehicle.
    pub fn run<T: ForVehicle>(self, task: T) -> T::Output {
        match self {
            AnyScenario::Load(scenario) => task.run(scenario),
            AnyScenario::Quadrotor(scenario) => task.run(scenario),
        }
    }

    /// Sets the margins the plan keeps (replacing the file's), after
    /// [`crate::scenario::check_margins`]; `envelope` is what they were picked for, if
    /// anything.
    pub fn set_margins(
        &mut self,
        margins: PlanMargins,
        envelope: Option<Envelope>,
    ) -> Result<(), crate::scenario::MarginProblem> {
        match self {
            AnyScenario::Load(scenario) => {
                crate::scenario::check_margins(scenario, margins)?;
                scenario.margins = margins;
                scenario.envelope = envelope;
            }
            AnyScenario::Quadrotor(scenario) => {
                crate::scenario::check_margins(scenario, margins)?;
                scenario.margins = margins;
                scenario.envelope = envelope;
            }
        }
        Ok(())
    }

    /// The load on its cable, for [`Envelope::margins`]; `None` for a vehicle without one.
    pub fn pendulum(&self) -> Option<crate::robust::Pendulum> {
        match self {
            AnyScenario::Load(scenario) => Some(crate::robust::Pendulum {
                l: scenario.params.l,
                m_l: scenario.params.m_l,
                g: scenario.params.g,
            }),
            AnyScenario::Quadrotor(_) => None,
        }
    }

    /// The margins the plan keeps.
    pub fn margins(&self) -> PlanMargins {
        match self {
            AnyScenario::Load(scenario) => scenario.margins,
            AnyScenario::Quadrotor(scenario) => scenario.margins,
        }
    }

    /// The scenario's `name`.
    pub fn name(&self) -> &str {
        match self {
            AnyScenario::Load(scenario) => &scenario.name,
            AnyScenario::Quadrotor(scenario) => &scenario.name,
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
