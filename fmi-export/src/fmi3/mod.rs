//! The FMI 3.0 functions beside the FMI 2.0 ones, generic over the same [`Model`]: the
//! [`export_fmi3!`](crate::export_fmi3) macro gives each its C name, in the same shared library
//! as the FMI 2.0 functions (the FMI 3.0 archive ships it under `binaries/x86_64-linux/`).
//!
//! The layer is thin on purpose: an FMI 3.0 call is mapped onto the FMI 2.0 layer's shared
//! bodies (the instance and its state machine, [`crate::registry`]'s handles, the checks of
//! value references, settability, ranges and communication points, FMU states and their
//! bytes, Model Exchange), with the FMI 3.0 function's name in every message. What is FMI 3.0's
//! own lives here:
//!
//! - this module: instantiation (a resource *path*, not a URI; the FMI 3.0 logger), the
//!   experiment given to `fmi3EnterInitializationMode`, `fmi3DoStep`'s out-arguments (early
//!   return at the model's own events, `Model::do_step_until_event`, for a host that allows
//!   it, and then Co-Simulation event mode where the host uses it), the
//!   functions of what the FMUs do not offer (clocks, configuration mode, scheduled
//!   execution), each refused with a message;
//! - `values`: the value references of `quadload_model_description::fmi3` (one range per
//!   type, `time`, the event indicators as variables), the typed getters and setters
//!   (Float64, Int32, Boolean, String; every other type has no variables), directional and
//!   **adjoint** derivatives (`vᵀJ` from the model's exact directional derivatives);
//! - `exchange`: Model Exchange.
//!
//! What must hold, as for FMI 2.0: every misuse returns `fmi3Error` with a message through the
//! host's logger, no panic crosses the boundary (every body runs in
//! [`crate::api::with_instance`]), a handle that is no live instance is refused without being
//! read, and a Boolean the host passes by pointer is read as a byte (any nonzero is true), so
//! no byte the host writes is undefined behaviour here.
#![allow(clippy::missing_safety_doc)]

pub mod exchange;
pub mod values;

use std::ptr;

use fmi_sys::fmi3::*;

use crate::api::{self, c_str, create_instance, with_instance, Request};
use crate::ffi::fmi2Status;
use crate::instance::Phase;
use crate::logger::Logger;
use crate::model::{Interface, Model};

/// Every function of FMI 3.0 (`fmi3FunctionTypes.h`), all exported by [`export_fmi3!`]
/// (fmpy loads them all by name): those of what an FMU does not offer refuse.
///
/// [`export_fmi3!`]: crate::export_fmi3
pub const FMI3_FUNCTIONS: [&str; 75] = [
    "fmi3GetVersion",
    "fmi3SetDebugLogging",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt8",
    "fmi3GetUInt8",
    "fmi3GetInt16",
    "fmi3GetUInt16",
    "fmi3GetInt32",
    "fmi3GetUInt32",
    "fmi3GetInt64",
    "fmi3GetUInt64",
    "fmi3GetBoolean",
    "fmi3GetString",
    "fmi3GetBinary",
    "fmi3GetClock",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt8",
    "fmi3SetUInt8",
    "fmi3SetInt16",
    "fmi3SetUInt16",
    "fmi3SetInt32",
    "fmi3SetUInt32",
    "fmi3SetInt64",
    "fmi3SetUInt64",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3SetBinary",
    "fmi3SetClock",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
    "fmi3ActivateModelPartition",
];

/// The FMI 3.0 status of an FMI 2.0 one (the standard gives both the same numbers; FMI 2.0's
/// `fmi2Pending` is never returned here).
pub fn status(s: fmi2Status) -> fmi3Status {
    s as fmi3Status
}

pub const OK: fmi3Status = fmi3Status_fmi3OK;
pub const ERROR: fmi3Status = fmi3Status_fmi3Error;

pub fn get_version() -> *const std::ffi::c_char {
    c"3.0".as_ptr()
}

pub unsafe fn set_debug_logging<M: Model>(
    c: fmi3Instance,
    logging_on: fmi3Boolean,
    n: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    let on = if logging_on { 1 } else { 0 };
    status(with_instance::<M>(c, "fmi3SetDebugLogging", |inst| {
        let cats = api::slice(categories, n, "categories")?;
        let mut names = Vec::with_capacity(n);
        for &p in cats {
            names.push(c_str(p).ok_or("a category is NULL")?);
        }
        inst.logger.set_debug_logging(on != 0, &names)?;
        Ok(fmi2Status::fmi2OK)
    }))
}

/// `fmi3InstantiateCoSimulation` and `fmi3InstantiateModelExchange`: `resourcePath` is an
/// absolute path (FMI 3.0, 2.3.1), not a URI.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate<M: Model>(
    function: &'static str,
    interface: Interface,
    instance_name: fmi3String,
    token: fmi3String,
    resource_path: fmi3String,
    logging_on: fmi3Boolean,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
) -> fmi3Instance {
    let request = Request {
        function,
        name: c_str(instance_name),
        interface: Some(interface),
        requested: format!("{} requested", interface.name()),
        token: c_str(token),
        token_name: "instantiationToken",
        resource_location: c_str(resource_path),
    };
    let logger = |name: &str| {
        Logger::new_fmi3(
            log_message,
            environment,
            name,
            &M::info().log_categories,
            logging_on,
        )
    };
    let resource_dir = |path: &str| {
        let dir = std::path::PathBuf::from(path);
        if dir.is_absolute() {
            Ok(dir)
        } else {
            Err(format!("resourcePath \"{path}\" is not an absolute path").into())
        }
    };
    create_instance::<M>(request, logger, resource_dir)
        .map_or(ptr::null_mut(), |handle| handle as fmi3Instance)
}

/// `fmi3InstantiateCoSimulation`: as [`instantiate`], keeping whether the host allows early
/// return and uses event mode.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_co_simulation<M: Model>(
    instance_name: fmi3String,
    token: fmi3String,
    resource_path: fmi3String,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    early_return_allowed: fmi3Boolean,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
) -> fmi3Instance {
    let c = instantiate::<M>(
        "fmi3InstantiateCoSimulation",
        Interface::CoSimulation,
        instance_name,
        token,
        resource_path,
        logging_on,
        environment,
        log_message,
    );
    if !c.is_null() {
        // A unit without events of its own (`hasEventMode` false) has nothing to stop at and
        // no event mode: it steps as for a host that asked for neither.
        let has_events = M::info().co_simulation_has_events();
        let events = crate::instance::StepEvents {
            early_return_allowed: early_return_allowed && has_events,
            event_mode_used: event_mode_used && has_events,
        };
        let _ = crate::registry::with::<crate::instance::Instance<M>, _>(c as usize, |inst| {
            inst.step_events = events;
        });
    }
    c
}

/// `fmi3InstantiateScheduledExecution`: no FMU here has that interface; the refusal is
/// logged through the logger the host gave.
pub unsafe fn instantiate_scheduled_execution<M: Model>(
    instance_name: fmi3String,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
) -> fmi3Instance {
    let name = c_str(instance_name).unwrap_or_else(|| "?".into());
    let logger = Logger::new_fmi3(log_message, environment, &name, &[] as &[&str], false);
    logger.error(&format!(
        "fmi3InstantiateScheduledExecution: {} has no Scheduled Execution interface",
        M::info().model_identifier
    ));
    ptr::null_mut()
}

pub unsafe fn enter_initialization_mode<M: Model>(
    c: fmi3Instance,
    tolerance_defined: fmi3Boolean,
    tolerance: fmi3Float64,
    start_time: fmi3Float64,
    stop_time_defined: fmi3Boolean,
    stop_time: fmi3Float64,
) -> fmi3Status {
    const FUNCTION: &str = "fmi3EnterInitializationMode";
    status(with_instance::<M>(c, FUNCTION, |inst| {
        inst.require(FUNCTION, &[Phase::Instantiated])?;
        let tolerance = tolerance_defined.then_some(tolerance);
        let stop_time = stop_time_defined.then_some(stop_time);
        api::apply_experiment(inst, tolerance, start_time, stop_time)?;
        inst.phase = Phase::InitializationMode;
        Ok(fmi2Status::fmi2OK)
    }))
}

/// `fmi3EnterStepMode`: from event mode back to step mode; Co-Simulation without event mode
/// is in step mode from `fmi3ExitInitializationMode` on, where this call is accepted and
/// changes nothing.
pub unsafe fn enter_step_mode<M: Model>(c: fmi3Instance) -> fmi3Status {
    const FUNCTION: &str = "fmi3EnterStepMode";
    status(with_instance::<M>(c, FUNCTION, |inst| {
        if inst.env.interface != Interface::CoSimulation {
            return Err(format!(
                "{FUNCTION} is a Co-Simulation function; this instance was instantiated for {}",
                inst.env.interface.name()
            )
            .into());
        }
        inst.require(FUNCTION, &[Phase::StepComplete, Phase::EventMode])?;
        inst.phase = Phase::StepComplete;
        Ok(fmi2Status::fmi2OK)
    }))
}

/// Writes `value` through `p`, refusing NULL (`what` names the argument).
unsafe fn put<T>(p: *mut T, value: T, what: &str) -> Result<(), crate::CallError> {
    if p.is_null() {
        return Err(format!("{what} is NULL").into());
    }
    *p = value;
    Ok(())
}

#[allow(clippy::too_many_arguments)]
pub unsafe fn do_step<M: Model>(
    c: fmi3Instance,
    current_communication_point: fmi3Float64,
    communication_step_size: fmi3Float64,
    _no_set_fmu_state_prior: fmi3Boolean,
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut fmi3Float64,
) -> fmi3Status {
    const FUNCTION: &str = "fmi3DoStep";
    status(with_instance::<M>(c, FUNCTION, |inst| {
        // The out-arguments are checked before the step, so that a refused call changes
        // nothing.
        for (p, what) in [
            (event_handling_needed, "eventHandlingNeeded"),
            (terminate_simulation, "terminateSimulation"),
            (early_return, "earlyReturn"),
        ] {
            if p.is_null() {
                return Err(format!("{what} is NULL").into());
            }
        }
        if last_successful_time.is_null() {
            return Err("lastSuccessfulTime is NULL".into());
        }
        let events = inst.step_events;
        let result = api::step_until_event(
            inst,
            FUNCTION,
            current_communication_point,
            communication_step_size,
            events.early_return_allowed,
        );
        let returned_early = matches!(result, Ok((_, Some(_))));
        // An early return at an event asks for event mode where the host uses it.
        let handle_event = returned_early && events.event_mode_used;
        put(
            event_handling_needed.cast::<u8>(),
            u8::from(handle_event),
            "eventHandlingNeeded",
        )?;
        put(terminate_simulation.cast::<u8>(), 0, "terminateSimulation")?;
        put(
            early_return.cast::<u8>(),
            u8::from(returned_early),
            "earlyReturn",
        )?;
        put(last_successful_time, inst.time, "lastSuccessfulTime")?;
        result.map(|(status, _)| status)
    }))
}

/// A function of what the FMU does not offer: refused with `why`.
pub unsafe fn unsupported<M: Model>(c: fmi3Instance, function: &str, why: &str) -> fmi3Status {
    status(api::unsupported::<M>(c, function, why))
}

/// The standard's C types, for [`export_fmi3!`](crate::export_fmi3)'s expansion in the FMU
/// crates.
pub use fmi_sys::fmi3 as types;

mod export;
