//! `LqrTracker` and `MpcTracker`: the laws of the quadrotor with a load
//! (`quadload_physics::Params`, 8 states).

use quadload_control::schedule::TrackerSettings;
use quadload_fmi_export::ModelError;
use quadload_model_description::{ModelInfo, UnknownValueReference};
use quadload_physics::taut::idx;
use quadload_physics::Params;

use crate::law::{
    lqr_configure, mpc_configure, mpc_solver, BooleanRole, IntegerRole, Law, ModelParameter,
    QpSolver, RealRole, StringRole, TrackerStart, LQR_UNUSED_HORIZON, MPC_FALLBACK_LQR_MODE,
};
use crate::{lqr_description, mpc_description};

#[derive(Clone, Copy, Debug)]
pub struct Lqr;
#[derive(Clone, Copy, Debug)]
pub struct MpcLaw;

/// The load vehicle's Real arms: its measured states, weights, reference position, model
/// and force estimate; then the law's own.
macro_rules! load_real_roles {
    ($variable:expr, $V:ident { $($own:tt)* }) => {
        real_roles!($variable, $V {
            $V::Y_L => RealRole::Measured(idx::Y_L),
            $V::Z_L => RealRole::Measured(idx::Z_L),
            $V::PHI_L => RealRole::Measured(idx::PHI_L),
            $V::PHI_Q => RealRole::Measured(idx::PHI_Q),
            $V::DY_L => RealRole::Measured(idx::DY_L),
            $V::DZ_L => RealRole::Measured(idx::DZ_L),
            $V::DPHI_L => RealRole::Measured(idx::DPHI_L),
            $V::DPHI_Q => RealRole::Measured(idx::DPHI_Q),
            $V::Q_Y_L => RealRole::StateWeight(idx::Y_L),
            $V::Q_Z_L => RealRole::StateWeight(idx::Z_L),
            $V::Q_PHI_L => RealRole::StateWeight(idx::PHI_L),
            $V::Q_PHI_Q => RealRole::StateWeight(idx::PHI_Q),
            $V::Q_DY_L => RealRole::StateWeight(idx::DY_L),
            $V::Q_DZ_L => RealRole::StateWeight(idx::DZ_L),
            $V::Q_DPHI_L => RealRole::StateWeight(idx::DPHI_L),
            $V::Q_DPHI_Q => RealRole::StateWeight(idx::DPHI_Q),
            $V::Y_L_REF => RealRole::ReferencePosition(0),
            $V::Z_L_REF => RealRole::ReferencePosition(1),
            $V::M_L => RealRole::Model(ModelParameter::ML),
            $V::L => RealRole::Model(ModelParameter::L),
            $V::LOAD_FORCE_Y => RealRole::Force(0),
            $V::LOAD_FORCE_Z => RealRole::Force(1),
            $V::LOAD_MASS_ERROR => RealRole::MassError,
            $V::F_LY_EST => RealRole::EstimatedForce(0),
            $V::F_LZ_EST => RealRole::EstimatedForce(1),
            $($own)*
        })
    };
}

/// The load vehicle's start values from a generated `START`.
macro_rules! load_start {
    ($s:expr, lqr_mode: $lqr_mode:expr, horizon: $horizon:expr, phi_q_max: $phi_q_max:expr) => {{
        let s = $s;
        tracker_start!(
            s,
            params: Params {
                m_q: s.m_Q,
                m_l: s.m_L,
                l: s.l,
                j_q: s.J_Q,
                l_q: s.l_Q,
                g: s.g,
                ..Params::default()
            },
            q: [
                s.Q_y_L, s.Q_z_L, s.Q_phi_L, s.Q_phi_Q, s.Q_dy_L, s.Q_dz_L, s.Q_dphi_L,
                s.Q_dphi_Q,
            ],
            lqr_mode: $lqr_mode,
            horizon: $horizon,
            phi_q_max: $phi_q_max
        )
    }};
}

vehicle_laws! {
    vehicle: Params, states: 8,
    lqr: Lqr in lqr_description,
    mpc: MpcLaw in mpc_description,
    real_roles: load_real_roles, start: load_start,
    pitch_bound: PHI_Q_MAX, pitch_start: phi_Q_max,
}
