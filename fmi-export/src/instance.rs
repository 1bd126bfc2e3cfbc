//! One FMU instance: the model, the FMI state machine and the host's callbacks.

use std::ffi::CString;

use quadload_model_description::{ModelInfo, ValueType, Variable};

use crate::error::{CallError, ModelError, StateError};
use crate::logger::Logger;
use crate::model::Model;
use crate::state::Reader;

/// States of the FMI 2.0 state machines: Co-Simulation (`StepComplete`, `StepFailed`) and
/// Model Exchange (`EventMode`, `ContinuousTimeMode`) share the others.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
    EventMode,
    ContinuousTimeMode,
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
            Phase::EventMode => "event mode",
            Phase::ContinuousTimeMode => "continuous-time mode",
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
            Phase::EventMode,
            Phase::ContinuousTimeMode,
        ]
        .get(b as usize)
        .copied()
    }
}

/// What a `fmi2Component` stands for (its handle in [`crate::registry`]).
pub struct Instance<M: Model> {
    pub env: crate::model::Environment,
    pub logger: Logger,
    pub phase: Phase,
    pub model: M,
    pub time: f64,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    /// Strings handed out by `fmi2GetString`, alive until the next call.
    pub strings: Vec<CString>,
    /// What an FMI 3.0 Co-Simulation host allowed at instantiation (an FMI 2.0 host: neither).
    pub step_events: StepEvents,
}

/// `fmi3InstantiateCoSimulation`'s `earlyReturnAllowed` and `eventModeUsed`: whether
/// `fmi3DoStep` may stop at the model's own events (the cable's switches) and then ask for
/// event mode. Instantiation properties: FMU states and `fmi3Reset` keep them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StepEvents {
    pub early_return_allowed: bool,
    pub event_mode_used: bool,
}

/// A saved FMU state (`fmi2GetFMUstate`).
#[derive(Clone)]
pub struct SavedState<M: Model> {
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
            Phase::StepComplete | Phase::EventMode => var.settable_when_stepping(),
            // Between integrator steps only inputs change (FMI 2.0, 3.2.3: tunable parameters
            // wait for event mode).
            Phase::ContinuousTimeMode => {
                var.causality == quadload_model_description::Causality::Input
            }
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

/// The first bytes of every serialized quadload FMU state.
const SERIAL_MAGIC: &[u8; 8] = b"QLFMUSTA";
/// The envelope's layout version; a state of another version is refused, never guessed at.
/// 2: the CRC-32 trailer and this field (the unversioned layout began "QLFMUST1").
pub const STATE_FORMAT_VERSION: u32 = 2;
const CHECKSUM_BYTES: usize = 4;

impl<M: Model> SavedState<M> {
    /// Bytes that [`SavedState::from_bytes`] reads back: the magic, the format version, the
    /// model's GUID (a state of another FMU is refused), the layer's fields, the model's
    /// fields, and a CRC-32 of everything before it (a changed byte is refused).
    pub fn to_bytes(&self) -> Vec<u8> {
        let guid = M::info().guid.as_bytes();
        let mut out = Vec::with_capacity(256);
        out.extend_from_slice(SERIAL_MAGIC);
        out.extend_from_slice(&STATE_FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&(guid.len() as u32).to_le_bytes());
        out.extend_from_slice(guid);
        out.push(self.phase.to_byte());
        out.extend_from_slice(&self.time.to_le_bytes());
        out.extend_from_slice(&self.start_time.to_le_bytes());
        out.extend_from_slice(&self.stop_time.unwrap_or(f64::NAN).to_le_bytes());
        self.model.serialize(&mut out);
        let checksum = crc32fast::hash(&out);
        out.extend_from_slice(&checksum.to_le_bytes());
        out
    }

    /// Reads what [`SavedState::to_bytes`] wrote, checking in order: the magic, the version,
    /// the checksum, the GUID, each field of the layer and of the model (the model's own
    /// checks), and finally every settable Real and Integer against the model description's
    /// range, exactly as `fmi2SetReal`/`fmi2SetInteger` would have checked it.
    pub fn from_bytes(bytes: &[u8], template: &M) -> Result<Self, ModelError> {
        let info = M::info();
        let mut r = Reader::new(bytes);
        match r.take(SERIAL_MAGIC.len()).ok() {
            Some(magic) if magic == SERIAL_MAGIC => {}
            // The unversioned layout before the envelope.
            Some(b"QLFMUST1") => {
                return Err(StateError::Version {
                    found: 1,
                    expected: STATE_FORMAT_VERSION,
                }
                .into())
            }
            _ => return Err(StateError::NotAState.into()),
        }
        let version = r.u32()?;
        if version != STATE_FORMAT_VERSION {
            return Err(StateError::Version {
                found: version,
                expected: STATE_FORMAT_VERSION,
            }
            .into());
        }
        let Some(body_len) = bytes.len().checked_sub(CHECKSUM_BYTES) else {
            return Err(StateError::Truncated.into());
        };
        if body_len < SERIAL_MAGIC.len() + 4 {
            return Err(StateError::Truncated.into());
        }
        let (body, trailer) = bytes.split_at(body_len);
        let stored = u32::from_le_bytes([trailer[0], trailer[1], trailer[2], trailer[3]]);
        let computed = crc32fast::hash(body);
        if stored != computed {
            return Err(StateError::Checksum { stored, computed }.into());
        }
        let mut r = Reader::new(&body[SERIAL_MAGIC.len() + 4..]);
        let guid = info.guid.as_bytes();
        let n = r.u32()? as usize;
        if r.take(n)? != guid {
            return Err(StateError::OtherFmu(info.guid.to_string()).into());
        }
        let phase = Phase::from_byte(r.u8()?).ok_or(StateError::UnknownPhase)?;
        let time = r.f64()?;
        let start_time = r.f64()?;
        let stop = r.f64()?;
        if !(time.is_finite() && start_time.is_finite()) {
            return Err(StateError::Invalid(format!(
                "serialized state: the time {time} and the start time {start_time} must be finite"
            ))
            .into());
        }
        if !(stop.is_nan() || (stop.is_finite() && stop >= start_time)) {
            return Err(StateError::Invalid(format!(
                "serialized state: the stop time {stop} must be finite and not before the start time {start_time}"
            ))
            .into());
        }
        let mut model = template.clone();
        model.deserialize(r.rest())?;
        check_declared_ranges(&mut model)?;
        Ok(Self {
            model,
            phase,
            time,
            start_time,
            stop_time: (!stop.is_nan()).then_some(stop),
        })
    }
}

/// Every Real and Integer parameter and input, read back from a restored model, is finite
/// and inside its declared `min`/`max`: a state restores nothing that `fmi2Set*` would have
/// refused. (Outputs are left out: an output with `initial="exact"` holds its evolved value
/// after initialization, which its start range does not bound.)
fn check_declared_ranges<M: Model>(model: &mut M) -> Result<(), ModelError> {
    use quadload_model_description::Causality;
    for var in M::info().variables.iter() {
        if !matches!(var.causality, Causality::Parameter | Causality::Input) {
            continue;
        }
        let value = match var.value_type {
            ValueType::Real => model.get_real(var.value_reference)?,
            ValueType::Integer => f64::from(model.get_integer(var.value_reference)?),
            _ => continue,
        };
        if let Some(message) = range_violation(var, value) {
            return Err(StateError::Invalid(format!("serialized state: {message}")).into());
        }
    }
    Ok(())
}

/// Why `value` may not be `var`'s (not finite, or outside its declared `min`/`max`), as
/// `fmi2SetReal` and a restored state both check it; `None` when it may.
pub fn range_violation(var: &Variable, value: f64) -> Option<String> {
    if !value.is_finite() {
        return Some(format!("{} = {value} is not a finite number", var.name));
    }
    if let Some(min) = var.min.filter(|&min| value < min) {
        return Some(format!("{} = {value} is below its minimum {min}", var.name));
    }
    if let Some(max) = var.max.filter(|&max| value > max) {
        return Some(format!("{} = {value} is above its maximum {max}", var.name));
    }
    None
}
