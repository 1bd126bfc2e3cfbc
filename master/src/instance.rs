//! The one instance layer under single-FMU runs ([`crate::single`]) and systems
//! ([`crate::system`]): instantiation and its error mapping, the start values around
//! `fmi2EnterInitializationMode`, typed value-reference buffers read or written in one call,
//! termination, and the fatal-error path.
//!
//! What must hold:
//! - the sequence is `fmi2SetupExperiment`, the start values settable in Instantiated (fmpy
//!   sets every start value here), `fmi2EnterInitializationMode`, the start values settable
//!   only in Initialization Mode (where OMSimulator sets them), then whatever the caller does
//!   before `fmi2ExitInitializationMode` (a single run applies its inputs there);
//! - after an FMU returned fmi2Fatal no function of it is called again, not even
//!   fmi2FreeInstance: [`Instance::fail`] marks it so and its drop leaks it;
//! - a failed call becomes a [`MasterError::Fmi`] naming the instance, the call, its status and
//!   the time, carrying the rows recorded so far.

use std::mem::ManuallyDrop;

use fmi::fmi2::instance::{Common, InstanceCS, InstanceME};
use fmi::fmi2::{Fmi2Error, Fmi2Res};

use crate::calls::{set_value, status_name, CallError};
use crate::error::MasterError;
use crate::fmu::Fmu;
use crate::result::SimulationResult;
use crate::value::Value;
use crate::variable::{VarType, Variable};

/// An instantiated FMU with its instance name: a Co-Simulation slave (`InstanceCS`, the
/// default) or a Model Exchange model (`InstanceME`); what they share is written once.
pub(crate) struct Instance<I: Common = InstanceCS> {
    /// Dropped (fmi2FreeInstance) unless the FMU returned fmi2Fatal.
    fmi: ManuallyDrop<I>,
    name: String,
    fatal: bool,
}

impl Instance<InstanceCS> {
    /// `fmi2Instantiate` as a Co-Simulation slave named `name`; a library that cannot be
    /// loaded names the binary, a null instance names the call.
    pub(crate) fn new(fmu: &Fmu, name: &str, debug_logging: bool) -> Result<Instance, MasterError> {
        let made = fmu.import.instantiate_cs(name, false, debug_logging);
        Instance::from_instantiated(fmu, name, made)
    }

    /// `fmi2DoStep(time, h, noSetFMUStatePriorToCurrentPoint = true)`; an asynchronous
    /// (pending) step is refused as an error.
    #[inline(always)]
    pub(crate) fn do_step(&mut self, time: f64, h: f64) -> Result<(), CallError> {
        use fmi::fmi2::instance::CoSimulation;
        match self.fmi.do_step(time, h, true) {
            Ok(Fmi2Res::OK) | Ok(Fmi2Res::Warning) => Ok(()),
            Ok(Fmi2Res::Pending) => Err(("fmi2DoStep (asynchronous)", Fmi2Error::Error)),
            Err(e) => Err(("fmi2DoStep", e)),
        }
    }
}

impl Instance<InstanceME> {
    /// `fmi2Instantiate` as a Model Exchange model named `name`, errors as [`Instance::new`].
    pub(crate) fn new_model_exchange(
        fmu: &Fmu,
        name: &str,
        debug_logging: bool,
    ) -> Result<Instance<InstanceME>, MasterError> {
        let made = fmu.import.instantiate_me(name, false, debug_logging);
        Instance::from_instantiated(fmu, name, made)
    }
}

impl<I: Common> Instance<I> {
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
        })
    }

    /// The `fmi` crate's instance, for the calls this layer does not wrap.
    #[inline(always)]
    pub(crate) fn fmi(&mut self) -> &mut I {
        &mut self.fmi
    }

    /// `fmi2SetupExperiment(tolerance, start, stop)`, the start values settable in
    /// Instantiated, `fmi2EnterInitializationMode`, the other start values; each start value
    /// is (index into `variables`, value), set in the order given.
    pub(crate) fn enter_initialization(
        &mut self,
        variables: &[Variable],
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
        start_values: &[(usize, Value)],
    ) -> Result<(), CallError> {
        let fmi = &mut *self.fmi;
        fmi.setup_experiment(tolerance, start, stop)
            .map_err(|e| ("fmi2SetupExperiment", e))?;
        let mut in_initialization_mode = Vec::new();
        for (index, value) in start_values {
            let variable = &variables[*index];
            if variable.settable_in_instantiated() {
                set_value(fmi, variable.vr, value)?;
            } else {
                in_initialization_mode.push((variable.vr, value));
            }
        }
        Common::enter_initialization_mode(fmi).map_err(|e| ("fmi2EnterInitializationMode", e))?;
        for (vr, value) in in_initialization_mode {
            set_value(fmi, vr, value)?;
        }
        Ok(())
    }

    /// `fmi2Reset`, refused without a call after the instance returned fmi2Fatal.
    pub(crate) fn reset(&mut self) -> Result<(), CallError> {
        if self.fatal {
            return Err(("fmi2Reset", Fmi2Error::Fatal));
        }
        Common::reset(&mut *self.fmi)
            .map(|_| ())
            .map_err(|e| ("fmi2Reset", e))
    }

    /// `fmi2ExitInitializationMode`.
    pub(crate) fn exit_initialization(&mut self) -> Result<(), CallError> {
        Common::exit_initialization_mode(&mut *self.fmi)
            .map(|_| ())
            .map_err(|e| ("fmi2ExitInitializationMode", e))
    }

    /// `fmi2Terminate` at the end of a run; a failure carries a copy of the rows.
    pub(crate) fn terminate(
        &mut self,
        time: f64,
        rows: &SimulationResult,
    ) -> Result<(), MasterError> {
        Common::terminate(&mut *self.fmi).map_err(|e| MasterError::Fmi {
            logged: crate::logger::take_last_message(&self.name).map(String::into_boxed_str),
            component: self.name.clone(),
            call: "fmi2Terminate",
            status: status_name(&e),
            time,
            partial: Some(Box::new(rows.clone())),
        })?;
        Ok(())
    }

    /// The error for a failed call at `time`, carrying the rows so far. After fmi2Fatal the
    /// instance is never touched again (see the module documentation).
    pub(crate) fn fail(
        &mut self,
        (call, status): CallError,
        time: f64,
        rows: SimulationResult,
    ) -> MasterError {
        if matches!(status, Fmi2Error::Fatal) {
            self.fatal = true;
        }
        MasterError::Fmi {
            logged: crate::logger::take_last_message(&self.name).map(String::into_boxed_str),
            component: self.name.clone(),
            call,
            status: status_name(&status),
            time,
            partial: Some(Box::new(rows)),
        }
    }
}

impl<I: Common> Drop for Instance<I> {
    fn drop(&mut self) {
        if !self.fatal {
            // SAFETY: `fmi` is dropped only here, once, and never used afterwards.
            unsafe { ManuallyDrop::drop(&mut self.fmi) }
        }
    }
}

/// An FMI value type as the calls see it: the element type of its buffers and its getter and
/// setter.
pub(crate) trait FmiType {
    type Element: Copy + Default;
    const GET: &'static str;
    const SET: &'static str;
    fn get<I: Common>(
        fmi: &mut I,
        vrs: &[u32],
        values: &mut [Self::Element],
    ) -> Result<Fmi2Res, Fmi2Error>;
    fn set<I: Common>(
        fmi: &mut I,
        vrs: &[u32],
        values: &[Self::Element],
    ) -> Result<Fmi2Res, Fmi2Error>;
}

/// fmi2Real.
pub(crate) enum Real {}
/// fmi2Integer: Integer and Enumeration variables.
pub(crate) enum Integer {}
/// fmi2Boolean (a C int: 0 is false).
pub(crate) enum Boolean {}

impl FmiType for Real {
    type Element = f64;
    const GET: &'static str = "fmi2GetReal";
    const SET: &'static str = "fmi2SetReal";
    #[inline(always)]
    fn get<I: Common>(fmi: &mut I, vrs: &[u32], values: &mut [f64]) -> Result<Fmi2Res, Fmi2Error> {
        fmi.get_real(vrs, values)
    }
    #[inline(always)]
    fn set<I: Common>(fmi: &mut I, vrs: &[u32], values: &[f64]) -> Result<Fmi2Res, Fmi2Error> {
        fmi.set_real(vrs, values)
    }
}

impl FmiType for Integer {
    type Element = i32;
    const GET: &'static str = "fmi2GetInteger";
    const SET: &'static str = "fmi2SetInteger";
    #[inline(always)]
    fn get<I: Common>(fmi: &mut I, vrs: &[u32], values: &mut [i32]) -> Result<Fmi2Res, Fmi2Error> {
        fmi.get_integer(vrs, values)
    }
    #[inline(always)]
    fn set<I: Common>(fmi: &mut I, vrs: &[u32], values: &[i32]) -> Result<Fmi2Res, Fmi2Error> {
        fmi.set_integer(vrs, values)
    }
}

impl FmiType for Boolean {
    type Element = i32;
    const GET: &'static str = "fmi2GetBoolean";
    const SET: &'static str = "fmi2SetBoolean";
    #[inline(always)]
    fn get<I: Common>(fmi: &mut I, vrs: &[u32], values: &mut [i32]) -> Result<Fmi2Res, Fmi2Error> {
        fmi.get_boolean(vrs, values)
    }
    #[inline(always)]
    fn set<I: Common>(fmi: &mut I, vrs: &[u32], values: &[i32]) -> Result<Fmi2Res, Fmi2Error> {
        fmi.set_boolean(vrs, values)
    }
}

/// Value references of one FMI type and a buffer of their values, read or written in one
/// call.
pub(crate) struct ValueRefs<T: FmiType> {
    pub vrs: Vec<u32>,
    pub values: Vec<T::Element>,
}

impl<T: FmiType> ValueRefs<T> {
    pub(crate) fn new(vrs: Vec<u32>) -> ValueRefs<T> {
        ValueRefs {
            values: vec![T::Element::default(); vrs.len()],
            vrs,
        }
    }

    /// One more value reference, its value the type's default until set.
    pub(crate) fn push(&mut self, vr: u32) {
        self.vrs.push(vr);
        self.values.push(T::Element::default());
    }

    #[inline(always)]
    pub(crate) fn is_empty(&self) -> bool {
        self.vrs.is_empty()
    }

    /// Reads every value into the buffer.
    #[inline(always)]
    pub(crate) fn get<I: Common>(&mut self, instance: &mut Instance<I>) -> Result<(), CallError> {
        T::get(instance.fmi(), &self.vrs, &mut self.values)
            .map(|_| ())
            .map_err(|e| (T::GET, e))
    }

    /// Writes the buffer.
    #[inline(always)]
    pub(crate) fn set<I: Common>(&self, instance: &mut Instance<I>) -> Result<(), CallError> {
        T::set(instance.fmi(), &self.vrs, &self.values)
            .map(|_| ())
            .map_err(|e| (T::SET, e))
    }
}

/// The value references of some variables by FMI type (String variables are left out).
pub(crate) struct TypedRefs {
    pub real: ValueRefs<Real>,
    pub integer: ValueRefs<Integer>,
    pub boolean: ValueRefs<Boolean>,
}

impl TypedRefs {
    /// `variables` split by type, each in the order given.
    pub(crate) fn new(variables: impl IntoIterator<Item = (u32, VarType)> + Clone) -> Self {
        let pick = |types: &[VarType]| -> Vec<u32> {
            variables
                .clone()
                .into_iter()
                .filter(|(_, ty)| types.contains(ty))
                .map(|(vr, _)| vr)
                .collect()
        };
        TypedRefs {
            real: ValueRefs::new(pick(&[VarType::Real])),
            integer: ValueRefs::new(pick(&[VarType::Integer, VarType::Enumeration])),
            boolean: ValueRefs::new(pick(&[VarType::Boolean])),
        }
    }

    /// Reads the Reals, then the Integers, then the Booleans (a type without variables is not
    /// called).
    pub(crate) fn get<I: Common>(&mut self, instance: &mut Instance<I>) -> Result<(), CallError> {
        if !self.real.is_empty() {
            self.real.get(instance)?;
        }
        if !self.integer.is_empty() {
            self.integer.get(instance)?;
        }
        if !self.boolean.is_empty() {
            self.boolean.get(instance)?;
        }
        Ok(())
    }
}
