//! Model Exchange as fmpy's `simulateME`: the master's own Dormand-Prince integration
//! ([`crate::exchange`]) between communication points, with state, step and time events;
//! a row at every communication point and around every event.

use crate::error::MasterError;
use crate::exchange::{Exchange, Reached, RunError};
use crate::fmu::Fmu;
use crate::input::isclose;
use crate::result::{SimulationResult, StopReason};
use crate::unit;

use super::{Experiment, Prepared, Recorder, SimulateOptions, MODEL_EXCHANGE_TOLERANCE};

impl Prepared {
    pub(super) fn run_model_exchange(
        mut self,
        fmu: &Fmu,
        options: &SimulateOptions,
        progress: &mut dyn FnMut(f64, f64),
    ) -> Result<SimulationResult, MasterError> {
        crate::logger::install();
        let name = options
            .instance_name
            .clone()
            .unwrap_or_else(|| fmu.model_identifier.clone());
        let tolerance = self
            .experiment
            .tolerance
            .unwrap_or(MODEL_EXCHANGE_TOLERANCE);
        if !(tolerance > 0.0 && tolerance.is_finite()) {
            return Err(MasterError::Experiment(format!(
                "the tolerance {tolerance} must be positive and finite"
            )));
        }
        let mut exchange = Exchange::new(fmu, &name, options.debug_logging, tolerance)?;
        let mut recorder = self.recorder(fmu, options)?;
        let mut time = self.experiment.start;
        match self.steps_model_exchange(fmu, &mut exchange, &mut recorder, &mut time, progress) {
            Ok(reason) => {
                recorder.result.stop_reason = reason;
                recorder.result.finish_stream()?;
                unit::terminate(&mut *exchange.instance, time, &recorder.result)?;
                Ok(recorder.result)
            }
            Err(failed) => {
                let _ = recorder.result.finish_stream();
                match failed {
                    RunError::Call(call) => Err(unit::fail(
                        &mut *exchange.instance,
                        call,
                        time,
                        recorder.result,
                    )),
                    RunError::Integrate(e) => Err(MasterError::Integrator {
                        component: name,
                        time,
                        message: e.to_string(),
                        partial: Some(Box::new(recorder.result)),
                    }),
                }
            }
        }
    }

    /// The Model Exchange loop: after initialization and the event iteration at the start,
    /// integrate to the next of (output point, time event, input event, stop), stopping
    /// early at state and step events; a row at every output point and two at every event
    /// (before and after it, as fmpy records events). Inputs are applied at the start of
    /// each interval and held over it, as fmpy's Model Exchange run applies them.
    fn steps_model_exchange(
        &mut self,
        fmu: &Fmu,
        exchange: &mut Exchange,
        recorder: &mut Recorder,
        time: &mut f64,
        progress: &mut dyn FnMut(f64, f64),
    ) -> Result<StopReason, RunError> {
        let Experiment {
            start,
            stop,
            output_interval,
            ..
        } = self.experiment;
        self.initialize(fmu, &mut *exchange.instance)?;
        exchange.start()?;
        recorder.sample(&mut *exchange.instance, start)?;

        let mut n_steps: u64 = 0;
        while !(exchange.terminate
            || *time > stop
            || isclose(*time, stop)
            || recorder.result.stream_failed())
        {
            let next_regular = start + (n_steps + 1) as f64 * output_interval;
            let next_input = self
                .input
                .as_ref()
                .map_or(f64::INFINITY, |i| i.next_event(*time));
            let next_time_event = exchange.next_time_event.unwrap_or(f64::INFINITY);
            let next = next_regular.min(next_input).min(next_time_event).min(stop);
            // Discrete inputs change at input events only, where event mode sets them.
            if let Some(input) = &mut self.input {
                input.apply_part(&mut *exchange.instance, *time, true, true)?;
            }
            let reached = exchange.integrate(*time, next)?;
            let (at, state_or_step_event) = match reached {
                Reached::End => (next, false),
                Reached::Event(t) => (t, true),
            };
            *time = at;
            let time_event = isclose(at, next_time_event) || at > next_time_event;
            let input_event = isclose(at, next_input);
            let on_grid = isclose(at, next_regular);
            if state_or_step_event || time_event || input_event {
                recorder.sample(&mut *exchange.instance, at)?;
                let input = &mut self.input;
                exchange.handle_event(&mut |instance| match input {
                    Some(input) => input.apply(instance, at, true),
                    None => Ok(()),
                })?;
                // An FMU that asks to terminate in the event gets no row after it (fmpy
                // stops there too).
                if !exchange.terminate {
                    recorder.sample(&mut *exchange.instance, at)?;
                }
            } else if on_grid || isclose(at, stop) {
                recorder.sample(&mut *exchange.instance, at)?;
            }
            if on_grid {
                n_steps += 1;
            }
            progress(at, stop);
        }
        Ok(StopReason::Completed)
    }
}
