//! From a scenario to a verified plan: warm starts along several routes, the NLP, IPOPT,
//! verification, the best accepted plan.
//!
//! [`plan`] asks the search for up to [`PlanOptions::starts`] routes of distinct homotopy
//! classes (or takes the scenario's waypoints first), drops routes much longer than the
//! shortest ([`PlanOptions::start_length_ratio`]), solves every remaining start (in-process one
//! after another, or [`PlanOptions::workers`] at a time in child processes with a
//! [`WorkerCommand`]), verifies each and keeps the accepted plan of lowest objective.
//! [`PlanSummary::starts`] reports every start.

use std::time::{Duration, Instant};

use serde::Serialize;

use quadload_physics::Link;

use crate::scenario::Scenario;
use crate::search;
use crate::solve::SolveSettings;
pub use crate::solve::{
    build_nlp, initial_trajectory, nlp_spec, solve_start, PlanError, Solved, LINK_PRUNE_DISTANCE,
};
use crate::trajectory::Trajectory;
use crate::vehicle::{search_configuration, PlannedVehicle};
pub use crate::verify::Acceptance;
use crate::verify::{verify, Verification};
use crate::warm::{self, Waypoint};
use crate::worker::{self, Job, Outcome, WorkerCommand};
use quadload_ipopt::{OptionValue, Options, SolveStatus};

/// How to plan.
#[derive(Clone, Debug)]
pub struct PlanOptions {
    /// Also impose the collision constraints between knots, at 1/3 and 2/3 of every interval
    /// ([`crate::nlp::BETWEEN_KNOT_SITES`]; default true).
    pub midpoints: bool,
    /// IPOPT options (the scenario's `[solver]` table is applied on top); by default IPOPT's
    /// defaults with MUMPS ordering by SCOTCH ([`MUMPS_PIVOT_ORDER`]).
    pub ipopt: Options,
    /// Print one progress line every this many iterations to stderr (0: none).
    pub progress_every: usize,
    /// Impose collision constraints only where a body is within this distance (m) of an
    /// obstacle on the warm start; if the verified plan then comes closer than `d_min`
    /// anywhere, it is solved again with every constraint. `None`: every constraint at once.
    pub prune_distance: Option<f64>,
    /// Warm starts to solve at most (at least 1; default [`DEFAULT_STARTS`]): the scenario's
    /// waypoints if it has any, then routes of distinct homotopy classes from the search.
    pub starts: usize,
    /// Searched routes longer than this factor times the shortest one are not solved
    /// (reported as skipped); default [`DEFAULT_START_LENGTH_RATIO`].
    pub start_length_ratio: f64,
    /// Starts solved at the same time, each in its own child process, when `worker` is set
    /// (default 2). The result does not depend on it.
    pub workers: usize,
    /// The worker program; `None`: starts are solved in this process, one after another.
    pub worker: Option<WorkerCommand>,
    /// A worker still running after this long is killed and its start reported failed
    /// (default 300 s).
    pub start_timeout: Duration,
    /// One line per start on stderr (default false).
    pub report_starts: bool,
    /// Wall time for all of planning (`None`, the default: no limit; `quadload plan` gives
    /// [`DEFAULT_TIME_BUDGET`]): past it IPOPT is stopped, no repair round and no start is
    /// begun, and the best plan accepted by then is kept (none: the world is refused, naming
    /// the budget). A plan that meets the budget depends on the machine's speed and load, so
    /// the library, the demo and the sweeps plan without one (their plans are the same on
    /// every machine), and a budget is for an interactive user who wants an answer in time.
    pub time_budget: Option<Duration>,
}

/// MUMPS's fill-reducing ordering for the planner's KKT systems: SCOTCH (`mumps_pivot_order`
/// 3). Against MUMPS's automatic choice (7) it halves the time per iteration on the window
/// scenario (8.6 against 16.5-19 ms of IPOPT's CPU time, Debian's MUMPS 5.5.1) and shortens
/// every shipped scenario's plan but the beam's; the iterates differ (the window's first start:
/// 118 iterations against 99), the optima agree.
pub const MUMPS_PIVOT_ORDER: i64 = 3;

/// The time budget of `quadload plan` ([`PlanOptions::time_budget`]): a world is planned or
/// refused within 10 s, with room left for the check and the output.
pub const DEFAULT_TIME_BUDGET: Duration = Duration::from_millis(9000);

/// Default [`PlanOptions::starts`].
pub const DEFAULT_STARTS: usize = 4;
/// Default [`PlanOptions::start_length_ratio`].
pub const DEFAULT_START_LENGTH_RATIO: f64 = 1.25;

impl PlanOptions {
    /// What solving one start needs of these options, to end by `deadline`.
    pub fn solve_settings(&self, deadline: Option<Instant>) -> SolveSettings<'_> {
        SolveSettings {
            midpoints: self.midpoints,
            ipopt: &self.ipopt,
            progress_every: self.progress_every,
            prune_distance: self.prune_distance,
            deadline,
        }
    }
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            midpoints: true,
            ipopt: Options::default().with("mumps_pivot_order", MUMPS_PIVOT_ORDER),
            progress_every: 0,
            prune_distance: Some(1.0),
            starts: DEFAULT_STARTS,
            start_length_ratio: DEFAULT_START_LENGTH_RATIO,
            workers: 2,
            worker: None,
            start_timeout: Duration::from_secs(300),
            report_starts: false,
            time_budget: None,
        }
    }
}

/// One warm start and how it ended, as `plan.json` lists it.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct StartReport {
    /// 0-based; the order in which starts are tried.
    pub index: usize,
    /// `"waypoints"` (the scenario's) or `"search"`.
    pub source: String,
    /// The homotopy class of the route ([`search::Route::signature`]).
    pub signature: String,
    /// Length of the route (m, configuration metric of the search; positions only for
    /// the scenario's waypoints).
    pub route_length: f64,
    /// IPOPT's status, `"Skipped"` (route too long) or `"Failed"` (see `message`).
    pub status: String,
    /// Optimal and verified (no [`PlanSummary::rejection`]).
    pub accepted: bool,
    /// Why the start was skipped, failed or rejected.
    pub message: Option<String>,
    pub objective: Option<f64>,
    pub final_time: Option<f64>,
    pub iterations: Option<usize>,
    pub solve_seconds: Option<f64>,
    /// IPOPT solves of the start: 1, and one more per repair round.
    pub solves: Option<usize>,
    /// What each repair round backed off ([`crate::repair`]): the shortfalls found on the
    /// solve before it, in the world's words.
    pub repairs: Vec<String>,
    /// The plan written (the accepted start of lowest objective).
    pub chosen: bool,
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
    /// IPOPT solves: 1, and one more per repair round ([`crate::repair`]).
    pub solves: usize,
    /// What each repair round backed off (see [`StartReport::repairs`]).
    pub repairs: Vec<String>,
    /// Why IPOPT did not reach an optimal solution, in the world's terms; `None` when it
    /// did.
    pub diagnosis: Option<String>,
    /// What the verified plan must show to be accepted ([`PlanSummary::rejection`]).
    pub acceptance: Acceptance,
    pub verification: Verification,
    /// Every warm start tried, in order; the fields above are those of the chosen one.
    pub starts: Vec<StartReport>,
    /// Child processes used at a time (0: solved in-process).
    pub workers: usize,
    /// Wall time of the whole planning (search, every start, verification) (s).
    pub wall_seconds: f64,
}

impl PlanSummary {
    /// Why a solved plan of the quadrotor with a load is not accepted as a reference, if it
    /// is not.
    pub fn rejection(&self, link: Link) -> Option<String> {
        self.rejection_with(link == Link::Cable)
    }

    /// Why a solved plan is not accepted as a reference, if it is not: the
    /// [`Acceptance`] limits (a cable has a minimum tension there) and no slack cable.
    pub fn rejection_of(&self) -> Option<String> {
        self.rejection_with(self.acceptance.t_min.is_some())
    }

    fn rejection_with(&self, cable: bool) -> Option<String> {
        let verification = &self.verification;
        if !self.optimal {
            return Some(format!(
                "IPOPT did not reach an optimal solution (status {}, {} iterations){}",
                self.status,
                self.iterations,
                self.diagnosis
                    .as_ref()
                    .map(|why| format!(": {why}"))
                    .unwrap_or_default()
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
                let when =
                    if verification.min_tension_at_knots < verification.min_tension_between_knots {
                        "at a knot".to_string()
                    } else {
                        format!("at t = {:.3} s", verification.min_tension_time)
                    };
                return Some(format!(
                    "the cable tension falls to {least:.4e} N {when}, below T_min = {t_min:.4e} N"
                ));
            }
        }
        if verification.goal_error > 1e-6 {
            return Some(format!(
                "the goal is missed by {:.3e}",
                verification.goal_error
            ));
        }
        if cable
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

pub struct Plan<const NX: usize = 8, const NU: usize = 2> {
    pub summary: PlanSummary,
    pub trajectory: Trajectory<NX, NU>,
    pub status: SolveStatus,
}

impl<const NX: usize, const NU: usize> Plan<NX, NU> {
    /// The planned reference, as the controllers take it.
    pub fn reference(&self) -> quadload_reference::Reference<NX, NU> {
        self.trajectory.reference()
    }
}

/// A warm start: where it comes from and its path.
#[derive(Clone, Debug, PartialEq)]
pub struct Start {
    pub source: String,
    pub signature: String,
    pub length: f64,
    pub waypoints: Vec<Waypoint>,
    /// Why it is not solved (too long a route), if it is not.
    pub skip: Option<String>,
}

/// The warm starts of a scenario, in order: its waypoints if it has any, then the routes of
/// the search (a failed search is an error only without waypoints), at most
/// `options.starts`; a searched route longer than `start_length_ratio` times the shortest
/// one found before it is marked skipped.
pub fn starts<V: PlannedVehicle<NX, NU, NR>, const NX: usize, const NU: usize, const NR: usize>(
    scenario: &Scenario<V, NX, NU>,
    options: &PlanOptions,
) -> Result<Vec<Start>, PlanError> {
    starts_with(scenario, options, &mut |_, _| {})
}

/// As [`starts`], calling `on_start(index, start)` as soon as each start is known.
pub fn starts_with<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    scenario: &Scenario<V, NX, NU>,
    options: &PlanOptions,
    on_start: &mut dyn FnMut(usize, &Start),
) -> Result<Vec<Start>, PlanError> {
    let wanted = options.starts.max(1);
    let mut starts = Vec::new();
    let mut known: Vec<Vec<[f64; 3]>> = Vec::new();
    if let Some(points) = &scenario.waypoints {
        let waypoints: Vec<Waypoint> = points
            .iter()
            .map(|point| Waypoint {
                y: point[0],
                z: point[1],
                phi_l: None,
            })
            .collect();
        let [py, pz] = V::POSITION;
        let mut path = vec![[scenario.start[py], scenario.start[pz]]];
        path.extend(points.iter().copied());
        path.push([scenario.goal[py], scenario.goal[pz]]);
        let length = path
            .windows(2)
            .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
            .sum();
        // The path as configurations, the cable angle as the warm start sets it.
        let spec = nlp_spec(scenario, false);
        let initial = warm::initial_trajectory(&spec, &waypoints);
        let configs: Vec<[f64; 3]> = initial
            .states
            .iter()
            .map(search_configuration::<V, NX, NU, NR>)
            .collect();
        let start = Start {
            source: "waypoints".into(),
            signature: search::signature(scenario, &configs),
            length,
            waypoints,
            skip: None,
        };
        on_start(0, &start);
        starts.push(start);
        known.push(configs);
    }
    if starts.len() < wanted {
        let offset = starts.len();
        let mut shortest = f64::INFINITY;
        let mut searched: Vec<Start> = Vec::new();
        let mut on_route = |route: &search::Route| {
            shortest = shortest.min(route.length);
            let ratio = route.length / shortest;
            let skip = (ratio > options.start_length_ratio).then(|| {
                format!(
                    "route {:.2} times as long as the shortest (limit {:.2})",
                    ratio, options.start_length_ratio
                )
            });
            let start = Start {
                source: "search".into(),
                signature: route.signature.clone(),
                length: route.length,
                waypoints: route.waypoints.clone(),
                skip,
            };
            on_start(offset + searched.len(), &start);
            searched.push(start);
        };
        match search::routes_with(scenario, wanted - offset, &known, &mut on_route) {
            Ok(_) => {}
            Err(e @ search::SearchError::NoPath(_)) if starts.is_empty() => {
                return Err(PlanError::NoRoute {
                    search: e,
                    why: crate::explain::no_route(scenario),
                })
            }
            Err(e) if starts.is_empty() => return Err(e.into()),
            Err(_) => {}
        }
        starts.extend(searched);
    }
    Ok(starts)
}

/// Why a start was not solved: the time budget was spent before it.
fn budget_spent(options: &PlanOptions) -> String {
    format!(
        "not solved: the planning budget of {:.1} s was spent before this start",
        options.time_budget.unwrap_or_default().as_secs_f64()
    )
}

/// The options a start is solved with: IPOPT's log file of start `i > 0` gets `.start<i>`
/// appended to its name.
fn start_ipopt(options: &Options, index: usize) -> Options {
    let mut ipopt = options.clone();
    if index > 0 {
        if let Some(path) = &ipopt.output_file {
            let mut name = path.as_os_str().to_owned();
            name.push(format!(".start{index}"));
            ipopt.output_file = Some(name.into());
        }
    }
    ipopt
}

/// Plans a scenario from every start and keeps the best accepted plan. IPOPT failures are
/// not errors: they come back with their status, and the caller decides what to write.
pub fn plan<V: PlannedVehicle<NX, NU, NR>, const NX: usize, const NU: usize, const NR: usize>(
    scenario: &Scenario<V, NX, NU>,
    options: &PlanOptions,
) -> Result<Plan<NX, NU>, PlanError> {
    let started = Instant::now();
    let deadline = options.time_budget.map(|budget| started + budget);
    let spec = nlp_spec(scenario, options.midpoints);
    let name = &scenario.name;
    let report = |i: usize, start: &Start, outcome: &Result<Plan<NX, NU>, String>| {
        if !options.report_starts {
            return;
        }
        match outcome {
            Ok(plan) => {
                let s = &plan.summary;
                eprintln!(
                    "plan {name}: start {i} ({} {}): {} in {} iterations, {:.3} s; objective {:.6}, final time {:.3} s{}",
                    start.source,
                    start.signature,
                    s.status,
                    s.iterations,
                    s.solve_seconds,
                    s.objective,
                    s.final_time,
                    match s.rejection_of() {
                        None => String::new(),
                        Some(why) => format!("; rejected: {why}"),
                    }
                );
            }
            Err(message) => eprintln!(
                "plan {name}: start {i} ({} {}): failed: {message}",
                start.source, start.signature
            ),
        }
    };
    let mut outcomes: Vec<Option<Result<Plan<NX, NU>, String>>> = Vec::new();
    let (starts, search_seconds, used_workers) = match &options.worker {
        Some(command) => {
            if !worker::text_matches(scenario, &command.scenario_text) {
                return Err(PlanError::WorkerScenario {
                    text: crate::scenario::fnv1a64(command.scenario_text.as_bytes()),
                    scenario: scenario.hash.clone(),
                });
            }
            // Each start goes to a worker as soon as it is known, while the search goes on;
            // the search has a core of its own until it ends.
            let searching = options.workers.saturating_sub(1).max(1);
            let mut pool = worker::Pool::new(command, searching, options.start_timeout);
            let mut known: Vec<Start> = Vec::new();
            let mut finished: Vec<(usize, Outcome<NX, NU>)> = Vec::new();
            let mut collect = |i: usize, outcome: Outcome<NX, NU>| finished.push((i, outcome));
            let starts = starts_with(scenario, options, &mut |i, start| {
                known.push(start.clone());
                if start.skip.is_none() {
                    let job = Job {
                        scenario_text: command.scenario_text.clone(),
                        origin: scenario.name.clone(),
                        start: i,
                        waypoints: start.waypoints.clone(),
                        midpoints: options.midpoints,
                        prune_distance: options.prune_distance,
                        progress_every: options.progress_every,
                        ipopt: start_ipopt(&options.ipopt, i),
                        deadline: deadline.map(worker::unix_time),
                    };
                    pool.submit(i, job, &mut collect);
                }
                pool.poll(&mut collect);
            });
            let search_seconds = started.elapsed().as_secs_f64();
            let starts = match starts {
                Ok(starts) => starts,
                Err(e) => {
                    pool.wait_all(&mut collect);
                    return Err(e);
                }
            };
            outcomes.resize_with(starts.len(), || None);
            let mut record = |i: usize, outcome: Outcome<NX, NU>| {
                let plan = match outcome {
                    Outcome::Solved(solved) => Ok(summarize(scenario, &solved)),
                    Outcome::Failed(message) => Err(message),
                };
                report(i, &starts[i], &plan);
                outcomes[i] = Some(plan);
            };
            for (i, outcome) in finished.drain(..) {
                record(i, outcome);
            }
            pool.set_workers(options.workers, &mut record);
            pool.wait_all(&mut record);
            let solved = starts.iter().filter(|s| s.skip.is_none()).count();
            let used = options.workers.max(1).min(solved.max(1));
            (starts, search_seconds, used)
        }
        None => {
            let starts = starts(scenario, options)?;
            let search_seconds = started.elapsed().as_secs_f64();
            outcomes.resize_with(starts.len(), || None);
            for (i, start) in starts.iter().enumerate() {
                if start.skip.is_some() {
                    continue;
                }
                if deadline.is_some_and(|d| Instant::now() >= d) {
                    outcomes[i] = Some(Err(budget_spent(options)));
                    continue;
                }
                let mut start_options = options.clone();
                start_options.ipopt = start_ipopt(&options.ipopt, i);
                let initial = warm::initial_trajectory(&spec, &start.waypoints);
                let plan = solve_start(
                    scenario,
                    &spec,
                    &initial,
                    &start_options.solve_settings(deadline),
                    i,
                )
                .map(|solved| summarize(scenario, &solved))
                .map_err(|e| e.to_string());
                report(i, start, &plan);
                outcomes[i] = Some(plan);
            }
            (starts, search_seconds, 0)
        }
    };
    // The accepted plan of lowest objective (the first on ties); without one, the first
    // start that gave a trajectory.
    let best = outcomes
        .iter()
        .enumerate()
        .filter_map(|(i, o)| match o {
            Some(Ok(p)) if p.summary.rejection_of().is_none() => Some((i, p.summary.objective)),
            _ => None,
        })
        .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
        .map(|(i, _)| i)
        .or_else(|| outcomes.iter().position(|o| matches!(o, Some(Ok(_)))));
    let reports: Vec<StartReport> = starts
        .iter()
        .enumerate()
        .map(|(i, start)| {
            let mut r = StartReport {
                index: i,
                source: start.source.clone(),
                signature: start.signature.clone(),
                route_length: start.length,
                status: "Skipped".into(),
                accepted: false,
                message: start.skip.clone(),
                objective: None,
                final_time: None,
                iterations: None,
                solve_seconds: None,
                solves: None,
                repairs: Vec::new(),
                chosen: best == Some(i),
            };
            match &outcomes[i] {
                Some(Ok(p)) => {
                    let s = &p.summary;
                    let why = s.rejection_of();
                    r.status = s.status.clone();
                    r.accepted = why.is_none();
                    r.message = why;
                    r.objective = Some(s.objective);
                    r.final_time = Some(s.final_time);
                    r.iterations = Some(s.iterations);
                    r.solve_seconds = Some(s.solve_seconds);
                    r.solves = Some(s.solves);
                    r.repairs = s.repairs.clone();
                }
                Some(Err(message)) => {
                    r.status = "Failed".into();
                    r.message = Some(message.clone());
                }
                None => {}
            }
            r
        })
        .collect();
    let Some(best) = best else {
        let messages: Vec<String> = reports
            .iter()
            .map(|r| {
                format!(
                    "start {}: {}",
                    r.index,
                    r.message.clone().unwrap_or_default()
                )
            })
            .collect();
        return Err(PlanError::AllStartsFailed(messages.join("; ")));
    };
    let mut result = match outcomes[best].take() {
        Some(Ok(plan)) => plan,
        _ => unreachable!("the best start has a plan"),
    };
    result.summary.warm_start_seconds += search_seconds;
    result.summary.starts = reports;
    result.summary.workers = used_workers;
    result.summary.wall_seconds = started.elapsed().as_secs_f64();
    Ok(result)
}

/// The verified plan of a solved start (no starts listed yet).
pub fn summarize<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    scenario: &Scenario<V, NX, NU>,
    solved: &Solved<NX, NU>,
) -> Plan<NX, NU> {
    let verification = solved
        .verification
        .clone()
        .unwrap_or_else(|| verify(scenario, &solved.trajectory));
    Plan {
        summary: PlanSummary {
            scenario: scenario.name.clone(),
            scenario_hash: scenario.hash.clone(),
            status: format!("{:?}", solved.status),
            optimal: solved.status == SolveStatus::SolveSucceeded,
            iterations: solved.iterations,
            solve_seconds: solved.solve_seconds,
            warm_start_seconds: solved.warm_start_seconds,
            objective: solved.objective,
            final_time: solved.trajectory.final_time(),
            knots: scenario.problem.n + 1,
            variables: solved.variables,
            constraints: solved.constraints,
            scheme: format!(
                "{} classic 4th-order Runge-Kutta steps per interval, inputs held over each interval",
                crate::nlp::SUBSTEPS
            ),
            solves: solved.solves,
            repairs: solved.repairs.clone(),
            diagnosis: solved.diagnosis.clone(),
            acceptance: Acceptance::of(scenario),
            verification,
            starts: Vec::new(),
            workers: 0,
            wall_seconds: 0.0,
        },
        trajectory: solved.trajectory.clone(),
        status: solved.status,
    }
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
    // The options the planner adds to IPOPT's defaults (the MUMPS ordering), so that the other
    // tool can be given the same.
    let extra: serde_json::Map<String, serde_json::Value> = options
        .ipopt
        .extra
        .iter()
        .map(|(name, value)| {
            let value = match value {
                OptionValue::Int(i) => serde_json::json!(i),
                OptionValue::Num(x) => serde_json::json!(x),
                OptionValue::Str(s) => serde_json::json!(s),
            };
            (name.clone(), value)
        })
        .collect();
    let blocks: Vec<serde_json::Value> = nlp
        .dual_blocks()
        .map(|(knots, body, obstacle, lambda, mu)| {
            let body_spec = &spec.bodies[body];
            let obstacle_spec = &spec.obstacles[obstacle];
            serde_json::json!({
                "knots": knots,
                "body": body_spec.kind.name(),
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
        "ipopt": { "tol": scenario.solver.tol, "max_iter": scenario.solver.max_iter, "mu_strategy": "adaptive", "linear_solver": "mumps",
                   "extra": extra },
    }))
}
