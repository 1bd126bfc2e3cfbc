//! What the planner knows of a vehicle beyond its physics ([`Vehicle`]): which interval
//! variables enter the discretized dynamics nonlinearly, which states are the position, the
//! pitch rate and a swing angle, how a body's centre moves with the states that place it (for
//! the hand-written OBCA derivatives), the configuration space of the warm-start search, and
//! the independent integration the verification uses.
//!
//! What must hold, for an implementation `V: PlannedVehicle<NX, NU, NR>`:
//! - `NONLINEAR` lists (as indices into the packed interval variables `(x, u, h)`: states
//!   `0..NX`, inputs `NX..NX + NU`, `h` at `NX + NU`) every variable on which the RK4 steps
//!   and the path rows depend other than through the position/velocity pairs: for each `i`,
//!   `Phi[POSITION[i]] = x[POSITION[i]] + h x[VELOCITY[i]] + f(nonlinear)` and
//!   `Phi[VELOCITY[i]] = x[VELOCITY[i]] + f(nonlinear)`, and no other row depends on the
//!   pairs. The NLP adds these linear entries by hand and differentiates only over the
//!   `NR` nonlinear ones (`planner/tests/nlp_derivatives.rs` holds both to finite
//!   differences); `NR + 4 == NX + NU + 1` is checked at compile time ([`check_layout`]).
//! - [`PlannedVehicle::local_pose`] is the exact centre of each body and its first and second
//!   derivatives over the configuration `CONFIGURATION` (at most four states), and the
//!   local coordinate the body turns with; the centre and the turn are those of
//!   [`Vehicle::body_vertices`].
//! - The search configuration is `(y, z, swing)`: the position and, for a vehicle with a
//!   swinging part, its angle (a vehicle without one searches the plane, its angle axis a
//!   single cell).
//!
//! Adding a vehicle to the planner is one more implementation (one small file like
//! [`load`] and [`quadrotor`]) and its entry in [`crate::scenario::AnyScenario`].

use nalgebra::SVector;
use quadload_physics::bodies::BodyKind;
use quadload_physics::integrator::Settings;
use quadload_physics::vehicle::Vehicle;

use crate::geometry::{BoxBody, Point};

mod load;
mod quadrotor;

/// A body's centre as a function of the local configuration `s` (the states
/// [`PlannedVehicle::CONFIGURATION`], unused coordinates zero), with its derivatives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LocalPose {
    pub centre: [f64; 2],
    /// `d centre / d s_j`.
    pub d_centre: [[f64; 2]; 4],
    /// `d^2 centre / d s_j d s_k`.
    pub dd_centre: [[[f64; 2]; 4]; 4],
    /// The local coordinate that is the body's rotation angle.
    pub angle: usize,
}

/// The independent integration of one interval with the input held (verification).
pub trait Plant<const NX: usize, const NU: usize> {
    /// Advances by `dt`; `Err` when the integration fails.
    fn advance(&mut self, u: &SVector<f64, NU>, dt: f64) -> Result<(), String>;
    fn state(&self) -> SVector<f64, NX>;
    /// Did a cable go slack (always `false` without one)?
    fn is_slack(&self) -> bool;
    /// The cable tension at the current state (`f64::INFINITY` without a cable).
    fn tension(&self, u: &SVector<f64, NU>) -> f64;
}

/// The planner's facts about a vehicle; see the module documentation for what must hold.
pub trait PlannedVehicle<const NX: usize, const NU: usize, const NR: usize>:
    Vehicle<NX, NU> + std::fmt::Debug + PartialEq
{
    /// `vehicle.kind` in a scenario file.
    const KIND: &'static str;
    /// The packed interval variables that enter the dynamics and path rows nonlinearly.
    const NONLINEAR: [usize; NR];
    /// The states `(y, z)` of the position the world box bounds and the warm start moves.
    const POSITION: [usize; 2];
    /// Their rates (entering `Phi` as `h * rate`).
    const VELOCITY: [usize; 2];
    /// The pitch rate `d/dt x[PITCH]` (bounded by `bounds.dphi_Q_max`).
    const PITCH_RATE: usize;
    /// A swinging part's angle and its rate (bounded by `bounds.phi_L_max`, searched by
    /// the warm start), if the vehicle has one.
    const SWING: Option<(usize, usize)>;
    /// The states that place the bodies (at most four), in local-coordinate order.
    const CONFIGURATION: &'static [usize];

    /// Centre and derivatives of body `kind` at local configuration `s`.
    fn local_pose(&self, kind: BodyKind, s: &[f64; 4]) -> LocalPose;

    /// Centre and rotation angle of body `kind` at state `x`.
    fn body_pose(&self, kind: BodyKind, x: &SVector<f64, NX>) -> ([f64; 2], f64);

    /// The least cable tension the plan keeps (`bounds.T_min` given), for a vehicle with a
    /// cable.
    fn t_min(&self, _t_min: f64) -> Option<f64> {
        None
    }

    /// The length the swing angle moves its far end per radian (the search's metric); 0
    /// without a swing.
    fn swing_arm(&self) -> f64 {
        0.0
    }

    /// A disc holding every body at search configuration `q` (the search skips exact
    /// distances where it keeps clear of an obstacle's bounding box).
    fn search_disc(&self, q: [f64; 3], bodies: &[(BodyKind, BoxBody)]) -> ([f64; 2], f64);

    /// The labelled points whose crossings name a route's homotopy class, at `q`.
    fn route_points(&self, q: [f64; 3]) -> Vec<(char, [f64; 2])>;

    /// The segment between the bodies that must not pass through an obstacle (the load
    /// vehicle's link, from the load to the quadrotor); `None` without one.
    fn link_segment(&self, _x: &SVector<f64, NX>) -> Option<(Point, Point)> {
        None
    }

    /// The independent integrator of the verification, from `x0` at `t0`.
    fn plant(
        &self,
        x0: SVector<f64, NX>,
        t0: f64,
        settings: Settings,
    ) -> Box<dyn Plant<NX, NU> + '_>;
}

/// `NR + 4 == NX + NU + 1`: the nonlinear variables and the two position/velocity pairs
/// make up the interval. Evaluated at compile time by every NLP of a vehicle.
pub const fn check_layout(nx: usize, nu: usize, nr: usize) -> usize {
    assert!(
        nr + 4 == nx + nu + 1,
        "NONLINEAR and the pairs must cover (x, u, h)"
    );
    nr
}

/// The hover-shaped state of search configuration `q`: position and swing angle set, the
/// rest zero.
pub fn search_state<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    q: [f64; 3],
) -> SVector<f64, NX> {
    let mut x = SVector::<f64, NX>::zeros();
    x[V::POSITION[0]] = q[0];
    x[V::POSITION[1]] = q[1];
    if let Some((angle, _)) = V::SWING {
        x[angle] = q[2];
    }
    x
}

/// The search configuration `(y, z, swing)` of a state.
pub fn search_configuration<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    x: &SVector<f64, NX>,
) -> [f64; 3] {
    [
        x[V::POSITION[0]],
        x[V::POSITION[1]],
        V::SWING.map_or(0.0, |(angle, _)| x[angle]),
    ]
}
