//! The MPC's time per sample on the QPs of real flights (issue 12): flies the window plan
//! closed loop (the hybrid plant, the paper's MPC from a perturbed start, the reference's
//! span + 2 s) nominal and with tight rotor limits (`F_max` = 0.85 x the reference's peak),
//! for N = 20 and 40, and the obstacle-aware MPC for N = 20; then prints, in the same run:
//! - our time per sample in flight (the QP build and every path: Riccati, active set,
//!   Clarabel fallback; the best of three identical flights per sample), median and worst,
//!   and how many samples each path solved;
//! - Clarabel on the same recorded QPs (update and solve, the best of three passes), at the
//!   MPC's sharp tolerances and at the former 1e-8, and the ratio of medians;
//! - OSQP (`bench/osqp_replay.py`, PyPI osqp, warm-started, eps 1e-3 and 1e-5) on the same
//!   QPs when the venv's Python is there, with the ratio and its distance from the optimum.
//!
//! `cargo bench -p quadload-control --bench mpc_replay` (add `-- --settings` for the study of
//! Clarabel's settings, `control/MPC_SPEED.md`). Every figure is measured.

use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus};
use nalgebra::SVector;
use quadload_control::mpc::{clarabel_settings, clarabel_settings_1e8, Qp, QpMethod, QpPath};
use quadload_control::replay;
use quadload_control::schedule::Schedule;
use quadload_control::unconstrained::unconstrained_optimum;
use quadload_planner::plan::{plan, PlanOptions};
use quadload_planner::scenario::Scenario;
use quadload_reference::Reference;
use std::hint::black_box;
use std::time::Instant;

fn window() -> (Reference, Scenario) {
    let path = format!("{}/../scenarios/window.toml", env!("CARGO_MANIFEST_DIR"));
    let sc = Scenario::load(&path).unwrap();
    let p = plan(&sc, &PlanOptions::default()).unwrap();
    (p.reference(), sc)
}

/// The MPC before the fast paths (Clarabel alone at 1e-8) flown closed loop on the hybrid
/// plant from the perturbed start, recording every QP.
fn fly(reference: &Reference, sc: &Scenario, n: usize, f_max: f64) -> replay::Flight {
    let settings = replay::paper_settings(sc.params, sc.bounds.f_min, f_max, n, false);
    let schedule = Schedule::new(reference, settings.clone()).unwrap();
    let x0 = replay::perturbed_start(reference);
    let steps = replay::samples(reference, settings.dt, 2.0);
    let mut flight = replay::fly(
        &schedule,
        x0,
        steps,
        QpMethod::Clarabel,
        Some(clarabel_settings_1e8()),
        true,
    )
    .unwrap();
    // The first sample's solve includes the solver's set-up.
    flight.build_seconds.remove(0);
    flight.solve_seconds.remove(0);
    flight
}

fn median(v: &[f64]) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn worst(v: &[f64]) -> f64 {
    v.iter().copied().fold(0.0, f64::max)
}

struct Replay {
    seconds: Vec<f64>,
    iterations: f64,
    solutions: Vec<Vec<f64>>,
    failed: usize,
}

/// Clarabel on every QP with `settings`: one solver, set up on the first QP (not timed),
/// then each QP's data updated and solved (timed), as the MPC does. The best of `passes`
/// passes per QP.
fn replay(qps: &[Qp], settings: &DefaultSettings<f64>, passes: usize) -> Replay {
    let first = &qps[0];
    let new = |qp: &Qp| {
        DefaultSolver::new(&qp.p, &qp.q, &qp.a, &qp.b, &qp.cones, settings.clone()).unwrap()
    };
    let mut solver = new(first);
    let mut seconds = vec![f64::INFINITY; qps.len()];
    let mut solutions = vec![Vec::new(); qps.len()];
    let (mut iterations, mut failed) = (0u64, 0);
    for pass in 0..passes {
        for (k, qp) in qps.iter().enumerate() {
            let started = Instant::now();
            let updated = solver.update_P(&qp.p.nzval).is_ok()
                && solver.update_q(&qp.q).is_ok()
                && solver.update_A(&qp.a.nzval).is_ok()
                && solver.update_b(&qp.b).is_ok();
            if !updated {
                // Presolve or dropped zeros forbid updates: a new solver per QP.
                solver = new(qp);
            }
            solver.solve();
            seconds[k] = seconds[k].min(started.elapsed().as_secs_f64());
            black_box(&solver.solution.x);
            if pass == 0 {
                iterations += u64::from(solver.info.iterations);
                if !matches!(
                    solver.solution.status,
                    SolverStatus::Solved | SolverStatus::AlmostSolved
                ) {
                    failed += 1;
                }
                solutions[k] = solver.solution.x[..qp.inputs].to_vec();
            }
        }
    }
    Replay {
        seconds,
        iterations: iterations as f64 / qps.len() as f64,
        solutions,
        failed,
    }
}

fn settings_study() {
    let (reference, sc) = window();
    let peak = reference.inputs.iter().map(|u| u.max()).fold(0.0, f64::max);
    let tight = (0.85 * peak * 100.0).round() / 100.0;
    let current = clarabel_settings_1e8();
    let with = |f: &dyn Fn(&mut DefaultSettings<f64>)| {
        let mut s = current.clone();
        f(&mut s);
        s
    };
    let loose = |s: &mut DefaultSettings<f64>| {
        s.tol_gap_abs = 1e-6;
        s.tol_gap_rel = 1e-6;
        s.tol_feas = 1e-6;
    };
    let variants: Vec<(&str, DefaultSettings<f64>)> = vec![
        (
            "current (presolve off, equil off, IR on, tol 1e-8)",
            current.clone(),
        ),
        ("IR off", with(&|s| s.iterative_refinement_enable = false)),
        ("equilibration on", with(&|s| s.equilibrate_enable = true)),
        ("presolve on", with(&|s| s.presolve_enable = true)),
        ("tol 1e-6", with(&loose)),
        (
            "IR off + tol 1e-6",
            with(&|s| {
                s.iterative_refinement_enable = false;
                loose(s)
            }),
        ),
        (
            "tol 1e-10 (a sharper reference)",
            with(&|s| {
                s.tol_gap_abs = 1e-10;
                s.tol_gap_rel = 1e-10;
                s.tol_feas = 1e-10;
            }),
        ),
        (
            "Clarabel defaults (verbose off)",
            with(&|s| {
                *s = DefaultSettings::<f64> {
                    verbose: false,
                    ..DefaultSettings::default()
                }
            }),
        ),
    ];
    println!("window plan: reference peak rotor force {peak:.3} N, tight F_max {tight} N");
    for n in [20usize, 40] {
        for (name, f_max) in [("nominal", sc.bounds.f_max), ("tight", tight)] {
            let flight = fly(&reference, &sc, n, f_max);
            let (b, s) = (&flight.build_seconds, &flight.solve_seconds);
            println!(
                "\nN = {n}, {name} (F_max {f_max} N): {} samples, {} fallbacks",
                flight.qps.len(),
                flight.fallbacks
            );
            println!(
                "  in flight: build median {:.1} us worst {:.1} us; update+solve median {:.1} us \
                 worst {:.1} us; build share of the median sample {:.0} %",
                1e6 * median(b),
                1e6 * worst(b),
                1e6 * median(s),
                1e6 * worst(s),
                100.0 * median(b) / (median(b) + median(s))
            );
            let mut base: Option<(f64, Vec<Vec<f64>>)> = None;
            for (label, settings) in &variants {
                let r = replay(&flight.qps, settings, 3);
                let med = median(&r.seconds);
                let (ratio, diff) = match &base {
                    None => (1.0, 0.0),
                    Some((m, sol)) => (
                        med / m,
                        sol.iter()
                            .zip(&r.solutions)
                            .flat_map(|(a, b)| a.iter().zip(b).map(|(a, b)| (a - b).abs()))
                            .fold(0.0, f64::max),
                    ),
                };
                println!(
                    "  replay {label:<52} median {:7.1} us worst {:7.1} us  iters {:5.2}  \
                     ratio {ratio:.2}  max |du - du_current| {diff:.1e}  failed {}",
                    1e6 * med,
                    1e6 * worst(&r.seconds),
                    r.iterations,
                    r.failed
                );
                if base.is_none() {
                    base = Some((med, r.solutions));
                }
            }
            // The exact unconstrained path.
            let mut times = Vec::new();
            let mut accepted = 0;
            for qp in &flight.qps {
                let started = Instant::now();
                let x = unconstrained_optimum(black_box(qp));
                times.push(started.elapsed().as_secs_f64());
                accepted += usize::from(x.is_some());
            }
            println!(
                "  unconstrained Cholesky path: accepted {accepted} of {} QPs ({:.0} %), \
                 median {:.1} us worst {:.1} us (accepted or not)",
                flight.qps.len(),
                100.0 * accepted as f64 / flight.qps.len() as f64,
                1e6 * median(&times),
                1e6 * worst(&times)
            );
        }
    }
}

/// A flight's recorded QPs and our best time per sample over three identical flights.
struct Timed {
    flight: replay::Flight,
    seconds: Vec<f64>,
}

fn fly_fast(schedule: &Schedule, x0: SVector<f64, 8>, steps: usize) -> Timed {
    let mut flight = replay::fly(schedule, x0, steps, QpMethod::Fast, None, true).unwrap();
    let mut seconds: Vec<f64> = flight.outcomes.iter().map(|o| o.solve_seconds).collect();
    for _ in 0..2 {
        let again = replay::fly(schedule, x0, steps, QpMethod::Fast, None, false).unwrap();
        for (s, o) in seconds.iter_mut().zip(&again.outcomes) {
            *s = s.min(o.solve_seconds);
        }
    }
    // The first sample sets up the work space.
    seconds.remove(0);
    flight.qps.remove(0);
    flight.solutions.remove(0);
    flight.slacks.remove(0);
    flight.outcomes.remove(0);
    Timed { flight, seconds }
}

/// The recorded QPs with our solutions as JSON for `bench/osqp_replay.py`.
fn write_qps(path: &std::path::Path, flight: &replay::Flight) -> std::io::Result<()> {
    use std::fmt::Write as _;
    let list = |v: &[f64]| {
        let mut s = String::from("[");
        for (k, x) in v.iter().enumerate() {
            if k > 0 {
                s.push(',');
            }
            let _ = write!(s, "{x:?}");
        }
        s.push(']');
        s
    };
    let index = |v: &[usize]| {
        let parts: Vec<String> = v.iter().map(|x| x.to_string()).collect();
        format!("[{}]", parts.join(","))
    };
    let mut out = String::from("{\"qps\": [");
    for (k, (qp, exact)) in flight.qps.iter().zip(&flight.solutions).enumerate() {
        if k > 0 {
            out.push(',');
        }
        let _ = write!(
            out,
            "{{\"n\":{},\"m\":{},\"inputs\":{},\"P\":{{\"colptr\":{},\"rowval\":{},\"nzval\":{}}},\
             \"q\":{},\"A\":{{\"colptr\":{},\"rowval\":{},\"nzval\":{}}},\"b\":{},\"exact\":{}}}",
            qp.p.n,
            qp.a.m,
            qp.inputs,
            index(&qp.p.colptr),
            index(&qp.p.rowval),
            list(&qp.p.nzval),
            list(&qp.q),
            index(&qp.a.colptr),
            index(&qp.a.rowval),
            list(&qp.a.nzval),
            list(&qp.b),
            list(exact),
        );
    }
    out.push_str("]}");
    std::fs::write(path, out)
}

/// OSQP's figures from the script: (eps, median s, worst s, iterations, unsolved, max diff).
fn osqp(path: &std::path::Path) -> Vec<(f64, f64, f64, f64, f64, f64)> {
    let root = format!("{}/..", env!("CARGO_MANIFEST_DIR"));
    let python = format!("{root}/.venv/bin/python");
    if !std::path::Path::new(&python).exists() {
        println!("  OSQP: no {python} (run scripts/setup.sh): skipped");
        return Vec::new();
    }
    let output = std::process::Command::new(&python)
        .arg(format!("{root}/bench/osqp_replay.py"))
        .arg(path)
        .output();
    let Some(output) = output.ok().filter(|o| o.status.success()) else {
        println!("  OSQP: bench/osqp_replay.py failed");
        return Vec::new();
    };
    let field = |line: &str, name: &str| -> f64 {
        line.split(&format!("\"{name}\": "))
            .nth(1)
            .and_then(|rest| rest.split([',', '}']).next())
            .and_then(|v| v.trim().parse().ok())
            .unwrap_or(f64::NAN)
    };
    String::from_utf8_lossy(&output.stdout)
        .lines()
        .map(|l| {
            (
                field(l, "eps"),
                field(l, "median"),
                field(l, "worst"),
                field(l, "iterations"),
                field(l, "unsolved"),
                field(l, "max_diff"),
            )
        })
        .collect()
}

fn main() {
    if std::env::args().any(|a| a == "--settings") {
        settings_study();
        return;
    }
    let path = format!("{}/../scenarios/window.toml", env!("CARGO_MANIFEST_DIR"));
    let sc = Scenario::load(&path).unwrap();
    let p = plan(&sc, &PlanOptions::default()).unwrap();
    let reference = p.reference();
    let corridor = quadload_planner::corridor::corridor(&sc, &p.trajectory).unwrap();
    let peak = reference.inputs.iter().map(|u| u.max()).fold(0.0, f64::max);
    let tight = (0.85 * peak * 100.0).round() / 100.0;
    println!("window plan: reference peak rotor force {peak:.3} N, tight F_max {tight} N");
    let dir = std::env::temp_dir().join(format!("quadload-mpc-replay-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    for (n, obstacles) in [(20usize, false), (40, false), (20, true)] {
        for (name, f_max) in [("nominal", sc.bounds.f_max), ("tight", tight)] {
            let settings = replay::paper_settings(sc.params, sc.bounds.f_min, f_max, n, obstacles);
            let schedule = Schedule::with_corridor(
                &reference,
                settings.clone(),
                obstacles.then_some(&corridor),
            )
            .unwrap();
            let x0 = replay::perturbed_start(&reference);
            let steps = replay::samples(&reference, settings.dt, 2.0);
            let Timed { flight, seconds } = fly_fast(&schedule, x0, steps);
            let mut paths = [0usize; 5];
            let mut per_path: [Vec<f64>; 6] = Default::default();
            for (o, s) in flight.outcomes.iter().zip(&seconds) {
                paths[o.path as usize] += 1;
                per_path[o.path as usize].push(*s);
            }
            let label = if obstacles { "obstacle-aware, " } else { "" };
            println!(
                "\nN = {n}, {label}{name} (F_max {f_max} N): {} samples, {} fallbacks",
                seconds.len(),
                flight.fallbacks
            );
            let ours = median(&seconds);
            println!(
                "  ours (build + solve) per sample: median {:.1} us, worst {:.1} us",
                1e6 * ours,
                1e6 * worst(&seconds)
            );
            for path in QpPath::ALL {
                let t = &per_path[path as usize];
                if !t.is_empty() {
                    let on_path = |v: &[f64]| -> Vec<f64> {
                        flight
                            .outcomes
                            .iter()
                            .zip(v)
                            .filter(|(o, _)| o.path == path)
                            .map(|(_, s)| *s)
                            .collect()
                    };
                    let iterations: f64 = flight
                        .outcomes
                        .iter()
                        .filter(|o| o.path == path)
                        .map(|o| f64::from(o.iterations))
                        .sum::<f64>()
                        / t.len() as f64;
                    println!(
                        "    {:<13} {:4} samples, median {:7.1} us, worst {:7.1} us \
                         (first flight: build median {:6.1} us, solve median {:6.1} us; {iterations:.1} iterations)",
                        path.name(),
                        t.len(),
                        1e6 * median(t),
                        1e6 * worst(t),
                        1e6 * median(&on_path(&flight.build_seconds[1..])),
                        1e6 * median(&on_path(&flight.solve_seconds[1..])),
                    );
                }
            }
            for (what, settings) in [
                ("Clarabel, sharp (the MPC's fallback)", clarabel_settings()),
                (
                    "Clarabel, tolerances 1e-8 (before)",
                    clarabel_settings_1e8(),
                ),
            ] {
                let r = replay(&flight.qps, &settings, 3);
                let m = median(&r.seconds);
                println!(
                    "  {what:<38} solve only: median {:7.1} us, worst {:7.1} us, {:.2} iterations; \
                     median ours / Clarabel {:.3} ({:.1}x faster)",
                    1e6 * m,
                    1e6 * worst(&r.seconds),
                    r.iterations,
                    ours / m,
                    m / ours
                );
            }
            let file = dir.join(format!("qps-{n}-{name}-{obstacles}.json"));
            if write_qps(&file, &flight).is_ok() {
                for (eps, m, w, it, unsolved, diff) in osqp(&file) {
                    println!(
                        "  OSQP eps {eps:.0e} warm-started, solve only: median {:7.1} us, worst {:7.1} us, \
                         {it:.1} iterations, {unsolved} unsolved, max |du - exact| {diff:.1e}; \
                         median ours / OSQP {:.3} ({:.1}x faster)",
                        1e6 * m,
                        1e6 * w,
                        ours / m,
                        m / ours
                    );
                }
                let _ = std::fs::remove_file(&file);
            }
        }
    }
    let _ = std::fs::remove_dir(&dir);
}
