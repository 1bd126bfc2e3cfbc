//! Refusals in the world's terms: a window too narrow for any body is refused before the NLP
//! with the opening, its width and the body that does not fit; a window every body fits but
//! the search's grid does not resolve says so; IPOPT's failure from a level warm start
//! through the window names the body, the obstacle and the time at its last iterate.

use quadload_planner::explain;
use quadload_planner::plan::{plan, PlanError, PlanOptions};
use quadload_planner::scenario::Scenario;

/// The window scenario with the gap `gap` m high below the upper wall (0.9 m shipped), and
/// `waypoints` if given.
fn window(gap: f64, waypoints: Option<&str>) -> Scenario {
    let path = format!("{}/../scenarios/window.toml", env!("CARGO_MANIFEST_DIR"));
    let mut text = std::fs::read_to_string(path).unwrap();
    let bottom = 0.75 - gap;
    text = text.replace(
        "vertices = [[2.9, -3.0], [3.1, -3.0], [3.1, -0.15], [2.9, -0.15]]",
        &format!("vertices = [[2.9, -3.0], [3.1, -3.0], [3.1, {bottom}], [2.9, {bottom}]]"),
    );
    if let Some(points) = waypoints {
        text = text.replace(
            "[solver]",
            &format!("[warm_start]\nwaypoints = {points}\n\n[solver]"),
        );
    }
    Scenario::from_str(&text, "window").unwrap()
}

#[test]
fn a_window_no_body_fits_is_refused_naming_the_opening_and_the_body() {
    let scenario = window(0.25, None);
    let crossing = explain::crossing(&scenario).unwrap();
    assert!(crossing.blocks(), "{crossing:?}");
    let opening = &crossing.widest;
    assert!((opening.width - 0.25).abs() < 1e-9, "{opening:?}");
    // Hanging straight: 1.16 m from the load box's bottom to the quadrotor box's top, and
    // d_min on both sides.
    assert!((opening.need.hanging - 1.26).abs() < 1e-9, "{opening:?}");
    // The 0.2 m load box needs 0.3 m with d_min, more than the gap.
    let widest = opening.need.widest().unwrap();
    assert_eq!(widest.body, "load");
    assert!((widest.least - 0.3).abs() < 1e-9, "{widest:?}");
    match plan(&scenario, &PlanOptions::default()) {
        Err(e @ PlanError::NoRoute { .. }) => {
            let text = e.to_string();
            for words in [
                "no route",
                "\"wall below the window\"",
                "\"wall above the window\"",
                "0.250 m wide",
                "the load alone needs 0.300 m",
            ] {
                assert!(text.contains(words), "{words:?} not in: {text}");
            }
        }
        other => panic!(
            "expected a refusal before the NLP, got {:?}",
            other.map(|p| p.summary.status)
        ),
    }
}

#[test]
fn the_shipped_window_is_open_to_every_body_but_not_to_the_hanging_vehicle() {
    let scenario = window(0.9, None);
    let crossing = explain::crossing(&scenario).unwrap();
    assert!(!crossing.blocks(), "{crossing:?}");
    let opening = &crossing.widest;
    assert!((opening.width - 0.9).abs() < 1e-9);
    assert!(opening.need.hanging > opening.width);
    assert!(opening
        .describe()
        .contains("so the bodies must pass one after the other"));
}

#[test]
fn a_level_warm_start_through_the_window_fails_with_what_blocks_it() {
    // One start, from waypoints through the middle of the window with the load level: the
    // quadrotor meets the upper wall (scenarios/window.toml says so).
    let scenario = window(0.9, Some("[[3.0, 0.3]]"));
    let options = PlanOptions {
        starts: 1,
        ..PlanOptions::default()
    };
    let result = plan(&scenario, &options).unwrap();
    let why = result.summary.rejection_of().expect("refused");
    assert!(!result.summary.optimal, "{why}");
    for words in [
        "at the solver's last iterate",
        "\"wall above the window\"",
        "t = ",
    ] {
        assert!(why.contains(words), "{words:?} not in: {why}");
    }
}
