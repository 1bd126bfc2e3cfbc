//! Slack-cable flight: the quadrotor flies freely and the load is ballistic, and the
//! inelastic, momentum-conserving jerk that makes the cable taut again.
//!
//! Free state `s = [y_L, z_L, y_Q, z_Q, phi_Q, dy_L, dz_L, dy_Q, dz_Q, dphi_Q]`.
//!
//! The external forces ([`taut::Forces`]) act on each body alone while the cable is slack:
//! `F_L / m_L` on the load, `F_Q / m_Q` on the quadrotor; the jerk does not depend on them.

use nalgebra::{SVector, Vector2};
use num_dual::DualNum;

use crate::taut::{self, add_exact, idx, Forces, Input, State};
use crate::Params;

/// The 10-dimensional state of two separately flying bodies.
pub type FreeState = SVector<f64, 10>;

/// Indices into [`FreeState`].
pub mod fidx {
    pub const Y_L: usize = 0;
    pub const Z_L: usize = 1;
    pub const Y_Q: usize = 2;
    pub const Z_Q: usize = 3;
    pub const PHI_Q: usize = 4;
    pub const DY_L: usize = 5;
    pub const DZ_L: usize = 6;
    pub const DY_Q: usize = 7;
    pub const DZ_Q: usize = 8;
    pub const DPHI_Q: usize = 9;
}

/// `ds/dt` with a slack cable under the external forces `w`.
pub fn derivative(p: &Params, s: &FreeState, u: &Input, w: &Forces) -> FreeState {
    let (f, m) = taut::thrust_and_moment(p, u);
    let (sin_q, cos_q) = s[fidx::PHI_Q].sin_cos();
    FreeState::from([
        s[fidx::DY_L],
        s[fidx::DZ_L],
        s[fidx::DY_Q],
        s[fidx::DZ_Q],
        s[fidx::DPHI_Q],
        add_exact(0.0, w[0] / p.m_l),
        add_exact(-p.g, w[1] / p.m_l),
        add_exact(-sin_q * f / p.m_q, w[2] / p.m_q),
        add_exact(cos_q * f / p.m_q - p.g, w[3] / p.m_q),
        m / p.j_q,
    ])
}

/// Load and quadrotor positions and velocities, as two bodies.
pub fn from_taut(p: &Params, x: &State) -> FreeState {
    let rq = taut::quad_position(p, x);
    let vq = taut::quad_velocity(p, x);
    FreeState::from([
        x[idx::Y_L],
        x[idx::Z_L],
        rq[0],
        rq[1],
        x[idx::PHI_Q],
        x[idx::DY_L],
        x[idx::DZ_L],
        vq[0],
        vq[1],
        x[idx::DPHI_Q],
    ])
}

/// Load-to-quadrotor vector.
pub fn separation(s: &FreeState) -> Vector2<f64> {
    Vector2::new(s[fidx::Y_Q] - s[fidx::Y_L], s[fidx::Z_Q] - s[fidx::Z_L])
}

/// Relative velocity of the quadrotor with respect to the load.
pub fn relative_velocity(s: &FreeState) -> Vector2<f64> {
    Vector2::new(s[fidx::DY_Q] - s[fidx::DY_L], s[fidx::DZ_Q] - s[fidx::DZ_L])
}

/// The taut-state view of a free state: `phi_L` is the angle of the load-to-quadrotor line
/// from the vertical and `dphi_L` its rate, whatever the distance between the bodies.
pub fn as_taut_view(s: &FreeState) -> State {
    let r = separation(s);
    let v = relative_velocity(s);
    let d = r.norm();
    let phi_l = (-r[0]).atan2(r[1]);
    let perp = Vector2::new(-phi_l.cos(), -phi_l.sin());
    let dphi_l = if d > 0.0 { v.dot(&perp) / d } else { 0.0 };
    State::from([
        s[fidx::Y_L],
        s[fidx::Z_L],
        phi_l,
        s[fidx::PHI_Q],
        s[fidx::DY_L],
        s[fidx::DZ_L],
        dphi_l,
        s[fidx::DPHI_Q],
    ])
}

/// The result of the cable becoming taut.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jerk {
    /// The taut state just after the jerk.
    pub state: State,
    /// Impulse transmitted by the cable (N s).
    pub impulse: f64,
}

/// The cable becomes taut: the relative velocity along the cable is removed by an impulse
/// `J q` on the load and `-J q` on the quadrotor (inelastic, conserves linear momentum).
/// The bodies are taken to be at distance `l`; the angle comes from their actual positions.
/// A jerk found where the bodies separate has `J >= 0`; one from a state beyond the cable's
/// length with the bodies approaching (set from outside) has `J < 0`: it projects them onto
/// the cable inelastically all the same (momentum kept, energy lost).
pub fn retauten(p: &Params, s: &FreeState) -> Jerk {
    let s: [f64; 10] = (*s).into();
    let (state, impulse) = retauten_generic(p, &s);
    Jerk {
        state: State::from(state),
        impulse,
    }
}

/// [`retauten`] over any number type (the estimator's covariance goes through the jerk by
/// its exact Jacobian): the taut state after the jerk and the impulse.
pub fn retauten_generic<D: DualNum<Primitive = f64> + Copy>(
    p: &Params,
    s: &[D; 10],
) -> ([D; 8], D) {
    let r = [s[fidx::Y_Q] - s[fidx::Y_L], s[fidx::Z_Q] - s[fidx::Z_L]];
    let d = (r[0] * r[0] + r[1] * r[1]).sqrt();
    let q = if d.re() > 0.0 {
        [r[0] / d, r[1] / d]
    } else {
        [D::from(0.0), D::from(1.0)]
    };
    let v_rel = [s[fidx::DY_Q] - s[fidx::DY_L], s[fidx::DZ_Q] - s[fidx::DZ_L]];
    let closing = v_rel[0] * q[0] + v_rel[1] * q[1];
    let impulse = closing * (p.m_q * p.m_l / p.total_mass());
    let to_load = impulse / p.m_l;
    let v_l = [
        s[fidx::DY_L] + q[0] * to_load,
        s[fidx::DZ_L] + q[1] * to_load,
    ];
    let phi_l = (-q[0]).atan2(q[1]);
    let perp = [-phi_l.cos(), -phi_l.sin()];
    let to_quad = impulse / p.m_q;
    let v_q = [
        s[fidx::DY_Q] - q[0] * to_quad,
        s[fidx::DZ_Q] - q[1] * to_quad,
    ];
    let dphi_l = ((v_q[0] - v_l[0]) * perp[0] + (v_q[1] - v_l[1]) * perp[1]) / p.l;
    (
        [
            s[fidx::Y_L],
            s[fidx::Z_L],
            phi_l,
            s[fidx::PHI_Q],
            v_l[0],
            v_l[1],
            dphi_l,
            s[fidx::DPHI_Q],
        ],
        impulse,
    )
}

/// Total linear momentum of the two bodies.
pub fn momentum(p: &Params, s: &FreeState) -> Vector2<f64> {
    p.m_q * Vector2::new(s[fidx::DY_Q], s[fidx::DZ_Q])
        + p.m_l * Vector2::new(s[fidx::DY_L], s[fidx::DZ_L])
}
