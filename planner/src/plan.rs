//! From a scenario to a verified plan: warm start, the NLP, IPOPT, verification.

use std::time::Instant;

use serde::Serialize;

use quadload_physics::Link;

use crate::nlp::{BodyKind, BodySpec, NlpSpec, ObcaNlp, ObstacleSpec};
use crate::scenario::Scenario;
use crate::search;
use crate::trajectory::Trajectory;
use crate::verify::{verify, Verification};
use crate::warm::{self, Waypoint};
use quadload_ipopt::{self as ipopt, IterationInfo, Options, SolveStatus};

/// How to plan.
#[derive(Clone, Debug)]
pub struct PlanOptions {
    /// Also impose the collision constraints between knots, at 1/3 and 2/3 of every interval
    /// ([`crate::nlp::BETWEEN_KNOT_SITES`]; default true).
    pub midpoints: bool,
    /// IPOPT options (the scenario's `[solver]` table is applied on top).
    pub ipopt: Options,
    /// Print one progress line every this many iterations to stderr (0: none).
    pub progress_every: usize,
    /// Impose collision constraints only where a body is within this distance (m) of an
    /// obstacle on the warm start; if the verified plan then comes closer than `d_min`
    /// anywhere, it is solved again with every constraint. `None`: every constraint at once.
    pub prune_distance: Option<f64>,
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            midpoints: true,
            ipopt: Options::default(),
            progress_every: 0,
            prune_distance: Some(1.0),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    #[error("warm start: {0}")]
    Search(#[from] search::SearchError),
    #[error("IPOPT: {0}")]
    Ipopt(#[from] ipopt::IpoptError),
}

/// A solved (or failed) plan with everything the report needs.
#[derive(Clone, Debug, Serialize)]
pub struct PlanSummary {
    pub scenario: String,
    pub scenario_hash: String,
    pub status: String,
    pub optimal: bool,
    pub iterations: usize,
    pub solve_seconds: f64,
    pub warm_start_seconds: f64,
    pub objective: f64,
    pub final_time: f64,
    pub knots: usize,
    pub variables: usize,
    pub constraints: usize,
    /// Integration scheme of the dynamics constraints.
    pub scheme: String,
    /// IPOPT solves: 1, or 2 when the pruned problem had to be solved again in full.
    pub solves: usize,
    /// What the verified plan must show to be accepted ([`PlanSummary::rejection`]).
    pub acceptance: Acceptance,
    pub verification: Verification,
}

/// The limits an accepted plan keeps, checked on the independent [`Verification`]: at the
/// knots and along the densely integrated trajectory between them.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Acceptance {
    /// Least clearance of the quadrotor, load and link boxes at the knots (m): `d_min`.
    pub min_clearance_at_knots: f64,
    /// Least clearance between knots (m): `d_min / 2`
    /// ([`crate::verify::between_knots_clearance`]).
    pub min_clearance_between_knots: f64,
    /// `|phi_Q|` bound, at and between knots (rad).
    pub phi_q_max: f64,
    /// `|dphi_Q|` bound, at and between knots (rad/s).
    pub dphi_q_max: f64,
    /// Least cable tension at and between knots (N); `None` for a rod.
    pub t_min: Option<f64>,
    /// Every box corner inside `world_y x world_z`, at and between knots.
    pub world_y: [f64; 2],
    pub world_z: [f64; 2],
    /// Slack allowed on each of these limits for the solver's tolerance.
    pub tolerance: f64,
}

impl Acceptance {
    /// The limits of a scenario.
    pub fn of(scenario: &Scenario) -> Self {
        let d_min = scenario.problem.d_min;
        Self {
            min_clearance_at_knots: d_min,
            min_clearance_between_knots: crate::verify::between_knots_clearance(d_min),
            phi_q_max: scenario.bounds.phi_q_max,
            dphi_q_max: scenario.bounds.dphi_q_max,
            t_min: (scenario.params.link == Link::Cable).then_some(scenario.bounds.t_min),
            world_y: scenario.bounds.world_y,
            world_z: scenario.bounds.world_z,
            tolerance: 1e-6,
        }
    }
}

impl PlanSummary {
    /// Why a solved plan is not accepted as a reference, if it is not.
    pub fn rejection(&self, link: Link) -> Option<String> {
        let verification = &self.verification;
        if !self.optimal {
            return Some(format!(
                "IPOPT did not reach an optimal solution (status {}, {} iterations)",
                self.status, self.iterations
            ));
        }
        let limits = &self.acceptance;
        let tol = limits.tolerance;
        if let Some(closest) = &verification.clearance_at_knots {
            if closest.distance < limits.min_clearance_at_knots - tol {
                return Some(format!(
                    "at a knot the {} is {:.4} m from \"{}\" (t = {:.3} s), less than d_min = {} m",
                    closest.body,
                    closest.distance,
                    closest.obstacle,
                    closest.time,
                    limits.min_clearance_at_knots
                ));
            }
        }
        if let Some(closest) = &verification.clearance_between_knots {
            if closest.distance < limits.min_clearance_between_knots - tol {
                return Some(format!(
                    "between knots the {} comes {:.4} m from \"{}\" (t = {:.3} s), less than d_min / 2 = {} m",
                    closest.body, closest.distance, closest.obstacle, closest.time,
                    limits.min_clearance_between_knots
                ));
            }
        }
        let excess = verification
            .world_excess_at_knots
            .max(verification.world_excess_between_knots);
        if excess > tol {
            return Some(format!(
                "a body sticks {excess:.4} m out of the world box (bounds.world)"
            ));
        }
        if verification.max_pitch_between_knots > limits.phi_q_max * (1.0 + tol) {
            return Some(format!(
                "the pitch reaches {:.4} rad between knots, beyond phi_Q_max = {} rad",
                verification.max_pitch_between_knots, limits.phi_q_max
            ));
        }
        if verification.max_pitch_rate_between_knots > limits.dphi_q_max * (1.0 + tol) {
            return Some(format!(
                "the pitch rate reaches {:.4} rad/s between knots, beyond dphi_Q_max = {} rad/s",
                verification.max_pitch_rate_between_knots, limits.dphi_q_max
            ));
        }
        if let Some(t_min) = limits.t_min {
            let least = verification
                .min_tension_at_knots
                .min(verification.min_tension_between_knots);
            if least < t_min * (1.0 - tol) {
                return Some(format!(
                    "the cable tension falls to {least:.4e} N, below T_min = {t_min:.4e} N"
                ));
            }
        }
        if verification.goal_error > 1e-6 {
            return Some(format!(
                "the goal is missed by {:.3e}",
                verification.goal_error
            ));
        }
        if link == Link::Cable
            && (verification.slack_between_knots || verification.min_tension_between_knots <= 0.0)
        {
            return Some(format!(
                "the cable would go slack between knots (minimum tension {:.3e} N)",
                verification.min_tension_between_knots
            ));
        }
        None
    }
}

pub struct Plan {
    pub summary: PlanSummary,
    pub trajectory: Trajectory,
    pub status: SolveStatus,
}

impl Plan {
    /// The planned reference, as the controllers take it.
    pub fn reference(&self) -> quadload_reference::Reference {
        self.trajectory.reference()
    }
}

/// The NLP data of a scenario.
pub fn nlp_spec(scenario: &Scenario, midpoints: bool) -> NlpSpec {
    let body = |kind, box_body: &crate::geometry::BoxBody| {
        let (g_matrix, g_vector) = box_body.g_h_representation();
        BodySpec {
            kind,
            g_matrix,
            g_vector,
        }
    };
    NlpSpec {
        params: scenario.params,
        n: scenario.problem.n,
        q1: scenario.problem.q1,
        q2: scenario.problem.q2,
        r: scenario.problem.r,
        d_min: scenario.problem.d_min,
        h_min: scenario.problem.h_min,
        h_max: scenario.problem.h_max,
        f_min: scenario.bounds.f_min,
        f_max: scenario.bounds.f_max,
        phi_q_max: scenario.bounds.phi_q_max,
        dphi_q_max: scenario.bounds.dphi_q_max,
        phi_l_max: scenario.bounds.phi_l_max,
        t_min: (scenario.params.link == Link::Cable).then_some(scenario.bounds.t_min),
        world_y: scenario.bounds.world_y,
        world_z: scenario.bounds.world_z,
        world_margin: crate::verify::between_knots_clearance(scenario.problem.d_min),
        start: scenario.start,
        goal: scenario.goal,
        bodies: vec![
            body(BodyKind::Quadrotor, &scenario.quad_body),
            body(BodyKind::Load, &scenario.load_body),
            body(BodyKind::Link, &scenario.link_body),
        ],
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

/// Plans a scenario. IPOPT failures are not errors: they come back with their status, and
/// the caller decides what to write.
pub fn plan(scenario: &Scenario, options: &PlanOptions) -> Result<Plan, PlanError> {
    let started = Instant::now();
    let spec = nlp_spec(scenario, options.midpoints);
    let initial = initial_trajectory(scenario, &spec)?;
    let warm_start_seconds = started.elapsed().as_secs_f64();
    let first = solve_once(scenario, &spec, &initial, options, options.prune_distance)?;
    let needs_all = options.prune_distance.is_some()
        && !first
            .summary
            .verification
            .keeps_distance(scenario.problem.d_min);
    let mut result = if needs_all {
        let mut again = solve_once(scenario, &spec, &first.trajectory, options, None)?;
        again.summary.iterations += first.summary.iterations;
        again.summary.solve_seconds += first.summary.solve_seconds;
        again.summary.solves = 2;
        again
    } else {
        first
    };
    result.summary.warm_start_seconds += warm_start_seconds;
    Ok(result)
}

/// One IPOPT solve from `initial`, with collision constraints pruned to `prune` (m) around
/// the initial trajectory.
fn solve_once(
    scenario: &Scenario,
    spec: &NlpSpec,
    initial: &Trajectory,
    options: &PlanOptions,
    prune: Option<f64>,
) -> Result<Plan, PlanError> {
    let started = Instant::now();
    let nlp = build_nlp(scenario, spec, initial, prune);
    let warm_start_seconds = started.elapsed().as_secs_f64();

    let mut ipopt_options = options.ipopt.clone();
    ipopt_options.max_iter = scenario.solver.max_iter.max(1) as usize;
    ipopt_options.tol = scenario.solver.tol;
    ipopt_options.print_level = ipopt_options.print_level.max(scenario.solver.print_level);
    let every = options.progress_every;
    let name = scenario.name.clone();
    let mut progress = |info: &IterationInfo| {
        if every > 0 && info.iteration.is_multiple_of(every) {
            eprintln!(
                "  plan {name}: iteration {:4}  objective {:.6e}  infeasibility {:.2e}  dual {:.2e}",
                info.iteration, info.objective, info.inf_pr, info.inf_du
            );
        }
        true
    };
    let solution = ipopt::solve(&nlp, &ipopt_options, Some(&mut progress))?;
    let trajectory = Trajectory::from_variables(&nlp, &solution.x);
    let verification = verify(scenario, &trajectory);
    let optimal = solution.status == SolveStatus::SolveSucceeded;
    Ok(Plan {
        summary: PlanSummary {
            scenario: scenario.name.clone(),
            scenario_hash: scenario.hash.clone(),
            status: format!("{:?}", solution.status),
            optimal,
            iterations: solution.iterations,
            solve_seconds: solution.solve_seconds,
            warm_start_seconds,
            objective: solution.objective,
            final_time: trajectory.final_time(),
            knots: scenario.problem.n + 1,
            variables: nlp.layout.n_vars,
            constraints: nlp.rows.m,
            scheme: format!(
                "{} classic 4th-order Runge-Kutta steps per interval, inputs held over each interval",
                crate::nlp::SUBSTEPS
            ),
            solves: 1,
            acceptance: Acceptance::of(scenario),
            verification,
        },
        trajectory,
        status: solution.status,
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
pub fn build_nlp(
    scenario: &Scenario,
    spec: &NlpSpec,
    initial: &Trajectory,
    prune: Option<f64>,
) -> ObcaNlp {
    let placed = |knots: [(usize, f64); 2], body: usize| {
        let mut x = quadload_physics::State::zeros();
        for (k, weight) in knots {
            x += initial.states[k] * weight;
        }
        let kind = spec.bodies[body].kind;
        let (center, angle) = crate::nlp::body_pose(kind, &spec.params, &x);
        match kind {
            BodyKind::Quadrotor => scenario.quad_body.placed(center, angle),
            BodyKind::Load => scenario.load_body.placed(center, angle),
            BodyKind::Link => scenario.link_body.placed(center, angle),
        }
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
pub fn initial_trajectory(scenario: &Scenario, spec: &NlpSpec) -> Result<Trajectory, PlanError> {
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

/// Everything needed to rebuild the first NLP `plan` solves in another tool (the CasADi
/// comparison under `bench/`): layout, data, bounds and the warm start.
pub fn export_nlp(
    scenario: &Scenario,
    options: &PlanOptions,
) -> Result<serde_json::Value, PlanError> {
    use quadload_ipopt::Problem;
    let spec = nlp_spec(scenario, options.midpoints);
    let initial = initial_trajectory(scenario, &spec)?;
    let nlp = build_nlp(scenario, &spec, &initial, options.prune_distance);
    let (n, m) = (nlp.num_variables(), nlp.num_constraints());
    let (mut xl, mut xu, mut gl, mut gu) = (
        vec![f64::NEG_INFINITY; n],
        vec![f64::INFINITY; n],
        vec![0.0; m],
        vec![0.0; m],
    );
    nlp.bounds(&mut xl, &mut xu, &mut gl, &mut gu);
    let finite =
        |v: Vec<f64>| -> Vec<f64> { v.into_iter().map(|x| x.clamp(-1e20, 1e20)).collect() };
    let params = &spec.params;
    let blocks: Vec<serde_json::Value> = nlp
        .dual_blocks()
        .map(|(knots, body, obstacle, lambda, mu)| {
            let body_spec = &spec.bodies[body];
            let obstacle_spec = &spec.obstacles[obstacle];
            serde_json::json!({
                "knots": knots,
                "body": match body_spec.kind { BodyKind::Quadrotor => "quadrotor", BodyKind::Load => "load", BodyKind::Link => "link" },
                "G": body_spec.g_matrix, "g": body_spec.g_vector, "A": obstacle_spec.a, "b": obstacle_spec.b,
                "lambda": lambda, "mu": mu,
            })
        })
        .collect();
    Ok(serde_json::json!({
        "scenario": scenario.name,
        "n": spec.n,
        "layout": { "x0": nlp.layout.x0, "u0": nlp.layout.u0, "duals0": nlp.layout.duals0, "n_vars": n },
        "rows": { "dynamics": nlp.rows.dynamics, "path": nlp.rows.path, "n_path": nlp.rows.n_path,
                  "world": nlp.rows.world, "n_world": nlp.rows.n_world, "obca": nlp.rows.obca, "m": m },
        "params": { "m_Q": params.m_q, "m_L": params.m_l, "l": params.l, "J_Q": params.j_q, "l_Q": params.l_q, "g": params.g },
        "q1": spec.q1, "q2": spec.q2, "R": spec.r,
        "hover": quadload_physics::taut::hover_input(params).as_slice(),
        "substeps": crate::nlp::SUBSTEPS,
        "blocks": blocks,
        "z0": nlp.initial(),
        "xl": finite(xl), "xu": finite(xu), "gl": finite(gl), "gu": finite(gu),
        "ipopt": { "tol": scenario.solver.tol, "max_iter": scenario.solver.max_iter, "mu_strategy": "adaptive", "linear_solver": "mumps" },
    }))
}
