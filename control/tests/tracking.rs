//! The trackers on the nonlinear hybrid plant, without FMI: convergence from a perturbed
//! start, input bounds, and the paper's comparison under tighter input limits.

use quadload_control::mpc::Mpc;
use quadload_control::offset_free::LoadForceObserver;
use quadload_control::schedule::{LqrMode, Saturation, Schedule, TrackerSettings};
use quadload_physics::integrator::Settings;
use quadload_physics::taut::idx;
use quadload_physics::{HybridPlant, Input, State};
use quadload_planner::plan::{plan, PlanOptions};
use quadload_planner::scenario::Scenario;
use quadload_reference::corridor::Corridor;
use quadload_reference::Reference;

/// The window scenario's plan as a reference table (planned once per test binary).
fn window_reference() -> (Reference, Scenario) {
    let (reference, sc, _) = window_plan();
    (reference, sc)
}

/// The window scenario's plan: reference, scenario and corridor (planned once per test
/// binary).
fn window_plan() -> (Reference, Scenario, Corridor) {
    use std::sync::OnceLock;
    static PLAN: OnceLock<(String, Scenario, String)> = OnceLock::new();
    let (csv, sc, corridor) = PLAN.get_or_init(|| {
        let path = format!("{}/../scenarios/window.toml", env!("CARGO_MANIFEST_DIR"));
        let sc = Scenario::load(&path).unwrap();
        let p = plan(&sc, &PlanOptions::default()).unwrap();
        assert!(p.summary.optimal);
        let corridor = quadload_planner::corridor::corridor(&sc, &p.trajectory).unwrap();
        (p.reference().to_csv(&sc.params), sc, corridor.to_csv())
    });
    (
        Reference::parse(csv, "window/reference.csv").unwrap(),
        sc.clone(),
        Corridor::parse(corridor, "window/corridor.csv").unwrap(),
    )
}

enum Controller {
    Lqr,
    Mpc(Box<Mpc>),
}

struct Run {
    /// RMS load-position error over the run (m).
    rms_load: f64,
    /// Largest load-position error over the run (m).
    max_load: f64,
    /// Least clearance of any body of the flown states (m; infinite without a scenario).
    clearance: f64,
    /// Largest obstacle slack the MPC used.
    slack: f64,
    /// Final full-state error.
    final_error: f64,
    max_load_error_last_second: f64,
    u_min: f64,
    u_max: f64,
    fallbacks: u64,
}

/// Closed loop: the hybrid plant (true parameters `plant`), the controller sampled every
/// `dt` with the command held in between.
fn fly(
    reference: &Reference,
    settings: TrackerSettings,
    plant_params: quadload_physics::Params,
    x0: State,
    c: Controller,
    extra: f64,
) -> Run {
    fly_among(reference, None, settings, plant_params, x0, c, extra)
}

/// [`fly`] with the plan's corridor and scenario: the MPC keeps the bodies on the free side
/// of the corridor's lines, and the run records the least clearance of the flown states.
fn fly_among(
    reference: &Reference,
    among: Option<(&Corridor, &Scenario)>,
    settings: TrackerSettings,
    plant_params: quadload_physics::Params,
    x0: State,
    mut c: Controller,
    extra: f64,
) -> Run {
    let schedule =
        Schedule::with_corridor(reference, settings.clone(), among.map(|(c, _)| c)).unwrap();
    let mut plant = HybridPlant::new(
        plant_params,
        x0,
        reference.start_time(),
        Settings {
            rtol: 1e-8,
            atol: 1e-8,
            ..Settings::default()
        },
    );
    let steps =
        ((reference.end_time() - reference.start_time() + extra) / settings.dt).round() as usize;
    let (mut sq, mut u_min, mut u_max, mut last_second, mut max_load) =
        (0.0, f64::INFINITY, f64::NEG_INFINITY, 0.0f64, 0.0f64);
    let (mut clearance, mut slack) = (f64::INFINITY, 0.0f64);
    let mut observer = LoadForceObserver::default();
    for j in 0..steps {
        let x = plant.state();
        let disturbance = observer.disturbance(&schedule, j, &x);
        let u: Input = match &mut c {
            Controller::Lqr => schedule.lqr_to(j, &x, &disturbance.moving_target(&schedule, j)),
            Controller::Mpc(m) => {
                let out = m.command_to(&schedule, j, &x, &disturbance);
                slack = slack.max(out.obstacle_slack);
                out.u
            }
        };
        if let Some((_, sc)) = among {
            if let Some(c) = sc.world().clearance(&x) {
                clearance = clearance.min(c.distance);
            }
        }
        observer.applied(j, &x, &u);
        u_min = u_min.min(u.min());
        u_max = u_max.max(u.max());
        let xr = schedule.x[j.min(schedule.len() - 1)];
        let e_load =
            ((x[idx::Y_L] - xr[idx::Y_L]).powi(2) + (x[idx::Z_L] - xr[idx::Z_L]).powi(2)).sqrt();
        sq += e_load * e_load;
        max_load = max_load.max(e_load);
        if (steps - j) as f64 * settings.dt <= 1.0 {
            last_second = last_second.max(e_load);
        }
        plant.advance(&u, settings.dt).unwrap();
    }
    let x = plant.state();
    Run {
        rms_load: (sq / steps as f64).sqrt(),
        max_load,
        clearance,
        slack,
        final_error: schedule.error(steps, &x),
        max_load_error_last_second: last_second,
        u_min,
        u_max,
        fallbacks: match &c {
            Controller::Mpc(m) => m.fallbacks,
            Controller::Lqr => 0,
        },
    }
}

fn settings(sc: &Scenario) -> TrackerSettings {
    TrackerSettings {
        params: sc.params,
        f_min: sc.bounds.f_min,
        f_max: sc.bounds.f_max,
        ..TrackerSettings::default()
    }
}

/// The paper's controllers: per-rotor clipping, no force estimate, obstacle-blind.
fn paper(sc: &Scenario) -> TrackerSettings {
    TrackerSettings {
        saturation: Saturation::PerRotor,
        offset_free: false,
        obstacle_constraints: false,
        ..settings(sc)
    }
}

fn perturbed(reference: &Reference) -> State {
    let mut x0 = reference.states[0];
    x0[idx::Y_L] += 0.15;
    x0[idx::Z_L] -= 0.1;
    x0[idx::PHI_L] += 0.1;
    x0
}

#[test]
fn both_controllers_converge_to_the_reference_from_a_perturbed_start() {
    let (reference, sc) = window_reference();
    let x0 = perturbed(&reference);
    for (name, c) in [
        ("LQR", Controller::Lqr),
        ("MPC", Controller::Mpc(Box::new(Mpc::new(20)))),
    ] {
        let run = fly(&reference, settings(&sc), sc.params, x0, c, 3.0);
        assert!(
            run.final_error < 0.02,
            "{name}: final error {}",
            run.final_error
        );
        assert!(
            run.max_load_error_last_second < 0.02,
            "{name}: load error in the last second {}",
            run.max_load_error_last_second
        );
        assert!(
            run.u_min >= sc.bounds.f_min - 1e-9 && run.u_max <= sc.bounds.f_max + 1e-9,
            "{name}: inputs [{}, {}]",
            run.u_min,
            run.u_max
        );
        assert_eq!(run.fallbacks, 0, "{name}: QP fallbacks");
    }
}

#[test]
fn the_time_varying_lqr_converges_too() {
    let (reference, sc) = window_reference();
    let s = TrackerSettings {
        lqr_mode: LqrMode::TimeVarying,
        ..settings(&sc)
    };
    let run = fly(
        &reference,
        s,
        sc.params,
        perturbed(&reference),
        Controller::Lqr,
        3.0,
    );
    assert!(run.final_error < 0.02, "final error {}", run.final_error);
}

#[test]
fn with_tighter_input_limits_mpc_tracks_the_load_better_than_lqr() {
    let (reference, sc) = window_reference();
    let peak = reference.inputs.iter().map(|u| u.max()).fold(0.0, f64::max);
    let s = TrackerSettings {
        f_max: 0.8 * peak,
        ..paper(&sc)
    };
    let lqr = fly(
        &reference,
        s.clone(),
        sc.params,
        reference.states[0],
        Controller::Lqr,
        2.0,
    );
    let mpc = fly(
        &reference,
        s.clone(),
        sc.params,
        reference.states[0],
        Controller::Mpc(Box::new(Mpc::new(20))),
        2.0,
    );
    println!(
        "F_max {:.3} N (reference peak {peak:.3}): RMS load error LQR {:.4} m, MPC {:.4} m",
        s.f_max, lqr.rms_load, mpc.rms_load
    );
    assert!(mpc.u_max <= s.f_max + 1e-9 && mpc.u_min >= s.f_min - 1e-9);
    assert!(
        mpc.rms_load < lqr.rms_load,
        "MPC {} vs LQR {}",
        mpc.rms_load,
        lqr.rms_load
    );
}

/// A reference that hovers at the origin for `seconds`.
fn hover_reference(sc: &Scenario, seconds: f64) -> Reference {
    let n = 20;
    let states = vec![State::zeros(); n + 1];
    let inputs = vec![quadload_physics::taut::hover_input(&sc.params); n];
    Reference::from_uniform_knots(seconds / n as f64, &states, &inputs)
}

#[test]
fn with_a_heavier_load_offset_free_tracking_removes_the_steady_offset_the_paper_keeps() {
    let (_, sc) = window_reference();
    let reference = hover_reference(&sc, 2.0);
    let heavy = quadload_physics::Params {
        m_l: 1.1 * sc.params.m_l,
        ..sc.params
    };
    for (name, make) in [
        ("LQR", (|| Controller::Lqr) as fn() -> Controller),
        ("MPC", || Controller::Mpc(Box::new(Mpc::new(20)))),
    ] {
        // Hover 2 s past the reference's end: the offset is the steady one.
        let paper_run = fly(&reference, paper(&sc), heavy, State::zeros(), make(), 4.0);
        let ours = fly(
            &reference,
            settings(&sc),
            heavy,
            State::zeros(),
            make(),
            4.0,
        );
        println!(
            "{name}, load 10% heavier: load error in the last second, paper {:.2e} m, offset-free {:.2e} m",
            paper_run.max_load_error_last_second, ours.max_load_error_last_second
        );
        assert!(
            paper_run.max_load_error_last_second > 2e-3,
            "{name}: the paper's controller keeps an offset ({} m)",
            paper_run.max_load_error_last_second
        );
        assert!(
            ours.max_load_error_last_second < 1e-4,
            "{name}: offset-free tracking leaves {} m",
            ours.max_load_error_last_second
        );
        assert!(
            ours.final_error < 1e-3,
            "{name}: final error {}",
            ours.final_error
        );
    }
}

#[test]
fn on_the_window_with_a_heavier_load_offset_free_tracking_beats_the_paper() {
    let (reference, sc) = window_reference();
    let heavy = quadload_physics::Params {
        m_l: 1.1 * sc.params.m_l,
        ..sc.params
    };
    let ours_lqr = TrackerSettings {
        lqr_mode: LqrMode::TimeVarying,
        ..settings(&sc)
    };
    for (name, make, ours_settings, bound) in [
        (
            "LQR",
            (|| Controller::Lqr) as fn() -> Controller,
            ours_lqr,
            2e-3,
        ),
        (
            "MPC",
            || Controller::Mpc(Box::new(Mpc::new(20))),
            settings(&sc),
            2e-3,
        ),
    ] {
        let x0 = reference.states[0];
        let paper_run = fly(&reference, paper(&sc), heavy, x0, make(), 2.0);
        let ours = fly(&reference, ours_settings, heavy, x0, make(), 2.0);
        println!(
            "{name}, window, load 10% heavier: RMS load error paper {:.2e} m, ours {:.2e} m",
            paper_run.rms_load, ours.rms_load
        );
        assert!(
            ours.rms_load < bound && ours.rms_load < 0.5 * paper_run.rms_load,
            "{name}: offset-free {} m against the paper's {} m",
            ours.rms_load,
            paper_run.rms_load
        );
    }
}

#[test]
fn under_tight_limits_our_lqr_stays_on_the_reference_where_the_papers_loses_it() {
    let (reference, sc) = window_reference();
    let peak = reference.inputs.iter().map(|u| u.max()).fold(0.0, f64::max);
    // The demo's tight experiment: 0.85 x the peak thrust.
    let f_max = (0.85 * peak * 100.0).round() / 100.0;
    let x0 = reference.states[0];
    let papers = fly(
        &reference,
        TrackerSettings {
            f_max,
            ..paper(&sc)
        },
        sc.params,
        x0,
        Controller::Lqr,
        2.0,
    );
    // Ours: the moment first, the time-varying gains (the per-point gains with the moment
    // first still lose the load by 1.7 m here), offset-free.
    let ours = fly(
        &reference,
        TrackerSettings {
            f_max,
            lqr_mode: LqrMode::TimeVarying,
            ..settings(&sc)
        },
        sc.params,
        x0,
        Controller::Lqr,
        2.0,
    );
    println!(
        "F_max {f_max} N: LQR max load error, the paper's {:.3} m, ours {:.3} m",
        papers.max_load, ours.max_load
    );
    assert!(
        papers.max_load > 1.0,
        "the paper's LQR: {} m",
        papers.max_load
    );
    assert!(ours.max_load < 1.0, "ours: {} m", ours.max_load);
    assert!(ours.u_min >= sc.bounds.f_min - 1e-12 && ours.u_max <= f_max + 1e-12);
}

/// The window planned again with the rotor limit `f_max`: reference and corridor.
fn window_replanned(f_max: f64) -> (Reference, Corridor) {
    let (_, sc) = window_reference();
    let mut sc = sc;
    sc.bounds.f_max = f_max;
    let p = plan(&sc, &PlanOptions::default()).unwrap();
    assert!(p.summary.optimal, "{}", p.summary.status);
    let corridor = quadload_planner::corridor::corridor(&sc, &p.trajectory).unwrap();
    (p.reference(), corridor)
}

#[test]
fn under_tight_limits_the_obstacle_aware_mpc_on_the_replanned_window_keeps_every_body_clear() {
    let (reference, sc, corridor) = window_plan();
    let peak = reference.inputs.iter().map(|u| u.max()).fold(0.0, f64::max);
    let f_max = (0.85 * peak * 100.0).round() / 100.0;
    let (slower, slower_corridor) = window_replanned(f_max);
    let papers = fly_among(
        &reference,
        Some((&corridor, &sc)),
        TrackerSettings {
            f_max,
            ..paper(&sc)
        },
        sc.params,
        reference.states[0],
        Controller::Mpc(Box::new(Mpc::new(20))),
        2.0,
    );
    let mut ours = Vec::new();
    for (name, obstacle_constraints) in [("ours", true), ("ours without obstacle rows", false)] {
        let run = fly_among(
            &slower,
            Some((&slower_corridor, &sc)),
            TrackerSettings {
                f_max,
                obstacle_constraints,
                ..settings(&sc)
            },
            sc.params,
            slower.states[0],
            Controller::Mpc(Box::new(Mpc::new(20))),
            2.0,
        );
        println!(
            "F_max {f_max} N, {name} on the re-planned window ({:.3} s against {:.3} s): least clearance {:.4} m, RMS load error {:.4} m, largest slack {:.2e} m",
            slower.end_time(), reference.end_time(), run.clearance, run.rms_load, run.slack
        );
        ours.push(run);
    }
    println!(
        "F_max {f_max} N, the paper's MPC on the plan: least clearance {:.4} m, RMS {:.4} m",
        papers.clearance, papers.rms_load
    );
    assert!(
        papers.clearance < 0.0,
        "the paper's MPC: {}",
        papers.clearance
    );
    assert!(ours[0].clearance > 0.0, "ours: {}", ours[0].clearance);
}

#[test]
fn a_vehicle_lagging_its_plan_takes_the_obstacle_rows_of_where_it_is() {
    // The plan made for the nominal limits flown with the tight ones: the vehicle falls
    // behind its reference. Rows of the reference's own time would lie behind the wall it has
    // not passed yet and throw it off (with them it lost the load by tens of metres).
    let (reference, sc, corridor) = window_plan();
    let peak = reference.inputs.iter().map(|u| u.max()).fold(0.0, f64::max);
    let f_max = (0.85 * peak * 100.0).round() / 100.0;
    let run = fly_among(
        &reference,
        Some((&corridor, &sc)),
        TrackerSettings {
            f_max,
            ..settings(&sc)
        },
        sc.params,
        reference.states[0],
        Controller::Mpc(Box::new(Mpc::new(20))),
        2.0,
    );
    println!(
        "F_max {f_max} N on the nominal plan, MPC ours: least clearance {:.4} m, max load error {:.3} m, RMS {:.4} m, largest slack {:.3} m",
        run.clearance, run.max_load, run.rms_load, run.slack
    );
    assert!(run.max_load < 1.0, "max load error {} m", run.max_load);
    assert_eq!(run.fallbacks, 0);
}
