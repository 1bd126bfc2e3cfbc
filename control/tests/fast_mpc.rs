//! The MPC's fast paths (Riccati, dual active set) against Clarabel on every QP of real
//! closed-loop flights of the window plan: nominal and tight rotor limits, the obstacle-aware
//! MPC, N = 20 and 40. Each recorded QP is solved again by Clarabel at sharp tolerances; the
//! fast solution must be feasible, no worse in cost, and equal in every input; the flights
//! flown with the fast paths and with Clarabel alone must agree.

use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus};
use quadload_control::mpc::{clarabel_settings, clarabel_settings_1e8, Qp, QpMethod, QpPath};
use quadload_control::replay::{self, fly, fly_plant, Flight};
use quadload_control::schedule::{Saturation, Schedule, TrackerSettings};
use quadload_control::unconstrained::unconstrained_optimum;
use quadload_physics::taut::idx;
use quadload_planner::plan::{plan, PlanOptions};
use quadload_planner::scenario::Scenario;
use quadload_reference::corridor::Corridor;
use quadload_reference::Reference;

/// The window plan: reference, scenario, corridor (planned once per test binary).
fn window_plan() -> (Reference, Scenario, Corridor) {
    use std::sync::OnceLock;
    static PLAN: OnceLock<(String, Scenario, String)> = OnceLock::new();
    let (csv, sc, corridor) = PLAN.get_or_init(|| {
        let path = format!("{}/../scenarios/window.toml", env!("CARGO_MANIFEST_DIR"));
        let sc = Scenario::load(&path).unwrap();
        let p = plan(&sc, &PlanOptions::default()).unwrap();
        let corridor = quadload_planner::corridor::corridor(&sc, &p.trajectory).unwrap();
        (p.reference().to_csv(&sc.params), sc, corridor.to_csv())
    });
    (
        Reference::parse(csv, "window/reference.csv").unwrap(),
        sc.clone(),
        Corridor::parse(corridor, "window/corridor.csv").unwrap(),
    )
}

#[derive(Clone, Copy, Debug)]
enum Limits {
    Nominal,
    /// `F_max` = 0.85 x the reference's peak rotor force (as the demo's tight case).
    Tight,
    /// The tight rotor limits and the pitch bound at 0.8 x the reference's largest pitch
    /// (general rows beside the bounds: the dual active set's case).
    TightPitch,
}

/// A flight of the paper's MPC (per-rotor clipping, no force estimate) from the tests'
/// perturbed start, for the reference's span plus 2 s.
fn flight(limits: Limits, horizon: usize, obstacles: bool, method: QpMethod) -> Flight {
    flight_with(limits, horizon, obstacles, method, None)
}

fn flight_with(
    limits: Limits,
    horizon: usize,
    obstacles: bool,
    method: QpMethod,
    clarabel: Option<DefaultSettings<f64>>,
) -> Flight {
    let (reference, sc, corridor) = window_plan();
    let peak = reference.inputs.iter().map(|u| u.max()).fold(0.0, f64::max);
    let f_max = match limits {
        Limits::Nominal => sc.bounds.f_max,
        Limits::Tight | Limits::TightPitch => (0.85 * peak * 100.0).round() / 100.0,
    };
    let pitch = reference
        .states
        .iter()
        .map(|x| x[idx::PHI_Q].abs())
        .fold(0.0, f64::max);
    let settings = TrackerSettings {
        phi_q_max: matches!(limits, Limits::TightPitch).then_some(0.8 * pitch),
        ..replay::paper_settings(sc.params, sc.bounds.f_min, f_max, horizon, obstacles)
    };
    let schedule =
        Schedule::with_corridor(&reference, settings.clone(), obstacles.then_some(&corridor))
            .unwrap();
    let x0 = replay::perturbed_start(&reference);
    let steps = replay::samples(&reference, settings.dt, 2.0);
    fly(
        &schedule,
        x0,
        steps,
        method,
        clarabel,
        method == QpMethod::Fast,
    )
    .unwrap()
}

fn sharp() -> DefaultSettings<f64> {
    clarabel_settings()
}

fn clarabel(qp: &Qp, settings: &DefaultSettings<f64>) -> Vec<f64> {
    let mut solver =
        DefaultSolver::new(&qp.p, &qp.q, &qp.a, &qp.b, &qp.cones, settings.clone()).unwrap();
    solver.solve();
    assert!(matches!(
        solver.solution.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved
    ));
    solver.solution.x.clone()
}

/// `0.5 x' P x + q' x` (P the upper triangle).
fn cost(qp: &Qp, x: &[f64]) -> f64 {
    let mut v = 0.0;
    for col in 0..qp.p.n {
        for k in qp.p.colptr[col]..qp.p.colptr[col + 1] {
            let row = qp.p.rowval[k];
            let w = if row == col { 0.5 } else { 1.0 };
            v += w * qp.p.nzval[k] * x[row] * x[col];
        }
    }
    v + qp.q.iter().zip(x).map(|(q, x)| q * x).sum::<f64>()
}

/// The largest violation of `A x <= b`.
fn violation(qp: &Qp, x: &[f64]) -> f64 {
    let mut ax = vec![0.0; qp.a.m];
    for (col, xc) in x.iter().enumerate() {
        for k in qp.a.colptr[col]..qp.a.colptr[col + 1] {
            ax[qp.a.rowval[k]] += qp.a.nzval[k] * xc;
        }
    }
    ax.iter()
        .zip(&qp.b)
        .map(|(ax, b)| ax - b)
        .fold(0.0, f64::max)
}

struct Agreement {
    /// Largest input difference to Clarabel at sharp tolerances / at the MPC's (1e-8).
    sharp: f64,
    current: f64,
    paths: [usize; 6],
}

fn check(flight: &Flight, label: &str) -> Agreement {
    let (sharp, current) = (sharp(), clarabel_settings_1e8());
    let mut out = Agreement {
        sharp: 0.0,
        current: 0.0,
        paths: [0; 6],
    };
    assert_eq!(flight.fallbacks, 0, "{label}");
    for (k, (qp, solution)) in flight.qps.iter().zip(&flight.solutions).enumerate() {
        let path = flight.outcomes[k].path;
        out.paths[path as usize] += 1;
        if path == QpPath::Clarabel {
            continue;
        }
        let mut x = solution.clone();
        x.extend_from_slice(&flight.slacks[k]);
        assert_eq!(x.len(), qp.p.n, "{label} QP {k}");
        let reference = clarabel(qp, &sharp);
        let v = violation(qp, &x);
        assert!(
            v <= 1e-9,
            "{label} QP {k} ({path:?}): rows violated by {v:e}"
        );
        let (ours, theirs) = (cost(qp, &x), cost(qp, &reference));
        assert!(
            ours <= theirs + 1e-9 * (1.0 + theirs.abs()),
            "{label} QP {k} ({path:?}): cost {ours} above Clarabel's {theirs}"
        );
        let diff = |other: &[f64]| {
            x[..qp.inputs]
                .iter()
                .zip(other)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        };
        out.sharp = out.sharp.max(diff(&reference));
        out.current = out.current.max(diff(&clarabel(qp, &current)));
    }
    eprintln!(
        "{label}: paths unconstrained/guessed bounds/active set/softened/Clarabel {:?}; max |du - Clarabel \
         sharp| {:.1e}, max |du - Clarabel 1e-8| {:.1e}",
        &out.paths[..5],
        out.sharp,
        out.current
    );
    out
}

#[test]
fn the_fast_paths_solve_every_qp_of_the_nominal_and_tight_flights_exactly() {
    let nominal = check(
        &flight(Limits::Nominal, 20, false, QpMethod::Fast),
        "N=20 nominal",
    );
    let tight = check(
        &flight(Limits::Tight, 20, false, QpMethod::Fast),
        "N=20 tight",
    );
    for a in [&nominal, &tight] {
        assert!(a.sharp <= 1e-6, "{:e}", a.sharp);
    }
    // The fast paths are exercised: the tight flight needs the active bounds.
    assert!(nominal.paths[QpPath::Unconstrained as usize] > 400);
    let active =
        tight.paths[QpPath::GuessedBounds as usize] + tight.paths[QpPath::ActiveSet as usize];
    assert!(active > 100, "{:?}", tight.paths);
}

#[test]
fn the_fast_paths_solve_every_qp_of_the_obstacle_aware_and_long_horizon_flights() {
    let obstacles = check(
        &flight(Limits::Nominal, 20, true, QpMethod::Fast),
        "N=20 obstacles",
    );
    let obstacles_tight = check(
        &flight(Limits::Tight, 20, true, QpMethod::Fast),
        "N=20 obstacles tight",
    );
    let long = check(
        &flight(Limits::Tight, 40, false, QpMethod::Fast),
        "N=40 tight",
    );
    let pitch = check(
        &flight(Limits::TightPitch, 20, false, QpMethod::Fast),
        "N=20 tight with the pitch bound",
    );
    assert!(
        pitch.paths[QpPath::ActiveSet as usize] > 0,
        "{:?}",
        pitch.paths
    );
    assert!(obstacles_tight.paths[QpPath::Softened as usize] > 0);
    for a in [&obstacles, &obstacles_tight, &long, &pitch] {
        assert!(a.sharp <= 1e-6, "{:e}", a.sharp);
    }
}

#[test]
fn the_riccati_path_equals_the_condensed_cholesky_solution() {
    let flight = flight(Limits::Nominal, 20, false, QpMethod::Fast);
    let mut compared = 0;
    for (k, qp) in flight.qps.iter().enumerate() {
        if flight.outcomes[k].path != QpPath::Unconstrained {
            continue;
        }
        let cholesky = unconstrained_optimum(qp).expect("feasible where Riccati was accepted");
        for (a, b) in flight.solutions[k].iter().zip(cholesky.iter()) {
            assert!(
                (a - b).abs() <= 1e-9 * (1.0 + b.abs()),
                "QP {k}: {a} vs {b}"
            );
        }
        compared += 1;
    }
    assert!(compared > 400, "{compared}");
}

/// The largest state and input differences between two flights.
fn flight_difference(a: &Flight, b: &Flight) -> (f64, f64) {
    let state = a
        .states
        .iter()
        .zip(&b.states)
        .map(|(a, b)| (a - b).amax())
        .fold(0.0, f64::max);
    let input = a
        .outcomes
        .iter()
        .zip(&b.outcomes)
        .map(|(a, b)| (a.u - b.u).amax())
        .fold(0.0, f64::max);
    (state, input)
}

/// Flown with the fast paths and with Clarabel alone at sharp tolerances, the flights agree
/// to 1e-6 in every state and command. Against Clarabel at the MPC's tolerances (1e-8) they
/// agree to 1e-6 where the limits are inactive; with the tight limits Clarabel's own error
/// (about 1e-3 in an input, measured by `check` above) moves its flight by more, and the
/// figure is printed.
#[test]
fn flights_with_the_fast_paths_equal_flights_with_clarabel_alone() {
    for (limits, obstacles) in [
        (Limits::Nominal, false),
        (Limits::Tight, false),
        (Limits::Nominal, true),
        (Limits::Tight, true),
        (Limits::TightPitch, false),
    ] {
        let fast = flight(limits, 20, obstacles, QpMethod::Fast);
        let exact = flight(limits, 20, obstacles, QpMethod::Clarabel);
        let current = flight_with(
            limits,
            20,
            obstacles,
            QpMethod::Clarabel,
            Some(clarabel_settings_1e8()),
        );
        let (state, input) = flight_difference(&fast, &exact);
        let (state_current, input_current) = flight_difference(&fast, &current);
        eprintln!(
            "{limits:?} obstacles {obstacles}: vs Clarabel sharp: state {state:.1e} input \
             {input:.1e}; vs Clarabel 1e-8: state {state_current:.1e} input {input_current:.1e}"
        );
        assert!(
            state <= 1e-6 && input <= 1e-6,
            "{limits:?}: {state:e} {input:e}"
        );
        if matches!(limits, Limits::Nominal) {
            assert!(state_current <= 1e-6 && input_current <= 1e-6);
        }
    }
}

/// The MPC FMU's defaults (offset-free tracking, the moment kept when clipping) with the
/// obstacle rows and the tight limits, flying a plant whose load is 10 % heavier than the
/// controller's model: the disturbance estimate shifts every predicted sample's target, and
/// the fast paths must still give Clarabel's optimum on every QP and the same flight.
#[test]
fn the_fast_paths_under_model_error_with_offset_free_tracking() {
    let (reference, sc, corridor) = window_plan();
    let peak = reference.inputs.iter().map(|u| u.max()).fold(0.0, f64::max);
    let settings = TrackerSettings {
        params: sc.params,
        f_min: sc.bounds.f_min,
        f_max: (0.85 * peak * 100.0).round() / 100.0,
        horizon: 20,
        saturation: Saturation::KeepMoment,
        offset_free: true,
        obstacle_constraints: true,
        ..TrackerSettings::default()
    };
    let schedule = Schedule::with_corridor(&reference, settings.clone(), Some(&corridor)).unwrap();
    let plant = quadload_physics::Params {
        m_l: 1.1 * sc.params.m_l,
        ..sc.params
    };
    let steps = replay::samples(&reference, settings.dt, 2.0);
    let x0 = reference.states[0];
    let fast = fly_plant(&schedule, plant, x0, steps, QpMethod::Fast, None, true).unwrap();
    let agreement = check(&fast, "N=20 offset-free, obstacles, tight, load +10 %");
    assert!(agreement.sharp <= 1e-6, "{:e}", agreement.sharp);
    let exact = fly_plant(&schedule, plant, x0, steps, QpMethod::Clarabel, None, false).unwrap();
    let (state, input) = flight_difference(&fast, &exact);
    eprintln!(
        "offset-free under model error: vs Clarabel sharp: state {state:.1e} input {input:.1e}"
    );
    assert!(state <= 1e-6 && input <= 1e-6, "{state:e} {input:e}");
}
