//! FMI 3.0 Model Exchange: the FMI 2.0 layer's Model Exchange bodies ([`crate::me_api`]) under
//! the FMI 3.0 names, and what FMI 3.0 changed: `fmi3UpdateDiscreteStates` with its six
//! out-arguments, `fmi3CompletedIntegratorStep`'s one-byte Booleans, the counts of states and
//! event indicators as functions.
#![allow(clippy::missing_safety_doc)]

use fmi_sys::fmi3::*;

use super::status;
use crate::api::with_instance;
use crate::error::CallError;
use crate::ffi::fmi2Status;
use crate::instance::Phase;
use crate::me_api::{self, require_me};
use crate::model::ModelExchange;

/// Every out-pointer of a call, refused together before anything is computed.
fn check_out_pointers(pointers: &[(bool, &str)]) -> Result<(), CallError> {
    match pointers.iter().find(|(null, _)| *null) {
        Some((_, what)) => Err(format!("{what} is NULL").into()),
        None => Ok(()),
    }
}

/// `fmi3EnterEventMode`: Model Exchange, and Co-Simulation of a host that said
/// `eventModeUsed` (from step mode, after `fmi3DoStep` returned early at an event or at a
/// time the host chose).
pub unsafe fn enter_event_mode<M: ModelExchange>(c: fmi3Instance) -> fmi3Status {
    const FUNCTION: &str = "fmi3EnterEventMode";
    if !is_co_simulation::<M>(c) {
        return status(me_api::enter_event_mode::<M>(c, FUNCTION));
    }
    status(with_instance::<M>(c, FUNCTION, |inst| {
        if !inst.step_events.event_mode_used {
            return Err(format!(
                "{FUNCTION}: the host instantiated this Co-Simulation unit with eventModeUsed = false"
            )
            .into());
        }
        inst.require(FUNCTION, &[Phase::StepComplete])?;
        inst.phase = Phase::EventMode;
        Ok(fmi2Status::fmi2OK)
    }))
}

/// Whether `c` is a live instance instantiated for Co-Simulation (anything else is left to
/// the Model Exchange body, which refuses a handle that is no live instance).
unsafe fn is_co_simulation<M: ModelExchange>(c: fmi3Instance) -> bool {
    crate::registry::with::<crate::instance::Instance<M>, _>(c as usize, |inst| {
        inst.env.interface == crate::model::Interface::CoSimulation
    })
    .unwrap_or(false)
}

#[allow(clippy::too_many_arguments)]
pub unsafe fn update_discrete_states<M: ModelExchange>(
    c: fmi3Instance,
    discrete_states_need_update: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    nominals_changed: *mut fmi3Boolean,
    values_changed: *mut fmi3Boolean,
    next_event_time_defined: *mut fmi3Boolean,
    next_event_time: *mut fmi3Float64,
) -> fmi3Status {
    const FUNCTION: &str = "fmi3UpdateDiscreteStates";
    status(with_instance::<M>(c, FUNCTION, |inst| {
        let co_simulation = inst.env.interface == crate::model::Interface::CoSimulation;
        if co_simulation {
            inst.require(FUNCTION, &[Phase::EventMode])?;
        } else {
            require_me(inst, FUNCTION, &[Phase::EventMode])?;
        }
        check_out_pointers(&[
            (
                discrete_states_need_update.is_null(),
                "discreteStatesNeedUpdate",
            ),
            (terminate_simulation.is_null(), "terminateSimulation"),
            (
                nominals_changed.is_null(),
                "nominalsOfContinuousStatesChanged",
            ),
            (values_changed.is_null(), "valuesOfContinuousStatesChanged"),
            (next_event_time_defined.is_null(), "nextEventTimeDefined"),
            (next_event_time.is_null(), "nextEventTime"),
        ])?;
        // In Co-Simulation the step that stopped at the cable's switch has already switched
        // it: nothing is left to update, and the next event is not known in advance.
        let update = if co_simulation {
            crate::model::EventUpdate::default()
        } else {
            inst.model.update_discrete_states(&inst.logger)?
        };
        if let Some(t) = update.next_event_time.filter(|t| !t.is_finite()) {
            return Err(format!("the model's next event time {t} is not finite").into());
        }
        // One-byte Booleans, written as bytes.
        *discrete_states_need_update.cast::<u8>() = u8::from(update.new_discrete_states_needed);
        *terminate_simulation.cast::<u8>() = u8::from(update.terminate_simulation);
        *nominals_changed.cast::<u8>() = u8::from(update.nominals_of_continuous_states_changed);
        *values_changed.cast::<u8>() = u8::from(update.values_of_continuous_states_changed);
        *next_event_time_defined.cast::<u8>() = u8::from(update.next_event_time.is_some());
        *next_event_time = update.next_event_time.unwrap_or(0.0);
        Ok(fmi2Status::fmi2OK)
    }))
}

pub unsafe fn enter_continuous_time_mode<M: ModelExchange>(c: fmi3Instance) -> fmi3Status {
    status(me_api::enter_continuous_time_mode::<M>(
        c,
        "fmi3EnterContinuousTimeMode",
    ))
}

pub unsafe fn completed_integrator_step<M: ModelExchange>(
    c: fmi3Instance,
    _no_set_fmu_state_prior: fmi3Boolean,
    enter_event_mode: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
) -> fmi3Status {
    const FUNCTION: &str = "fmi3CompletedIntegratorStep";
    status(with_instance::<M>(c, FUNCTION, |inst| {
        require_me(inst, FUNCTION, &[Phase::ContinuousTimeMode])?;
        check_out_pointers(&[
            (enter_event_mode.is_null(), "enterEventMode"),
            (terminate_simulation.is_null(), "terminateSimulation"),
        ])?;
        *enter_event_mode.cast::<u8>() = u8::from(inst.model.completed_integrator_step()?);
        *terminate_simulation.cast::<u8>() = 0;
        Ok(fmi2Status::fmi2OK)
    }))
}

pub unsafe fn set_time<M: ModelExchange>(c: fmi3Instance, time: fmi3Float64) -> fmi3Status {
    status(me_api::set_time::<M>(c, time, "fmi3SetTime"))
}

pub unsafe fn set_continuous_states<M: ModelExchange>(
    c: fmi3Instance,
    x: *const fmi3Float64,
    nx: usize,
) -> fmi3Status {
    status(me_api::set_continuous_states::<M>(
        c,
        x,
        nx,
        "fmi3SetContinuousStates",
    ))
}

pub unsafe fn get_continuous_state_derivatives<M: ModelExchange>(
    c: fmi3Instance,
    dx: *mut fmi3Float64,
    nx: usize,
) -> fmi3Status {
    status(me_api::get_derivatives::<M>(
        c,
        dx,
        nx,
        "fmi3GetContinuousStateDerivatives",
    ))
}

pub unsafe fn get_event_indicators<M: ModelExchange>(
    c: fmi3Instance,
    z: *mut fmi3Float64,
    nz: usize,
) -> fmi3Status {
    status(me_api::get_event_indicators::<M>(
        c,
        z,
        nz,
        "fmi3GetEventIndicators",
    ))
}

pub unsafe fn get_continuous_states<M: ModelExchange>(
    c: fmi3Instance,
    x: *mut fmi3Float64,
    nx: usize,
) -> fmi3Status {
    status(me_api::get_continuous_states::<M>(
        c,
        x,
        nx,
        "fmi3GetContinuousStates",
    ))
}

pub unsafe fn get_nominals_of_continuous_states<M: ModelExchange>(
    c: fmi3Instance,
    x: *mut fmi3Float64,
    nx: usize,
) -> fmi3Status {
    status(me_api::get_nominals_of_continuous_states::<M>(
        c,
        x,
        nx,
        "fmi3GetNominalsOfContinuousStates",
    ))
}

/// `fmi3GetNumberOfContinuousStates` and `fmi3GetNumberOfEventIndicators`: the model
/// description's counts (no structural parameter changes them).
pub unsafe fn get_count<M: ModelExchange>(
    c: fmi3Instance,
    function: &str,
    count: usize,
    n: *mut usize,
) -> fmi3Status {
    status(with_instance::<M>(c, function, |inst| {
        require_me(
            inst,
            function,
            &[
                Phase::Instantiated,
                Phase::InitializationMode,
                Phase::EventMode,
                Phase::ContinuousTimeMode,
                Phase::Terminated,
                Phase::Error,
            ],
        )?;
        check_out_pointers(&[(n.is_null(), "the count pointer")])?;
        *n = count;
        Ok(fmi2Status::fmi2OK)
    }))
}
