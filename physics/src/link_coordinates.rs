//! The load vehicle's state in link coordinates: one vector of 10 continuous states for
//! both modes of the cable, for solvers that integrate the plant themselves (the plant FMU's
//! Model Exchange interface).
//!
//! State `w = [y_L, z_L, phi_L, phi_Q, dy_L, dz_L, dphi_L, dphi_Q, r, dr]`: the taut state
//! ([`crate::taut`]) followed by the load-to-quadrotor distance `r` and its rate. The
//! quadrotor sits at `(y_L, z_L) + r q(phi_L)`, `q = (-sin phi_L, cos phi_L)`, so `phi_L`
//! is the angle of the load-quadrotor line from the vertical in both modes.
//!
//! What must hold:
//! - taut: `r = l`, `dr = 0` and the first 8 derivatives are the taut model's
//!   ([`taut::derivative_generic`]), the last two zero, so the link's length cannot drift
//!   under any integrator;
//! - slack: the same free flight as [`slack::derivative`] (ballistic load, free quadrotor),
//!   written in these coordinates (tests hold the two equal through the chain rule and
//!   through integration);
//! - the external forces `f` ([`taut::Forces`]) enter as in the hybrid plant: taut through
//!   [`taut::forced_derivative_generic`] and the tension under them, slack on each body alone;
//! - the mode switches where [`crate::hybrid::HybridPlant`] switches, by the cable's
//!   complementarity ([`crate::contact`]): taut to slack when the tension falls below
//!   `-`[`tension_trigger`], slack to taut when `r` exceeds `l +` [`distance_trigger`], with
//!   the re-tautening jerk of [`slack::retauten`] and the tension deciding at once whether the
//!   cable stays taut ([`switch`] resolves an event in one call); the [`event_indicators`]
//!   cross zero exactly there.

use nalgebra::{SVector, Vector2};
use num_dual::DualNum;

use crate::contact;
use crate::hybrid::Mode;
use crate::slack::{self, fidx, FreeState};
use crate::taut::{self, add_exact, idx, Forces, Input, State};
use crate::Params;

/// The 10 continuous states.
pub type LinkState = SVector<f64, 10>;

/// Indices of the distance and its rate (the first 8 are [`taut::idx`]'s).
pub mod lidx {
    pub const R: usize = 8;
    pub const DR: usize = 9;
}

/// The names of the 10 states, in order.
pub const STATE_NAMES: [&str; 10] = [
    "y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q", "r", "dr",
];

/// The number of event indicators: the tension (taut) and the slack (slack).
pub const EVENT_INDICATORS: usize = 2;

pub use crate::contact::{distance_trigger, tension_trigger};

/// A taut state in link coordinates (`r = l`, `dr = 0`).
pub fn from_taut(p: &Params, x: &State) -> LinkState {
    let mut w = LinkState::zeros();
    w.fixed_rows_mut::<8>(0).copy_from(x);
    w[lidx::R] = p.l;
    w
}

/// The taut-state part (for a slack state: the angle and rate of the load-quadrotor line).
pub fn taut_part(w: &LinkState) -> State {
    w.fixed_rows::<8>(0).into_owned()
}

/// Two freely flying bodies in link coordinates.
pub fn from_free(s: &FreeState) -> LinkState {
    let view = slack::as_taut_view(s);
    let d = slack::separation(s);
    let r = d.norm();
    let dr = if r > 0.0 {
        slack::relative_velocity(s).dot(&d) / r
    } else {
        0.0
    };
    let mut w = LinkState::zeros();
    w.fixed_rows_mut::<8>(0).copy_from(&view);
    w[lidx::R] = r;
    w[lidx::DR] = dr;
    w
}

/// The quadrotor's position and velocity `[y_Q, z_Q, dy_Q, dz_Q]`, over any number type.
pub fn quadrotor_generic<D: DualNum<Primitive = f64> + Copy>(w: &[D; 10]) -> [D; 4] {
    let (sin_l, cos_l) = w[idx::PHI_L].sin_cos();
    let (r, dr, dphi) = (w[lidx::R], w[lidx::DR], w[idx::DPHI_L]);
    // q = (-sin, cos), q_perp = dq/dphi_L = (-cos, -sin).
    [
        w[idx::Y_L] - sin_l * r,
        w[idx::Z_L] + cos_l * r,
        w[idx::DY_L] - sin_l * dr - cos_l * (r * dphi),
        w[idx::DZ_L] + cos_l * dr - sin_l * (r * dphi),
    ]
}

/// The quadrotor's position and velocity.
pub fn quadrotor(w: &LinkState) -> (Vector2<f64>, Vector2<f64>) {
    let q = quadrotor_generic::<f64>(&(*w).into());
    (Vector2::new(q[0], q[1]), Vector2::new(q[2], q[3]))
}

/// The two bodies' Cartesian free state ([`slack::FreeState`]'s order), over any number type.
pub fn to_free_generic<D: DualNum<Primitive = f64> + Copy>(w: &[D; 10]) -> [D; 10] {
    let [y_q, z_q, dy_q, dz_q] = quadrotor_generic(w);
    let mut s = [w[0]; 10];
    s[fidx::Y_L] = w[idx::Y_L];
    s[fidx::Z_L] = w[idx::Z_L];
    s[fidx::Y_Q] = y_q;
    s[fidx::Z_Q] = z_q;
    s[fidx::PHI_Q] = w[idx::PHI_Q];
    s[fidx::DY_L] = w[idx::DY_L];
    s[fidx::DZ_L] = w[idx::DZ_L];
    s[fidx::DY_Q] = dy_q;
    s[fidx::DZ_Q] = dz_q;
    s[fidx::DPHI_Q] = w[idx::DPHI_Q];
    s
}

/// The re-tautening jerk in link coordinates, over any number type: the taut state after it
/// (`r = l`, `dr = 0`) and the impulse ([`slack::retauten_generic`]).
pub fn retauten_generic<D: DualNum<Primitive = f64> + Copy>(
    p: &Params,
    w: &[D; 10],
) -> ([D; 10], D) {
    let (x, impulse) = slack::retauten_generic(p, &to_free_generic(w));
    let zero = D::from(0.0);
    let mut after = [zero; 10];
    after[..8].copy_from_slice(&x);
    after[lidx::R] = D::from(p.l);
    (after, impulse)
}

/// The two bodies' Cartesian free state.
pub fn to_free(w: &LinkState) -> FreeState {
    let (quad, quad_velocity) = quadrotor(w);
    let mut s = FreeState::zeros();
    s[fidx::Y_L] = w[idx::Y_L];
    s[fidx::Z_L] = w[idx::Z_L];
    s[fidx::Y_Q] = quad[0];
    s[fidx::Z_Q] = quad[1];
    s[fidx::PHI_Q] = w[idx::PHI_Q];
    s[fidx::DY_L] = w[idx::DY_L];
    s[fidx::DZ_L] = w[idx::DZ_L];
    s[fidx::DY_Q] = quad_velocity[0];
    s[fidx::DZ_Q] = quad_velocity[1];
    s[fidx::DPHI_Q] = w[idx::DPHI_Q];
    s
}

/// `dw/dt` in `mode` under the external forces `f`, over any number type (the directional
/// derivatives are exact).
///
/// Slack: with `F` along `(-sin phi_Q, cos phi_Q)`, the separation `d = r q` accelerates by
/// `a = F / m_Q` times that direction plus `F_Q / m_Q - F_L / m_L`, so
/// `ddr = a.q + r dphi_L^2` and `ddphi_L = (a.q_perp - 2 dr dphi_L) / r`
/// (`a.q = (F / m_Q) cos(phi_Q - phi_L) + ...`, `a.q_perp = (F / m_Q) sin(phi_Q - phi_L) + ...`).
pub fn derivative_generic<D: DualNum<Primitive = f64> + Copy>(
    p: &Params,
    mode: Mode,
    w: &[D; 10],
    u: &[D; 2],
    f: &[D; 4],
) -> [D; 10] {
    let zero = D::from(0.0);
    match mode {
        Mode::Taut => {
            let x: [D; 8] = std::array::from_fn(|i| w[i]);
            let dx = taut::forced_derivative_generic(p, &x, u, f);
            std::array::from_fn(|i| if i < 8 { dx[i] } else { zero })
        }
        Mode::Slack => {
            let thrust = u[0] + u[1];
            let m = (u[1] - u[0]) * p.l_q;
            let (sin_s, cos_s) = (w[idx::PHI_Q] - w[idx::PHI_L]).sin_cos();
            let (sin_l, cos_l) = w[idx::PHI_L].sin_cos();
            let (r, dr, dphi) = (w[lidx::R], w[lidx::DR], w[idx::DPHI_L]);
            let push = thrust / p.m_q;
            // The forces' part of the separation's acceleration, along q and q_perp.
            let relative = [f[2] / p.m_q - f[0] / p.m_l, f[3] / p.m_q - f[1] / p.m_l];
            let along = relative[1] * cos_l - relative[0] * sin_l;
            let across = -(relative[0] * cos_l) - relative[1] * sin_l;
            [
                w[idx::DY_L],
                w[idx::DZ_L],
                dphi,
                w[idx::DPHI_Q],
                add_exact(zero, f[0] / p.m_l),
                add_exact(zero - p.g, f[1] / p.m_l),
                (add_exact(push * sin_s, across) - dr * dphi * 2.0) / r,
                m / p.j_q,
                dr,
                add_exact(push * cos_s, along) + r * dphi * dphi,
            ]
        }
    }
}

/// `dw/dt` in `mode` under the external forces `f`.
pub fn derivative(p: &Params, mode: Mode, w: &LinkState, u: &Input, f: &Forces) -> LinkState {
    LinkState::from(derivative_generic(
        p,
        mode,
        &(*w).into(),
        &(*u).into(),
        &(*f).into(),
    ))
}

/// The event indicators `[z_taut, z_slack]`, over any number type: taut, the tension (under
/// the forces `f`) plus
/// [`tension_trigger`] (the cable goes slack where it falls through zero) and a constant 1;
/// slack, a constant 1 and `l +` [`distance_trigger`] `- r` (taut again where it falls
/// through zero). A rigid rod never switches: both are 1.
pub fn event_indicators_generic<D: DualNum<Primitive = f64> + Copy>(
    p: &Params,
    mode: Mode,
    w: &[D; 10],
    u: &[D; 2],
    f: &[D; 4],
) -> [D; EVENT_INDICATORS] {
    let one = D::from(1.0);
    match (p.link, mode) {
        (crate::Link::RigidRod, _) => [one, one],
        (crate::Link::Cable, Mode::Taut) => {
            let x: [D; 8] = std::array::from_fn(|i| w[i]);
            [contact::tension_indicator(p, &x, u, f), one]
        }
        (crate::Link::Cable, Mode::Slack) => [one, contact::slack_indicator(p, w[lidx::R])],
    }
}

/// The event indicators in `f64`.
pub fn event_indicators(
    p: &Params,
    mode: Mode,
    w: &LinkState,
    u: &Input,
    f: &Forces,
) -> [f64; EVENT_INDICATORS] {
    event_indicators_generic::<f64>(p, mode, &(*w).into(), &(*u).into(), &(*f).into())
}

/// What an event does at `w` in `mode`: the new mode and state, and the jerk's impulse
/// (N s; zero when going slack). `None`: no indicator is at or below zero, nothing happens.
/// A slack cable arriving at its length jerks and is then taut or, where the tension after
/// the jerk is negative, slack again at `r = l`, `dr = 0` ([`contact::arrive`]), so one call
/// settles the mode: the returned state's indicators are positive.
pub fn switch(
    p: &Params,
    mode: Mode,
    w: &LinkState,
    u: &Input,
    f: &Forces,
) -> Option<(Mode, LinkState, f64)> {
    let z = event_indicators(p, mode, w, u, f);
    match mode {
        Mode::Taut if z[0] <= 0.0 => {
            // Continuous: a taut cable has r = l and dr = 0, as the slack state starts.
            Some((Mode::Slack, from_taut(p, &taut_part(w)), 0.0))
        }
        Mode::Slack if z[1] <= 0.0 => {
            let (to, jerk) = contact::arrive(p, &to_free(w), u, f);
            Some((to, from_taut(p, &jerk.state), jerk.impulse))
        }
        _ => None,
    }
}
