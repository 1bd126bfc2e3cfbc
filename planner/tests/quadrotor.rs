//! The plain planar quadrotor (issue 15's first stage), planned by the same pipeline as the
//! quadrotor with a load: the shipped `scenarios/quadrotor/*` as a point and as a box, each
//! plan accepted and checked independently of the optimizer (the verification's Dormand-Prince
//! integration and exact polygon distances, and here once more: RK4 from each knot with the
//! planned input and exact distances at and between knots); the point flies closer to the
//! obstacles than the box (its centre's least distance is smaller) and is no slower; the files
//! carry the quadrotor's header and its one body; scenario files name the vehicle's fields.

use nalgebra::SVector;
use quadload_physics::quadrotor::{idx, QuadrotorParams};
use quadload_physics::rk4;
use quadload_planner::geometry::{point_distance, signed_distance};
use quadload_planner::plan::{plan, Plan, PlanOptions};
use quadload_planner::scenario::{AnyScenario, Scenario};

type QuadrotorScenario = Scenario<QuadrotorParams, 6, 2>;

fn shipped(name: &str) -> QuadrotorScenario {
    let path = format!(
        "{}/../scenarios/quadrotor/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    match AnyScenario::load(&path).unwrap_or_else(|e| panic!("{e}")) {
        AnyScenario::Quadrotor(scenario) => scenario,
        AnyScenario::Load(_) => panic!("{path}: not a quadrotor scenario"),
    }
}

/// Least exact distances over the plan, at the knots and along RK4 (20 steps per interval)
/// from each knot with its input: `(body at knots, body between knots, centre anywhere)`.
fn distances(scenario: &QuadrotorScenario, p: &Plan<6, 2>) -> (f64, f64, f64) {
    let world = scenario.world();
    let traj = &p.trajectory;
    let body = |x: &SVector<f64, 6>| {
        let polygon = world.quad_polygon(x);
        scenario
            .obstacles
            .iter()
            .map(|o| signed_distance(&polygon, &o.polygon))
            .fold(f64::INFINITY, f64::min)
    };
    let centre = |x: &SVector<f64, 6>| {
        scenario
            .obstacles
            .iter()
            .map(|o| point_distance([x[idx::Y], x[idx::Z]], &o.polygon))
            .fold(f64::INFINITY, f64::min)
    };
    let at_knots = traj.states.iter().map(body).fold(f64::INFINITY, f64::min);
    let mut between = f64::INFINITY;
    let mut least_centre = traj.states.iter().map(centre).fold(f64::INFINITY, f64::min);
    let steps = 20;
    for (k, u) in traj.inputs.iter().enumerate() {
        let mut x = traj.states[k];
        for _ in 0..steps {
            x = rk4::vehicle_step(&scenario.params, &x, u, traj.h / steps as f64);
            between = between.min(body(&x));
            least_centre = least_centre.min(centre(&x));
        }
        // The planner's discretization (3 RK4 substeps) against 20: the knots agree.
        let next = traj.states[k + 1];
        assert!(
            (x - next).amax() < 1e-3,
            "{}: interval {k} lands {:.2e} from its knot",
            scenario.name,
            (x - next).amax()
        );
    }
    (at_knots, between, least_centre)
}

/// Plans `name`, checks it as the load plans are checked, and returns the plan, its least
/// centre distance to the obstacles and its least body distance.
fn planned(name: &str) -> (Plan<6, 2>, f64, f64) {
    let scenario = shipped(name);
    let p = plan(&scenario, &PlanOptions::default()).unwrap_or_else(|e| panic!("{name}: {e}"));
    let s = &p.summary;
    assert!(s.optimal, "{name}: IPOPT status {}", s.status);
    assert_eq!(s.rejection_of(), None, "{name}");
    assert_eq!(s.acceptance.t_min, None, "{name}: a quadrotor has no cable");
    let d_min = scenario.problem.d_min;
    let v = &s.verification;
    let at = v.clearance_at_knots.as_ref().unwrap();
    let between = v.clearance_between_knots.as_ref().unwrap();
    assert!(at.distance >= d_min - 1e-6, "{name}: {at:?}");
    assert!(between.distance >= d_min / 2.0, "{name}: {between:?}");
    assert_eq!(at.body, "quadrotor");
    assert!(v.world_excess_at_knots <= 1e-6 && v.world_excess_between_knots <= 1e-6);
    assert!(v.max_pitch_between_knots <= scenario.bounds.phi_q_max * (1.0 + 1e-6));
    assert!(v.max_pitch_rate_between_knots <= scenario.bounds.dphi_q_max * (1.0 + 1e-6));
    assert!(v.goal_error < 1e-6, "{name}: goal error {}", v.goal_error);
    assert!(v.max_defect < 1e-4, "{name}: defect {}", v.max_defect);
    assert!(!v.slack_between_knots);
    assert!(
        v.thrust_range[0] >= scenario.bounds.f_min - 1e-6
            && v.thrust_range[1] <= scenario.bounds.f_max + 1e-6
    );
    let (body_at, body_between, centre) = distances(&scenario, &p);
    assert!(body_at >= d_min - 1e-6, "{name}: body {body_at} at a knot");
    assert!(
        body_between >= d_min / 2.0,
        "{name}: body {body_between} between knots"
    );
    (p, centre, body_at.min(body_between))
}

/// The point comes closer to the obstacles than the box (the box keeps its half height
/// more between its centre and a wall) and is no slower.
fn point_against_box(scenario: &str) {
    let (point, point_centre, point_body) = planned(&format!("{scenario}_point"));
    let (boxed, box_centre, box_body) = planned(&format!("{scenario}_box"));
    let (tp, tb) = (point.summary.final_time, boxed.summary.final_time);
    eprintln!(
        "{scenario}: point T = {tp:.4} s, least centre distance {point_centre:.4} m (body {point_body:.4}); \
         box T = {tb:.4} s, least centre distance {box_centre:.4} m (body {box_body:.4})"
    );
    assert!(
        point_centre < box_centre,
        "{scenario}: point centre {point_centre} not closer than the box's {box_centre}"
    );
    // The box's centre keeps at least half the box's smaller side more than d_min.
    assert!(
        box_centre >= 0.05 / 2.0 + 0.06 - 1e-6,
        "{scenario}: {box_centre}"
    );
    assert!(
        tb >= tp - 1e-6,
        "{scenario}: the box ({tb} s) is faster than the point ({tp} s)"
    );
}

#[test]
fn window_point_flies_closer_and_no_slower_than_the_box() {
    point_against_box("window");
}

#[test]
fn two_gaps_point_flies_closer_and_no_slower_than_the_box() {
    point_against_box("two_gaps");
}

#[test]
fn triangles_point_flies_closer_and_no_slower_than_the_box() {
    point_against_box("triangles");
}

#[test]
fn quadrotor_plan_writes_its_own_reference_and_corridor() {
    let scenario = shipped("window_box");
    let p = plan(&scenario, &PlanOptions::default()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let written = quadload_planner::output::write_plan(dir.path(), &scenario, &p, true, false)
        .unwrap_or_else(|e| panic!("{e}"));
    let text = std::fs::read_to_string(written.reference.unwrap()).unwrap();
    let header = text.lines().next().unwrap();
    assert_eq!(header, "time,y,z,phi,dy,dz,dphi,F1,F2");
    let reference =
        quadload_reference::Reference::<6, 2>::parse_for::<QuadrotorParams>(&text, "reference.csv")
            .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(reference.end_time(), p.trajectory.final_time());
    let corridor_text = std::fs::read_to_string(written.corridor.unwrap()).unwrap();
    let corridor = quadload_reference::corridor::Corridor::parse(&corridor_text, "corridor.csv")
        .unwrap_or_else(|e| panic!("{e}"));
    let bodies: Vec<_> = corridor.bodies().collect();
    assert_eq!(bodies, vec![quadload_physics::bodies::BodyKind::Quadrotor]);
    assert_eq!(
        corridor.half_extents(quadload_physics::bodies::BodyKind::Quadrotor),
        Some([0.25, 0.06, 0.25, 0.06])
    );
    assert!(corridor.line_count() > 0);
}

fn parse(text: &str) -> Result<AnyScenario, String> {
    AnyScenario::from_str(text, "q.toml").map_err(|e| e.to_string())
}

fn window_point_text() -> String {
    std::fs::read_to_string(format!(
        "{}/../scenarios/quadrotor/window_point.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

#[test]
fn quadrotor_scenario_files_name_the_field_and_what_was_expected() {
    let text = window_point_text();
    let Ok(AnyScenario::Quadrotor(scenario)) = parse(&text) else {
        panic!("window_point.toml is a quadrotor scenario");
    };
    assert_eq!(scenario.bodies.len(), 1);
    assert_eq!(
        scenario
            .body(quadload_physics::bodies::BodyKind::Quadrotor)
            .unwrap()
            .width,
        0.0
    );
    assert_eq!(scenario.goal[idx::Y], 6.0);
    let cases = [
        (
            text.replace("[goal]\ny = 6.0", "[goal]\ny_L = 6.0"),
            "q.toml: unknown field goal.y_L: expected one of y, z, phi, dy, dz, dphi",
        ),
        (
            text.replace("m_Q = 0.5", "m_Q = 0.5\nm_L = 0.1"),
            "q.toml: unknown field vehicle.m_L: expected one of kind, m_Q, J_Q, l_Q, g (the quadrotor has no load)",
        ),
        (
            text.replace("phi_Q_max = 1.2", "phi_Q_max = 1.2\nT_min = 0.1"),
            "q.toml: unknown field bounds.T_min: expected one of F_min, F_max, phi_Q_max, dphi_Q_max, world (the quadrotor has no load)",
        ),
        (
            text.replace("shape = \"point\"", "shape = \"point\"\nwidth = 0.5"),
            "q.toml: bodies.quadrotor.width = 0.5: expected no width or height for shape = \"point\"",
        ),
        (
            text.replace("shape = \"point\"", "shape = \"disc\""),
            "q.toml: bodies.quadrotor.shape = \"disc\": expected \"box\" (the default: width and height) or \"point\"",
        ),
        (
            text.replace("kind = \"quadrotor\"", "kind = \"plane\""),
            "q.toml: vehicle.kind = \"plane\": expected \"load\" (the quadrotor with a load, the default) or \"quadrotor\"",
        ),
        (
            format!("{text}\n[bodies.load]\nwidth = 0.2\nheight = 0.2\n"),
            "q.toml: unknown field bodies.load: expected one of quadrotor (the bodies of the quadrotor)",
        ),
        (
            text.replace("F_max = 4.9", "F_max = 2.0"),
            "q.toml: bounds.F_max: the vehicle cannot hover: it needs m_Q g / 2 = 2.4525 N per rotor, more than F_max = 2 N",
        ),
        (
            text.replace("[goal]\ny = 6.0\nz = 0.0", "[goal]\ny = 3.0\nz = -0.5"),
            "q.toml: goal: the quadrotor box overlaps obstacles[0] (\"wall below the window\") (penetration depth 0.1000 m)",
        ),
    ];
    for (bad, expected) in cases {
        assert_eq!(parse(&bad).err().as_deref(), Some(expected));
    }
    // The load vehicle's reader refuses a quadrotor file, naming the field.
    let refused = Scenario::from_str(&text, "q.toml")
        .err()
        .map(|e| e.to_string());
    assert_eq!(
        refused.as_deref(),
        Some("q.toml: vehicle.kind = \"quadrotor\": expected \"load\" here (this caller plans the quadrotor with a load only)")
    );
}

#[test]
fn load_scenarios_read_as_before() {
    let path = format!("{}/../scenarios/window.toml", env!("CARGO_MANIFEST_DIR"));
    let any = AnyScenario::load(&path).unwrap();
    let load = Scenario::load(&path).unwrap();
    assert_eq!(any, AnyScenario::Load(load.clone()));
    let kinds: Vec<_> = load.bodies.iter().map(|(kind, _)| *kind).collect();
    assert_eq!(kinds, quadload_physics::bodies::BodyKind::ALL.to_vec());
    // A point load: the load vehicle's bodies take a shape too.
    let text = std::fs::read_to_string(&path).unwrap().replace(
        "[bodies.load]\nwidth = 0.2\nheight = 0.2",
        "[bodies.load]\nshape = \"point\"",
    );
    let point = Scenario::from_str(&text, "w.toml").unwrap();
    assert_eq!(
        point
            .body(quadload_physics::bodies::BodyKind::Load)
            .unwrap()
            .half_extents(),
        [0.0; 4]
    );
}
