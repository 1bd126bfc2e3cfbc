//! The 10 functions of FMI 2.0 Model Exchange beside the shared ones, generic over a
//! [`ModelExchange`] model; the [`export_fmi2_me!`](crate::export_fmi2_me) macro gives each
//! its C name.
//!
//! What must hold, beyond what every function of [`crate::api`] holds: each call is refused
//! unless the instance was instantiated for Model Exchange and is in a state where FMI 2.0
//! (section 3.2.3) allows it; vector lengths must be the model description's (its
//! continuous states and `numberOfEventIndicators`); times and states given must be finite.
#![allow(clippy::missing_safety_doc)]

use crate::api::{slice, slice_mut, with_instance};
use crate::error::CallError;
use crate::ffi::*;
use crate::instance::{Instance, Phase};
use crate::model::{Interface, ModelExchange};

/// The Model Exchange functions' names, for tests of the symbol table.
pub const FMI2_ME_FUNCTIONS: [&str; 10] = [
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
];

/// Where the values of the model may be read (derivatives, indicators, states).
const EVALUATION: &[Phase] = &[
    Phase::InitializationMode,
    Phase::EventMode,
    Phase::ContinuousTimeMode,
    Phase::Terminated,
    Phase::Error,
];

/// Refuses a call on an instance that is not a Model Exchange one, or in a state that does
/// not allow it (FMI 3.0's Model Exchange shares it).
pub(crate) fn require_me<M: ModelExchange>(
    inst: &Instance<M>,
    function: &str,
    allowed: &[Phase],
) -> Result<(), CallError> {
    if inst.env.interface != Interface::ModelExchange {
        return Err(format!(
            "{function} is a Model Exchange function; this instance was instantiated for Co-Simulation"
        )
        .into());
    }
    inst.require(function, allowed)
}

fn check_length(what: &str, given: usize, expected: usize) -> Result<(), CallError> {
    if given == expected {
        Ok(())
    } else {
        Err(format!("{what} = {given}, the model has {expected}").into())
    }
}

fn continuous_state_count<M: ModelExchange>() -> usize {
    M::info().continuous_states.len()
}

fn boolean(b: bool) -> fmi2Boolean {
    if b {
        FMI2_TRUE
    } else {
        FMI2_FALSE
    }
}

pub unsafe fn enter_event_mode<M: ModelExchange>(c: fmi2Component, function: &str) -> fmi2Status {
    with_instance::<M>(c, function, |inst| {
        require_me(
            inst,
            function,
            &[Phase::EventMode, Phase::ContinuousTimeMode],
        )?;
        inst.phase = Phase::EventMode;
        Ok(fmi2Status::fmi2OK)
    })
}

pub unsafe fn new_discrete_states<M: ModelExchange>(
    c: fmi2Component,
    event_info: *mut fmi2EventInfo,
    function: &str,
) -> fmi2Status {
    with_instance::<M>(c, function, |inst| {
        require_me(inst, function, &[Phase::EventMode])?;
        if event_info.is_null() {
            return Err("fmi2EventInfo pointer is NULL".into());
        }
        let update = inst.model.update_discrete_states(&inst.logger)?;
        if let Some(t) = update.next_event_time.filter(|t| !t.is_finite()) {
            return Err(format!("the model's next event time {t} is not finite").into());
        }
        *event_info = fmi2EventInfo {
            new_discrete_states_needed: boolean(update.new_discrete_states_needed),
            terminate_simulation: boolean(update.terminate_simulation),
            nominals_of_continuous_states_changed: boolean(
                update.nominals_of_continuous_states_changed,
            ),
            values_of_continuous_states_changed: boolean(
                update.values_of_continuous_states_changed,
            ),
            next_event_time_defined: boolean(update.next_event_time.is_some()),
            next_event_time: update.next_event_time.unwrap_or(0.0),
        };
        Ok(fmi2Status::fmi2OK)
    })
}

pub unsafe fn enter_continuous_time_mode<M: ModelExchange>(
    c: fmi2Component,
    function: &str,
) -> fmi2Status {
    with_instance::<M>(c, function, |inst| {
        require_me(inst, function, &[Phase::EventMode])?;
        inst.phase = Phase::ContinuousTimeMode;
        Ok(fmi2Status::fmi2OK)
    })
}

pub unsafe fn completed_integrator_step<M: ModelExchange>(
    c: fmi2Component,
    _no_set_fmu_state_prior: fmi2Boolean,
    enter_event_mode: *mut fmi2Boolean,
    terminate_simulation: *mut fmi2Boolean,
    function: &str,
) -> fmi2Status {
    with_instance::<M>(c, function, |inst| {
        require_me(inst, function, &[Phase::ContinuousTimeMode])?;
        if enter_event_mode.is_null() || terminate_simulation.is_null() {
            return Err("enterEventMode or terminateSimulation pointer is NULL".into());
        }
        *enter_event_mode = boolean(inst.model.completed_integrator_step()?);
        *terminate_simulation = FMI2_FALSE;
        Ok(fmi2Status::fmi2OK)
    })
}

pub unsafe fn set_time<M: ModelExchange>(
    c: fmi2Component,
    time: fmi2Real,
    function: &str,
) -> fmi2Status {
    with_instance::<M>(c, function, |inst| {
        require_me(
            inst,
            function,
            &[Phase::EventMode, Phase::ContinuousTimeMode],
        )?;
        if !time.is_finite() {
            return Err(format!("time {time} is not finite").into());
        }
        inst.model.set_time(time)?;
        inst.time = time;
        Ok(fmi2Status::fmi2OK)
    })
}

pub unsafe fn set_continuous_states<M: ModelExchange>(
    c: fmi2Component,
    x: *const fmi2Real,
    nx: usize,
    function: &str,
) -> fmi2Status {
    with_instance::<M>(c, function, |inst| {
        require_me(inst, function, &[Phase::ContinuousTimeMode])?;
        check_length("nx", nx, continuous_state_count::<M>())?;
        let states = slice(x, nx, "x")?;
        let info = M::info();
        for (i, (&v, s)) in states.iter().zip(info.continuous_states.iter()).enumerate() {
            if !v.is_finite() {
                return Err(format!(
                    "x[{i}] ({}) = {v} is not a finite number",
                    info.variables[s.state].name
                )
                .into());
            }
        }
        inst.model.set_continuous_states(states)?;
        Ok(fmi2Status::fmi2OK)
    })
}

/// The shared body of the functions that fill a vector of the model's.
unsafe fn get_vector<M: ModelExchange>(
    c: fmi2Component,
    function: &str,
    allowed: &[Phase],
    out: *mut fmi2Real,
    (what, n, expected): (&str, usize, usize),
    fill: impl FnOnce(&mut M, &mut [f64]) -> Result<(), crate::ModelError>,
) -> fmi2Status {
    with_instance::<M>(c, function, |inst| {
        require_me(inst, function, allowed)?;
        check_length(what, n, expected)?;
        let values = slice_mut(out, n, "the output vector")?;
        fill(&mut inst.model, values)?;
        if let Some((i, v)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(format!("the model computed {v} at index {i}").into());
        }
        Ok(fmi2Status::fmi2OK)
    })
}

pub unsafe fn get_derivatives<M: ModelExchange>(
    c: fmi2Component,
    dx: *mut fmi2Real,
    nx: usize,
    function: &str,
) -> fmi2Status {
    let n = continuous_state_count::<M>();
    get_vector::<M>(c, function, EVALUATION, dx, ("nx", nx, n), |m, v| {
        m.derivatives(v)
    })
}

pub unsafe fn get_event_indicators<M: ModelExchange>(
    c: fmi2Component,
    z: *mut fmi2Real,
    nz: usize,
    function: &str,
) -> fmi2Status {
    let n = M::info().number_of_event_indicators;
    get_vector::<M>(c, function, EVALUATION, z, ("ni", nz, n), |m, v| {
        m.event_indicators(v)
    })
}

pub unsafe fn get_continuous_states<M: ModelExchange>(
    c: fmi2Component,
    x: *mut fmi2Real,
    nx: usize,
    function: &str,
) -> fmi2Status {
    let n = continuous_state_count::<M>();
    get_vector::<M>(c, function, EVALUATION, x, ("nx", nx, n), |m, v| {
        m.continuous_states(v)
    })
}

pub unsafe fn get_nominals_of_continuous_states<M: ModelExchange>(
    c: fmi2Component,
    x_nominal: *mut fmi2Real,
    nx: usize,
    function: &str,
) -> fmi2Status {
    let n = continuous_state_count::<M>();
    let allowed = &[
        Phase::Instantiated,
        Phase::InitializationMode,
        Phase::EventMode,
        Phase::ContinuousTimeMode,
        Phase::Terminated,
        Phase::Error,
    ];
    get_vector::<M>(c, function, allowed, x_nominal, ("nx", nx, n), |m, v| {
        m.nominals(v)
    })
}
