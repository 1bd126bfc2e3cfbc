//! The shipped scenarios (the paper's three, two_gaps for the choice of route, beam for the
//! link), planned end to end and checked independently of the optimizer: optimal status and
//! acceptance, clearance of the quadrotor, load and link (`d_min` at knots, `d_min / 2`
//! between), every box corner inside the world, pitch, pitch rate and tension between knots,
//! the goal, the defect against the exact model, the order of the integration scheme along
//! the plan and the reference through the knots.

use quadload_physics::integrator::{Dopri5, Settings, Stop};
use quadload_physics::{rk4, taut, Link};
use quadload_planner::nlp::SUBSTEPS;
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
    assert_eq!(summary.rejection(scenario.params.link), None, "{name}");
    let d_min = scenario.problem.d_min;
    assert_eq!(summary.acceptance.min_clearance_between_knots, d_min / 2.0);
    // Quadrotor, load and link: d_min at the knots, d_min / 2 between them.
    let at = verification.clearance_at_knots.as_ref().unwrap();
    let between = verification.clearance_between_knots.as_ref().unwrap();
    assert!(
        at.distance >= d_min - 1e-6,
        "{name}: clearance at knots {at:?}"
    );
    assert!(
        between.distance >= d_min / 2.0,
        "{name}: clearance between knots {between:?}"
    );
    let link = verification.link_clearance.unwrap();
    assert!(link >= d_min / 2.0, "{name}: link clearance {link}");
    // Every corner of every box inside the world, at and between knots.
    assert!(
        verification.world_excess_at_knots <= 1e-6
            && verification.world_excess_between_knots <= 1e-6,
        "{name}: a box sticks out of the world by {} / {}",
        verification.world_excess_at_knots,
        verification.world_excess_between_knots
    );
    // Pitch and pitch rate between knots (to the solver's tolerance).
    assert!(
        verification.max_pitch_between_knots <= scenario.bounds.phi_q_max * (1.0 + 1e-6),
        "{name}: pitch {} between knots",
        verification.max_pitch_between_knots
    );
    assert!(
        verification.max_pitch_rate_between_knots <= scenario.bounds.dphi_q_max * (1.0 + 1e-6),
        "{name}: pitch rate {} between knots",
        verification.max_pitch_rate_between_knots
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
        assert!(
            verification.min_tension_between_knots >= scenario.bounds.t_min,
            "{name}: tension between knots {} < T_min = {}",
            verification.min_tension_between_knots,
            scenario.bounds.t_min
        );
        assert!(!verification.slack_between_knots);
    }
    assert!(
        verification.thrust_range[0] >= scenario.bounds.f_min - 1e-6
            && verification.thrust_range[1] <= scenario.bounds.f_max + 1e-6
    );
    // The exact model from each knot reaches the next within 1e-4 (relative to max(1, |x|)).
    assert!(
        verification.max_defect <= 1e-4,
        "{name}: one-interval defect {}",
        verification.max_defect
    );

    // The scheme's order along the plan: from each knot, the planner's SUBSTEPS RK4 steps
    // against twice as many, both measured against a tight integration of the nonlinear
    // model. A 4th-order scheme's error over the interval shrinks by about 2^4 = 16.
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
        let full = rk4::integrate(&params, &x, &u, h, SUBSTEPS);
        let two_halves = rk4::integrate(&params, &x, &u, h, 2 * SUBSTEPS);
        let (e_full, e_half) = ((full - exact).amax(), (two_halves - exact).amax());
        // The plan's next knot is the planner's step, up to IPOPT's tolerance, and the
        // reference the controllers track passes through it.
        assert!(
            (traj.states[k + 1] - full).amax() < 1e-6,
            "{name}: knot {k} is not the planner's step"
        );
        let reference = result.reference();
        let (at_end, _) = reference.at(&params, traj.time(k) + h * (1.0 - 1e-12));
        assert!(
            (at_end - full).amax() < 1e-8,
            "{name}: the reference does not reach knot {}",
            k + 1
        );
        if e_full > 1e-10 {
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

/// The beam: a thin beam across the straight route. Hanging straight, the boxes pass
/// on either side of it with the cable through it; the plan keeps the link clear.
#[test]
fn beam_across_the_route() {
    check("beam");
}

/// A plan with the cable through the beam is never accepted: a level flight straight through
/// keeps both boxes clear of the beam (the load below it, the quadrotor above) but not the
/// link, and the verification and the acceptance check catch it.
#[test]
fn a_plan_with_the_link_through_the_beam_is_refused() {
    use quadload_planner::plan::{Acceptance, PlanSummary};
    use quadload_planner::trajectory::Trajectory;
    use quadload_planner::verify::verify;
    let scenario = shipped("beam");
    let n = 50;
    let states: Vec<_> = (0..=n)
        .map(|k| {
            let mut x = scenario.start;
            x[0] = 6.0 * k as f64 / n as f64;
            x
        })
        .collect();
    let hover = taut::hover_input(&scenario.params);
    let trajectory = Trajectory {
        h: 0.06,
        states,
        inputs: vec![hover; n],
    };
    let verification = verify(&scenario, &trajectory);
    let world = scenario.world();
    let through_beam = trajectory.states.iter().filter(|x| {
        let (load, quad) = world.link_segment(x);
        load[1] < 0.40 && quad[1] > 0.46 && (2.0..=4.0).contains(&load[0])
    });
    assert!(
        through_beam.count() > 5,
        "test design: the cable crosses the beam"
    );
    let link = verification.link_clearance.unwrap();
    assert!(link < 0.0, "link clearance {link}");
    let at = verification.clearance_at_knots.clone().unwrap();
    assert_eq!(at.body, "link");
    assert!(at.distance < 0.0);
    let summary = PlanSummary {
        scenario: scenario.name.clone(),
        scenario_hash: scenario.hash.clone(),
        status: "SolveSucceeded".into(),
        optimal: true,
        iterations: 1,
        solve_seconds: 0.0,
        warm_start_seconds: 0.0,
        objective: 0.0,
        final_time: trajectory.final_time(),
        knots: n + 1,
        variables: 0,
        constraints: 0,
        scheme: String::new(),
        solves: 1,
        repairs: Vec::new(),
        diagnosis: None,
        acceptance: Acceptance::of(&scenario),
        margins: scenario.margins,
        envelope: scenario.envelope,
        verification,
        starts: Vec::new(),
        workers: 0,
        wall_seconds: 0.0,
    };
    let why = summary
        .rejection(scenario.params.link)
        .expect("the link through the beam must be refused");
    assert!(why.contains("link") && why.contains("beam"), "{why}");
}

/// A world box low enough that the quadrotor's box, passing over the beam, meets its ceiling:
/// the corner rows bind (corners `d_min / 2` inside at the knots) and every corner stays
/// inside between knots as well, where only the centres were bounded before.
#[test]
fn the_world_box_binds_every_corner() {
    let path = format!("{}/../scenarios/beam.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("z = [-2.5, 3.0]", "z = [-2.5, 1.8]");
    let scenario = Scenario::from_str(&text, "beam-low-ceiling.toml").unwrap();
    assert_eq!(scenario.bounds.world_z, [-2.5, 1.8], "test design");
    // The search's first route, over the beam (the other routes go below it, away from the
    // ceiling).
    let options = PlanOptions {
        starts: 1,
        ..PlanOptions::default()
    };
    let result = plan(&scenario, &options).unwrap();
    let summary = &result.summary;
    assert_eq!(summary.rejection(scenario.params.link), None);
    let verification = &summary.verification;
    let margin = scenario.problem.d_min / 2.0;
    // Binding at the knots: some corner is exactly the margin inside.
    assert!(
        (verification.world_excess_at_knots + margin).abs() < 1e-5,
        "corners at knots {} (expected -{margin})",
        verification.world_excess_at_knots
    );
    assert!(
        verification.world_excess_between_knots <= 0.0,
        "a corner leaves the world between knots by {}",
        verification.world_excess_between_knots
    );
    assert!(verification.link_clearance.unwrap() >= scenario.problem.d_min / 2.0);
}
