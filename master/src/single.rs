//! Simulating one FMI 2.0 Co-Simulation FMU the way `fmpy.simulate_fmu` does (its
//! `simulateCS` for FMI 2.0, with fmpy's `Input`, `Recorder`, `apply_start_values` and default
//! experiment), so that both give the same trajectories.
//!
//! Sequence: `fmi2SetupExperiment(tolerance, start, stop)`, start values of variables settable
//! in Instantiated, `fmi2EnterInitializationMode`, the remaining start values (settable in
//! Initialization Mode), the inputs at the start time (values before any event there),
//! `fmi2ExitInitializationMode`, a row at the start time; then per step: the inputs at the
//! current time (values after an event there), `fmi2DoStep(time, h)`, a row at the new time.
//! Communication points are `start + k * output_interval`, plus the input events (repeated
//! time stamps, changes of discrete inputs) when the FMU can handle a variable step size; the
//! last step is shortened to the stop time if it can, else the run ends at the last full step.
//!
//! The calls themselves (instantiation, initialization, typed reads, the fatal-error path) are
//! those of the crate-private `instance` layer, shared with [`crate::system`].

use std::collections::HashMap;
use std::path::Path;

use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::fmi2::Fmi2Error;

use crate::calls::{accessor_name, CallError};
use crate::error::MasterError;
use crate::exchange::{Exchange, Reached, RunError};
use crate::fmu::{Fmu, Interface};
use crate::input::{isclose, Input, InputTable};
use crate::instance::{Instance, TypedRefs};
use crate::result::{SimulationResult, StopReason};
use crate::value::{convert_value, Value};
use crate::variable::{VarType, Variable};

// Where the `quadload simulate` command finds them; they live with the typed values.
pub use crate::value::parse_start_value;

/// What to simulate; `None` fields take fmpy's defaults.
#[derive(Clone, Debug, Default)]
pub struct SimulateOptions {
    /// Default: DefaultExperiment startTime, else 0.
    pub start_time: Option<f64>,
    /// Default: DefaultExperiment stopTime, else start + 1.
    pub stop_time: Option<f64>,
    /// The communication step (fmpy's `output_interval`). Default: DefaultExperiment stepSize
    /// (doubled while it gives more than 1000 steps), else fmpy's `auto_interval`.
    pub output_interval: Option<f64>,
    /// Given to fmi2SetupExperiment. Default: DefaultExperiment tolerance, else none.
    pub relative_tolerance: Option<f64>,
    /// Start values as (name, value text), converted to the variable's type.
    pub start_values: Vec<(String, String)>,
    pub input: Option<InputTable>,
    /// Variables to record. Default: the outputs (fmpy's default).
    pub output_variables: Option<Vec<String>>,
    /// `loggingOn` of fmi2Instantiate (fmpy's `debug_logging`).
    pub debug_logging: bool,
    /// Instance name. Default: the model identifier (as fmpy).
    pub instance_name: Option<String>,
    /// Write each row to this CSV file as it is recorded instead of keeping the rows in
    /// memory (the result then holds only their count): memory stays flat however long
    /// the run.
    pub stream_to: Option<std::path::PathBuf>,
    /// The interface to run. Default: Co-Simulation when the FMU has it, else Model
    /// Exchange.
    pub interface: Option<Interface>,
}

/// The integrator tolerance (relative and absolute) of Model Exchange runs when neither the
/// options nor the DefaultExperiment give one: fmpy's default for its CVode runs.
pub const MODEL_EXCHANGE_TOLERANCE: f64 = 1e-5;

/// fmpy's `auto_interval`: a round interval dividing `t` into 500 - 1000 steps.
pub fn auto_interval(t: f64) -> f64 {
    let mut h = 10f64.powf(t.log10().round_ties_even() - 3.0);
    let n = t / h;
    if n >= 2500.0 {
        h *= 5.0;
    } else if n >= 2000.0 {
        h *= 4.0;
    } else if n >= 1000.0 {
        h *= 2.0;
    } else if n <= 200.0 {
        h /= 5.0;
    } else if n <= 250.0 {
        h /= 4.0;
    } else if n <= 500.0 {
        h /= 2.0;
    }
    h
}

/// The resolved experiment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Experiment {
    pub start: f64,
    pub stop: f64,
    pub output_interval: f64,
    pub tolerance: Option<f64>,
}

/// Start, stop, communication step and tolerance as fmpy chooses them.
pub fn resolve_experiment(fmu: &Fmu, options: &SimulateOptions) -> Result<Experiment, MasterError> {
    let start = options.start_time.or(fmu.default_start).unwrap_or(0.0);
    let stop = options
        .stop_time
        .or(fmu.default_stop)
        .unwrap_or(start + 1.0);
    if !start.is_finite() || !stop.is_finite() {
        return Err(MasterError::Experiment(format!(
            "start time {start} and stop time {stop} must be finite"
        )));
    }
    if stop < start {
        return Err(MasterError::Experiment(format!(
            "stop time {stop} is before start time {start}"
        )));
    }
    let tolerance = options.relative_tolerance.or(fmu.default_tolerance);
    let output_interval = match options.output_interval {
        Some(h) => h,
        None => match fmu.default_step {
            Some(mut h) if h > 0.0 => {
                while (stop - start) / h > 1000.0 {
                    h *= 2.0;
                }
                h
            }
            _ if stop > start => auto_interval(stop - start),
            _ => 1.0,
        },
    };
    if !(output_interval > 0.0 && output_interval.is_finite()) {
        return Err(MasterError::Experiment(format!(
            "the step {output_interval} must be positive and finite"
        )));
    }
    Ok(Experiment {
        start,
        stop,
        output_interval,
        tolerance,
    })
}

/// Simulates the FMU at `path`; see the module documentation.
pub fn simulate(path: &Path, options: &SimulateOptions) -> Result<SimulationResult, MasterError> {
    simulate_with_progress(path, options, &mut |_, _| {})
}

/// As [`simulate`], calling `progress(time, stop_time)` after every step.
pub fn simulate_with_progress(
    path: &Path,
    options: &SimulateOptions,
    progress: &mut dyn FnMut(f64, f64),
) -> Result<SimulationResult, MasterError> {
    simulate_checked(path, options, &mut |_| Ok(()), progress)
}

/// As [`simulate_with_progress`], handing the resolved experiment to `check` before the FMU
/// is instantiated (a caller counts the steps); its message refuses the run.
pub fn simulate_checked(
    path: &Path,
    options: &SimulateOptions,
    check: &mut dyn FnMut(&Experiment) -> Result<(), String>,
    progress: &mut dyn FnMut(f64, f64),
) -> Result<SimulationResult, MasterError> {
    let fmu = Fmu::open_as(path, options.interface)?;
    let prepared = Prepared::new(&fmu, options)?;
    check(&prepared.experiment).map_err(MasterError::Experiment)?;
    match fmu.interface {
        Interface::CoSimulation => prepared.run(&fmu, options, progress),
        Interface::ModelExchange => prepared.run_model_exchange(&fmu, options, progress),
    }
}

/// Everything checked and resolved before the FMU is instantiated.
struct Prepared {
    experiment: Experiment,
    start_values: Vec<(usize, Value)>,
    input: Option<Input>,
    recorded: Vec<usize>,
    warnings: Vec<String>,
}

impl Prepared {
    fn new(fmu: &Fmu, options: &SimulateOptions) -> Result<Prepared, MasterError> {
        let experiment = resolve_experiment(fmu, options)?;
        let model = fmu.model_name.clone();
        let mut warnings = Vec::new();

        // Start values: last one given wins (fmpy takes a dict); set in model order.
        let mut given: HashMap<&str, &str> = HashMap::new();
        for (name, value) in &options.start_values {
            given.insert(name, value);
        }
        for (name, _) in &options.start_values {
            let Some(v) = fmu.variable(name) else {
                return Err(MasterError::UnknownVariable {
                    model: model.clone(),
                    role: "start value",
                    name: name.clone(),
                });
            };
            if !v.settable_in_instantiated() && !v.settable_in_initialization_mode() {
                return Err(MasterError::NotSettable {
                    model: model.clone(),
                    name: name.clone(),
                    reason: format!(
                        "causality=\"{}\", variability=\"{}\", initial=\"{}\"",
                        v.causality,
                        v.variability,
                        v.initial
                            .as_ref()
                            .map(|i| i.to_string())
                            .unwrap_or_else(|| "none".into())
                    ),
                });
            }
        }
        let mut start_values = Vec::new();
        for (k, v) in fmu.variables.iter().enumerate() {
            if let Some(text) = given.get(v.name.as_str()) {
                start_values.push((k, convert_value(v, text)?));
            }
        }

        let input = match &options.input {
            Some(table) => {
                let input = Input::bind(fmu, table)?;
                for name in &input.missing_inputs {
                    warnings.push(format!("missing input for variable \"{name}\""));
                }
                Some(input)
            }
            None => None,
        };

        // Recorded variables: fmpy's Recorder order (Real, Integer/Enumeration, Boolean), each
        // in model order; "time" is reserved.
        let wanted: Vec<&Variable> = match &options.output_variables {
            Some(names) => {
                let mut vars = Vec::new();
                for n in names {
                    if n == "time" {
                        continue;
                    }
                    let v = fmu
                        .variable(n)
                        .ok_or_else(|| MasterError::UnknownVariable {
                            model: model.clone(),
                            role: "output",
                            name: n.clone(),
                        })?;
                    if v.ty == VarType::String {
                        return Err(MasterError::UnknownVariable {
                            model: model.clone(),
                            role: "output (String variables cannot be recorded)",
                            name: n.clone(),
                        });
                    }
                    vars.push(v);
                }
                vars
            }
            None => fmu.default_outputs(),
        };
        let is_wanted = |v: &Variable| v.name != "time" && wanted.iter().any(|w| w.name == v.name);
        let mut recorded = Vec::new();
        for group in [
            &[VarType::Real][..],
            &[VarType::Integer, VarType::Enumeration],
            &[VarType::Boolean],
        ] {
            for (k, v) in fmu.variables.iter().enumerate() {
                if group.contains(&v.ty) && is_wanted(v) {
                    recorded.push(k);
                }
            }
        }
        for v in &wanted {
            if v.ty == VarType::String {
                warnings.push(format!(
                    "String output \"{}\" is not recorded (as fmpy)",
                    v.name
                ));
            }
        }

        // The binary must export what this run calls.
        let mut needed = vec!["fmi2Terminate"];
        let mut need_type = |ty: VarType, set: bool| needed.push(accessor_name(ty, set));
        for &k in &recorded {
            need_type(fmu.variables[k].ty, false);
        }
        for (k, _) in &start_values {
            need_type(fmu.variables[*k].ty, true);
        }
        if let Some(input) = &input {
            for ty in input.setter_types() {
                need_type(ty, true);
            }
        }
        for f in needed {
            fmu.require(f)?;
        }
        Ok(Prepared {
            experiment,
            start_values,
            input,
            recorded,
            warnings,
        })
    }

    fn run(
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
        let mut instance = Instance::new(fmu, &name, options.debug_logging)?;
        let mut recorder = self.recorder(fmu, options)?;
        let mut time = self.experiment.start;
        match self.steps(fmu, &mut instance, &mut recorder, &mut time, progress) {
            Ok(reason) => {
                recorder.result.stop_reason = reason;
                recorder.result.finish_stream()?;
                instance.terminate(time, &recorder.result)?;
                Ok(recorder.result)
            }
            Err(failed) => {
                // The rows so far stay in the file; a write error is secondary to the FMU's.
                let _ = recorder.result.finish_stream();
                Err(instance.fail(failed, time, recorder.result))
            }
        }
    }

    fn steps(
        &mut self,
        fmu: &Fmu,
        instance: &mut Instance,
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
        recorder.sample(instance, start)?;

        let variable_step = fmu.can_handle_variable_step;
        let mut n_steps: u64 = 0;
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
            if let Some(input) = &mut self.input {
                input.apply(instance, *time, true)?;
            }
            match instance.do_step(*time, h) {
                Ok(()) => *time = next,
                Err((_, Fmi2Error::Discard)) => {
                    let last = if fmu.exports("fmi2GetRealStatus") {
                        instance.fmi().last_successful_time().unwrap_or(*time)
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
            }
            recorder.sample(instance, *time)?;
            progress(*time, stop);
            if isclose(*time, next_regular) {
                n_steps += 1;
            }
        }
        Ok(StopReason::Completed)
    }
}

impl Prepared {
    /// The recorder of this run, with the warnings so far, streaming when asked.
    fn recorder(&mut self, fmu: &Fmu, options: &SimulateOptions) -> Result<Recorder, MasterError> {
        let mut recorder = Recorder::new(fmu, &self.recorded);
        recorder.result.warnings = std::mem::take(&mut self.warnings);
        if let Some(path) = &options.stream_to {
            recorder.result.stream_to(path)?;
        }
        Ok(recorder)
    }

    /// Both interfaces: `fmi2SetupExperiment`, the start values around
    /// `fmi2EnterInitializationMode`, the inputs at the start time (before any event there),
    /// `fmi2ExitInitializationMode`.
    fn initialize<I: Common>(
        &mut self,
        fmu: &Fmu,
        instance: &mut Instance<I>,
    ) -> Result<(), CallError> {
        let Experiment {
            start,
            stop,
            tolerance,
            ..
        } = self.experiment;
        instance.enter_initialization(
            &fmu.variables,
            tolerance,
            start,
            Some(stop),
            &self.start_values,
        )?;
        if let Some(input) = &mut self.input {
            input.apply(instance, start, false)?;
        }
        instance.exit_initialization()
    }

    fn run_model_exchange(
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
                exchange.instance.terminate(time, &recorder.result)?;
                Ok(recorder.result)
            }
            Err(failed) => {
                let _ = recorder.result.finish_stream();
                match failed {
                    RunError::Call(call) => {
                        Err(exchange.instance.fail(call, time, recorder.result))
                    }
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
        self.initialize(fmu, &mut exchange.instance)?;
        exchange.start()?;
        recorder.sample(&mut exchange.instance, start)?;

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
            if let Some(input) = &mut self.input {
                input.apply(&mut exchange.instance, *time, true)?;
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
                recorder.sample(&mut exchange.instance, at)?;
                let input = &mut self.input;
                exchange.handle_event(&mut |instance| match input {
                    Some(input) => input.apply(instance, at, true),
                    None => Ok(()),
                })?;
                recorder.sample(&mut exchange.instance, at)?;
            } else if on_grid || isclose(at, stop) {
                recorder.sample(&mut exchange.instance, at)?;
            }
            if on_grid {
                n_steps += 1;
            }
            progress(at, stop);
        }
        Ok(StopReason::Completed)
    }
}

/// The recorded variables' value references and the rows read through them.
struct Recorder {
    refs: TypedRefs,
    result: SimulationResult,
    row: Vec<f64>,
}

impl Recorder {
    fn new(fmu: &Fmu, recorded: &[usize]) -> Recorder {
        let vars: Vec<&Variable> = recorded.iter().map(|&k| &fmu.variables[k]).collect();
        Recorder {
            refs: TypedRefs::new(vars.iter().map(|v| (v.vr, v.ty))),
            result: SimulationResult::new(
                vars.iter().map(|v| v.name.clone()).collect(),
                vars.iter().map(|v| v.ty).collect(),
            ),
            row: Vec::with_capacity(1 + vars.len()),
        }
    }

    fn sample<I: Common>(
        &mut self,
        instance: &mut Instance<I>,
        time: f64,
    ) -> Result<(), CallError> {
        self.refs.get(instance)?;
        let row = &mut self.row;
        row.clear();
        row.push(time);
        row.extend_from_slice(&self.refs.real.values);
        row.extend(self.refs.integer.values.iter().map(|&i| i as f64));
        row.extend(
            self.refs
                .boolean
                .values
                .iter()
                .map(|&b| if b != 0 { 1.0 } else { 0.0 }),
        );
        self.result.push_row(row);
        Ok(())
    }
}
