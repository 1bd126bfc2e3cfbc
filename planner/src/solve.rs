//! One start: the NLP of a scenario, one IPOPT solve from a warm start (with the collision
//! constraints pruned around it, and once more with all of them if the verified result comes
//! too close), as the pipeline ([`crate::plan`]) and a worker process ([`crate::worker`])
//! both run it. Nothing here knows about several starts or processes.

use std::cell::RefCell;
use std::collections::{HashMap, HashSet};
use std::time::Instant;

use nalgebra::SVector;

use crate::nlp::{
    block_key, BlockKey, BodyKind, BodySpec, Margins, NlpSpec, ObcaNlp, ObstacleSpec,
};
use crate::repair::{back_off, shortfalls, Limit, REPAIR_ROUNDS};
use crate::scenario::Scenario;
use crate::search;
use crate::trajectory::Trajectory;
use crate::vehicle::PlannedVehicle;
use crate::verify::{dense_check, Acceptance, Verification};
use crate::warm::{self, Waypoint};
use crate::world::ObstacleIndex;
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
    /// IPOPT is stopped, and no repair round started, past this instant.
    pub deadline: Option<Instant>,
}

#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    #[error("warm start: {0}")]
    Search(#[from] search::SearchError),
    /// The search found no route; `why` says what blocks it ([`crate::explain::no_route`]).
    #[error("warm start: {search}; {why}")]
    NoRoute {
        search: search::SearchError,
        why: String,
    },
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
        // The margins enter as the limits themselves: the rows (each body's margin on its
        // blocks), the repair and the acceptance ([`crate::verify::Acceptance::of`]) all
        // hold d_min + margin.
        BodySpec {
            kind,
            g_matrix,
            g_vector,
            clearance_margin: scenario.margins.of(kind),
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
        t_min: scenario
            .params
            .t_min(scenario.bounds.t_min)
            .map(|t_min| t_min + scenario.margins.tension),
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
    /// IPOPT iterations over every solve of the start.
    pub iterations: usize,
    pub solve_seconds: f64,
    pub warm_start_seconds: f64,
    pub objective: f64,
    pub variables: usize,
    pub constraints: usize,
    /// IPOPT solves: 1, and one more per repair round.
    pub solves: usize,
    /// What each repair round backed off, in the world's words: the shortfalls the
    /// independent check found on the solve before it (empty: the first solve passed).
    #[serde(default)]
    pub repairs: Vec<String>,
    /// Why IPOPT did not reach an optimal solution, from its last iterate in the world's
    /// terms ([`crate::explain::last_iterate`]); for an optimal solve the independent check
    /// still finds short, why the repair stopped (budget, rounds, nothing left to back off);
    /// `None` otherwise.
    #[serde(default)]
    pub diagnosis: Option<String>,
    /// The verification of `trajectory` (the repair needs it), so that the plan is not
    /// verified twice; not carried from a worker process.
    #[serde(skip)]
    pub verification: Option<Verification>,
}

/// Solves one start from `initial`: with the collision constraints pruned to
/// `options.prune_distance` around it, then, while the independent check finds a limit
/// missed between knots and the repair budget lasts ([`crate::repair`]), again from the last
/// solution with the rows around each shortfall backed off and the collision constraints
/// kept near the last solution too. `start` names the start in progress lines.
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
    let limits = Acceptance::of(scenario);
    let n = spec.n;
    let reach = options.prune_distance;
    let first = Pruning::within(reach, vec![initial], None);
    let mut nlp = build_nlp_pruned(scenario, spec, initial, first.as_ref(), &HashMap::new());
    let mut margins = Margins::default();
    let mut repairs = Vec::new();
    let (mut iterations, mut solve_seconds, mut solves) = (0, 0.0, 0);
    let mut per_solve = Vec::new();
    // The last solve the check found short, for a repair round the budget stops.
    let mut last_checked: Option<Solved<NX, NU>> = None;
    loop {
        let (mut solved, solution) = solve_once(scenario, &nlp, options, start, solves > 0)?;
        let z = &solution.x;
        per_solve.push(solved.iterations);
        solves += 1;
        iterations += solved.iterations;
        solve_seconds += solved.solve_seconds;
        let done = |mut solved: Solved<NX, NU>, repairs: Vec<String>| {
            solved.iterations = iterations;
            solved.solve_seconds = solve_seconds;
            solved.solves = solves;
            solved.repairs = repairs;
            // Everything but IPOPT's own time counts as warm start (NLP, duals, checks).
            solved.warm_start_seconds = (started.elapsed().as_secs_f64() - solve_seconds).max(0.0);
            solved
        };
        if solved.status != SolveStatus::SolveSucceeded {
            let stopped = solved.status == SolveStatus::UserRequestedStop
                && options.deadline.is_some_and(|d| Instant::now() >= d);
            if let (true, Some(mut checked)) = (stopped, last_checked.take()) {
                // A repair round the budget stopped: its last iterate says less than the
                // shortfall the round set out to fix.
                checked.diagnosis = Some(format!(
                    "the planning budget ran out during repair round {}",
                    solves - 1
                ));
                return Ok(done(checked, repairs));
            }
            let why = crate::explain::last_iterate(scenario, &nlp, z, !stopped);
            solved.diagnosis = Some(if stopped {
                format!("stopped when the planning budget ran out; {why}")
            } else {
                why
            });
            return Ok(done(solved, repairs));
        }
        let check = dense_check(scenario, &solved.trajectory);
        solved.verification = Some(check.summary(|i| scenario.obstacles[i].name.clone()));
        let found = shortfalls(&check, &limits);
        // A round is begun whenever time is left: its IPOPT stops at the deadline, and a
        // round stopped there gives back this solve's shortfall (above). (A rule keeping
        // half the time spent on the start in hand refused, under load, plans that one
        // round of 10 iterations would have repaired: the time spent is mostly the first
        // solve and its warm start, which a round does not repeat.)
        let out_of_time = options.deadline.is_some_and(|d| Instant::now() >= d);
        if found.is_empty() || solves > REPAIR_ROUNDS || out_of_time {
            if !found.is_empty() {
                // A refusal for want of time must say so: the world may have a plan.
                solved.diagnosis = Some(if out_of_time {
                    format!("the planning budget left no time for repair round {solves}")
                } else {
                    format!("still missed after {REPAIR_ROUNDS} repair rounds")
                });
            }
            return Ok(done(solved, repairs));
        }
        let grew = back_off(&mut margins, &found, n);
        let kept = Kept::of(&nlp);
        let before = (kept.blocks.len(), kept.world.len());
        let next_pruning = Pruning::within(reach, vec![&solved.trajectory], Some(kept));
        let duals = warm::solved_duals(&nlp, z);
        let mut next = build_nlp_pruned(
            scenario,
            spec,
            &solved.trajectory,
            next_pruning.as_ref(),
            &duals,
        );
        let after = Kept::of(&next);
        if !grew && (after.blocks.len(), after.world.len()) == before {
            solved.diagnosis = Some("the repair found nothing more to back off".into());
            return Ok(done(solved, repairs));
        }
        let names = |i: usize| scenario.obstacles[i].name.clone();
        let mut words: Vec<String> = found
            .iter()
            .filter(|s| !matches!(s.limit, Limit::PitchRate | Limit::Goal))
            .take(3)
            .map(|s| s.describe(&check.bodies, names))
            .collect();
        if found.len() > 3 {
            words.push(format!("{} more", found.len() - 3));
        }
        repairs.push(format!(
            "after {} iterations: {}",
            per_solve.last().copied().unwrap_or(0),
            words.join("; ")
        ));
        // From the last primal-dual point: on the repair cases of the generated worlds the
        // re-solve takes 40 iterations in all against 63 from the primal point alone.
        let (zl, zu, l) = warm::carried_multipliers(
            &nlp,
            (
                &solution.z_lower,
                &solution.z_upper,
                &solution.constraint_multipliers,
            ),
            &next,
        );
        next.set_initial_multipliers(zl, zu, l);
        nlp = next;
        nlp.set_margins(margins.clone());
        last_checked = Some(solved);
    }
}

/// IPOPT's `warm_start_*_push` and `*_frac` for a re-solve from the last solution's
/// primal-dual point: how far inside its bounds the point is pushed. On the repair cases of
/// the generated worlds 1e-3 took 6 to 13 iterations, 1e-6 8 to 31 and 1e-8 6 to 46 (the
/// tightened rows leave the old point a little outside).
const WARM_PUSH: f64 = 1e-3;

/// One IPOPT solve of `nlp`, stopped at `options.deadline`; `warm`: from the multipliers
/// `nlp` carries (a repair's re-solve). The solution too.
fn solve_once<V: PlannedVehicle<NX, NU, NR>, const NX: usize, const NU: usize, const NR: usize>(
    scenario: &Scenario<V, NX, NU>,
    nlp: &ObcaNlp<V, NX, NU, NR>,
    options: &SolveSettings<'_>,
    start: usize,
    warm: bool,
) -> Result<(Solved<NX, NU>, ipopt::Solution), PlanError> {
    let mut ipopt_options = options.ipopt.clone();
    if warm {
        for name in [
            "warm_start_bound_push",
            "warm_start_mult_bound_push",
            "warm_start_slack_bound_push",
            "warm_start_slack_bound_frac",
            "warm_start_bound_frac",
        ] {
            ipopt_options
                .extra
                .insert(0, (name.into(), WARM_PUSH.into()));
        }
    }
    ipopt_options.max_iter = scenario.solver.max_iter.max(1) as usize;
    ipopt_options.tol = scenario.solver.tol;
    ipopt_options.print_level = ipopt_options.print_level.max(scenario.solver.print_level);
    let every = options.progress_every;
    let name = scenario.name.clone();
    let deadline = options.deadline;
    let mut progress = |info: &IterationInfo| {
        if every > 0 && info.iteration.is_multiple_of(every) {
            eprintln!(
                "  plan {name} [start {start}]: iteration {:4}  objective {:.6e}  infeasibility {:.2e}  dual {:.2e}",
                info.iteration, info.objective, info.inf_pr, info.inf_du
            );
        }
        deadline.is_none_or(|deadline| Instant::now() < deadline)
    };
    let solution = ipopt::solve(nlp, &ipopt_options, Some(&mut progress))?;
    let solved = Solved {
        trajectory: Trajectory::from_variables(nlp, &solution.x),
        status: solution.status,
        iterations: solution.iterations,
        solve_seconds: solution.solve_seconds,
        warm_start_seconds: 0.0,
        objective: solution.objective,
        variables: nlp.layout.n_vars,
        constraints: nlp.rows.m,
        solves: 1,
        repairs: Vec::new(),
        diagnosis: None,
        verification: None,
    };
    Ok((solved, solution))
}

/// Pruning distance cap (m) for the link's collision constraints: the link's blocks are kept
/// where it comes within `min(prune, LINK_PRUNE_DISTANCE)` of an obstacle on the warm start
/// (its ends are inside the boxes, which have their own constraints). With 1 m, as for the
/// boxes, the pendulum took 114 iterations and the triangles 141; with 0.3 m 32 and 78, and
/// the window reaches objective 4.493 (with 0.5 m it stops at a local optimum of 5.014, a
/// faster plan that the MPC under a 3.8 N thrust limit cannot track). Verification checks the
/// link everywhere, and the repair adds the blocks near a solution that comes too close.
pub const LINK_PRUNE_DISTANCE: f64 = 0.3;

/// The collision blocks ([`BlockKey`]) and world-box rows (`(knot, body)`) an NLP keeps.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Kept {
    pub blocks: HashSet<BlockKey>,
    pub world: HashSet<(usize, usize)>,
}

impl Kept {
    /// What `nlp` keeps.
    pub fn of<V: PlannedVehicle<NX, NU, NR>, const NX: usize, const NU: usize, const NR: usize>(
        nlp: &ObcaNlp<V, NX, NU, NR>,
    ) -> Self {
        Self {
            blocks: nlp.keyed_blocks().map(|b| b.key).collect(),
            world: nlp.world_rows().collect(),
        }
    }
}

/// Which constraints an NLP keeps: the collision blocks where a body comes within `reach`
/// (m; the link: [`LINK_PRUNE_DISTANCE`] at most) of an obstacle at a site of one of the
/// `around` trajectories, the world-box rows where a box corner comes within `reach` of a
/// wall at a knot of one of them, and everything in `also`.
#[derive(Clone, Debug)]
pub struct Pruning<'a, const NX: usize, const NU: usize> {
    pub reach: f64,
    pub around: Vec<&'a Trajectory<NX, NU>>,
    pub also: Option<Kept>,
}

impl<'a, const NX: usize, const NU: usize> Pruning<'a, NX, NU> {
    /// The pruning to `reach` around `around`, keeping `also`; `None` (every constraint)
    /// without a reach.
    pub fn within(
        reach: Option<f64>,
        around: Vec<&'a Trajectory<NX, NU>>,
        also: Option<Kept>,
    ) -> Option<Self> {
        reach.map(|reach| Self {
            reach,
            around,
            also,
        })
    }
}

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
    let pruning = prune.map(|reach| Pruning {
        reach,
        around: vec![initial],
        also: None,
    });
    build_nlp_pruned(scenario, spec, initial, pruning.as_ref(), &HashMap::new())
}

/// A (site, body) pair: the site's part of a [`BlockKey`] and the body.
type SiteBody = (usize, usize, u64, usize);

/// The NLP of `pruning` (every constraint for `None`), warm-started from `initial` with the
/// duals of `known` where it has them ([`warm::initial_point_reusing`]).
pub fn build_nlp_pruned<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    scenario: &Scenario<V, NX, NU>,
    spec: &NlpSpec<V, NX, NU>,
    initial: &Trajectory<NX, NU>,
    pruning: Option<&Pruning<'_, NX, NU>>,
    known: &HashMap<BlockKey, Vec<f64>>,
) -> ObcaNlp<V, NX, NU, NR> {
    let mut nlp = match pruning {
        None => ObcaNlp::new(spec.clone()),
        Some(pruning) => {
            let world = scenario.world();
            let index = ObstacleIndex::new(
                &scenario.obstacles,
                scenario.bounds.world_y,
                scenario.bounds.world_z,
            );
            // The obstacles near each (site, body), found once per pair.
            let near: RefCell<HashMap<SiteBody, Vec<usize>>> = RefCell::new(HashMap::new());
            let placed = |traj: &Trajectory<NX, NU>, knots: [(usize, f64); 2], body: usize| {
                let mut x = SVector::<f64, NX>::zeros();
                for (k, weight) in knots {
                    x += traj.states[k] * weight;
                }
                world.body_polygon(spec.bodies[body].kind, &x)
            };
            let keep_block = |knots: [(usize, f64); 2], body: usize, obstacle: usize| {
                let key = block_key(knots, body, obstacle);
                if pruning
                    .also
                    .as_ref()
                    .is_some_and(|k| k.blocks.contains(&key))
                {
                    return true;
                }
                let reach = match spec.bodies[body].kind {
                    BodyKind::Link => pruning.reach.min(LINK_PRUNE_DISTANCE),
                    _ => pruning.reach,
                };
                let mut cache = near.borrow_mut();
                let list = cache.entry((key.0, key.1, key.2, body)).or_insert_with(|| {
                    let mut found = Vec::new();
                    let mut candidates = Vec::new();
                    for traj in &pruning.around {
                        let polygon = placed(traj, knots, body);
                        let (lo, hi) = polygon.bounding_box();
                        index.near(lo, hi, reach, &mut candidates);
                        found.extend(candidates.iter().copied().filter(|&o| {
                            crate::geometry::distance(&polygon, &scenario.obstacles[o].polygon)
                                < reach
                        }));
                    }
                    found.sort_unstable();
                    found.dedup();
                    found
                });
                list.binary_search(&obstacle).is_ok()
            };
            // World-box rows where a corner comes within `reach` of a wall.
            let keep_world = |k: usize, body: usize| {
                if pruning
                    .also
                    .as_ref()
                    .is_some_and(|kept| kept.world.contains(&(k, body)))
                {
                    return true;
                }
                let (y, z) = (spec.world_y, spec.world_z);
                pruning.around.iter().any(|traj| {
                    placed(traj, [(k, 1.0), (k, 0.0)], body)
                        .vertices()
                        .iter()
                        .any(|v| {
                            (v[0] - y[0])
                                .min(y[1] - v[0])
                                .min(v[1] - z[0])
                                .min(z[1] - v[1])
                                < pruning.reach
                        })
                })
            };
            ObcaNlp::with_blocks(spec.clone(), keep_block, keep_world)
        }
    };
    let z0 = warm::initial_point_reusing(&nlp, initial, known);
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
