//! The planner judged on a batch of generated worlds (`quadload_planner::worlds::campaign`):
//! one line per world (planned or refused and why, wall time, the second formulation's verdict
//! where the planner refused, any plan written that fails the check), then the figures.
//!
//! ```text
//! cargo run --release -p quadload-planner --example campaign -- --seed S --count K
//!     [--first I] [--quadload target/release/quadload] [--budget SECONDS] [--json FILE]
//! ```
//!
//! Without `--quadload` the starts of a world are solved one after another in this process and
//! without a time budget (as the property test plans); with it, two at a time in `quadload
//! plan-worker` processes under `quadload plan`'s time budget (`--budget` sets another, 0
//! none), as a user's `quadload plan` plans.

use std::path::PathBuf;
use std::time::Duration;

use quadload_planner::plan::{PlanOptions, DEFAULT_TIME_BUDGET};
use quadload_planner::worker::WorkerCommand;
use quadload_planner::worlds::{self, campaign};

fn value<T: std::str::FromStr>(args: &[String], name: &str) -> Option<T> {
    let i = args.iter().position(|a| a == name)?;
    match args.get(i + 1).map(|v| v.parse()) {
        Some(Ok(v)) => Some(v),
        _ => {
            eprintln!("campaign: {name} needs a value");
            std::process::exit(2);
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let seed: u64 = value(&args, "--seed").unwrap_or(1);
    let count: usize = value(&args, "--count").unwrap_or(8);
    let first: usize = value(&args, "--first").unwrap_or(0);
    let quadload: Option<PathBuf> = value(&args, "--quadload");
    let budget: Option<f64> = value(&args, "--budget");
    let json: Option<PathBuf> = value(&args, "--json");
    let scratch = std::env::temp_dir().join(format!("quadload-campaign-{}", std::process::id()));
    let mut judged = Vec::with_capacity(count);
    for index in first..first + count {
        let world = match worlds::world(seed, index) {
            Ok(world) => world,
            Err(e) => {
                eprintln!("campaign: {e}");
                std::process::exit(1);
            }
        };
        let mut options = PlanOptions::default();
        if let Some(program) = &quadload {
            options.worker = Some(WorkerCommand {
                program: program.clone(),
                args: vec!["plan-worker".into()],
                scenario_text: world.text.clone(),
            });
            options.time_budget = Some(DEFAULT_TIME_BUDGET);
        }
        if let Some(seconds) = budget {
            options.time_budget = (seconds > 0.0).then(|| Duration::from_secs_f64(seconds));
        }
        let j = campaign::judge(&world, &options, &scratch.join(&world.name));
        println!("{j}");
        judged.push(j);
    }
    let _ = std::fs::remove_dir_all(&scratch);
    let tally = campaign::Tally::of(&judged);
    println!("seed {seed}, worlds {first}..{}: {tally}", first + count);
    if let Some(path) = json {
        let report =
            serde_json::json!({ "seed": seed, "first": first, "tally": tally, "worlds": judged });
        let text = serde_json::to_string_pretty(&report).unwrap_or_default();
        if let Err(e) = std::fs::write(&path, text) {
            eprintln!("campaign: {}: {e}", path.display());
            std::process::exit(1);
        }
    }
}
