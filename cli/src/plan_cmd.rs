//! `quadload plan SCENARIO.toml --out DIR`.

use std::path::Path;

use quadload_physics::Link;
use quadload_planner::ipopt::OptionValue;
use quadload_planner::output::write_plan;
use quadload_planner::plan::{plan, PlanOptions, PlanSummary};
use quadload_planner::scenario::Scenario;

/// Command-line settings of `quadload plan`.
pub struct PlanArgs<'a> {
    pub scenario: &'a Path,
    pub out: &'a Path,
    pub keep_partial: bool,
    pub quiet: bool,
    pub ipopt_log: Option<&'a Path>,
    pub print_level: Option<i32>,
    pub no_midpoints: bool,
    /// Extra IPOPT options, `NAME=VALUE`.
    pub ipopt_options: &'a [String],
    /// Also write the NLP (layout, bounds, warm start) as JSON, for other tools.
    pub export_nlp: Option<&'a Path>,
}

/// Why a solved plan is not accepted as a reference, if it is not.
pub fn rejection(sc: &Scenario, s: &PlanSummary) -> Option<String> {
    let v = &s.verification;
    if !s.optimal {
        return Some(format!(
            "IPOPT did not reach an optimal solution (status {}, {} iterations)",
            s.status, s.iterations
        ));
    }
    if let Some(c) = &v.clearance_at_knots {
        if c.distance <= 0.0 {
            return Some(format!(
                "the {} touches \"{}\" at t = {:.3} s",
                c.body, c.obstacle, c.time
            ));
        }
    }
    if let Some(c) = &v.clearance_between_knots {
        if c.distance <= 0.0 {
            return Some(format!(
                "between knots the {} comes {:.3} m into \"{}\" at t = {:.3} s",
                c.body, -c.distance, c.obstacle, c.time
            ));
        }
    }
    if v.goal_error > 1e-6 {
        return Some(format!("the goal is missed by {:.3e}", v.goal_error));
    }
    if sc.params.link == Link::Cable
        && (v.slack_between_knots || v.min_tension_between_knots <= 0.0)
    {
        return Some(format!(
            "the cable would go slack between knots (minimum tension {:.3e} N)",
            v.min_tension_between_knots
        ));
    }
    None
}

fn parse_option(s: &str) -> Result<(String, OptionValue), String> {
    let (name, value) = s.split_once('=').ok_or_else(|| {
        format!("--ipopt {s}: expected NAME=VALUE, e.g. --ipopt mu_strategy=monotone")
    })?;
    let v = if let Ok(i) = value.parse::<i64>() {
        OptionValue::Int(i)
    } else if let Ok(x) = value.parse::<f64>() {
        OptionValue::Num(x)
    } else {
        OptionValue::Str(value.to_string())
    };
    Ok((name.to_string(), v))
}

pub fn run(args: &PlanArgs) -> Result<(), String> {
    let sc = Scenario::load(args.scenario).map_err(|e| e.to_string())?;
    let mut options = PlanOptions {
        midpoints: !args.no_midpoints,
        progress_every: if args.quiet { 0 } else { 10 },
        ..PlanOptions::default()
    };
    if let Some(level) = args.print_level {
        options.ipopt.print_level = level;
    }
    if let Some(log) = args.ipopt_log {
        options.ipopt = options.ipopt.clone().with_output_file(log, 5);
    }
    for o in args.ipopt_options {
        let (name, value) = parse_option(o)?;
        options.ipopt.extra.push((name, value));
    }
    if !args.quiet {
        eprintln!(
            "plan {}: {} knots, {} obstacles",
            sc.name,
            sc.problem.n + 1,
            sc.obstacles.len()
        );
    }
    if let Some(path) = args.export_nlp {
        let nlp = quadload_planner::plan::export_nlp(&sc, &options)
            .map_err(|e| format!("{}: {e}", args.scenario.display()))?;
        std::fs::write(path, nlp.to_string()).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    let result = plan(&sc, &options).map_err(|e| format!("{}: {e}", args.scenario.display()))?;
    let s = &result.summary;
    let why = rejection(&sc, s);
    let written = write_plan(
        args.out,
        &sc.params,
        s,
        &result.reference(),
        why.is_none(),
        args.keep_partial,
    )
    .map_err(|e| e.to_string())?;
    if !args.quiet {
        let v = &s.verification;
        eprintln!(
            "plan {}: {} after {} iterations in {:.3} s (warm start {:.3} s); final time {:.3} s, objective {:.6}",
            sc.name, s.status, s.iterations, s.solve_seconds, s.warm_start_seconds, s.final_time, s.objective
        );
        if let (Some(a), Some(b)) = (&v.clearance_at_knots, &v.clearance_between_knots) {
            eprintln!(
                "plan {}: clearance {:.4} m at knots ({} / {}), {:.4} m between knots; max defect {:.2e}",
                sc.name, a.distance, a.body, a.obstacle, b.distance, v.max_defect
            );
        }
    }
    println!("wrote {}", written.plan_json.display());
    for p in [&written.reference, &written.combi_table, &written.partial]
        .into_iter()
        .flatten()
    {
        println!("wrote {}", p.display());
    }
    match why {
        None => Ok(()),
        Some(reason) => Err(format!(
            "{}: no reference written: {reason}{}",
            args.scenario.display(),
            if args.keep_partial {
                " (the trajectory is in reference.partial.csv)"
            } else {
                "; --keep-partial writes the trajectory as reference.partial.csv"
            }
        )),
    }
}
