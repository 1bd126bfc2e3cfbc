//! Taut-link equations of motion (Sreenath et al. 2013, corrected; `shared/physics.md`),
//! the link tension and the exact Jacobians used by the planner and the controllers.
//!
//! State `x = [y_L, z_L, phi_L, phi_Q, dy_L, dz_L, dphi_L, dphi_Q]`, input `u = [F1, F2]`.
//!
//! External forces (disturbances) `w = [F_Ly, F_Lz, F_Qy, F_Qz]` ([`Forces`], world frame):
//! `F_L` on the load, `F_Q` on the quadrotor at its centre of mass (no moment). The
//! derivative is affine in them: [`forced_derivative_generic`] is [`derivative_generic`]
//! plus the force part of [`force_response_generic`], the one place the forces enter (the
//! hybrid plant, the link coordinates and the plant FMU all go through it). What must hold:
//! - zero forces give [`derivative_generic`] and [`tension_generic`] to the last bit (the
//!   force part is added by [`add_exact`]), so the planner and the controllers, which use
//!   the undisturbed functions, and a plant with no disturbance fly exactly as before;
//! - the total momentum's rate changes by exactly `F_L + F_Q`, the link's constraint is kept
//!   (the relative acceleration along the link stays `-l dphi_L^2`) and the pitch is
//!   unaffected (tests).

use nalgebra::{SMatrix, SVector, Vector2};
use num_dual::DualNum;

use crate::bodies::BodyKind;
use crate::vehicle::{NamedParameters, Parameter};
use crate::Params;

/// The 8-dimensional taut state.
pub type State = SVector<f64, 8>;
/// Rotor thrusts `[F1, F2]` (N).
pub type Input = SVector<f64, 2>;
/// `df/dx`.
pub type StateJacobian = SMatrix<f64, 8, 8>;
/// `df/du`.
pub type InputJacobian = SMatrix<f64, 8, 2>;

/// External forces `[F_Ly, F_Lz, F_Qy, F_Qz]` (N, world frame): on the load, and on the
/// quadrotor at its centre of mass.
pub type Forces = SVector<f64, 4>;
/// `d(dx/dt) / dw` of the external forces.
pub type ForceJacobian = SMatrix<f64, 8, 4>;

/// Names of the external forces, in the order of [`Forces`] (as in the plant FMU).
pub const FORCE_NAMES: [&str; 4] = ["F_Ly", "F_Lz", "F_Qy", "F_Qz"];

/// `x + d`, except that a zero `d` of either sign leaves `x` as it is to the bit (`x + 0.0`
/// would turn a `-0.0` into `0.0`): a disturbance that is zero must not change a result.
/// `x - (0 - d)` is `x + d` rounded the same way for any other `d`.
#[inline]
pub fn add_exact<D: DualNum<Primitive = f64> + Copy>(x: D, d: D) -> D {
    x - (D::from(0.0) - d)
}

/// Indices into [`State`].
pub mod idx {
    pub const Y_L: usize = 0;
    pub const Z_L: usize = 1;
    pub const PHI_L: usize = 2;
    pub const PHI_Q: usize = 3;
    pub const DY_L: usize = 4;
    pub const DZ_L: usize = 5;
    pub const DPHI_L: usize = 6;
    pub const DPHI_Q: usize = 7;
}

/// Names of the state components, in order (as in the FMUs and the reference tables).
pub const STATE_NAMES: [&str; 8] = [
    "y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q",
];

/// Total thrust `F` and pitching moment `M` from the rotor thrusts (paper eq. 2).
#[inline]
pub fn thrust_and_moment(p: &Params, u: &Input) -> (f64, f64) {
    (u[0] + u[1], p.l_q * (u[1] - u[0]))
}

/// Rotor thrusts `[F1, F2]` that produce total thrust `f` and moment `m`.
#[inline]
pub fn rotor_thrusts(p: &Params, f: f64, m: f64) -> Input {
    Input::new(0.5 * (f - m / p.l_q), 0.5 * (f + m / p.l_q))
}

/// Input that holds the vehicle in hover, split evenly between the rotors.
pub fn hover_input(p: &Params) -> Input {
    let half = 0.5 * p.hover_thrust();
    Input::new(half, half)
}

/// Link tension `T = m_L a` (N). Negative means compression (possible only for a rod).
#[inline]
pub fn tension(p: &Params, x: &State, u: &Input) -> f64 {
    tension_generic(p, &(*x).into(), &(*u).into())
}

/// `dx/dt = f(x, u)` for a taut link, generic over the number type so that automatic
/// differentiation (dual numbers) sees the same equations as the simulation.
pub fn derivative_generic<D: DualNum<Primitive = f64> + Copy>(
    p: &Params,
    x: &[D; 8],
    u: &[D; 2],
) -> [D; 8] {
    let f = u[0] + u[1];
    let m = (u[1] - u[0]) * p.l_q;
    let (sin_l, cos_l) = x[idx::PHI_L].sin_cos();
    let (sin_s, cos_s) = (x[idx::PHI_Q] - x[idx::PHI_L]).sin_cos();
    let w = x[idx::DPHI_L];
    let a = (f * cos_s + w * w * (p.m_q * p.l)) / p.total_mass();
    [
        x[idx::DY_L],
        x[idx::DZ_L],
        x[idx::DPHI_L],
        x[idx::DPHI_Q],
        -(sin_l * a),
        cos_l * a - p.g,
        f * sin_s / (p.m_q * p.l),
        m / p.j_q,
    ]
}

/// Link tension, generic over the number type (see [`derivative_generic`]).
pub fn tension_generic<D: DualNum<Primitive = f64> + Copy>(
    p: &Params,
    x: &[D; 8],
    u: &[D; 2],
) -> D {
    let f = u[0] + u[1];
    let w = x[idx::DPHI_L];
    (f * (x[idx::PHI_Q] - x[idx::PHI_L]).cos() + w * w * (p.m_q * p.l)) * (p.m_l / p.total_mass())
}

/// `dx/dt = f(x, u)` for a taut link.
#[inline]
pub fn derivative(p: &Params, x: &State, u: &Input) -> State {
    State::from(derivative_generic(p, &(*x).into(), &(*u).into()))
}

/// What the external forces `w` add to the taut derivative at `x`, and the tension change
/// they cause, over any number type: `(d(dx/dt), dT)`.
///
/// With `q` the link direction (load to quadrotor) and `q_perp = dq/dphi_L`, Newton's law
/// for both bodies and the link constraint give `dT = (m_L F_Q.q - m_Q F_L.q) / (m_Q + m_L)`,
/// the load's acceleration `(dT q + F_L) / m_L` and
/// `d ddphi_L = (F_Q.q_perp) / (m_Q l) - (F_L.q_perp) / (m_L l)`; the pitch is unaffected.
pub fn force_response_generic<D: DualNum<Primitive = f64> + Copy>(
    p: &Params,
    x: &[D; 8],
    w: &[D; 4],
) -> ([D; 8], D) {
    let zero = D::from(0.0);
    let (sin_l, cos_l) = x[idx::PHI_L].sin_cos();
    let q = [-sin_l, cos_l];
    let q_perp = [-cos_l, -sin_l];
    let dot = |f: [D; 2], v: [D; 2]| f[0] * v[0] + f[1] * v[1];
    let (f_l, f_q) = ([w[0], w[1]], [w[2], w[3]]);
    let mt = p.total_mass();
    let d_tension = dot(f_q, q) * (p.m_l / mt) - dot(f_l, q) * (p.m_q / mt);
    let d_derivative = [
        zero,
        zero,
        zero,
        zero,
        (q[0] * d_tension + f_l[0]) / p.m_l,
        (q[1] * d_tension + f_l[1]) / p.m_l,
        dot(f_q, q_perp) / (p.m_q * p.l) - dot(f_l, q_perp) / (p.m_l * p.l),
        zero,
    ];
    (d_derivative, d_tension)
}

/// `dx/dt = f(x, u, w)` for a taut link under the external forces `w`, over any number type.
pub fn forced_derivative_generic<D: DualNum<Primitive = f64> + Copy>(
    p: &Params,
    x: &[D; 8],
    u: &[D; 2],
    w: &[D; 4],
) -> [D; 8] {
    let free = derivative_generic(p, x, u);
    let (forced, _) = force_response_generic(p, x, w);
    std::array::from_fn(|i| add_exact(free[i], forced[i]))
}

/// Link tension under the external forces `w`, over any number type: what decides whether a
/// cable is taut.
pub fn forced_tension_generic<D: DualNum<Primitive = f64> + Copy>(
    p: &Params,
    x: &[D; 8],
    u: &[D; 2],
    w: &[D; 4],
) -> D {
    add_exact(tension_generic(p, x, u), force_response_generic(p, x, w).1)
}

/// `dx/dt = f(x, u, w)` for a taut link under the external forces `w`.
#[inline]
pub fn forced_derivative(p: &Params, x: &State, u: &Input, w: &Forces) -> State {
    State::from(forced_derivative_generic(
        p,
        &(*x).into(),
        &(*u).into(),
        &(*w).into(),
    ))
}

/// Link tension under the external forces `w` (N).
#[inline]
pub fn forced_tension(p: &Params, x: &State, u: &Input, w: &Forces) -> f64 {
    forced_tension_generic(p, &(*x).into(), &(*u).into(), &(*w).into())
}

/// `d(dx/dt) / dw`, the columns of [`force_response_generic`] for unit forces (the derivative
/// is affine in `w`, so this is exact and does not depend on `u`).
pub fn force_jacobian(p: &Params, x: &State) -> ForceJacobian {
    let xs: [f64; 8] = (*x).into();
    let mut g = ForceJacobian::zeros();
    for column in 0..4 {
        let unit: [f64; 4] = std::array::from_fn(|i| (i == column) as u8 as f64);
        let (d, _) = force_response_generic(p, &xs, &unit);
        for (row, value) in d.into_iter().enumerate() {
            g[(row, column)] = value;
        }
    }
    g
}

/// Exact Jacobians `(df/dx, df/du)` of [`derivative`].
pub fn jacobians(p: &Params, x: &State, u: &Input) -> (StateJacobian, InputJacobian) {
    let (f, _) = thrust_and_moment(p, u);
    let mt = p.total_mass();
    let (sin_l, cos_l) = x[idx::PHI_L].sin_cos();
    let (sin_s, cos_s) = (x[idx::PHI_Q] - x[idx::PHI_L]).sin_cos();
    let w = x[idx::DPHI_L];
    let a = (f * cos_s + p.m_q * p.l * w * w) / mt;
    let da_dphi_l = f * sin_s / mt;
    let da_dphi_q = -da_dphi_l;
    let da_dw = 2.0 * p.m_q * p.l * w / mt;
    let da_df = cos_s / mt;
    let inv_mql = 1.0 / (p.m_q * p.l);

    let mut jx = StateJacobian::zeros();
    for i in 0..4 {
        jx[(i, i + 4)] = 1.0;
    }
    jx[(idx::DY_L, idx::PHI_L)] = -cos_l * a - sin_l * da_dphi_l;
    jx[(idx::DY_L, idx::PHI_Q)] = -sin_l * da_dphi_q;
    jx[(idx::DY_L, idx::DPHI_L)] = -sin_l * da_dw;
    jx[(idx::DZ_L, idx::PHI_L)] = -sin_l * a + cos_l * da_dphi_l;
    jx[(idx::DZ_L, idx::PHI_Q)] = cos_l * da_dphi_q;
    jx[(idx::DZ_L, idx::DPHI_L)] = cos_l * da_dw;
    jx[(idx::DPHI_L, idx::PHI_L)] = -f * cos_s * inv_mql;
    jx[(idx::DPHI_L, idx::PHI_Q)] = f * cos_s * inv_mql;

    // Columns of df/d(F, M), then the chain rule through (F, M) = (F1 + F2, l_Q (F2 - F1)).
    let df = [-sin_l * da_df, cos_l * da_df, sin_s * inv_mql];
    let dm = 1.0 / p.j_q;
    let mut ju = InputJacobian::zeros();
    for (k, row) in [idx::DY_L, idx::DZ_L, idx::DPHI_L].into_iter().enumerate() {
        ju[(row, 0)] = df[k];
        ju[(row, 1)] = df[k];
    }
    ju[(idx::DPHI_Q, 0)] = -p.l_q * dm;
    ju[(idx::DPHI_Q, 1)] = p.l_q * dm;
    (jx, ju)
}

/// `d(dx/dt) / dF_e`: how an external force `F_e = (f_y, f_z)` acting on the load changes the
/// taut model's state derivative (columns `f_y`, `f_z`): the `F_L` columns of
/// [`force_jacobian`]. What must hold (tests): the total momentum's rate changes by exactly
/// `F_e`, and the quadrotor's own acceleration changes only along the link.
pub fn load_force_jacobian(p: &Params, x: &State) -> InputJacobian {
    force_jacobian(p, x).fixed_columns::<2>(0).into_owned()
}

/// Unit vector along the link from the load to the quadrotor, `q = (-sin phi_L, cos phi_L)`.
#[inline]
pub fn link_direction(phi_l: f64) -> Vector2<f64> {
    Vector2::new(-phi_l.sin(), phi_l.cos())
}

/// Quadrotor position `(y_Q, z_Q)`.
pub fn quad_position(p: &Params, x: &State) -> Vector2<f64> {
    Vector2::new(x[idx::Y_L], x[idx::Z_L]) + p.l * link_direction(x[idx::PHI_L])
}

/// Quadrotor velocity `(dy_Q, dz_Q)`.
pub fn quad_velocity(p: &Params, x: &State) -> Vector2<f64> {
    let (sin_l, cos_l) = x[idx::PHI_L].sin_cos();
    let w = x[idx::DPHI_L];
    Vector2::new(
        x[idx::DY_L] - p.l * cos_l * w,
        x[idx::DZ_L] - p.l * sin_l * w,
    )
}

/// Total linear momentum `m_Q v_Q + m_L v_L`.
pub fn momentum(p: &Params, x: &State) -> Vector2<f64> {
    p.m_q * quad_velocity(p, x) + p.m_l * Vector2::new(x[idx::DY_L], x[idx::DZ_L])
}

/// Total mechanical energy (kinetic, including the quadrotor's rotation, plus potential).
pub fn energy(p: &Params, x: &State) -> f64 {
    let vq = quad_velocity(p, x);
    let vl = Vector2::new(x[idx::DY_L], x[idx::DZ_L]);
    let zq = quad_position(p, x)[1];
    0.5 * p.m_q * vq.norm_squared()
        + 0.5 * p.m_l * vl.norm_squared()
        + 0.5 * p.j_q * x[idx::DPHI_Q] * x[idx::DPHI_Q]
        + p.g * (p.m_q * zq + p.m_l * x[idx::Z_L])
}

/// Power delivered by the thrust and the moment: `F b . v_Q + M dphi_Q`.
pub fn thrust_power(p: &Params, x: &State, u: &Input) -> f64 {
    let (f, m) = thrust_and_moment(p, u);
    let b = thrust_direction(x[idx::PHI_Q]);
    f * b.dot(&quad_velocity(p, x)) + m * x[idx::DPHI_Q]
}

/// Thrust direction of the quadrotor, `b = (-sin phi_Q, cos phi_Q)`.
#[inline]
pub fn thrust_direction(phi_q: f64) -> Vector2<f64> {
    Vector2::new(-phi_q.sin(), phi_q.cos())
}

/// The quadrotor with a load on a taut link, as the planner and the controllers see it.
impl crate::vehicle::Vehicle<8, 2> for Params {
    const NAME: &'static str = "quadrotor with load";
    const STATE_NAMES: [&'static str; 8] = STATE_NAMES;
    const INPUT_NAMES: [&'static str; 2] = ["F1", "F2"];
    const BODIES: &'static [BodyKind] = &BodyKind::ALL;
    const PITCH: usize = idx::PHI_Q;
    const DERIVED_NAMES: &'static [&'static str] = &["T"];
    const TRACKED: [usize; 2] = [idx::Y_L, idx::Z_L];
    const KINEMATIC: &'static [(usize, usize)] = &[
        (idx::Y_L, idx::DY_L),
        (idx::Z_L, idx::DZ_L),
        (idx::PHI_L, idx::DPHI_L),
        (idx::PHI_Q, idx::DPHI_Q),
    ];

    fn tracked_mass(&self) -> f64 {
        self.m_l
    }

    fn gravity(&self) -> f64 {
        self.g
    }

    fn derivative<D: DualNum<Primitive = f64> + Copy>(&self, x: &[D; 8], u: &[D; 2]) -> [D; 8] {
        derivative_generic(self, x, u)
    }

    fn derived(&self, x: &State, u: &Input) -> Vec<f64> {
        vec![tension(self, x, u)]
    }

    fn cable_tension<D: DualNum<Primitive = f64> + Copy>(
        &self,
        x: &[D; 8],
        u: &[D; 2],
    ) -> Option<D> {
        Some(tension_generic(self, x, u))
    }

    fn body_vertices<D: DualNum<Primitive = f64> + Copy>(
        &self,
        kind: BodyKind,
        g: &[f64; 4],
        x: &[D; 8],
    ) -> [[D; 2]; 4] {
        let configuration = [x[idx::Y_L], x[idx::Z_L], x[idx::PHI_L], x[idx::PHI_Q]];
        world_vertices_generic(kind, g, self.l, &configuration)
    }

    fn tracked_force_jacobian(&self, x: &State) -> InputJacobian {
        load_force_jacobian(self, x)
    }

    fn hover_input(&self) -> Input {
        hover_input(self)
    }

    /// The load at `(y, z)`, the link vertical, everything at rest.
    fn hover_state(&self, y: f64, z: f64) -> State {
        let mut x = State::zeros();
        x[idx::Y_L] = y;
        x[idx::Z_L] = z;
        x
    }

    fn tracked_position(&self, x: &State) -> [f64; 2] {
        [x[idx::Y_L], x[idx::Z_L]]
    }

    /// The hand-written Jacobians (fewer operations than eight dual passes; equal to
    /// `vehicle::ad_jacobians` to rounding, tested).
    fn jacobians(&self, x: &State, u: &Input) -> (StateJacobian, InputJacobian) {
        jacobians(self, x, u)
    }

    fn validate(&self) -> Result<(), crate::ParamError> {
        Params::validate(self)
    }
}

// The load vehicle's bodies: where each sits on the link (see `crate::bodies`).

/// `(y_L, z_L, phi_L, phi_Q)` of a load vehicle's state: the part that places its bodies.
pub fn configuration(x: &State) -> [f64; 4] {
    [x[idx::Y_L], x[idx::Z_L], x[idx::PHI_L], x[idx::PHI_Q]]
}

/// The world vertices of the load vehicle's body `kind` with half extents `g` at
/// configuration `s = (y_L, z_L, phi_L, phi_Q)` for link length `l`, over any number type,
/// in the order of [`crate::bodies::corners`].
pub fn world_vertices_generic<D: DualNum<Primitive = f64> + Copy>(
    kind: BodyKind,
    g: &[f64; 4],
    l: f64,
    s: &[D; 4],
) -> [[D; 2]; 4] {
    let (along, turns_with_quad) = kind.placement();
    let (sl, cl) = (s[2].sin(), s[2].cos());
    let centre = [s[0] - sl * (along * l), s[1] + cl * (along * l)];
    let (st, ct) = if turns_with_quad {
        (s[3].sin(), s[3].cos())
    } else {
        (sl, cl)
    };
    crate::bodies::box_vertices(centre, st, ct, g)
}

/// Centre and rotation angle of body `kind` at state `x`.
pub fn body_pose(kind: BodyKind, params: &Params, x: &State) -> ([f64; 2], f64) {
    let (along, turns_with_quad) = kind.placement();
    let (s, c) = (x[idx::PHI_L].sin(), x[idx::PHI_L].cos());
    let centre = [
        x[idx::Y_L] - s * (along * params.l),
        x[idx::Z_L] + c * (along * params.l),
    ];
    let angle = if turns_with_quad {
        x[idx::PHI_Q]
    } else {
        x[idx::PHI_L]
    };
    (centre, angle)
}

impl NamedParameters for Params {
    /// All of them.
    const PARAMETERS: &'static [Parameter] = &Parameter::ALL;

    fn parameter_mut(&mut self, which: Parameter) -> Option<&mut f64> {
        Some(match which {
            Parameter::MQ => &mut self.m_q,
            Parameter::ML => &mut self.m_l,
            Parameter::L => &mut self.l,
            Parameter::JQ => &mut self.j_q,
            Parameter::LQ => &mut self.l_q,
            Parameter::G => &mut self.g,
        })
    }
}
