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

use crate::scenario::Scenario;

mod export;
mod starts;
mod summary;

use crate::solve::SolveSettings;
pub use crate::solve::{
    build_nlp, initial_trajectory, nlp_spec, solve_start, PlanError, Solved, LINK_PRUNE_DISTANCE,
};
use crate::trajectory::Trajectory;
use crate::vehicle::PlannedVehicle;
use crate::verify::verify;
pub use crate::verify::Acceptance;
use crate::warm::{self};
use crate::worker::{self, Job, Outcome, WorkerCommand};
pub use export::export_nlp;
use quadload_ipopt::{Options, SolveStatus};
pub use starts::{starts, starts_with, Start};
pub use summary::{PlanSummary, StartReport};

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

/// The time budget of `quadload plan` ([`PlanOptions::time_budget`], counted by the CLI
/// from its start, the reading of the scenario included): a world is planned or refused
/// within 10 s, with room left for the workers' answers ([`WORKER_GRACE`]), the check and
/// the output.
pub const DEFAULT_TIME_BUDGET: Duration = Duration::from_millis(9000);

/// How long past the planning deadline a worker may still take to answer before it is
/// stopped and its start reported failed ([`worker::Pool::stop_at`]). A worker stopped by the
/// deadline answers within about 0.1 s on an idle machine; under a load of 8 on 2 cores the
/// whole tail after the deadline took up to 1.2 s on a map of 2000 obstacles.
pub const WORKER_GRACE: Duration = Duration::from_millis(400);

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
            // A worker still busy this long past the deadline (an iteration, the explanation
            // of a stopped start, its answer, all slowed by a loaded machine) is stopped, so
            // that the answer keeps its bound.
            pool.stop_at(deadline.map(|d| d + WORKER_GRACE));
            let mut known: Vec<Start> = Vec::new();
            let mut finished: Vec<(usize, Outcome<NX, NU>)> = Vec::new();
            let mut collect = |i: usize, outcome: Outcome<NX, NU>| finished.push((i, outcome));
            let starts = starts_with(scenario, options, deadline, &mut |i, start| {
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
                        margins: Some(scenario.margins),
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
            let starts = starts_with(scenario, options, deadline, &mut |_, _| {})?;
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
            margins: scenario.margins,
            envelope: scenario.envelope,
            verification,
            starts: Vec::new(),
            workers: 0,
            wall_seconds: 0.0,
        },
        trajectory: solved.trajectory.clone(),
        status: solved.status,
    }
}
