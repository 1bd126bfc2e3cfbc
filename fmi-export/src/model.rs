//! What an FMU's model implements; the export layer does the rest.

use std::path::PathBuf;

use quadload_model_description::{ModelInfo, UnknownValueReference, ValueType};

use crate::error::ModelError;
use crate::logger::Logger;

/// Which FMI interface an instance serves (`fmuType` of `fmi2Instantiate`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interface {
    CoSimulation,
    ModelExchange,
}

impl Interface {
    /// The interface as the standard names it in messages.
    pub fn name(self) -> &'static str {
        match self {
            Interface::CoSimulation => "Co-Simulation",
            Interface::ModelExchange => "Model Exchange",
        }
    }
}

/// What the host gave `fmi2Instantiate`, copied.
#[derive(Clone, Debug)]
pub struct Environment {
    pub instance_name: String,
    /// The FMU's `resources/` folder, when the host gave a resource location.
    pub resource_dir: Option<PathBuf>,
    /// The interface the host instantiated.
    pub interface: Interface,
}

/// What one event iteration (`fmi2NewDiscreteStates`) found.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EventUpdate {
    /// Another iteration is needed before continuous time may resume.
    pub new_discrete_states_needed: bool,
    pub terminate_simulation: bool,
    pub nominals_of_continuous_states_changed: bool,
    /// The continuous states jumped: the host must read them again.
    pub values_of_continuous_states_changed: bool,
    /// The next time event, if any.
    pub next_event_time: Option<f64>,
}

/// The Model Exchange side of a model: its continuous states, their derivatives, its event
/// indicators and event iteration. The export layer has checked, before any call, that the
/// instance is a Model Exchange one in a state that allows the call, that vector lengths
/// are the model description's (`continuous_states`, `numberOfEventIndicators`) and that
/// states and times given are finite.
pub trait ModelExchange: Model {
    /// `fmi2SetTime`.
    fn set_time(&mut self, time: f64) -> Result<(), ModelError>;
    /// `fmi2GetContinuousStates`, in the order of the description's derivatives.
    fn continuous_states(&mut self, states: &mut [f64]) -> Result<(), ModelError>;
    /// `fmi2SetContinuousStates`.
    fn set_continuous_states(&mut self, states: &[f64]) -> Result<(), ModelError>;
    /// `fmi2GetDerivatives`.
    fn derivatives(&mut self, derivatives: &mut [f64]) -> Result<(), ModelError>;
    /// `fmi2GetEventIndicators`.
    fn event_indicators(&mut self, indicators: &mut [f64]) -> Result<(), ModelError>;
    /// `fmi2GetNominalsOfContinuousStates` (default: all 1).
    fn nominals(&mut self, nominals: &mut [f64]) -> Result<(), ModelError> {
        nominals.fill(1.0);
        Ok(())
    }
    /// `fmi2NewDiscreteStates`: one event iteration at the current time.
    fn update_discrete_states(&mut self, log: &Logger) -> Result<EventUpdate, ModelError>;
    /// `fmi2CompletedIntegratorStep`: whether the model asks for event mode now (a step
    /// event; default: never).
    fn completed_integrator_step(&mut self) -> Result<bool, ModelError> {
        Ok(false)
    }
}

/// How a step failed.
#[derive(Clone, Debug, PartialEq)]
pub enum StepError {
    /// The step cannot be completed, but the instance is intact (`fmi2Discard`).
    Discard(String),
    /// The instance cannot continue (`fmi2Error`).
    Error(String),
}

fn unknown(value_type: ValueType, value_reference: u32) -> ModelError {
    ModelError::UnknownVariable(UnknownValueReference {
        value_type,
        value_reference,
    })
}

/// The model behind one FMU. The export layer has already checked, against the model
/// description, that each value reference exists, has the right type and may be set in
/// the current state, and that Real values are finite and within `min`/`max`; the model
/// checks what depends on its own meaning.
pub trait Model: Sized + Clone + 'static {
    /// The model description this model implements (generated from its XML).
    fn info() -> &'static ModelInfo;

    /// A new instance with start values.
    fn instantiate(env: &Environment, log: &Logger) -> Result<Self, ModelError>;

    fn get_real(&mut self, vr: u32) -> Result<f64, ModelError>;
    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), ModelError>;

    fn get_integer(&mut self, vr: u32) -> Result<i32, ModelError> {
        Err(unknown(ValueType::Integer, vr))
    }
    fn set_integer(&mut self, vr: u32, _value: i32) -> Result<(), ModelError> {
        Err(unknown(ValueType::Integer, vr))
    }
    fn get_boolean(&mut self, vr: u32) -> Result<bool, ModelError> {
        Err(unknown(ValueType::Boolean, vr))
    }
    fn set_boolean(&mut self, vr: u32, _value: bool) -> Result<(), ModelError> {
        Err(unknown(ValueType::Boolean, vr))
    }
    fn get_string(&mut self, vr: u32) -> Result<String, ModelError> {
        Err(unknown(ValueType::String, vr))
    }
    fn set_string(&mut self, vr: u32, _value: &str) -> Result<(), ModelError> {
        Err(unknown(ValueType::String, vr))
    }

    /// `fmi2SetupExperiment`: the tolerance is `None` when the host defined none.
    fn setup_experiment(
        &mut self,
        _tolerance: Option<f64>,
        _start_time: f64,
    ) -> Result<(), ModelError> {
        Ok(())
    }

    /// `fmi2ExitInitializationMode`: check the parameters together and compute the outputs.
    fn exit_initialization(&mut self, log: &Logger) -> Result<(), ModelError>;

    /// Advance from `t` by `h > 0` with the current inputs held.
    fn do_step(&mut self, t: f64, h: f64, log: &Logger) -> Result<(), StepError>;

    /// As [`Model::do_step`], but a model with events of its own (the cable's switches) stops
    /// at the first one strictly inside the step and returns its time (FMI 3.0's early
    /// return, for a host that allows it). Stepping on from there must fly as one step over
    /// the event would. The default has no events: the whole step.
    fn do_step_until_event(
        &mut self,
        t: f64,
        h: f64,
        log: &Logger,
    ) -> Result<Option<f64>, StepError> {
        self.do_step(t, h, log).map(|()| None)
    }

    /// Appends the complete instance state (for FMU-state serialization); a model lists
    /// its fields once, over [`StateFields`](crate::StateFields), for this and
    /// [`Model::deserialize`].
    fn serialize(&self, out: &mut Vec<u8>);

    /// Restores what [`Model::serialize`] wrote.
    fn deserialize(&mut self, bytes: &[u8]) -> Result<(), ModelError>;

    /// `fmi2GetDirectionalDerivative`: `sensitivity = (d unknowns / d knowns) seed` at the
    /// current point (`unknowns` outputs or derivatives, `knowns` inputs or states, as the
    /// model defines). The model checks the value references itself, each against its
    /// generated enum (O(1)): a host takes a Jacobian in one call per seed column, and the
    /// layer's search of the description would cost more than the derivative. The layer has
    /// checked the buffers and the seed. Models that provide none keep this default, which
    /// refuses.
    fn directional_derivative(
        &mut self,
        _unknowns: &[u32],
        _knowns: &[u32],
        _seed: &[f64],
        _sensitivity: &mut [f64],
    ) -> Result<(), ModelError> {
        Err(ModelError::Invalid(
            "not supported: providesDirectionalDerivative is false".into(),
        ))
    }
}
