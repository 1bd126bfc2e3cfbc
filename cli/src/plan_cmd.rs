//! `quadload plan SCENARIO.toml --out DIR`.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use quadload_experiment::planning::ScenarioFile;
use quadload_planner::ipopt::OptionValue;
use quadload_planner::nlp::BodyKind;
use quadload_planner::plan::{PlanOptions, DEFAULT_STARTS, DEFAULT_TIME_BUDGET};
use quadload_planner::robust::Envelope;
use quadload_planner::scenario::{AnyScenario, MarginField};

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
    /// Keep every body this much farther from every obstacle than d_min (m; at and between
    /// knots). Replaces the scenario's [margins] or [envelope].
    #[arg(
        long,
        value_name = "M",
        conflicts_with = "envelope",
        allow_negative_numbers = true
    )]
    pub clearance_margin: Option<f64>,
    /// One body's own clearance margin, BODY=M (quadrotor, load, link; repeatable), over
    /// --clearance-margin for that body.
    #[arg(long, value_name = "BODY=M", conflicts_with = "envelope")]
    pub body_margin: Vec<String>,
    /// Keep the cable tension this much above T_min (N). Replaces the scenario's [margins]
    /// or [envelope].
    #[arg(
        long,
        value_name = "T",
        conflicts_with = "envelope",
        allow_negative_numbers = true
    )]
    pub tension_margin: Option<f64>,
    /// Pick both margins by the rule (quadload_planner::robust, scenarios/README.md) from a
    /// disturbance envelope: gust=N (peak on the load), noise=LEVEL, and optionally
    /// duration=S (the gust's, default 0.5) and sigma_position=M (at noise level 1, default
    /// 0.01). Replaces the scenario's [margins] or [envelope].
    #[arg(long, value_name = "gust=N,noise=L")]
    pub envelope: Option<String>,
    /// Multiply the envelope rule's margins by this factor (the Pareto figure's 0.5, 1,
    /// 1.5; default 1).
    #[arg(
        long,
        value_name = "F",
        requires = "envelope",
        allow_negative_numbers = true
    )]
    pub margin_scale: Option<f64>,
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

/// `--clearance-margin`, `--tension-margin` and `--envelope` over the scenario's margins
/// (an option not given keeps the file's value of that margin); each refusal names the
/// option, the value and what was expected.
fn apply_margins(file: &mut ScenarioFile, args: &PlanArgs) -> Result<(), CliError> {
    let (margins, envelope) = if let Some(text) = &args.envelope {
        let envelope = Envelope::parse(text).map_err(|why| {
            CliError::bad_option("--envelope", text, &format!("is refused: {why}"))
        })?;
        let pendulum = file.scenario.pendulum().ok_or_else(|| {
            CliError::bad_option(
                "--envelope",
                text,
                "is for the quadrotor with a load (the rule sizes the load's swing); give \
                 --clearance-margin instead",
            )
        })?;
        let scale = args.margin_scale.unwrap_or(1.0);
        if !(scale.is_finite() && scale >= 0.0) {
            return Err(CliError::bad_option(
                "--margin-scale",
                scale,
                "is not a finite number >= 0",
            ));
        }
        (
            envelope.margins(pendulum).margins.scaled(scale),
            Some(envelope),
        )
    } else if args.clearance_margin.is_some()
        || args.tension_margin.is_some()
        || !args.body_margin.is_empty()
    {
        let mut margins = file.scenario.margins();
        if let Some(clearance) = args.clearance_margin {
            margins.clearance = clearance;
        }
        if let Some(tension) = args.tension_margin {
            margins.tension = tension;
        }
        for item in &args.body_margin {
            let parsed = item.split_once('=').and_then(|(name, value)| {
                Some((
                    BodyKind::from_name(name.trim())?,
                    value.trim().parse::<f64>().ok()?,
                ))
            });
            let Some((body, value)) = parsed else {
                return Err(CliError::bad_option(
                    "--body-margin",
                    item,
                    "is not BODY=M with BODY quadrotor, load or link and M a number of metres",
                ));
            };
            margins.set_body(body, value);
        }
        (margins, None)
    } else {
        return Ok(());
    };
    file.scenario
        .set_margins(margins, envelope)
        .map_err(|problem| {
            let option = match (&args.envelope, problem.field) {
                (Some(_), _) => "--envelope",
                (None, MarginField::Tension) => "--tension-margin",
                (None, MarginField::Clearance(None)) => "--clearance-margin",
                (None, MarginField::Clearance(Some(_))) => "--body-margin",
            };
            let shown = match (&args.envelope, problem.field) {
                (Some(text), _) => format!("{text} (its rule's margin {})", problem.value),
                (None, MarginField::Clearance(Some(body))) => {
                    format!("{}={}", body.name(), problem.value)
                }
                _ => problem.value.to_string(),
            };
            CliError::bad_option(option, shown, &format!("is not {}", problem.expected))
        })
}

/// Runs `quadload plan` on a scenario of any vehicle (`vehicle.kind`): plans, verifies,
/// writes; a plan that is not accepted is an error (after plan.json, and with
/// `--keep-partial` the trajectory, are written). Planning stops after [`time_budget`].
pub fn run(args: &PlanArgs) -> Result<(), CliError> {
    // The budget counts from here: reading a map of thousands of obstacles is part of the
    // wait for an answer.
    let started = Instant::now();
    let mut file = ScenarioFile::read(&args.scenario)?;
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
    apply_margins(&mut file, args)?;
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
