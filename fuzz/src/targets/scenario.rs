//! `scenario`: the planner's scenario reader (`Scenario::from_str`: TOML syntax, the file's
//! shape, the validation), then what `quadload plan` does before the NLP: the world's bodies
//! at the start and goal, their distances to the obstacles, the NLP's specification and,
//! with waypoints, the initial trajectory.
//!
//! What must hold: every refusal names the file first; an accepted scenario satisfies the
//! documented ranges (N in 2..=MAX_INTERVALS, F_min < F_max, 0 < h_min < h_max, a non-empty
//! world box holding start and goal), carries the hash of its text, and reads the same twice.

use quadload_planner::geometry::distance;
use quadload_planner::scenario::{fnv1a64, Scenario, MAX_INTERVALS};
use quadload_planner::{solve, warm};

use super::{text, Format, Outcome, Target, TIME_LIMIT_SECONDS};

const ORIGIN: &str = "fuzz.toml";

pub const TARGET: Target = Target {
    name: "scenario",
    about: "planner scenario TOML (syntax, shape, validation), then the world at start and goal, the NLP spec, the warm start from waypoints",
    format: Format::Text,
    dictionary: &[
        "name = ", "description = ", "[vehicle]\n", "m_Q = ", "m_L = ", "l = ", "J_Q = ",
        "l_Q = ", "g = ", "link = \"rod\"", "link = \"cable\"", "[bodies.quadrotor]\n",
        "[bodies.load]\n", "[bodies.link]\n", "diameter = ", "width = ", "height = ",
        "[[obstacles]]\n", "vertices = ", "[[0, 0], [1, 0], [1, 1]]", "[start]\n", "[goal]\n",
        "y_L = ", "z_L = ", "phi_L = ", "phi_Q = ", "dy_L = ", "dz_L = ", "dphi_L = ",
        "dphi_Q = ", "[bounds]\n", "F_min = ", "F_max = ", "phi_Q_max = ", "dphi_Q_max = ",
        "phi_L_max = ", "T_min = ", "[bounds.world]\n", "y = ", "z = ", "[problem]\n", "N = ",
        "q1 = ", "q2 = ", "R = ", "[[1, 0], [0, 1]]", "d_min = ", "h_min = ", "h_max = ",
        "[warm_start]\n", "waypoints = ", "[solver]\n", "max_iter = ", "tol = ",
        "print_level = ", "[", "]", "[[", "]]", "=", "\"", "'''", "\"\"\"", "{", "}", ",", "\n",
        "#", ".", "true", "false", "1979-05-27T07:32:00Z", "[-1e308, 1e308]", "inf", "nan",
        "\\u0000", "a.b.c = 1\n", "[[1e9, 1e9], [-1e9, 1e9], [0, -1e9]]",
    ],
    time_limit_seconds: TIME_LIMIT_SECONDS,
    run,
};

fn run(bytes: &[u8]) -> Outcome {
    let text = text(bytes);
    let scenario = match Scenario::from_str(&text, ORIGIN) {
        Ok(scenario) => scenario,
        Err(error) => {
            let message = error.to_string();
            assert!(
                message.starts_with(ORIGIN),
                "a scenario error must start with the file name: {message}"
            );
            return Outcome::refused(message);
        }
    };
    check(&scenario, &text);
    exercise(&scenario);
    Outcome::Accepted
}

fn check(scenario: &Scenario, text: &str) {
    let problem = &scenario.problem;
    let bounds = &scenario.bounds;
    assert!(
        (2..=MAX_INTERVALS).contains(&problem.n),
        "N = {} accepted",
        problem.n
    );
    assert!(
        bounds.f_min < bounds.f_max,
        "F_min {} >= F_max {} accepted",
        bounds.f_min,
        bounds.f_max
    );
    assert!(
        problem.h_min > 0.0 && problem.h_min < problem.h_max,
        "h_min {} / h_max {} accepted",
        problem.h_min,
        problem.h_max
    );
    assert!(
        bounds.world_y[0] < bounds.world_y[1] && bounds.world_z[0] < bounds.world_z[1],
        "empty world box {:?} x {:?} accepted",
        bounds.world_y,
        bounds.world_z
    );
    assert!(scenario.params.validate().is_ok(), "bad vehicle accepted");
    assert!(
        scenario
            .start
            .iter()
            .chain(scenario.goal.iter())
            .all(|v| v.is_finite()),
        "non-finite start or goal accepted"
    );
    assert_eq!(scenario.hash, fnv1a64(text.as_bytes()), "the scenario hash");
    let again = Scenario::from_str(text, ORIGIN).expect("the same text reads again");
    assert_eq!(&again, scenario, "the same text reads to the same scenario");
    let _ = scenario.to_string();
}

/// What `quadload plan` computes from the scenario before IPOPT runs.
fn exercise(scenario: &Scenario) {
    let world = scenario.world();
    for state in [&scenario.start, &scenario.goal] {
        for (_, body) in world.body_polygons(state) {
            for obstacle in &scenario.obstacles {
                let d = distance(&body, &obstacle.polygon);
                assert!(!d.is_nan(), "distance to {} is NaN", obstacle.name);
            }
        }
        let _ = world.world_excess(state, scenario.bounds.world_y, scenario.bounds.world_z);
    }
    let spec = solve::nlp_spec(scenario, false);
    if let Some(points) = &scenario.waypoints {
        let waypoints: Vec<warm::Waypoint> = points
            .iter()
            .map(|p| warm::Waypoint {
                y: p[0],
                z: p[1],
                phi_l: None,
            })
            .collect();
        let trajectory = warm::initial_trajectory(&spec, &waypoints);
        assert_eq!(trajectory.n(), scenario.problem.n, "the warm start's knots");
    }
}
