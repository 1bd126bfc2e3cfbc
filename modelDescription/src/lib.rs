//! # quadload-model-description
//!
//! The interfaces of the FMUs are written by hand, in FMI 2.0 schema order, in the
//! `modelDescription.xml` files next to this crate (`QuadLoadPlant.xml`, ...). They are the
//! single source of truth:
//!
//! - each FMU crate's build script parses its XML with [`parse`] and turns it into Rust with
//!   [`codegen::rust_module`]: value-reference constants, the variable table `MODEL`, one
//!   variable enum per type (`RealVariable`, `IntegerVariable`, `BooleanVariable`,
//!   `StringVariable`, with `TryFrom<u32>`) and the typed start values `START`. The value
//!   references compiled into the library are those of the XML, and an FMU that matches on the
//!   enums without a catch-all stops compiling when a variable is added and not handled;
//! - the packaging command ships the same XML file, byte for byte, and writes the FMU's
//!   `documentation/index.html` from it;
//! - the FMI 3.0 description of each FMU is derived from the same XML ([`fmi3`]), written by
//!   the build script beside the tables (the generated module's `XML3`), never by hand.
//!
//! The generated modules are reachable from the FMU crates' libraries, for other crates that
//! need a model's variables (an SSP writer's connectors, typed start values):
//! `quadload_plant::model_description` (fmu-plant),
//! `quadload_fmu_quadrotor::model_description` (fmu-quadrotor) and
//! `quadload_fmu_controller::{lqr_description, mpc_description}` (fmu-controller),
//! `quadload_fmu_estimation::{load_sensor_description, ...}` (fmu-estimation).
//!
//! The types here ([`Variable`], [`ModelInfo`], ...) are usable both from the generated
//! `static` tables (borrowed strings) and from descriptions parsed at run time (owned).

pub mod codegen;
pub mod fmi3;
mod parse;

use std::borrow::Cow;

pub use codegen::CodegenError;
pub use parse::{parse, ParseError};

/// Directory holding the hand-written model descriptions.
pub const XML_DIR: &str = env!("CARGO_MANIFEST_DIR");

/// Type of a scalar variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ValueType {
    Real,
    Integer,
    Boolean,
    String,
}

/// A value reference that names no variable of a type: the error of the generated
/// `TryFrom<u32>` of the variable enums.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("no {value_type:?} variable with value reference {value_reference}")]
pub struct UnknownValueReference {
    pub value_type: ValueType,
    pub value_reference: u32,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
    /// No `initial` attribute is allowed (inputs, independent variables).
    Unset,
}

/// Start value of a variable.
#[derive(Clone, Debug, PartialEq)]
pub enum Start {
    None,
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(Cow<'static, str>),
}

/// One `ScalarVariable`.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    pub name: Cow<'static, str>,
    pub value_reference: u32,
    pub value_type: ValueType,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Initial,
    pub start: Start,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub unit: Option<Cow<'static, str>>,
    pub description: Cow<'static, str>,
}

impl Variable {
    /// May `fmi2Set*` be called on this variable before `fmi2EnterInitializationMode`?
    pub fn settable_when_instantiated(&self) -> bool {
        self.causality == Causality::Input
            || (self.variability != Variability::Constant
                && matches!(self.initial, Initial::Exact | Initial::Approx))
    }

    /// May `fmi2Set*` be called in initialization mode?
    pub fn settable_in_initialization(&self) -> bool {
        self.causality == Causality::Input
            || (self.variability != Variability::Constant && self.initial == Initial::Exact)
    }

    /// May `fmi2Set*` be called between communication steps?
    pub fn settable_when_stepping(&self) -> bool {
        self.causality == Causality::Input
            || (self.causality == Causality::Parameter && self.variability == Variability::Tunable)
    }
}

/// A unit declared in `UnitDefinitions`.
#[derive(Clone, Debug, PartialEq)]
pub struct Unit {
    pub name: Cow<'static, str>,
}

/// The `<ModelExchange>` element.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelExchangeInfo {
    pub model_identifier: Cow<'static, str>,
    pub provides_directional_derivative: bool,
}

/// One continuous state: the indices (0-based, into [`ModelInfo::variables`]) of the state
/// variable and of its derivative.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ContinuousState {
    pub state: usize,
    pub derivative: usize,
}

/// What an FMU implementation needs to know of its model description.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelInfo {
    pub model_name: Cow<'static, str>,
    /// The `<CoSimulation>` element's identifier (the `<ModelExchange>` one's when the FMU has
    /// no Co-Simulation interface).
    pub model_identifier: Cow<'static, str>,
    /// Whether the FMU has a `<CoSimulation>` element.
    pub co_simulation: bool,
    /// `providesDirectionalDerivative` of `<CoSimulation>`.
    pub provides_directional_derivative: bool,
    /// The `<ModelExchange>` element, if any.
    pub model_exchange: Option<ModelExchangeInfo>,
    /// `numberOfEventIndicators`.
    pub number_of_event_indicators: usize,
    /// The continuous states, in the order of `ModelStructure/Derivatives` (the order of
    /// `fmi2GetContinuousStates`).
    pub continuous_states: Cow<'static, [ContinuousState]>,
    pub guid: Cow<'static, str>,
    pub description: Cow<'static, str>,
    pub version: Cow<'static, str>,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub default_step_size: Option<f64>,
    pub default_stop_time: Option<f64>,
    pub default_tolerance: Option<f64>,
    pub log_categories: Cow<'static, [Cow<'static, str>]>,
    pub units: Cow<'static, [Cow<'static, str>]>,
    pub variables: Cow<'static, [Variable]>,
}

impl ModelInfo {
    /// The variable of a type with a value reference.
    pub fn variable(&self, value_type: ValueType, vr: u32) -> Option<&Variable> {
        self.variables
            .iter()
            .find(|v| v.value_type == value_type && v.value_reference == vr)
    }

    /// Whether the FMU's FMI 3.0 Co-Simulation stops at events of its own (early return and
    /// event mode: `mightReturnEarlyFromDoStep`, `hasEventMode`): those with event indicators,
    /// whose Model Exchange locates the same events (the load plant: the cable's switches).
    pub fn co_simulation_has_events(&self) -> bool {
        self.co_simulation && self.model_exchange.is_some() && self.number_of_event_indicators > 0
    }

    pub fn variable_by_name(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }
}

/// The hand-written model descriptions, as shipped in the FMUs.
pub mod files {
    /// `QuadLoadPlant.xml`.
    pub const PLANT: &str = include_str!("../QuadLoadPlant.xml");
    /// `QuadrotorPlant.xml`.
    pub const QUADROTOR: &str = include_str!("../QuadrotorPlant.xml");
    /// `LqrTracker.xml`.
    pub const LQR: &str = include_str!("../LqrTracker.xml");
    /// `MpcTracker.xml`.
    pub const MPC: &str = include_str!("../MpcTracker.xml");
    /// `QuadrotorLqr.xml`.
    pub const QUADROTOR_LQR: &str = include_str!("../QuadrotorLqr.xml");
    /// `QuadrotorMpc.xml`.
    pub const QUADROTOR_MPC: &str = include_str!("../QuadrotorMpc.xml");
    /// `QuadLoadSensor.xml`: the load vehicle's sensor suite (issue 26).
    pub const LOAD_SENSOR: &str = include_str!("../QuadLoadSensor.xml");
    /// `QuadrotorSensor.xml`: the plain quadrotor's sensor suite.
    pub const QUADROTOR_SENSOR: &str = include_str!("../QuadrotorSensor.xml");
    /// `QuadLoadEstimator.xml`: the load vehicle's state estimator.
    pub const LOAD_ESTIMATOR: &str = include_str!("../QuadLoadEstimator.xml");
    /// `QuadrotorEstimator.xml`: the plain quadrotor's state estimator.
    pub const QUADROTOR_ESTIMATOR: &str = include_str!("../QuadrotorEstimator.xml");
}
