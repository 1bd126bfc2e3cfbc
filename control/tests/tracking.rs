//! The trackers on the nonlinear hybrid plant, without FMI: convergence from a perturbed
//! start, input bounds, and the paper's comparison under tighter input limits.

use quadload_control::mpc::Mpc;
use quadload_control::schedule::{LqrMode, Schedule, TrackerSettings};
use quadload_physics::integrator::Settings;
use quadload_physics::taut::idx;
use quadload_physics::{HybridPlant, Input, State};
use quadload_planner::plan::{plan, PlanOptions};
use quadload_planner::scenario::Scenario;
use quadload_reference::Reference;

/// The window scenario's plan as a reference table (planned once per test binary).
fn window_reference() -> (Reference, Scenario) {
    use std::sync::OnceLock;
    static CSV: OnceLock<(String, Scenario)> = OnceLock::new();
    let (csv, sc) = CSV.get_or_init(|| {
        let path = format!("{}/../scenarios/window.toml", env!("CARGO_MANIFEST_DIR"));
        let sc = Scenario::load(&path).unwrap();
        let p = plan(&sc, &PlanOptions::default()).unwrap();
        assert!(p.summary.optimal);
        (p.reference().to_csv(&sc.params), sc)
    });
    (
        Reference::parse(csv, "window/reference.csv").unwrap(),
        sc.clone(),
    )
}

enum Controller {
    Lqr,
    Mpc(Box<Mpc>),
}

struct Run {
    /// RMS load-position error over the run (m).
    rms_load: f64,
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
    mut c: Controller,
    extra: f64,
) -> Run {
    let schedule = Schedule::new(reference, settings.clone()).unwrap();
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
    let (mut sq, mut u_min, mut u_max, mut last_second) =
        (0.0, f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
    for j in 0..steps {
        let x = plant.state();
        let u: Input = match &mut c {
            Controller::Lqr => schedule.lqr(j, &x),
            Controller::Mpc(m) => m.command(&schedule, j, &x).u,
        };
        u_min = u_min.min(u.min());
        u_max = u_max.max(u.max());
        let xr = schedule.x[j.min(schedule.len() - 1)];
        let e_load =
            ((x[idx::Y_L] - xr[idx::Y_L]).powi(2) + (x[idx::Z_L] - xr[idx::Z_L]).powi(2)).sqrt();
        sq += e_load * e_load;
        if (steps - j) as f64 * settings.dt <= 1.0 {
            last_second = last_second.max(e_load);
        }
        plant.advance(&u, settings.dt).unwrap();
    }
    let x = plant.state();
    Run {
        rms_load: (sq / steps as f64).sqrt(),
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
        ..settings(&sc)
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
