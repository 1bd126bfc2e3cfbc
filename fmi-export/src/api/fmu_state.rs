//! FMU states: `fmi2GetFMUstate`, `fmi2SetFMUstate`, `fmi2FreeFMUstate` (each state a handle
//! of the registry, owned by the instance that made it) and their serialization (the bytes
//! of `crate::instance::SavedState`).
#![allow(clippy::missing_safety_doc)]

use std::ptr;

use super::{slice, slice_mut, with_instance};
use crate::error::CallError;
use crate::ffi::*;
use crate::instance::{Phase, SavedState};
use crate::model::{Interface, Model};
use crate::registry;

const STATE_PHASES: &[Phase] = &[
    Phase::Instantiated,
    Phase::InitializationMode,
    Phase::StepComplete,
    Phase::StepFailed,
    Phase::Terminated,
    Phase::EventMode,
    Phase::ContinuousTimeMode,
];

/// The message for a state handle the registry refused.
fn state_refused(refusal: registry::Refusal) -> CallError {
    match refusal {
        registry::Refusal::Unknown => {
            "the FMU state is not a live state of this FMU (freed, or another FMU's)".into()
        }
        registry::Refusal::Busy => "the FMU state is in use by another call".into(),
        registry::Refusal::NotOwner => {
            "the FMU state was created by another instance, which must free it".into()
        }
    }
}

/// Runs `f` on the saved state behind `s`.
fn with_state<M: Model, R>(
    s: fmi2FMUstate,
    f: impl FnOnce(&mut SavedState<M>) -> R,
) -> Result<R, CallError> {
    if s.is_null() {
        return Err("the FMU state is NULL".into());
    }
    registry::with::<SavedState<M>, _>(s as usize, f).map_err(state_refused)
}

pub unsafe fn get_fmu_state<M: Model>(
    c: fmi2Component,
    state: *mut fmi2FMUstate,
    function: &str,
) -> fmi2Status {
    with_instance::<M>(c, function, |inst| {
        inst.require(function, STATE_PHASES)?;
        if state.is_null() {
            return Err("FMUstate pointer is NULL".into());
        }
        if !(*state).is_null() {
            // Overwrite the given state in place, as the standard allows.
            let snapshot = inst.save();
            with_state::<M, _>(*state, |existing| *existing = snapshot)?;
        } else {
            *state = registry::insert(inst.save(), Some(c as usize)) as fmi2FMUstate;
        }
        Ok(fmi2Status::fmi2OK)
    })
}

/// A state saved in one interface's phases is refused by an instance of the other.
fn check_interface(interface: Interface, phase: Phase) -> Result<(), CallError> {
    let fits = match phase {
        Phase::StepComplete | Phase::StepFailed => interface == Interface::CoSimulation,
        Phase::EventMode | Phase::ContinuousTimeMode => interface == Interface::ModelExchange,
        _ => true,
    };
    if fits {
        return Ok(());
    }
    let saved_by = match interface {
        Interface::CoSimulation => Interface::ModelExchange,
        Interface::ModelExchange => Interface::CoSimulation,
    };
    Err(format!(
        "the FMU state was saved in {} by a {} instance; this instance was instantiated for {}",
        phase.name(),
        saved_by.name(),
        interface.name()
    )
    .into())
}

pub unsafe fn set_fmu_state<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    function: &str,
) -> fmi2Status {
    with_instance::<M>(c, function, |inst| {
        inst.require(function, STATE_PHASES)?;
        let interface = inst.env.interface;
        with_state::<M, _>(state, |s| {
            check_interface(interface, s.phase)?;
            inst.restore(s);
            Ok::<(), CallError>(())
        })??;
        Ok(fmi2Status::fmi2OK)
    })
}

pub unsafe fn free_fmu_state<M: Model>(
    c: fmi2Component,
    state: *mut fmi2FMUstate,
    function: &str,
) -> fmi2Status {
    with_instance::<M>(c, function, |_inst| {
        if state.is_null() || (*state).is_null() {
            return Ok(fmi2Status::fmi2OK);
        }
        registry::remove::<SavedState<M>>(*state as usize, Some(c as usize))
            .map_err(state_refused)?;
        *state = ptr::null_mut();
        Ok(fmi2Status::fmi2OK)
    })
}

pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
    function: &str,
) -> fmi2Status {
    with_instance::<M>(c, function, |_inst| {
        let n = with_state::<M, _>(state, |s| s.to_bytes().len())?;
        if size.is_null() {
            return Err("size pointer is NULL".into());
        }
        *size = n;
        Ok(fmi2Status::fmi2OK)
    })
}

pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
    function: &str,
) -> fmi2Status {
    with_instance::<M>(c, function, |_inst| {
        let data = with_state::<M, _>(state, |s| s.to_bytes())?;
        if data.len() > size {
            return Err(
                format!("buffer of {size} bytes is too small: {} needed", data.len()).into(),
            );
        }
        let out = slice_mut(bytes as *mut u8, data.len(), "serializedState")?;
        out.copy_from_slice(&data);
        Ok(fmi2Status::fmi2OK)
    })
}

pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
    function: &str,
) -> fmi2Status {
    with_instance::<M>(c, function, |inst| {
        if state.is_null() {
            return Err("FMUstate pointer is NULL".into());
        }
        let data = slice(bytes as *const u8, size, "serializedState")?;
        let restored = SavedState::<M>::from_bytes(data, &inst.model)?;
        check_interface(inst.env.interface, restored.phase)?;
        if !(*state).is_null() {
            with_state::<M, _>(*state, |existing| *existing = restored)?;
        } else {
            *state = registry::insert(restored, Some(c as usize)) as fmi2FMUstate;
        }
        Ok(fmi2Status::fmi2OK)
    })
}
