//! `quadload plan SCENARIO.toml --out DIR`.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use quadload_experiment::planning::ScenarioFile;
use quadload_planner::ipopt::OptionValue;
use quadload_planner::plan::{PlanOptions, DEFAULT_STARTS, DEFAULT_TIME_BUDGET};
use quadload_planner::scenario::AnyScenario;

use crate::error::CliError;

/// Arguments of `quadload plan`.
#[derive(clap::Args, Debug, Clone)]
pub struct PlanArgs {
    /// Scenario file (TOML), e.g. scenarios/window.toml.
    pub scenario: PathBuf,
    /// Folder for reference.csv, reference.txt (CombiTimeTable), corridor.csv (separating
    /// lines between bodies and nearby obstacles at the knots) and plan.json.
    #[arg(long, default_value = "out/plan")]
    pub out: PathBuf,
    /// When the plan is not accepted, still write the trajectory as reference.partial.csv
    /// (no corridor.csv: only accepted plans get one).
    #[arg(long)]
    pub keep_partial: bool,
    /// No progress lines.
    #[arg(long, short)]
    pub quiet: bool,
    /// Write IPOPT's full log (print level 5) to this file.
    #[arg(long)]
    pub ipopt_log: Option<PathBuf>,
    /// IPOPT's console print level (0 quiet .. 12).
    #[arg(long)]
    pub print_level: Option<i32>,
    /// Impose collision constraints at knots only (not also between knots, at 1/3 and 2/3 of
    /// every interval).
    #[arg(long)]
    pub no_midpoints: bool,
    /// Extra IPOPT option NAME=VALUE (repeatable).
    #[arg(long = "ipopt", value_name = "NAME=VALUE")]
    pub ipopt_options: Vec<String>,
    /// Also write the NLP (layout, bounds, warm start) as JSON (used by bench/casadi_window.py).
    #[arg(long)]
    pub export_nlp: Option<PathBuf>,
    /// Warm starts (routes) to solve at most; the best accepted plan is written.
    #[arg(long, default_value_t = DEFAULT_STARTS)]
    pub starts: usize,
    /// Starts solved at the same time, each in its own process (1: one after another).
    #[arg(long, default_value_t = 2)]
    pub workers: usize,
    /// A start still solving after this many seconds is stopped and reported failed.
    #[arg(long, default_value_t = 300.0)]
    pub start_timeout: f64,
    /// The program that solves one start (`PROGRAM plan-worker`); `quadload` sets it to
    /// itself. `None`: starts are solved in this process, one after another.
    #[arg(skip)]
    pub worker_program: Option<PathBuf>,
}

/// `quadload plan-worker`: one start from stdin to stdout (see `quadload_planner::worker`).
pub fn run_worker() -> Result<(), CliError> {
    let stdin = std::io::stdin();
    let stdout = std::io::stdout();
    quadload_planner::worker::run_worker(stdin.lock(), stdout.lock())
        .map_err(|e| CliError::plan("plan-worker", e))
}

fn parse_option(text: &str) -> Result<(String, OptionValue), CliError> {
    let (name, value) = text
        .split_once('=')
        .ok_or_else(|| CliError::IpoptOption(text.to_string()))?;
    let value = if let Ok(i) = value.parse::<i64>() {
        OptionValue::Int(i)
    } else if let Ok(x) = value.parse::<f64>() {
        OptionValue::Num(x)
    } else {
        OptionValue::Str(value.to_string())
    };
    Ok((name.to_string(), value))
}

/// The environment variable that sets `quadload plan`'s time budget in seconds (0: none;
/// default [`DEFAULT_TIME_BUDGET`]).
pub const TIME_BUDGET_VARIABLE: &str = "QUADLOAD_PLAN_BUDGET";

/// The time budget of `quadload plan`: [`TIME_BUDGET_VARIABLE`] if set, else
/// [`DEFAULT_TIME_BUDGET`].
pub fn time_budget() -> Result<Option<Duration>, CliError> {
    match std::env::var(TIME_BUDGET_VARIABLE) {
        Err(_) => Ok(Some(DEFAULT_TIME_BUDGET)),
        Ok(text) => match text.trim().parse::<f64>() {
            Ok(0.0) => Ok(None),
            Ok(seconds) if seconds.is_finite() && seconds > 0.0 => {
                Ok(Some(Duration::from_secs_f64(seconds)))
            }
            _ => Err(CliError::bad_option(
                TIME_BUDGET_VARIABLE,
                text,
                "is not a number of seconds >= 0 (0: no limit)",
            )),
        },
    }
}

/// Runs `quadload plan` on a scenario of any vehicle (`vehicle.kind`): plans, verifies,
/// writes; a plan that is not accepted is an error (after plan.json, and with
/// `--keep-partial` the trajectory, are written). Planning stops after [`time_budget`].
pub fn run(args: &PlanArgs) -> Result<(), CliError> {
    // The budget counts from here: reading a map of thousands of obstacles is part of the
    // wait for an answer.
    let started = Instant::now();
    let file = ScenarioFile::read(&args.scenario)?;
    if args.starts == 0 {
        return Err(CliError::bad_option("--starts", "0", "is not >= 1"));
    }
    if args.workers == 0 {
        return Err(CliError::bad_option("--workers", "0", "is not >= 1"));
    }
    if !(args.start_timeout.is_finite() && args.start_timeout > 0.0) {
        return Err(CliError::bad_option(
            "--start-timeout",
            args.start_timeout.to_string(),
            "is not a number of seconds > 0",
        ));
    }
    let mut options = PlanOptions {
        midpoints: !args.no_midpoints,
        progress_every: if args.quiet { 0 } else { 10 },
        report_starts: !args.quiet,
        starts: args.starts,
        workers: args.workers,
        start_timeout: Duration::from_secs_f64(args.start_timeout),
        time_budget: time_budget()?.map(|budget| budget.saturating_sub(started.elapsed())),
        worker: args
            .worker_program
            .as_deref()
            .filter(|_| args.workers > 1)
            .map(|program| file.worker(program)),
        ..PlanOptions::default()
    };
    if let Some(level) = args.print_level {
        options.ipopt.print_level = level;
    }
    if let Some(log) = &args.ipopt_log {
        options.ipopt = options.ipopt.clone().with_output_file(log, 5);
    }
    for option in &args.ipopt_options {
        let (name, value) = parse_option(option)?;
        options.ipopt.extra.push((name, value));
    }
    if let Some(path) = &args.export_nlp {
        let AnyScenario::Load(scenario) = &file.scenario else {
            return Err(CliError::bad_option(
                "--export-nlp",
                path.display().to_string(),
                "is only for the quadrotor with a load (vehicle.kind = \"load\")",
            ));
        };
        let nlp = quadload_planner::plan::export_nlp(scenario, &options)
            .map_err(|e| CliError::plan(args.scenario.display(), e))?;
        std::fs::write(path, nlp.to_string()).map_err(|e| CliError::io(path, e))?;
    }
    let quiet = args.quiet;
    let progress = |line: &str| {
        if !quiet {
            eprintln!("plan {line}");
        }
    };
    let planned = file.plan_and_write(&args.out, &options, args.keep_partial, &progress)?;
    let written = &planned.written;
    println!("wrote {}", written.plan_json.display());
    for path in [
        &written.reference,
        &written.combi_table,
        &written.corridor,
        &written.partial,
    ]
    .into_iter()
    .flatten()
    {
        println!("wrote {}", path.display());
    }
    planned.accepted(&args.scenario, args.keep_partial)?;
    Ok(())
}
