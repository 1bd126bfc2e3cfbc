//! Sweep throughput (issue 14): runs per second of the window plan's closed loops (10 ms
//! steps, the plan's span + 2 s) with the LQR and with the MPC, flown
//! - one by one: each run a sweep of its own (package opened, FMUs instantiated, flown,
//!   judged), and, for reference, the bare flights (instantiated per run, not judged);
//! - in one session on one thread (instantiated once, reset between runs);
//! - by the sweep on every core (`sweep::execute`, a session per thread),
//!
//! and the sweep's efficiency against cores x the one-by-one rate (target: at least 80 %).
//! The runs vary the start offset (a 2 x 4 grid) so no two are the same flight.
//!
//! `cargo bench -p quadload-experiment --bench sweep_throughput [-- RUNS]` (default 24 runs per
//! controller). Needs the FMU libraries (`cargo build --release --workspace`).

use std::time::Instant;

use quadload_experiment::closed_loop::Controller;
use quadload_experiment::package::library_search_dirs;
use quadload_experiment::quiet;
use quadload_experiment::sweep::design::runs;
use quadload_experiment::sweep::execute::{execute, run_options};
use quadload_experiment::sweep::file::SweepFile;
use quadload_experiment::sweep::prepare;
use quadload_master::system::System;

fn main() {
    let per_controller: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(24);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let dir = tempfile::tempdir().expect("a scratch folder");
    let scenarios = format!("{}/../scenarios", env!("CARGO_MANIFEST_DIR"));
    let samples = per_controller.max(1);
    let text = format!(
        "scenario = \"{scenarios}/window.toml\"\n[random]\nruns = {samples}\nseed = 1\n\
         start_offset_y = [-0.05, 0.05]\n"
    );
    let path = dir.path().join("bench.toml");
    std::fs::write(&path, text).expect("the sweep file");
    let file = SweepFile::load(&path).expect("a valid sweep file");
    let prepared = prepare(&file, dir.path(), &library_search_dirs(None), &quiet)
        .expect("the plan and the packages");
    let all = runs(&file);
    let reference = &prepared.table.reference;
    let options = run_options(&file, &prepared);
    println!(
        "window plan, {:.2} s flown per run at 10 ms; {cores} cores; {samples} runs per controller",
        reference.end_time() - reference.start_time() + file.after_reference
    );
    for controller in [Controller::Lqr, Controller::Mpc] {
        let package = &prepared
            .packages
            .iter()
            .find(|((c, _), _)| *c == controller)
            .expect("packaged")
            .1;
        let _ = package;
        let mine: Vec<_> = all
            .iter()
            .filter(|r| r.controller == controller)
            .cloned()
            .collect();
        // One by one: every run a sweep of its own (the package opened, the FMUs
        // instantiated, the run flown and judged).
        let t = Instant::now();
        for spec in &mine {
            execute(&file, &prepared, std::slice::from_ref(spec), 1, &quiet).expect("the run");
        }
        let one_by_one = mine.len() as f64 / t.elapsed().as_secs_f64();
        // Raw flights: instantiated per run, not judged (what the master alone costs).
        let system = System::open(package).expect("the package opens");
        let t = Instant::now();
        for _ in &mine {
            let mut session = system.session(false).expect("instantiated");
            session.simulate(&options, &[]).expect("the run");
        }
        let raw = mine.len() as f64 / t.elapsed().as_secs_f64();
        // One session, one thread.
        let t = Instant::now();
        let rows = execute(&file, &prepared, &mine, 1, &quiet).expect("the sweep");
        let session_rate = rows.len() as f64 / t.elapsed().as_secs_f64();
        // Every core.
        let t = Instant::now();
        let rows = execute(&file, &prepared, &mine, cores, &quiet).expect("the sweep");
        let sweep_rate = rows.len() as f64 / t.elapsed().as_secs_f64();
        let failed = rows.iter().filter(|r| r.flown.is_err()).count();
        println!(
            "{:>3}: one by one {one_by_one:7.2} runs/s (flights alone, not judged: {raw:7.2}); \
             one session on one thread {session_rate:7.2} runs/s ({:.2} x one by one); sweep on \
             {cores} threads {sweep_rate:7.2} runs/s = {:.0} % of {cores} x one by one, {:.0} % of \
             {cores} x one session; {failed} failed",
            controller.name(),
            session_rate / one_by_one,
            100.0 * sweep_rate / (cores as f64 * one_by_one),
            100.0 * sweep_rate / (cores as f64 * session_rate)
        );
    }
}
