//! The two control laws, each bound to its own model description.
//!
//! What must hold: each law maps every variable of its own description (the generated enums
//! of `lqr_description` or `mpc_description`) onto a role of the shared tracker with an
//! exhaustive `match` and no catch-all, so a variable added to `LqrTracker.xml` or
//! `MpcTracker.xml` and not handled is a compile error; what differs between the laws (their
//! parameters, the QP solver) is a method of [`Law`], never a branch on the law's kind.

use quadload_control::mpc::Mpc;
use quadload_control::schedule::{LqrMode, Saturation, TrackerSettings, MAX_HORIZON};
use quadload_fmi_export::ModelError;
use quadload_model_description::{ModelInfo, UnknownValueReference};
use quadload_physics::taut::idx;
use quadload_physics::Params;

use crate::{lqr_description, mpc_description};

/// A parameter of the controller's own plant model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelParameter {
    MQ,
    ML,
    L,
    JQ,
    LQ,
    G,
}

impl ModelParameter {
    pub fn of(self, params: &mut Params) -> &mut f64 {
        match self {
            ModelParameter::MQ => &mut params.m_q,
            ModelParameter::ML => &mut params.m_l,
            ModelParameter::L => &mut params.l,
            ModelParameter::JQ => &mut params.j_q,
            ModelParameter::LQ => &mut params.l_q,
            ModelParameter::G => &mut params.g,
        }
    }
}

/// What a Real variable of a tracker description stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RealRole {
    /// Measured state `i` (an input, in state order).
    Measured(usize),
    /// Diagonal entry `i` of Q.
    StateWeight(usize),
    /// Diagonal entry `i` of R.
    InputWeight(usize),
    /// Held rotor thrust `i` (an output).
    Command(usize),
    TrackingError,
    /// Reference load position, `y` (0) or `z` (1).
    ReferencePosition(usize),
    QpSolveTime,
    FMin,
    FMax,
    SamplePeriod,
    Model(ModelParameter),
    PhiQMax,
    ObserverForgetting,
    /// The estimated constant force on the load, `y` (0) or `z` (1) (an output).
    LoadForce(usize),
    /// The estimated load mass error (an output).
    LoadMassError,
    ObstacleMargin,
    ObstaclePenalty,
    /// The largest obstacle slack of the last sample's QP (an output).
    ObstacleSlack,
}

/// What an Integer variable of a tracker description stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IntegerRole {
    LqrMode,
    Horizon,
    QpIterations,
    FallbackCount,
}

/// What a String variable of a tracker description stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StringRole {
    Reference,
    Corridor,
}

/// What a Boolean variable of a tracker description stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BooleanRole {
    KeepMoment,
    OffsetFree,
    ObstacleConstraints,
}

/// A law's start values, as the tracker's types.
#[derive(Clone, Debug)]
pub struct TrackerStart {
    pub settings: TrackerSettings,
    pub lqr_mode: i32,
    pub horizon: i32,
    pub phi_q_max: f64,
    pub reference: &'static str,
    /// The corridor table's start value (the LQR has none: empty).
    pub corridor: &'static str,
}

/// The MPC's QP solver; a clone starts with a fresh Clarabel solver (which is not `Clone`):
/// with equilibration off, a fresh solver and an updated one give the same iterates.
pub struct QpSolver {
    pub(crate) mpc: Mpc,
    horizon: usize,
}

impl QpSolver {
    fn new(horizon: usize) -> Self {
        Self {
            mpc: Mpc::new(horizon),
            horizon,
        }
    }
}

impl Clone for QpSolver {
    fn clone(&self) -> Self {
        let mut solver = Self::new(self.horizon);
        solver.mpc.fallbacks = self.mpc.fallbacks;
        solver
    }
}

/// The control law of an FMU: its description, and what it adds to the shared tracker.
pub trait Law: Clone + 'static {
    fn info() -> &'static ModelInfo;
    fn start() -> TrackerStart;
    fn real_role(vr: u32) -> Result<RealRole, UnknownValueReference>;
    fn integer_role(vr: u32) -> Result<IntegerRole, UnknownValueReference>;
    fn boolean_role(vr: u32) -> Result<BooleanRole, UnknownValueReference>;
    fn string_role(vr: u32) -> Result<StringRole, UnknownValueReference>;
    /// At `fmi2ExitInitializationMode`: checks the law's own parameters and puts them into
    /// the settings.
    fn configure(
        settings: &mut TrackerSettings,
        horizon: i32,
        phi_q_max: f64,
    ) -> Result<(), ModelError>;
    /// The QP solver of a law that solves one.
    fn solver(settings: &TrackerSettings) -> Option<QpSolver>;
}

#[derive(Clone, Copy, Debug)]
pub struct Lqr;
#[derive(Clone, Copy, Debug)]
pub struct MpcLaw;

/// The horizon the LQR never uses (the settings' own default), kept in its FMU state.
const LQR_UNUSED_HORIZON: i32 = 20;
/// The MPC's fallback LQR uses the gain of each reference point (`lqr_mode` 1).
const MPC_FALLBACK_LQR_MODE: i32 = 1;

/// The start values both descriptions declare alike, from either generated `START`.
macro_rules! tracker_start {
    ($start:expr, lqr_mode: $lqr_mode:expr, horizon: $horizon:expr, phi_q_max: $phi_q_max:expr) => {{
        let s = $start;
        TrackerStart {
            settings: TrackerSettings {
                params: Params {
                    m_q: s.m_Q,
                    m_l: s.m_L,
                    l: s.l,
                    j_q: s.J_Q,
                    l_q: s.l_Q,
                    g: s.g,
                    ..Params::default()
                },
                dt: s.sample_period,
                q: [
                    s.Q_y_L, s.Q_z_L, s.Q_phi_L, s.Q_phi_Q, s.Q_dy_L, s.Q_dz_L, s.Q_dphi_L,
                    s.Q_dphi_Q,
                ],
                r: [s.R_F1, s.R_F2],
                f_min: s.F_min,
                f_max: s.F_max,
                horizon: $horizon as usize,
                lqr_mode: LqrMode::PerPoint,
                phi_q_max: None,
                saturation: if s.keep_moment {
                    Saturation::KeepMoment
                } else {
                    Saturation::PerRotor
                },
                offset_free: s.offset_free,
                observer_forgetting: s.observer_forgetting,
                // The obstacle rows are the MPC's (its own start values, in `MpcLaw::start`).
                obstacle_constraints: false,
                ..TrackerSettings::default()
            },
            lqr_mode: $lqr_mode,
            horizon: $horizon,
            phi_q_max: $phi_q_max,
            reference: s.reference,
            corridor: "",
        }
    }};
}

/// The roles of a description's Real variables: the ones both descriptions share, then the
/// law's own arms. One `match`, exhaustive over the law's `RealVariable`.
macro_rules! real_roles {
    ($variable:expr, $V:ident { $($own:tt)* }) => {
        match $variable {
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
            $V::F1 => RealRole::Command(0),
            $V::F2 => RealRole::Command(1),
            $V::TRACKING_ERROR => RealRole::TrackingError,
            $V::Y_L_REF => RealRole::ReferencePosition(0),
            $V::Z_L_REF => RealRole::ReferencePosition(1),
            $V::F_MIN => RealRole::FMin,
            $V::F_MAX => RealRole::FMax,
            $V::SAMPLE_PERIOD => RealRole::SamplePeriod,
            $V::R_F1 => RealRole::InputWeight(0),
            $V::R_F2 => RealRole::InputWeight(1),
            $V::M_Q => RealRole::Model(ModelParameter::MQ),
            $V::M_L => RealRole::Model(ModelParameter::ML),
            $V::L => RealRole::Model(ModelParameter::L),
            $V::J_Q => RealRole::Model(ModelParameter::JQ),
            $V::L_Q => RealRole::Model(ModelParameter::LQ),
            $V::G => RealRole::Model(ModelParameter::G),
            $V::OBSERVER_FORGETTING => RealRole::ObserverForgetting,
            $V::LOAD_FORCE_Y => RealRole::LoadForce(0),
            $V::LOAD_FORCE_Z => RealRole::LoadForce(1),
            $V::LOAD_MASS_ERROR => RealRole::LoadMassError,
            $($own)*
        }
    };
}

impl Law for Lqr {
    fn info() -> &'static ModelInfo {
        &lqr_description::MODEL
    }

    fn start() -> TrackerStart {
        tracker_start!(
            lqr_description::START,
            lqr_mode: lqr_description::START.lqr_mode,
            horizon: LQR_UNUSED_HORIZON,
            phi_q_max: 0.0
        )
    }

    fn real_role(vr: u32) -> Result<RealRole, UnknownValueReference> {
        use lqr_description::RealVariable as V;
        Ok(real_roles!(V::try_from(vr)?, V {}))
    }

    fn integer_role(vr: u32) -> Result<IntegerRole, UnknownValueReference> {
        use lqr_description::IntegerVariable as V;
        Ok(match V::try_from(vr)? {
            V::LQR_MODE => IntegerRole::LqrMode,
        })
    }

    fn boolean_role(vr: u32) -> Result<BooleanRole, UnknownValueReference> {
        use lqr_description::BooleanVariable as V;
        Ok(match V::try_from(vr)? {
            V::KEEP_MOMENT => BooleanRole::KeepMoment,
            V::OFFSET_FREE => BooleanRole::OffsetFree,
        })
    }

    fn string_role(vr: u32) -> Result<StringRole, UnknownValueReference> {
        use lqr_description::StringVariable as V;
        Ok(match V::try_from(vr)? {
            V::REFERENCE => StringRole::Reference,
        })
    }

    fn configure(
        settings: &mut TrackerSettings,
        _horizon: i32,
        _phi_q_max: f64,
    ) -> Result<(), ModelError> {
        settings.phi_q_max = None;
        Ok(())
    }

    fn solver(_settings: &TrackerSettings) -> Option<QpSolver> {
        None
    }
}

impl Law for MpcLaw {
    fn info() -> &'static ModelInfo {
        &mpc_description::MODEL
    }

    fn start() -> TrackerStart {
        let s = mpc_description::START;
        let mut start = tracker_start!(
            s,
            lqr_mode: MPC_FALLBACK_LQR_MODE,
            horizon: s.N,
            phi_q_max: s.phi_Q_max
        );
        start.settings.obstacle_constraints = s.obstacle_constraints;
        start.settings.obstacle_margin = s.obstacle_margin;
        start.settings.obstacle_penalty = s.obstacle_penalty;
        start.corridor = s.corridor;
        start
    }

    fn real_role(vr: u32) -> Result<RealRole, UnknownValueReference> {
        use mpc_description::RealVariable as V;
        Ok(real_roles!(V::try_from(vr)?, V {
            V::QP_SOLVE_TIME => RealRole::QpSolveTime,
            V::PHI_Q_MAX => RealRole::PhiQMax,
            V::OBSTACLE_MARGIN => RealRole::ObstacleMargin,
            V::OBSTACLE_PENALTY => RealRole::ObstaclePenalty,
            V::OBSTACLE_SLACK => RealRole::ObstacleSlack,
        }))
    }

    fn integer_role(vr: u32) -> Result<IntegerRole, UnknownValueReference> {
        use mpc_description::IntegerVariable as V;
        Ok(match V::try_from(vr)? {
            V::QP_ITERATIONS => IntegerRole::QpIterations,
            V::FALLBACK_COUNT => IntegerRole::FallbackCount,
            V::N => IntegerRole::Horizon,
        })
    }

    fn boolean_role(vr: u32) -> Result<BooleanRole, UnknownValueReference> {
        use mpc_description::BooleanVariable as V;
        Ok(match V::try_from(vr)? {
            V::KEEP_MOMENT => BooleanRole::KeepMoment,
            V::OFFSET_FREE => BooleanRole::OffsetFree,
            V::OBSTACLE_CONSTRAINTS => BooleanRole::ObstacleConstraints,
        })
    }

    fn string_role(vr: u32) -> Result<StringRole, UnknownValueReference> {
        use mpc_description::StringVariable as V;
        Ok(match V::try_from(vr)? {
            V::REFERENCE => StringRole::Reference,
            V::CORRIDOR => StringRole::Corridor,
        })
    }

    fn configure(
        settings: &mut TrackerSettings,
        horizon: i32,
        phi_q_max: f64,
    ) -> Result<(), ModelError> {
        settings.horizon = usize::try_from(horizon).map_err(|_| {
            ModelError::Invalid(format!(
                "N = {horizon}: expected a horizon of 1 to {MAX_HORIZON} samples"
            ))
        })?;
        settings.phi_q_max = (phi_q_max > 0.0).then_some(phi_q_max);
        Ok(())
    }

    fn solver(settings: &TrackerSettings) -> Option<QpSolver> {
        Some(QpSolver::new(settings.horizon))
    }
}
