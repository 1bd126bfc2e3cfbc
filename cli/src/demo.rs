//! `quadload demo [--out DIR] [--scenario NAME]`: the paper's experiments end to end.
//!
//! Per scenario (window, inverted_pendulum, triangles): plan (OBCA + IPOPT), write the
//! reference into `DIR/NAME/plan`; package the FMUs once into `DIR/fmus` and the closed-loop
//! `.ssp` packages per scenario and experiment into `DIR/NAME/ssp/EXPERIMENT`; fly each with
//! the project's master (Gauss-Seidel, controller first, 10 ms, until 2 s after the plan's
//! final time) with LQR and with MPC, for three experiments: `nominal` (the plan's input limits),
//! `tight` (`F_max` = 0.85 x the reference's peak rotor thrust, rounded to 0.01 N) and `heavy`
//! (the plant's load 10% heavier than the controllers' model). Every run is written as CSV
//! (`DIR/NAME/runs/EXPERIMENT_CONTROLLER.csv`, the master's columns) next to a JSON of its
//! inputs; metrics, figures (`DIR/NAME/figures/*.png`) and `DIR/report.md`,
//! `DIR/report.html`, `DIR/report.json` follow. With the window scenario, the paper's
//! progression ([`progression`]) follows: the plain quadrotor as a point and as a box, and the
//! quadrotor with the load, on the window, planned and flown by one generic pipeline into
//! `DIR/progression`.
//!
//! Row convention (the master's): row `k` at time `t_k` holds the plant's state at `t_k` and
//! the controller's outputs of the sample before, computed at `t_{k-1}` (`y_L_ref(t_{k-1})`,
//! the command held over `[t_{k-1}, t_k)`); row 0 is the initial state, its controller outputs
//! from initialization (no step applied that command). The load-position error at `t_k` pairs
//! row `k`'s plant state with row `k + 1`'s reference ([`load_errors`]).

pub mod experiments;
pub mod figures;
pub mod progression;
pub mod report;

use std::path::{Path, PathBuf};
use std::time::Instant;

use quadload_master::{Stepping, System, SystemOptions};
use quadload_physics::Link;
use quadload_planner::output::write_plan;
use quadload_planner::plan::{plan, PlanOptions, PlanSummary};
use quadload_planner::scenario::Scenario;
use serde_json::json;

use crate::closed_loop::{ClosedLoop, Controller, ReferenceTable, Variant, QP_SOLVE_TIME};

use crate::error::CliError;
pub use crate::metrics::{
    column, flown_states, load_errors, metrics, rms, Flight, Metrics, LIMIT_TOL,
};
use crate::package;
pub use experiments::{
    experiments, tight_limit, ExperimentKind, ExperimentSpec, HEAVY_FACTOR, TIGHT_SHARE,
};

/// The scenarios of the paper, in order.
pub const SCENARIOS: [&str; 3] = ["window", "inverted_pendulum", "triangles"];
/// Communication step of every run (s).
pub const STEP: f64 = 0.01;

/// Arguments of `quadload demo`.
#[derive(clap::Args, Debug, Clone)]
pub struct DemoArgs {
    /// Folder for everything the demo writes (created if missing).
    #[arg(long, default_value = "out/demo")]
    pub out: PathBuf,
    /// Only this scenario (window, inverted_pendulum or triangles; default: all three).
    #[arg(long)]
    pub scenario: Option<String>,
    /// Folder holding the scenario files NAME.toml.
    #[arg(long, default_value = "scenarios")]
    pub scenarios_dir: PathBuf,
    /// Folder holding the compiled FMU libraries (default: next to this executable).
    #[arg(long)]
    pub lib_dir: Option<PathBuf>,
    /// Do not draw the animated GIFs of the flights.
    #[arg(long)]
    pub no_gif: bool,
    /// The program that solves one start of a plan (`PROGRAM plan-worker`); `quadload` sets
    /// it to itself. `None`: starts are solved in this process, one after another.
    #[arg(skip)]
    pub worker_program: Option<PathBuf>,
}

/// One closed-loop run.
#[derive(Clone, Debug, serde::Serialize)]
pub struct RunResult {
    pub controller: Controller,
    /// The paper's controller or ours.
    pub variant: Variant,
    pub csv: PathBuf,
    pub inputs: PathBuf,
    pub metrics: Metrics,
    pub wall_seconds: f64,
}

/// The plan our controllers fly under the tight limits: planned again with them.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Replan {
    pub f_max: f64,
    /// IPOPT's status.
    pub status: String,
    /// Final times of the re-planned and of the nominal plan (s).
    pub final_time: f64,
    pub nominal_final_time: f64,
    pub reference: PathBuf,
}

/// One experiment (limits and masses), flown with both controllers, the paper's and ours.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Experiment {
    /// For the tight experiment: the plan ours flies, planned again for the tight limits
    /// (`None`: ours flies the nominal plan, as the paper's controllers do).
    pub replanned: Option<Replan>,
    pub name: String,
    pub title: String,
    pub f_min: f64,
    pub f_max: f64,
    pub plant_m_l: f64,
    pub model_m_l: f64,
    pub runs: Vec<RunResult>,
}

/// One scenario: its plan and its experiments.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ScenarioResult {
    pub name: String,
    pub rigid_rod: bool,
    pub plan: PlanSummary,
    /// Why the plan was not accepted as a reference (no experiments then).
    pub rejected: Option<String>,
    pub peak_thrust: f64,
    pub experiments: Vec<Experiment>,
    /// Figures, relative to the demo's folder.
    pub figures: Vec<(String, PathBuf)>,
}

/// Everything the demo did.
#[derive(Clone, Debug, serde::Serialize)]
pub struct DemoReport {
    pub out: PathBuf,
    pub scenarios: Vec<ScenarioResult>,
    /// The paper's progression on the window scenario (when the window is run).
    pub progression: Option<progression::Progression>,
    pub report_md: PathBuf,
    pub report_html: PathBuf,
    pub wall_seconds: f64,
}

fn stage(what: &str, t0: Instant) {
    eprintln!("demo: {what} ({:.2} s)", t0.elapsed().as_secs_f64());
}

fn write_json(path: &Path, value: &serde_json::Value) -> Result<(), CliError> {
    let text = serde_json::to_string_pretty(value).map_err(|e| CliError::io(path, e))?;
    std::fs::write(path, text).map_err(|e| CliError::io(path, e))
}

fn mkdir(path: &Path) -> Result<(), CliError> {
    std::fs::create_dir_all(path).map_err(|e| CliError::io(path, e))
}

/// Runs the demo (see the module documentation).
pub fn run(args: &DemoArgs) -> Result<DemoReport, CliError> {
    let t_all = Instant::now();
    let names: Vec<String> = match &args.scenario {
        Some(name) => {
            if !SCENARIOS.contains(&name.as_str()) {
                return Err(CliError::Unknown {
                    what: "scenario",
                    name: name.clone(),
                    expected: format!("one of {}", SCENARIOS.join(", ")),
                });
            }
            vec![name.clone()]
        }
        None => SCENARIOS.iter().map(|s| s.to_string()).collect(),
    };
    mkdir(&args.out)?;
    figures::init_font();

    let t0 = Instant::now();
    let lib_dirs = package::library_search_dirs(args.lib_dir.as_deref());
    let fmu_dir = args.out.join("fmus");
    let fmus = package::write_all(&lib_dirs, &fmu_dir, |_| Vec::new())?;
    stage(
        &format!("packaged {} FMUs into {}", fmus.len(), fmu_dir.display()),
        t0,
    );

    let mut scenarios = Vec::new();
    for name in &names {
        scenarios.push(run_scenario(args, &lib_dirs, name)?);
    }

    // The paper's progression (point, box, with load) is flown on the window scenario.
    let progression = if names.iter().any(|n| n == "window") {
        Some(progression::run(
            &args.out,
            &args.scenarios_dir,
            &PlanOptions::default(),
            &lib_dirs,
        )?)
    } else {
        None
    };

    let t0 = Instant::now();
    let (report_md, report_html) = report::write(&args.out, &scenarios, progression.as_ref())?;
    let mut out = DemoReport {
        out: args.out.clone(),
        scenarios,
        progression,
        report_md,
        report_html,
        wall_seconds: 0.0,
    };
    out.wall_seconds = t_all.elapsed().as_secs_f64();
    let report_json = args.out.join("report.json");
    let value = serde_json::to_value(&out).map_err(|e| CliError::io(&report_json, e))?;
    write_json(&report_json, &value)?;
    stage("wrote report.md, report.html, report.json", t0);
    out.wall_seconds = t_all.elapsed().as_secs_f64();
    Ok(out)
}

/// Flies `closed_loop` under the project's master as every flight of the demo flies:
/// packaged into `ssp_dir`, Gauss-Seidel (controller first), [`STEP`], from the reference's
/// start until [`crate::closed_loop::AFTER_REFERENCE`] after its end; the master's columns
/// go to `csv`. Returns the run and the package's path.
pub fn fly_closed_loop<const NX: usize, const NU: usize>(
    closed_loop: &ClosedLoop<NX, NU>,
    ssp_dir: &Path,
    csv: &Path,
    lib_dirs: &[PathBuf],
) -> Result<(quadload_master::SimulationResult, PathBuf), CliError> {
    let reference = &closed_loop.reference.reference;
    let stop = reference.end_time() + crate::closed_loop::AFTER_REFERENCE;
    let ssp = closed_loop.write_ssp(ssp_dir, lib_dirs)?;
    let simulation_error = |e: quadload_master::MasterError| CliError::Simulation {
        path: ssp.clone(),
        message: e.to_string(),
    };
    let system = System::open(&ssp).map_err(simulation_error)?;
    let result = system
        .simulate(
            &SystemOptions {
                start_time: Some(reference.start_time()),
                stop_time: Some(stop),
                step: Some(STEP),
                stepping: Stepping::GaussSeidel,
                debug_logging: false,
                stream_to: None,
            },
            &mut |_, _| {},
        )
        .map_err(simulation_error)?;
    let file = std::fs::File::create(csv).map_err(|e| CliError::io(csv, e))?;
    result
        .write_csv_to(std::io::BufWriter::new(file))
        .map_err(|e| CliError::io(csv, e))?;
    Ok((result, ssp))
}

/// Flies one closed loop under the project's master and writes its CSV and inputs JSON.
fn fly(
    scenario: &Scenario,
    closed_loop: &ClosedLoop,
    experiment: &ExperimentSpec,
    dirs: &ScenarioDirs,
    reference_path: &Path,
    lib_dirs: &[PathBuf],
) -> Result<(RunResult, Flight), CliError> {
    let t0 = Instant::now();
    let reference = &closed_loop.reference.reference;
    let stop = reference.end_time() + crate::closed_loop::AFTER_REFERENCE;
    let exp = experiment.kind.name();
    let controller = closed_loop.controller;
    let variant = closed_loop.variant.unwrap_or(Variant::Ours);
    let run_name = format!("{exp}_{controller}_{variant}");
    let csv = dirs.runs.join(format!("{run_name}.csv"));
    let (result, ssp) = fly_closed_loop(
        closed_loop,
        &dirs.root.join("ssp").join(exp).join(variant.name()),
        &csv,
        lib_dirs,
    )?;
    let inputs = dirs.runs.join(format!("{run_name}.json"));
    write_json(
        &inputs,
        &json!({
            "scenario": scenario.name,
            "experiment": exp,
            "controller": controller,
            "variant": variant,
            "F_min": closed_loop.f_min,
            "F_max": closed_loop.f_max,
            "plant_m_L": closed_loop.plant_m_l,
            "controller_m_L": experiment.model_m_l,
            "rigid_rod": closed_loop.link == Link::RigidRod,
            "step": STEP,
            "stepping": "gauss-seidel (controller first)",
            "start_time": reference.start_time(),
            "stop_time": stop,
            "reference": reference_path,
            "ssp": ssp,
            "csv": csv,
        }),
    )?;
    let m = metrics(
        scenario,
        &result,
        (closed_loop.f_min, closed_loop.f_max),
        STEP,
    )?;
    let wall = t0.elapsed().as_secs_f64();
    stage(
        &format!(
            "{}: {exp} {controller} ({variant}): RMS load error {:.4} m, max {:.4} m, at limit {:.2} s, min clearance {}",
            scenario.name,
            m.rms_load_error,
            m.max_load_error,
            m.time_at_limit,
            m.min_clearance
                .map(|c| format!("{c:.4} m"))
                .unwrap_or_else(|| "-".into())
        ),
        t0,
    );
    Ok((
        RunResult {
            controller,
            variant,
            csv,
            inputs,
            metrics: m,
            wall_seconds: wall,
        },
        Flight {
            controller,
            variant,
            result,
        },
    ))
}

/// Where a scenario's files go.
struct ScenarioDirs {
    root: PathBuf,
    runs: PathBuf,
}

/// A plan the controllers fly: the table (with its corridor) and where its files are.
struct Flown {
    table: ReferenceTable,
    reference_path: PathBuf,
}

/// Reads the corridor `quadload plan` wrote beside an accepted plan into `table`.
fn with_written_corridor(
    table: ReferenceTable,
    written: &quadload_planner::output::Written,
) -> Result<ReferenceTable, CliError> {
    match &written.corridor {
        Some(path) => table.with_corridor_file(path),
        None => Ok(table),
    }
}

/// Plans `scenario` again with the tight limit `f_max` (into `ROOT/plan_tight`); `None`
/// when that plan is not accepted (ours then flies the nominal plan too, and the report says
/// so through the missing re-plan).
fn replan_for_tight_limits(
    scenario: &Scenario,
    options: &PlanOptions,
    dirs: &ScenarioDirs,
    f_max: f64,
    scenario_final_time: f64,
) -> Result<Option<(Flown, Replan)>, CliError> {
    let t0 = Instant::now();
    let mut tight = scenario.clone();
    tight.bounds.f_max = f_max;
    // In this process: the worker processes read the scenario file's own limits.
    let options = PlanOptions {
        worker: None,
        ..options.clone()
    };
    let planned = plan(&tight, &options).map_err(|e| CliError::Plan {
        scenario: format!("{} (F_max = {f_max} N)", scenario.name),
        message: e.to_string(),
    })?;
    let why = planned.summary.rejection(tight.params.link);
    let plan_dir = dirs.root.join("plan_tight");
    let written = write_plan(&plan_dir, &tight, &planned, why.is_none(), false).map_err(|e| {
        CliError::Io {
            path: plan_dir.clone(),
            message: e.to_string(),
        }
    })?;
    stage(
        &format!(
            "{}: planned again for F_max = {f_max} N: {}, final time {:.3} s{}",
            scenario.name,
            planned.summary.status,
            planned.summary.final_time,
            why.as_deref()
                .map(|w| format!(" - REJECTED: {w}"))
                .unwrap_or_default()
        ),
        t0,
    );
    let (None, Some(reference_path)) = (why, written.reference.clone()) else {
        return Ok(None);
    };
    let table = with_written_corridor(
        ReferenceTable::from_reference(planned.reference(), &tight.params),
        &written,
    )?;
    let replan = Replan {
        f_max,
        status: planned.summary.status.clone(),
        final_time: planned.summary.final_time,
        nominal_final_time: scenario_final_time,
        reference: reference_path.clone(),
    };
    Ok(Some((
        Flown {
            table,
            reference_path,
        },
        replan,
    )))
}

fn run_scenario(
    args: &DemoArgs,
    lib_dirs: &[PathBuf],
    name: &str,
) -> Result<ScenarioResult, CliError> {
    let scenario_path = args.scenarios_dir.join(format!("{name}.toml"));
    let (scenario, text) = crate::plan_cmd::load_scenario(&scenario_path)?;
    let root = args.out.join(name);
    let link = scenario.params.link;

    // 1. Plan.
    let t0 = Instant::now();
    let options = PlanOptions {
        worker: args
            .worker_program
            .as_deref()
            .map(|program| crate::plan_cmd::worker_command(program, &text)),
        ..PlanOptions::default()
    };
    let planned = plan(&scenario, &options).map_err(|e| CliError::Plan {
        scenario: name.to_string(),
        message: e.to_string(),
    })?;
    let why = planned.summary.rejection(link);
    let plan_dir = root.join("plan");
    let reference = planned.reference();
    let written = write_plan(&plan_dir, &scenario, &planned, why.is_none(), true).map_err(|e| {
        CliError::Io {
            path: plan_dir.clone(),
            message: e.to_string(),
        }
    })?;
    stage(
        &format!(
            "{name}: planned: {} after {} iterations, IPOPT {:.3} s, final time {:.3} s{}",
            planned.summary.status,
            planned.summary.iterations,
            planned.summary.solve_seconds,
            planned.summary.final_time,
            why.as_deref()
                .map(|w| format!(" - REJECTED: {w}"))
                .unwrap_or_default()
        ),
        t0,
    );
    let fig_dir = root.join("figures");
    mkdir(&fig_dir)?;
    let mut figs = Vec::new();
    let t0 = Instant::now();
    let fig2 = fig_dir.join("fig2_plan.png");
    figures::plan_figure(&fig2, &scenario, &planned.trajectory)?;
    figs.push((
        "Fig. 2: planned trajectory".to_string(),
        PathBuf::from(name).join("figures/fig2_plan.png"),
    ));
    stage(&format!("{name}: drew {}", fig2.display()), t0);

    let reference_path = match (&why, &written.reference) {
        (None, Some(path)) => path.clone(),
        _ => {
            return Ok(ScenarioResult {
                name: name.to_string(),
                rigid_rod: link == Link::RigidRod,
                plan: planned.summary,
                rejected: why.or(Some("no reference written".into())),
                peak_thrust: f64::NAN,
                experiments: Vec::new(),
                figures: figs,
            })
        }
    };
    // The reference goes to the controller FMUs from memory, as the same text as the file.
    let table = with_written_corridor(
        ReferenceTable::from_reference(reference, &scenario.params),
        &written,
    )?;
    let peak = table
        .reference
        .inputs
        .iter()
        .flat_map(|u| [u[0], u[1]])
        .fold(f64::MIN, f64::max);
    let dirs = ScenarioDirs {
        runs: root.join("runs"),
        root,
    };
    mkdir(&dirs.runs)?;
    let nominal = Flown {
        table: table.clone(),
        reference_path,
    };
    // Ours flies the tight experiment on a plan made for the tight limits.
    let tight = replan_for_tight_limits(
        &scenario,
        &options,
        &dirs,
        tight_limit(peak),
        planned.summary.final_time,
    )?;
    let mut experiment_results = Vec::new();
    let mut flights: Vec<(ExperimentKind, Vec<Flight>)> = Vec::new();
    for spec in experiments(&scenario, peak) {
        let mut runs = Vec::new();
        let mut flown = Vec::new();
        for variant in Variant::ALL {
            let flown_plan = match (&tight, spec.kind, variant) {
                (Some((flown, _)), ExperimentKind::Tight, Variant::Ours) => flown,
                _ => &nominal,
            };
            for controller in Controller::ALL {
                let closed_loop = ClosedLoop {
                    plant_m_l: Some(spec.plant_m_l),
                    f_min: spec.f_min,
                    f_max: spec.f_max,
                    link,
                    extra_outputs: match controller {
                        Controller::Mpc => vec![QP_SOLVE_TIME.to_string()],
                        Controller::Lqr => Vec::new(),
                    },
                    variant: Some(variant),
                    ..ClosedLoop::new(controller, flown_plan.table.clone())
                };
                let (run, flight) = fly(
                    &scenario,
                    &closed_loop,
                    &spec,
                    &dirs,
                    &flown_plan.reference_path,
                    lib_dirs,
                )?;
                runs.push(run);
                flown.push(flight);
            }
        }
        experiment_results.push(Experiment {
            replanned: match (&tight, spec.kind) {
                (Some((_, replan)), ExperimentKind::Tight) => Some(replan.clone()),
                _ => None,
            },
            name: spec.kind.name().to_string(),
            title: spec.title.clone(),
            f_min: spec.f_min,
            f_max: spec.f_max,
            plant_m_l: spec.plant_m_l,
            model_m_l: spec.model_m_l,
            runs,
        });
        flights.push((spec.kind, flown));
    }
    let flights_of = |kind: ExperimentKind, variant: Variant| -> Vec<&Flight> {
        flights
            .iter()
            .filter(|(k, _)| *k == kind)
            .flat_map(|(_, f)| f.iter().filter(|f| f.variant == variant))
            .collect()
    };

    // Figures of the flights: the paper's controllers, then ours.
    let t0 = Instant::now();
    let reference = &table.reference;
    let f_tight = tight_limit(peak);
    let bounds = &scenario.bounds;
    let m_l = scenario.params.m_l;
    let rel = |f: &str| PathBuf::from(name).join("figures").join(f);
    for variant in Variant::ALL {
        let (suffix, whose) = match variant {
            Variant::Paper => ("", "the paper's controllers"),
            Variant::Ours => ("_ours", "our controllers"),
        };
        let file = format!("fig3_load_tight{suffix}.png");
        let tight_reference = match (&tight, variant) {
            (Some((flown, _)), Variant::Ours) => &flown.table.reference,
            _ => reference,
        };
        figures::load_paths(
            &fig_dir.join(&file),
            &scenario,
            tight_reference,
            &flights_of(ExperimentKind::Tight, variant),
            f_tight,
        )?;
        figs.push((
            format!("Fig. 3: load path under tight limits (F_max = {f_tight:.2} N), {whose}"),
            rel(&file),
        ));
        let file = format!("fig4_thrust_tight{suffix}.png");
        figures::thrusts(
            &fig_dir.join(&file),
            name,
            &flights_of(ExperimentKind::Tight, variant),
            bounds.f_min,
            f_tight,
        )?;
        figs.push((
            format!("Fig. 4: rotor thrusts under tight limits (F_max = {f_tight:.2} N), {whose}"),
            rel(&file),
        ));
        let file = format!("fig5_error_heavy{suffix}.png");
        figures::errors(
            &fig_dir.join(&file),
            name,
            &flights_of(ExperimentKind::Heavy, variant),
            HEAVY_FACTOR * m_l,
            m_l,
        )?;
        figs.push((
            format!("Fig. 5: load tracking error with the heavier load, {whose}"),
            rel(&file),
        ));
    }
    stage(
        &format!("{name}: drew Fig. 3-5 into {}", fig_dir.display()),
        t0,
    );
    if !args.no_gif {
        let t0 = Instant::now();
        for (kind, flown) in &flights {
            for flight in flown {
                let exp = kind.name();
                let file = format!("flight_{exp}_{}_{}.gif", flight.controller, flight.variant);
                let flown_reference = match (&tight, *kind, flight.variant) {
                    (Some((plan, _)), ExperimentKind::Tight, Variant::Ours) => {
                        &plan.table.reference
                    }
                    _ => reference,
                };
                figures::animation(
                    &fig_dir.join(&file),
                    &scenario,
                    flown_reference,
                    &flight.result,
                    flight.controller,
                    exp,
                )?;
                figs.push((
                    format!(
                        "Animation: {exp}, {} ({})",
                        flight.controller, flight.variant
                    ),
                    rel(&file),
                ));
            }
        }
        stage(&format!("{name}: drew the flight GIFs"), t0);
    }
    Ok(ScenarioResult {
        name: name.to_string(),
        rigid_rod: link == Link::RigidRod,
        plan: planned.summary,
        rejected: None,
        peak_thrust: peak,
        experiments: experiment_results,
        figures: figs,
    })
}
