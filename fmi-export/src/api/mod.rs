//! The 34 FMI 2.0 co-simulation functions, generic over the model. The
//! [`export_fmi2_cs!`](crate::export_fmi2_cs) macro gives each one its C name.
//!
//! Every function checks its pointers, runs the model behind `catch_unwind` so that no
//! panic crosses the C boundary, and reports each error through the host's logger.
//!
//! This module: the instance's life (instantiation, experiment, initialization, steps,
//! termination, reset) and what every function shares ([`with_instance`], the checked
//! slices); `values`: `fmi2Get*`, `fmi2Set*` and directional derivatives; `fmu_state`: FMU
//! states, their copies and their bytes; `status`: the status queries.
#![allow(clippy::missing_safety_doc)]

use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

use crate::error::CallError;
use crate::ffi::*;
use crate::instance::{Instance, Phase};
use crate::logger::Logger;
use crate::model::{Environment, Interface, Model, StepError};
use crate::registry;
use crate::uri::file_uri_to_path;

mod fmu_state;
mod status;
pub(crate) mod values;

pub use fmu_state::{
    deserialize_fmu_state, free_fmu_state, get_fmu_state, serialize_fmu_state,
    serialized_fmu_state_size, set_fmu_state,
};
pub use status::{
    get_boolean_status, get_integer_status, get_real_status, get_status, get_string_status,
};
pub use values::{
    get_boolean, get_directional_derivative, get_integer, get_real, get_string, set_boolean,
    set_integer, set_real, set_string,
};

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

pub(crate) unsafe fn c_str(p: fmi2String) -> Option<String> {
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
    let request = Request {
        function: "fmi2Instantiate",
        name: c_str(instance_name),
        interface: match fmu_type {
            FMI2_CO_SIMULATION => Some(Interface::CoSimulation),
            FMI2_MODEL_EXCHANGE => Some(Interface::ModelExchange),
            _ => None,
        },
        requested: format!("fmuType = {fmu_type} requested; 0: Model Exchange, 1: Co-Simulation"),
        token: c_str(guid),
        token_name: "fmuGUID",
        resource_location: c_str(resource_location),
    };
    let logger = |name: &str| {
        Logger::new(
            callbacks.logger,
            callbacks.component_environment,
            name,
            &M::info().log_categories,
            logging_on != FMI2_FALSE,
        )
    };
    create_instance::<M>(request, logger, |uri| {
        file_uri_to_path(uri).map_err(Into::into)
    })
    .map_or(ptr::null_mut(), |handle| handle as fmi2Component)
}

/// What a host asked to instantiate, in either FMI version.
pub(crate) struct Request {
    /// The function called, for messages.
    pub function: &'static str,
    pub name: Option<String>,
    /// The interface asked for, `None` when the host named none the standard knows.
    pub interface: Option<Interface>,
    /// What the host asked for, as the message on a refusal shows it.
    pub requested: String,
    /// The GUID (FMI 3.0: the instantiation token) the host read in the description.
    pub token: Option<String>,
    /// The argument's name in the standard, for messages.
    pub token_name: &'static str,
    /// The resource location as given (FMI 2.0: a URI, FMI 3.0: a path).
    pub resource_location: Option<String>,
}

/// A new instance for `request`, checked in order: a name, an interface the model offers,
/// its GUID, the resource location (`resource_dir` turns it into the folder); every refusal
/// is logged through `logger(name)`, and a panic of the model is caught.
pub(crate) fn create_instance<M: Model>(
    request: Request,
    logger: impl Fn(&str) -> Logger,
    resource_dir: impl FnOnce(&str) -> Result<std::path::PathBuf, CallError>,
) -> Option<registry::Handle> {
    let info = M::info();
    let early = logger(request.name.as_deref().unwrap_or("?"));
    let function = request.function;
    let result = catch_unwind(AssertUnwindSafe(
        || -> Result<Box<Instance<M>>, CallError> {
            let name = request
                .name
                .clone()
                .filter(|n| !n.is_empty())
                .ok_or("instanceName is NULL or empty")?;
            let interface = match request.interface {
                Some(Interface::CoSimulation) if info.co_simulation => Interface::CoSimulation,
                Some(Interface::ModelExchange) if info.model_exchange.is_some() => {
                    Interface::ModelExchange
                }
                _ => {
                    let offered = match (info.co_simulation, info.model_exchange.is_some()) {
                        (true, true) => "Co-Simulation and Model Exchange",
                        (true, false) => "Co-Simulation only",
                        _ => "Model Exchange only",
                    };
                    return Err(format!(
                        "{} supports {offered} ({})",
                        info.model_identifier, request.requested
                    )
                    .into());
                }
            };
            let given_guid = request
                .token
                .clone()
                .ok_or_else(|| format!("{} is NULL", request.token_name))?;
            if given_guid != info.guid {
                return Err(format!(
                    "wrong GUID {given_guid}: this binary implements {} with GUID {}",
                    info.model_identifier, info.guid
                )
                .into());
            }
            let resource_dir = match request.resource_location.as_deref() {
                Some(location) if !location.is_empty() => Some(resource_dir(location)?),
                _ => None,
            };
            let env = Environment {
                instance_name: name,
                resource_dir,
                interface,
            };
            let model = M::instantiate(&env, &early)?;
            Ok(Box::new(Instance {
                logger: logger(&env.instance_name),
                env,
                phase: Phase::Instantiated,
                model,
                time: 0.0,
                start_time: 0.0,
                stop_time: None,
                strings: Vec::new(),
                step_events: Default::default(),
            }))
        },
    ));
    match result {
        Ok(Ok(inst)) => Some(registry::insert(*inst, None)),
        Ok(Err(message)) => {
            early.error(&format!("{function}: {message}"));
            None
        }
        Err(panic) => {
            early.error(&format!(
                "{function}: internal error: {}",
                panic_message(&*panic)
            ));
            None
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
        let tolerance = (tolerance_defined != FMI2_FALSE).then_some(tolerance);
        let stop_time = (stop_time_defined != FMI2_FALSE).then_some(stop_time);
        apply_experiment(inst, tolerance, start_time, stop_time)?;
        Ok(fmi2Status::fmi2OK)
    })
}

/// The experiment of `fmi2SetupExperiment` (FMI 3.0: of `fmi3EnterInitializationMode`),
/// each value checked: a finite start, a tolerance > 0 and a stop time not before the start
/// where defined.
pub(crate) fn apply_experiment<M: Model>(
    inst: &mut Instance<M>,
    tolerance: Option<f64>,
    start_time: f64,
    stop_time: Option<f64>,
) -> Result<(), CallError> {
    if !start_time.is_finite() {
        return Err(format!("startTime {start_time} is not finite").into());
    }
    if let Some(tolerance) = tolerance.filter(|t| !(t.is_finite() && *t > 0.0)) {
        return Err(format!("tolerance {tolerance} must be a finite number > 0").into());
    }
    if let Some(stop) = stop_time.filter(|&s| !(s.is_finite() && s >= start_time)) {
        return Err(format!("stopTime {stop} must be finite and >= startTime {start_time}").into());
    }
    inst.model.setup_experiment(tolerance, start_time)?;
    inst.start_time = start_time;
    inst.time = start_time;
    inst.stop_time = stop_time;
    Ok(())
}

/// `fmi2EnterInitializationMode` (`function`: the name the host called, for messages; FMI 3.0 shares it).
pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component, function: &str) -> fmi2Status {
    with_instance::<M>(c, function, |inst| {
        inst.require(function, &[Phase::Instantiated])?;
        inst.phase = Phase::InitializationMode;
        Ok(fmi2Status::fmi2OK)
    })
}

/// `fmi2ExitInitializationMode` (`function`: the name the host called, for messages; FMI 3.0 shares it).
pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component, function: &str) -> fmi2Status {
    with_instance::<M>(c, function, |inst| {
        inst.require(function, &[Phase::InitializationMode])?;
        inst.model.exit_initialization(&inst.logger)?;
        // FMI 3.0 Co-Simulation with event mode starts in event mode, as Model Exchange does.
        inst.phase = match inst.env.interface {
            Interface::CoSimulation if inst.step_events.event_mode_used => Phase::EventMode,
            Interface::CoSimulation => Phase::StepComplete,
            Interface::ModelExchange => Phase::EventMode,
        };
        Ok(fmi2Status::fmi2OK)
    })
}

/// `fmi2Terminate` (`function`: the name the host called, for messages; FMI 3.0 shares it).
pub unsafe fn terminate<M: Model>(c: fmi2Component, function: &str) -> fmi2Status {
    with_instance::<M>(c, function, |inst| {
        inst.require(
            function,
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

/// `fmi2Reset` (`function`: the name the host called, for messages; FMI 3.0 shares it).
pub unsafe fn reset<M: Model>(c: fmi2Component, function: &str) -> fmi2Status {
    with_instance::<M>(c, function, |inst| {
        inst.model = M::instantiate(&inst.env, &inst.logger)?;
        inst.phase = Phase::Instantiated;
        inst.time = 0.0;
        inst.start_time = 0.0;
        inst.stop_time = None;
        inst.strings.clear();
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
        step(
            inst,
            "fmi2DoStep",
            current_communication_point,
            communication_step_size,
        )
    })
}

/// One communication step from `t` by `h` (`fmi2DoStep`, `fmi3DoStep`): the step checked
/// against the instance's time and stop time; a discarded step leaves the instance in
/// `StepFailed`, a failed one in `Error`.
pub(crate) fn step<M: Model>(
    inst: &mut Instance<M>,
    function: &str,
    t: f64,
    h: f64,
) -> Result<fmi2Status, CallError> {
    step_until_event(inst, function, t, h, false).map(|(status, _)| status)
}

/// A step from `t` by `h`, checked as every step is; with `stop_at_event` the model may end
/// it early at an event of its own, whose time comes back (the instance's time is then that).
pub(crate) fn step_until_event<M: Model>(
    inst: &mut Instance<M>,
    function: &str,
    t: f64,
    h: f64,
    stop_at_event: bool,
) -> Result<(fmi2Status, Option<f64>), CallError> {
    inst.require(function, &[Phase::StepComplete])?;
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
    let stepped = if stop_at_event {
        inst.model.do_step_until_event(t, h, &inst.logger)
    } else {
        inst.model.do_step(t, h, &inst.logger).map(|()| None)
    };
    match stepped {
        Ok(None) => {
            inst.time = t + h;
            Ok((fmi2Status::fmi2OK, None))
        }
        Ok(Some(event)) if event > t && event < t + h => {
            inst.time = event;
            Ok((fmi2Status::fmi2OK, Some(event)))
        }
        Ok(Some(event)) => {
            inst.phase = Phase::Error;
            Err(CallError::StepFailed(format!(
                "the model stopped at t = {event}, outside the step from {t} to {}",
                t + h
            )))
        }
        Err(StepError::Discard(message)) => {
            inst.phase = Phase::StepFailed;
            inst.logger.warning(&format!("{function}: {message}"));
            Ok((fmi2Status::fmi2Discard, None))
        }
        Err(StepError::Error(message)) => {
            inst.phase = Phase::Error;
            Err(CallError::StepFailed(message))
        }
    }
}

/// Pointer type of `fmi2GetString`'s strings, to keep the macro free of `c_char`.
pub type CStringPtr = *const c_char;
