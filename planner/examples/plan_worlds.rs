//! Plans generated worlds (or scenario files) one after another in this process and prints a
//! line per world. `plan_worlds SEED COUNT [FIRST]` or `plan_worlds FILE...`;
//! QL_IPOPT="name=value,...", QL_BUDGET=seconds (0: none), QL_STARTS=n.
use quadload_planner::ipopt::OptionValue;
use quadload_planner::plan::{plan, PlanOptions};
use quadload_planner::scenario::Scenario;
use quadload_planner::worlds;

fn cpu() -> f64 {
    let text = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let fields: Vec<&str> = text
        .rsplit(')')
        .next()
        .unwrap_or("")
        .split_whitespace()
        .collect();
    let ticks: f64 = fields.get(11).and_then(|v| v.parse().ok()).unwrap_or(0.0)
        + fields.get(12).and_then(|v| v.parse().ok()).unwrap_or(0.0);
    ticks / 100.0
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut options = PlanOptions::default();
    if let Ok(list) = std::env::var("QL_IPOPT") {
        for item in list.split(',').filter(|s| !s.is_empty()) {
            let (name, value) = item.split_once('=').expect("name=value");
            let value = if let Ok(i) = value.parse::<i64>() {
                OptionValue::Int(i)
            } else if let Ok(x) = value.parse::<f64>() {
                OptionValue::Num(x)
            } else {
                OptionValue::Str(value.to_string())
            };
            options.ipopt.extra.push((name.to_string(), value));
        }
    }
    options.time_budget = Some(quadload_planner::plan::DEFAULT_TIME_BUDGET);
    if let Ok(b) = std::env::var("QL_BUDGET") {
        let b: f64 = b.parse().expect("seconds");
        options.time_budget = (b > 0.0).then(|| std::time::Duration::from_secs_f64(b));
    }
    if let Ok(p) = std::env::var("QL_PRUNE") {
        options.prune_distance = Some(p.parse().expect("m"));
    }
    if let Ok(n) = std::env::var("QL_STARTS") {
        options.starts = n.parse().expect("starts");
    }
    let mut list: Vec<(String, String)> = Vec::new();
    if args.first().is_some_and(|a| a == "map") {
        let seed: u64 = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(1);
        let count: usize = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(2000);
        let world = worlds::scattered_map(seed, count).expect("map");
        if let Ok(path) = std::env::var("QL_WRITE") {
            std::fs::write(path, &world.text).expect("write");
        }
        list.push((world.name, world.text));
    } else if args.first().is_some_and(|a| a.ends_with(".toml")) {
        for path in &args {
            list.push((path.clone(), std::fs::read_to_string(path).expect("read")));
        }
    } else {
        let seed: u64 = args.first().and_then(|a| a.parse().ok()).unwrap_or(1);
        let count: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(8);
        let first: usize = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(0);
        for i in first..first + count {
            let world = worlds::world(seed, i).expect("world");
            list.push((world.name, world.text));
        }
    }
    for (name, text) in list {
        let scenario = Scenario::from_str(&text, &name).expect("scenario");
        let started = std::time::Instant::now();
        let cpu0 = cpu();
        let result = plan(&scenario, &options);
        let wall = started.elapsed().as_secs_f64();
        let cpu = cpu() - cpu0;
        let short = std::path::Path::new(&name)
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or(name.clone());
        match result {
            Ok(p) => {
                let s = &p.summary;
                let why = s.rejection_of();
                println!(
                    "{:<34} {:<7} wall {:5.1} cpu {:5.1} obj {:.4} [{}]{}",
                    short,
                    if why.is_none() { "OK" } else { "REFUSED" },
                    wall,
                    cpu,
                    s.objective,
                    s.starts
                        .iter()
                        .map(|r| format!(
                            "{}:{}:{}it/{}s:{:.3}{}",
                            r.signature,
                            if r.accepted { "ok" } else { &r.status },
                            r.iterations.unwrap_or(0),
                            r.solves.unwrap_or(0),
                            r.objective.unwrap_or(0.0),
                            if r.repairs.is_empty() {
                                String::new()
                            } else {
                                format!(" rep[{}]", r.repairs.join(" | "))
                            }
                        ))
                        .collect::<Vec<_>>()
                        .join(", "),
                    why.map(|w| format!(" WHY {w}")).unwrap_or_default()
                );
            }
            Err(e) => println!(
                "{:<34} ERROR   wall {:5.1} cpu {:5.1} {}",
                short, wall, cpu, e
            ),
        }
    }
}
