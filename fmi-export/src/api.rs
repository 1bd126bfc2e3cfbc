//! The 34 FMI 2.0 co-simulation functions, generic over the model. The
//! [`export_fmi2_cs!`](crate::export_fmi2_cs) macro gives each one its C name.
//!
//! Every function checks its pointers, runs the model behind `catch_unwind` so that no
//! panic crosses the C boundary, and reports each error through the host's logger.
#![allow(clippy::missing_safety_doc)]

use std::ffi::{c_char, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

use quadload_model_description::ValueType;

use crate::error::CallError;
use crate::ffi::*;
use crate::instance::{Instance, Phase, SavedState};
use crate::logger::Logger;
use crate::model::{Environment, Interface, Model, StepError};
use crate::registry;
use crate::uri::file_uri_to_path;

/// Tolerance for comparing a communication point with the instance's time.
fn time_tolerance(time: f64, h: f64) -> f64 {
    1e-9 * time.abs().max(1.0) + 1e-6 * h.abs()
}

fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".into()
    }
}

/// Runs `body` on the instance behind `c`: handles that are no live instance of this FMU
/// ([`registry`]) and instances busy in another call are refused (there is no logger to
/// tell), errors are logged, and a panic puts the instance into the error state.
pub(crate) unsafe fn with_instance<M: Model>(
    c: fmi2Component,
    function: &str,
    body: impl FnOnce(&mut Instance<M>) -> Result<fmi2Status, CallError>,
) -> fmi2Status {
    let run = |inst: &mut Instance<M>| match catch_unwind(AssertUnwindSafe(|| body(&mut *inst))) {
        Ok(Ok(status)) => status,
        Ok(Err(message)) => {
            inst.logger.error(&format!("{function}: {message}"));
            fmi2Status::fmi2Error
        }
        Err(panic) => {
            inst.phase = Phase::Error;
            inst.logger.error(&format!(
                "{function}: internal error: {}",
                panic_message(&*panic)
            ));
            fmi2Status::fmi2Error
        }
    };
    registry::with::<Instance<M>, _>(c as usize, run).unwrap_or(fmi2Status::fmi2Error)
}

pub(crate) unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], CallError> {
    if n == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err(format!("{what} is NULL but nvr = {n}").into())
    } else {
        Ok(std::slice::from_raw_parts(p, n))
    }
}

pub(crate) unsafe fn slice_mut<'a, T>(
    p: *mut T,
    n: usize,
    what: &str,
) -> Result<&'a mut [T], CallError> {
    if n == 0 {
        Ok(&mut [])
    } else if p.is_null() {
        Err(format!("{what} is NULL but nvr = {n}").into())
    } else {
        Ok(std::slice::from_raw_parts_mut(p, n))
    }
}

unsafe fn c_str(p: fmi2String) -> Option<String> {
    (!p.is_null()).then(|| CStr::from_ptr(p).to_string_lossy().into_owned())
}

pub fn get_types_platform() -> fmi2String {
    c"default".as_ptr()
}

pub fn get_version() -> fmi2String {
    c"2.0".as_ptr()
}

pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    with_instance::<M>(c, "fmi2SetDebugLogging", |inst| {
        let cats = slice(categories, n, "categories")?;
        let mut names = Vec::with_capacity(n);
        for &p in cats {
            names.push(c_str(p).ok_or("a category is NULL")?);
        }
        inst.logger
            .set_debug_logging(logging_on != FMI2_FALSE, &names)?;
        Ok(fmi2Status::fmi2OK)
    })
}

pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    if functions.is_null() {
        return ptr::null_mut();
    }
    let callbacks = *functions;
    let info = M::info();
    let name = c_str(instance_name);
    let logger = Logger::new(
        callbacks.logger,
        callbacks.component_environment,
        name.as_deref().unwrap_or("?"),
        &info.log_categories,
        logging_on != FMI2_FALSE,
    );
    let result = catch_unwind(AssertUnwindSafe(
        || -> Result<Box<Instance<M>>, CallError> {
            let name = name
                .clone()
                .filter(|n| !n.is_empty())
                .ok_or("instanceName is NULL or empty")?;
            let interface = match fmu_type {
                FMI2_CO_SIMULATION if info.co_simulation => Interface::CoSimulation,
                FMI2_MODEL_EXCHANGE if info.model_exchange.is_some() => Interface::ModelExchange,
                _ => {
                    let offered = match (info.co_simulation, info.model_exchange.is_some()) {
                        (true, true) => "Co-Simulation and Model Exchange",
                        (true, false) => "Co-Simulation only",
                        _ => "Model Exchange only",
                    };
                    return Err(format!(
                        "{} supports {offered} (fmuType = {fmu_type} requested; \
                         0: Model Exchange, 1: Co-Simulation)",
                        info.model_identifier
                    )
                    .into());
                }
            };
            let given_guid = c_str(guid).ok_or("fmuGUID is NULL")?;
            if given_guid != info.guid {
                return Err(format!(
                    "wrong GUID {given_guid}: this binary implements {} with GUID {}",
                    info.model_identifier, info.guid
                )
                .into());
            }
            let resource_dir = match c_str(resource_location) {
                Some(uri) if !uri.is_empty() => Some(file_uri_to_path(&uri)?),
                _ => None,
            };
            let env = Environment {
                instance_name: name,
                resource_dir,
                interface,
            };
            let model = M::instantiate(&env, &logger)?;
            Ok(Box::new(Instance {
                logger: Logger::new(
                    callbacks.logger,
                    callbacks.component_environment,
                    &env.instance_name,
                    &info.log_categories,
                    logging_on != FMI2_FALSE,
                ),
                env,
                phase: Phase::Instantiated,
                model,
                time: 0.0,
                start_time: 0.0,
                stop_time: None,
                strings: Vec::new(),
            }))
        },
    ));
    match result {
        Ok(Ok(inst)) => registry::insert(*inst, None) as fmi2Component,
        Ok(Err(message)) => {
            logger.error(&format!("fmi2Instantiate: {message}"));
            ptr::null_mut()
        }
        Err(panic) => {
            logger.error(&format!(
                "fmi2Instantiate: internal error: {}",
                panic_message(&*panic)
            ));
            ptr::null_mut()
        }
    }
}

pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    // Dropping runs the model's destructors: no panic may leave this function.
    let _ = catch_unwind(AssertUnwindSafe(|| {
        if registry::remove::<Instance<M>>(c as usize, None).is_ok() {
            registry::remove_owned_by(c as usize);
        }
    }));
}

pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    with_instance::<M>(c, "fmi2SetupExperiment", |inst| {
        inst.require("fmi2SetupExperiment", &[Phase::Instantiated])?;
        if !start_time.is_finite() {
            return Err(format!("startTime {start_time} is not finite").into());
        }
        let tol = if tolerance_defined != FMI2_FALSE {
            if !(tolerance.is_finite() && tolerance > 0.0) {
                return Err(format!("tolerance {tolerance} must be a finite number > 0").into());
            }
            Some(tolerance)
        } else {
            None
        };
        let stop = if stop_time_defined != FMI2_FALSE {
            if !(stop_time.is_finite() && stop_time >= start_time) {
                return Err(format!(
                    "stopTime {stop_time} must be finite and >= startTime {start_time}"
                )
                .into());
            }
            Some(stop_time)
        } else {
            None
        };
        inst.model.setup_experiment(tol, start_time)?;
        inst.start_time = start_time;
        inst.time = start_time;
        inst.stop_time = stop;
        Ok(fmi2Status::fmi2OK)
    })
}

pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    with_instance::<M>(c, "fmi2EnterInitializationMode", |inst| {
        inst.require("fmi2EnterInitializationMode", &[Phase::Instantiated])?;
        inst.phase = Phase::InitializationMode;
        Ok(fmi2Status::fmi2OK)
    })
}

pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    with_instance::<M>(c, "fmi2ExitInitializationMode", |inst| {
        inst.require("fmi2ExitInitializationMode", &[Phase::InitializationMode])?;
        inst.model.exit_initialization(&inst.logger)?;
        inst.phase = match inst.env.interface {
            Interface::CoSimulation => Phase::StepComplete,
            Interface::ModelExchange => Phase::EventMode,
        };
        Ok(fmi2Status::fmi2OK)
    })
}

pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    with_instance::<M>(c, "fmi2Terminate", |inst| {
        inst.require(
            "fmi2Terminate",
            &[
                Phase::StepComplete,
                Phase::StepFailed,
                Phase::EventMode,
                Phase::ContinuousTimeMode,
            ],
        )?;
        inst.phase = Phase::Terminated;
        Ok(fmi2Status::fmi2OK)
    })
}

pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    with_instance::<M>(c, "fmi2Reset", |inst| {
        inst.model = M::instantiate(&inst.env, &inst.logger)?;
        inst.phase = Phase::Instantiated;
        inst.time = 0.0;
        inst.start_time = 0.0;
        inst.stop_time = None;
        inst.strings.clear();
        Ok(fmi2Status::fmi2OK)
    })
}

const READABLE: &[Phase] = &[
    Phase::Instantiated,
    Phase::InitializationMode,
    Phase::StepComplete,
    Phase::StepFailed,
    Phase::Terminated,
    Phase::Error,
    Phase::EventMode,
    Phase::ContinuousTimeMode,
];

const WRITABLE: &[Phase] = &[
    Phase::Instantiated,
    Phase::InitializationMode,
    Phase::StepComplete,
    Phase::EventMode,
    Phase::ContinuousTimeMode,
];

/// The shared body of the `fmi2Get*` functions.
unsafe fn get_values<M: Model, T>(
    c: fmi2Component,
    function: &str,
    value_type: ValueType,
    vr: *const fmi2ValueReference,
    n: usize,
    values: *mut T,
    mut read: impl FnMut(&mut Instance<M>, u32) -> Result<T, CallError>,
) -> fmi2Status {
    with_instance::<M>(c, function, |inst| {
        inst.require(function, READABLE)?;
        let vrs = slice(vr, n, "vr")?;
        let out = slice_mut(values, n, "value")?;
        for (i, &r) in vrs.iter().enumerate() {
            Instance::<M>::variable(value_type, r)?;
            out[i] = read(inst, r)?;
        }
        Ok(fmi2Status::fmi2OK)
    })
}

/// The shared body of the `fmi2Set*` functions.
unsafe fn set_values<M: Model, T: Copy>(
    c: fmi2Component,
    function: &str,
    value_type: ValueType,
    vr: *const fmi2ValueReference,
    n: usize,
    values: *const T,
    mut write: impl FnMut(
        &mut Instance<M>,
        &quadload_model_description::Variable,
        T,
    ) -> Result<(), CallError>,
) -> fmi2Status {
    with_instance::<M>(c, function, |inst| {
        inst.require(function, WRITABLE)?;
        let vrs = slice(vr, n, "vr")?;
        let vals = slice(values, n, "value")?;
        for (&r, &v) in vrs.iter().zip(vals) {
            let var = Instance::<M>::variable(value_type, r)?;
            inst.check_settable(function, var)?;
            write(inst, var, v)?;
        }
        Ok(fmi2Status::fmi2OK)
    })
}

pub unsafe fn get_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *mut fmi2Real,
) -> fmi2Status {
    get_values::<M, f64>(c, "fmi2GetReal", ValueType::Real, vr, n, v, |inst, r| {
        Ok(inst.model.get_real(r)?)
    })
}

pub unsafe fn get_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *mut fmi2Integer,
) -> fmi2Status {
    get_values::<M, i32>(
        c,
        "fmi2GetInteger",
        ValueType::Integer,
        vr,
        n,
        v,
        |inst, r| Ok(inst.model.get_integer(r)?),
    )
}

pub unsafe fn get_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *mut fmi2Boolean,
) -> fmi2Status {
    get_values::<M, fmi2Boolean>(
        c,
        "fmi2GetBoolean",
        ValueType::Boolean,
        vr,
        n,
        v,
        |inst, r| {
            Ok(if inst.model.get_boolean(r)? {
                FMI2_TRUE
            } else {
                FMI2_FALSE
            })
        },
    )
}

pub unsafe fn get_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *mut fmi2String,
) -> fmi2Status {
    let _ = registry::with::<Instance<M>, _>(c as usize, |inst| inst.strings.clear());
    get_values::<M, fmi2String>(
        c,
        "fmi2GetString",
        ValueType::String,
        vr,
        n,
        v,
        |inst, r| {
            let s = CString::new(inst.model.get_string(r)?.replace('\0', " "))
                .map_err(|e| e.to_string())?;
            let p = s.as_ptr();
            inst.strings.push(s);
            Ok(p)
        },
    )
}

fn check_real(var: &quadload_model_description::Variable, value: f64) -> Result<(), CallError> {
    match crate::instance::range_violation(var, value) {
        Some(message) => Err(message.into()),
        None => Ok(()),
    }
}

pub unsafe fn set_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *const fmi2Real,
) -> fmi2Status {
    set_values::<M, f64>(
        c,
        "fmi2SetReal",
        ValueType::Real,
        vr,
        n,
        v,
        |inst, var, x| {
            check_real(var, x)?;
            Ok(inst.model.set_real(var.value_reference, x)?)
        },
    )
}

pub unsafe fn set_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *const fmi2Integer,
) -> fmi2Status {
    set_values::<M, i32>(
        c,
        "fmi2SetInteger",
        ValueType::Integer,
        vr,
        n,
        v,
        |inst, var, x| {
            if var.min.is_some_and(|m| (x as f64) < m) || var.max.is_some_and(|m| (x as f64) > m) {
                let bound = |b: Option<f64>| b.map_or("unbounded".to_string(), |v| v.to_string());
                return Err(format!(
                    "{} = {x} is outside its range [{}, {}]",
                    var.name,
                    bound(var.min),
                    bound(var.max)
                )
                .into());
            }
            Ok(inst.model.set_integer(var.value_reference, x)?)
        },
    )
}

pub unsafe fn set_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *const fmi2Boolean,
) -> fmi2Status {
    set_values::<M, fmi2Boolean>(
        c,
        "fmi2SetBoolean",
        ValueType::Boolean,
        vr,
        n,
        v,
        |inst, var, x| {
            Ok(inst
                .model
                .set_boolean(var.value_reference, x != FMI2_FALSE)?)
        },
    )
}

pub unsafe fn set_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *const fmi2String,
) -> fmi2Status {
    set_values::<M, fmi2String>(
        c,
        "fmi2SetString",
        ValueType::String,
        vr,
        n,
        v,
        |inst, var, p| {
            let s = c_str(p).ok_or_else(|| format!("{}: the string is NULL", var.name))?;
            Ok(inst.model.set_string(var.value_reference, &s)?)
        },
    )
}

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

pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    with_instance::<M>(c, "fmi2GetFMUstate", |inst| {
        inst.require("fmi2GetFMUstate", STATE_PHASES)?;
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

pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    with_instance::<M>(c, "fmi2SetFMUstate", |inst| {
        inst.require("fmi2SetFMUstate", STATE_PHASES)?;
        let interface = inst.env.interface;
        with_state::<M, _>(state, |s| {
            check_interface(interface, s.phase)?;
            inst.restore(s);
            Ok::<(), CallError>(())
        })??;
        Ok(fmi2Status::fmi2OK)
    })
}

pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    with_instance::<M>(c, "fmi2FreeFMUstate", |_inst| {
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
) -> fmi2Status {
    with_instance::<M>(c, "fmi2SerializedFMUstateSize", |_inst| {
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
) -> fmi2Status {
    with_instance::<M>(c, "fmi2SerializeFMUstate", |_inst| {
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
) -> fmi2Status {
    with_instance::<M>(c, "fmi2DeSerializeFMUstate", |inst| {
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

/// `fmi2GetDirectionalDerivative`, when the interface in use declares
/// `providesDirectionalDerivative`: every reference must name a Real variable, the seed
/// finite; the model computes.
pub unsafe fn get_directional_derivative<M: Model>(
    c: fmi2Component,
    unknown: *const fmi2ValueReference,
    n_unknown: usize,
    known: *const fmi2ValueReference,
    n_known: usize,
    seed: *const fmi2Real,
    sensitivity: *mut fmi2Real,
) -> fmi2Status {
    const FUNCTION: &str = "fmi2GetDirectionalDerivative";
    with_instance::<M>(c, FUNCTION, |inst| {
        inst.require(
            FUNCTION,
            &[
                Phase::InitializationMode,
                Phase::StepComplete,
                Phase::StepFailed,
                Phase::EventMode,
                Phase::ContinuousTimeMode,
                Phase::Terminated,
            ],
        )?;
        let info = M::info();
        let provided = match inst.env.interface {
            Interface::CoSimulation => info.provides_directional_derivative,
            Interface::ModelExchange => info
                .model_exchange
                .as_ref()
                .is_some_and(|me| me.provides_directional_derivative),
        };
        if !provided {
            return Err("not supported: providesDirectionalDerivative is false".into());
        }
        let unknowns = slice(unknown, n_unknown, "vUnknown_ref")?;
        let knowns = slice(known, n_known, "vKnown_ref")?;
        let seed = slice(seed, n_known, "dvKnown")?;
        let out = slice_mut(sensitivity, n_unknown, "dvUnknown")?;
        // The value references are the model's to check (see Model::directional_derivative).
        if let Some((i, v)) = seed.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(format!("dvKnown[{i}] = {v} is not a finite number").into());
        }
        inst.model
            .directional_derivative(unknowns, knowns, seed, out)?;
        Ok(fmi2Status::fmi2OK)
    })
}

pub unsafe fn unsupported<M: Model>(c: fmi2Component, function: &str, why: &str) -> fmi2Status {
    with_instance::<M>(c, function, |_| Err(format!("not supported: {why}").into()))
}

pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    current_communication_point: fmi2Real,
    communication_step_size: fmi2Real,
    _no_set_fmu_state_prior: fmi2Boolean,
) -> fmi2Status {
    with_instance::<M>(c, "fmi2DoStep", |inst| {
        inst.require("fmi2DoStep", &[Phase::StepComplete])?;
        let (t, h) = (current_communication_point, communication_step_size);
        if !(h.is_finite() && h > 0.0) {
            return Err(format!("communicationStepSize {h} must be a finite number > 0").into());
        }
        if !t.is_finite() || (t - inst.time).abs() > time_tolerance(inst.time, h) {
            return Err(format!(
                "currentCommunicationPoint {t} does not match the FMU's time {}",
                inst.time
            )
            .into());
        }
        if let Some(stop) = inst.stop_time {
            if t + h > stop + time_tolerance(stop, h) {
                return Err(format!("the step to {} goes past the stop time {stop}", t + h).into());
            }
        }
        match inst.model.do_step(t, h, &inst.logger) {
            Ok(()) => {
                inst.time = t + h;
                Ok(fmi2Status::fmi2OK)
            }
            Err(StepError::Discard(message)) => {
                inst.phase = Phase::StepFailed;
                inst.logger.warning(&format!("fmi2DoStep: {message}"));
                Ok(fmi2Status::fmi2Discard)
            }
            Err(StepError::Error(message)) => {
                inst.phase = Phase::Error;
                Err(CallError::StepFailed(message))
            }
        }
    })
}

pub unsafe fn get_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    with_instance::<M>(c, "fmi2GetStatus", |_inst| {
        if value.is_null() {
            return Err("value pointer is NULL".into());
        }
        match kind {
            FMI2_DO_STEP_STATUS => {
                *value = fmi2Status::fmi2OK;
                Ok(fmi2Status::fmi2OK)
            }
            _ => Err(format!("status kind {kind} is not provided by fmi2GetStatus").into()),
        }
    })
}

pub unsafe fn get_real_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    with_instance::<M>(c, "fmi2GetRealStatus", |inst| {
        if value.is_null() {
            return Err("value pointer is NULL".into());
        }
        match kind {
            FMI2_LAST_SUCCESSFUL_TIME => {
                *value = inst.time;
                Ok(fmi2Status::fmi2OK)
            }
            _ => Err(format!("status kind {kind} is not a Real status").into()),
        }
    })
}

pub unsafe fn get_integer_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    with_instance::<M>(c, "fmi2GetIntegerStatus", |_| {
        Err(format!("status kind {kind} is not an Integer status").into())
    })
}

pub unsafe fn get_boolean_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    with_instance::<M>(c, "fmi2GetBooleanStatus", |inst| {
        if value.is_null() {
            return Err("value pointer is NULL".into());
        }
        match kind {
            FMI2_TERMINATED => {
                *value = if inst.phase == Phase::Terminated {
                    FMI2_TRUE
                } else {
                    FMI2_FALSE
                };
                Ok(fmi2Status::fmi2OK)
            }
            _ => Err(format!("status kind {kind} is not a Boolean status").into()),
        }
    })
}

pub unsafe fn get_string_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    _value: *mut fmi2String,
) -> fmi2Status {
    with_instance::<M>(c, "fmi2GetStringStatus", |_| {
        Err(format!(
            "status kind {kind}: steps are never asynchronous, so there is no pending status"
        )
        .into())
    })
}

/// Pointer type of `fmi2GetString`'s strings, to keep the macro free of `c_char`.
pub type CStringPtr = *const c_char;
