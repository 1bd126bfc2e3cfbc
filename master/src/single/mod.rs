//! Simulating one FMU of either version the way `fmpy.simulate_fmu` does (its `simulateCS`
//! and `simulateME` for FMI 2.0 and 3.0, with fmpy's `Input`, `Recorder`,
//! `apply_start_values` and default experiment), so that both give the same trajectories.
//! The loops are written once over the version-neutral [`crate::unit`] traits; only
//! instantiation looks at the version.
//!
//! Sequence (FMI 2.0 names; FMI 3.0 passes the experiment to its EnterInitializationMode):
//! `fmi2SetupExperiment(tolerance, start, stop)`, start values of variables settable
//! in Instantiated, `fmi2EnterInitializationMode`, the remaining start values (settable in
//! Initialization Mode), the inputs at the start time (values before any event there),
//! `fmi2ExitInitializationMode`, a row at the start time; then per step: the inputs at the
//! current time (values after an event there), `fmi2DoStep(time, h)`, a row at the new time.
//! FMI 3.0 Co-Simulation as fmpy runs it: without event mode and early return by default
//! ([`CoSimulationMode`] asks for them: an early return ends the step where the FMU stopped,
//! an event is handled in event mode with the inputs after it and a second row).
//! Communication points are `start + k * output_interval`, plus the input events (repeated
//! time stamps, changes of discrete inputs) when the FMU can handle a variable step size; the
//! last step is shortened to the stop time if it can, else the run ends at the last full step.
//!
//! The calls themselves (instantiation, initialization, typed reads, the fatal-error path) are
//! those of the crate-private `instance` layer, shared with [`crate::system`]. This module
//! resolves the experiment and prepares a run (start values, inputs, the recorder); the loop
//! of each interface is its own file: `co_simulation` and `model_exchange`.

use std::collections::HashMap;
use std::path::Path;

use crate::calls::{accessor_name, CallError};
use crate::error::MasterError;
use crate::fmu::{FmiVersion, Fmu, Interface};
use crate::input::{Input, InputTable};
use crate::result::SimulationResult;
use crate::unit::{self, CoSimulation, Common, Refs};
use crate::value::{convert_value, Value};
use crate::variable::{Fmi3Type, VarType, Variable, Wire};

// Where the `quadload simulate` command finds them; they live with the typed values.
pub use crate::value::parse_start_value;

mod co_simulation;
mod model_exchange;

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
    let doubled = |mut h: f64| {
        while (stop - start) / h > 1000.0 {
            h *= 2.0;
        }
        h
    };
    // fmpy 0.3 for FMI 3.0: Co-Simulation steps at fixedInternalStepSize, else stepSize;
    // Model Exchange samples at its solver's default step, 10^(round(log10(span)) - 3).
    let fmi3 = fmu.version() == crate::fmu::FmiVersion::Fmi3;
    let default_step = match (fmi3, fmu.interface) {
        (true, Interface::CoSimulation) => fmu.fixed_internal_step.or(fmu.default_step),
        (true, Interface::ModelExchange) if stop > start => {
            Some(10f64.powf((stop - start).log10().round_ties_even() - 3.0))
        }
        (true, Interface::ModelExchange) => None,
        (false, _) => fmu.default_step,
    };
    let output_interval = match options.output_interval {
        Some(h) => h,
        None => match default_step {
            Some(h) if h > 0.0 && h.is_finite() => doubled(h),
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
    simulate_checked(
        path,
        options,
        CoSimulationMode::default(),
        &mut |_| Ok(()),
        progress,
    )
}

/// How an FMI 3.0 Co-Simulation FMU is stepped (fmpy's `use_event_mode` and
/// `early_return_allowed`, both off by default as there). FMI 2.0 FMUs have neither: asking
/// for them is refused naming the FMU.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CoSimulationMode {
    /// Instantiate with eventModeUsed: the FMU stops at its events and the master handles
    /// them in event mode (the FMU must declare `hasEventMode`).
    pub event_mode: bool,
    /// Instantiate with earlyReturnAllowed: a step may end before its end time.
    pub early_return: bool,
}

/// As [`simulate_with_progress`], stepping FMI 3.0 Co-Simulation as `mode` says.
pub fn simulate_with(
    path: &Path,
    options: &SimulateOptions,
    mode: CoSimulationMode,
    progress: &mut dyn FnMut(f64, f64),
) -> Result<SimulationResult, MasterError> {
    simulate_checked(path, options, mode, &mut |_| Ok(()), progress)
}

/// As [`simulate_with`], handing the resolved experiment to `check` before the FMU is
/// instantiated (a caller counts the steps); its message refuses the run.
pub fn simulate_checked(
    path: &Path,
    options: &SimulateOptions,
    mode: CoSimulationMode,
    check: &mut dyn FnMut(&Experiment) -> Result<(), String>,
    progress: &mut dyn FnMut(f64, f64),
) -> Result<SimulationResult, MasterError> {
    let fmu = Fmu::open_as(path, options.interface)?;
    let refuse = |reason: &str| {
        Err(MasterError::Experiment(format!(
            "{}: {reason}",
            fmu.path.display()
        )))
    };
    if mode != CoSimulationMode::default() {
        if fmu.version() != FmiVersion::Fmi3 || fmu.interface != Interface::CoSimulation {
            return refuse("event mode and early return are FMI 3.0 Co-Simulation features");
        }
        if mode.event_mode && !fmu.has_event_mode {
            return refuse("the FMU does not declare hasEventMode=\"true\"");
        }
    }
    let prepared = Prepared::new(&fmu, options)?;
    check(&prepared.experiment).map_err(MasterError::Experiment)?;
    match fmu.interface {
        Interface::CoSimulation => prepared.run(&fmu, options, mode, progress),
        Interface::ModelExchange => prepared.run_model_exchange(&fmu, options, progress),
    }
}

/// Instantiates `fmu` for Co-Simulation, whatever its version.
pub(crate) fn instantiate_co_simulation(
    fmu: &Fmu,
    name: &str,
    debug_logging: bool,
    mode: CoSimulationMode,
) -> Result<Box<dyn CoSimulation>, MasterError> {
    Ok(match fmu.version() {
        FmiVersion::Fmi2 => Box::new(crate::fmi2::Instance::new(fmu, name, debug_logging)?),
        FmiVersion::Fmi3 => Box::new(fmu.instantiate_fmi3(
            name,
            debug_logging,
            crate::fmi3::Kind::CoSimulation {
                event_mode: mode.event_mode,
                early_return: mode.early_return,
            },
        )?),
    })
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
        for group in recorded_order(fmu.version()) {
            for (k, v) in fmu.variables.iter().enumerate() {
                if group.contains(&v.wire()) && is_wanted(v) {
                    recorded.push(k);
                }
            }
        }
        for v in &wanted {
            if v.ty == VarType::String {
                warnings.push(format!(
                    "{} output \"{}\" is not recorded (as fmpy)",
                    v.type_name(),
                    v.name
                ));
            }
        }

        // The binary must export what this run calls.
        let mut needed = vec![match fmu.version() {
            FmiVersion::Fmi2 => "fmi2Terminate",
            FmiVersion::Fmi3 => "fmi3Terminate",
        }];
        let mut need = |v: &Variable, set: bool| needed.push(accessor_name(v, set));
        for &k in &recorded {
            need(&fmu.variables[k], false);
        }
        for (k, _) in &start_values {
            need(&fmu.variables[*k], true);
        }
        if let Some(input) = &input {
            for v in input.setter_variables() {
                need(v, true);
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
    fn initialize(
        &mut self,
        fmu: &Fmu,
        instance: &mut (impl Common + ?Sized),
    ) -> Result<(), CallError> {
        let Experiment {
            start,
            stop,
            tolerance,
            ..
        } = self.experiment;
        unit::enter_initialization(
            instance,
            &fmu.variables,
            tolerance,
            start,
            Some(stop),
            &self.start_values,
        )?;
        if let Some(input) = &mut self.input {
            input.apply(instance, start, false)?;
        }
        instance.exit_initialization_mode()
    }
}

/// fmpy's Recorder order of types: FMI 2.0 Reals, Integers (and Enumerations), Booleans;
/// FMI 3.0 Float32, Float64, the integers by width (Enumerations as Int64), Booleans.
fn recorded_order(version: FmiVersion) -> Vec<Vec<Wire>> {
    use Fmi3Type as T;
    match version {
        FmiVersion::Fmi2 => vec![
            vec![Wire::Fmi2Real],
            vec![Wire::Fmi2Integer],
            vec![Wire::Fmi2Boolean],
        ],
        FmiVersion::Fmi3 => [
            &[T::Float32][..],
            &[T::Float64],
            &[T::Int8],
            &[T::UInt8],
            &[T::Int16],
            &[T::UInt16],
            &[T::Int32],
            &[T::UInt32],
            &[T::Int64, T::Enumeration],
            &[T::UInt64],
            &[T::Boolean],
        ]
        .iter()
        .map(|types| types.iter().map(|&t| Wire::Fmi3(t)).collect())
        .collect(),
    }
}

/// The recorded variables' value references and the rows read through them.
struct Recorder {
    refs: Refs,
    result: SimulationResult,
    row: Vec<f64>,
}

impl Recorder {
    fn new(fmu: &Fmu, recorded: &[usize]) -> Recorder {
        let vars: Vec<&Variable> = recorded.iter().map(|&k| &fmu.variables[k]).collect();
        let mut names = Vec::new();
        let mut types = Vec::new();
        for v in &vars {
            for name in v.column_names() {
                names.push(name);
                types.push(v.ty);
            }
        }
        let width = names.len();
        Recorder {
            refs: Refs::new(vars.iter().copied()),
            result: SimulationResult::new(names, types),
            row: Vec::with_capacity(1 + width),
        }
    }

    fn sample(
        &mut self,
        instance: &mut (impl Common + ?Sized),
        time: f64,
    ) -> Result<(), CallError> {
        self.refs.get(instance)?;
        let row = &mut self.row;
        row.clear();
        row.push(time);
        row.extend_from_slice(&self.refs.values);
        self.result.push_row(row);
        Ok(())
    }
}
