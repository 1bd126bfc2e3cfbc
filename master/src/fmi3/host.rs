//! [`Host`]: one FMI 3.0 instance driven call by call, for hosts that need what a run does
//! not (FMU states and their serialization, directional derivatives) and for tests that make
//! the calls a run never would (out of order, unknown value references). Every failed call
//! is a [`MasterError::Fmi`] naming the instance, the call and its status; nothing panics.
//!
//! What must hold: the states a host saved are freed before the instance (on drop too), and
//! a state handle of another host, or one freed already, is refused without a call.

use fmi_sys::fmi3::fmi3FMUState;

use crate::calls::{CallError, Status};
use crate::error::MasterError;
use crate::fmi3::{Instance3, Kind};
use crate::fmu::{FmiVersion, Fmu, Interface};
use crate::result::SimulationResult;
use crate::unit::{self, Batch, CoSimulation, Common};
use crate::value::convert_value;
use crate::variable::{Fmi3Type, Wire};

static NEXT_ID: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// A saved FMU state of a [`Host`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StateId {
    host: usize,
    slot: usize,
}

/// One FMI 3.0 instance (see the module documentation).
pub struct Host {
    instance: Instance3,
    states: Vec<Option<fmi3FMUState>>,
    /// Unique per host in the process (a moved host keeps it).
    id: usize,
    /// The time of the last step's end, for messages.
    time: f64,
}

impl Host {
    /// Instantiates `fmu` (FMI 3.0, opened for its interface) as `name`: Co-Simulation
    /// without event mode or early return, or Model Exchange.
    pub fn new(fmu: &Fmu, name: &str) -> Result<Host, MasterError> {
        if fmu.version() != FmiVersion::Fmi3 {
            return Err(MasterError::Experiment(format!(
                "{}: a Host drives FMI 3.0 FMUs only",
                fmu.path.display()
            )));
        }
        crate::logger::install();
        let kind = match fmu.interface {
            Interface::CoSimulation => Kind::CoSimulation {
                event_mode: false,
                early_return: false,
            },
            Interface::ModelExchange => Kind::ModelExchange,
        };
        Ok(Host {
            instance: fmu.instantiate_fmi3(name, false, kind)?,
            states: Vec::new(),
            id: NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            time: 0.0,
        })
    }

    fn id(&self) -> usize {
        self.id
    }

    fn fail(&mut self, e: CallError) -> MasterError {
        unit::fail(
            &mut self.instance,
            e,
            self.time,
            SimulationResult::new(Vec::new(), Vec::new()),
        )
    }

    fn check<T>(&mut self, r: Result<T, CallError>) -> Result<T, MasterError> {
        r.map_err(|e| self.fail(e))
    }

    /// `fmi3EnterInitializationMode(no tolerance, start, no stop time)` with the start
    /// values `(name, text)` of `fmu` set before (those settable in Instantiated) and in it.
    pub fn enter_initialization(
        &mut self,
        fmu: &Fmu,
        start: f64,
        start_values: &[(&str, &str)],
    ) -> Result<(), MasterError> {
        let mut values = Vec::new();
        for (name, text) in start_values {
            let k = fmu
                .variables
                .iter()
                .position(|v| v.name == *name)
                .ok_or_else(|| MasterError::UnknownVariable {
                    model: fmu.model_name.clone(),
                    role: "start value",
                    name: name.to_string(),
                })?;
            values.push((k, convert_value(&fmu.variables[k], text)?));
        }
        self.time = start;
        let r = unit::enter_initialization(
            &mut self.instance,
            &fmu.variables,
            None,
            start,
            None,
            &values,
        );
        self.check(r)
    }

    /// `fmi3ExitInitializationMode`.
    pub fn exit_initialization(&mut self) -> Result<(), MasterError> {
        let r = self.instance.exit_initialization_mode();
        self.check(r)
    }

    /// `fmi3DoStep(time, h)`; returns whether the FMU asks to terminate.
    pub fn do_step(&mut self, time: f64, h: f64) -> Result<bool, MasterError> {
        let r = self.instance.do_step(time, h);
        let end = self.check(r)?;
        self.time = time + h;
        Ok(end.terminate)
    }

    /// `fmi3GetFloat64` of `vrs` (`count` values: arrays give all their elements).
    pub fn get_float64(&mut self, vrs: &[u32], count: usize) -> Result<Vec<f64>, MasterError> {
        let mut out = vec![0.0; count];
        let batch = Batch {
            wire: Wire::Fmi3(Fmi3Type::Float64),
            vrs: vrs.to_vec(),
            offset: 0,
            count,
        };
        let r = self.instance.get_values(&batch, &mut out);
        self.check(r)?;
        Ok(out)
    }

    /// `fmi3SetFloat64` of `vrs` to `values`.
    pub fn set_float64(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), MasterError> {
        let batch = Batch {
            wire: Wire::Fmi3(Fmi3Type::Float64),
            vrs: vrs.to_vec(),
            offset: 0,
            count: values.len(),
        };
        let r = self.instance.set_values(&batch, values);
        self.check(r)
    }

    /// `fmi3Reset`.
    pub fn reset(&mut self) -> Result<(), MasterError> {
        let r = unit::reset(&mut self.instance);
        self.check(r)
    }

    /// `fmi3Terminate`.
    pub fn terminate(&mut self) -> Result<(), MasterError> {
        let r = self.instance.terminate_call();
        self.check(r)
    }

    /// `fmi3GetFMUState` into a new state.
    pub fn save_state(&mut self) -> Result<StateId, MasterError> {
        let mut state: fmi3FMUState = std::ptr::null_mut();
        let r = self.instance.get_fmu_state(&mut state);
        self.check(r)?;
        Ok(self.keep(state))
    }

    fn keep(&mut self, state: fmi3FMUState) -> StateId {
        self.states.push(Some(state));
        StateId {
            host: self.id(),
            slot: self.states.len() - 1,
        }
    }

    fn state(&mut self, id: StateId, call: &'static str) -> Result<fmi3FMUState, MasterError> {
        match self.states.get(id.slot) {
            Some(Some(s)) if id.host == self.id() => Ok(*s),
            _ => Err(self.fail((call, Status::Error))),
        }
    }

    /// `fmi3GetFMUState` over the saved state `id`.
    pub fn update_state(&mut self, id: StateId) -> Result<(), MasterError> {
        let mut state = self.state(id, "fmi3GetFMUState (not a state of this host)")?;
        let r = self.instance.get_fmu_state(&mut state);
        self.states[id.slot] = Some(state);
        self.check(r)
    }

    /// `fmi3SetFMUState` to the saved state `id`.
    pub fn restore_state(&mut self, id: StateId) -> Result<(), MasterError> {
        let state = self.state(id, "fmi3SetFMUState (not a state of this host)")?;
        let r = self.instance.set_fmu_state(state);
        self.check(r)
    }

    /// The saved state `id` serialized.
    pub fn serialize_state(&mut self, id: StateId) -> Result<Vec<u8>, MasterError> {
        let state = self.state(id, "fmi3SerializeFMUState (not a state of this host)")?;
        let r = self.instance.serialize_fmu_state(state);
        self.check(r)
    }

    /// `fmi3DeserializeFMUState` of `bytes` into a new state.
    pub fn deserialize_state(&mut self, bytes: &[u8]) -> Result<StateId, MasterError> {
        let mut state: fmi3FMUState = std::ptr::null_mut();
        let r = self.instance.deserialize_fmu_state(bytes, &mut state);
        self.check(r)?;
        Ok(self.keep(state))
    }

    /// `fmi3FreeFMUState` of `id`; the handle is refused afterwards.
    pub fn free_state(&mut self, id: StateId) -> Result<(), MasterError> {
        let mut state = self.state(id, "fmi3FreeFMUState (not a state of this host)")?;
        self.states[id.slot] = None;
        let r = self.instance.free_fmu_state(&mut state);
        self.check(r)
    }

    /// `fmi3GetDirectionalDerivative`: the derivatives of `unknowns` along `seed` of
    /// `knowns`, `count` values.
    pub fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        count: usize,
    ) -> Result<Vec<f64>, MasterError> {
        let mut out = vec![0.0; count];
        let r = self
            .instance
            .directional_derivative(unknowns, knowns, seed, &mut out);
        self.check(r)?;
        Ok(out)
    }
}

impl Drop for Host {
    fn drop(&mut self) {
        for mut state in std::mem::take(&mut self.states).into_iter().flatten() {
            let _ = self.instance.free_fmu_state(&mut state);
        }
    }
}
