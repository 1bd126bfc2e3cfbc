//! `QuadrotorLqr` and `QuadrotorMpc`: the laws of the plain planar quadrotor
//! (`quadload_physics::quadrotor::QuadrotorParams`, 6 states).

use quadload_control::schedule::TrackerSettings;
use quadload_fmi_export::ModelError;
use quadload_model_description::{ModelInfo, UnknownValueReference};
use quadload_physics::quadrotor::{idx, QuadrotorParams};

use crate::law::{
    lqr_configure, mpc_configure, mpc_solver, BooleanRole, IntegerRole, Law, QpSolver, RealRole,
    StringRole, TrackerStart, LQR_UNUSED_HORIZON, MPC_FALLBACK_LQR_MODE,
};
use crate::{quadrotor_lqr_description, quadrotor_mpc_description};

#[derive(Clone, Copy, Debug)]
pub struct QuadrotorLqr;
#[derive(Clone, Copy, Debug)]
pub struct QuadrotorMpcLaw;

/// The plain quadrotor's Real arms: its measured states, weights, reference position and
/// force estimate; then the law's own.
macro_rules! quadrotor_real_roles {
    ($variable:expr, $V:ident { $($own:tt)* }) => {
        real_roles!($variable, $V {
            $V::Y => RealRole::Measured(idx::Y),
            $V::Z => RealRole::Measured(idx::Z),
            $V::PHI => RealRole::Measured(idx::PHI),
            $V::DY => RealRole::Measured(idx::DY),
            $V::DZ => RealRole::Measured(idx::DZ),
            $V::DPHI => RealRole::Measured(idx::DPHI),
            $V::Q_Y => RealRole::StateWeight(idx::Y),
            $V::Q_Z => RealRole::StateWeight(idx::Z),
            $V::Q_PHI => RealRole::StateWeight(idx::PHI),
            $V::Q_DY => RealRole::StateWeight(idx::DY),
            $V::Q_DZ => RealRole::StateWeight(idx::DZ),
            $V::Q_DPHI => RealRole::StateWeight(idx::DPHI),
            $V::Y_REF => RealRole::ReferencePosition(0),
            $V::Z_REF => RealRole::ReferencePosition(1),
            $V::FORCE_Y => RealRole::Force(0),
            $V::FORCE_Z => RealRole::Force(1),
            $V::MASS_ERROR => RealRole::MassError,
            $V::F_Y_EST => RealRole::EstimatedForce(0),
            $V::F_Z_EST => RealRole::EstimatedForce(1),
            $($own)*
        })
    };
}

/// The plain quadrotor's start values from a generated `START`.
macro_rules! quadrotor_start {
    ($s:expr, lqr_mode: $lqr_mode:expr, horizon: $horizon:expr, phi_q_max: $phi_q_max:expr) => {{
        let s = $s;
        tracker_start!(
            s,
            params: QuadrotorParams {
                m_q: s.m_Q,
                j_q: s.J_Q,
                l_q: s.l_Q,
                g: s.g,
            },
            q: [s.Q_y, s.Q_z, s.Q_phi, s.Q_dy, s.Q_dz, s.Q_dphi],
            lqr_mode: $lqr_mode,
            horizon: $horizon,
            phi_q_max: $phi_q_max
        )
    }};
}

vehicle_laws! {
    vehicle: QuadrotorParams, states: 6,
    lqr: QuadrotorLqr in quadrotor_lqr_description,
    mpc: QuadrotorMpcLaw in quadrotor_mpc_description,
    real_roles: quadrotor_real_roles, start: quadrotor_start,
    pitch_bound: PHI_MAX, pitch_start: phi_max,
}
