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

impl Law<6, 2> for QuadrotorLqr {
    type Vehicle = QuadrotorParams;

    fn info() -> &'static ModelInfo {
        &quadrotor_lqr_description::MODEL
    }

    fn start() -> TrackerStart<QuadrotorParams, 6, 2> {
        quadrotor_start!(
            quadrotor_lqr_description::START,
            lqr_mode: quadrotor_lqr_description::START.lqr_mode,
            horizon: LQR_UNUSED_HORIZON,
            phi_q_max: 0.0
        )
    }

    fn real_role(vr: u32) -> Result<RealRole, UnknownValueReference> {
        use quadrotor_lqr_description::RealVariable as V;
        Ok(quadrotor_real_roles!(V::try_from(vr)?, V {}))
    }

    fn integer_role(vr: u32) -> Result<IntegerRole, UnknownValueReference> {
        use quadrotor_lqr_description::IntegerVariable as V;
        Ok(match V::try_from(vr)? {
            V::LQR_MODE => IntegerRole::LqrMode,
        })
    }

    fn boolean_role(vr: u32) -> Result<BooleanRole, UnknownValueReference> {
        use quadrotor_lqr_description::BooleanVariable as V;
        Ok(match V::try_from(vr)? {
            V::KEEP_MOMENT => BooleanRole::KeepMoment,
            V::OFFSET_FREE => BooleanRole::OffsetFree,
        })
    }

    fn string_role(vr: u32) -> Result<StringRole, UnknownValueReference> {
        use quadrotor_lqr_description::StringVariable as V;
        Ok(match V::try_from(vr)? {
            V::REFERENCE => StringRole::Reference,
        })
    }

    fn configure(
        settings: &mut TrackerSettings<QuadrotorParams, 6, 2>,
        _horizon: i32,
        _phi_q_max: f64,
    ) -> Result<(), ModelError> {
        lqr_configure(settings)
    }

    fn solver(_settings: &TrackerSettings<QuadrotorParams, 6, 2>) -> Option<QpSolver<6, 2>> {
        None
    }
}

impl Law<6, 2> for QuadrotorMpcLaw {
    type Vehicle = QuadrotorParams;

    fn info() -> &'static ModelInfo {
        &quadrotor_mpc_description::MODEL
    }

    fn start() -> TrackerStart<QuadrotorParams, 6, 2> {
        let s = quadrotor_mpc_description::START;
        let mut start = quadrotor_start!(
            s,
            lqr_mode: MPC_FALLBACK_LQR_MODE,
            horizon: s.N,
            phi_q_max: s.phi_max
        );
        start.settings.obstacle_constraints = s.obstacle_constraints;
        start.settings.obstacle_margin = s.obstacle_margin;
        start.settings.obstacle_penalty = s.obstacle_penalty;
        start.corridor = s.corridor;
        start
    }

    fn real_role(vr: u32) -> Result<RealRole, UnknownValueReference> {
        use quadrotor_mpc_description::RealVariable as V;
        Ok(quadrotor_real_roles!(V::try_from(vr)?, V {
            V::PHI_MAX => RealRole::PitchBound,
            V::QP_SOLVE_TIME => RealRole::QpSolveTime,
            V::OBSTACLE_MARGIN => RealRole::ObstacleMargin,
            V::OBSTACLE_PENALTY => RealRole::ObstaclePenalty,
            V::OBSTACLE_SLACK => RealRole::ObstacleSlack,
        }))
    }

    fn integer_role(vr: u32) -> Result<IntegerRole, UnknownValueReference> {
        use quadrotor_mpc_description::IntegerVariable as V;
        Ok(match V::try_from(vr)? {
            V::QP_ITERATIONS => IntegerRole::QpIterations,
            V::FALLBACK_COUNT => IntegerRole::FallbackCount,
            V::N => IntegerRole::Horizon,
        })
    }

    fn boolean_role(vr: u32) -> Result<BooleanRole, UnknownValueReference> {
        use quadrotor_mpc_description::BooleanVariable as V;
        Ok(match V::try_from(vr)? {
            V::KEEP_MOMENT => BooleanRole::KeepMoment,
            V::OFFSET_FREE => BooleanRole::OffsetFree,
            V::OBSTACLE_CONSTRAINTS => BooleanRole::ObstacleConstraints,
        })
    }

    fn string_role(vr: u32) -> Result<StringRole, UnknownValueReference> {
        use quadrotor_mpc_description::StringVariable as V;
        Ok(match V::try_from(vr)? {
            V::REFERENCE => StringRole::Reference,
            V::CORRIDOR => StringRole::Corridor,
        })
    }

    fn configure(
        settings: &mut TrackerSettings<QuadrotorParams, 6, 2>,
        horizon: i32,
        phi_q_max: f64,
    ) -> Result<(), ModelError> {
        mpc_configure(settings, horizon, phi_q_max)
    }

    fn solver(settings: &TrackerSettings<QuadrotorParams, 6, 2>) -> Option<QpSolver<6, 2>> {
        mpc_solver(settings)
    }
}
