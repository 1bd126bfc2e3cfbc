//! One FMU instance: the model, the FMI state machine and the host's callbacks.

use std::ffi::CString;

use quadload_model_description::{ModelInfo, ValueType, Variable};

use crate::error::{CallError, ModelError, StateError};
use crate::logger::Logger;
use crate::model::Model;
use crate::state::Reader;

/// States of the FMI 2.0 co-simulation state machine.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
}

impl Phase {
    pub fn name(self) -> &'static str {
        match self {
            Phase::Instantiated => "instantiated",
            Phase::InitializationMode => "initialization mode",
            Phase::StepComplete => "step complete",
            Phase::StepFailed => "step failed",
            Phase::Terminated => "terminated",
            Phase::Error => "error",
        }
    }

    pub fn to_byte(self) -> u8 {
        self as u8
    }

    pub fn from_byte(b: u8) -> Option<Self> {
        [
            Phase::Instantiated,
            Phase::InitializationMode,
            Phase::StepComplete,
            Phase::StepFailed,
            Phase::Terminated,
            Phase::Error,
        ]
        .get(b as usize)
        .copied()
    }
}

/// Marks a live instance, to catch stale or foreign pointers early.
pub const INSTANCE_MAGIC: u64 = 0x7175_6164_6c6f_6164; // "quadload"
pub const STATE_MAGIC: u64 = 0x7175_6164_7374_6174;

pub struct Instance<M: Model> {
    pub magic: u64,
    pub env: crate::model::Environment,
    pub logger: Logger,
    pub phase: Phase,
    pub model: M,
    pub time: f64,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    /// Strings handed out by `fmi2GetString`, alive until the next call.
    pub strings: Vec<CString>,
}

/// A saved FMU state (`fmi2GetFMUstate`).
#[derive(Clone)]
pub struct SavedState<M: Model> {
    pub magic: u64,
    pub model: M,
    pub phase: Phase,
    pub time: f64,
    pub start_time: f64,
    pub stop_time: Option<f64>,
}

impl<M: Model> Instance<M> {
    pub fn info() -> &'static ModelInfo {
        M::info()
    }

    /// Logs and returns the error for a call made in a state that does not allow it.
    pub fn require(&self, function: &str, allowed: &[Phase]) -> Result<(), CallError> {
        if allowed.contains(&self.phase) {
            Ok(())
        } else {
            let names: Vec<&str> = allowed.iter().map(|p| p.name()).collect();
            Err(CallError::NotAllowedInState {
                function: function.to_string(),
                state: self.phase.name(),
                allowed: names.join(", "),
            })
        }
    }

    /// The variable of `value_type` with reference `vr`, or an error naming both.
    pub fn variable(value_type: ValueType, vr: u32) -> Result<&'static Variable, CallError> {
        M::info()
            .variable(value_type, vr)
            .ok_or_else(|| CallError::UnknownValueReference {
                value_type,
                value_reference: vr,
                model_identifier: M::info().model_identifier.to_string(),
            })
    }

    /// Checks that `fmi2Set*` may write `var` now.
    pub fn check_settable(&self, function: &str, var: &Variable) -> Result<(), CallError> {
        let ok = match self.phase {
            Phase::Instantiated => var.settable_when_instantiated(),
            Phase::InitializationMode => var.settable_in_initialization(),
            Phase::StepComplete => var.settable_when_stepping(),
            _ => false,
        };
        if ok {
            Ok(())
        } else {
            Err(CallError::NotSettable {
                function: function.to_string(),
                name: var.name.to_string(),
                causality: var.causality,
                variability: var.variability,
                state: self.phase.name(),
            })
        }
    }

    pub fn save(&self) -> SavedState<M> {
        SavedState {
            magic: STATE_MAGIC,
            model: self.model.clone(),
            phase: self.phase,
            time: self.time,
            start_time: self.start_time,
            stop_time: self.stop_time,
        }
    }

    pub fn restore(&mut self, s: &SavedState<M>) {
        self.model = s.model.clone();
        self.phase = s.phase;
        self.time = s.time;
        self.start_time = s.start_time;
        self.stop_time = s.stop_time;
    }
}

const SERIAL_HEADER: &[u8; 8] = b"QLFMUST1";

impl<M: Model> SavedState<M> {
    /// Bytes that [`SavedState::from_bytes`] reads back; tagged with the model's GUID so a
    /// state of another FMU is refused.
    pub fn to_bytes(&self) -> Vec<u8> {
        let guid = M::info().guid.as_bytes();
        let mut out = Vec::with_capacity(256);
        out.extend_from_slice(SERIAL_HEADER);
        out.extend_from_slice(&(guid.len() as u32).to_le_bytes());
        out.extend_from_slice(guid);
        out.push(self.phase.to_byte());
        out.extend_from_slice(&self.time.to_le_bytes());
        out.extend_from_slice(&self.start_time.to_le_bytes());
        out.extend_from_slice(&self.stop_time.unwrap_or(f64::NAN).to_le_bytes());
        self.model.serialize(&mut out);
        out
    }

    pub fn from_bytes(bytes: &[u8], template: &M) -> Result<Self, ModelError> {
        let guid = M::info().guid.as_bytes();
        let mut r = Reader::new(bytes);
        if r.take(8)? != SERIAL_HEADER {
            return Err(StateError::NotAState.into());
        }
        let n = r.u32()? as usize;
        if r.take(n)? != guid {
            return Err(StateError::OtherFmu(M::info().guid.to_string()).into());
        }
        let phase = Phase::from_byte(r.u8()?).ok_or(StateError::UnknownPhase)?;
        let time = r.f64()?;
        let start_time = r.f64()?;
        let stop = r.f64()?;
        let mut model = template.clone();
        model.deserialize(r.rest())?;
        Ok(Self {
            magic: STATE_MAGIC,
            model,
            phase,
            time,
            start_time,
            stop_time: (!stop.is_nan()).then_some(stop),
        })
    }
}
