//! The seeded world generator: every world is a valid scenario of its family, the same seed
//! and index give the same file whatever the count, eight consecutive worlds hold every
//! family, seeds differ, and the drawn start and goal are where the description says.

use quadload_planner::scenario::Scenario;
use quadload_planner::worlds::{self, Family};

#[test]
fn worlds_are_valid_scenarios_the_same_for_a_seed_whatever_the_count() {
    for seed in [0, 7, 123_456_789, u64::MAX] {
        let batch = worlds::worlds(seed, 24).unwrap();
        assert_eq!(batch.len(), 24);
        for (index, world) in batch.iter().enumerate() {
            assert_eq!(world.index, index);
            assert_eq!(world.family, Family::ALL[index % Family::ALL.len()]);
            assert_eq!(
                world.name,
                format!("world-{seed}-{index}-{}", world.family.name())
            );
            let scenario = Scenario::from_str(&world.text, &world.name)
                .unwrap_or_else(|e| panic!("{}: {e}\n{}", world.name, world.text));
            assert_eq!(scenario.name, world.name);
            assert!(!scenario.obstacles.is_empty(), "{}", world.name);
            assert!((40..=70).contains(&scenario.problem.n), "{}", world.name);
            // Drawn alone, the world is the same file.
            assert_eq!(worlds::world(seed, index).unwrap(), *world);
        }
        // A longer batch starts with the shorter one.
        assert_eq!(worlds::worlds(seed, 8).unwrap()[..], batch[..8]);
    }
    let a = worlds::world(1, 3).unwrap();
    let b = worlds::world(2, 3).unwrap();
    assert_ne!(a.text, b.text, "seeds 1 and 2 drew the same world");
}

#[test]
fn start_and_goal_are_hovering_at_rest_five_to_seven_metres_apart() {
    for world in worlds::worlds(11, 16).unwrap() {
        let scenario = Scenario::from_str(&world.text, &world.name).unwrap();
        let (start, goal) = (scenario.start, scenario.goal);
        let span = (goal[0] - start[0]).abs();
        assert!((5.0..=7.0).contains(&span), "{}: {span}", world.name);
        for x in [start, goal] {
            assert_eq!(x.rows(2, 6).amax(), 0.0, "{}: not at rest", world.name);
        }
        // The window flown from behind starts on the right.
        if world.family == Family::LowWindowFromBehind {
            assert!(start[0] > goal[0], "{}", world.name);
        }
    }
}

#[test]
fn a_map_of_two_thousand_obstacles_is_a_valid_scenario() {
    let map = worlds::scattered_map(5, 2000).unwrap();
    let scenario = Scenario::from_str(&map.text, &map.name).unwrap();
    assert_eq!(scenario.obstacles.len(), 2000);
    // Most are far from the 8 m flight: outside y in [-3, 11], z in [-5, 6].
    let far = scenario
        .obstacles
        .iter()
        .filter(|o| {
            let c = o.polygon.centroid();
            !(c[0] > -3.0 && c[0] < 11.0 && c[1] > -5.0 && c[1] < 6.0)
        })
        .count();
    assert!(far >= 1900, "{far} far obstacles");
    assert_eq!(worlds::scattered_map(5, 2000).unwrap(), map);
}
