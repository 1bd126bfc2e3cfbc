//! FMI 3.0 instances over our own [`Library`] (see the crate README for why not the `fmi`
//! crate's FMI 3 import), behind the version-neutral [`crate::unit`] traits: instantiation
//! (Co-Simulation with or without event mode, Model Exchange), log messages forwarded to the
//! master's logger, typed buffers through every `fmi3Get/Set<Type>`, Strings and Binaries, the
//! Model Exchange and Co-Simulation calls, and FMU states (get, set, free, serialize,
//! deserialize) and directional derivatives for hosts that use them.
//!
//! What must hold:
//! - nothing an FMU writes is read as a Rust `bool` (an FMU may write any byte): out-flags and
//!   Boolean values are read as bytes, non-zero being true;
//! - the log callback never unwinds into the FMU and accepts NULL strings;
//! - after fmi3Fatal no function of the instance is called, not even fmi3FreeInstance.

use std::ffi::{CStr, CString};
use std::sync::Arc;

use fmi_sys::fmi3::*;

use crate::calls::{CallError, Status};
use crate::fmi3::library::{check, missing, Handle, Library, DISCARD, OK, WARNING};
use crate::fmi3::values;
use crate::unit::{self, Batch, EventFlags, StepEnd};
use crate::value::Value;
use crate::variable::Variable;

/// What the FMU gets as its instance environment: the name its messages are logged under.
struct Environment {
    name: String,
}

/// Forwards an FMU message to the `log` crate as the FMI 2.0 side does (target = instance
/// name, module path `logger`).
unsafe extern "C" fn log_message(
    environment: fmi3InstanceEnvironment,
    status: fmi3Status,
    _category: fmi3String,
    message: fmi3String,
) {
    let _ = std::panic::catch_unwind(|| {
        if environment.is_null() {
            return;
        }
        // SAFETY: the environment is the Box<Environment> this instance passed, alive while
        // the instance is.
        let env = unsafe { &*(environment as *const Environment) };
        let text = if message.is_null() {
            String::new()
        } else {
            // SAFETY: the standard makes `message` a NUL-terminated string.
            unsafe { CStr::from_ptr(message) }
                .to_string_lossy()
                .into_owned()
        };
        let level = match status {
            OK => log::Level::Info,
            WARNING => log::Level::Warn,
            DISCARD => log::Level::Trace,
            _ => log::Level::Error,
        };
        if level <= log::max_level() {
            log::logger().log(
                &log::Record::builder()
                    .args(format_args!("{text}"))
                    .level(level)
                    .target(&env.name)
                    .module_path_static(Some("logger"))
                    .build(),
            );
        }
    });
}

/// Calls `$f` (a field of the library) with the instance and the arguments.
macro_rules! call {
    ($self:ident, $field:ident, $name:literal $(, $arg:expr)*) => {{
        let f = $self.library.$field.ok_or(missing($name))?;
        // SAFETY: a valid instance; the arguments are valid for the call.
        check($name, unsafe { f($self.ptr $(, $arg)*) })
    }};
}

/// An instantiated FMI 3.0 FMU.
pub(crate) struct Instance3 {
    library: Arc<Library>,
    ptr: fmi3Instance,
    environment: Box<Environment>,
    fatal: bool,
    experiment: (Option<f64>, f64, Option<f64>),
    /// Co-Simulation: the last successful time a discarded or early-returned step told.
    last_successful_time: Option<f64>,
}

// SAFETY: an instance is used by one thread at a time (the master never shares it); FMI 3.0
// allows calling an instance from any thread as long as calls do not overlap.
unsafe impl Send for Instance3 {}

/// How to instantiate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    ModelExchange,
    /// Co-Simulation; `event_mode`: eventModeUsed (the FMU stops at events for the master
    /// to handle them in event mode); `early_return`: earlyReturnAllowed.
    CoSimulation {
        event_mode: bool,
        early_return: bool,
    },
}

impl Instance3 {
    /// The library and the instance pointer, for the typed value calls.
    fn handle(&self) -> Handle<'_> {
        Handle {
            library: &self.library,
            ptr: self.ptr,
        }
    }

    /// `fmi3InstantiateModelExchange` or `fmi3InstantiateCoSimulation`; `None`: the FMU
    /// returned NULL (or the function is missing).
    pub(crate) fn new(
        library: Arc<Library>,
        name: &str,
        token: &str,
        resources: &str,
        logging_on: bool,
        kind: Kind,
    ) -> Option<Instance3> {
        let environment = Box::new(Environment {
            name: name.to_string(),
        });
        let (c_name, c_token, c_resources) = (
            CString::new(name).ok()?,
            CString::new(token).ok()?,
            CString::new(resources).ok()?,
        );
        let env_ptr = &*environment as *const Environment as fmi3InstanceEnvironment;
        // SAFETY: every pointer is valid for the call; the environment outlives the instance.
        let ptr = unsafe {
            match kind {
                Kind::ModelExchange => (library.instantiate_model_exchange?)(
                    c_name.as_ptr(),
                    c_token.as_ptr(),
                    c_resources.as_ptr(),
                    false,
                    logging_on,
                    env_ptr,
                    Some(log_message),
                ),
                Kind::CoSimulation {
                    event_mode,
                    early_return,
                } => (library.instantiate_co_simulation?)(
                    c_name.as_ptr(),
                    c_token.as_ptr(),
                    c_resources.as_ptr(),
                    false,
                    logging_on,
                    event_mode,
                    early_return,
                    std::ptr::null(),
                    0,
                    env_ptr,
                    Some(log_message),
                    None,
                ),
            }
        };
        if ptr.is_null() {
            return None;
        }
        Some(Instance3 {
            library,
            ptr,
            environment,
            fatal: false,
            experiment: (None, 0.0, None),
            last_successful_time: None,
        })
    }

    /// `fmi3GetFMUState`: a new state (`*state` null) or this one overwritten.
    pub(crate) fn get_fmu_state(&mut self, state: &mut fmi3FMUState) -> Result<(), CallError> {
        call!(self, get_fmu_state, "fmi3GetFMUState", state)
    }

    /// `fmi3SetFMUState`: the instance back to `state` (one of its own).
    pub(crate) fn set_fmu_state(&mut self, state: fmi3FMUState) -> Result<(), CallError> {
        call!(self, set_fmu_state, "fmi3SetFMUState", state)
    }

    /// `fmi3FreeFMUState` (skipped after Fatal).
    pub(crate) fn free_fmu_state(&mut self, state: &mut fmi3FMUState) -> Result<(), CallError> {
        if self.fatal {
            return Ok(());
        }
        call!(self, free_fmu_state, "fmi3FreeFMUState", state)
    }

    /// `fmi3SerializedFMUStateSize` and `fmi3SerializeFMUState`.
    pub(crate) fn serialize_fmu_state(
        &mut self,
        state: fmi3FMUState,
    ) -> Result<Vec<u8>, CallError> {
        let mut size = 0usize;
        call!(
            self,
            serialized_fmu_state_size,
            "fmi3SerializedFMUStateSize",
            state,
            &mut size
        )?;
        if size > 1 << 30 {
            return Err((
                "fmi3SerializedFMUStateSize (more than 1 GiB)",
                Status::Error,
            ));
        }
        let mut bytes = vec![0u8; size];
        call!(
            self,
            serialize_fmu_state,
            "fmi3SerializeFMUState",
            state,
            bytes.as_mut_ptr(),
            size
        )?;
        Ok(bytes)
    }

    /// `fmi3DeserializeFMUState` of `bytes` into `*state` (new when null).
    pub(crate) fn deserialize_fmu_state(
        &mut self,
        bytes: &[u8],
        state: &mut fmi3FMUState,
    ) -> Result<(), CallError> {
        call!(
            self,
            deserialize_fmu_state,
            "fmi3DeserializeFMUState",
            bytes.as_ptr(),
            bytes.len(),
            state
        )
    }
}

impl Drop for Instance3 {
    fn drop(&mut self) {
        if let (false, Some(free)) = (self.fatal, self.library.free_instance) {
            // SAFETY: freed once; never used afterwards.
            unsafe { free(self.ptr) };
        }
    }
}

impl unit::Common for Instance3 {
    fn name(&self) -> &str {
        &self.environment.name
    }

    fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), CallError> {
        self.experiment = (tolerance, start, stop);
        Ok(())
    }

    fn enter_initialization_mode(&mut self) -> Result<(), CallError> {
        let f = self
            .library
            .enter_initialization_mode
            .ok_or(missing("fmi3EnterInitializationMode"))?;
        let (tolerance, start, stop) = self.experiment;
        // SAFETY: a valid instance.
        check("fmi3EnterInitializationMode", unsafe {
            f(
                self.ptr,
                tolerance.is_some(),
                tolerance.unwrap_or(0.0),
                start,
                stop.is_some(),
                stop.unwrap_or(0.0),
            )
        })
    }

    fn exit_initialization_mode(&mut self) -> Result<(), CallError> {
        let f = self
            .library
            .exit_initialization_mode
            .ok_or(missing("fmi3ExitInitializationMode"))?;
        // SAFETY: a valid instance.
        check("fmi3ExitInitializationMode", unsafe { f(self.ptr) })
    }

    fn set_value(&mut self, variable: &Variable, value: &Value) -> Result<(), CallError> {
        values::set_value(&self.handle(), variable, value)
    }

    fn get_values(&mut self, batch: &Batch, out: &mut [f64]) -> Result<(), CallError> {
        values::get_values(&self.handle(), batch, out)
    }

    fn set_values(&mut self, batch: &Batch, values: &[f64]) -> Result<(), CallError> {
        values::set_values(&self.handle(), batch, values)
    }

    fn reset(&mut self) -> Result<(), CallError> {
        let f = self.library.reset.ok_or(missing("fmi3Reset"))?;
        // SAFETY: a valid instance.
        check("fmi3Reset", unsafe { f(self.ptr) })
    }

    fn terminate_call(&mut self) -> Result<(), CallError> {
        let f = self.library.terminate.ok_or(missing("fmi3Terminate"))?;
        // SAFETY: a valid instance.
        check("fmi3Terminate", unsafe { f(self.ptr) })
    }

    fn mark_fatal(&mut self) {
        self.fatal = true;
    }

    fn is_fatal(&self) -> bool {
        self.fatal
    }
}

/// The FMI 3.0 discrete-state update, shared by both interfaces.
fn update_discrete_states(
    instance: &mut Instance3,
    flags: &mut EventFlags,
) -> Result<(), CallError> {
    let mut b = [0u8; 5];
    let mut next = 0.0f64;
    let [a, t, n, v, d] = &mut b;
    call!(
        instance,
        update_discrete_states,
        "fmi3UpdateDiscreteStates",
        a as *mut u8 as *mut bool,
        t as *mut u8 as *mut bool,
        n as *mut u8 as *mut bool,
        v as *mut u8 as *mut bool,
        d as *mut u8 as *mut bool,
        &mut next
    )?;
    *flags = EventFlags {
        discrete_states_need_update: b[0] != 0,
        terminate_simulation: b[1] != 0,
        values_of_continuous_states_changed: b[3] != 0,
        next_event_time: (b[4] != 0).then_some(next),
    };
    Ok(())
}

impl unit::CoSimulation for Instance3 {
    fn do_step(&mut self, time: f64, h: f64) -> Result<StepEnd, CallError> {
        let mut b = [0u8; 3];
        let mut last = time;
        let [event, terminate, early] = &mut b;
        let outcome = call!(
            self,
            do_step,
            "fmi3DoStep",
            time,
            h,
            true,
            event as *mut u8 as *mut bool,
            terminate as *mut u8 as *mut bool,
            early as *mut u8 as *mut bool,
            &mut last
        );
        self.last_successful_time = Some(last);
        outcome?;
        Ok(StepEnd {
            event: b[0] != 0,
            terminate: b[1] != 0,
            early_return: (b[2] != 0).then_some(last),
        })
    }

    fn last_successful_time(&mut self) -> Option<f64> {
        self.last_successful_time.filter(|t| t.is_finite())
    }

    fn enter_event_mode(&mut self) -> Result<(), CallError> {
        call!(self, enter_event_mode, "fmi3EnterEventMode")
    }

    fn update_discrete_states(&mut self, flags: &mut EventFlags) -> Result<(), CallError> {
        update_discrete_states(self, flags)
    }

    fn enter_step_mode(&mut self) -> Result<(), CallError> {
        call!(self, enter_step_mode, "fmi3EnterStepMode")
    }
}

impl unit::ModelExchange for Instance3 {
    fn enter_event_mode(&mut self) -> Result<(), CallError> {
        call!(self, enter_event_mode, "fmi3EnterEventMode")
    }

    fn update_discrete_states(&mut self, flags: &mut EventFlags) -> Result<(), CallError> {
        update_discrete_states(self, flags)
    }

    fn enter_continuous_time_mode(&mut self) -> Result<(), CallError> {
        call!(
            self,
            enter_continuous_time_mode,
            "fmi3EnterContinuousTimeMode"
        )
    }

    /// `fmi3CompletedIntegratorStep(noSetFMUStatePriorToCurrentPoint = true)`.
    fn completed_integrator_step(&mut self) -> Result<(bool, bool), CallError> {
        let mut b = [0u8; 2];
        let [enter, terminate] = &mut b;
        call!(
            self,
            completed_integrator_step,
            "fmi3CompletedIntegratorStep",
            true,
            enter as *mut u8 as *mut bool,
            terminate as *mut u8 as *mut bool
        )?;
        Ok((b[0] != 0, b[1] != 0))
    }

    fn set_time(&mut self, time: f64) -> Result<(), CallError> {
        call!(self, set_time, "fmi3SetTime", time)
    }

    fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), CallError> {
        call!(
            self,
            set_continuous_states,
            "fmi3SetContinuousStates",
            x.as_ptr(),
            x.len()
        )
    }

    fn get_continuous_states(&mut self, x: &mut [f64]) -> Result<(), CallError> {
        call!(
            self,
            get_continuous_states,
            "fmi3GetContinuousStates",
            x.as_mut_ptr(),
            x.len()
        )
    }

    fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<(), CallError> {
        call!(
            self,
            get_continuous_state_derivatives,
            "fmi3GetContinuousStateDerivatives",
            dx.as_mut_ptr(),
            dx.len()
        )
    }

    fn get_event_indicators(&mut self, z: &mut [f64]) -> Result<(), CallError> {
        call!(
            self,
            get_event_indicators,
            "fmi3GetEventIndicators",
            z.as_mut_ptr(),
            z.len()
        )
    }
}

impl Instance3 {
    /// `fmi3GetDirectionalDerivative`: the derivatives of `unknowns` along `seed` of `knowns`.
    pub(crate) fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Result<(), CallError> {
        call!(
            self,
            get_directional_derivative,
            "fmi3GetDirectionalDerivative",
            unknowns.as_ptr(),
            unknowns.len(),
            knowns.as_ptr(),
            knowns.len(),
            seed.as_ptr(),
            seed.len(),
            sensitivity.as_mut_ptr(),
            sensitivity.len()
        )
    }
}
