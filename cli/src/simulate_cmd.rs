//! `quadload simulate X.fmu`: one FMI 2.0 or 3.0 FMU run by the project's own master
//! (`quadload-master`), with options named and behaving like fmpy's `simulate`: as
//! Co-Simulation when it has that interface, else (or with `--interface me`) as Model
//! Exchange, integrated by the master (Dormand-Prince 5(4) with event location; tolerance
//! `--relative-tolerance`, else the DefaultExperiment's, else 1e-5 as fmpy); and
//! `quadload simulate X.ssp` (or an extracted `X.ssd`): a system of FMUs (FMI 2.0 and 3.0
//! mixed) described by SSP 1.0 or 2.0,
//! stepped with a fixed communication step, Jacobi as fmpy's `simulate_ssp` (default) or
//! Gauss-Seidel (`--gauss-seidel`), results named `component.connector`.
//!
//! Bad input (missing FMU, corrupt archive, an FMI version other than 2.0 and 3.0, unknown
//! start or output variable, input table with unknown columns or unsorted time) is reported
//! before the FMU is instantiated. An FMU returning fmi2Discard ends the run at its last successful time (exit
//! 0); fmi2Error ends it with an error naming the call and the time, and the rows recorded so
//! far are still written to `--output`.
//!
//! Every run says how many communication steps it takes (on stderr, before the FMU is
//! instantiated; `--quiet`: not) and a run of more than `--max-steps` (default
//! [`MAX_STEPS`]) is refused, naming the option; while it runs a progress bar shows on a
//! terminal, and on a pipe or file a line every `--progress-every` seconds (default
//! [`PROGRESS_EVERY`]; a shorter run shows none).

use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::time::{Duration, Instant};

use quadload_master::single::{
    parse_start_value, simulate_checked, CoSimulationMode, SimulateOptions,
};
use quadload_master::system::{Stepping, System, SystemOptions};
use quadload_master::{InputTable, Interface, MasterError, SimulationResult, StopReason};

use crate::error::CliError;

/// Arguments of `quadload simulate`.
#[derive(clap::Args, Debug, Clone)]
pub struct SimulateArgs {
    /// The FMU (FMI 2.0 or 3.0, Co-Simulation or Model Exchange) to simulate, or an SSP
    /// system (.ssp, or .ssd next to its files; SSP 1.0 or 2.0).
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
    /// Refuse a run of more communication steps than this (10^8 of the plant FMU take some
    /// 200 s and a CSV of 8 GB).
    #[arg(long, default_value_t = MAX_STEPS)]
    pub max_steps: u64,
    /// Seconds between progress lines when stderr is no terminal (a run shorter than this
    /// shows none; on a terminal a progress bar shows instead).
    #[arg(
        long,
        default_value_t = PROGRESS_EVERY.as_secs_f64(),
        value_name = "SECONDS",
        allow_negative_numbers = true
    )]
    pub progress_every: f64,
}

/// The default of `--max-steps`.
pub const MAX_STEPS: u64 = 100_000_000;

/// The most steps of a system counted one by one (see [`system_steps`]).
pub const EXACT_COUNT: f64 = 1e8;

/// How often a run whose stderr is no terminal says how far it got (`--progress-every`).
pub const PROGRESS_EVERY: Duration = Duration::from_secs(5);

/// The communication steps of `step` from `start` to `stop`: a whole number within 1e-9 of
/// one counts as that number, a last partial step counts (a float: a run may ask for more
/// than any integer holds).
pub fn communication_steps(start: f64, stop: f64, step: f64) -> f64 {
    let steps = (stop - start) / step;
    let whole = steps.round();
    if (steps - whole).abs() <= 1e-9 * whole.max(1.0) {
        whole
    } else {
        steps.ceil()
    }
}

/// The communication steps of a system's run, which accumulates its time as fmpy's
/// `simulate_ssp` does (`time += step` while `time < stop`: ten steps of 0.1 s fall short of
/// 1 s and take an eleventh), counted the same way up to one past `limit` when they are at
/// most [`EXACT_COUNT`] (a second at most), else estimated.
pub fn system_steps(start: f64, stop: f64, step: f64, limit: u64) -> f64 {
    let estimate = communication_steps(start, stop, step);
    if estimate > limit as f64 + 1.0 || estimate > EXACT_COUNT {
        return estimate;
    }
    let (mut time, mut steps) = (start, 0u64);
    while time < stop && steps <= limit {
        time += step;
        steps += 1;
    }
    steps as f64
}

/// Says how many steps the run takes, or refuses it when they are more than `--max-steps`.
fn count_steps(
    args: &SimulateArgs,
    steps: f64,
    start: f64,
    stop: f64,
    step: f64,
) -> Result<(), String> {
    if steps > args.max_steps as f64 {
        return Err(format!(
            "the run takes {steps:.0} communication steps of {step} s from t = {start} to \
             {stop}, more than --max-steps {}: give a larger --max-steps to run it (or a \
             longer --step, an earlier --stop-time)",
            args.max_steps
        ));
    }
    if !args.quiet {
        eprintln!(
            "simulate: {steps:.0} communication steps of {step} s from t = {start} to {stop}"
        );
    }
    Ok(())
}

/// What a run shows of its progress on stderr.
enum Shown {
    Nothing,
    /// On a terminal: the bar.
    Bar(ProgressBar),
    /// On a pipe or a file: a line every `every`, the first after as long; the first time
    /// reported and when.
    Lines {
        every: Duration,
        began: Option<(f64, Instant)>,
        last: Instant,
        updates: u32,
    },
}

impl Shown {
    fn for_run(args: &SimulateArgs) -> Shown {
        if args.quiet {
            Shown::Nothing
        } else if std::io::stderr().is_terminal() {
            Shown::Bar(ProgressBar::default())
        } else {
            Shown::Lines {
                // Checked by `run`: a number >= 0 (one past any duration: never).
                every: Duration::try_from_secs_f64(args.progress_every).unwrap_or(Duration::MAX),
                began: None,
                last: Instant::now(),
                updates: 0,
            }
        }
    }

    fn update(&mut self, t: f64, stop: f64) {
        match self {
            Shown::Nothing => {}
            Shown::Bar(bar) => bar.update(t, stop),
            Shown::Lines {
                every,
                began,
                last,
                updates,
            } => {
                let (t0, wall0) = *began.get_or_insert((t, Instant::now()));
                // The clock is read every 256th step only: a step can take 2 us.
                *updates = updates.wrapping_add(1);
                if *updates % 256 != 0 || last.elapsed() < *every {
                    return;
                }
                *last = Instant::now();
                let frac = fraction(t0, t, stop);
                let left = time_left(frac, wall0.elapsed().as_secs_f64());
                eprintln!(
                    "simulate: t = {t} of {stop} ({:.1} %), {} so far, {left} left",
                    frac * 100.0,
                    format_duration(wall0.elapsed().as_secs_f64())
                );
            }
        }
    }

    fn finish(&mut self) {
        if let Shown::Bar(bar) = self {
            bar.finish();
        }
    }
}

fn is_system(path: &std::path::Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("ssp") || e.eq_ignore_ascii_case("ssd"))
}

/// Runs `quadload simulate`.
pub fn run(args: &SimulateArgs) -> Result<(), CliError> {
    if args.max_steps == 0 {
        return Err(CliError::bad_option(
            "--max-steps",
            "0",
            "must be at least 1",
        ));
    }
    if !(args.progress_every.is_finite() && args.progress_every >= 0.0) {
        return Err(CliError::bad_option(
            "--progress-every",
            args.progress_every.to_string(),
            "must be a number of seconds >= 0",
        ));
    }
    if is_system(&args.fmu) {
        return run_system(args);
    }
    if args.gauss_seidel {
        return Err(CliError::not_applicable(
            "--gauss-seidel",
            "applies to systems (.ssp, .ssd) only",
        ));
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
    let mut shown = Shown::for_run(args);
    let mut check = |e: &quadload_master::single::Experiment| {
        let steps = communication_steps(e.start, e.stop, e.output_interval);
        count_steps(args, steps, e.start, e.stop, e.output_interval)
    };
    let outcome = simulate_checked(
        &args.fmu,
        &options,
        CoSimulationMode::default(),
        &mut check,
        &mut |t, stop| shown.update(t, stop),
    );
    shown.finish();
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
            return Err(CliError::not_applicable(
                option,
                "is not supported for systems (.ssp, .ssd): set parameter values in the \
                 SSD's ParameterBindings; every connector is recorded",
            ));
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
    let (start, stop, step) = system.experiment(&options)?;
    let steps = system_steps(start, stop, step, args.max_steps);
    count_steps(args, steps, start, stop, step)
        .map_err(quadload_master::MasterError::Experiment)?;
    let mut shown = Shown::for_run(args);
    let outcome = system.simulate(&options, &mut |t, stop| shown.update(t, stop));
    shown.finish();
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
        let frac = fraction(t0, t, stop);
        let permille = (frac * 1000.0) as usize;
        if self.shown == Some(permille) {
            return;
        }
        self.shown = Some(permille);
        let left = time_left(frac, wall0.elapsed().as_secs_f64());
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

/// The fraction of the simulated interval done at `t` from `t0`, the first time reported.
fn fraction(t0: f64, t: f64, stop: f64) -> f64 {
    if stop > t0 {
        ((t - t0) / (stop - t0)).clamp(0.0, 1.0)
    } else {
        1.0
    }
}

/// The wall time left with `frac` done in `elapsed` seconds, at the rate so far (`?` at
/// first).
fn time_left(frac: f64, elapsed: f64) -> String {
    if frac > 0.0 && elapsed > 0.5 {
        format_duration(elapsed * (1.0 - frac) / frac)
    } else {
        "?".into()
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

#[cfg(test)]
mod tests {
    use super::{communication_steps, system_steps};

    #[test]
    fn steps_are_counted_as_each_runner_steps() {
        // A single FMU's grid: whole numbers of steps within 1e-9, a last partial step.
        assert_eq!(communication_steps(0.0, 1.0, 0.1), 10.0);
        assert_eq!(communication_steps(0.0, 1.05, 0.1), 11.0);
        assert_eq!(communication_steps(2.0, 2.0, 0.1), 0.0);
        assert_eq!(communication_steps(0.0, 1e12, 1e-3), 1e15);
        // A system accumulates its time: 0.1 s ten times is below 1 s.
        assert_eq!(system_steps(0.0, 1.0, 0.1, 100), 11.0);
        assert_eq!(system_steps(0.0, 1.0, 0.125, 100), 8.0);
        // Counted no further than one past the limit (the eleventh step of 0.1 s is past a
        // limit of 10, the tenth past 9); far past it, estimated.
        assert_eq!(system_steps(0.0, 1.0, 0.1, 10), 11.0);
        assert_eq!(system_steps(0.0, 1.0, 0.1, 9), 10.0);
        assert_eq!(system_steps(0.0, 1.0, 0.125, 5), 8.0);
        assert_eq!(system_steps(0.0, 1e12, 1e-3, 100), 1e15);
        assert_eq!(system_steps(0.0, 1e12, 1e-3, u64::MAX), 1e15);
    }
}
