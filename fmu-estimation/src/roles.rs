//! What each variable of a sensor or estimator description stands for, and the traits that
//! bind a description (its generated enums) to the shared models.
//!
//! What must hold: each description maps every variable of its own generated enums onto a
//! role with an exhaustive `match` and no catch-all (`crate::descriptions`), so a variable
//! added to an XML and not handled is a compile error; the models reach variables through
//! these roles only, never by a value reference.

use quadload_estimation::channels::{Channel, Kind};
use quadload_estimation::{FilterSettings, ProcessModel, SensorSettings};
use quadload_fmi_export::ModelError;
use quadload_model_description::{ModelInfo, UnknownValueReference, ValueType};
use quadload_physics::quadrotor::QuadrotorParams;
use quadload_physics::{Link, ParamError, Params, Vehicle};

/// The error of setting an output.
pub(crate) fn not_settable(value_type: ValueType, value_reference: u32) -> ModelError {
    ModelError::NotSettable {
        value_type,
        value_reference,
    }
}

/// A role the description maps but the model lacks (never for the shipped descriptions,
/// whose tests cover every variable).
pub(crate) fn unknown(value_type: ValueType, value_reference: u32) -> ModelError {
    ModelError::UnknownVariable(UnknownValueReference {
        value_type,
        value_reference,
    })
}

/// A Real parameter of the sensor's model, shared by the sensor and the estimator (the
/// same names, so a sweep sets both alike).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SensorParameter {
    SamplePeriod,
    Sigma(Kind),
    Bias(Kind),
}

impl SensorParameter {
    pub fn of(self, s: &mut SensorSettings) -> &mut f64 {
        match self {
            SensorParameter::SamplePeriod => &mut s.sample_period,
            SensorParameter::Sigma(kind) => s.sigma.get_mut(kind),
            SensorParameter::Bias(kind) => s.bias.get_mut(kind),
        }
    }
}

/// A Real variable of a sensor description.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SensorReal {
    /// The true value of channel `c` (an input).
    Truth(usize),
    /// The reading of channel `c` (an output).
    Reading(usize),
    Parameter(SensorParameter),
    DropoutRate,
    OutlierRate,
    OutlierScale,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SensorInteger {
    Latency,
    Seed,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SensorBoolean {
    /// Whether the last sample delivered a reading (an output).
    Valid,
    Measure(Kind),
}

/// A sensor FMU's description.
pub trait SensorDescription: Clone + 'static {
    fn info() -> &'static ModelInfo;
    fn channels() -> &'static [Channel];
    /// The settings of the description's start values.
    fn start() -> SensorSettings;
    fn real(vr: u32) -> Result<SensorReal, UnknownValueReference>;
    fn integer(vr: u32) -> Result<SensorInteger, UnknownValueReference>;
    fn boolean(vr: u32) -> Result<SensorBoolean, UnknownValueReference>;
}

/// A Real parameter of the filter itself.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FilterParameter {
    ProcessAcceleration,
    ProcessAngular,
    ForceSigma,
    ForceTimeConstant,
    MassErrorSigma,
    Gate,
    MaxSubstep,
}

impl FilterParameter {
    pub fn of(self, f: &mut FilterSettings) -> &mut f64 {
        match self {
            FilterParameter::ProcessAcceleration => &mut f.process_acceleration,
            FilterParameter::ProcessAngular => &mut f.process_angular,
            FilterParameter::ForceSigma => &mut f.force_sigma,
            FilterParameter::ForceTimeConstant => &mut f.force_time_constant,
            FilterParameter::MassErrorSigma => &mut f.mass_error_sigma,
            FilterParameter::Gate => &mut f.gate,
            FilterParameter::MaxSubstep => &mut f.max_substep,
        }
    }
}

/// A parameter of the estimator's own model of the vehicle (named as the variables).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VehicleParameter {
    MQ,
    ML,
    L,
    JQ,
    LQ,
    G,
}

/// A Real variable of an estimator description.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EstimatorReal {
    /// The reading of channel `c` (an input).
    Reading(usize),
    /// Rotor thrust `i` over the last sample period (an input).
    Command(usize),
    /// The estimate of state `i` (an output).
    Estimate(usize),
    /// The estimate of external force `i`.
    Force(usize),
    MassError,
    /// The variance of the estimate of state `i`.
    StateVariance(usize),
    /// The variance of the estimate of force `i`.
    ForceVariance(usize),
    MassErrorVariance,
    Nis,
    Sensor(SensorParameter),
    Filter(FilterParameter),
    Model(VehicleParameter),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EstimatorInteger {
    Latency,
    GateRecovery,
    /// Channels taken at the last sample (an output).
    NisChannels,
    /// Channels gated at the last sample (an output).
    GatedChannels,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EstimatorBoolean {
    /// Whether the sensor delivered a reading (an input).
    Valid,
    Measure(Kind),
    /// Whether a valid reading has arrived (an output).
    Initialized,
    /// Whether the estimate is in the slack-cable mode (an output).
    CableSlack,
    RigidRod,
}

/// The estimator's model of a vehicle as FMU parameters.
pub trait ModelledVehicle: ProcessModel {
    /// The parameters, in the FMU state's order.
    const PARAMETERS: &'static [VehicleParameter];
    fn parameter(&mut self, which: VehicleParameter) -> Option<&mut f64>;
    /// The link's kind as a flag (rigid rod), for a vehicle with one.
    fn rigid_rod(&self) -> Option<bool>;
    fn set_rigid_rod(&mut self, rod: bool);
    fn check(&self) -> Result<(), ParamError>;
}

impl ModelledVehicle for Params {
    const PARAMETERS: &'static [VehicleParameter] = &[
        VehicleParameter::MQ,
        VehicleParameter::ML,
        VehicleParameter::L,
        VehicleParameter::JQ,
        VehicleParameter::LQ,
        VehicleParameter::G,
    ];

    fn parameter(&mut self, which: VehicleParameter) -> Option<&mut f64> {
        Some(match which {
            VehicleParameter::MQ => &mut self.m_q,
            VehicleParameter::ML => &mut self.m_l,
            VehicleParameter::L => &mut self.l,
            VehicleParameter::JQ => &mut self.j_q,
            VehicleParameter::LQ => &mut self.l_q,
            VehicleParameter::G => &mut self.g,
        })
    }

    fn rigid_rod(&self) -> Option<bool> {
        Some(self.link == Link::RigidRod)
    }

    fn set_rigid_rod(&mut self, rod: bool) {
        self.link = if rod { Link::RigidRod } else { Link::Cable };
    }

    fn check(&self) -> Result<(), ParamError> {
        self.validate()
    }
}

impl ModelledVehicle for QuadrotorParams {
    const PARAMETERS: &'static [VehicleParameter] = &[
        VehicleParameter::MQ,
        VehicleParameter::JQ,
        VehicleParameter::LQ,
        VehicleParameter::G,
    ];

    fn parameter(&mut self, which: VehicleParameter) -> Option<&mut f64> {
        match which {
            VehicleParameter::MQ => Some(&mut self.m_q),
            VehicleParameter::JQ => Some(&mut self.j_q),
            VehicleParameter::LQ => Some(&mut self.l_q),
            VehicleParameter::G => Some(&mut self.g),
            VehicleParameter::ML | VehicleParameter::L => None,
        }
    }

    fn rigid_rod(&self) -> Option<bool> {
        None
    }

    fn set_rigid_rod(&mut self, _rod: bool) {}

    fn check(&self) -> Result<(), ParamError> {
        <QuadrotorParams as Vehicle<6, 2>>::validate(self)
    }
}

/// An estimator FMU's description.
pub trait EstimatorDescription: Clone + 'static {
    type Vehicle: ModelledVehicle;
    fn info() -> &'static ModelInfo;
    /// The filter's settings and the model of the description's start values.
    fn start() -> (FilterSettings, Self::Vehicle);
    fn real(vr: u32) -> Result<EstimatorReal, UnknownValueReference>;
    fn integer(vr: u32) -> Result<EstimatorInteger, UnknownValueReference>;
    fn boolean(vr: u32) -> Result<EstimatorBoolean, UnknownValueReference>;
}
