//! One start: the NLP of a scenario, one IPOPT solve from a warm start (with the collision
//! constraints pruned around it, and once more with all of them if the verified result comes
//! too close), as the pipeline ([`crate::plan`]) and a worker process ([`crate::worker`])
//! both run it. Nothing here knows about several starts or processes.

use std::time::Instant;

use nalgebra::SVector;

use crate::nlp::{BodyKind, BodySpec, NlpSpec, ObcaNlp, ObstacleSpec};
use crate::scenario::Scenario;
use crate::search;
use crate::trajectory::Trajectory;
use crate::vehicle::PlannedVehicle;
use crate::verify::{verify, Verification};
use crate::warm::{self, Waypoint};
use quadload_ipopt::{self as ipopt, IterationInfo, Options, SolveStatus};

/// How one start is solved (the part of [`crate::plan::PlanOptions`] a worker needs).
#[derive(Clone, Copy, Debug)]
pub struct SolveSettings<'a> {
    /// Collision constraints also between knots ([`crate::nlp::BETWEEN_KNOT_SITES`]).
    pub midpoints: bool,
    /// IPOPT options (the scenario's `[solver]` table is applied on top).
    pub ipopt: &'a Options,
    /// One progress line every this many iterations to stderr (0: none).
    pub progress_every: usize,
    /// Collision constraints only where a body is within this distance (m) of an obstacle on
    /// the warm start; `None`: every constraint at once.
    pub prune_distance: Option<f64>,
}

#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    #[error("warm start: {0}")]
    Search(#[from] search::SearchError),
    #[error("IPOPT: {0}")]
    Ipopt(#[from] ipopt::IpoptError),
    /// The worker's scenario text is not the scenario's file (its hash differs).
    #[error("the worker's scenario text hashes to {text}, the scenario to {scenario}")]
    WorkerScenario { text: String, scenario: String },
    /// No start gave a trajectory (every one failed); the messages per start.
    #[error("every start failed: {0}")]
    AllStartsFailed(String),
}

/// The NLP data of a scenario.
pub fn nlp_spec<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    scenario: &Scenario<V, NX, NU>,
    midpoints: bool,
) -> NlpSpec<V, NX, NU> {
    let body = |kind, box_body: &crate::geometry::BoxBody| {
        let (g_matrix, g_vector) = box_body.g_h_representation();
        BodySpec {
            kind,
            g_matrix,
            g_vector,
        }
    };
    // R is written for two inputs (problem.R); a vehicle with more gets its diagonal.
    let r = scenario.problem.r;
    let r = std::array::from_fn(|a| {
        std::array::from_fn(|c| match (r.get(a), a == c) {
            (Some(row), _) => row.get(c).copied().unwrap_or(0.0),
            (None, true) => r[0][0],
            (None, false) => 0.0,
        })
    });
    NlpSpec {
        params: scenario.params.clone(),
        n: scenario.problem.n,
        q1: scenario.problem.q1,
        q2: scenario.problem.q2,
        r,
        d_min: scenario.problem.d_min,
        h_min: scenario.problem.h_min,
        h_max: scenario.problem.h_max,
        f_min: scenario.bounds.f_min,
        f_max: scenario.bounds.f_max,
        phi_q_max: scenario.bounds.phi_q_max,
        dphi_q_max: scenario.bounds.dphi_q_max,
        phi_l_max: scenario.bounds.phi_l_max,
        t_min: scenario.params.t_min(scenario.bounds.t_min),
        world_y: scenario.bounds.world_y,
        world_z: scenario.bounds.world_z,
        world_margin: crate::verify::between_knots_clearance(scenario.problem.d_min),
        start: scenario.start,
        goal: scenario.goal,
        bodies: scenario
            .bodies
            .iter()
            .map(|(kind, box_body)| body(*kind, box_body))
            .collect(),
        obstacles: scenario
            .obstacles
            .iter()
            .map(|obstacle| {
                let half_spaces = obstacle.polygon.h_representation();
                ObstacleSpec {
                    a: half_spaces.a,
                    b: half_spaces.b,
                }
            })
            .collect(),
        midpoints,
    }
}

/// One start's solve: the trajectory and IPOPT's figures, before verification. It is also
/// what a worker process answers ([`crate::worker::JobResult`]).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Solved<const NX: usize = 8, const NU: usize = 2> {
    pub trajectory: Trajectory<NX, NU>,
    pub status: SolveStatus,
    pub iterations: usize,
    pub solve_seconds: f64,
    pub warm_start_seconds: f64,
    pub objective: f64,
    pub variables: usize,
    pub constraints: usize,
    pub solves: usize,
    /// The verification of `trajectory` when solving it already needed one (to decide on a
    /// re-solve), so that the plan is not verified twice; not carried from a worker process.
    #[serde(skip)]
    pub verification: Option<Verification>,
}

/// Solves one start from `initial`: with the collision constraints pruned to
/// `options.prune_distance`, then again with every constraint if the verified result comes
/// closer than `d_min` anywhere. `start` names the start in progress lines.
pub fn solve_start<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    scenario: &Scenario<V, NX, NU>,
    spec: &NlpSpec<V, NX, NU>,
    initial: &Trajectory<NX, NU>,
    options: &SolveSettings<'_>,
    start: usize,
) -> Result<Solved<NX, NU>, PlanError> {
    let started = Instant::now();
    let first = solve_once(
        scenario,
        spec,
        initial,
        options,
        options.prune_distance,
        start,
    )?;
    let first_check = options
        .prune_distance
        .map(|_| verify(scenario, &first.trajectory));
    let needs_all = first_check
        .as_ref()
        .is_some_and(|check| !check.keeps_distance(scenario.problem.d_min));
    let mut result = if needs_all {
        let mut again = solve_once(scenario, spec, &first.trajectory, options, None, start)?;
        again.iterations += first.iterations;
        again.solve_seconds += first.solve_seconds;
        again.solves = 2;
        again
    } else {
        Solved {
            verification: first_check,
            ..first
        }
    };
    // Everything but IPOPT's own time counts as warm start (NLP, duals, verification).
    result.warm_start_seconds = (started.elapsed().as_secs_f64() - result.solve_seconds).max(0.0);
    Ok(result)
}

/// One IPOPT solve from `initial`, with collision constraints pruned to `prune` (m) around
/// the initial trajectory.
fn solve_once<V: PlannedVehicle<NX, NU, NR>, const NX: usize, const NU: usize, const NR: usize>(
    scenario: &Scenario<V, NX, NU>,
    spec: &NlpSpec<V, NX, NU>,
    initial: &Trajectory<NX, NU>,
    options: &SolveSettings<'_>,
    prune: Option<f64>,
    start: usize,
) -> Result<Solved<NX, NU>, PlanError> {
    let nlp: ObcaNlp<V, NX, NU, NR> = build_nlp(scenario, spec, initial, prune);
    let mut ipopt_options = options.ipopt.clone();
    ipopt_options.max_iter = scenario.solver.max_iter.max(1) as usize;
    ipopt_options.tol = scenario.solver.tol;
    ipopt_options.print_level = ipopt_options.print_level.max(scenario.solver.print_level);
    let every = options.progress_every;
    let name = scenario.name.clone();
    let mut progress = |info: &IterationInfo| {
        if every > 0 && info.iteration.is_multiple_of(every) {
            eprintln!(
                "  plan {name} [start {start}]: iteration {:4}  objective {:.6e}  infeasibility {:.2e}  dual {:.2e}",
                info.iteration, info.objective, info.inf_pr, info.inf_du
            );
        }
        true
    };
    let solution = ipopt::solve(&nlp, &ipopt_options, Some(&mut progress))?;
    Ok(Solved {
        trajectory: Trajectory::from_variables(&nlp, &solution.x),
        status: solution.status,
        iterations: solution.iterations,
        solve_seconds: solution.solve_seconds,
        warm_start_seconds: 0.0,
        objective: solution.objective,
        variables: nlp.layout.n_vars,
        constraints: nlp.rows.m,
        solves: 1,
        verification: None,
    })
}

/// Pruning distance cap (m) for the link's collision constraints: the link's blocks are kept
/// where it comes within `min(prune, LINK_PRUNE_DISTANCE)` of an obstacle on the warm start
/// (its ends are inside the boxes, which have their own constraints). With 1 m, as for the
/// boxes, the pendulum took 114 iterations and the triangles 141; with 0.3 m 32 and 78, and
/// the window reaches objective 4.493 (with 0.5 m it stops at a local optimum of 5.014, a
/// faster plan that the MPC under a 3.8 N thrust limit cannot track). Verification checks the
/// link everywhere, and a plan that comes too close is solved again with every constraint.
pub const LINK_PRUNE_DISTANCE: f64 = 0.3;

/// The NLP warm-started from `initial`, with collision constraints only where a body comes
/// within `prune` (m) of an obstacle along `initial` (the link: see
/// [`LINK_PRUNE_DISTANCE`]), and world-box rows only where a box
/// corner comes within `prune` of the world box's walls (all of them for `None`).
pub fn build_nlp<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    scenario: &Scenario<V, NX, NU>,
    spec: &NlpSpec<V, NX, NU>,
    initial: &Trajectory<NX, NU>,
    prune: Option<f64>,
) -> ObcaNlp<V, NX, NU, NR> {
    let placed = |knots: [(usize, f64); 2], body: usize| {
        let mut x = SVector::<f64, NX>::zeros();
        for (k, weight) in knots {
            x += initial.states[k] * weight;
        }
        scenario.world().body_polygon(spec.bodies[body].kind, &x)
    };
    let mut nlp = match prune {
        None => ObcaNlp::new(spec.clone()),
        Some(reach) => ObcaNlp::with_blocks(
            spec.clone(),
            |knots, body, obstacle| {
                let reach = match spec.bodies[body].kind {
                    BodyKind::Link => reach.min(LINK_PRUNE_DISTANCE),
                    _ => reach,
                };
                crate::geometry::distance(
                    &placed(knots, body),
                    &scenario.obstacles[obstacle].polygon,
                ) < reach
            },
            // World-box rows where a corner comes within `reach` of a wall.
            |k, body| {
                let (y, z) = (spec.world_y, spec.world_z);
                placed([(k, 1.0), (k, 0.0)], body)
                    .vertices()
                    .iter()
                    .any(|v| {
                        (v[0] - y[0])
                            .min(y[1] - v[0])
                            .min(v[1] - z[0])
                            .min(z[1] - v[1])
                            < reach
                    })
            },
        ),
    };
    let z0 = warm::initial_point(&nlp, initial);
    nlp.set_initial_point(z0);
    nlp
}

/// The initial trajectory of a scenario: along its waypoints, or along a grid search.
pub fn initial_trajectory<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    scenario: &Scenario<V, NX, NU>,
    spec: &NlpSpec<V, NX, NU>,
) -> Result<Trajectory<NX, NU>, PlanError> {
    let waypoints: Vec<Waypoint> = match &scenario.waypoints {
        Some(points) => points
            .iter()
            .map(|point| Waypoint {
                y: point[0],
                z: point[1],
                phi_l: None,
            })
            .collect(),
        None => search::search(scenario)?,
    };
    Ok(warm::initial_trajectory(spec, &waypoints))
}
