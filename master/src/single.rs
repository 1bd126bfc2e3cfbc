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

use std::collections::HashMap;
use std::path::Path;

use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::fmi2::{Fmi2Error, Fmi2Res};

use crate::error::MasterError;
use crate::fmu::{set_value, status_name, CallError};
use crate::fmu::{Fmu, VarType, Variable};
use crate::input::{isclose, Input, InputTable};
use crate::result::{SimulationResult, StopReason};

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
}

/// Splits `NAME=VALUE` (the value may contain `=`).
pub fn parse_start_value(s: &str) -> Result<(String, String), MasterError> {
    match s.split_once('=') {
        Some((n, v)) if !n.trim().is_empty() => Ok((n.trim().to_string(), v.trim().to_string())),
        _ => Err(MasterError::BadStartSyntax(s.to_string())),
    }
}

/// A start value converted to its variable's type.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

/// Converts `text` to `var`'s type: Real, Integer (and Enumeration), Boolean (`true`,
/// `false`, `1`, `0`, any case), String.
pub fn convert_value(var: &Variable, text: &str) -> Result<Value, MasterError> {
    let bad = |detail: &str| MasterError::BadValue {
        name: var.name.clone(),
        value: text.to_string(),
        type_name: var.ty.name(),
        detail: detail.to_string(),
    };
    let s = text.trim();
    Ok(match var.ty {
        VarType::Real => Value::Real(s.parse().map_err(|_| bad(""))?),
        VarType::Integer | VarType::Enumeration => {
            Value::Integer(s.parse().map_err(|_| bad(" (expected a 32-bit integer)"))?)
        }
        VarType::Boolean => match s.to_ascii_lowercase().as_str() {
            "true" | "1" => Value::Boolean(true),
            "false" | "0" => Value::Boolean(false),
            _ => return Err(bad(" (expected true, false, 1 or 0)")),
        },
        VarType::String => Value::String(text.to_string()),
    })
}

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
pub fn resolve_experiment(fmu: &Fmu, o: &SimulateOptions) -> Result<Experiment, MasterError> {
    let start = o.start_time.or(fmu.default_start).unwrap_or(0.0);
    let stop = o.stop_time.or(fmu.default_stop).unwrap_or(start + 1.0);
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
    let tolerance = o.relative_tolerance.or(fmu.default_tolerance);
    let output_interval = match o.output_interval {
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
    let fmu = Fmu::open(path)?;
    let prepared = Prepared::new(&fmu, options)?;
    prepared.run(&fmu, options, progress)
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
        let mut need_type = |ty: VarType, set: bool| {
            needed.push(match (ty, set) {
                (VarType::Real, false) => "fmi2GetReal",
                (VarType::Integer | VarType::Enumeration, false) => "fmi2GetInteger",
                (VarType::Boolean, false) => "fmi2GetBoolean",
                (VarType::String, false) => "fmi2GetString",
                (VarType::Real, true) => "fmi2SetReal",
                (VarType::Integer | VarType::Enumeration, true) => "fmi2SetInteger",
                (VarType::Boolean, true) => "fmi2SetBoolean",
                (VarType::String, true) => "fmi2SetString",
            })
        };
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
        let mut inst = fmu
            .import
            .instantiate_cs(&name, false, options.debug_logging)
            .map_err(|e| match e {
                fmi::Error::LibLoading { source } => MasterError::Binary {
                    path: fmu.path.clone(),
                    library: fmu.library.clone(),
                    message: source.to_string(),
                },
                _ => MasterError::Instantiate {
                    component: name.clone(),
                    call: "fmi2Instantiate",
                },
            })?;
        let mut recorder = Recorder::new(fmu, &self.recorded);
        recorder.result.warnings = std::mem::take(&mut self.warnings);
        let mut time = self.experiment.start;
        let outcome = self.steps(fmu, &mut inst, &mut recorder, &mut time, progress);
        match outcome {
            Ok(reason) => {
                recorder.result.stop_reason = reason;
                inst.terminate().map_err(|e| MasterError::Fmi {
                    component: name.clone(),
                    call: "fmi2Terminate",
                    status: status_name(&e),
                    time,
                    partial: Some(Box::new(recorder.result.clone())),
                })?;
                Ok(recorder.result)
            }
            Err((call, e)) => {
                if matches!(e, Fmi2Error::Fatal) {
                    // After fmi2Fatal no function may be called, not even fmi2FreeInstance.
                    std::mem::forget(inst);
                }
                Err(MasterError::Fmi {
                    component: name,
                    call,
                    status: status_name(&e),
                    time,
                    partial: Some(Box::new(recorder.result)),
                })
            }
        }
    }

    fn steps(
        &mut self,
        fmu: &Fmu,
        inst: &mut InstanceCS,
        rec: &mut Recorder,
        time: &mut f64,
        progress: &mut dyn FnMut(f64, f64),
    ) -> Result<StopReason, CallError> {
        let Experiment {
            start,
            stop,
            output_interval,
            tolerance,
        } = self.experiment;
        inst.setup_experiment(tolerance, start, Some(stop))
            .map_err(|e| ("fmi2SetupExperiment", e))?;
        let mut later = Vec::new();
        for (k, value) in &self.start_values {
            let v = &fmu.variables[*k];
            if v.settable_in_instantiated() {
                set_value(inst, v.vr, value)?;
            } else {
                later.push((v, value));
            }
        }
        inst.enter_initialization_mode()
            .map_err(|e| ("fmi2EnterInitializationMode", e))?;
        for (v, value) in later {
            set_value(inst, v.vr, value)?;
        }
        if let Some(input) = &mut self.input {
            input.apply(inst, start, false)?;
        }
        inst.exit_initialization_mode()
            .map_err(|e| ("fmi2ExitInitializationMode", e))?;
        rec.sample(inst, start)?;

        let variable_step = fmu.can_handle_variable_step;
        let mut n_steps: u64 = 0;
        loop {
            if *time > stop || isclose(*time, stop) {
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
                input.apply(inst, *time, true)?;
            }
            match inst.do_step(*time, h, true) {
                Ok(Fmi2Res::OK) | Ok(Fmi2Res::Warning) => *time = next,
                Ok(Fmi2Res::Pending) => {
                    return Err(("fmi2DoStep (asynchronous)", Fmi2Error::Error))
                }
                Err(Fmi2Error::Discard) => {
                    let last = if fmu.exports("fmi2GetRealStatus") {
                        inst.last_successful_time().unwrap_or(*time)
                    } else {
                        *time
                    };
                    // fmpy records a row at the last successful time even when it is
                    // the current one; a repeated row is left out here.
                    if !isclose(last, *time) {
                        rec.sample(inst, last)?;
                    }
                    *time = last;
                    progress(last, stop);
                    return Ok(StopReason::Discarded {
                        last_successful_time: last,
                    });
                }
                Err(e) => return Err(("fmi2DoStep", e)),
            }
            rec.sample(inst, *time)?;
            progress(*time, stop);
            if isclose(*time, next_regular) {
                n_steps += 1;
            }
        }
        Ok(StopReason::Completed)
    }
}

struct Recorder {
    real_vrs: Vec<u32>,
    int_vrs: Vec<u32>,
    bool_vrs: Vec<u32>,
    real: Vec<f64>,
    int: Vec<i32>,
    boolean: Vec<i32>,
    result: SimulationResult,
}

impl Recorder {
    fn new(fmu: &Fmu, recorded: &[usize]) -> Recorder {
        let vars: Vec<&Variable> = recorded.iter().map(|&k| &fmu.variables[k]).collect();
        let pick = |tys: &[VarType]| -> Vec<u32> {
            vars.iter()
                .filter(|v| tys.contains(&v.ty))
                .map(|v| v.vr)
                .collect()
        };
        let real_vrs = pick(&[VarType::Real]);
        let int_vrs = pick(&[VarType::Integer, VarType::Enumeration]);
        let bool_vrs = pick(&[VarType::Boolean]);
        Recorder {
            real: vec![0.0; real_vrs.len()],
            int: vec![0; int_vrs.len()],
            boolean: vec![0; bool_vrs.len()],
            real_vrs,
            int_vrs,
            bool_vrs,
            result: SimulationResult::new(
                vars.iter().map(|v| v.name.clone()).collect(),
                vars.iter().map(|v| v.ty).collect(),
            ),
        }
    }

    fn sample(&mut self, inst: &mut InstanceCS, time: f64) -> Result<(), CallError> {
        if !self.real_vrs.is_empty() {
            inst.get_real(&self.real_vrs, &mut self.real)
                .map_err(|e| ("fmi2GetReal", e))?;
        }
        if !self.int_vrs.is_empty() {
            inst.get_integer(&self.int_vrs, &mut self.int)
                .map_err(|e| ("fmi2GetInteger", e))?;
        }
        if !self.bool_vrs.is_empty() {
            inst.get_boolean(&self.bool_vrs, &mut self.boolean)
                .map_err(|e| ("fmi2GetBoolean", e))?;
        }
        let d = &mut self.result.data;
        d.push(time);
        d.extend_from_slice(&self.real);
        d.extend(self.int.iter().map(|&i| i as f64));
        d.extend(self.boolean.iter().map(|&b| if b != 0 { 1.0 } else { 0.0 }));
        Ok(())
    }
}
