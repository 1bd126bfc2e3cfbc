//! The three scenarios of the paper and two_gaps (the choice of route), planned end to end
//! and checked independently of the optimizer: optimal status, positive clearance at and
//! between knots, the goal, the tension, and the order of the integration scheme along the
//! plan.

use quadload_physics::integrator::{Dopri5, Settings, Stop};
use quadload_physics::rk4::step_generic as rk4_step;
use quadload_physics::{taut, Link, State};
use quadload_planner::plan::{plan, PlanOptions};
use quadload_planner::scenario::Scenario;

fn shipped(name: &str) -> Scenario {
    let path = format!("{}/../scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn check(name: &str) {
    let scenario = shipped(name);
    let result = plan(&scenario, &PlanOptions::default()).unwrap();
    let summary = &result.summary;
    let verification = &summary.verification;
    assert!(summary.optimal, "{name}: IPOPT status {}", summary.status);
    let at = verification.clearance_at_knots.as_ref().unwrap();
    let between = verification.clearance_between_knots.as_ref().unwrap();
    assert!(
        at.distance >= scenario.problem.d_min - 1e-6,
        "{name}: clearance at knots {at:?}"
    );
    assert!(
        between.distance > 0.0,
        "{name}: clearance between knots {between:?}"
    );
    assert!(
        verification.goal_error < 1e-6,
        "{name}: goal error {}",
        verification.goal_error
    );
    if scenario.params.link == Link::Cable {
        assert!(
            verification.min_tension_at_knots >= scenario.bounds.t_min - 1e-6,
            "{name}: tension {}",
            verification.min_tension_at_knots
        );
        assert!(verification.min_tension_between_knots > 0.0 && !verification.slack_between_knots);
    }
    assert!(
        verification.thrust_range[0] >= scenario.bounds.f_min - 1e-6
            && verification.thrust_range[1] <= scenario.bounds.f_max + 1e-6
    );

    // The scheme's order along the plan: from each knot, one RK4 step of h against two of
    // h/2, both measured against a tight integration of the nonlinear model. A 4th-order
    // scheme's error over the interval shrinks by about 2^4 = 16.
    let traj = &result.trajectory;
    let params = scenario.params;
    let h = traj.h;
    let mut ratios = Vec::new();
    for k in 0..traj.n() {
        let (x, u) = (traj.states[k], traj.inputs[k]);
        let mut tight = Dopri5::<8>::new(Settings {
            rtol: 1e-13,
            atol: 1e-13,
            ..Settings::default()
        });
        let Stop::Reached(exact) = tight
            .integrate(|_t, x| taut::derivative(&params, x, &u), 0.0, x, h, None)
            .unwrap()
        else {
            unreachable!()
        };
        let full = State::from(rk4_step(&params, &x.into(), &u.into(), h));
        let half = rk4_step(&params, &x.into(), &u.into(), h / 2.0);
        let two_halves = State::from(rk4_step(&params, &half, &u.into(), h / 2.0));
        let (e_full, e_half) = ((full - exact).amax(), (two_halves - exact).amax());
        // The plan's next knot is the RK4 step, up to IPOPT's tolerance.
        assert!(
            (traj.states[k + 1] - full).amax() < 1e-6,
            "{name}: knot {k} is not the RK4 step"
        );
        if e_full > 1e-9 {
            ratios.push(e_full / e_half);
        }
    }
    assert!(
        !ratios.is_empty(),
        "{name}: every interval is below the noise floor"
    );
    ratios.sort_by(f64::total_cmp);
    let median = ratios[ratios.len() / 2];
    assert!(
        (10.0..26.0).contains(&median),
        "{name}: median error ratio {median} (16 for 4th order)"
    );
    assert!(
        verification.max_defect < 1e-2,
        "{name}: one-interval defect {}",
        verification.max_defect
    );
}

#[test]
fn window() {
    check("window");
}

#[test]
fn inverted_pendulum_with_a_rod() {
    check("inverted_pendulum");
}

#[test]
fn offset_triangles() {
    check("triangles");
}

#[test]
fn two_gaps() {
    check("two_gaps");
}
