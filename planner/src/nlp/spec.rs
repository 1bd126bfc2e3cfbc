//! The data of the NLP, independent of the scenario file format: the vehicle, bounds, cost
//! weights, the bodies as `{y : G y <= g}` in their own frames and the obstacles as
//! `{y : A y <= b}`.

use nalgebra::SVector;
use quadload_physics::bodies;
pub use quadload_physics::bodies::BodyKind;
pub use quadload_physics::taut::body_pose;
use quadload_physics::Params;

/// Number of state components of the quadrotor with a load.
pub const NX: usize = 8;
/// Number of inputs (rotor thrusts).
pub const NU: usize = 2;

/// A body box `{y : G y <= g}` in its own frame, with `G` the rows `(1,0), (0,1), (-1,0),
/// (0,-1)` of an axis-aligned box (`g` its four half-extents).
#[derive(Clone, Debug)]
pub struct BodySpec {
    pub kind: BodyKind,
    pub g_matrix: [[f64; 2]; 4],
    pub g_vector: [f64; 4],
    /// The clearance this body keeps beyond `d_min` ([`crate::robust::PlanMargins::of`];
    /// 0 for the plain problem).
    pub clearance_margin: f64,
}

impl BodySpec {
    /// The box's corners in its own frame (`G` as documented on [`BodySpec`]).
    pub fn corners(&self) -> [[f64; 2]; 4] {
        bodies::corners(&self.g_vector)
    }
}

/// An obstacle `{y : A y <= b}`.
#[derive(Clone, Debug)]
pub struct ObstacleSpec {
    pub a: Vec<[f64; 2]>,
    pub b: Vec<f64>,
}

/// Everything the NLP of vehicle `V` needs, independent of the scenario file format.
#[derive(Clone, Debug)]
pub struct NlpSpec<V = Params, const NX: usize = 8, const NU: usize = 2> {
    /// The vehicle.
    pub params: V,
    pub n: usize,
    pub q1: f64,
    pub q2: f64,
    pub r: [[f64; NU]; NU],
    pub d_min: f64,
    pub h_min: f64,
    pub h_max: f64,
    pub f_min: f64,
    pub f_max: f64,
    pub phi_q_max: f64,
    pub dphi_q_max: f64,
    /// `|swing| <=` this ([`crate::vehicle::PlannedVehicle::SWING`]), when given.
    pub phi_l_max: Option<f64>,
    /// Minimum tension; `None` for a rod or a vehicle without a cable.
    pub t_min: Option<f64>,
    pub world_y: [f64; 2],
    pub world_z: [f64; 2],
    /// The box corners' rows keep this far inside the world box at the knots (m), so that
    /// between knots, where the rows do not reach, the corners stay inside it.
    pub world_margin: f64,
    pub start: SVector<f64, NX>,
    pub goal: SVector<f64, NX>,
    pub bodies: Vec<BodySpec>,
    pub obstacles: Vec<ObstacleSpec>,
    /// Also impose the collision constraints between knots (at
    /// [`crate::nlp::BETWEEN_KNOT_SITES`] of every interval).
    pub midpoints: bool,
}

/// RK4 steps per interval of the dynamics constraints: `Phi` is this many classic RK4 steps
/// of `h / SUBSTEPS` (the reference crate's interpolation between knots uses the same).
pub const SUBSTEPS: usize = quadload_reference::RK4_SUBSTEPS;
