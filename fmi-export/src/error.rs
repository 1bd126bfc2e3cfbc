//! The errors of the export layer and of the models behind it.
//!
//! What must hold: each error's message is the text the host's logger receives after the
//! function name (`fmi2SetReal: ...`), so the texts are part of the FMUs' behaviour and stay
//! as they are.

use quadload_model_description::{Causality, UnknownValueReference, ValueType, Variability};
use thiserror::Error;

/// Why a model refused a call (the error of every [`Model`](crate::Model) method).
#[derive(Clone, Debug, PartialEq, Error)]
pub enum ModelError {
    /// No variable of this type has the value reference.
    #[error(transparent)]
    UnknownVariable(#[from] UnknownValueReference),
    /// The variable exists but the model never lets it be set (an output).
    #[error("{}", not_settable(*value_type, *value_reference))]
    NotSettable {
        value_type: ValueType,
        value_reference: u32,
    },
    /// A value, or a combination of values, the model cannot work with; the message names
    /// the variable and what was expected.
    #[error("{0}")]
    Invalid(String),
    /// A serialized FMU state could not be read back.
    #[error(transparent)]
    State(#[from] StateError),
    /// A `file:` URI (resource location or a path parameter) is malformed.
    #[error(transparent)]
    Uri(#[from] UriError),
}

fn not_settable(value_type: ValueType, value_reference: u32) -> String {
    match value_type {
        // The Real message has always named no type; kept as hosts' logs show it.
        ValueType::Real => format!("variable with value reference {value_reference} cannot be set"),
        other => format!("{other:?} variable with value reference {value_reference} cannot be set"),
    }
}

/// Why serialized FMU-state bytes could not be read back.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum StateError {
    #[error("serialized FMU state is truncated")]
    Truncated,
    #[error("not a serialized quadload FMU state")]
    NotAState,
    #[error("serialized FMU state of format version {found}: this FMU reads version {expected}")]
    Version { found: u32, expected: u32 },
    #[error("serialized FMU state is corrupt: its checksum is {stored:#010x}, its bytes give {computed:#010x}")]
    Checksum { stored: u32, computed: u32 },
    #[error("the serialized state belongs to another FMU (GUID differs from {0})")]
    OtherFmu(String),
    #[error("serialized state has an unknown phase")]
    UnknownPhase,
    #[error("serialized string is not UTF-8")]
    NotUtf8,
    /// Bytes left after the model's last field; names the model (`plant`, `controller`).
    #[error("serialized {0} state has trailing bytes")]
    TrailingBytes(&'static str),
    /// A field with a value the model never writes.
    #[error("{0}")]
    Invalid(String),
}

/// Why a `file:` URI gives no local path.
#[derive(Clone, Debug, PartialEq, Eq, Error)]
pub enum UriError {
    #[error("resource location \"{0}\" is not a file: URI")]
    NotFileUri(String),
    #[error("resource location \"{0}\" has no absolute path")]
    NoAbsolutePath(String),
    #[error("resource location \"{0}\" has a bad percent-escape")]
    BadPercentEscape(String),
    #[error("resource location \"{0}\" is not UTF-8")]
    NotUtf8(String),
}

/// `fmi2SetDebugLogging` named a category the model description does not declare.
#[derive(Clone, Debug, PartialEq, Eq, Error)]
#[error("unknown log category \"{category}\"; known: {known}")]
pub struct LogCategoryError {
    pub category: String,
    /// The declared categories, comma-separated.
    pub known: String,
}

/// Why the export layer refused or failed an FMI call.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum CallError {
    #[error("{function} is not allowed in state \"{state}\" (allowed in: {allowed})")]
    NotAllowedInState {
        function: String,
        state: &'static str,
        /// The states that allow the call, comma-separated.
        allowed: String,
    },
    #[error(
        "unknown value reference {value_reference} for type {value_type:?} in {model_identifier}"
    )]
    UnknownValueReference {
        value_type: ValueType,
        value_reference: u32,
        model_identifier: String,
    },
    #[error("{function}: variable \"{name}\" ({causality:?} {variability:?}) cannot be set in state \"{state}\"")]
    NotSettable {
        function: String,
        name: String,
        causality: Causality,
        variability: Variability,
        state: &'static str,
    },
    /// An argument the layer checks itself (NULL pointers, non-finite times, bounds, ...).
    #[error("{0}")]
    Argument(String),
    #[error(transparent)]
    Model(#[from] ModelError),
    /// `fmi2DoStep` failed and the instance cannot continue ([`StepError::Error`](crate::StepError)).
    #[error("{0}")]
    StepFailed(String),
    #[error(transparent)]
    State(#[from] StateError),
    #[error(transparent)]
    Uri(#[from] UriError),
    #[error(transparent)]
    LogCategory(#[from] LogCategoryError),
}

impl From<String> for CallError {
    fn from(message: String) -> Self {
        CallError::Argument(message)
    }
}

impl From<&str> for CallError {
    fn from(message: &str) -> Self {
        CallError::Argument(message.to_string())
    }
}
