//! What the planner and the controllers know of a vehicle: its states and inputs, its
//! equations of motion (over any number type), its hover input and state, the point a
//! reference tracks, and its parameters' validation.
//!
//! What must hold: a vehicle's equations are written once, in [`Vehicle::derivative`],
//! generic over dual numbers, so that the planner's automatic differentiation, the
//! controllers' linearization and every `f64` caller evaluate the same arithmetic; the
//! dimensions are const generics (`NX` states, `NU` inputs), known at compile time where the
//! code is hot. The quadrotor with a load ([`crate::Params`], 8 states) and the plain planar
//! quadrotor ([`crate::quadrotor::QuadrotorParams`], 6 states) are the two implementations;
//! a third vehicle is one more `impl Vehicle<NX, NU>`.

use nalgebra::{SMatrix, SVector};
use num_dual::{Dual64, DualNum};

use crate::bodies::BodyKind;
use crate::params::ParamError;

pub trait Vehicle<const NX: usize, const NU: usize>: Clone + Send + Sync + 'static {
    /// What the vehicle is, for messages and reports.
    const NAME: &'static str;
    /// The states' names, in order (as in the FMUs and the reference tables).
    const STATE_NAMES: [&'static str; NX];
    /// The inputs' names, in order.
    const INPUT_NAMES: [&'static str; NU];
    /// The collision bodies, in the order the planner and its files list them.
    const BODIES: &'static [BodyKind];
    /// The index of the pitch angle of the thrusting body (`phi_Q`, `phi`): the planner bounds
    /// it between knots, the MPC at its predicted steps.
    const PITCH: usize;
    /// Columns a reference table writes after the inputs, computed from a knot's state and
    /// input (the load vehicle's tension `T`): for people and plots; reading ignores them.
    const DERIVED_NAMES: &'static [&'static str] = &[];
    /// The states holding the tracked point's position `(y, z)`
    /// ([`Vehicle::tracked_position`] is `[x[TRACKED[0]], x[TRACKED[1]]]`): offset-free
    /// tracking keeps them on the reference while it shifts the others.
    const TRACKED: [usize; 2];
    /// The pairs `(q, dq)` of states with `d x[q] / dt = x[dq]` (the configuration and its
    /// rate), among them the tracked position's: a shifted reference whose coordinate moves
    /// gets that rate too, and the tracked point's acceleration is `f(x, u)` at its rates.
    const KINEMATIC: &'static [(usize, usize)];

    /// The mass at the tracked point (kg): a force estimate there is bounded by its weight,
    /// and a mass error there is what it means.
    fn tracked_mass(&self) -> f64;

    /// The gravitational acceleration of the model (m/s^2, along `-z`).
    fn gravity(&self) -> f64;

    /// The values of [`Vehicle::DERIVED_NAMES`] at `(x, u)`.
    fn derived(&self, _x: &SVector<f64, NX>, _u: &SVector<f64, NU>) -> Vec<f64> {
        Vec::new()
    }

    /// The cable tension at `(x, u)` over any number type, for a vehicle with a cable (the
    /// planner keeps it above its minimum); `None` without one.
    fn cable_tension<D: DualNum<Primitive = f64> + Copy>(
        &self,
        _x: &[D; NX],
        _u: &[D; NU],
    ) -> Option<D> {
        None
    }

    /// The world vertices of body `kind` with half extents `g` at state `x`, over any number
    /// type, in the order of [`crate::bodies::corners`] (a point body has `g = 0`).
    fn body_vertices<D: DualNum<Primitive = f64> + Copy>(
        &self,
        kind: BodyKind,
        g: &[f64; 4],
        x: &[D; NX],
    ) -> [[D; 2]; 4];

    /// `d(dx/dt) / dw` of a constant force `w = (f_y, f_z)` on the tracked point
    /// ([`Vehicle::tracked_position`]): what offset-free tracking estimates and cancels.
    fn tracked_force_jacobian(&self, x: &SVector<f64, NX>) -> SMatrix<f64, NX, 2>;

    /// `dx/dt = f(x, u)`, over any number type.
    fn derivative<D: DualNum<Primitive = f64> + Copy>(&self, x: &[D; NX], u: &[D; NU]) -> [D; NX];

    /// The input that holds the vehicle at rest in the air.
    fn hover_input(&self) -> SVector<f64, NU>;

    /// The state at rest, level, with the tracked point at `(y, z)`.
    fn hover_state(&self, y: f64, z: f64) -> SVector<f64, NX>;

    /// The point a reference trajectory prescribes (the load for the load vehicle, the
    /// quadrotor's centre for the plain one).
    fn tracked_position(&self, x: &SVector<f64, NX>) -> [f64; 2];

    /// Checks every parameter; the error names it and its range.
    fn validate(&self) -> Result<(), ParamError>;

    /// `f(x, u)` in `f64`.
    fn derivative_f64(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>) -> SVector<f64, NX> {
        SVector::from(self.derivative(&(*x).into(), &(*u).into()))
    }

    /// The exact Jacobians `(df/dx, df/du)` at `(x, u)`; by default [`ad_jacobians`]. A
    /// vehicle with hand-written Jacobians may override this; tests hold the two equal.
    fn jacobians(
        &self,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
    ) -> (SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>) {
        ad_jacobians(self, x, u)
    }
}

/// The states of the tracked point's velocity: the rates of [`Vehicle::TRACKED`] in
/// [`Vehicle::KINEMATIC`] (`None` if a vehicle lists no rate for them).
pub fn tracked_rates<V: Vehicle<NX, NU>, const NX: usize, const NU: usize>() -> Option<[usize; 2]> {
    let rate = |q: usize| V::KINEMATIC.iter().find(|(c, _)| *c == q).map(|(_, r)| *r);
    Some([rate(V::TRACKED[0])?, rate(V::TRACKED[1])?])
}

/// `(df/dx, df/du)` of a vehicle at `(x, u)` by forward-mode dual numbers through
/// [`Vehicle::derivative`], one direction per state and input: exact to rounding.
pub fn ad_jacobians<V: Vehicle<NX, NU>, const NX: usize, const NU: usize>(
    vehicle: &V,
    x: &SVector<f64, NX>,
    u: &SVector<f64, NU>,
) -> (SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>) {
    let seeded = |v: f64, hot: bool| Dual64::new(v, if hot { 1.0 } else { 0.0 });
    let mut jx = SMatrix::<f64, NX, NX>::zeros();
    let mut ju = SMatrix::<f64, NX, NU>::zeros();
    for j in 0..NX + NU {
        let xd: [Dual64; NX] = std::array::from_fn(|i| seeded(x[i], i == j));
        let ud: [Dual64; NU] = std::array::from_fn(|i| seeded(u[i], NX + i == j));
        let column = vehicle.derivative(&xd, &ud);
        for (i, d) in column.iter().enumerate() {
            if j < NX {
                jx[(i, j)] = d.eps;
            } else {
                ju[(i, j - NX)] = d.eps;
            }
        }
    }
    (jx, ju)
}

/// The world vertices of any vehicle's body `kind` with half extents `g` at state `x`,
/// counter-clockwise (for positive half extents), in the order of [`crate::bodies::corners`].
pub fn world_vertices<V: Vehicle<NX, NU>, const NX: usize, const NU: usize>(
    kind: BodyKind,
    g: &[f64; 4],
    vehicle: &V,
    x: &SVector<f64, NX>,
) -> [[f64; 2]; 4] {
    vehicle.body_vertices(kind, g, &(*x).into())
}

/// The world vertices of any vehicle's body `kind` at `x` and their exact Jacobian with
/// respect to the states: row `2 i + j` is coordinate `j` (`0`: y, `1`: z) of vertex `i`, by
/// forward-mode dual numbers through [`Vehicle::body_vertices`], one direction per state
/// (the columns of states that do not place the body come out zero).
pub fn vertices_jacobian<V: Vehicle<NX, NU>, const NX: usize, const NU: usize>(
    kind: BodyKind,
    g: &[f64; 4],
    vehicle: &V,
    x: &SVector<f64, NX>,
) -> ([[f64; 2]; 4], SMatrix<f64, 8, NX>) {
    let vertices = world_vertices(kind, g, vehicle, x);
    let mut jacobian = SMatrix::<f64, 8, NX>::zeros();
    for state in 0..NX {
        let seeded: [Dual64; NX] =
            std::array::from_fn(|b| Dual64::new(x[b], if state == b { 1.0 } else { 0.0 }));
        let v = vehicle.body_vertices(kind, g, &seeded);
        for (i, vertex) in v.iter().enumerate() {
            for (j, coordinate) in vertex.iter().enumerate() {
                jacobian[(2 * i + j, state)] = coordinate.eps;
            }
        }
    }
    (vertices, jacobian)
}

/// A parameter of a vehicle's model, as the FMUs name their variables (`m_Q`, `m_L`, `l`,
/// `J_Q`, `l_Q`, `g`): the plant and tracker FMUs expose a vehicle's parameters through
/// [`NamedParameters`] and keep them in their FMU states in its order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Parameter {
    MQ,
    ML,
    L,
    JQ,
    LQ,
    G,
}

impl Parameter {
    pub const ALL: [Parameter; 6] = [
        Parameter::MQ,
        Parameter::ML,
        Parameter::L,
        Parameter::JQ,
        Parameter::LQ,
        Parameter::G,
    ];

    /// The name of the parameter's FMU variables (and of [`ParamError::name`]).
    pub fn name(self) -> &'static str {
        match self {
            Parameter::MQ => "m_Q",
            Parameter::ML => "m_L",
            Parameter::L => "l",
            Parameter::JQ => "J_Q",
            Parameter::LQ => "l_Q",
            Parameter::G => "g",
        }
    }
}

/// A vehicle's parameters by name.
///
/// What must hold: [`NamedParameters::PARAMETERS`] lists every parameter the vehicle has,
/// each once, and [`NamedParameters::parameter_mut`] reaches each of them and nothing else
/// (`tests/named_parameters.rs`).
pub trait NamedParameters {
    /// Every parameter, in the order the FMU states keep them.
    const PARAMETERS: &'static [Parameter];
    /// The value of `which`; `None` for a parameter the vehicle does not have.
    fn parameter_mut(&mut self, which: Parameter) -> Option<&mut f64>;
}
