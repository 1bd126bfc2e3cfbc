//! Co-Simulation as fmpy's `simulateCS`: a step per communication point (shortened at the
//! stop time and at input events when the FMU can take variable steps), FMI 3.0's event mode
//! and early return when [`CoSimulationMode`] asks for them; a row after every step.

use crate::calls::{CallError, Status};
use crate::error::MasterError;
use crate::fmu::{FmiVersion, Fmu};
use crate::input::isclose;
use crate::result::{SimulationResult, StopReason};
use crate::unit::{self, CoSimulation, EventFlags};

use super::{
    instantiate_co_simulation, CoSimulationMode, Experiment, Prepared, Recorder, SimulateOptions,
};

impl Prepared {
    pub(super) fn run(
        mut self,
        fmu: &Fmu,
        options: &SimulateOptions,
        mode: CoSimulationMode,
        progress: &mut dyn FnMut(f64, f64),
    ) -> Result<SimulationResult, MasterError> {
        crate::logger::install();
        let name = options
            .instance_name
            .clone()
            .unwrap_or_else(|| fmu.model_identifier.clone());
        let mut instance = instantiate_co_simulation(fmu, &name, options.debug_logging, mode)?;
        let mut recorder = self.recorder(fmu, options)?;
        let mut time = self.experiment.start;
        match self.steps(
            fmu,
            &mut *instance,
            mode,
            &mut recorder,
            &mut time,
            progress,
        ) {
            Ok(reason) => {
                recorder.result.stop_reason = reason;
                recorder.result.finish_stream()?;
                unit::terminate(&mut *instance, time, &recorder.result)?;
                Ok(recorder.result)
            }
            Err(failed) => {
                // The rows so far stay in the file; a write error is secondary to the FMU's.
                let _ = recorder.result.finish_stream();
                Err(unit::fail(&mut *instance, failed, time, recorder.result))
            }
        }
    }

    fn steps(
        &mut self,
        fmu: &Fmu,
        instance: &mut dyn CoSimulation,
        mode: CoSimulationMode,
        recorder: &mut Recorder,
        time: &mut f64,
        progress: &mut dyn FnMut(f64, f64),
    ) -> Result<StopReason, CallError> {
        let Experiment {
            start,
            stop,
            output_interval,
            ..
        } = self.experiment;
        self.initialize(fmu, instance)?;
        if mode.event_mode {
            // Initialization leaves an FMU in event mode when it uses event mode.
            settle(instance)?;
        }
        recorder.sample(instance, start)?;

        let variable_step = fmu.can_handle_variable_step;
        let mut n_steps: u64 = 0;
        let mut input_applied = false;
        loop {
            if *time > stop || isclose(*time, stop) || recorder.result.stream_failed() {
                break;
            }
            let next_regular = start + (n_steps + 1) as f64 * output_interval;
            let mut next = next_regular;
            let next_event = self
                .input
                .as_ref()
                .map_or(f64::INFINITY, |i| i.next_event(*time));
            if variable_step && next > next_event && !isclose(next, next_event) {
                next = next_event;
            }
            if next > stop && !isclose(next, stop) {
                if variable_step {
                    next = stop;
                } else {
                    break;
                }
            }
            let h = next - *time;
            // fmpy with use_event_mode applies the inputs before an event (after one, event
            // mode applied them already); without it, after.
            if let (Some(input), false) = (&mut self.input, input_applied) {
                input.apply(instance, *time, !mode.event_mode)?;
            }
            input_applied = false;
            let input_event = isclose(next, next_event);
            let event = match instance.do_step(*time, h) {
                Ok(end) => {
                    *time = match end.early_return {
                        Some(t) if mode.early_return && t < next && t >= *time => t,
                        Some(_) if !mode.early_return => {
                            return Err(("fmi3DoStep (returned early uninvited)", Status::Error))
                        }
                        _ => next,
                    };
                    if end.terminate {
                        recorder.sample(instance, *time)?;
                        progress(*time, stop);
                        return Ok(StopReason::Completed);
                    }
                    mode.event_mode && (end.event || input_event)
                }
                Err((_, Status::Discard)) => {
                    let last =
                        if fmu.version() == FmiVersion::Fmi3 || fmu.exports("fmi2GetRealStatus") {
                            instance.last_successful_time().unwrap_or(*time)
                        } else {
                            *time
                        };
                    // fmpy records a row at the last successful time even when it is
                    // the current one; a repeated row is left out here.
                    if !isclose(last, *time) {
                        recorder.sample(instance, last)?;
                    }
                    *time = last;
                    progress(last, stop);
                    return Ok(StopReason::Discarded {
                        last_successful_time: last,
                    });
                }
                Err(failed) => return Err(failed),
            };
            recorder.sample(instance, *time)?;
            if event {
                // As fmpy with use_event_mode: the inputs after the event, the event
                // iteration, step mode, a second row.
                instance.enter_event_mode()?;
                if let Some(input) = &mut self.input {
                    input.apply(instance, *time, true)?;
                }
                if settle(instance)? {
                    progress(*time, stop);
                    return Ok(StopReason::Completed);
                }
                recorder.sample(instance, *time)?;
                input_applied = true;
            }
            progress(*time, stop);
            if isclose(*time, next_regular) {
                n_steps += 1;
            }
        }
        Ok(StopReason::Completed)
    }
}

/// The event iteration of FMI 3.0 Co-Simulation in event mode, then step mode; whether the
/// FMU asked to terminate.
fn settle(instance: &mut dyn CoSimulation) -> Result<bool, CallError> {
    let mut flags = EventFlags::default();
    for _ in 0..10_000 {
        instance.update_discrete_states(&mut flags)?;
        if flags.terminate_simulation {
            return Ok(true);
        }
        if !flags.discrete_states_need_update {
            instance.enter_step_mode()?;
            return Ok(false);
        }
    }
    Err((
        "fmi3UpdateDiscreteStates (10000 event iterations without settling)",
        Status::Error,
    ))
}
