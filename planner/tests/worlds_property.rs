//! The planner on generated worlds (issue 25): every plan written passes the independent
//! check again, read back from `reference.csv` (own integration at three times the
//! acceptance's points per interval, exact geometry), and a plan is written for at least 95%
//! of the worlds that are solvable, i.e. that the planner or a second formulation (twice the
//! knots and more warm starts; then every collision constraint) plans validly
//! (`quadload_planner::worlds::campaign`).
//!
//! 30 worlds of a seed used nowhere else in development (every family at least three times),
//! planned with the library's default options, one after another in this process
//! (`PlanOptions::worker` unset: the starts of a world are solved one after another, where
//! `quadload plan` solves two at a time). No time budget: what is judged is what the planner
//! finds, the same on every machine; its wall time is measured by the benchmark
//! (`cargo run --release -p quadload-planner --example campaign`), not asserted here, and printed. `QUADLOAD_WORLDS=K` and
//! `QUADLOAD_WORLDS_SEED=S` change the batch; the figures are printed and written to
//! `worlds_property.json` in Cargo's temporary folder for the target.

use quadload_planner::plan::PlanOptions;
use quadload_planner::worlds::{self, campaign};

const SEED: u64 = 25_2025;
const COUNT: usize = 30;

fn env(name: &str) -> Option<u64> {
    std::env::var(name).ok().and_then(|v| v.parse().ok())
}

#[test]
fn plans_written_are_valid_and_solvable_worlds_are_planned() {
    let seed = env("QUADLOAD_WORLDS_SEED").unwrap_or(SEED);
    let count = env("QUADLOAD_WORLDS").map_or(COUNT, |c| c as usize);
    let scratch = tempfile::tempdir().unwrap();
    let options = PlanOptions::default();
    let mut judged = Vec::with_capacity(count);
    for index in 0..count {
        let world = worlds::world(seed, index).unwrap();
        let j = campaign::judge(&world, &options, &scratch.path().join(&world.name));
        eprintln!("{j}");
        judged.push(j);
    }
    let tally = campaign::Tally::of(&judged);
    eprintln!("seed {seed}: {tally}");
    let report = serde_json::json!({ "seed": seed, "tally": tally, "worlds": judged });
    let path = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("worlds_property.json");
    std::fs::write(&path, serde_json::to_string_pretty(&report).unwrap()).unwrap();
    assert_eq!(tally.invalid_written, 0, "{tally}");
    assert!(
        20 * tally.planned >= 19 * tally.solvable,
        "planned fewer than 95% of the solvable worlds: {tally}"
    );
}
