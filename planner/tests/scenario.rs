//! Scenario files: every validation error on small inline TOML, the defaults, the hash, and
//! the three shipped scenarios (they load, their warm starts are clear of the obstacles, and
//! they are as demanding as their descriptions say).

use std::f64::consts::PI;
use std::path::PathBuf;

use quadload_physics::taut::{self, idx};
use quadload_physics::{Link, Params, State};
use quadload_planner::geometry::{point_distance, segment_distance, Point};
use quadload_planner::scenario::{fnv1a64, Scenario, ScenarioError};
use quadload_planner::world::Body;

const BASE: &str = r#"
name = "t"
description = "a small valid scenario"

[bodies.quadrotor]
width = 0.5
height = 0.12

[bodies.load]
width = 0.2
height = 0.2

[[obstacles]]
name = "block"
vertices = [[2.0, -1.0], [3.0, -1.0], [3.0, 2.0], [2.0, 2.0]]

[[obstacles]]
name = "wall"
vertices = [[5.0, -1.0], [6.0, -1.0], [6.0, 2.0], [5.0, 2.0]]

[start]
y_L = 0.0

[goal]
y_L = 8.0

[bounds]
F_min = 0.0
F_max = 6.0
world = { y = [-2.0, 10.0], z = [-3.0, 4.0] }

[problem]
N = 20
q1 = 1.0
q2 = 0.1
R = 0.01
d_min = 0.05
h_min = 0.005
h_max = 0.2
"#;

const ORIGIN: &str = "scenarios/x.toml";

/// `BASE` with `from` (which must occur exactly once) replaced by `to`.
fn with(from: &str, to: &str) -> String {
    assert_eq!(
        BASE.matches(from).count(),
        1,
        "{from:?} must occur once in BASE"
    );
    BASE.replace(from, to)
}

fn parse(text: &str) -> Result<Scenario, ScenarioError> {
    Scenario::from_str(text, ORIGIN)
}

/// The error message, which must start with the origin.
fn error(text: &str) -> String {
    let e = parse(text).expect_err("the scenario must be refused");
    let msg = e.to_string();
    assert!(msg.starts_with(&format!("{ORIGIN}: ")) || msg.starts_with(&format!("{ORIGIN}:")));
    assert_eq!(e.origin(), ORIGIN);
    msg
}

fn assert_error(text: &str, expected: &str) {
    let msg = error(text);
    assert!(msg.contains(expected), "\n  got: {msg}\n want: {expected}");
}

fn scenarios_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("scenarios")
}

fn shipped(name: &str) -> Scenario {
    let path = scenarios_dir().join(format!("{name}.toml"));
    Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn state(y_l: f64, z_l: f64, phi_l: f64) -> State {
    let mut x = State::zeros();
    x[idx::Y_L] = y_l;
    x[idx::Z_L] = z_l;
    x[idx::PHI_L] = phi_l;
    x
}

/// Smallest distance between the link segment and any obstacle.
fn link_clearance(scenario: &Scenario, x: &State) -> f64 {
    let (a, b) = scenario.world().link_segment(x);
    scenario
        .obstacles
        .iter()
        .map(|obstacle| segment_distance(a, b, &obstacle.polygon))
        .fold(f64::INFINITY, f64::min)
}

/// Start load position, the waypoints, goal load position, sampled every `step` metres.
fn warm_start_samples(scenario: &Scenario, step: f64) -> Vec<Point> {
    let mut path = vec![[scenario.start[0], scenario.start[1]]];
    path.extend(
        scenario
            .waypoints
            .as_ref()
            .expect("waypoints")
            .iter()
            .copied(),
    );
    path.push([scenario.goal[0], scenario.goal[1]]);
    let mut out = Vec::new();
    for w in path.windows(2) {
        let (a, b) = (w[0], w[1]);
        let n = ((b[0] - a[0]).hypot(b[1] - a[1]) / step).ceil().max(1.0) as usize;
        for k in 0..n {
            let t = k as f64 / n as f64;
            out.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
        }
    }
    out.push(*path.last().unwrap());
    out
}

// ------------------------------------------------------------------------ valid input

#[test]
fn base_scenario_loads_with_defaults() {
    let scenario = parse(BASE).unwrap();
    assert_eq!(scenario.name, "t");
    assert_eq!(scenario.description, "a small valid scenario");
    assert_eq!(scenario.params, Params::default());
    assert_eq!(
        scenario
            .body(quadload_planner::world::Body::Quadrotor)
            .unwrap()
            .width,
        0.5
    );
    assert_eq!(
        scenario
            .body(quadload_planner::world::Body::Load)
            .unwrap()
            .height,
        0.2
    );
    assert_eq!(scenario.obstacles.len(), 2);
    assert_eq!(scenario.obstacles[1].name, "wall");
    assert_eq!(scenario.start, State::zeros());
    assert_eq!(scenario.goal[idx::Y_L], 8.0);
    assert_eq!(scenario.bounds.f_max, 6.0);
    assert_eq!(scenario.bounds.phi_q_max, 1.5);
    assert_eq!(scenario.bounds.dphi_q_max, f64::INFINITY);
    assert_eq!(scenario.bounds.phi_l_max, None);
    assert!((scenario.bounds.t_min - 0.05 * 0.08 * 9.81).abs() < 1e-15);
    assert_eq!(scenario.bounds.world_y, [-2.0, 10.0]);
    assert_eq!(scenario.bounds.world_z, [-3.0, 4.0]);
    assert_eq!(scenario.problem.n, 20);
    assert_eq!(scenario.problem.r, [[0.01, 0.0], [0.0, 0.01]]);
    assert_eq!(scenario.waypoints, None);
    assert_eq!(scenario.solver.max_iter, 3000);
    assert_eq!(scenario.solver.tol, 1e-8);
    assert_eq!(scenario.solver.print_level, 0);
    assert_eq!(scenario.hash, fnv1a64(BASE.as_bytes()));
}

#[test]
fn explicit_fields_are_read() {
    let text = with(
        "h_max = 0.2",
        "h_max = 0.2\n[warm_start]\nwaypoints = [[1.0, 3.0], [4.0, 3.0]]\n\
         [solver]\nmax_iter = 500\ntol = 1e-6\nprint_level = 5\n\
         [vehicle]\nm_Q = 0.6\nm_L = 0.1\nl = 0.8\nJ_Q = 3e-3\nl_Q = 0.25\ng = 9.8\nlink = \"rod\"",
    )
    .replace("R = 0.01", "R = [[0.02, 0.005], [0.005, 0.01]]")
    .replace(
        "F_max = 6.0",
        "F_max = 6\nphi_Q_max = 1.2\ndphi_Q_max = 10\nphi_L_max = 1.0\nT_min = 0.1",
    )
    .replace("y_L = 0.0", "y_L = 0.0\nz_L = 0.5\ndy_L = 0.25");
    let scenario = parse(&text).unwrap();
    assert_eq!(scenario.problem.r, [[0.02, 0.005], [0.005, 0.01]]);
    assert_eq!(scenario.waypoints, Some(vec![[1.0, 3.0], [4.0, 3.0]]));
    assert_eq!(
        (
            scenario.solver.max_iter,
            scenario.solver.tol,
            scenario.solver.print_level
        ),
        (500, 1e-6, 5)
    );
    assert_eq!(
        scenario.params,
        Params {
            m_q: 0.6,
            m_l: 0.1,
            l: 0.8,
            j_q: 3e-3,
            l_q: 0.25,
            g: 9.8,
            link: Link::RigidRod
        }
    );
    assert_eq!(scenario.bounds.f_max, 6.0); // an integer is a number
    assert_eq!(scenario.bounds.phi_q_max, 1.2);
    assert_eq!(scenario.bounds.dphi_q_max, 10.0);
    assert_eq!(scenario.bounds.phi_l_max, Some(1.0));
    assert_eq!(scenario.bounds.t_min, 0.1);
    assert_eq!(scenario.start[idx::Z_L], 0.5);
    assert_eq!(scenario.start[idx::DY_L], 0.25);
}

#[test]
fn hash_is_fnv1a_of_the_bytes() {
    assert_eq!(fnv1a64(b""), "cbf29ce484222325");
    assert_eq!(fnv1a64(b"a"), "af63dc4c8601ec8c");
    assert_eq!(fnv1a64(b"foobar"), "85944171f73967e8");
    let a = parse(BASE).unwrap();
    let b = parse(&format!("{BASE}\n# a comment changes the hash\n")).unwrap();
    assert_eq!(a.hash.len(), 16);
    assert!(a.hash.chars().all(|c| c.is_ascii_hexdigit()));
    assert_ne!(a.hash, b.hash);
}

#[test]
fn load_reads_a_file_and_names_it() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("good.toml");
    std::fs::write(&good, BASE).unwrap();
    let scenario = Scenario::load(&good).unwrap();
    assert_eq!(scenario.hash, fnv1a64(BASE.as_bytes()));

    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, with("N = 20\n", "")).unwrap();
    let msg = Scenario::load(&bad).unwrap_err().to_string();
    assert_eq!(msg, format!("{}: missing field problem.N", bad.display()));

    let missing = dir.path().join("nope.toml");
    let e = Scenario::load(&missing).unwrap_err();
    assert!(matches!(e, ScenarioError::Io { .. }));
    assert!(e.to_string().starts_with(&missing.display().to_string()));
}

#[test]
fn clearance_and_bodies_at_a_state() {
    let scenario = parse(BASE).unwrap();
    let x = state(1.5, 0.0, 0.0);
    // Load box right edge at 1.6, block at 2.0; quadrotor box right edge at 1.75.
    let c = scenario.world().clearance(&x).unwrap();
    assert_eq!(c.body, Body::Quadrotor);
    assert_eq!(c.obstacle, 0);
    assert!((c.distance - 0.25).abs() < 1e-12);
    let (load, quad) = scenario.world().link_segment(&x);
    assert_eq!(load, [1.5, 0.0]);
    assert!((quad[1] - 1.0).abs() < 1e-15);
    let tilted = scenario.world().quad_polygon(&{
        let mut x = x;
        x[idx::PHI_Q] = PI / 2.0;
        x
    });
    let (lo, hi) = tilted.bounding_box();
    assert!((hi[0] - lo[0] - 0.12).abs() < 1e-12);
}

// ------------------------------------------------------------------------ syntax and shape

#[test]
fn toml_syntax_error_names_file_and_line() {
    let msg = error(&with("N = 20", "N = = 20"));
    assert!(msg.starts_with("scenarios/x.toml:"), "{msg}");
    assert!(msg.contains("invalid TOML"), "{msg}");
    let line = BASE.lines().position(|l| l == "N = 20").unwrap() + 1;
    assert!(msg.contains(&format!(":{line}:")), "{msg}");
}

#[test]
fn unknown_fields_are_refused() {
    assert_error(
        &with("F_max = 6.0", "Fmax = 6.0"),
        "scenarios/x.toml: unknown field bounds.Fmax: expected one of F_min, F_max",
    );
    assert_error(
        &with("width = 0.5", "width = 0.5\nwidht = 0.5"),
        "unknown field bodies.quadrotor.widht: expected one of shape, width, height",
    );
    assert_error(
        &format!("{BASE}\n[extra]\nx = 1\n"),
        "unknown field extra: expected one of name,",
    );
    assert_error(
        &with("y_L = 8.0", "y_L = 8.0\nx_L = 1.0"),
        "unknown field goal.x_L: expected one of y_L, z_L, phi_L, phi_Q, dy_L, dz_L, dphi_L, dphi_Q",
    );
    assert_error(
        &with("name = \"block\"", "name = \"block\"\ncolour = \"red\""),
        "unknown field obstacles[0].colour",
    );
    assert_error(
        &with("z = [-3.0, 4.0] }", "z = [-3.0, 4.0], x = [0, 1] }"),
        "unknown field bounds.world.x",
    );
}

#[test]
fn missing_fields_are_refused() {
    assert_error(
        &with("N = 20\n", ""),
        "scenarios/x.toml: missing field problem.N",
    );
    assert_error(&with("name = \"t\"\n", ""), "missing field name");
    assert_error(
        &with("[bodies.load]\nwidth = 0.2\nheight = 0.2\n", ""),
        "missing field bodies.load",
    );
    assert_error(
        &with("height = 0.12\n", ""),
        "missing field bodies.quadrotor.height",
    );
    assert_error(&with("F_min = 0.0\n", ""), "missing field bounds.F_min");
    assert_error(
        &with(
            "world = { y = [-2.0, 10.0], z = [-3.0, 4.0] }",
            "world = { y = [-2.0, 10.0] }",
        ),
        "missing field bounds.world.z",
    );
    assert_error(&with("d_min = 0.05\n", ""), "missing field problem.d_min");
    assert_error(&with("[goal]\ny_L = 8.0\n", ""), "missing field goal");
    assert_error(
        &with(
            "vertices = [[5.0, -1.0], [6.0, -1.0], [6.0, 2.0], [5.0, 2.0]]\n",
            "",
        ),
        "missing field obstacles[1].vertices",
    );
}

#[test]
fn wrong_types_are_refused() {
    assert_error(
        &with("width = 0.2", "width = \"wide\""),
        "bodies.load.width = \"wide\": expected a number",
    );
    assert_error(
        &with("N = 20", "N = 2.5"),
        "problem.N = 2.5: expected an integer in [2, 1000]",
    );
    assert_error(
        &with("name = \"t\"", "name = 3"),
        "name = 3: expected a string",
    );
    assert_error(
        &with("vertices = [[2.0, -1.0],", "vertices = [[2.0, \"a\"],"),
        "obstacles[0].vertices[0] = [2.0, \"a\"]: expected a pair [y, z] of finite numbers",
    );
    assert_error(
        &format!("start = 0.0\n{}", with("[start]\ny_L = 0.0", "")),
        "start = 0.0: expected a table",
    );
}

// ------------------------------------------------------------------------ ranges

#[test]
fn the_link_is_a_thin_box_along_the_cable() {
    // Default diameter 0.01 m, length l.
    let scenario = parse(&with("y_L = 0.0", "y_L = 0.0")).unwrap();
    assert_eq!(
        scenario
            .body(quadload_planner::world::Body::Link)
            .unwrap()
            .width,
        0.01
    );
    assert_eq!(
        scenario
            .body(quadload_planner::world::Body::Link)
            .unwrap()
            .height,
        scenario.params.l
    );
    let wide = with(
        "[bodies.load]",
        "[bodies.link]\ndiameter = 0.03\n\n[bodies.load]",
    );
    assert_eq!(
        parse(&wide)
            .unwrap()
            .body(quadload_planner::world::Body::Link)
            .unwrap()
            .width,
        0.03
    );
    for (bad, expected) in [
        ("-0.01", "a number > 0"),
        ("0", "a number > 0"),
        ("\"thin\"", "a number"),
    ] {
        assert_error(
            &with(
                "[bodies.load]",
                &format!("[bodies.link]\ndiameter = {bad}\n\n[bodies.load]"),
            ),
            &format!("bodies.link.diameter = {bad}: expected {expected}"),
        );
    }
    assert_error(
        &with(
            "[bodies.load]",
            "[bodies.link]\ndiameter = 0.01\nlength = 1\n\n[bodies.load]",
        ),
        "unknown field bodies.link.length: expected one of diameter",
    );
}

#[test]
fn sizes_and_masses_must_be_positive() {
    assert_eq!(
        error(&with("width = 0.2", "width = -0.2")),
        "scenarios/x.toml: bodies.load.width = -0.2: expected a number > 0"
    );
    assert_error(
        &with("height = 0.12", "height = 0"),
        "bodies.quadrotor.height = 0: expected a number > 0",
    );
    for (key, value) in [
        ("m_Q", "-1"),
        ("m_L", "0"),
        ("l", "-0.5"),
        ("J_Q", "0.0"),
        ("l_Q", "nan"),
    ] {
        let text = format!("{BASE}\n[vehicle]\n{key} = {value}\n");
        assert_error(
            &text,
            &format!("vehicle.{key} = {value}: expected a finite number > 0"),
        );
    }
    assert_error(
        &format!("{BASE}\n[vehicle]\ng = -9.81\n"),
        "vehicle.g = -9.81: expected a finite number >= 0",
    );
    assert_error(
        &format!("{BASE}\n[vehicle]\nlink = \"chain\"\n"),
        "vehicle.link = \"chain\": expected \"cable\" or \"rod\"",
    );
}

#[test]
fn thrust_bounds_are_checked() {
    assert_error(
        &with("F_min = 0.0", "F_min = -1.0"),
        "bounds.F_min = -1.0: expected a number >= 0",
    );
    assert_error(
        &with("F_min = 0.0", "F_min = 6.0"),
        "bounds.F_max = 6.0: expected a finite number > bounds.F_min = 6",
    );
    // Hover needs 0.58 * 9.81 / 2 = 2.8449 N per rotor.
    assert_error(
        &with("F_max = 6.0", "F_max = 2.5"),
        "bounds.F_max: the vehicle cannot hover: it needs (m_Q + m_L) g / 2 = 2.8449 N per \
         rotor, more than F_max = 2.5 N",
    );
    assert_error(
        &with("F_min = 0.0", "F_min = 3.0"),
        "bounds.F_min: the vehicle cannot hover: it needs (m_Q + m_L) g / 2 = 2.8449 N per \
         rotor, less than F_min = 3 N",
    );
    // Exactly at hover is allowed.
    let hover = 0.5 * Params::default().hover_thrust();
    assert!(parse(&with("F_max = 6.0", &format!("F_max = {hover:?}"))).is_ok());
}

#[test]
fn other_bounds_are_checked() {
    assert_error(
        &with("F_max = 6.0", "F_max = 6.0\nphi_Q_max = -1"),
        "bounds.phi_Q_max = -1: expected a number > 0",
    );
    assert_error(
        &with("F_max = 6.0", "F_max = 6.0\ndphi_Q_max = 0"),
        "bounds.dphi_Q_max = 0: expected a number > 0",
    );
    assert_error(
        &with("F_max = 6.0", "F_max = 6.0\nphi_L_max = 0"),
        "bounds.phi_L_max = 0: expected a number > 0",
    );
    assert_error(
        &with("F_max = 6.0", "F_max = 6.0\nT_min = -0.1"),
        "bounds.T_min = -0.1: expected a number >= 0",
    );
    assert_error(
        &with("y = [-2.0, 10.0]", "y = [1.0, 1.0]"),
        "bounds.world.y = [1.0, 1.0]: expected [min, max] with finite min < max (a non-empty \
         world box)",
    );
    assert_error(
        &with("z = [-3.0, 4.0]", "z = [4.0, -3.0]"),
        "bounds.world.z = [4.0, -3.0]: expected [min, max]",
    );
    assert_error(
        &with("z = [-3.0, 4.0]", "z = [-3.0]"),
        "bounds.world.z = [-3.0]",
    );
}

#[test]
fn problem_settings_are_checked() {
    assert_error(
        &with("N = 20", "N = 1"),
        "problem.N = 1: expected an integer in [2, 1000]",
    );
    // A typo's size is refused before anything is allocated.
    assert_error(
        &with("N = 20", "N = 1000000000"),
        "problem.N = 1000000000: expected an integer in [2, 1000]",
    );
    assert!(parse(&with("N = 20", "N = 1000")).is_ok());
    assert!(parse(&with("N = 20", "N = 2")).is_ok());
    assert_error(
        &with("h_min = 0.005", "h_min = 0"),
        "problem.h_min = 0: expected a number > 0",
    );
    assert_error(
        &with("h_max = 0.2", "h_max = 0.005"),
        "problem.h_max = 0.005: expected a finite number > problem.h_min = 0.005",
    );
    assert_error(
        &with("d_min = 0.05", "d_min = -0.01"),
        "problem.d_min = -0.01: expected a number >= 0",
    );
    assert_error(
        &with("q1 = 1.0", "q1 = -1.0"),
        "problem.q1 = -1.0: expected a number >= 0",
    );
    assert_error(
        &with("q2 = 0.1", "q2 = nan"),
        "problem.q2 = nan: expected a number >= 0",
    );
    assert!(parse(&with("d_min = 0.05", "d_min = 0")).is_ok());
}

#[test]
fn input_weight_must_be_symmetric_psd() {
    assert_error(
        &with("R = 0.01", "R = -0.01"),
        "problem.R = -0.01: expected a number >= 0",
    );
    assert_error(
        &with("R = 0.01", "R = [[1.0, 0.5], [0.2, 1.0]]"),
        "(it is not symmetric)",
    );
    assert_error(
        &with("R = 0.01", "R = [[1.0, 2.0], [2.0, 1.0]]"),
        "problem.R = [[1.0, 2.0], [2.0, 1.0]]: expected a number >= 0 or a symmetric positive \
         semidefinite [[r11, r12], [r21, r22]] (its eigenvalues are -1.000000 and 3.000000)",
    );
    assert_error(
        &with("R = 0.01", "R = [[1.0, 0.0]]"),
        "problem.R = [[1.0, 0.0]]",
    );
    assert_error(&with("R = 0.01", "R = \"diag\""), "problem.R = \"diag\"");
    // Semidefinite (singular) is fine, and so is zero.
    assert_eq!(
        parse(&with("R = 0.01", "R = [[1.0, 1.0], [1.0, 1.0]]"))
            .unwrap()
            .problem
            .r,
        [[1.0, 1.0], [1.0, 1.0]]
    );
    assert!(parse(&with("R = 0.01", "R = 0")).is_ok());
}

#[test]
fn solver_settings_are_checked() {
    let solver = |body: &str| format!("{BASE}\n[solver]\n{body}\n");
    assert_error(
        &solver("max_iter = 0"),
        "solver.max_iter = 0: expected an integer >= 1",
    );
    assert_error(
        &solver("tol = 0.0"),
        "solver.tol = 0.0: expected a number > 0",
    );
    assert_error(
        &solver("print_level = 13"),
        "solver.print_level = 13: expected an integer from 0 to 12",
    );
    assert_error(
        &solver("linear_solver = \"ma57\""),
        "unknown field solver.linear_solver",
    );
}

#[test]
fn waypoints_are_checked() {
    let ws = |body: &str| format!("{BASE}\n[warm_start]\n{body}\n");
    assert_error(
        &ws("waypoints = [[1.0, 3.0], [20.0, 3.0]]"),
        "warm_start.waypoints[1] = [20.0, 3.0]: expected a load position inside the world box",
    );
    assert_error(
        &ws("waypoints = [[1.0, 3.0], [2.0]]"),
        "warm_start.waypoints[1] = [2.0]: expected a pair [y_L, z_L] of finite numbers",
    );
    assert_error(
        &ws("waypoints = []"),
        "warm_start.waypoints = []: expected a non-empty array",
    );
    assert_eq!(parse(&ws("")).unwrap().waypoints, None);
}

// ------------------------------------------------------------------------ obstacles

#[test]
fn obstacle_geometry_errors_name_the_obstacle() {
    let wall = "vertices = [[5.0, -1.0], [6.0, -1.0], [6.0, 2.0], [5.0, 2.0]]";
    assert_eq!(
        error(&with(
            wall,
            "vertices = [[5.0, -1.0], [6.0, -1.0], [6.0, 2.0], [5.5, 0.5], [5.0, 2.0]]"
        )),
        "scenarios/x.toml: obstacles[1] (\"wall\"): vertices are not convex (turn changes \
         direction at vertex 3)"
    );
    assert_error(
        &with(wall, "vertices = [[5.0, -1.0], [6.0, -1.0], [5.0, -1.0]]"),
        "obstacles[1] (\"wall\"): not closed: a polygon needs at least 3 distinct vertices",
    );
    assert_error(
        &with(wall, "vertices = [[5.0, -1.0], [6.0, -1.0], [7.0, -1.0]]"),
        "obstacles[1] (\"wall\"): zero area: the vertices are collinear",
    );
    assert_error(
        &with(
            wall,
            "vertices = [[5.0, -1.0], [6.0, 2.0], [6.0, -1.0], [5.0, 2.0]]",
        ),
        "obstacles[1] (\"wall\"): vertices are self-intersecting",
    );
    assert_error(
        &with(
            wall,
            "vertices = [[5.0, -1.0], [6.0, nan], [6.0, 2.0], [5.0, 2.0]]",
        ),
        "obstacles[1].vertices[1] = [6.0, nan]: expected a pair [y, z] of finite numbers",
    );
    // Clockwise and closed lists are fine.
    let scenario = parse(&with(
        wall,
        "vertices = [[5.0, -1.0], [5.0, 2.0], [6.0, 2.0], [6.0, -1.0], [5.0, -1.0]]",
    ))
    .unwrap();
    assert_eq!(scenario.obstacles[1].polygon.len(), 4);
    // An unnamed obstacle gets a name from its index.
    let scenario = parse(&with("name = \"block\"\n", "")).unwrap();
    assert_eq!(scenario.obstacles[0].name, "obstacle 0");
}

// ------------------------------------------------------------------------ start and goal

#[test]
fn start_and_goal_must_be_finite_and_within_bounds() {
    assert_error(
        &with("y_L = 0.0", "y_L = nan"),
        "start.y_L = nan: expected a finite number",
    );
    assert_error(
        &with("y_L = 8.0", "y_L = inf"),
        "goal.y_L = inf: expected a finite number",
    );
    assert_error(
        &with("y_L = 0.0", "y_L = 0.0\nphi_Q = 1.6"),
        "start.phi_Q = 1.6: expected |phi_Q| <= bounds.phi_Q_max = 1.5",
    );
    assert_error(
        &with("F_max = 6.0", "F_max = 6.0\ndphi_Q_max = 5")
            .replace("y_L = 8.0", "y_L = 8.0\ndphi_Q = -6"),
        "goal.dphi_Q = -6: expected |dphi_Q| <= bounds.dphi_Q_max = 5",
    );
    assert_error(
        &with("F_max = 6.0", "F_max = 6.0\nphi_L_max = 0.5")
            .replace("y_L = 8.0", "y_L = 8.0\nphi_L = 0.6"),
        "goal.phi_L = 0.6: expected |phi_L| <= bounds.phi_L_max = 0.5",
    );
}

#[test]
fn start_and_goal_bodies_must_be_inside_the_world() {
    // The quadrotor box top would be at 4.06 > 4.
    assert_error(
        &with("y_L = 0.0", "y_L = 0.0\nz_L = 3.0"),
        "start: the quadrotor box (y in [-0.2500, 0.2500], z in [3.9400, 4.0600]) is not inside \
         the world box bounds.world",
    );
    // The load box bottom at -3.05 < -3.
    assert_error(
        &with("y_L = 8.0", "y_L = 8.0\nz_L = -2.95"),
        "goal: the load box",
    );
    assert_error(&with("y_L = 8.0", "y_L = 9.85"), "goal: the quadrotor box");
}

#[test]
fn start_and_goal_bodies_must_keep_clear_of_obstacles() {
    // Load box overlapping the block (left face at y = 2).
    assert_error(
        &with("y_L = 0.0", "y_L = 1.95"),
        "start: the quadrotor box overlaps obstacles[0] (\"block\") (penetration depth 0.2000 m)",
    );
    // Quadrotor above the block, clear; the load sunk 0.6 m into its top face.
    assert_error(
        &with("y_L = 0.0", "y_L = 2.5\nz_L = 1.5"),
        "start: the load box overlaps obstacles[0] (\"block\") (penetration depth 0.6000 m)",
    );
    // Within d_min but not touching: 0.03 m from the wall.
    assert_error(
        &with("y_L = 8.0", "y_L = 6.28"),
        "goal: the quadrotor box is 0.0300 m from obstacles[1] (\"wall\"), less than \
         problem.d_min = 0.05 m",
    );
    // With d_min = 0.02 that is fine.
    assert!(
        parse(&with("y_L = 8.0", "y_L = 6.28").replace("d_min = 0.05", "d_min = 0.02")).is_ok()
    );
    // Boxes clear of a thin obstacle, but the cable passes through it.
    let text = with(
        "vertices = [[2.0, -1.0], [3.0, -1.0], [3.0, 2.0], [2.0, 2.0]]",
        "vertices = [[-1.0, 0.45], [1.0, 0.45], [1.0, 0.55], [-1.0, 0.55]]",
    )
    .replace("y_L = 0.0", "y_L = 0.0\nz_L = 0.0");
    assert_error(
        &text,
        "start: the link between the load and the quadrotor passes through obstacles[0] (\"block\")",
    );
}

#[test]
fn a_cable_cannot_hold_the_load_above() {
    // Load straight above the quadrotor: tension -m_L g.
    let text = with(
        "y_L = 8.0",
        "y_L = 8.0\nz_L = 0.0\nphi_L = 3.141592653589793",
    );
    assert_error(
        &text,
        "goal: a cable cannot hold the load above the quadrotor at rest (tension at the goal \
         would be -0.7848 N < T_min = 0.0392 N); declare vehicle.link = \"rod\"",
    );
    // Horizontal cable: zero tension, still below T_min.
    assert_error(
        &with(
            "y_L = 0.0",
            "y_L = 0.0\nz_L = 0.0\nphi_L = 1.5707963267948966",
        ),
        "start: a cable cannot hold the load above the quadrotor at rest (tension at the start",
    );
    // A rod can.
    let rod = format!("{text}\n[vehicle]\nlink = \"rod\"\n");
    let scenario = parse(&rod).unwrap();
    assert_eq!(scenario.params.link, Link::RigidRod);
}

// ------------------------------------------------------------------------ shipped scenarios

#[test]
fn shipped_scenarios_load() {
    for name in ["window", "inverted_pendulum", "triangles"] {
        let scenario = shipped(name);
        assert_eq!(scenario.name, name);
        assert!(!scenario.description.is_empty());
        let bytes = std::fs::read(scenarios_dir().join(format!("{name}.toml"))).unwrap();
        assert_eq!(scenario.hash, fnv1a64(&bytes));
        // The window leaves its warm start to the planner's grid search (the path has to
        // swing the load); the other two give waypoints.
        assert_eq!(
            scenario.waypoints.is_some(),
            name != "window",
            "{name}: waypoints"
        );
        // At rest, hovering.
        for x in [&scenario.start, &scenario.goal] {
            for i in [idx::PHI_Q, idx::DY_L, idx::DZ_L, idx::DPHI_L, idx::DPHI_Q] {
                assert_eq!(x[i], 0.0);
            }
        }
        // Thrust-to-weight about 2 or more.
        assert!(2.0 * scenario.bounds.f_max >= 1.98 * scenario.params.hover_thrust());
        // Start and goal keep clear of every obstacle by more than d_min.
        for x in [&scenario.start, &scenario.goal] {
            assert!(scenario.world().clearance(x).unwrap().distance > scenario.problem.d_min);
        }
    }
}

#[test]
fn inverted_pendulum_is_refused_with_a_cable() {
    let path = scenarios_dir().join("inverted_pendulum.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let scenario = Scenario::from_str(&text, "inverted_pendulum.toml").unwrap();
    assert_eq!(scenario.params.link, Link::RigidRod);
    assert_eq!(scenario.goal[idx::PHI_L], PI);
    assert_eq!(scenario.start[idx::PHI_L], 0.0);
    assert_eq!(scenario.bounds.phi_l_max, None);
    // The goal is an equilibrium with hover thrust, the rod in compression.
    let u = taut::hover_input(&scenario.params);
    assert!(taut::derivative(&scenario.params, &scenario.goal, &u).norm() < 1e-12);
    assert!(taut::tension(&scenario.params, &scenario.goal, &u) < 0.0);

    assert_eq!(text.matches("link = \"rod\"").count(), 1);
    let cable = text.replace("link = \"rod\"", "link = \"cable\"");
    let msg = Scenario::from_str(&cable, "inverted_pendulum.toml")
        .unwrap_err()
        .to_string();
    assert!(
        msg.starts_with(
            "inverted_pendulum.toml: goal: a cable cannot hold the load above the quadrotor at \
             rest (tension at the goal would be -0.7848 N < T_min = 0.0392 N); declare \
             vehicle.link = \"rod\""
        ),
        "{msg}"
    );
}

#[test]
fn warm_start_paths_keep_the_load_clear() {
    for name in ["inverted_pendulum", "triangles"] {
        let scenario = shipped(name);
        // Whatever the load's rotation, its box is inside the circle of its half diagonal.
        let need = scenario
            .body(quadload_planner::world::Body::Load)
            .unwrap()
            .half_diagonal()
            + scenario.problem.d_min;
        for p in warm_start_samples(&scenario, 0.01) {
            assert!(
                scenario.bounds.world_contains(p),
                "{name}: {p:?} outside the world"
            );
            for obstacle in &scenario.obstacles {
                let d = point_distance(p, &obstacle.polygon);
                assert!(
                    d >= need,
                    "{name}: load at {p:?} only {d} from {}",
                    obstacle.name
                );
            }
        }
    }
}

#[test]
fn triangles_warm_start_is_kinematically_feasible_hanging_straight() {
    let scenario = shipped("triangles");
    for p in warm_start_samples(&scenario, 0.01) {
        let x = state(p[0], p[1], 0.0);
        let c = scenario.world().clearance(&x).unwrap();
        assert!(c.distance >= scenario.problem.d_min, "at {p:?}: {c:?}");
        assert!(link_clearance(&scenario, &x) > 0.0);
        for poly in [
            scenario.world().quad_polygon(&x),
            scenario.world().load_polygon(&x),
        ] {
            let (lo, hi) = poly.bounding_box();
            assert!(
                scenario.bounds.world_contains(lo) && scenario.bounds.world_contains(hi),
                "{p:?}"
            );
        }
    }
}

#[test]
fn triangles_block_every_level_path() {
    let scenario = shipped("triangles");
    // At every height, flying level (hanging straight) from start to goal hits a triangle.
    let [z0, z1] = scenario.bounds.world_z;
    let mut z = z0;
    while z <= z1 {
        let blocked = (0..=600).any(|k| {
            let x = state(k as f64 * 0.01, z, 0.0);
            scenario.world().clearance(&x).unwrap().distance < scenario.problem.d_min
        });
        assert!(blocked, "a level path at z_L = {z} is free");
        z += 0.01;
    }
}

#[test]
fn window_cannot_be_passed_hanging_straight_but_can_with_a_swing() {
    let scenario = shipped("window");
    let gap = {
        let below = scenario.obstacles[0].polygon.bounding_box().1[1];
        let above = scenario.obstacles[1].polygon.bounding_box().0[1];
        above - below
    };
    let upright = scenario.params.l
        + 0.5
            * scenario
                .body(quadload_planner::world::Body::Load)
                .unwrap()
                .height
        + 0.5
            * scenario
                .body(quadload_planner::world::Body::Quadrotor)
                .unwrap()
                .height;
    assert!(
        gap < upright + 2.0 * scenario.problem.d_min - 0.3,
        "gap {gap}, upright {upright}"
    );
    // Hanging straight with the load in the wall's plane: no height is clear.
    let [z0, z1] = scenario.bounds.world_z;
    for k in 0..=((z1 - z0) / 0.005) as usize {
        let x = state(3.0, z0 + k as f64 * 0.005, 0.0);
        assert!(scenario.world().clearance(&x).unwrap().distance < scenario.problem.d_min);
    }
    // A kinematic witness: the load swung forward by 0.9 rad (52 degrees) while the vehicle
    // descends along z_L = 0.208 - 0.675 (y_L - 3) clears both boxes by d_min and keeps the
    // cable through the window.
    for k in 0..=3000 {
        let y = 1.8 + k as f64 * 0.001;
        let x = state(y, 0.208 - 0.675 * (y - 3.0), 0.9);
        let c = scenario.world().clearance(&x).unwrap();
        assert!(c.distance >= scenario.problem.d_min, "at y_L = {y}: {c:?}");
        assert!(link_clearance(&scenario, &x) > 0.0, "cable at y_L = {y}");
    }
}
