//! The exact unconstrained path (`quadload_control::unconstrained`) against Clarabel at
//! tolerance 1e-8 on every QP of a real closed-loop flight of the window plan (the paper's
//! MPC, N = 20, nominal and tight rotor limits): wherever the path accepts a QP, its inputs
//! agree with Clarabel's to 1e-6; wherever Clarabel's optimum has every constraint slack
//! with a margin, the path accepts.

use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus};
use quadload_control::mpc::{Qp, QpMethod};
use quadload_control::replay::{self, fly};
use quadload_control::schedule::Schedule;
use quadload_control::unconstrained::unconstrained_optimum;
use quadload_planner::plan::{plan, PlanOptions};
use quadload_planner::scenario::Scenario;
use quadload_reference::Reference;

/// The QPs of the paper's MPC flown closed loop (`replay::fly`) from the tests' perturbed
/// start, with Clarabel on every sample.
fn flight_qps(reference: &Reference, sc: &Scenario, f_max: f64) -> Vec<Qp> {
    let settings = replay::paper_settings(sc.params, sc.bounds.f_min, f_max, 20, false);
    let schedule = Schedule::new(reference, settings.clone()).unwrap();
    let x0 = replay::perturbed_start(reference);
    let steps = replay::samples(reference, settings.dt, 2.0);
    let flight = fly(&schedule, x0, steps, QpMethod::Clarabel, None, true).unwrap();
    assert_eq!(flight.fallbacks, 0);
    flight.qps
}

#[test]
fn the_unconstrained_path_agrees_with_clarabel_wherever_it_accepts() {
    let path = format!("{}/../scenarios/window.toml", env!("CARGO_MANIFEST_DIR"));
    let sc = Scenario::load(&path).unwrap();
    let p = plan(&sc, &PlanOptions::default()).unwrap();
    let reference = p.reference();
    let peak = reference.inputs.iter().map(|u| u.max()).fold(0.0, f64::max);
    let tight = (0.85 * peak * 100.0).round() / 100.0;
    let settings = DefaultSettings::<f64> {
        verbose: false,
        tol_gap_abs: 1e-8,
        tol_gap_rel: 1e-8,
        tol_feas: 1e-8,
        ..DefaultSettings::default()
    };
    for (name, f_max) in [("nominal", sc.bounds.f_max), ("tight", tight)] {
        let qps = flight_qps(&reference, &sc, f_max);
        let (mut accepted, mut interior) = (0, 0);
        for (k, qp) in qps.iter().enumerate() {
            let mut solver =
                DefaultSolver::new(&qp.p, &qp.q, &qp.a, &qp.b, &qp.cones, settings.clone())
                    .unwrap();
            solver.solve();
            assert_eq!(
                solver.solution.status,
                SolverStatus::Solved,
                "{name} QP {k}"
            );
            let clarabel = &solver.solution.x[..qp.inputs];
            // Clarabel's optimum with every row slack by a margin: no constraint is active.
            let slack = solver
                .solution
                .s
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min);
            let fast = unconstrained_optimum(qp);
            if slack > 1e-4 {
                interior += 1;
                assert!(
                    fast.is_some(),
                    "{name} QP {k}: rejected with least slack {slack}"
                );
            }
            if let Some(x) = fast {
                accepted += 1;
                for (i, (a, b)) in x.iter().zip(clarabel).enumerate() {
                    assert!(
                        (a - b).abs() <= 1e-6,
                        "{name} QP {k} input {i}: Cholesky {a}, Clarabel {b}"
                    );
                }
            }
        }
        println!(
            "{name}: {} QPs, the unconstrained path accepted {accepted}, Clarabel's optimum \
             interior (least slack > 1e-4) in {interior}",
            qps.len()
        );
    }
}
