//! Integrating one Model Exchange FMU of either version (through [`crate::unit::ModelExchange`]):
//! the physics core's adaptive Dormand-Prince 5(4) over the FMU's continuous states, with
//! state events located on its dense output, step events from `CompletedIntegratorStep` and
//! time events from `nextEventTime`, each handled by an event iteration as FMI 2.0 (section
//! 3.2.2) and FMI 3.0 (section 3.2) require.
//!
//! What must hold:
//! - the FMU's time and states are set before every evaluation (`fmi2SetTime`,
//!   `fmi2SetContinuousStates`, then `fmi2GetDerivatives` or `fmi2GetEventIndicators`), and
//!   left at the point where an integration stopped;
//! - a state event is a sign change of an event indicator between two accepted steps (an
//!   indicator at exactly zero when the interval starts is watched once it leaves zero); it is
//!   located to round-off on the dense output, the run resumes just past it;
//! - `fmi2CompletedIntegratorStep` follows every accepted step (unless the FMU declares
//!   `completedIntegratorStepNotNeeded`), and a step event it asks for stops the integration
//!   there;
//! - after an event iteration whose `valuesOfContinuousStatesChanged` is set the states are
//!   read again, and the integrator restarts (the solution is not smooth across an event).

use std::cell::RefCell;

use nalgebra::DVector;
use quadload_physics::integrator::{Dopri5Dyn, EventOf, IntegrateError, Settings, StopOf};

use crate::calls::{CallError, Status};
use crate::error::MasterError;
use crate::fmu::{FmiVersion, Fmu};
use crate::input::isclose;
use crate::unit::{EventFlags, ModelExchange};

/// Why an integration of the FMU could not continue.
#[derive(Debug)]
pub(crate) enum RunError {
    /// An FMI call failed.
    Call(CallError),
    /// The integrator gave up (step too small, too many steps, non-finite derivatives).
    Integrate(IntegrateError),
}

impl From<CallError> for RunError {
    fn from(e: CallError) -> Self {
        RunError::Call(e)
    }
}

/// Where [`Exchange::integrate`] stopped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Reached {
    /// The end of the interval.
    End,
    /// A state or step event at this time (before the end); the FMU is there, in
    /// continuous-time mode, the event not yet handled.
    Event(f64),
}

/// A Model Exchange instance and the integrator of its states.
pub(crate) struct Exchange {
    pub instance: Box<dyn ModelExchange>,
    states: DVector<f64>,
    indicators: Vec<f64>,
    solver: Dopri5Dyn,
    completed_integrator_step_needed: bool,
    /// The time event the FMU announced, if any.
    pub next_time_event: Option<f64>,
    /// The FMU asked to end the simulation.
    pub terminate: bool,
    /// Events handled so far (time, state and step events and input events).
    pub events: u64,
}

impl Exchange {
    /// Instantiates `fmu` for Model Exchange; its states are integrated to `tolerance`
    /// (relative and absolute).
    pub(crate) fn new(
        fmu: &Fmu,
        name: &str,
        debug_logging: bool,
        tolerance: f64,
    ) -> Result<Exchange, MasterError> {
        let instance: Box<dyn ModelExchange> = match fmu.version() {
            FmiVersion::Fmi2 => Box::new(crate::fmi2::Instance::new_model_exchange(
                fmu,
                name,
                debug_logging,
            )?),
            FmiVersion::Fmi3 => Box::new(fmu.instantiate_fmi3(
                name,
                debug_logging,
                crate::fmi3::Kind::ModelExchange,
            )?),
        };
        let nx = fmu.number_of_states;
        Ok(Exchange {
            instance,
            states: DVector::zeros(nx),
            indicators: vec![0.0; fmu.number_of_event_indicators],
            solver: Dopri5Dyn::new(Settings::with_tolerance(tolerance)),
            completed_integrator_step_needed: !fmu.completed_integrator_step_not_needed,
            next_time_event: None,
            terminate: false,
            events: 0,
        })
    }

    /// After `fmi2ExitInitializationMode` (which enters event mode): the event iteration at
    /// the start, then continuous-time mode with the states and indicators read.
    pub(crate) fn start(&mut self) -> Result<(), RunError> {
        self.iterate_events()?;
        self.enter_continuous_time()
    }

    /// Handles an event at the FMU's current time: `fmi2EnterEventMode`, the event
    /// iteration, `fmi2EnterContinuousTimeMode`. `between` runs in event mode after the
    /// first iteration's start (a host applies inputs of an input event there).
    pub(crate) fn handle_event(
        &mut self,
        between: &mut dyn FnMut(&mut dyn ModelExchange) -> Result<(), CallError>,
    ) -> Result<(), RunError> {
        self.instance.enter_event_mode()?;
        between(&mut *self.instance)?;
        self.iterate_events()?;
        self.enter_continuous_time()?;
        self.events += 1;
        Ok(())
    }

    fn iterate_events(&mut self) -> Result<(), RunError> {
        let mut flags = EventFlags::default();
        // Each iteration is a super-dense time instant; an FMU that never settles is an
        // error, not a hang.
        for _ in 0..10_000 {
            flags = EventFlags::default();
            self.instance.update_discrete_states(&mut flags)?;
            if flags.terminate_simulation {
                self.terminate = true;
                break;
            }
            if !flags.discrete_states_need_update {
                break;
            }
        }
        if flags.discrete_states_need_update && !self.terminate {
            return Err(RunError::Call((
                "NewDiscreteStates (10000 event iterations without settling)",
                Status::Error,
            )));
        }
        self.next_time_event = flags.next_event_time;
        // A restart is always safe; after a re-initialization of the states it is required.
        self.solver.restart();
        Ok(())
    }

    fn enter_continuous_time(&mut self) -> Result<(), RunError> {
        let fmi = &mut *self.instance;
        fmi.enter_continuous_time_mode()?;
        if !self.states.is_empty() {
            fmi.get_continuous_states(self.states.as_mut_slice())?;
        }
        if !self.indicators.is_empty() {
            fmi.get_event_indicators(&mut self.indicators)?;
        }
        Ok(())
    }

    /// Integrates from `t0` (the FMU's time) to `t1`, stopping at the first state or step
    /// event; the FMU is left at the time and states reached.
    pub(crate) fn integrate(&mut self, t0: f64, t1: f64) -> Result<Reached, RunError> {
        if t1 <= t0 || t1.is_nan() {
            return Ok(Reached::End);
        }
        if self.states.is_empty() {
            // Nothing to integrate: only time moves (time events and inputs still apply).
            self.set_time(t1)?;
            self.completed_step(&mut false)?;
            return Ok(Reached::End);
        }
        let nz = self.indicators.len();
        // Indicators at exactly zero are ignored until they leave it (see the module doc).
        let signs: Vec<f64> = self
            .indicators
            .iter()
            .map(|&z| {
                if z > 0.0 {
                    1.0
                } else if z < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            })
            .collect();
        let failure: RefCell<Option<CallError>> = RefCell::new(None);
        let instance = RefCell::new(&mut *self.instance);
        let set = |t: f64, x: &DVector<f64>| -> Result<(), CallError> {
            let mut fmi = instance.borrow_mut();
            fmi.set_time(t)?;
            fmi.set_continuous_states(x.as_slice())?;
            Ok(())
        };
        let note = |e: CallError| {
            failure.borrow_mut().get_or_insert(e);
        };
        let rhs = |t: f64, x: &DVector<f64>| -> DVector<f64> {
            let mut dx = DVector::from_element(x.len(), f64::NAN);
            let got =
                set(t, x).and_then(|_| instance.borrow_mut().get_derivatives(dx.as_mut_slice()));
            if let Err(e) = got {
                note(e);
                // A non-finite derivative stops the integrator; the call's error is reported.
                dx.fill(f64::NAN);
            }
            dx
        };
        let mut z = vec![0.0; nz];
        let mut watch = |t: f64, x: &DVector<f64>| -> f64 {
            let got = set(t, x).and_then(|_| instance.borrow_mut().get_event_indicators(&mut z));
            if let Err(e) = got {
                note(e);
                return f64::NAN;
            }
            signs
                .iter()
                .zip(&z)
                .filter(|(s, _)| **s != 0.0)
                .map(|(s, z)| s * z)
                .fold(f64::INFINITY, f64::min)
        };
        let needed = self.completed_integrator_step_needed;
        let mut step_event = false;
        let mut terminate = false;
        let mut observe = |t: f64, x: &DVector<f64>| -> bool {
            if !needed {
                return false;
            }
            let got = set(t, x).and_then(|_| instance.borrow_mut().completed_integrator_step());
            match got {
                Ok((enter, stop)) => {
                    step_event = enter || stop;
                    terminate = stop;
                    step_event
                }
                Err(e) => {
                    note(e);
                    true
                }
            }
        };
        let event = (nz > 0 && signs.iter().any(|s| *s != 0.0)).then_some(EventOf {
            g: &mut watch,
            trigger: 0.0,
        });
        let outcome =
            self.solver
                .integrate_observed(rhs, t0, self.states.clone(), t1, event, &mut observe);
        if let Some(e) = failure.into_inner() {
            return Err(RunError::Call(e));
        }
        let (reached, t, x) = match outcome.map_err(RunError::Integrate)? {
            StopOf::Reached(x) => (Reached::End, t1, x),
            StopOf::Event { t, y } => (Reached::Event(t), t, y),
        };
        self.states = x;
        self.instance.set_time(t)?;
        self.instance
            .set_continuous_states(self.states.as_slice())?;
        let stopped_by_step_event = step_event;
        self.terminate |= terminate;
        let mut enter = false;
        if !stopped_by_step_event {
            self.completed_step(&mut enter)?;
        }
        if nz > 0 {
            self.instance.get_event_indicators(&mut self.indicators)?;
        }
        Ok(match reached {
            Reached::End if enter => Reached::Event(t),
            other => other,
        })
    }

    /// Integrates from `t0` to `t1` through every state, step and time event on the way (a
    /// communication step of a system); an FMU that asks to terminate stays where it asked.
    pub(crate) fn advance(&mut self, t0: f64, t1: f64) -> Result<(), RunError> {
        let mut t = t0;
        while !self.terminate && t < t1 && !isclose(t, t1) {
            let time_event = self.next_time_event.unwrap_or(f64::INFINITY);
            let end = if time_event < t1 && !isclose(time_event, t1) {
                time_event
            } else {
                t1
            };
            let (reached, event) = match self.integrate(t, end)? {
                Reached::End => (end, isclose(end, time_event) || end > time_event),
                Reached::Event(te) => (te, true),
            };
            t = reached;
            if event {
                self.handle_event(&mut |_| Ok(()))?;
            }
        }
        Ok(())
    }

    fn set_time(&mut self, t: f64) -> Result<(), CallError> {
        self.instance.set_time(t)
    }

    /// `fmi2CompletedIntegratorStep` when the FMU needs it; `enter` tells a step event.
    fn completed_step(&mut self, enter: &mut bool) -> Result<(), CallError> {
        if self.completed_integrator_step_needed {
            let (event, terminate) = self.instance.completed_integrator_step()?;
            *enter = event || terminate;
            self.terminate |= terminate;
        }
        Ok(())
    }
}
