//! Solving one warm start in another process: the job and result protocol, the worker's
//! entry point [`run_worker`], and the parent's side ([`solve_in_workers`]).
//!
//! The system's IPOPT 3.11 with MUMPS is not known to be re-entrant, so solves that run at the
//! same time run in separate processes. A job is one JSON document on the worker's stdin: the
//! scenario's file text (the worker reads it again, so it solves exactly the parent's
//! scenario: the hashes must agree), the start's waypoints and the options. The worker writes
//! one line `RESULT_MARKER` + JSON ([`JobResult`]) to stdout; anything else there (IPOPT's
//! console log at a print level above 0) is passed on to the parent's stdout. Numbers cross as
//! JSON with `serde_json`'s `float_roundtrip`, so a start solved in a worker gives the same
//! trajectory, bit for bit, as one solved in-process.

use std::io::{BufRead, BufReader, Read, Write};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

use quadload_ipopt::Options;

use crate::robust::PlanMargins;
use crate::scenario::{fnv1a64, AnyScenario, ForVehicle, Scenario};
use crate::solve::{nlp_spec, solve_start, SolveSettings, Solved};
use crate::vehicle::PlannedVehicle;
use crate::warm::{self, Waypoint};

/// Start of the result line on a worker's stdout.
pub const RESULT_MARKER: &str = "quadload-plan-worker-result ";

/// The program (and its first arguments) that runs [`run_worker`] on its stdin and stdout,
/// e.g. the `quadload` executable with `plan-worker`.
#[derive(Clone, Debug, PartialEq)]
pub struct WorkerCommand {
    pub program: PathBuf,
    pub args: Vec<String>,
    /// The scenario's file text, sent to every worker; its FNV-1a hash must be the
    /// scenario's [`Scenario::hash`].
    pub scenario_text: String,
}

/// One start to solve.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Job {
    /// The scenario file's text and where it came from (for messages).
    pub scenario_text: String,
    pub origin: String,
    /// Index of the start (for progress lines and the IPOPT log name).
    pub start: usize,
    /// The warm-start path.
    pub waypoints: Vec<Waypoint>,
    pub midpoints: bool,
    pub prune_distance: Option<f64>,
    pub progress_every: usize,
    /// IPOPT's options (without the progress callback, which stays in the parent).
    pub ipopt: Options,
    /// When planning ends ([`crate::plan::PlanOptions::time_budget`]), as seconds since the
    /// Unix epoch ([`unix_time`]): a clock both processes read.
    #[serde(default)]
    pub deadline: Option<f64>,
    /// The parent's margins ([`Scenario::margins`]): the file's, or the ones `quadload plan`'s
    /// options set, which the text does not hold. Absent: the text's own.
    #[serde(default)]
    pub margins: Option<PlanMargins>,
}

/// `instant` as seconds since the Unix epoch, by this machine's clock.
pub fn unix_time(instant: Instant) -> f64 {
    let now = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64());
    let now_instant = Instant::now();
    match instant.checked_duration_since(now_instant) {
        Some(ahead) => now + ahead.as_secs_f64(),
        None => now - now_instant.duration_since(instant).as_secs_f64(),
    }
}

/// The instant of `unix` seconds since the epoch (see [`unix_time`]).
pub fn instant_of(unix: f64) -> Instant {
    let now = Instant::now();
    let ahead = unix - unix_time(now);
    if ahead >= 0.0 {
        now + Duration::from_secs_f64(ahead.min(1e9))
    } else {
        now.checked_sub(Duration::from_secs_f64((-ahead).min(1e9)))
            .unwrap_or(now)
    }
}

/// A worker's answer to one job (the trajectory of a vehicle with `NX` states and `NU`
/// inputs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum JobResult<const NX: usize = 8, const NU: usize = 2> {
    Solved(Box<Solved<NX, NU>>),
    /// The job could not be solved (bad job, IPOPT error); the message says why.
    Failed(String),
}

/// Why a worker could not run or answer a job.
#[derive(Debug, thiserror::Error)]
pub enum WorkerError {
    #[error("reading the job: {0}")]
    Read(#[source] std::io::Error),
    #[error("the job is not valid JSON: {0}")]
    Job(#[source] serde_json::Error),
    #[error("writing the result: {0}")]
    Write(#[source] std::io::Error),
    #[error("serializing the result: {0}")]
    Result(#[source] serde_json::Error),
}

/// Solves a job of the quadrotor with a load in this process.
pub fn solve_job(job: &Job) -> JobResult {
    match Scenario::from_str(&job.scenario_text, &job.origin) {
        Ok(mut scenario) => {
            if let Some(margins) = job.margins {
                scenario.margins = margins;
            }
            solve_job_for(&scenario, job)
        }
        Err(e) => JobResult::Failed(e.to_string()),
    }
}

/// Solves a job for `scenario` (read from the job's text).
pub fn solve_job_for<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    scenario: &Scenario<V, NX, NU>,
    job: &Job,
) -> JobResult<NX, NU> {
    let settings = SolveSettings {
        midpoints: job.midpoints,
        ipopt: &job.ipopt,
        progress_every: job.progress_every,
        prune_distance: job.prune_distance,
        deadline: job.deadline.filter(|t| t.is_finite()).map(instant_of),
    };
    let spec = nlp_spec(scenario, settings.midpoints);
    let initial = warm::initial_trajectory(&spec, &job.waypoints);
    match solve_start(scenario, &spec, &initial, &settings, job.start) {
        Ok(solved) => JobResult::Solved(Box::new(solved)),
        Err(e) => JobResult::Failed(e.to_string()),
    }
}

/// The JSON of the answer to a job of any vehicle.
struct Answer<'a>(&'a Job);

impl ForVehicle for Answer<'_> {
    type Output = Result<String, serde_json::Error>;
    fn run<V: PlannedVehicle<NX, NU, NR>, const NX: usize, const NU: usize, const NR: usize>(
        self,
        mut scenario: Scenario<V, NX, NU>,
    ) -> Self::Output {
        if let Some(margins) = self.0.margins {
            scenario.margins = margins;
        }
        serde_json::to_string(&solve_job_for(&scenario, self.0))
    }
}

/// The worker: reads one [`Job`] (JSON) from `reader`, solves it and writes the result line
/// (`RESULT_MARKER` + JSON of a [`JobResult`]) to `writer`.
pub fn run_worker(mut reader: impl Read, mut writer: impl Write) -> Result<(), WorkerError> {
    let mut text = String::new();
    reader
        .read_to_string(&mut text)
        .map_err(WorkerError::Read)?;
    let job: Job = serde_json::from_str(&text).map_err(WorkerError::Job)?;
    let json = match AnyScenario::from_str(&job.scenario_text, &job.origin) {
        Ok(scenario) => scenario.run(Answer(&job)),
        Err(e) => serde_json::to_string(&JobResult::<8, 2>::Failed(e.to_string())),
    }
    .map_err(WorkerError::Result)?;
    writeln!(writer, "\n{RESULT_MARKER}{json}").map_err(WorkerError::Write)?;
    writer.flush().map_err(WorkerError::Write)
}

/// How a start solved in a worker ended.
pub enum Outcome<const NX: usize = 8, const NU: usize = 2> {
    Solved(Box<Solved<NX, NU>>),
    /// The worker failed, crashed, timed out or answered nonsense; the message says which.
    Failed(String),
}

struct Running {
    index: usize,
    child: Child,
    reader: JoinHandle<Option<String>>,
    started: Instant,
}

fn spawn(
    command: &WorkerCommand,
    job: &Job,
) -> Result<(Child, JoinHandle<Option<String>>), String> {
    let text = serde_json::to_string(job).map_err(|e| format!("job: {e}"))?;
    let mut child = Command::new(&command.program)
        .args(&command.args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .map_err(|e| format!("cannot start {}: {e}", command.program.display()))?;
    let stdout = child.stdout.take();
    let reader = std::thread::spawn(move || {
        let mut result = None;
        for line in BufReader::new(stdout?).lines() {
            let Ok(line) = line else { break };
            match line.strip_prefix(RESULT_MARKER) {
                Some(json) => result = Some(json.to_string()),
                None if !line.is_empty() => println!("{line}"),
                None => {}
            }
        }
        result
    });
    // A worker that exits before reading its job (a broken pipe here) is reported when it
    // is collected, as a worker without a result; closing stdin ends the job either way.
    if let Some(mut stdin) = child.stdin.take() {
        let _ = stdin.write_all(text.as_bytes());
    }
    Ok((child, reader))
}

/// Kills a worker and collects it.
fn kill(mut running: Running) {
    let _ = running.child.kill();
    let _ = running.child.wait();
    let _ = running.reader.join();
}

fn finish<const NX: usize, const NU: usize>(
    mut running: Running,
    timed_out: bool,
    timeout: Duration,
) -> Outcome<NX, NU> {
    if timed_out {
        kill(running);
        return Outcome::Failed(format!(
            "worker timed out after {:.1} s (killed)",
            timeout.as_secs_f64()
        ));
    }
    let status = running.child.wait();
    let line = running.reader.join().ok().flatten();
    match (status, line) {
        (Ok(status), Some(json)) if status.success() => {
            match serde_json::from_str::<JobResult<NX, NU>>(&json) {
                Ok(JobResult::Solved(solved)) => Outcome::Solved(solved),
                Ok(JobResult::Failed(message)) => Outcome::Failed(message),
                Err(e) => Outcome::Failed(format!("worker answered nonsense: {e}")),
            }
        }
        (Ok(status), _) => Outcome::Failed(format!("worker failed ({status}) without a result")),
        (Err(e), _) => Outcome::Failed(format!("waiting for the worker: {e}")),
    }
}

/// Why a start is not solved when the planning budget ran out before it began.
pub const BUDGET_SPENT: &str = "not solved: the planning budget was spent before this start";

/// Why a start has no result when its worker was still busy well past the planning deadline.
pub const BUDGET_STOPPED: &str =
    "stopped: its worker was still busy after the planning budget ran out (killed)";

/// Child processes solving jobs, at most `workers` at a time, each killed after `timeout`.
/// Jobs submitted while every worker is busy wait their turn.
pub struct Pool<'a, const NX: usize = 8, const NU: usize = 2> {
    command: &'a WorkerCommand,
    workers: usize,
    timeout: Duration,
    running: Vec<Running>,
    queue: std::collections::VecDeque<(usize, Job)>,
    /// Workers still running at this instant are stopped ([`Pool::stop_at`]).
    stop_at: Option<Instant>,
}

impl<'a, const NX: usize, const NU: usize> Pool<'a, NX, NU> {
    pub fn new(command: &'a WorkerCommand, workers: usize, timeout: Duration) -> Self {
        Self {
            command,
            workers: workers.max(1),
            timeout,
            running: Vec::new(),
            queue: Default::default(),
            stop_at: None,
        }
    }

    /// Stops (kills) every worker still running at `instant`, its start reported failed
    /// ([`BUDGET_STOPPED`]); `None`: none is stopped before its timeout.
    pub fn stop_at(&mut self, instant: Option<Instant>) {
        self.stop_at = instant;
    }

    /// Runs at most `workers` (at least 1) jobs at a time from now on (running ones are not
    /// stopped).
    pub fn set_workers(&mut self, workers: usize, done: &mut impl FnMut(usize, Outcome<NX, NU>)) {
        self.workers = workers.max(1);
        self.start_queued(done);
    }

    /// Queues job `index`, starting it at once if a worker is free.
    pub fn submit(
        &mut self,
        index: usize,
        job: Job,
        done: &mut impl FnMut(usize, Outcome<NX, NU>),
    ) {
        self.queue.push_back((index, job));
        self.start_queued(done);
    }

    fn start_queued(&mut self, done: &mut impl FnMut(usize, Outcome<NX, NU>)) {
        while self.running.len() < self.workers {
            let Some((index, job)) = self.queue.pop_front() else {
                break;
            };
            // Past the deadline a worker would only stop at its first iteration: begin none.
            if job.deadline.is_some_and(|d| unix_time(Instant::now()) >= d) {
                done(index, Outcome::Failed(BUDGET_SPENT.into()));
                continue;
            }
            match spawn(self.command, &job) {
                Ok((child, reader)) => self.running.push(Running {
                    index,
                    child,
                    reader,
                    started: Instant::now(),
                }),
                Err(message) => done(index, Outcome::Failed(message)),
            }
        }
    }

    /// Collects the jobs that have finished (or timed out) and starts queued ones; returns
    /// whether any finished.
    pub fn poll(&mut self, done: &mut impl FnMut(usize, Outcome<NX, NU>)) -> bool {
        let mut finished_any = false;
        let mut i = 0;
        while i < self.running.len() {
            let exited = matches!(self.running[i].child.try_wait(), Ok(Some(_)) | Err(_));
            let timed_out = !exited && self.running[i].started.elapsed() > self.timeout;
            let stopped = !exited && self.stop_at.is_some_and(|t| Instant::now() >= t);
            if exited || timed_out || stopped {
                let job = self.running.swap_remove(i);
                let index = job.index;
                let outcome = if stopped && !timed_out {
                    kill(job);
                    Outcome::Failed(BUDGET_STOPPED.into())
                } else {
                    finish(job, timed_out, self.timeout)
                };
                done(index, outcome);
                finished_any = true;
            } else {
                i += 1;
            }
        }
        self.start_queued(done);
        finished_any
    }

    /// Runs every submitted job to its end.
    pub fn wait_all(&mut self, done: &mut impl FnMut(usize, Outcome<NX, NU>)) {
        while !self.running.is_empty() || !self.queue.is_empty() {
            if !self.poll(done) {
                std::thread::sleep(Duration::from_millis(2));
            }
        }
    }
}

/// Solves `jobs` in at most `workers` child processes at a time, each killed after `timeout`;
/// `done(index, outcome)` is called as each finishes.
pub fn solve_in_workers<const NX: usize, const NU: usize>(
    command: &WorkerCommand,
    jobs: Vec<Job>,
    workers: usize,
    timeout: Duration,
    mut done: impl FnMut(usize, Outcome<NX, NU>),
) {
    let mut pool = Pool::new(command, workers, timeout);
    for (index, job) in jobs.into_iter().enumerate() {
        pool.submit(index, job, &mut done);
    }
    pool.wait_all(&mut done);
}

/// Does `text` hash to the scenario's hash (is it the scenario's file text)?
pub fn text_matches<V, const NX: usize, const NU: usize>(
    scenario: &Scenario<V, NX, NU>,
    text: &str,
) -> bool {
    fnv1a64(text.as_bytes()) == scenario.hash
}
