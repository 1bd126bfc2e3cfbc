//! Where the MPC's time per sample goes, and Clarabel's settings on a real flight's QPs
//! (issue 12, groundwork). Flies the window plan closed loop (the hybrid plant, the paper's
//! MPC from a perturbed start), nominal and with tight rotor limits (`F_max` = 0.85 x the
//! reference's peak), for N = 20 and N = 40, recording every sample's QP; then prints:
//! - the QP build and the Clarabel update-and-solve time per sample of the flight itself;
//! - in the same run, Clarabel on every recorded QP under several settings (one solver per
//!   setting, data updated per QP as the MPC does): median and worst time, mean
//!   iterations, the ratio of medians to the current settings, and the largest input
//!   difference from the current settings' solution;
//! - the exact unconstrained path (`quadload_control::unconstrained`): how many QPs it
//!   solves and its median and worst time.
//!
//! Run with `cargo bench -p quadload-control --bench mpc_replay`. Every figure is measured.

use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus};
use quadload_control::mpc::{clarabel_settings, Mpc, Qp};
use quadload_control::schedule::{Saturation, Schedule, TrackerSettings};
use quadload_control::unconstrained::unconstrained_optimum;
use quadload_physics::integrator::Settings;
use quadload_physics::taut::idx;
use quadload_physics::HybridPlant;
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

struct Flight {
    qps: Vec<Qp>,
    build: Vec<f64>,
    solve: Vec<f64>,
    fallbacks: u64,
}

/// The paper's MPC (no disturbance estimate, no obstacle rows) flown closed loop on the
/// hybrid plant from a perturbed start, recording every QP.
fn fly(reference: &Reference, sc: &Scenario, n: usize, f_max: f64) -> Flight {
    let settings = TrackerSettings {
        params: sc.params,
        f_min: sc.bounds.f_min,
        f_max,
        horizon: n,
        saturation: Saturation::PerRotor,
        offset_free: false,
        obstacle_constraints: false,
        ..TrackerSettings::default()
    };
    let schedule = Schedule::new(reference, settings.clone()).unwrap();
    let mut x0 = reference.states[0];
    x0[idx::Y_L] += 0.15;
    x0[idx::Z_L] -= 0.1;
    x0[idx::PHI_L] += 0.1;
    let mut plant = HybridPlant::new(
        sc.params,
        x0,
        reference.start_time(),
        Settings {
            rtol: 1e-8,
            atol: 1e-8,
            ..Settings::default()
        },
    );
    let steps =
        ((reference.end_time() - reference.start_time() + 2.0) / settings.dt).round() as usize;
    let mut mpc = Mpc::new(n);
    mpc.record = true;
    let (mut build, mut solve) = (Vec::new(), Vec::new());
    for j in 0..steps {
        let x = plant.state();
        let out = mpc.command(&schedule, j, &x);
        // The first sample's solve includes the solver's set-up.
        if j > 0 {
            build.push(mpc.last_build_seconds);
            solve.push(mpc.last_solve_seconds);
        }
        plant.advance(&out.u, settings.dt).unwrap();
    }
    Flight {
        qps: std::mem::take(&mut mpc.recorded),
        build,
        solve,
        fallbacks: mpc.fallbacks,
    }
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

fn main() {
    let (reference, sc) = window();
    let peak = reference.inputs.iter().map(|u| u.max()).fold(0.0, f64::max);
    let tight = (0.85 * peak * 100.0).round() / 100.0;
    let current = clarabel_settings();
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
            let (b, s) = (&flight.build, &flight.solve);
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
