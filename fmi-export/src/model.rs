//! What an FMU's model implements; the export layer does the rest.

use std::path::PathBuf;

use quadload_model_description::{ModelInfo, UnknownValueReference, ValueType};

use crate::error::ModelError;
use crate::logger::Logger;

/// What the host gave `fmi2Instantiate`, copied.
#[derive(Clone, Debug)]
pub struct Environment {
    pub instance_name: String,
    /// The FMU's `resources/` folder, when the host gave a resource location.
    pub resource_dir: Option<PathBuf>,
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

    /// Appends the complete instance state (for FMU-state serialization); a model lists
    /// its fields once, over [`StateFields`](crate::StateFields), for this and
    /// [`Model::deserialize`].
    fn serialize(&self, out: &mut Vec<u8>);

    /// Restores what [`Model::serialize`] wrote.
    fn deserialize(&mut self, bytes: &[u8]) -> Result<(), ModelError>;
}
