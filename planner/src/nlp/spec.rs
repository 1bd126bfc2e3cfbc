//! The data of the NLP, independent of the scenario file format: vehicle parameters, bounds,
//! cost weights, the bodies as `{y : G y <= g}` in their own frames and the obstacles as
//! `{y : A y <= b}`.

use quadload_physics::taut::{self, idx};
use quadload_physics::{Params, State};

/// Number of state components.
pub const NX: usize = 8;
/// Number of inputs (rotor thrusts).
pub const NU: usize = 2;

/// Which body a collision box is attached to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BodyKind {
    /// Centred at the quadrotor, rotated by `phi_Q`.
    Quadrotor,
    /// Centred at the load, rotated by `phi_L`.
    Load,
}

/// A body box `{y : G y <= g}` in its own frame.
#[derive(Clone, Debug)]
pub struct BodySpec {
    pub kind: BodyKind,
    pub g_matrix: [[f64; 2]; 4],
    pub g_vector: [f64; 4],
}

/// An obstacle `{y : A y <= b}`.
#[derive(Clone, Debug)]
pub struct ObstacleSpec {
    pub a: Vec<[f64; 2]>,
    pub b: Vec<f64>,
}

/// Everything the NLP needs, independent of the scenario file format.
#[derive(Clone, Debug)]
pub struct NlpSpec {
    pub params: Params,
    pub n: usize,
    pub q1: f64,
    pub q2: f64,
    pub r: [[f64; 2]; 2],
    pub d_min: f64,
    pub h_min: f64,
    pub h_max: f64,
    pub f_min: f64,
    pub f_max: f64,
    pub phi_q_max: f64,
    pub dphi_q_max: f64,
    pub phi_l_max: Option<f64>,
    /// Minimum tension; `None` for a rod.
    pub t_min: Option<f64>,
    pub world_y: [f64; 2],
    pub world_z: [f64; 2],
    pub start: State,
    pub goal: State,
    pub bodies: Vec<BodySpec>,
    pub obstacles: Vec<ObstacleSpec>,
    /// Also impose the collision constraints at interval midpoints.
    pub midpoints: bool,
}

/// Centre and rotation angle of a body box at state `x` (the pose the OBCA rows use).
pub fn body_pose(kind: BodyKind, params: &Params, x: &State) -> ([f64; 2], f64) {
    match kind {
        BodyKind::Quadrotor => {
            let quad = taut::quad_position(params, x);
            ([quad[0], quad[1]], x[idx::PHI_Q])
        }
        BodyKind::Load => ([x[idx::Y_L], x[idx::Z_L]], x[idx::PHI_L]),
    }
}
