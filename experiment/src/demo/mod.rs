//! The paper's experiments end to end (`quadload demo [--out DIR] [--scenario NAME]`).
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
//! Layout: this module holds the demo's results as data and [`run`]; `scenario` plans, flies
//! and draws one scenario; [`experiments`] the experiments as data; [`progression`] the
//! progression; [`figures`], [`animation`] and [`report`] what is drawn and written. One progress line per
//! stage goes to the caller's [`Progress`].
//!
//! Row convention (the master's): row `k` at time `t_k` holds the plant's state at `t_k` and
//! the controller's outputs of the sample before, computed at `t_{k-1}` (`y_L_ref(t_{k-1})`,
//! the command held over `[t_{k-1}, t_k)`); row 0 is the initial state, its controller outputs
//! from initialization (no step applied that command). The load-position error at `t_k` pairs
//! row `k`'s plant state with row `k + 1`'s reference ([`load_errors`]).

pub mod animation;
pub mod estimation_figure;
pub mod experiments;
pub mod figures;
pub mod progression;
pub mod report;
mod scenario;
mod viewer_page;

use std::path::{Path, PathBuf};
use std::time::Instant;

use quadload_planner::plan::{PlanOptions, PlanSummary};

use crate::closed_loop::{Controller, Variant};
use crate::error::ExperimentError;
pub use crate::flight::{fly_closed_loop, Flight};
pub use crate::metrics::{column, flown_states, load_errors, metrics, rms, Metrics, LIMIT_TOL};
use crate::package;
use crate::Progress;
pub use experiments::{
    experiments, tight_limit, ExperimentKind, ExperimentSpec, HEAVY_FACTOR, TIGHT_SHARE,
};

/// The scenarios of the paper, in order.
pub const SCENARIOS: [&str; 3] = ["window", "inverted_pendulum", "triangles"];
/// Communication step of every run (s).
pub const STEP: f64 = 0.01;

/// What the demo is asked to do (the arguments of `quadload demo`).
#[derive(Debug, Clone)]
pub struct DemoOptions {
    /// Folder for everything the demo writes (created if missing).
    pub out: PathBuf,
    /// Only this scenario (one of [`SCENARIOS`]; `None`: all three).
    pub scenario: Option<String>,
    /// Folder holding the scenario files NAME.toml.
    pub scenarios_dir: PathBuf,
    /// Folder holding the compiled FMU libraries (`None`: next to this executable).
    pub lib_dir: Option<PathBuf>,
    /// Do not draw the animated GIFs of the flights.
    pub no_gif: bool,
    /// The program that solves one start of a plan (`PROGRAM plan-worker`); `quadload` gives
    /// itself. `None`: starts are solved in this process, one after another.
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
    /// The interactive viewer of its flights (`<scenario>/viewer.html`, relative to the
    /// demo's folder) and its size in bytes; none without flights.
    pub viewer: Option<(PathBuf, u64)>,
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

/// One progress line: what was done and how long it took.
fn stage(progress: Progress<'_>, what: &str, t0: Instant) {
    progress(&format!("{what} ({:.2} s)", t0.elapsed().as_secs_f64()));
}

pub(crate) fn write_json(path: &Path, value: &serde_json::Value) -> Result<(), ExperimentError> {
    let text = serde_json::to_string_pretty(value).map_err(|e| ExperimentError::io(path, e))?;
    std::fs::write(path, text).map_err(|e| ExperimentError::io(path, e))
}

pub(crate) fn mkdir(path: &Path) -> Result<(), ExperimentError> {
    std::fs::create_dir_all(path).map_err(|e| ExperimentError::io(path, e))
}

/// Runs the demo (see the module documentation).
pub fn run(args: &DemoOptions, progress: Progress<'_>) -> Result<DemoReport, ExperimentError> {
    let t_all = Instant::now();
    let names: Vec<String> = match &args.scenario {
        Some(name) => {
            if !SCENARIOS.contains(&name.as_str()) {
                return Err(ExperimentError::Unknown {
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
    if let Err(warning) = crate::font::init_font() {
        progress(&format!("warning: {warning}"));
    }

    let t0 = Instant::now();
    let lib_dirs = package::library_search_dirs(args.lib_dir.as_deref());
    let fmu_dir = args.out.join("fmus");
    let fmus = package::write_all(&lib_dirs, &fmu_dir, |_| Vec::new())?;
    stage(
        progress,
        &format!("packaged {} FMUs into {}", fmus.len(), fmu_dir.display()),
        t0,
    );

    let mut scenarios = Vec::new();
    for name in &names {
        scenarios.push(scenario::run(args, &lib_dirs, name, progress)?);
    }

    // The paper's progression (point, box, with load) is flown on the window scenario.
    let progression = if names.iter().any(|n| n == "window") {
        Some(progression::run(
            &args.out,
            &args.scenarios_dir,
            &PlanOptions::default(),
            &lib_dirs,
            progress,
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
    let value = serde_json::to_value(&out).map_err(|e| ExperimentError::io(&report_json, e))?;
    write_json(&report_json, &value)?;
    stage(progress, "wrote report.md, report.html, report.json", t0);
    out.wall_seconds = t_all.elapsed().as_secs_f64();
    Ok(out)
}
