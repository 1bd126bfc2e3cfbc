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
//! `DIR/report.html`, `DIR/report.json` follow.
//!
//! Error convention: a CSV row at time `t` holds the controller's outputs computed at `t`
//! (`y_L_ref(t)`, the command held over `[t, t + h)`) and the plant's state at the end of the
//! step, `t + h`. The load-position error at `t_{k+1}` pairs row `k`'s plant state with row
//! `k + 1`'s reference ([`load_errors`]).

#[path = "demo/figures.rs"]
pub mod figures;
#[path = "demo/report.rs"]
pub mod report;

use std::path::{Path, PathBuf};
use std::time::Instant;

use quadload_master::{SimulationResult, Stepping, System, SystemOptions};
use quadload_physics::Link;
use quadload_planner::output::write_plan;
use quadload_planner::plan::{plan, PlanOptions, PlanSummary};
use quadload_planner::scenario::Scenario;
use serde_json::json;

use crate::ssp_cmd::{SspArgs, STATES};

/// The scenarios of the paper, in order.
pub const SCENARIOS: [&str; 3] = ["window", "inverted_pendulum", "triangles"];
/// Communication step of every run (s).
pub const STEP: f64 = 0.01;
/// How far from a limit a thrust still counts as "at the limit" (N).
pub const LIMIT_TOL: f64 = 1e-6;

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
}

/// Metrics of one closed-loop run.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Metrics {
    pub rms_load_error: f64,
    pub max_load_error: f64,
    pub time_at_limit: f64,
    /// Minimum signed distance body-obstacle along the flown trajectory (None: no obstacles).
    pub min_clearance: Option<f64>,
    pub min_clearance_time: Option<f64>,
    pub min_clearance_body: Option<String>,
    pub min_clearance_obstacle: Option<String>,
    pub slack_time: f64,
    pub qp_solve_median: Option<f64>,
    pub qp_solve_max: Option<f64>,
    /// False when the run ended early (fmi2Discard).
    pub completed: bool,
    pub final_time: f64,
}

/// One closed-loop run.
#[derive(Clone, Debug, serde::Serialize)]
pub struct RunResult {
    pub controller: String,
    pub csv: PathBuf,
    pub inputs: PathBuf,
    pub metrics: Metrics,
    pub wall_seconds: f64,
}

/// One experiment (limits and masses), flown with both controllers.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Experiment {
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
    pub report_md: PathBuf,
    pub report_html: PathBuf,
    pub wall_seconds: f64,
}

fn stage(what: &str, t0: Instant) {
    eprintln!("demo: {what} ({:.2} s)", t0.elapsed().as_secs_f64());
}

/// A recorded column, with the component prefix (`plant.y_L`).
pub fn column(r: &SimulationResult, name: &str) -> Result<Vec<f64>, String> {
    r.column(name)
        .ok_or_else(|| format!("the run did not record {name}"))
}

/// Load-position errors `(t, |p_L - p_L_ref|)` from columns as recorded (see the module
/// documentation: row `k`'s plant state with row `k + 1`'s reference, at time `t_{k+1}`).
pub fn load_errors(
    time: &[f64],
    y_l: &[f64],
    z_l: &[f64],
    y_ref: &[f64],
    z_ref: &[f64],
) -> Vec<(f64, f64)> {
    (0..time.len().saturating_sub(1))
        .map(|k| {
            (
                time[k + 1],
                (y_l[k] - y_ref[k + 1]).hypot(z_l[k] - z_ref[k + 1]),
            )
        })
        .collect()
}

/// Root mean square of `e`.
pub fn rms(e: &[f64]) -> f64 {
    if e.is_empty() {
        return 0.0;
    }
    (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt()
}

fn median(v: &[f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    Some(if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    })
}

/// The flown states (plant columns) of each row.
pub fn flown_states(r: &SimulationResult) -> Result<Vec<quadload_physics::State>, String> {
    let cols: Vec<Vec<f64>> = STATES
        .iter()
        .map(|s| column(r, &format!("plant.{s}")))
        .collect::<Result<_, _>>()?;
    Ok((0..r.len())
        .map(|k| quadload_physics::State::from_fn(|i, _| cols[i][k]))
        .collect())
}

/// The metrics of one run.
pub fn metrics(
    sc: &Scenario,
    r: &SimulationResult,
    f_min: f64,
    f_max: f64,
) -> Result<Metrics, String> {
    let time = r.time();
    let errors = load_errors(
        &time,
        &column(r, "plant.y_L")?,
        &column(r, "plant.z_L")?,
        &column(r, "controller.y_L_ref")?,
        &column(r, "controller.z_L_ref")?,
    );
    let e: Vec<f64> = errors.iter().map(|p| p.1).collect();
    let f1 = column(r, "controller.F1")?;
    let f2 = column(r, "controller.F2")?;
    let at = |f: f64| (f - f_min).abs() <= LIMIT_TOL || (f - f_max).abs() <= LIMIT_TOL;
    let limit_rows = f1
        .iter()
        .zip(&f2)
        .filter(|(a, b)| at(**a) || at(**b))
        .count();
    let slack_rows = column(r, "plant.cable_slack")?
        .iter()
        .filter(|s| **s != 0.0)
        .count();
    let mut best: Option<(f64, f64, String, String)> = None;
    for (k, x) in flown_states(r)?.iter().enumerate() {
        if let Some(c) = sc.world().clearance(x) {
            if best.as_ref().is_none_or(|b| c.distance < b.0) {
                // Row k holds the state at the end of the step that starts at time[k].
                best = Some((
                    c.distance,
                    time[k] + STEP,
                    c.body.name().to_string(),
                    sc.obstacles[c.obstacle].name.clone(),
                ));
            }
        }
    }
    let qp = r.column("controller.qp_solve_time");
    Ok(Metrics {
        rms_load_error: rms(&e),
        max_load_error: e.iter().copied().fold(0.0, f64::max),
        time_at_limit: limit_rows as f64 * STEP,
        min_clearance: best.as_ref().map(|b| b.0),
        min_clearance_time: best.as_ref().map(|b| b.1),
        min_clearance_body: best.as_ref().map(|b| b.2.clone()),
        min_clearance_obstacle: best.as_ref().map(|b| b.3.clone()),
        slack_time: slack_rows as f64 * STEP,
        qp_solve_median: qp.as_deref().and_then(median),
        qp_solve_max: qp
            .as_deref()
            .filter(|v| !v.is_empty())
            .map(|v| v.iter().copied().fold(f64::MIN, f64::max)),
        completed: r.stop_reason == quadload_master::StopReason::Completed,
        final_time: time.last().copied().unwrap_or(0.0) + STEP,
    })
}

fn write_json(path: &Path, v: &serde_json::Value) -> Result<(), String> {
    let text = serde_json::to_string_pretty(v).map_err(|e| e.to_string())?;
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}

fn mkdir(p: &Path) -> Result<(), String> {
    std::fs::create_dir_all(p).map_err(|e| format!("{}: {e}", p.display()))
}

/// Runs the demo (see the module documentation).
pub fn run(args: &DemoArgs) -> Result<DemoReport, String> {
    let t_all = Instant::now();
    let names: Vec<String> = match &args.scenario {
        Some(n) => {
            if !SCENARIOS.contains(&n.as_str()) {
                return Err(format!(
                    "unknown scenario \"{n}\" (one of {})",
                    SCENARIOS.join(", ")
                ));
            }
            vec![n.clone()]
        }
        None => SCENARIOS.iter().map(|s| s.to_string()).collect(),
    };
    mkdir(&args.out)?;
    figures::init_font();

    let t0 = Instant::now();
    let fmus = crate::package::write_all(args.lib_dir.as_deref(), &args.out.join("fmus"), None)?;
    stage(
        &format!(
            "packaged {} FMUs into {}",
            fmus.len(),
            args.out.join("fmus").display()
        ),
        t0,
    );

    let mut scenarios = Vec::new();
    for name in &names {
        scenarios.push(run_scenario(args, name)?);
    }

    let t0 = Instant::now();
    let (report_md, report_html) = report::write(&args.out, &scenarios)?;
    let mut out = DemoReport {
        out: args.out.clone(),
        scenarios,
        report_md,
        report_html,
        wall_seconds: 0.0,
    };
    out.wall_seconds = t_all.elapsed().as_secs_f64();
    write_json(
        &args.out.join("report.json"),
        &serde_json::to_value(&out).map_err(|e| e.to_string())?,
    )?;
    stage("wrote report.md, report.html, report.json", t0);
    out.wall_seconds = t_all.elapsed().as_secs_f64();
    Ok(out)
}

fn run_scenario(args: &DemoArgs, name: &str) -> Result<ScenarioResult, String> {
    let sc_path = args.scenarios_dir.join(format!("{name}.toml"));
    let sc = Scenario::load(&sc_path).map_err(|e| e.to_string())?;
    let dir = args.out.join(name);
    let rigid_rod = sc.params.link == Link::RigidRod;

    // 1. Plan.
    let t0 = Instant::now();
    let planned = plan(&sc, &PlanOptions::default()).map_err(|e| format!("{name}: {e}"))?;
    let why = crate::plan_cmd::rejection(&sc, &planned.summary);
    let plan_dir = dir.join("plan");
    let written = write_plan(
        &plan_dir,
        &sc.params,
        &planned.summary,
        &planned.reference(),
        why.is_none(),
        true,
    )
    .map_err(|e| e.to_string())?;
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
    let fig_dir = dir.join("figures");
    mkdir(&fig_dir)?;
    let mut figs = Vec::new();
    let t0 = Instant::now();
    let fig2 = fig_dir.join("fig2_plan.png");
    figures::plan_figure(&fig2, &sc, &planned.trajectory)?;
    figs.push((
        "Fig. 2: planned trajectory".to_string(),
        PathBuf::from(name).join("figures/fig2_plan.png"),
    ));
    stage(&format!("{name}: drew {}", fig2.display()), t0);

    let reference_path = match (&why, &written.reference) {
        (None, Some(p)) => p.clone(),
        _ => {
            return Ok(ScenarioResult {
                name: name.to_string(),
                rigid_rod,
                plan: planned.summary,
                rejected: why.or(Some("no reference written".into())),
                peak_thrust: f64::NAN,
                experiments: Vec::new(),
                figures: figs,
            })
        }
    };
    let reference =
        quadload_reference::Reference::load(&reference_path).map_err(|e| e.to_string())?;
    let peak = reference
        .inputs
        .iter()
        .flat_map(|u| [u[0], u[1]])
        .fold(f64::MIN, f64::max);
    let f_tight = (0.85 * peak * 100.0).round() / 100.0;
    let m_l = sc.params.m_l;
    let b = &sc.bounds;
    let specs = [
        (
            "nominal",
            format!("the plan's input limits F in [{}, {}] N", b.f_min, b.f_max),
            b.f_max,
            m_l,
        ),
        (
            "tight",
            format!("tighter input limits: F_max = 0.85 x the reference's peak thrust {peak:.3} N = {f_tight:.2} N"),
            f_tight,
            m_l,
        ),
        (
            "heavy",
            format!(
                "heavier load: plant m_L = 1.1 x {m_l} = {:.3} kg, controllers' model {m_l} kg",
                1.1 * m_l
            ),
            b.f_max,
            1.1 * m_l,
        ),
    ];
    let stop = reference.end_time() + 2.0;
    let runs_dir = dir.join("runs");
    mkdir(&runs_dir)?;
    let mut experiments = Vec::new();
    let mut results: Vec<Vec<(SimulationResult, String)>> = Vec::new();
    for (exp, title, f_max, plant_m_l) in specs {
        let mut runs = Vec::new();
        let mut raw = Vec::new();
        for controller in ["lqr", "mpc"] {
            let t0 = Instant::now();
            let ssp_dir = dir.join("ssp").join(exp);
            let ssp = crate::ssp_cmd::run(&SspArgs {
                controller: controller.to_string(),
                reference: reference_path.clone(),
                out: ssp_dir,
                plant_m_l: Some(plant_m_l),
                f_max: Some(f_max),
                f_min: Some(b.f_min),
                lib_dir: args.lib_dir.clone(),
                rigid_rod,
                record_qp_time: true,
            })?;
            let system = System::open(&ssp).map_err(|e| format!("{}: {e}", ssp.display()))?;
            let r = system
                .simulate(
                    &SystemOptions {
                        start_time: Some(reference.start_time()),
                        stop_time: Some(stop),
                        step: Some(STEP),
                        stepping: Stepping::GaussSeidel,
                        debug_logging: false,
                    },
                    &mut |_, _| {},
                )
                .map_err(|e| format!("{}: {e}", ssp.display()))?;
            let csv = runs_dir.join(format!("{exp}_{controller}.csv"));
            let file =
                std::fs::File::create(&csv).map_err(|e| format!("{}: {e}", csv.display()))?;
            r.write_csv_to(std::io::BufWriter::new(file))
                .map_err(|e| format!("{}: {e}", csv.display()))?;
            let inputs = runs_dir.join(format!("{exp}_{controller}.json"));
            write_json(
                &inputs,
                &json!({
                    "scenario": name,
                    "experiment": exp,
                    "controller": controller,
                    "F_min": b.f_min,
                    "F_max": f_max,
                    "plant_m_L": plant_m_l,
                    "controller_m_L": m_l,
                    "rigid_rod": rigid_rod,
                    "step": STEP,
                    "stepping": "gauss-seidel (controller first)",
                    "start_time": reference.start_time(),
                    "stop_time": stop,
                    "reference": reference_path,
                    "ssp": ssp,
                    "csv": csv,
                }),
            )?;
            let m = metrics(&sc, &r, b.f_min, f_max)?;
            let wall = t0.elapsed().as_secs_f64();
            stage(
                &format!(
                    "{name}: {exp} {controller}: RMS load error {:.4} m, max {:.4} m, at limit {:.2} s, min clearance {}",
                    m.rms_load_error,
                    m.max_load_error,
                    m.time_at_limit,
                    m.min_clearance
                        .map(|c| format!("{c:.4} m"))
                        .unwrap_or_else(|| "-".into())
                ),
                t0,
            );
            runs.push(RunResult {
                controller: controller.to_string(),
                csv,
                inputs,
                metrics: m,
                wall_seconds: wall,
            });
            raw.push((r, controller.to_string()));
        }
        experiments.push(Experiment {
            name: exp.to_string(),
            title,
            f_min: b.f_min,
            f_max,
            plant_m_l,
            model_m_l: m_l,
            runs,
        });
        results.push(raw);
    }

    // Figures of the flights.
    let t0 = Instant::now();
    let tight = &results[1];
    let heavy = &results[2];
    let rel = |f: &str| PathBuf::from(name).join("figures").join(f);
    figures::load_paths(
        &fig_dir.join("fig3_load_tight.png"),
        &sc,
        &reference,
        tight,
        f_tight,
    )?;
    figs.push((
        format!("Fig. 3: load path under tight limits (F_max = {f_tight:.2} N)"),
        rel("fig3_load_tight.png"),
    ));
    figures::thrusts(
        &fig_dir.join("fig4_thrust_tight.png"),
        name,
        tight,
        b.f_min,
        f_tight,
    )?;
    figs.push((
        format!("Fig. 4: rotor thrusts under tight limits (F_max = {f_tight:.2} N)"),
        rel("fig4_thrust_tight.png"),
    ));
    figures::errors(
        &fig_dir.join("fig5_error_heavy.png"),
        name,
        heavy,
        1.1 * m_l,
        m_l,
    )?;
    figs.push((
        "Fig. 5: load tracking error with the heavier load".to_string(),
        rel("fig5_error_heavy.png"),
    ));
    stage(
        &format!("{name}: drew Fig. 3-5 into {}", fig_dir.display()),
        t0,
    );
    if !args.no_gif {
        let t0 = Instant::now();
        for (exp, raw) in ["nominal", "tight", "heavy"].iter().zip(&results) {
            for (r, controller) in raw {
                let f = format!("flight_{exp}_{controller}.gif");
                figures::animation(&fig_dir.join(&f), &sc, &reference, r, controller, exp)?;
                figs.push((format!("Animation: {exp}, {controller}"), rel(&f)));
            }
        }
        stage(&format!("{name}: drew the flight GIFs"), t0);
    }
    Ok(ScenarioResult {
        name: name.to_string(),
        rigid_rod,
        plan: planned.summary,
        rejected: None,
        peak_thrust: peak,
        experiments,
        figures: figs,
    })
}
