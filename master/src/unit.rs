//! The seam between the runs and the FMI versions: one instantiated FMU as the master drives
//! it, whatever its version. [`Common`] is what every instance offers (start values around
//! initialization, typed value buffers, reset, termination, the fatal-error path);
//! [`CoSimulation`] adds the communication step, [`ModelExchange`] what an integrator needs.
//! `fmi2` (over the `fmi` crate) and `fmi3` (our own loader) implement them; a single run
//! ([`crate::single`]) and a system step ([`crate::system`]) are written once over them, as
//! rust-fmi's `fmi-sim` shares its loops between versions.
//!
//! [`Refs`] are the value references of some variables read or written in one call per FMI
//! type, their values as f64 whatever the type (an FMI 3.0 array contributes all its
//! elements): what a recorder, an input table and a system's connectors exchange.
//!
//! What must hold:
//! - the start values are set as fmpy sets them: those settable in Instantiated before
//!   entering Initialization Mode (FMI 2.0: after `fmi2SetupExperiment`), the others in it;
//! - after an FMU returned Fatal no function of it is called again, not even its free
//!   function (the instance marks itself and its drop leaks it);
//! - a failed call becomes a [`MasterError::Fmi`] naming the instance, the call, its status
//!   (as its version names it) and the time, carrying the rows recorded so far;
//! - integer values pass through f64 exactly up to 2^53 (Int64 and UInt64 beyond that are
//!   rounded in the rows, never in start values, which are set from their exact text).

use crate::calls::{status_name, CallError, Status};
use crate::error::MasterError;
use crate::result::SimulationResult;
use crate::value::Value;
use crate::variable::{Variable, Wire};

/// The value references of one wire type and where their values sit in a [`Refs`] buffer.
#[derive(Clone, Debug)]
pub(crate) struct Batch {
    pub wire: Wire,
    pub vrs: Vec<u32>,
    /// Values of the batch: `offset .. offset + count` of the buffer.
    pub offset: usize,
    pub count: usize,
}

/// Value references of some variables by wire type, and a buffer of all their values.
#[derive(Clone, Debug, Default)]
pub(crate) struct Refs {
    pub batches: Vec<Batch>,
    /// Every element's value, batch after batch.
    pub values: Vec<f64>,
}

impl Refs {
    /// `variables` grouped by wire type in the order of first appearance, each group in the
    /// order given; String and Binary variables are left out (never exchanged as numbers).
    pub(crate) fn new<'a>(variables: impl IntoIterator<Item = &'a Variable> + Clone) -> Refs {
        let mut wires: Vec<Wire> = Vec::new();
        for v in variables.clone() {
            if numeric(v.wire()) && !wires.contains(&v.wire()) {
                wires.push(v.wire());
            }
        }
        let mut refs = Refs::default();
        for wire in wires {
            let mut batch = Batch {
                wire,
                vrs: Vec::new(),
                offset: refs.values.len(),
                count: 0,
            };
            for v in variables.clone().into_iter().filter(|v| v.wire() == wire) {
                batch.vrs.push(v.vr);
                batch.count += v.count();
            }
            refs.values.resize(batch.offset + batch.count, 0.0);
            refs.batches.push(batch);
        }
        refs
    }

    pub(crate) fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Reads every value into the buffer (one call per batch).
    #[inline]
    pub(crate) fn get(&mut self, unit: &mut (impl Common + ?Sized)) -> Result<(), CallError> {
        for b in &self.batches {
            unit.get_values(b, &mut self.values[b.offset..b.offset + b.count])?;
        }
        Ok(())
    }

    /// Writes the buffer (one call per batch).
    #[inline]
    pub(crate) fn set(&self, unit: &mut (impl Common + ?Sized)) -> Result<(), CallError> {
        for b in &self.batches {
            unit.set_values(b, &self.values[b.offset..b.offset + b.count])?;
        }
        Ok(())
    }
}

/// Whether values of this wire type can be exchanged as numbers.
pub(crate) fn numeric(wire: Wire) -> bool {
    use crate::variable::Fmi3Type;
    !matches!(
        wire,
        Wire::Fmi2String | Wire::Fmi3(Fmi3Type::String | Fmi3Type::Binary)
    )
}

/// What every instance offers, whatever its version and interface.
pub(crate) trait Common {
    /// The instance name (the component's, in a system).
    fn name(&self) -> &str;

    /// FMI 2.0: `fmi2SetupExperiment`; FMI 3.0 passes these to
    /// `fmi3EnterInitializationMode` instead.
    fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), CallError>;

    fn enter_initialization_mode(&mut self) -> Result<(), CallError>;

    fn exit_initialization_mode(&mut self) -> Result<(), CallError>;

    /// Sets one variable (every element of an array) from a converted value.
    fn set_value(&mut self, variable: &Variable, value: &Value) -> Result<(), CallError>;

    /// Reads the values of `batch` into `out` (`batch.count` of them).
    fn get_values(&mut self, batch: &Batch, out: &mut [f64]) -> Result<(), CallError>;

    /// Writes `values` (`batch.count` of them, converted to the wire type).
    fn set_values(&mut self, batch: &Batch, values: &[f64]) -> Result<(), CallError>;

    /// Back to the state after instantiation.
    fn reset(&mut self) -> Result<(), CallError>;

    /// The version's terminate call.
    fn terminate_call(&mut self) -> Result<(), CallError>;

    /// After Fatal: never call the FMU again.
    fn mark_fatal(&mut self);

    fn is_fatal(&self) -> bool;
}

/// The initialization sequence up to (not including) exit: the experiment, the start values
/// settable in Instantiated, entering Initialization Mode, the other start values; each
/// start value is (index into `variables`, value), set in the order given.
pub(crate) fn enter_initialization(
    unit: &mut (impl Common + ?Sized),
    variables: &[Variable],
    tolerance: Option<f64>,
    start: f64,
    stop: Option<f64>,
    start_values: &[(usize, Value)],
) -> Result<(), CallError> {
    unit.setup_experiment(tolerance, start, stop)?;
    let mut later = Vec::new();
    for (index, value) in start_values {
        let variable = &variables[*index];
        if variable.settable_in_instantiated() {
            unit.set_value(variable, value)?;
        } else {
            later.push((variable, value));
        }
    }
    unit.enter_initialization_mode()?;
    for (variable, value) in later {
        unit.set_value(variable, value)?;
    }
    Ok(())
}

/// Reset, refused without a call after the instance returned Fatal.
pub(crate) fn reset(unit: &mut (impl Common + ?Sized)) -> Result<(), CallError> {
    if unit.is_fatal() {
        return Err(("fmiReset (after a fatal error)", Status::Fatal));
    }
    unit.reset()
}

/// The terminate call at the end of a run; a failure carries a copy of the rows.
pub(crate) fn terminate(
    unit: &mut (impl Common + ?Sized),
    time: f64,
    rows: &SimulationResult,
) -> Result<(), MasterError> {
    unit.terminate_call()
        .map_err(|e| fail(unit, e, time, rows.clone()))
}

/// The error for a failed call at `time`, carrying the rows so far; after Fatal the
/// instance is never touched again.
pub(crate) fn fail(
    unit: &mut (impl Common + ?Sized),
    (call, status): CallError,
    time: f64,
    rows: SimulationResult,
) -> MasterError {
    if status == Status::Fatal {
        unit.mark_fatal();
    }
    MasterError::Fmi {
        logged: crate::logger::take_last_message(unit.name()).map(String::into_boxed_str),
        component: unit.name().to_string(),
        call,
        status: status_name(call, status),
        time,
        partial: Some(Box::new(rows)),
    }
}

/// How a communication step ended.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct StepEnd {
    /// FMI 3.0: the FMU needs event mode (only when instantiated with event mode used).
    pub event: bool,
    /// The FMU asks to end the simulation.
    pub terminate: bool,
    /// FMI 3.0 early return: the time it reached, before the step's end.
    pub early_return: Option<f64>,
}

/// A Co-Simulation instance.
pub(crate) trait CoSimulation: Common {
    /// One step from `time` over `h` (noSetFMUStatePriorToCurrentPoint = true).
    fn do_step(&mut self, time: f64, h: f64) -> Result<StepEnd, CallError>;

    /// After a discarded step: the FMU's last successful time, if it tells.
    fn last_successful_time(&mut self) -> Option<f64>;

    /// FMI 3.0 Co-Simulation in event mode: `fmi3EnterEventMode`.
    fn enter_event_mode(&mut self) -> Result<(), CallError>;

    /// FMI 3.0 Co-Simulation in event mode: `fmi3UpdateDiscreteStates`.
    fn update_discrete_states(&mut self, flags: &mut EventFlags) -> Result<(), CallError>;

    /// FMI 3.0 Co-Simulation in event mode: `fmi3EnterStepMode`.
    fn enter_step_mode(&mut self) -> Result<(), CallError>;
}

/// What an event iteration's call reports (FMI 2.0's fmi2EventInfo, FMI 3.0's outputs of
/// fmi3UpdateDiscreteStates).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct EventFlags {
    pub discrete_states_need_update: bool,
    pub terminate_simulation: bool,
    pub values_of_continuous_states_changed: bool,
    pub next_event_time: Option<f64>,
}

/// A Model Exchange instance, as an integrator drives it.
pub(crate) trait ModelExchange: Common {
    fn enter_event_mode(&mut self) -> Result<(), CallError>;
    /// One call of the event iteration (fmi2NewDiscreteStates, fmi3UpdateDiscreteStates).
    fn update_discrete_states(&mut self, flags: &mut EventFlags) -> Result<(), CallError>;
    fn enter_continuous_time_mode(&mut self) -> Result<(), CallError>;
    /// Returns (enter event mode, terminate simulation).
    fn completed_integrator_step(&mut self) -> Result<(bool, bool), CallError>;
    fn set_time(&mut self, time: f64) -> Result<(), CallError>;
    fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), CallError>;
    fn get_continuous_states(&mut self, x: &mut [f64]) -> Result<(), CallError>;
    fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<(), CallError>;
    fn get_event_indicators(&mut self, z: &mut [f64]) -> Result<(), CallError>;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variable::{Dimension, Fmi3Detail, Fmi3Type, VarType};
    use fmi::fmi2::schema::{Causality, Variability};

    fn var(name: &str, vr: u32, ty: Fmi3Type, shape: &[usize]) -> Variable {
        Variable {
            name: name.into(),
            vr,
            ty: ty.var_type(),
            causality: Causality::Output,
            variability: Variability::Continuous,
            initial: None,
            derivative_of: None,
            fmi3: Some(Box::new(Fmi3Detail {
                ty,
                dimensions: shape.iter().map(|&n| Dimension::Fixed(n as u64)).collect(),
                shape: shape.to_vec(),
                unit: None,
                structural: false,
            })),
        }
    }

    #[test]
    fn refs_group_by_wire_type_and_count_array_elements() {
        let vars = [
            var("a", 1, Fmi3Type::Float64, &[2, 3]),
            var("n", 2, Fmi3Type::Int8, &[]),
            var("b", 3, Fmi3Type::Float64, &[]),
            var("s", 4, Fmi3Type::String, &[]),
        ];
        let refs = Refs::new(vars.iter());
        assert_eq!(refs.batches.len(), 2);
        assert_eq!(refs.batches[0].vrs, [1, 3]);
        assert_eq!((refs.batches[0].offset, refs.batches[0].count), (0, 7));
        assert_eq!(refs.batches[1].vrs, [2]);
        assert_eq!((refs.batches[1].offset, refs.batches[1].count), (7, 1));
        assert_eq!(refs.values.len(), 8);
        assert_eq!(vars[0].column_names()[4], "a[2,2]");
        assert_eq!(vars[1].ty, VarType::Integer);
    }
}
