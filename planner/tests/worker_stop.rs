//! The pool of worker processes stops a worker still busy past the instant it is given
//! (`Pool::stop_at`, the planning deadline plus `plan::WORKER_GRACE`), so that `quadload
//! plan` answers in bounded time whatever a worker does; a worker that answers in time is
//! collected as before.

use std::time::{Duration, Instant};

use quadload_planner::ipopt::Options;
use quadload_planner::worker::{Job, Outcome, Pool, WorkerCommand, BUDGET_STOPPED};

fn job() -> Job {
    Job {
        scenario_text: String::new(),
        origin: "test".into(),
        start: 0,
        waypoints: Vec::new(),
        midpoints: true,
        prune_distance: Some(1.0),
        progress_every: 0,
        ipopt: Options::default(),
        deadline: None,
        margins: None,
    }
}

/// `sh -c SCRIPT` as the worker program (it ignores the job on its stdin).
fn command(script: &str) -> WorkerCommand {
    WorkerCommand {
        program: "sh".into(),
        args: vec!["-c".into(), script.into()],
        scenario_text: String::new(),
    }
}

#[test]
fn a_worker_busy_past_the_stop_is_killed_and_its_start_failed_at_once() {
    // `exec`: the killed process is the one holding the pipe (as a worker is).
    let sleeper = command("exec sleep 30");
    let mut pool: Pool<'_, 8, 2> = Pool::new(&sleeper, 1, Duration::from_secs(300));
    let began = Instant::now();
    pool.stop_at(Some(began + Duration::from_millis(300)));
    let mut outcomes = Vec::new();
    pool.submit(0, job(), &mut |i, o| outcomes.push((i, o)));
    pool.wait_all(&mut |i, o| outcomes.push((i, o)));
    let waited = began.elapsed();
    assert!(waited < Duration::from_secs(5), "waited {waited:?}");
    assert!(waited >= Duration::from_millis(300), "waited {waited:?}");
    assert_eq!(outcomes.len(), 1);
    match &outcomes[0] {
        (0, Outcome::Failed(message)) => assert_eq!(message, BUDGET_STOPPED),
        (i, Outcome::Failed(message)) => panic!("start {i}: {message}"),
        (i, Outcome::Solved(_)) => panic!("start {i} solved"),
    }
}

#[test]
fn a_worker_that_ends_before_the_stop_is_not_reported_stopped() {
    // Exits at once without a result: its own failure, not the budget's.
    let quick = command("exit 0");
    let mut pool: Pool<'_, 8, 2> = Pool::new(&quick, 1, Duration::from_secs(300));
    pool.stop_at(Some(Instant::now() + Duration::from_secs(20)));
    let mut outcomes = Vec::new();
    pool.submit(0, job(), &mut |i, o| outcomes.push((i, o)));
    pool.wait_all(&mut |i, o| outcomes.push((i, o)));
    assert_eq!(outcomes.len(), 1);
    match &outcomes[0] {
        (_, Outcome::Failed(message)) => {
            assert_ne!(message, BUDGET_STOPPED);
            assert!(message.contains("without a result"), "{message}");
        }
        (_, Outcome::Solved(_)) => panic!("solved without an answer"),
    }
}
