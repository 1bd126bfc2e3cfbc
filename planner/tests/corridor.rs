//! The corridor of the shipped window and beam plans, checked against the geometry
//! independently of how it was computed: at every knot every written line separates the body
//! (its vertices from `quadload_physics::bodies`, as a controller computes them) from the
//! obstacle with margin `d_min`, normals are unit, the distance column is the exact
//! polygon distance, and every (knot, body, obstacle) pair within `NEARBY` has its line;
//! the written file reads back as the same corridor.

use quadload_physics::bodies::BodyKind;
use quadload_planner::corridor::{corridor, separating_line, CorridorError, NEARBY};
use quadload_planner::geometry::{distance, ConvexPolygon};
use quadload_planner::output::write_plan;
use quadload_planner::plan::{plan, Plan, PlanOptions};
use quadload_planner::scenario::Scenario;
use quadload_reference::corridor::Corridor;

fn shipped(name: &str) -> Scenario {
    let path = format!("{}/../scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn planned(name: &str) -> (Scenario, Plan) {
    let scenario = shipped(name);
    let result = plan(&scenario, &PlanOptions::default()).unwrap();
    assert_eq!(
        result.summary.rejection(scenario.params.link),
        None,
        "{name}"
    );
    (scenario, result)
}

/// How far short of `d_min` an accepted plan may come at a knot (`Verification::keeps_distance`).
const ACCEPTED: f64 = 1e-6;

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// Every property of the module documentation, for one accepted plan; the number of lines.
fn check(name: &str, scenario: &Scenario, result: &Plan) -> usize {
    let traj = &result.trajectory;
    let corridor = corridor(scenario, traj).unwrap();
    let d_min = scenario.problem.d_min;
    let world = scenario.world();
    assert_eq!(corridor.knots.len(), traj.states.len(), "{name}");
    let reference = result.reference();
    let mut closest = f64::INFINITY;
    for body in BodyKind::ALL {
        assert_eq!(
            corridor.half_extents(body),
            world.body_box(body).map(|b| b.half_extents()),
            "{name}: {body:?}"
        );
    }
    for (k, (knot, x)) in corridor.knots.iter().zip(&traj.states).enumerate() {
        assert_eq!(knot.time, reference.times[k], "{name}: knot {k}");
        for line in &knot.lines {
            let what = format!(
                "{name}: knot {k}, {:?}, obstacle {}",
                line.body, line.obstacle
            );
            let obstacle = &scenario.obstacles[line.obstacle].polygon;
            let length = line.normal[0].hypot(line.normal[1]);
            assert!((length - 1.0).abs() <= 1e-15, "{what}: |n| = {length}");
            // The body, as a controller places it from the file alone.
            let g = corridor
                .half_extents(line.body)
                .expect("a line's body is listed");
            let vertices =
                quadload_physics::vehicle::world_vertices(line.body, &g, &scenario.params, x);
            for v in vertices {
                let slack = line.offset - line.distance - dot(line.normal, v);
                assert!(slack >= -1e-9, "{what}: vertex {v:?} past c - d by {slack}");
                // An accepted plan keeps d_min to IPOPT's tolerance (the window's closest
                // knot is 4.6e-8 short), hence the acceptance tolerance here.
                assert!(
                    dot(line.normal, v) <= line.offset - d_min + ACCEPTED + 1e-9,
                    "{what}: vertex {v:?} within d_min of the line: d - d_min = {:e}",
                    line.distance - d_min
                );
            }
            // The body's farthest vertex lies on c - d: the line has the largest margin.
            let farthest = vertices
                .iter()
                .map(|&v| dot(line.normal, v))
                .fold(f64::NEG_INFINITY, f64::max);
            assert!(
                (farthest - (line.offset - line.distance)).abs() <= 1e-9,
                "{what}: margin {} instead of {}",
                line.offset - farthest,
                line.distance
            );
            for &q in obstacle.vertices() {
                assert!(
                    dot(line.normal, q) >= line.offset - 1e-9,
                    "{what}: obstacle vertex {q:?} on the body's side"
                );
            }
            // The distance column is the exact polygon distance.
            let body = ConvexPolygon::from_vertices(&vertices).unwrap();
            let exact = distance(&body, obstacle);
            assert!(
                (line.distance - exact).abs() <= 1e-12,
                "{what}: distance {} vs exact {exact}",
                line.distance
            );
            assert!(line.distance < NEARBY, "{what}");
            assert!(
                line.distance >= d_min - ACCEPTED,
                "{what}: {}",
                line.distance
            );
            closest = closest.min(line.distance - d_min);
        }
        // Every pair within NEARBY has its line, and no pair has two.
        for body in BodyKind::ALL {
            let polygon = world.body_polygon(body, x);
            for (o, obstacle) in scenario.obstacles.iter().enumerate() {
                let exact = distance(&polygon, &obstacle.polygon);
                let lines = knot
                    .lines
                    .iter()
                    .filter(|line| line.body == body && line.obstacle == o)
                    .count();
                assert_eq!(
                    lines,
                    usize::from(exact < NEARBY),
                    "{name}: knot {k}, {body:?}, {}: distance {exact}",
                    obstacle.name
                );
            }
        }
    }
    // The file reads back as the same corridor.
    let text = corridor.to_csv();
    assert_eq!(Corridor::parse(&text, name).unwrap(), corridor);
    assert!(closest.is_finite(), "{name}: no line comes near d_min");
    corridor.line_count()
}

#[test]
fn window_corridor_separates_every_nearby_pair() {
    let (scenario, result) = planned("window");
    let lines = check("window", &scenario, &result);
    // The window's walls are near the vehicle for part of the route only.
    let pairs = result.trajectory.states.len() * 3 * scenario.obstacles.len();
    assert!(lines > 0 && lines < pairs, "{lines} lines of {pairs} pairs");
}

#[test]
fn beam_corridor_separates_every_nearby_pair() {
    let (scenario, result) = planned("beam");
    let lines = check("beam", &scenario, &result);
    // The link passes the beam: it has lines.
    let corridor = corridor(&scenario, &result.trajectory).unwrap();
    let link = (0..corridor.knots.len())
        .map(|k| corridor.at_knot(k, BodyKind::Link).count())
        .sum::<usize>();
    assert!(lines > 0 && link > 0, "{lines} lines, {link} of the link");
}

#[test]
fn plan_writes_the_corridor_beside_the_reference() {
    let (scenario, result) = planned("window");
    let dir = tempfile::tempdir().unwrap();
    let written = write_plan(dir.path(), &scenario, &result, true, false).unwrap();
    let path = written.corridor.unwrap();
    assert_eq!(path, dir.path().join("corridor.csv"));
    assert_eq!(
        Corridor::load(&path).unwrap(),
        corridor(&scenario, &result.trajectory).unwrap()
    );
    // A rejected plan leaves no corridor (nor reference) behind, even with keep_partial.
    let written = write_plan(dir.path(), &scenario, &result, false, true).unwrap();
    assert!(written.corridor.is_none() && written.reference.is_none());
    assert!(!path.exists() && !dir.path().join("reference.csv").exists());
    assert!(dir.path().join("reference.partial.csv").exists());
}

#[test]
fn a_body_overlapping_an_obstacle_is_an_error() {
    let (scenario, mut result) = planned("window");
    // Move the load of knot 3 into the middle of the first wall.
    let wall = &scenario.obstacles[0];
    let centre = wall.polygon.centroid();
    let x = &mut result.trajectory.states[3];
    x[0] = centre[0];
    x[1] = centre[1];
    let e = corridor(&scenario, &result.trajectory).unwrap_err();
    let CorridorError::Overlap {
        knot,
        body,
        distance,
        ..
    } = &e;
    assert_eq!(*knot, 3, "{e}");
    // The quadrotor's box, checked first, may reach into the wall as well.
    assert!(["quadrotor", "load"].contains(body), "{e}");
    assert!(*distance < 0.0, "{e}");
    assert!(e.to_string().contains(&wall.name), "{e}");
    // write_plan refuses it and leaves no reference.
    let dir = tempfile::tempdir().unwrap();
    assert!(write_plan(dir.path(), &scenario, &result, true, false).is_err());
    assert!(!dir.path().join("reference.csv").exists());
}

#[test]
fn separating_line_of_two_squares() {
    let square = |y: f64, z: f64| ConvexPolygon::rectangle([y, y + 1.0], [z, z + 1.0]).unwrap();
    // Side by side: the normal is +y, the offset the obstacle's left side, the distance 0.5.
    let (n, c, d) = separating_line(&square(0.0, 0.0), &square(1.5, 0.3)).unwrap();
    assert_eq!((n, c, d), ([1.0, 0.0], 1.5, 0.5));
    // Corner to corner: along the diagonal.
    let (n, c, d) = separating_line(&square(0.0, 0.0), &square(2.0, 2.0)).unwrap();
    let r = 0.5f64.sqrt();
    assert!((n[0] - r).abs() < 1e-15 && (n[1] - r).abs() < 1e-15);
    assert!((d - 2.0f64.sqrt()).abs() < 1e-15);
    assert!((c - 4.0 * r).abs() < 1e-15);
    // Touching or overlapping: no line.
    assert!(separating_line(&square(0.0, 0.0), &square(1.0, 0.0)).is_none());
    assert!(separating_line(&square(0.0, 0.0), &square(0.5, 0.5)).is_none());
}
