//! FMI 2.0 instances over the `fmi` crate, behind the version-neutral [`crate::unit`]
//! traits: instantiation and its error mapping, the calls, typed buffers through
//! `fmi2Get/SetReal`, `Integer`, `Boolean`.
//!
//! What must hold: after an FMU returned fmi2Fatal no function of it is called again, not
//! even fmi2FreeInstance (its drop leaks it); a status the crate cannot name is an error.

use std::mem::ManuallyDrop;

use fmi::fmi2::instance::ModelExchange as _;
use fmi::fmi2::instance::{CoSimulation as _, Common as Fmi2Common, InstanceCS, InstanceME};
use fmi::fmi2::{Fmi2Error, Fmi2Res};

use crate::calls::{CallError, Status};
use crate::error::MasterError;
use crate::fmu::{Backend, Fmu};
use crate::unit::{self, Batch, EventFlags, StepEnd};
use crate::value::Value;
use crate::variable::{Variable, Wire};

/// An instantiated FMI 2.0 FMU with its instance name: a Co-Simulation slave (`InstanceCS`)
/// or a Model Exchange model (`InstanceME`).
pub(crate) struct Instance<I: Fmi2Common> {
    /// Dropped (fmi2FreeInstance) unless the FMU returned fmi2Fatal.
    fmi: ManuallyDrop<I>,
    name: String,
    fatal: bool,
    /// Integer and Boolean values on their way (C ints).
    ints: Vec<i32>,
}

fn import(fmu: &Fmu) -> &fmi::fmi2::import::Fmi2Import {
    match &fmu.backend {
        Backend::Fmi2(import) => import,
        Backend::Fmi3(_) => unreachable!("an FMI 3.0 FMU is instantiated by crate::fmi3"),
    }
}

impl Instance<InstanceCS> {
    /// `fmi2Instantiate` as a Co-Simulation slave named `name`; a library that cannot be
    /// loaded names the binary, a null instance names the call.
    pub(crate) fn new(
        fmu: &Fmu,
        name: &str,
        debug_logging: bool,
    ) -> Result<Instance<InstanceCS>, MasterError> {
        let made = import(fmu).instantiate_cs(name, false, debug_logging);
        Instance::from_instantiated(fmu, name, made)
    }
}

impl Instance<InstanceME> {
    /// `fmi2Instantiate` as a Model Exchange model named `name`, errors as [`Instance::new`].
    pub(crate) fn new_model_exchange(
        fmu: &Fmu,
        name: &str,
        debug_logging: bool,
    ) -> Result<Instance<InstanceME>, MasterError> {
        let made = import(fmu).instantiate_me(name, false, debug_logging);
        Instance::from_instantiated(fmu, name, made)
    }
}

impl<I: Fmi2Common> Instance<I> {
    fn from_instantiated(
        fmu: &Fmu,
        name: &str,
        made: Result<I, fmi::Error>,
    ) -> Result<Instance<I>, MasterError> {
        let fmi = made.map_err(|e| match e {
            fmi::Error::LibLoading { source } => MasterError::Binary {
                path: fmu.path.clone(),
                library: fmu.library.clone(),
                message: source.to_string(),
            },
            _ => MasterError::Instantiate {
                component: name.to_string(),
                call: "fmi2Instantiate",
            },
        })?;
        Ok(Instance {
            fmi: ManuallyDrop::new(fmi),
            name: name.to_string(),
            fatal: false,
            ints: Vec::new(),
        })
    }
}

impl<I: Fmi2Common> Drop for Instance<I> {
    fn drop(&mut self) {
        if !self.fatal {
            // SAFETY: `fmi` is dropped only here, once, and never used afterwards.
            unsafe { ManuallyDrop::drop(&mut self.fmi) }
        }
    }
}

/// A call's result as the master sees it.
fn check(call: &'static str, r: Result<Fmi2Res, Fmi2Error>) -> Result<(), CallError> {
    match r {
        Ok(Fmi2Res::OK) | Ok(Fmi2Res::Warning) => Ok(()),
        Ok(Fmi2Res::Pending) => Err((call, Status::Error)),
        Err(e) => Err((call, e.into())),
    }
}

impl<I: Fmi2Common> unit::Common for Instance<I> {
    fn name(&self) -> &str {
        &self.name
    }

    fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), CallError> {
        check(
            "fmi2SetupExperiment",
            self.fmi.setup_experiment(tolerance, start, stop),
        )
    }

    fn enter_initialization_mode(&mut self) -> Result<(), CallError> {
        check(
            "fmi2EnterInitializationMode",
            Fmi2Common::enter_initialization_mode(&mut *self.fmi),
        )
    }

    fn exit_initialization_mode(&mut self) -> Result<(), CallError> {
        check(
            "fmi2ExitInitializationMode",
            Fmi2Common::exit_initialization_mode(&mut *self.fmi),
        )
    }

    fn set_value(&mut self, variable: &Variable, value: &Value) -> Result<(), CallError> {
        let fmi = &mut *self.fmi;
        let vr = [variable.vr];
        match value {
            Value::Real(x) => check("fmi2SetReal", fmi.set_real(&vr, &[*x])),
            Value::Integer(i) => check("fmi2SetInteger", fmi.set_integer(&vr, &[*i])),
            Value::Boolean(b) => check("fmi2SetBoolean", fmi.set_boolean(&vr, &[*b as i32])),
            Value::String(s) => {
                let c = std::ffi::CString::new(s.as_str())
                    .map_err(|_| ("fmi2SetString", Status::Error))?;
                fmi.set_string(&vr, &[c])
                    .map_err(|e| ("fmi2SetString", e.into()))
            }
            // convert_value makes these for FMI 3.0 variables only.
            Value::Fmi3(_) => Err(("fmi2Set* (an FMI 3.0 value)", Status::Error)),
        }
    }

    #[inline]
    fn get_values(&mut self, batch: &Batch, out: &mut [f64]) -> Result<(), CallError> {
        let fmi = &mut *self.fmi;
        match batch.wire {
            Wire::Fmi2Real => check("fmi2GetReal", fmi.get_real(&batch.vrs, out)),
            Wire::Fmi2Integer | Wire::Fmi2Boolean => {
                self.ints.resize(batch.count, 0);
                if batch.wire == Wire::Fmi2Integer {
                    check(
                        "fmi2GetInteger",
                        fmi.get_integer(&batch.vrs, &mut self.ints),
                    )?;
                    for (o, &i) in out.iter_mut().zip(&self.ints) {
                        *o = i as f64;
                    }
                } else {
                    check(
                        "fmi2GetBoolean",
                        fmi.get_boolean(&batch.vrs, &mut self.ints),
                    )?;
                    for (o, &b) in out.iter_mut().zip(&self.ints) {
                        *o = if b != 0 { 1.0 } else { 0.0 };
                    }
                }
                Ok(())
            }
            _ => Err(("fmi2Get* (not a numeric FMI 2.0 type)", Status::Error)),
        }
    }

    #[inline]
    fn set_values(&mut self, batch: &Batch, values: &[f64]) -> Result<(), CallError> {
        let fmi = &mut *self.fmi;
        match batch.wire {
            Wire::Fmi2Real => check("fmi2SetReal", fmi.set_real(&batch.vrs, values)),
            Wire::Fmi2Integer => {
                // As numpy casts to C int (the inputs' convention).
                self.ints.clear();
                self.ints.extend(values.iter().map(|&x| x as i32));
                check("fmi2SetInteger", fmi.set_integer(&batch.vrs, &self.ints))
            }
            Wire::Fmi2Boolean => {
                self.ints.clear();
                self.ints.extend(values.iter().map(|&x| (x != 0.0) as i32));
                check("fmi2SetBoolean", fmi.set_boolean(&batch.vrs, &self.ints))
            }
            _ => Err(("fmi2Set* (not a numeric FMI 2.0 type)", Status::Error)),
        }
    }

    fn reset(&mut self) -> Result<(), CallError> {
        check("fmi2Reset", Fmi2Common::reset(&mut *self.fmi))
    }

    fn terminate_call(&mut self) -> Result<(), CallError> {
        check("fmi2Terminate", Fmi2Common::terminate(&mut *self.fmi))
    }

    fn mark_fatal(&mut self) {
        self.fatal = true;
    }

    fn is_fatal(&self) -> bool {
        self.fatal
    }
}

/// FMI 2.0 has no Co-Simulation event mode: the master never asks for it.
const NO_EVENT_MODE: CallError = ("fmi2 (Co-Simulation has no event mode)", Status::Error);

impl unit::CoSimulation for Instance<InstanceCS> {
    /// `fmi2DoStep(time, h, noSetFMUStatePriorToCurrentPoint = true)`; an asynchronous
    /// (pending) step is refused as an error.
    #[inline]
    fn do_step(&mut self, time: f64, h: f64) -> Result<StepEnd, CallError> {
        match self.fmi.do_step(time, h, true) {
            Ok(Fmi2Res::OK) | Ok(Fmi2Res::Warning) => Ok(StepEnd::default()),
            Ok(Fmi2Res::Pending) => Err(("fmi2DoStep (asynchronous)", Status::Error)),
            Err(e) => Err(("fmi2DoStep", e.into())),
        }
    }

    fn last_successful_time(&mut self) -> Option<f64> {
        self.fmi.last_successful_time().ok()
    }

    fn enter_event_mode(&mut self) -> Result<(), CallError> {
        Err(NO_EVENT_MODE)
    }

    fn update_discrete_states(&mut self, _: &mut EventFlags) -> Result<(), CallError> {
        Err(NO_EVENT_MODE)
    }

    fn enter_step_mode(&mut self) -> Result<(), CallError> {
        Err(NO_EVENT_MODE)
    }
}

impl unit::ModelExchange for Instance<InstanceME> {
    fn enter_event_mode(&mut self) -> Result<(), CallError> {
        check("fmi2EnterEventMode", self.fmi.enter_event_mode())
    }

    fn update_discrete_states(&mut self, flags: &mut EventFlags) -> Result<(), CallError> {
        let mut f = fmi::EventFlags::default();
        check(
            "fmi2NewDiscreteStates",
            self.fmi.new_discrete_states(&mut f),
        )?;
        *flags = EventFlags {
            discrete_states_need_update: f.discrete_states_need_update,
            terminate_simulation: f.terminate_simulation,
            values_of_continuous_states_changed: f.values_of_continuous_states_changed,
            next_event_time: f.next_event_time,
        };
        Ok(())
    }

    fn enter_continuous_time_mode(&mut self) -> Result<(), CallError> {
        check(
            "fmi2EnterContinuousTimeMode",
            self.fmi.enter_continuous_time_mode(),
        )
    }

    /// `fmi2CompletedIntegratorStep(noSetFMUStatePriorToCurrentPoint = true)`.
    fn completed_integrator_step(&mut self) -> Result<(bool, bool), CallError> {
        let (mut enter, mut terminate) = (false, false);
        check(
            "fmi2CompletedIntegratorStep",
            self.fmi
                .completed_integrator_step(true, &mut enter, &mut terminate),
        )?;
        Ok((enter, terminate))
    }

    #[inline]
    fn set_time(&mut self, time: f64) -> Result<(), CallError> {
        check("fmi2SetTime", self.fmi.set_time(time))
    }

    #[inline]
    fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), CallError> {
        check("fmi2SetContinuousStates", self.fmi.set_continuous_states(x))
    }

    fn get_continuous_states(&mut self, x: &mut [f64]) -> Result<(), CallError> {
        check("fmi2GetContinuousStates", self.fmi.get_continuous_states(x))
    }

    #[inline]
    fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<(), CallError> {
        check("fmi2GetDerivatives", self.fmi.get_derivatives(dx))
    }

    /// A discarded evaluation is an error here (the master has no way to retry it with a
    /// smaller step).
    #[inline]
    fn get_event_indicators(&mut self, z: &mut [f64]) -> Result<(), CallError> {
        match self.fmi.get_event_indicators(z) {
            Ok(true) => Ok(()),
            Ok(false) => Err(("fmi2GetEventIndicators", Status::Discard)),
            Err(e) => Err(("fmi2GetEventIndicators", e.into())),
        }
    }
}
