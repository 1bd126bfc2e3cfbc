//! The paper's progression on the window scenario: the plain quadrotor as a point, as a box,
//! and the quadrotor with its load, each planned, packaged and flown by the same generic
//! pipeline ([`stage`]: plan with OBCA, the vehicle's closed loops from its [`Rig`], the
//! project's master, metrics from the plant's flown states by exact geometry). A vehicle
//! enters through its scenario file alone; nothing here names one.
//!
//! What must hold:
//! - the plan's least clearance is the verification's (exact polygon distances at and densely
//!   between knots along the integrated model), the flights' the least over every sample of
//!   the plant's flown states ([`World::clearance`]);
//! - beside the bodies' clearance, the quadrotor's centre's (its distance to the nearest
//!   obstacle): a point body keeps `d_min` with its centre, a box with its corners, so the
//!   point's plan passes closer; along the plan it is taken every [`CENTRE_SAMPLE`] of the
//!   reference as the trackers read it (`Reference::at`, the planner's own RK4 between
//!   knots);
//! - the flights are ours (`Variant::Ours`) with the scenario's thrust limits, Gauss-Seidel
//!   with the controller first, 10 ms, until `AFTER_REFERENCE` after the plan's end (as
//!   every flight of the demo: [`fly_closed_loop`]);
//! - the flown final position error is the tracked point's distance from the goal's.
//!
//! [`Rig`]: crate::closed_loop::Rig

use std::path::{Path, PathBuf};
use std::time::Instant;

use nalgebra::SVector;
use quadload_physics::bodies::BodyKind;
use quadload_planner::geometry::point_distance;
use quadload_planner::output::write_plan;
use quadload_planner::plan::{plan, PlanOptions};
use quadload_planner::scenario::{AnyScenario, Scenario};
use quadload_planner::vehicle::PlannedVehicle;
use quadload_planner::world::World;

use super::figures::{progression_figure, StagePaths};
use super::{column, mkdir, stage as report, STEP};
use crate::closed_loop::{ClosedLoop, Controller, ReferenceTable, RigVehicle, Role, Variant};
use crate::error::ExperimentError;
use crate::flight::fly_closed_loop;
use crate::Progress;

/// The stages, in the paper's order: name and scenario file (under the scenarios folder).
pub const STAGES: [(&str, &str); 3] = [
    ("point", "quadrotor/window_point.toml"),
    ("box", "quadrotor/window_box.toml"),
    ("with load", "window.toml"),
];

/// Sampling of the plan for its centre's clearance (s).
pub const CENTRE_SAMPLE: f64 = 1e-3;

/// One flight of a stage.
#[derive(Clone, Debug, serde::Serialize)]
pub struct StageFlight {
    pub controller: Controller,
    pub variant: Variant,
    /// Distance of the flown tracked point (the load's for the load vehicle, the
    /// quadrotor's centre otherwise) from the goal's at the end of the run (m).
    pub final_position_error: f64,
    /// The least clearance of any body over the flown states (None: no obstacles).
    pub least_clearance: Option<f64>,
    /// The least distance of the quadrotor's centre to an obstacle over the flown states.
    pub least_centre_clearance: Option<f64>,
    /// False when the run ended early.
    pub completed: bool,
    pub csv: PathBuf,
}

/// One stage: its plan and its flights.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Stage {
    pub stage: String,
    pub scenario: String,
    pub vehicle: String,
    pub status: String,
    pub final_time: f64,
    pub iterations: usize,
    /// The plan's least clearance by exact geometry, at and between knots (None: no
    /// obstacles).
    pub plan_clearance: Option<f64>,
    /// The least distance of the quadrotor's centre to an obstacle along the plan.
    pub plan_centre_clearance: Option<f64>,
    /// Why the plan was not accepted (no flights then).
    pub rejected: Option<String>,
    pub flights: Vec<StageFlight>,
}

/// The progression section of the report.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Progression {
    pub stages: Vec<Stage>,
    /// The figure, relative to the demo's folder.
    pub figure: PathBuf,
}

/// Plans and flies every stage into `out/progression` and draws the figure.
pub fn run(
    out: &Path,
    scenarios_dir: &Path,
    options: &PlanOptions,
    lib_dirs: &[PathBuf],
    progress: Progress<'_>,
) -> Result<Progression, ExperimentError> {
    let root = out.join("progression");
    mkdir(&root)?;
    let mut stages = Vec::new();
    let mut paths = Vec::new();
    for (name, file) in STAGES {
        let path = scenarios_dir.join(file);
        let text = std::fs::read_to_string(&path).map_err(|e| ExperimentError::io(&path, e))?;
        let dir = root.join(name.replace(' ', "_"));
        // The one place a scenario's vehicle becomes a type.
        let (stage_result, stage_paths) =
            match AnyScenario::from_str(&text, &path.display().to_string())? {
                AnyScenario::Load(s) => stage(name, &s, &dir, options, lib_dirs, progress)?,
                AnyScenario::Quadrotor(s) => stage(name, &s, &dir, options, lib_dirs, progress)?,
            };
        stages.push(stage_result);
        paths.push(stage_paths);
    }
    let t0 = Instant::now();
    let figure = PathBuf::from("progression").join("progression_paths.png");
    progression_figure(&out.join(&figure), &paths)?;
    report(
        progress,
        &format!("progression: drew {}", figure.display()),
        t0,
    );
    Ok(Progression { stages, figure })
}

/// The states of vehicle `V` in every row of a run (columns `plant.NAME`).
fn flown_states<V: RigVehicle<NX, NU>, const NX: usize, const NU: usize>(
    result: &quadload_master::SimulationResult,
) -> Result<Vec<SVector<f64, NX>>, ExperimentError> {
    let columns: Vec<Vec<f64>> = V::STATE_NAMES
        .iter()
        .map(|name| column(result, &Role::Plant.column(name)))
        .collect::<Result<_, _>>()?;
    Ok((0..result.len())
        .map(|k| SVector::from_fn(|i, _| columns[i][k]))
        .collect())
}

/// The least clearance of any body over `states` (None without obstacles).
fn least_clearance<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    world: &World<'_, V, NX, NU>,
    states: &[SVector<f64, NX>],
) -> Option<f64> {
    states
        .iter()
        .filter_map(|x| world.clearance(x).map(|c| c.distance))
        .reduce(f64::min)
}

/// The least distance of the quadrotor's centre to an obstacle over `states` (None without
/// obstacles).
fn centre_clearance<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    scenario: &Scenario<V, NX, NU>,
    states: impl Iterator<Item = SVector<f64, NX>>,
) -> Option<f64> {
    states
        .flat_map(|x| {
            let centre = scenario.params.body_pose(BodyKind::Quadrotor, &x).0;
            scenario
                .obstacles
                .iter()
                .map(move |o| point_distance(centre, &o.polygon))
        })
        .reduce(f64::min)
}

/// The quadrotor's centre along `states`.
fn centre_path<V: PlannedVehicle<NX, NU, NR>, const NX: usize, const NU: usize, const NR: usize>(
    vehicle: &V,
    states: &[SVector<f64, NX>],
) -> Vec<[f64; 2]> {
    states
        .iter()
        .map(|x| vehicle.body_pose(BodyKind::Quadrotor, x).0)
        .collect()
}

/// One stage of any vehicle: plan, package, fly with LQR and MPC, judge.
fn stage<V, const NX: usize, const NU: usize, const NR: usize>(
    name: &str,
    scenario: &Scenario<V, NX, NU>,
    dir: &Path,
    options: &PlanOptions,
    lib_dirs: &[PathBuf],
    progress: Progress<'_>,
) -> Result<(Stage, StagePaths), ExperimentError>
where
    V: PlannedVehicle<NX, NU, NR> + RigVehicle<NX, NU>,
{
    let t0 = Instant::now();
    // In this process: a worker reads the scenario from the file text it is given, and
    // these scenarios are few and small.
    let options = PlanOptions {
        worker: None,
        ..options.clone()
    };
    let planned = plan(scenario, &options).map_err(|e| ExperimentError::Plan {
        scenario: scenario.name.clone(),
        message: e.to_string(),
    })?;
    let summary = &planned.summary;
    let why = summary.rejection_of();
    let plan_dir = dir.join("plan");
    let written = write_plan(&plan_dir, scenario, &planned, why.is_none(), false).map_err(|e| {
        ExperimentError::Io {
            path: plan_dir.clone(),
            message: e.to_string(),
        }
    })?;
    let verification = &summary.verification;
    let plan_clearance = [
        &verification.clearance_at_knots,
        &verification.clearance_between_knots,
    ]
    .into_iter()
    .flatten()
    .map(|c| c.distance)
    .reduce(f64::min);
    let reference = planned.reference();
    let samples = ((reference.end_time() - reference.start_time()) / CENTRE_SAMPLE).ceil() as usize;
    let plan_centre_clearance = centre_clearance(
        scenario,
        (0..=samples).map(|k| {
            let t = (reference.start_time() + k as f64 * CENTRE_SAMPLE).min(reference.end_time());
            reference.at(&scenario.params, t).0
        }),
    );
    report(
        progress,
        &format!(
            "progression {name} ({}): planned: {} after {} iterations, final time {:.3} s, least clearance {} (centre {}){}",
            scenario.name,
            summary.status,
            summary.iterations,
            summary.final_time,
            plan_clearance.map_or("-".into(), |c| format!("{c:.4} m")),
            plan_centre_clearance.map_or("-".into(), |c| format!("{c:.4} m")),
            why.as_deref()
                .map(|w| format!(" - REJECTED: {w}"))
                .unwrap_or_default()
        ),
        t0,
    );
    let vehicle = &scenario.params;
    let world = scenario.world();
    let [y0, y1] = scenario.bounds.world_y;
    let [z0, z1] = scenario.bounds.world_z;
    let mut paths = StagePaths {
        stage: name.to_string(),
        obstacles: scenario
            .obstacles
            .iter()
            .map(|o| o.polygon.vertices().to_vec())
            .collect(),
        world: [[y0, y1], [z0, z1]],
        planned: centre_path(vehicle, &planned.trajectory.states),
        flown: Vec::new(),
    };
    let mut result = Stage {
        stage: name.to_string(),
        scenario: scenario.name.clone(),
        vehicle: V::NAME.to_string(),
        status: summary.status.clone(),
        final_time: summary.final_time,
        iterations: summary.iterations,
        plan_clearance,
        plan_centre_clearance,
        rejected: why.clone(),
        flights: Vec::new(),
    };
    if why.is_some() || written.reference.is_none() {
        return Ok((result, paths));
    }
    let mut table = ReferenceTable::from_reference(reference, vehicle);
    if let Some(corridor) = &written.corridor {
        table = table.with_corridor_file(corridor)?;
    }
    // A plan's reference has its knots (at least two), the last one the goal.
    let Some(goal) = table.reference.states.last().copied() else {
        return Ok((result, paths));
    };
    let runs = dir.join("runs");
    mkdir(&runs)?;
    for controller in Controller::ALL {
        let t0 = Instant::now();
        let closed_loop = ClosedLoop {
            f_min: scenario.bounds.f_min,
            f_max: scenario.bounds.f_max,
            variant: Some(Variant::Ours),
            ..ClosedLoop::new(controller, table.clone())
        };
        let csv = runs.join(format!("{controller}_ours.csv"));
        let (run, _) = fly_closed_loop(
            &closed_loop,
            &dir.join("ssp").join(controller.name()),
            &csv,
            lib_dirs,
            STEP,
        )?;
        let states = flown_states::<V, NX, NU>(&run)?;
        let last = states.last().copied().unwrap_or(goal);
        let [iy, iz] = V::POSITION;
        let flight = StageFlight {
            controller,
            variant: Variant::Ours,
            final_position_error: (last[iy] - goal[iy]).hypot(last[iz] - goal[iz]),
            least_clearance: least_clearance(&world, &states),
            least_centre_clearance: centre_clearance(scenario, states.iter().copied()),
            completed: run.stop_reason == quadload_master::StopReason::Completed,
            csv,
        };
        report(
            progress,
            &format!(
                "progression {name}: {controller} (ours): {:.4} m from the goal, least clearance {} (centre {})",
                flight.final_position_error,
                flight
                    .least_clearance
                    .map_or("-".into(), |c| format!("{c:.4} m")),
                flight
                    .least_centre_clearance
                    .map_or("-".into(), |c| format!("{c:.4} m"))
            ),
            t0,
        );
        paths
            .flown
            .push((controller, centre_path(vehicle, &states)));
        result.flights.push(flight);
    }
    Ok((result, paths))
}
