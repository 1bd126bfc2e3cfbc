//! The grid-search warm start: a collision-free configuration path through the window, which
//! the hanging vehicle does not fit, checked densely with exact geometry.

use quadload_physics::taut::idx;
use quadload_physics::State;
use quadload_planner::scenario::Scenario;
use quadload_planner::search::search;

#[test]
fn the_search_swings_the_load_through_the_window_without_touching_it() {
    let path = format!("{}/../scenarios/window.toml", env!("CARGO_MANIFEST_DIR"));
    let scenario = Scenario::load(&path).unwrap();
    let waypoints = search(&scenario).unwrap();
    assert!(!waypoints.is_empty());
    let mut configs = vec![[
        scenario.start[idx::Y_L],
        scenario.start[idx::Z_L],
        scenario.start[idx::PHI_L],
    ]];
    configs.extend(waypoints.iter().map(|w| [w.y, w.z, w.phi_l.unwrap()]));
    configs.push([
        scenario.goal[idx::Y_L],
        scenario.goal[idx::Z_L],
        scenario.goal[idx::PHI_L],
    ]);
    let mut max_swing: f64 = 0.0;
    for pair in configs.windows(2) {
        for i in 0..=200 {
            let t = i as f64 / 200.0;
            let mut x = State::zeros();
            for (j, s) in [idx::Y_L, idx::Z_L, idx::PHI_L].into_iter().enumerate() {
                x[s] = pair[0][j] + t * (pair[1][j] - pair[0][j]);
            }
            let c = scenario.world().clearance(&x).unwrap();
            assert!(c.distance >= scenario.problem.d_min, "{x:?}: {c:?}");
            max_swing = max_swing.max(x[idx::PHI_L].abs());
        }
    }
    // Hanging straight the vehicle is 1.26 m tall with d_min, the window 0.9 m.
    assert!(
        max_swing > 0.5,
        "the path never swings the load (max {max_swing} rad)"
    );
}
