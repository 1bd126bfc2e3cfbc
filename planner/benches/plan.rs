//! Planner benchmark: per scenario, every start solved one after another in this process
//! and, when the `quadload` executable is built (`target/release/quadload`), two at a time in
//! `quadload plan-worker` processes; wall time of the whole planning (median of 5 runs),
//! starts, the chosen start's iterations and IPOPT time, the best objective.
//! `cargo bench -p quadload-planner --bench plan`. Targets on the 2-core development machine:
//! the window at most 1.0 s with every start, the triangles at most 1.5 s.

use std::path::PathBuf;

use quadload_planner::plan::{plan, PlanOptions};
use quadload_planner::scenario::Scenario;
use quadload_planner::worker::WorkerCommand;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let runs = 5;
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let quadload = root.join("target/release/quadload");
    println!(
        "{:<18} {:>4} {:>6} {:>7} {:>6} {:>9} {:>10} {:>10} {:>9}",
        "scenario",
        "N",
        "vars",
        "starts",
        "iters",
        "solve (s)",
        "1 proc (s)",
        "2 workers",
        "objective"
    );
    for name in [
        "window",
        "two_gaps",
        "inverted_pendulum",
        "triangles",
        "beam",
    ] {
        let path = root.join(format!("scenarios/{name}.toml"));
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        let scenario = Scenario::from_str(&text, name).unwrap_or_else(|e| panic!("{e}"));
        let measure = |options: &PlanOptions| {
            let mut wall = Vec::new();
            let mut last = None;
            for _ in 0..runs {
                let p = plan(&scenario, options).unwrap_or_else(|e| panic!("{name}: {e}"));
                wall.push(p.summary.wall_seconds);
                last = Some(p);
            }
            (median(wall), last.expect("at least one run"))
        };
        let (sequential, p) = measure(&PlanOptions::default());
        let parallel = quadload.exists().then(|| {
            let options = PlanOptions {
                worker: Some(WorkerCommand {
                    program: quadload.clone(),
                    args: vec!["plan-worker".into()],
                    scenario_text: text.clone(),
                }),
                ..PlanOptions::default()
            };
            let (wall, q) = measure(&options);
            assert_eq!(
                q.trajectory, p.trajectory,
                "{name}: workers changed the plan"
            );
            wall
        });
        let s = &p.summary;
        let solved = s.starts.iter().filter(|s| s.status != "Skipped").count();
        println!(
            "{:<18} {:>4} {:>6} {:>7} {:>6} {:>9.3} {:>10.3} {:>10} {:>9.4}   {}",
            name,
            scenario.problem.n,
            s.variables,
            format!("{solved}/{}", s.starts.len()),
            s.iterations,
            s.solve_seconds,
            sequential,
            parallel.map_or("-".to_string(), |w| format!("{w:.3}")),
            s.objective,
            s.status
        );
    }
}
