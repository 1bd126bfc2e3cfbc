//! A system instantiated once and run many times (parameter sweeps): [`System::session`]
//! instantiates every component; each [`Session::simulate`] after the first resets them
//! (`fmi2Reset`) instead of unpacking, loading and instantiating again, then initializes
//! them with the SSD's parameter values followed by the run's [`Override`]s and steps as
//! [`System::simulate`] does. A run may also drive input connectors that no connection
//! drives with signals of time ([`Drive`]: a sweep's gusts and winds).
//!
//! What must hold (tests/session.rs): a run of a session equals a fresh
//! [`System::simulate`] with the same parameters, bit for bit, whatever ran before it in the
//! session (in particular a run that failed); a component whose reset fails, or that
//! failed fatally, is instantiated again.

use crate::error::MasterError;
use crate::result::SimulationResult;
use crate::system::drive::Drive;
use crate::system::options::{SystemOptions, Timing};
use crate::system::run::{Frame, Run, Unit};
use crate::system::structure::System;
use crate::value::{convert_value, Value};
use std::time::Instant;

/// One parameter value for one run: component and variable (indices into the system's
/// components and the component FMU's variables), and the value, checked by
/// [`System::parameter_override`].
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    component: usize,
    variable: usize,
    value: Value,
}

impl System {
    /// The override of parameter `variable` of component `component` with the value read
    /// from `text` (as an SSD parameter value is read); a name that is not there, a variable
    /// that cannot be set before the run, or a value of the wrong type is an error naming
    /// them.
    pub fn parameter_override(
        &self,
        component: &str,
        variable: &str,
        text: &str,
    ) -> Result<Override, MasterError> {
        let (ci, comp) = self
            .components
            .iter()
            .enumerate()
            .find(|(_, c)| c.name == component)
            .ok_or_else(|| MasterError::UnknownVariable {
                model: "system".to_string(),
                role: "component",
                name: component.to_string(),
            })?;
        let (vi, var) = comp
            .fmu
            .variables
            .iter()
            .enumerate()
            .find(|(_, v)| v.name == variable)
            .ok_or_else(|| MasterError::UnknownVariable {
                model: comp.fmu.model_name.clone(),
                role: "parameter",
                name: variable.to_string(),
            })?;
        if !var.settable_in_instantiated() && !var.settable_in_initialization_mode() {
            return Err(MasterError::NotSettable {
                model: comp.fmu.model_name.clone(),
                name: variable.to_string(),
                reason: format!(
                    "causality=\"{}\", variability=\"{}\"",
                    var.causality, var.variability
                ),
            });
        }
        Ok(Override {
            component: ci,
            variable: vi,
            value: convert_value(var, text)?,
        })
    }

    /// Instantiates every component once for many runs (see [`crate::system::session`]).
    pub fn session(&self, debug_logging: bool) -> Result<Session<'_>, MasterError> {
        crate::logger::install();
        let mut units = Vec::with_capacity(self.components.len());
        for comp in &self.components {
            units.push(Some(Unit::instantiate(comp, debug_logging)?));
        }
        Ok(Session {
            system: self,
            units,
            used: false,
            debug_logging,
            runs: 0,
            reinstantiated: 0,
        })
    }
}

/// Instantiated components of one system, reused run after run.
pub struct Session<'s> {
    system: &'s System,
    /// `None` while a component is lent to a run (or lost to a failed reset).
    units: Vec<Option<Unit>>,
    used: bool,
    debug_logging: bool,
    /// Runs started, and components instantiated again after a failed reset.
    pub runs: u64,
    pub reinstantiated: u64,
}

impl Session<'_> {
    /// One run with the SSD's parameter values and then `overrides` (the later wins), as
    /// [`System::simulate`] would run it.
    pub fn simulate(
        &mut self,
        options: &SystemOptions,
        overrides: &[Override],
    ) -> Result<SimulationResult, MasterError> {
        self.simulate_driven(options, overrides, &[])
    }

    /// [`Session::simulate`] with input connectors driven by `drives`.
    pub fn simulate_driven(
        &mut self,
        options: &SystemOptions,
        overrides: &[Override],
        drives: &[Drive<'_>],
    ) -> Result<SimulationResult, MasterError> {
        let system = self.system;
        let (start, stop, h) = system.experiment(options)?;
        let mut timing = Timing::default();
        let mut frame = Frame::new(system, options, start, stop, h);
        let t_init = Instant::now();
        let reset = std::mem::replace(&mut self.used, true);
        self.runs += 1;
        let mut runs: Vec<Run> = Vec::with_capacity(system.components.len());
        for (ci, comp) in system.components.iter().enumerate() {
            let unit = match self.units[ci].take() {
                Some(mut unit) if reset => match unit.reset() {
                    Ok(()) => unit,
                    Err(_) => {
                        drop(unit);
                        self.reinstantiated += 1;
                        Unit::instantiate(comp, self.debug_logging)?
                    }
                },
                Some(unit) => unit,
                None => {
                    self.reinstantiated += 1;
                    Unit::instantiate(comp, self.debug_logging)?
                }
            };
            let mut parameters = comp.parameters.clone();
            parameters.extend(
                overrides
                    .iter()
                    .filter(|o| o.component == ci)
                    .map(|o| (o.variable, o.value.clone())),
            );
            let mut run = Run::new(comp, unit, frame.base[ci]);
            let initialized = run.initialize(comp, start, &parameters).and_then(|()| {
                run.read_outputs::<false>(&mut frame.values, &mut timing.init_time)
                    .map_err(crate::exchange::RunError::Call)
            });
            if let Err(failed) = initialized {
                let error = run.fail(&comp.name, failed, start, frame.result);
                self.give_back(runs);
                self.units[ci] = Some(run.into_unit());
                return Err(error);
            }
            runs.push(run);
        }
        timing.init_time = t_init.elapsed();
        let outcome =
            system.advance::<false>(&mut runs, frame, options, timing, &mut |_, _| {}, drives);
        self.give_back(runs);
        outcome.map(|(result, _)| result)
    }

    /// The units of `runs` back into the session, in component order.
    fn give_back(&mut self, runs: Vec<Run>) {
        for (ci, run) in runs.into_iter().enumerate() {
            self.units[ci] = Some(run.into_unit());
        }
    }
}
