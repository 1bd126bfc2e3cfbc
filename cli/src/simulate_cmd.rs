//! `quadload simulate X.fmu`: one FMI 2.0 FMU run by the project's own master
//! (`quadload-master`), with options named and behaving like fmpy's `simulate`: as
//! Co-Simulation when it has that interface, else (or with `--interface me`) as Model
//! Exchange, integrated by the master (Dormand-Prince 5(4) with event location; tolerance
//! `--relative-tolerance`, else the DefaultExperiment's, else 1e-5 as fmpy); and
//! `quadload simulate X.ssp` (or an extracted `X.ssd`): a system of FMUs described by SSP 1.0,
//! stepped with a fixed communication step, Jacobi as fmpy's `simulate_ssp` (default) or
//! Gauss-Seidel (`--gauss-seidel`), results named `component.connector`.
//!
//! Bad input (missing FMU, corrupt archive, not FMI 2.0 Co-Simulation, unknown start or output
//! variable, input table with unknown columns or unsorted time) is reported before the FMU is
//! instantiated. An FMU returning fmi2Discard ends the run at its last successful time (exit
//! 0); fmi2Error ends it with an error naming the call and the time, and the rows recorded so
//! far are still written to `--output`.

use std::io::{IsTerminal, Write};
use std::path::PathBuf;

use quadload_master::single::{parse_start_value, simulate_with_progress, SimulateOptions};
use quadload_master::system::{Stepping, System, SystemOptions};
use quadload_master::{InputTable, Interface, MasterError, SimulationResult, StopReason};

use crate::error::CliError;

/// Arguments of `quadload simulate`.
#[derive(clap::Args, Debug, Clone)]
pub struct SimulateArgs {
    /// The FMU (FMI 2.0 Co-Simulation) to simulate, or an SSP system (.ssp, or .ssd next to
    /// its files).
    pub fmu: PathBuf,
    /// Start time (default: the FMU's DefaultExperiment, else 0).
    #[arg(long, allow_negative_numbers = true)]
    pub start_time: Option<f64>,
    /// Stop time (default: the FMU's DefaultExperiment, else start + 1).
    #[arg(long, allow_negative_numbers = true)]
    pub stop_time: Option<f64>,
    /// Communication step = output interval (default: DefaultExperiment stepSize, else chosen
    /// as fmpy does).
    #[arg(long, alias = "output-interval")]
    pub step: Option<f64>,
    /// Relative tolerance given to fmi2SetupExperiment (default: DefaultExperiment).
    #[arg(long)]
    pub relative_tolerance: Option<f64>,
    /// Start value NAME=VALUE (repeatable), converted to the variable's type.
    #[arg(long = "start", value_name = "NAME=VALUE")]
    pub start_values: Vec<String>,
    /// Input table (CSV: time, then one column per input; a repeated time is a step).
    #[arg(long)]
    pub input: Option<PathBuf>,
    /// Result file (CSV with a header `time,<names>`).
    #[arg(long, default_value = "result.csv")]
    pub output: PathBuf,
    /// Variables to record, comma-separated (default: all outputs).
    #[arg(long, value_delimiter = ',')]
    pub output_variables: Option<Vec<String>>,
    /// Switch on the FMU's debug logging (loggingOn of fmi2Instantiate).
    #[arg(long)]
    pub debug_logging: bool,
    /// Systems only: step the components one after the other in connection order
    /// (Gauss-Seidel) instead of all from the same inputs (Jacobi, as fmpy's simulate_ssp).
    #[arg(long)]
    pub gauss_seidel: bool,
    /// No progress bar even on a terminal.
    #[arg(long, short)]
    pub quiet: bool,
    /// The interface: `cs` (Co-Simulation) or `me` (Model Exchange, integrated by the
    /// master). Default: Co-Simulation when the FMU has it, else Model Exchange.
    #[arg(long, value_parser = ["cs", "me"])]
    pub interface: Option<String>,
}

fn is_system(path: &std::path::Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("ssp") || e.eq_ignore_ascii_case("ssd"))
}

/// Runs `quadload simulate`.
pub fn run(args: &SimulateArgs) -> Result<(), CliError> {
    if is_system(&args.fmu) {
        return run_system(args);
    }
    if args.gauss_seidel {
        return Err(CliError::NotApplicable {
            option: "--gauss-seidel",
            reason: "applies to systems (.ssp, .ssd) only",
        });
    }
    let start_values = args
        .start_values
        .iter()
        .map(|s| parse_start_value(s))
        .collect::<Result<Vec<_>, _>>()?;
    let input = match &args.input {
        Some(path) => Some(InputTable::read_csv(path)?),
        None => None,
    };
    let options = SimulateOptions {
        start_time: args.start_time,
        stop_time: args.stop_time,
        output_interval: args.step,
        relative_tolerance: args.relative_tolerance,
        start_values,
        input,
        output_variables: args.output_variables.clone(),
        debug_logging: args.debug_logging,
        instance_name: None,
        stream_to: Some(args.output.clone()),
        interface: match args.interface.as_deref() {
            Some("me") => Some(Interface::ModelExchange),
            Some(_) => Some(Interface::CoSimulation),
            None => None,
        },
    };
    let show_progress = !args.quiet && std::io::stderr().is_terminal();
    let mut bar = ProgressBar::default();
    let mut progress = |t: f64, stop: f64| {
        if show_progress {
            bar.update(t, stop);
        }
    };
    let outcome = simulate_with_progress(&args.fmu, &options, &mut progress);
    if show_progress {
        bar.finish();
    }
    finish(outcome, &args.output)
}

/// `quadload simulate X.ssp`: a system of FMUs.
fn run_system(args: &SimulateArgs) -> Result<(), CliError> {
    for (given, option) in [
        (!args.start_values.is_empty(), "--start"),
        (args.input.is_some(), "--input"),
        (args.output_variables.is_some(), "--output-variables"),
        (args.relative_tolerance.is_some(), "--relative-tolerance"),
        (args.interface.is_some(), "--interface"),
    ] {
        if given {
            return Err(CliError::NotApplicable {
                option,
                reason: "is not supported for systems (.ssp, .ssd): set parameter values in \
                         the SSD's ParameterBindings; every connector is recorded",
            });
        }
    }
    let system = System::open(&args.fmu)?;
    let options = SystemOptions {
        start_time: args.start_time,
        stop_time: args.stop_time,
        step: args.step,
        stepping: if args.gauss_seidel {
            Stepping::GaussSeidel
        } else {
            Stepping::Jacobi
        },
        debug_logging: args.debug_logging,
        stream_to: Some(args.output.clone()),
    };
    let show_progress = !args.quiet && std::io::stderr().is_terminal();
    let mut bar = ProgressBar::default();
    let mut progress = |t: f64, stop: f64| {
        if show_progress {
            bar.update(t, stop);
        }
    };
    let outcome = system.simulate(&options, &mut progress);
    if show_progress {
        bar.finish();
    }
    finish(outcome, &args.output)
}

fn finish(
    outcome: Result<SimulationResult, MasterError>,
    output: &std::path::Path,
) -> Result<(), CliError> {
    match outcome {
        Ok(result) => {
            for w in &result.warnings {
                eprintln!("quadload: warning: {w}");
            }
            if result.streamed_to().is_none() {
                result.write_csv(output)?;
            }
            if let StopReason::Discarded {
                last_successful_time,
            } = result.stop_reason
            {
                eprintln!(
                    "quadload: the FMU returned fmi2Discard: the run ended at its last \
                     successful time t = {last_successful_time}"
                );
            }
            Ok(())
        }
        Err(e) => Err(with_partial(e, output)),
    }
}

/// The error of a failed run; the rows recorded before the failure go to `output`.
fn with_partial(error: MasterError, output: &std::path::Path) -> CliError {
    let partial = match error.partial_result() {
        Some(partial) if partial.streamed_to().is_some() => format!(
            "the {} rows recorded before are in {}",
            partial.len(),
            output.display()
        ),
        Some(partial) => match partial.write_csv(output) {
            Ok(()) => format!(
                "the {} rows recorded before are in {}",
                partial.len(),
                output.display()
            ),
            Err(w) => format!("and the partial results could not be written: {w}"),
        },
        None => return CliError::Master(error),
    };
    CliError::RunFailed { error, partial }
}

/// A one-line progress bar on stderr (used only when stderr is a terminal): the fraction of
/// the simulated interval done, the simulated time, and the wall time left estimated from
/// the rate so far.
#[derive(Default)]
struct ProgressBar {
    shown: Option<usize>,
    /// The first simulated time reported, and when.
    began: Option<(f64, std::time::Instant)>,
}

impl ProgressBar {
    const WIDTH: usize = 40;

    fn update(&mut self, t: f64, stop: f64) {
        let (t0, wall0) = *self.began.get_or_insert((t, std::time::Instant::now()));
        let frac = if stop > t0 {
            ((t - t0) / (stop - t0)).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let permille = (frac * 1000.0) as usize;
        if self.shown == Some(permille) {
            return;
        }
        self.shown = Some(permille);
        let elapsed = wall0.elapsed().as_secs_f64();
        let left = if frac > 0.0 && elapsed > 0.5 {
            format_duration(elapsed * (1.0 - frac) / frac)
        } else {
            "?".into()
        };
        let filled = (frac * Self::WIDTH as f64) as usize;
        let mut err = std::io::stderr().lock();
        let _ = write!(
            err,
            "\r[{}{}] {:5.1}%  t = {t:.6}  {left} left\x1b[K",
            "#".repeat(filled),
            " ".repeat(Self::WIDTH - filled),
            frac * 100.0
        );
        let _ = err.flush();
    }

    fn finish(&mut self) {
        if self.shown.is_some() {
            eprintln!();
        }
    }
}

/// `1 h 02 min`, `3 min 05 s`, `12 s`.
fn format_duration(seconds: f64) -> String {
    let s = seconds.max(0.0).round() as u64;
    match (s / 3600, (s % 3600) / 60, s % 60) {
        (0, 0, sec) => format!("{sec} s"),
        (0, min, sec) => format!("{min} min {sec:02} s"),
        (h, min, _) => format!("{h} h {min:02} min"),
    }
}
