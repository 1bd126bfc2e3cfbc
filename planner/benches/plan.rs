//! Planner benchmark: solve time and iterations per scenario (median of 5 runs), printed.
//! `cargo bench -p quadload-planner --bench plan`. Target for the window scenario with
//! N = 50: under 0.5 s of IPOPT solve time on the development machine.

use quadload_planner::plan::{plan, PlanOptions};
use quadload_planner::scenario::Scenario;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let runs = 5;
    println!(
        "{:<20} {:>6} {:>8} {:>6} {:>11} {:>11} {:>9}",
        "scenario", "N", "vars", "iters", "solve (s)", "warm (s)", "T (s)"
    );
    for name in ["window", "inverted_pendulum", "triangles", "beam"] {
        let path = format!("{}/../scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        let scenario = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let mut solve = Vec::new();
        let mut warm = Vec::new();
        let mut last = None;
        for _ in 0..runs {
            let p =
                plan(&scenario, &PlanOptions::default()).unwrap_or_else(|e| panic!("{name}: {e}"));
            solve.push(p.summary.solve_seconds);
            warm.push(p.summary.warm_start_seconds);
            last = Some(p.summary);
        }
        let s = last.expect("at least one run");
        println!(
            "{:<20} {:>6} {:>8} {:>6} {:>11.3} {:>11.3} {:>9.3}   {}",
            name,
            scenario.problem.n,
            s.variables,
            s.iterations,
            median(solve),
            median(warm),
            s.final_time,
            s.status
        );
    }
}
