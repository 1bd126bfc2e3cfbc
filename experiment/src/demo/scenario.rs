//! One scenario of the demo: plan it (and again for the tight limits), fly every
//! experiment with both controllers, the paper's and ours, and draw its figures.

use std::path::{Path, PathBuf};
use std::time::Instant;

use quadload_physics::Link;
use quadload_planner::output::write_plan;
use quadload_planner::plan::{plan, PlanOptions};
use quadload_planner::scenario::Scenario;
use serde_json::json;

use super::{
    estimation_figure, experiments, figures, metrics, mkdir, stage, tight_limit, write_json,
    DemoOptions, Experiment, ExperimentKind, ExperimentSpec, Flight, Replan, RunResult,
    ScenarioResult, HEAVY_FACTOR, STEP,
};
use crate::closed_loop::{ClosedLoop, Controller, ReferenceTable, Variant, QP_SOLVE_TIME};
use crate::error::ExperimentError;
use crate::flight::fly_closed_loop;
use crate::planning::{load_scenario, worker_command};
use crate::Progress;

/// Flies one closed loop under the project's master and writes its CSV and inputs JSON.
fn fly(
    scenario: &Scenario,
    closed_loop: &ClosedLoop,
    experiment: &ExperimentSpec,
    dirs: &ScenarioDirs,
    reference_path: &Path,
    lib_dirs: &[PathBuf],
    progress: Progress<'_>,
) -> Result<(RunResult, Flight), ExperimentError> {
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
        STEP,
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
        progress,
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
) -> Result<ReferenceTable, ExperimentError> {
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
    progress: Progress<'_>,
) -> Result<Option<(Flown, Replan)>, ExperimentError> {
    let t0 = Instant::now();
    let mut tight = scenario.clone();
    tight.bounds.f_max = f_max;
    // In this process: the worker processes read the scenario file's own limits.
    let options = PlanOptions {
        worker: None,
        ..options.clone()
    };
    let planned = plan(&tight, &options).map_err(|e| ExperimentError::Plan {
        scenario: format!("{} (F_max = {f_max} N)", scenario.name),
        message: e.to_string(),
    })?;
    let why = planned.summary.rejection(tight.params.link);
    let plan_dir = dirs.root.join("plan_tight");
    let written = write_plan(&plan_dir, &tight, &planned, why.is_none(), false).map_err(|e| {
        ExperimentError::Io {
            path: plan_dir.clone(),
            message: e.to_string(),
        }
    })?;
    stage(
        progress,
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

/// Plans, flies and draws scenario `name` into `args.out/name`.
pub(super) fn run(
    args: &DemoOptions,
    lib_dirs: &[PathBuf],
    name: &str,
    progress: Progress<'_>,
) -> Result<ScenarioResult, ExperimentError> {
    let scenario_path = args.scenarios_dir.join(format!("{name}.toml"));
    let (scenario, text) = load_scenario(&scenario_path)?;
    let root = args.out.join(name);
    let link = scenario.params.link;

    // 1. Plan.
    let t0 = Instant::now();
    let options = PlanOptions {
        worker: args
            .worker_program
            .as_deref()
            .map(|program| worker_command(program, &text)),
        ..PlanOptions::default()
    };
    let planned = plan(&scenario, &options).map_err(|e| ExperimentError::Plan {
        scenario: name.to_string(),
        message: e.to_string(),
    })?;
    let why = planned.summary.rejection(link);
    let plan_dir = root.join("plan");
    let reference = planned.reference();
    let written = write_plan(&plan_dir, &scenario, &planned, why.is_none(), true).map_err(|e| {
        ExperimentError::Io {
            path: plan_dir.clone(),
            message: e.to_string(),
        }
    })?;
    stage(
        progress,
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
    stage(progress, &format!("{name}: drew {}", fig2.display()), t0);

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
                viewer: None,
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
        progress,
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
                    progress,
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
        for kind in ExperimentKind::ALL {
            let file = format!("fig6_estimate_{}{suffix}.png", kind.name());
            estimation_figure::estimation_errors(
                &fig_dir.join(&file),
                &format!("{name}, {}", kind.name()),
                &flights_of(kind, variant),
            )?;
            figs.push((
                format!(
                    "Fig. 6 ({}): load tracking error beside the error of the estimate the trackers flew on, {whose}",
                    kind.name()
                ),
                rel(&file),
            ));
        }
    }
    stage(
        progress,
        &format!("{name}: drew Fig. 3-6 into {}", fig_dir.display()),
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
                super::animation::animation(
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
        stage(progress, &format!("{name}: drew the flight GIFs"), t0);
    }
    let t0 = Instant::now();
    let results: Vec<PathBuf> = experiment_results
        .iter()
        .flat_map(|e| e.runs.iter().map(|r| r.csv.clone()))
        .collect();
    let (page, bytes) = super::viewer_page::write(
        &dirs.root,
        name,
        &scenario_path,
        &args.scenarios_dir,
        &results,
    )?;
    stage(
        progress,
        &format!(
            "{name}: wrote the viewer of its {} flights ({:.1} MB)",
            results.len(),
            bytes as f64 / 1e6
        ),
        t0,
    );
    let viewer = page
        .strip_prefix(&args.out)
        .map(Path::to_path_buf)
        .unwrap_or(page);
    Ok(ScenarioResult {
        name: name.to_string(),
        rigid_rod: link == Link::RigidRod,
        plan: planned.summary,
        rejected: None,
        peak_thrust: peak,
        experiments: experiment_results,
        figures: figs,
        viewer: Some((viewer, bytes)),
    })
}
