//! The control laws, each bound to its own model description and vehicle: `LqrTracker` and
//! `MpcTracker` (the quadrotor with a load, `load_laws`), `QuadrotorLqr` and `QuadrotorMpc`
//! (the plain quadrotor, `quadrotor_laws`).
//!
//! What must hold: each law maps every variable of its own description (the generated enums
//! of its `*_description`) onto a role of the shared tracker with an exhaustive `match` and
//! no catch-all, so a variable added to a description and not handled is a compile error;
//! what differs between the laws (their vehicle, their parameters, the QP solver) is an
//! associated type or a method of [`Law`], never a branch on the law's kind. The arms every
//! description shares are written once ([`real_roles!`]), those of a vehicle once per
//! vehicle (`load_real_roles!`, `quadrotor_real_roles!`).

use quadload_control::mpc::Mpc;
use quadload_control::schedule::{TrackerSettings, MAX_HORIZON};
use quadload_fmi_export::ModelError;
use quadload_model_description::{ModelInfo, UnknownValueReference};

pub use crate::vehicle::{ModelParameter, TrackerVehicle};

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
    /// Reference position of the tracked point (the load; the plain quadrotor's centre),
    /// `y` (0) or `z` (1).
    ReferencePosition(usize),
    QpSolveTime,
    FMin,
    FMax,
    SamplePeriod,
    Model(ModelParameter),
    /// The MPC's pitch bound (`phi_Q_max`, `phi_max`).
    PitchBound,
    ObserverForgetting,
    /// The estimated constant force on the tracked point, `y` (0) or `z` (1) (an output).
    Force(usize),
    /// The estimated mass error at the tracked point (an output).
    MassError,
    ObstacleMargin,
    ObstaclePenalty,
    /// The largest obstacle slack of the last sample's QP (an output).
    ObstacleSlack,
    /// The standard deviation of the measurement noise on the states of a kind.
    NoiseSigma(crate::noise::Kind),
    /// An estimator's force on the tracked point, `y` (0) or `z` (1) (an input).
    EstimatedForce(usize),
    /// An estimator's mass error at the tracked point (an input).
    EstimatedMassError,
}

/// What an Integer variable of a tracker description stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IntegerRole {
    LqrMode,
    Horizon,
    QpIterations,
    FallbackCount,
    /// Which path solved the last sample's QP (`quadload_control::mpc::QpPath`).
    QpPath,
    /// The measurement noise's seed.
    NoiseSeed,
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
    UseEstimatedForces,
}

/// A law's start values, as the tracker's types.
#[derive(Clone, Debug)]
pub struct TrackerStart<V, const NX: usize, const NU: usize> {
    pub settings: TrackerSettings<V, NX, NU>,
    pub lqr_mode: i32,
    pub horizon: i32,
    pub phi_q_max: f64,
    pub reference: &'static str,
    /// The corridor table's start value (the LQR has none: empty).
    pub corridor: &'static str,
    pub noise: crate::noise::MeasurementNoise,
    pub use_estimated_forces: bool,
}

/// The MPC's QP solver; a clone keeps the fallback count and the warm start (the rows the
/// next QP starts from) and starts with a fresh Clarabel solver (which is not `Clone`): with
/// equilibration off, a fresh solver and an updated one give the same iterates. So a clone
/// continues bit for bit as the original (`tests/tests/controller_state_abi.rs`).
pub struct QpSolver<const NX: usize, const NU: usize> {
    pub(crate) mpc: Mpc<NX, NU>,
    horizon: usize,
}

impl<const NX: usize, const NU: usize> QpSolver<NX, NU> {
    fn new(horizon: usize) -> Self {
        Self {
            mpc: Mpc::new(horizon),
            horizon,
        }
    }
}

impl<const NX: usize, const NU: usize> Clone for QpSolver<NX, NU> {
    fn clone(&self) -> Self {
        let mut solver = Self::new(self.horizon);
        solver.mpc.fallbacks = self.mpc.fallbacks;
        solver.mpc.set_warm_start(self.mpc.warm_start());
        solver
    }
}

/// The control law of an FMU: its vehicle and description, and what it adds to the shared
/// tracker.
pub trait Law<const NX: usize, const NU: usize>: Clone + 'static {
    /// The controller's model.
    type Vehicle: TrackerVehicle<NX, NU>;
    fn info() -> &'static ModelInfo;
    fn start() -> TrackerStart<Self::Vehicle, NX, NU>;
    fn real_role(vr: u32) -> Result<RealRole, UnknownValueReference>;
    fn integer_role(vr: u32) -> Result<IntegerRole, UnknownValueReference>;
    fn boolean_role(vr: u32) -> Result<BooleanRole, UnknownValueReference>;
    fn string_role(vr: u32) -> Result<StringRole, UnknownValueReference>;
    /// At `fmi2ExitInitializationMode`: checks the law's own parameters and puts them into
    /// the settings.
    fn configure(
        settings: &mut TrackerSettings<Self::Vehicle, NX, NU>,
        horizon: i32,
        phi_q_max: f64,
    ) -> Result<(), ModelError>;
    /// The QP solver of a law that solves one.
    fn solver(settings: &TrackerSettings<Self::Vehicle, NX, NU>) -> Option<QpSolver<NX, NU>>;
}

/// The LQR laws' [`Law::configure`]: no pitch bound (the LQR has none).
pub(crate) fn lqr_configure<V, const NX: usize, const NU: usize>(
    settings: &mut TrackerSettings<V, NX, NU>,
) -> Result<(), ModelError> {
    settings.phi_q_max = None;
    Ok(())
}

/// The MPC laws' [`Law::configure`]: the horizon and the pitch bound (0: none).
pub(crate) fn mpc_configure<V, const NX: usize, const NU: usize>(
    settings: &mut TrackerSettings<V, NX, NU>,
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

/// The MPC laws' [`Law::solver`].
pub(crate) fn mpc_solver<V, const NX: usize, const NU: usize>(
    settings: &TrackerSettings<V, NX, NU>,
) -> Option<QpSolver<NX, NU>> {
    Some(QpSolver::new(settings.horizon))
}

/// The horizon the LQR never uses (the settings' own default), kept in its FMU state.
pub(crate) const LQR_UNUSED_HORIZON: i32 = 20;
/// The MPC's fallback LQR uses the gain of each reference point (`lqr_mode` 1).
pub(crate) const MPC_FALLBACK_LQR_MODE: i32 = 1;

/// The start values every description declares alike, from a generated `START` `$s`, with
/// the vehicle's model `$params` and state weights `$q`.
macro_rules! tracker_start {
    ($s:expr, params: $params:expr, q: $q:expr, lqr_mode: $lqr_mode:expr, horizon: $horizon:expr, phi_q_max: $phi_q_max:expr) => {{
        let s = $s;
        use quadload_control::schedule::{LqrMode, Saturation, TrackerSettings};
        let mut settings = TrackerSettings::new($params, $q);
        settings.dt = s.sample_period;
        settings.r = [s.R_F1, s.R_F2];
        settings.f_min = s.F_min;
        settings.f_max = s.F_max;
        settings.horizon = $horizon as usize;
        settings.lqr_mode = LqrMode::PerPoint;
        settings.phi_q_max = None;
        settings.saturation = if s.keep_moment {
            Saturation::KeepMoment
        } else {
            Saturation::PerRotor
        };
        settings.offset_free = s.offset_free;
        settings.observer_forgetting = s.observer_forgetting;
        // The obstacle rows are the MPC's (its own start values, in its `start`).
        settings.obstacle_constraints = false;
        $crate::law::TrackerStart {
            settings,
            lqr_mode: $lqr_mode,
            horizon: $horizon,
            phi_q_max: $phi_q_max,
            reference: s.reference,
            corridor: "",
            noise: $crate::noise::MeasurementNoise {
                sigma: [
                    s.sigma_position,
                    s.sigma_angle,
                    s.sigma_velocity,
                    s.sigma_rate,
                ],
                seed: s.noise_seed,
            },
            use_estimated_forces: s.use_estimated_forces,
        }
    }};
}

/// The roles of a description's Real variables: the ones every description shares, then the
/// vehicle's and the law's own arms. One `match`, exhaustive over the law's `RealVariable`.
macro_rules! real_roles {
    ($variable:expr, $V:ident { $($own:tt)* }) => {
        match $variable {
            $V::F1 => RealRole::Command(0),
            $V::F2 => RealRole::Command(1),
            $V::TRACKING_ERROR => RealRole::TrackingError,
            $V::F_MIN => RealRole::FMin,
            $V::F_MAX => RealRole::FMax,
            $V::SAMPLE_PERIOD => RealRole::SamplePeriod,
            $V::R_F1 => RealRole::InputWeight(0),
            $V::R_F2 => RealRole::InputWeight(1),
            $V::M_Q => RealRole::Model($crate::ModelParameter::MQ),
            $V::J_Q => RealRole::Model($crate::ModelParameter::JQ),
            $V::L_Q => RealRole::Model($crate::ModelParameter::LQ),
            $V::G => RealRole::Model($crate::ModelParameter::G),
            $V::OBSERVER_FORGETTING => RealRole::ObserverForgetting,
            $V::SIGMA_POSITION => RealRole::NoiseSigma($crate::noise::Kind::Position),
            $V::SIGMA_ANGLE => RealRole::NoiseSigma($crate::noise::Kind::Angle),
            $V::SIGMA_VELOCITY => RealRole::NoiseSigma($crate::noise::Kind::Velocity),
            $V::SIGMA_RATE => RealRole::NoiseSigma($crate::noise::Kind::Rate),
            $V::MASS_ERROR_EST => RealRole::EstimatedMassError,
            $($own)*
        }
    };
}

/// The two laws of one vehicle, LQR and MPC, bound to that vehicle's generated descriptions
/// (each FMU's variables are its own enum types, so the binding is per FMU): written once,
/// and each vehicle's file names its types, its descriptions, its Real arms and start
/// values, and its pitch bound's names.
macro_rules! vehicle_laws {
    (
        vehicle: $P:ty, states: $nx:literal,
        lqr: $Lqr:ident in $lqr_md:ident,
        mpc: $Mpc:ident in $mpc_md:ident,
        real_roles: $roles:ident, start: $start:ident,
        pitch_bound: $PITCH:ident, pitch_start: $pitch:ident $(,)?
    ) => {
        impl Law<$nx, 2> for $Lqr {
            type Vehicle = $P;

            fn info() -> &'static ModelInfo {
                &$lqr_md::MODEL
            }

            fn start() -> TrackerStart<$P, $nx, 2> {
                $start!(
                    $lqr_md::START,
                    lqr_mode: $lqr_md::START.lqr_mode,
                    horizon: LQR_UNUSED_HORIZON,
                    phi_q_max: 0.0
                )
            }

            fn real_role(vr: u32) -> Result<RealRole, UnknownValueReference> {
                use $lqr_md::RealVariable as V;
                Ok($roles!(V::try_from(vr)?, V {}))
            }

            fn integer_role(vr: u32) -> Result<IntegerRole, UnknownValueReference> {
                use $lqr_md::IntegerVariable as V;
                Ok(match V::try_from(vr)? {
                    V::LQR_MODE => IntegerRole::LqrMode,
                    V::NOISE_SEED => IntegerRole::NoiseSeed,
                })
            }

            fn boolean_role(vr: u32) -> Result<BooleanRole, UnknownValueReference> {
                use $lqr_md::BooleanVariable as V;
                Ok(match V::try_from(vr)? {
                    V::KEEP_MOMENT => BooleanRole::KeepMoment,
                    V::OFFSET_FREE => BooleanRole::OffsetFree,
                    V::USE_ESTIMATED_FORCES => BooleanRole::UseEstimatedForces,
                })
            }

            fn string_role(vr: u32) -> Result<StringRole, UnknownValueReference> {
                use $lqr_md::StringVariable as V;
                Ok(match V::try_from(vr)? {
                    V::REFERENCE => StringRole::Reference,
                })
            }

            fn configure(
                settings: &mut TrackerSettings<$P, $nx, 2>,
                _horizon: i32,
                _phi_q_max: f64,
            ) -> Result<(), ModelError> {
                lqr_configure(settings)
            }

            fn solver(_settings: &TrackerSettings<$P, $nx, 2>) -> Option<QpSolver<$nx, 2>> {
                None
            }
        }

        impl Law<$nx, 2> for $Mpc {
            type Vehicle = $P;

            fn info() -> &'static ModelInfo {
                &$mpc_md::MODEL
            }

            fn start() -> TrackerStart<$P, $nx, 2> {
                let s = $mpc_md::START;
                let mut start = $start!(
                    s,
                    lqr_mode: MPC_FALLBACK_LQR_MODE,
                    horizon: s.N,
                    phi_q_max: s.$pitch
                );
                start.settings.obstacle_constraints = s.obstacle_constraints;
                start.settings.obstacle_margin = s.obstacle_margin;
                start.settings.obstacle_penalty = s.obstacle_penalty;
                start.corridor = s.corridor;
                start
            }

            fn real_role(vr: u32) -> Result<RealRole, UnknownValueReference> {
                use $mpc_md::RealVariable as V;
                Ok($roles!(V::try_from(vr)?, V {
                    V::$PITCH => RealRole::PitchBound,
                    V::QP_SOLVE_TIME => RealRole::QpSolveTime,
                    V::OBSTACLE_MARGIN => RealRole::ObstacleMargin,
                    V::OBSTACLE_PENALTY => RealRole::ObstaclePenalty,
                    V::OBSTACLE_SLACK => RealRole::ObstacleSlack,
                }))
            }

            fn integer_role(vr: u32) -> Result<IntegerRole, UnknownValueReference> {
                use $mpc_md::IntegerVariable as V;
                Ok(match V::try_from(vr)? {
                    V::QP_ITERATIONS => IntegerRole::QpIterations,
                    V::FALLBACK_COUNT => IntegerRole::FallbackCount,
                    V::QP_PATH => IntegerRole::QpPath,
                    V::N => IntegerRole::Horizon,
                    V::NOISE_SEED => IntegerRole::NoiseSeed,
                })
            }

            fn boolean_role(vr: u32) -> Result<BooleanRole, UnknownValueReference> {
                use $mpc_md::BooleanVariable as V;
                Ok(match V::try_from(vr)? {
                    V::KEEP_MOMENT => BooleanRole::KeepMoment,
                    V::OFFSET_FREE => BooleanRole::OffsetFree,
                    V::OBSTACLE_CONSTRAINTS => BooleanRole::ObstacleConstraints,
                    V::USE_ESTIMATED_FORCES => BooleanRole::UseEstimatedForces,
                })
            }

            fn string_role(vr: u32) -> Result<StringRole, UnknownValueReference> {
                use $mpc_md::StringVariable as V;
                Ok(match V::try_from(vr)? {
                    V::REFERENCE => StringRole::Reference,
                    V::CORRIDOR => StringRole::Corridor,
                })
            }

            fn configure(
                settings: &mut TrackerSettings<$P, $nx, 2>,
                horizon: i32,
                phi_q_max: f64,
            ) -> Result<(), ModelError> {
                mpc_configure(settings, horizon, phi_q_max)
            }

            fn solver(settings: &TrackerSettings<$P, $nx, 2>) -> Option<QpSolver<$nx, 2>> {
                mpc_solver(settings)
            }
        }
    };
}
