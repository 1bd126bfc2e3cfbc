//! The warm-start search refuses a grid it cannot hold before allocating it.

use quadload_planner::scenario::Scenario;
use quadload_planner::search::{self, SearchError, MAX_GRID_CELLS};

#[test]
fn a_world_box_of_kilometres_is_refused_with_the_box_and_the_grid() {
    let window = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../scenarios/window.toml"
    ))
    .unwrap();
    let line = window
        .lines()
        .find(|l| l.starts_with("world = "))
        .expect("the window scenario's world box");
    // 4 km square: about 4.8e10 cells, 38 GB had it been allocated.
    let big = window.replace(
        line,
        "world = { y = [-2000.0, 2000.0], z = [-2000.0, 2000.0] }",
    );
    let scenario = Scenario::from_str(&big, "big.toml").expect("a valid scenario");
    let error = search::routes(&scenario, 1).unwrap_err();
    assert!(
        matches!(error, SearchError::GridTooLarge { cells, .. } if cells > MAX_GRID_CELLS as f64),
        "{error}"
    );
    assert!(error.to_string().contains("bounds.world"), "{error}");
    // The shipped box is searched as before.
    let scenario = Scenario::from_str(&window, "window.toml").unwrap();
    assert!(search::routes(&scenario, 1).is_ok());
}

/// An offset-triangle world (seed 1797957216, world 29) whose opening every body fits alone,
/// with a few centimetres to spare beyond the search's margin: the grid of 0.1 m and 0.1 rad
/// finds no route, the finer grid the planner falls back to finds one, and its path keeps
/// every body clear of both triangles (the route's configurations are checked again here by
/// exact geometry, not by the search).
#[test]
fn a_passage_the_coarse_grid_misses_is_found_on_the_finer_grid() {
    use quadload_planner::plan::{starts, PlanOptions};
    use quadload_planner::vehicle::search_state;
    use quadload_planner::worlds;

    let world = worlds::world(1797957216, 29).expect("the world");
    let scenario = Scenario::from_str(&world.text, &world.name).expect("a valid scenario");
    assert!(
        matches!(search::routes(&scenario, 1), Err(SearchError::NoPath(_))),
        "the coarse grid should miss this passage"
    );
    let found = starts(&scenario, &PlanOptions::default()).expect("a route on the finer grid");
    assert!(!found.is_empty());
    let world_geometry = scenario.world();
    let d_min = scenario.problem.d_min;
    for start in &found {
        for w in &start.waypoints {
            let q = [w.y, w.z, w.phi_l.unwrap_or(0.0)];
            let x = search_state::<quadload_physics::params::Params, 8, 2, 7>(q);
            for (_, body) in world_geometry.body_polygons(&x) {
                for obstacle in &scenario.obstacles {
                    let d = quadload_planner::geometry::signed_distance(&body, &obstacle.polygon);
                    assert!(d >= d_min - 1e-9, "{} at {q:?}: {d}", obstacle.name);
                }
            }
        }
    }
}
