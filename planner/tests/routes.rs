//! Several routes, the best one kept: the search's routes from distinct homotopy classes, the
//! window's better local optimum (checked against the mirror image of the mirrored window's
//! plan), the route choice of `two_gaps.toml`, and the worker protocol (same result as
//! in-process; a failed or stuck worker is a start's status, not a lost plan or a hang).

use std::time::{Duration, Instant};

use quadload_physics::taut::{self, idx};
use quadload_physics::State;
use quadload_planner::plan::{plan, PlanError, PlanOptions};
use quadload_planner::scenario::Scenario;
use quadload_planner::search::routes;
use quadload_planner::trajectory::Trajectory;
use quadload_planner::verify::verify;
use quadload_planner::worker::{run_worker, Job, JobResult, WorkerCommand};

fn text(name: &str) -> String {
    std::fs::read_to_string(format!(
        "{}/../scenarios/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

fn shipped(name: &str) -> Scenario {
    Scenario::from_str(&text(name), name).unwrap()
}

/// The objective of the NLP at a trajectory (cost of `scenarios/README.md`).
fn objective(scenario: &Scenario, traj: &Trajectory) -> f64 {
    let t = traj.final_time();
    let hover = taut::hover_input(&scenario.params);
    let r = scenario.problem.r;
    let mut f = scenario.problem.q1 * t + scenario.problem.q2 * t * t;
    for u in &traj.inputs {
        let du = u - hover;
        for a in 0..2 {
            for c in 0..2 {
                f += du[a] * r[a][c] * du[c];
            }
        }
    }
    f
}

#[test]
fn the_window_has_two_routes_one_per_swing_direction() {
    let scenario = shipped("window");
    let found = routes(&scenario, 4).unwrap();
    assert!(found.len() >= 2, "{found:?}");
    let mut signatures: Vec<&str> = found.iter().map(|r| r.signature.as_str()).collect();
    signatures.sort();
    signatures.dedup();
    assert_eq!(signatures.len(), found.len(), "repeated classes: {found:?}");
    // One route passes the quadrotor first (load swung back), one the load first.
    let swings: Vec<f64> = found
        .iter()
        .map(|r| {
            r.waypoints
                .iter()
                .map(|w| w.phi_l.unwrap())
                .fold(0.0, |a: f64, b| if b.abs() > a.abs() { b } else { a })
        })
        .collect();
    assert!(
        swings.iter().any(|&s| s > 0.5) && swings.iter().any(|&s| s < -0.5),
        "swings {swings:?}"
    );
    // Every route is clear of the wall (densely, with the exact geometry).
    for route in &found {
        let mut configs = vec![[0.0, 0.0, 0.0]];
        configs.extend(route.waypoints.iter().map(|w| [w.y, w.z, w.phi_l.unwrap()]));
        configs.push([6.0, 0.0, 0.0]);
        for pair in configs.windows(2) {
            for i in 0..=100 {
                let t = i as f64 / 100.0;
                let mut x = State::zeros();
                for (j, s) in [idx::Y_L, idx::Z_L, idx::PHI_L].into_iter().enumerate() {
                    x[s] = pair[0][j] + t * (pair[1][j] - pair[0][j]);
                }
                let c = scenario.world().clearance(&x).unwrap();
                assert!(c.distance >= scenario.problem.d_min, "{x:?}: {c:?}");
            }
        }
    }
}

/// `window.toml` mirrored in `y` (flying from 0 to -6).
fn mirrored_window() -> Scenario {
    let text = text("window")
        .replace(
            "[[2.9, -3.0], [3.1, -3.0], [3.1, -0.15], [2.9, -0.15]]",
            "[[-2.9, -3.0], [-3.1, -3.0], [-3.1, -0.15], [-2.9, -0.15]]",
        )
        .replace(
            "[[2.9, 0.75], [3.1, 0.75], [3.1, 3.5], [2.9, 3.5]]",
            "[[-2.9, 0.75], [-3.1, 0.75], [-3.1, 3.5], [-2.9, 3.5]]",
        )
        .replace("[goal]\ny_L = 6.0", "[goal]\ny_L = -6.0")
        .replace("y = [-1.5, 7.5]", "y = [-7.5, 1.5]");
    let scenario = Scenario::from_str(&text, "window mirrored").unwrap();
    assert_eq!(scenario.goal[idx::Y_L], -6.0, "the mirror did not apply");
    assert!(scenario.obstacles[0].polygon.vertices()[0][0] < 0.0);
    scenario
}

/// The mirror image `y -> -y` of a trajectory: angles, rates and the rotor roles flip.
fn mirror(traj: &Trajectory) -> Trajectory {
    Trajectory {
        h: traj.h,
        states: traj
            .states
            .iter()
            .map(|x| {
                let mut m = *x;
                for i in [
                    idx::Y_L,
                    idx::PHI_L,
                    idx::PHI_Q,
                    idx::DY_L,
                    idx::DPHI_L,
                    idx::DPHI_Q,
                ] {
                    m[i] = -x[i];
                }
                m
            })
            .collect(),
        inputs: traj
            .inputs
            .iter()
            .map(|u| quadload_physics::Input::new(u[1], u[0]))
            .collect(),
    }
}

#[test]
fn the_window_plan_is_the_better_swing_and_matches_the_mirrored_scenario() {
    let scenario = shipped("window");
    let result = plan(&scenario, &PlanOptions::default()).unwrap();
    let summary = &result.summary;
    assert!(summary.rejection(scenario.params.link).is_none());
    assert!(summary.objective <= 4.50, "objective {}", summary.objective);
    assert!(summary.starts.len() >= 2, "{:?}", summary.starts);
    let chosen: Vec<_> = summary.starts.iter().filter(|s| s.chosen).collect();
    assert_eq!(chosen.len(), 1);
    assert_eq!(chosen[0].objective, Some(summary.objective));
    // Both swings are solved. With the link as a collision body and three RK4 substeps the
    // search's first route (quadrotor first) reaches 4.493 itself, and the load-first route,
    // which gave 4.480 with one RK4 step per interval, now ends at 5.03 with the tension
    // below T_min between knots (refused): the choice is made among verified starts only.
    let signatures: std::collections::HashSet<_> =
        summary.starts.iter().map(|s| s.signature.clone()).collect();
    assert_eq!(
        signatures.len(),
        summary.starts.len(),
        "{:?}",
        summary.starts
    );
    for start in summary.starts.iter().filter(|s| s.accepted) {
        assert!(start.objective.unwrap() >= summary.objective);
    }

    // The mirrored scenario's best plan, mirrored back, satisfies the window and costs the
    // same.
    let mirrored = mirrored_window();
    let other = plan(&mirrored, &PlanOptions::default()).unwrap();
    assert!(other.summary.rejection(mirrored.params.link).is_none());
    let back = mirror(&other.trajectory);
    let check = verify(&scenario, &back);
    assert!(check.keeps_distance(scenario.problem.d_min), "{check:?}");
    assert!(check.goal_error < 1e-6 && (back.states[0] - scenario.start).amax() < 1e-9);
    assert!(check.min_tension_at_knots >= scenario.bounds.t_min - 1e-6);
    let cost = objective(&scenario, &back);
    assert!((cost - other.summary.objective).abs() < 1e-9);
    assert!(
        (cost - summary.objective).abs() < 1e-3,
        "mirrored {cost} against {}",
        summary.objective
    );
    // And the cost formula is the solver's.
    assert!((objective(&scenario, &result.trajectory) - summary.objective).abs() < 1e-9);
}

#[test]
fn two_gaps_takes_the_lower_gap_although_the_window_comes_first() {
    let scenario = shipped("two_gaps");
    let result = plan(&scenario, &PlanOptions::default()).unwrap();
    let summary = &result.summary;
    assert!(
        summary.rejection(scenario.params.link).is_none(),
        "{:?}",
        summary.rejection(scenario.params.link)
    );
    // The search's first route (through the window, 4.49) is clearly worse than the lower
    // gap (4.30).
    let first = &summary.starts[0];
    assert!(!first.chosen, "{:?}", summary.starts);
    assert!(
        first.objective.unwrap() > summary.objective + 0.15,
        "{:?}",
        summary.starts
    );
    // Where the load crosses the wall plane (y = 3) it is below the wall between the gaps.
    let traj = &result.trajectory;
    let k = traj
        .states
        .windows(2)
        .position(|w| w[0][idx::Y_L] < 3.0 && w[1][idx::Y_L] >= 3.0)
        .unwrap();
    assert!(traj.states[k][idx::Z_L] < -0.9, "{:?}", traj.states[k]);
    let quad = taut::quad_position(&scenario.params, &traj.states[k]);
    assert!(quad[1] < -0.9, "the quadrotor passes at z = {}", quad[1]);
}

fn job(name: &str, start: usize) -> Job {
    let scenario = shipped(name);
    let found = routes(&scenario, 4).unwrap();
    let options = PlanOptions::default();
    Job {
        scenario_text: text(name),
        origin: name.into(),
        start,
        waypoints: found[start].waypoints.clone(),
        midpoints: options.midpoints,
        prune_distance: options.prune_distance,
        progress_every: 0,
        ipopt: options.ipopt.clone(),
        deadline: None,
        margins: None,
    }
}

#[test]
fn a_job_through_the_protocol_gives_the_in_process_plan_bit_for_bit() {
    let scenario = shipped("window");
    let direct = plan(
        &scenario,
        &PlanOptions {
            starts: 1,
            ..PlanOptions::default()
        },
    )
    .unwrap();
    let input = serde_json::to_string(&job("window", 0)).unwrap();
    let mut output = Vec::new();
    run_worker(input.as_bytes(), &mut output).unwrap();
    let line = String::from_utf8(output).unwrap();
    let json = line
        .lines()
        .find_map(|l| l.strip_prefix(quadload_planner::worker::RESULT_MARKER))
        .unwrap();
    let JobResult::Solved(solved) = serde_json::from_str(json).unwrap() else {
        panic!("{json}")
    };
    assert_eq!(solved.trajectory, direct.trajectory);
    assert_eq!(
        solved.objective.to_bits(),
        direct.summary.objective.to_bits()
    );
    assert_eq!(solved.iterations, direct.summary.iterations);
}

#[test]
fn a_bad_job_is_an_error_not_a_panic() {
    let mut output = Vec::new();
    assert!(run_worker("{not json".as_bytes(), &mut output).is_err());
    let mut bad = job("window", 0);
    bad.scenario_text = "name = ".into();
    let input = serde_json::to_string(&bad).unwrap();
    run_worker(input.as_bytes(), &mut output).unwrap();
    let text = String::from_utf8(output).unwrap();
    assert!(text.contains("Failed"), "{text}");
}

fn with_worker(program: &str, args: &[&str], timeout: Duration) -> PlanOptions {
    PlanOptions {
        worker: Some(WorkerCommand {
            program: program.into(),
            args: args.iter().map(|a| a.to_string()).collect(),
            scenario_text: text("window"),
        }),
        start_timeout: timeout,
        ..PlanOptions::default()
    }
}

#[test]
fn failed_and_stuck_workers_are_reported_per_start_without_hanging() {
    let scenario = shipped("window");
    // A worker that exits without answering.
    let failed = plan(
        &scenario,
        &with_worker("false", &[], Duration::from_secs(30)),
    );
    let Err(PlanError::AllStartsFailed(message)) = failed else {
        panic!("not refused")
    };
    assert!(
        message.contains("start 0") && message.contains("start 1"),
        "{message}"
    );
    assert!(message.contains("without a result"), "{message}");
    // One that never answers is killed at the timeout.
    let started = Instant::now();
    let stuck = plan(
        &scenario,
        &with_worker("sleep", &["30"], Duration::from_millis(300)),
    );
    assert!(started.elapsed() < Duration::from_secs(10));
    let Err(PlanError::AllStartsFailed(message)) = stuck else {
        panic!("not refused")
    };
    assert!(message.contains("timed out"), "{message}");
    // A program that does not exist.
    let missing = plan(
        &scenario,
        &with_worker("/nonexistent/worker", &[], Duration::from_secs(30)),
    );
    assert!(matches!(missing, Err(PlanError::AllStartsFailed(m)) if m.contains("cannot start")));
    // A scenario text that is not the scenario's.
    let mut options = with_worker("false", &[], Duration::from_secs(30));
    if let Some(worker) = options.worker.as_mut() {
        worker.scenario_text.push('\n');
    }
    assert!(matches!(
        plan(&scenario, &options),
        Err(PlanError::WorkerScenario { .. })
    ));
}
