//! The four descriptions bound to the shared models: `QuadLoadSensor`, `QuadrotorSensor`
//! (sensors), `QuadLoadEstimator`, `QuadrotorEstimator` (estimators), each mapping every
//! variable of its own generated enums onto a role with an exhaustive `match` (the arms the
//! descriptions share written once, in the macros here).

use quadload_estimation::channels::{Channel, Kind, PerKind};
use quadload_estimation::model::{LOAD_CHANNELS, QUADROTOR_CHANNELS};
use quadload_estimation::{FilterSettings, SensorSettings};
use quadload_model_description::{ModelInfo, UnknownValueReference};
use quadload_physics::quadrotor::QuadrotorParams;
use quadload_physics::{Link, Params};

use crate::roles::{
    EstimatorBoolean, EstimatorDescription, EstimatorInteger, EstimatorReal, FilterParameter,
    SensorBoolean, SensorDescription, SensorInteger, SensorParameter, SensorReal, VehicleParameter,
};
use crate::{
    load_estimator_description, load_sensor_description, quadrotor_estimator_description,
    quadrotor_sensor_description,
};

/// `QuadLoadSensor.fmu`'s description.
#[derive(Clone, Copy, Debug)]
pub struct LoadSensor;
/// `QuadrotorSensor.fmu`'s description.
#[derive(Clone, Copy, Debug)]
pub struct QuadrotorSensor;
/// `QuadLoadEstimator.fmu`'s description.
#[derive(Clone, Copy, Debug)]
pub struct LoadEstimator;
/// `QuadrotorEstimator.fmu`'s description.
#[derive(Clone, Copy, Debug)]
pub struct QuadrotorEstimator;

/// The sensor's model from a generated `START` (the sensor's and the estimator's alike).
macro_rules! sensor_start {
    ($s:expr, $($rest:tt)*) => {{
        let s = $s;
        SensorSettings {
            sigma: PerKind([s.sigma_position, s.sigma_angle, s.sigma_velocity, s.sigma_rate]),
            bias: PerKind([s.bias_position, s.bias_angle, s.bias_velocity, s.bias_rate]),
            measured: PerKind([
                s.measure_position,
                s.measure_angle,
                s.measure_velocity,
                s.measure_rate,
            ]),
            sample_period: s.sample_period,
            // Negative starts are impossible (the descriptions' min is 0); checked again at
            // initialization for values set by a host.
            latency: s.latency.max(0) as u32,
            $($rest)*
        }
    }};
}

/// The Real arms of the sensor's model, shared by sensors and estimators, then the others.
macro_rules! sensor_parameter_roles {
    ($variable:expr, $V:ident, $wrap:path { $($own:tt)* }) => {
        match $variable {
            $V::SAMPLE_PERIOD => $wrap(SensorParameter::SamplePeriod),
            $V::SIGMA_POSITION => $wrap(SensorParameter::Sigma(Kind::Position)),
            $V::SIGMA_ANGLE => $wrap(SensorParameter::Sigma(Kind::Angle)),
            $V::SIGMA_VELOCITY => $wrap(SensorParameter::Sigma(Kind::Velocity)),
            $V::SIGMA_RATE => $wrap(SensorParameter::Sigma(Kind::Rate)),
            $V::BIAS_POSITION => $wrap(SensorParameter::Bias(Kind::Position)),
            $V::BIAS_ANGLE => $wrap(SensorParameter::Bias(Kind::Angle)),
            $V::BIAS_VELOCITY => $wrap(SensorParameter::Bias(Kind::Velocity)),
            $V::BIAS_RATE => $wrap(SensorParameter::Bias(Kind::Rate)),
            $($own)*
        }
    };
}

/// A sensor description: its generated module, channels, and the arms of its channels.
macro_rules! sensor_description {
    ($D:ident, $md:ident, $channels:expr, { $($channel_arms:tt)* }) => {
        impl SensorDescription for $D {
            fn info() -> &'static ModelInfo {
                &$md::MODEL
            }

            fn channels() -> &'static [Channel] {
                &$channels
            }

            fn start() -> SensorSettings {
                let s = $md::START;
                sensor_start!(
                    s,
                    dropout_rate: s.dropout_rate,
                    outlier_rate: s.outlier_rate,
                    outlier_scale: s.outlier_scale,
                    seed: s.noise_seed,
                )
            }

            fn real(vr: u32) -> Result<SensorReal, UnknownValueReference> {
                use $md::RealVariable as V;
                use SensorReal::{Reading, Truth};
                Ok(sensor_parameter_roles!(V::try_from(vr)?, V, SensorReal::Parameter {
                    V::DROPOUT_RATE => SensorReal::DropoutRate,
                    V::OUTLIER_RATE => SensorReal::OutlierRate,
                    V::OUTLIER_SCALE => SensorReal::OutlierScale,
                    $($channel_arms)*
                }))
            }

            fn integer(vr: u32) -> Result<SensorInteger, UnknownValueReference> {
                use $md::IntegerVariable as V;
                Ok(match V::try_from(vr)? {
                    V::LATENCY => SensorInteger::Latency,
                    V::NOISE_SEED => SensorInteger::Seed,
                })
            }

            fn boolean(vr: u32) -> Result<SensorBoolean, UnknownValueReference> {
                use $md::BooleanVariable as V;
                Ok(match V::try_from(vr)? {
                    V::VALID => SensorBoolean::Valid,
                    V::MEASURE_POSITION => SensorBoolean::Measure(Kind::Position),
                    V::MEASURE_ANGLE => SensorBoolean::Measure(Kind::Angle),
                    V::MEASURE_VELOCITY => SensorBoolean::Measure(Kind::Velocity),
                    V::MEASURE_RATE => SensorBoolean::Measure(Kind::Rate),
                })
            }
        }
    };
}

sensor_description!(LoadSensor, load_sensor_description, LOAD_CHANNELS, {
    V::Y_L => Truth(0), V::Z_L => Truth(1), V::PHI_L => Truth(2), V::PHI_Q => Truth(3),
    V::DY_L => Truth(4), V::DZ_L => Truth(5), V::DPHI_L => Truth(6), V::DPHI_Q => Truth(7),
    V::Y_Q => Truth(8), V::Z_Q => Truth(9), V::DY_Q => Truth(10), V::DZ_Q => Truth(11),
    V::Y_L_MEAS => Reading(0), V::Z_L_MEAS => Reading(1), V::PHI_L_MEAS => Reading(2),
    V::PHI_Q_MEAS => Reading(3), V::DY_L_MEAS => Reading(4), V::DZ_L_MEAS => Reading(5),
    V::DPHI_L_MEAS => Reading(6), V::DPHI_Q_MEAS => Reading(7), V::Y_Q_MEAS => Reading(8),
    V::Z_Q_MEAS => Reading(9), V::DY_Q_MEAS => Reading(10), V::DZ_Q_MEAS => Reading(11),
});

sensor_description!(QuadrotorSensor, quadrotor_sensor_description, QUADROTOR_CHANNELS, {
    V::Y => Truth(0), V::Z => Truth(1), V::PHI => Truth(2),
    V::DY => Truth(3), V::DZ => Truth(4), V::DPHI => Truth(5),
    V::Y_MEAS => Reading(0), V::Z_MEAS => Reading(1), V::PHI_MEAS => Reading(2),
    V::DY_MEAS => Reading(3), V::DZ_MEAS => Reading(4), V::DPHI_MEAS => Reading(5),
});

/// The filter's settings from a generated `START`.
macro_rules! filter_start {
    ($s:expr) => {{
        let s = $s;
        FilterSettings {
            sensor: sensor_start!(s, ..SensorSettings::default()),
            process_acceleration: s.process_acceleration,
            process_angular: s.process_angular,
            force_sigma: s.force_sigma,
            force_time_constant: s.force_time_constant,
            mass_error_sigma: s.mass_error_sigma,
            gate: s.gate,
            gate_recovery: s.gate_recovery.max(0) as u32,
            max_substep: s.max_substep,
            ..FilterSettings::default()
        }
    }};
}

/// An estimator description's roles: the arms every estimator shares, then its own.
macro_rules! estimator_roles {
    ($D:ident, $md:ident, real: { $($real:tt)* }, boolean: { $($boolean:tt)* }) => {
        fn info() -> &'static ModelInfo {
            &$md::MODEL
        }

        fn real(vr: u32) -> Result<EstimatorReal, UnknownValueReference> {
            use $md::RealVariable as V;
            use EstimatorReal::{Estimate, Force, Reading, StateVariance, ForceVariance};
            use VehicleParameter as P;
            use FilterParameter as F;
            Ok(sensor_parameter_roles!(V::try_from(vr)?, V, EstimatorReal::Sensor {
                V::F1 => EstimatorReal::Command(0),
                V::F2 => EstimatorReal::Command(1),
                V::MASS_ERROR_EST => EstimatorReal::MassError,
                V::VAR_MASS_ERROR => EstimatorReal::MassErrorVariance,
                V::NIS => EstimatorReal::Nis,
                V::PROCESS_ACCELERATION => EstimatorReal::Filter(F::ProcessAcceleration),
                V::PROCESS_ANGULAR => EstimatorReal::Filter(F::ProcessAngular),
                V::FORCE_SIGMA => EstimatorReal::Filter(F::ForceSigma),
                V::FORCE_TIME_CONSTANT => EstimatorReal::Filter(F::ForceTimeConstant),
                V::MASS_ERROR_SIGMA => EstimatorReal::Filter(F::MassErrorSigma),
                V::GATE => EstimatorReal::Filter(F::Gate),
                V::MAX_SUBSTEP => EstimatorReal::Filter(F::MaxSubstep),
                V::M_Q => EstimatorReal::Model(P::MQ),
                V::J_Q => EstimatorReal::Model(P::JQ),
                V::L_Q => EstimatorReal::Model(P::LQ),
                V::G => EstimatorReal::Model(P::G),
                $($real)*
            }))
        }

        fn integer(vr: u32) -> Result<EstimatorInteger, UnknownValueReference> {
            use $md::IntegerVariable as V;
            Ok(match V::try_from(vr)? {
                V::LATENCY => EstimatorInteger::Latency,
                V::GATE_RECOVERY => EstimatorInteger::GateRecovery,
                V::NIS_CHANNELS => EstimatorInteger::NisChannels,
                V::GATED_CHANNELS => EstimatorInteger::GatedChannels,
            })
        }

        fn boolean(vr: u32) -> Result<EstimatorBoolean, UnknownValueReference> {
            use $md::BooleanVariable as V;
            Ok(match V::try_from(vr)? {
                V::VALID => EstimatorBoolean::Valid,
                V::MEASURE_POSITION => EstimatorBoolean::Measure(Kind::Position),
                V::MEASURE_ANGLE => EstimatorBoolean::Measure(Kind::Angle),
                V::MEASURE_VELOCITY => EstimatorBoolean::Measure(Kind::Velocity),
                V::MEASURE_RATE => EstimatorBoolean::Measure(Kind::Rate),
                V::INITIALIZED => EstimatorBoolean::Initialized,
                $($boolean)*
            })
        }
    };
}

impl EstimatorDescription for LoadEstimator {
    type Vehicle = Params;

    fn start() -> (FilterSettings, Params) {
        let s = load_estimator_description::START;
        let params = Params {
            m_q: s.m_Q,
            m_l: s.m_L,
            l: s.l,
            j_q: s.J_Q,
            l_q: s.l_Q,
            g: s.g,
            link: if s.rigid_rod {
                Link::RigidRod
            } else {
                Link::Cable
            },
        };
        (filter_start!(s), params)
    }

    estimator_roles!(LoadEstimator, load_estimator_description, real: {
        V::Y_L_MEAS => Reading(0), V::Z_L_MEAS => Reading(1), V::PHI_L_MEAS => Reading(2),
        V::PHI_Q_MEAS => Reading(3), V::DY_L_MEAS => Reading(4), V::DZ_L_MEAS => Reading(5),
        V::DPHI_L_MEAS => Reading(6), V::DPHI_Q_MEAS => Reading(7), V::Y_Q_MEAS => Reading(8),
        V::Z_Q_MEAS => Reading(9), V::DY_Q_MEAS => Reading(10), V::DZ_Q_MEAS => Reading(11),
        V::Y_L_EST => Estimate(0), V::Z_L_EST => Estimate(1), V::PHI_L_EST => Estimate(2),
        V::PHI_Q_EST => Estimate(3), V::DY_L_EST => Estimate(4), V::DZ_L_EST => Estimate(5),
        V::DPHI_L_EST => Estimate(6), V::DPHI_Q_EST => Estimate(7),
        V::F_LY_EST => Force(0), V::F_LZ_EST => Force(1), V::F_QY_EST => Force(2),
        V::F_QZ_EST => Force(3),
        V::VAR_Y_L => StateVariance(0), V::VAR_Z_L => StateVariance(1),
        V::VAR_PHI_L => StateVariance(2), V::VAR_PHI_Q => StateVariance(3),
        V::VAR_DY_L => StateVariance(4), V::VAR_DZ_L => StateVariance(5),
        V::VAR_DPHI_L => StateVariance(6), V::VAR_DPHI_Q => StateVariance(7),
        V::VAR_F_LY => ForceVariance(0), V::VAR_F_LZ => ForceVariance(1),
        V::VAR_F_QY => ForceVariance(2), V::VAR_F_QZ => ForceVariance(3),
        V::M_L => EstimatorReal::Model(P::ML),
        V::L => EstimatorReal::Model(P::L),
    }, boolean: {
        V::CABLE_SLACK_EST => EstimatorBoolean::CableSlack,
        V::RIGID_ROD => EstimatorBoolean::RigidRod,
    });
}

impl EstimatorDescription for QuadrotorEstimator {
    type Vehicle = QuadrotorParams;

    fn start() -> (FilterSettings, QuadrotorParams) {
        let s = quadrotor_estimator_description::START;
        let params = QuadrotorParams {
            m_q: s.m_Q,
            j_q: s.J_Q,
            l_q: s.l_Q,
            g: s.g,
        };
        (filter_start!(s), params)
    }

    estimator_roles!(QuadrotorEstimator, quadrotor_estimator_description, real: {
        V::Y_MEAS => Reading(0), V::Z_MEAS => Reading(1), V::PHI_MEAS => Reading(2),
        V::DY_MEAS => Reading(3), V::DZ_MEAS => Reading(4), V::DPHI_MEAS => Reading(5),
        V::Y_EST => Estimate(0), V::Z_EST => Estimate(1), V::PHI_EST => Estimate(2),
        V::DY_EST => Estimate(3), V::DZ_EST => Estimate(4), V::DPHI_EST => Estimate(5),
        V::F_Y_EST => Force(0), V::F_Z_EST => Force(1),
        V::VAR_Y => StateVariance(0), V::VAR_Z => StateVariance(1),
        V::VAR_PHI => StateVariance(2), V::VAR_DY => StateVariance(3),
        V::VAR_DZ => StateVariance(4), V::VAR_DPHI => StateVariance(5),
        V::VAR_F_Y => ForceVariance(0), V::VAR_F_Z => ForceVariance(1),
    }, boolean: {});
}
