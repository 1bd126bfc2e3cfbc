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
