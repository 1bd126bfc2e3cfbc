//! A sweep's outputs: `results.csv` (one row per run: its inputs, success, the flown
//! metrics; deterministic), `timings.csv` (wall times and the MPC's solve times, which are
//! not), `summary.json` and `summary.md` (success rates per controller and per grid value).
//!
//! What must hold: `results.csv` holds only what the runs' inputs decide, printed in the
//! shortest form that reads back to the same number, so the same sweep file gives the same
//! bytes whatever the number of threads; a failed run is a row with `success = false` and its
//! message.

use std::fmt::Write as _;

use crate::sweep::execute::RunOutcome;
use crate::sweep::file::{Quantity, SweepFile};

fn number(v: f64) -> String {
    if v.is_finite() {
        format!("{v:?}")
    } else {
        String::new()
    }
}

fn optional(v: Option<f64>) -> String {
    v.map(number).unwrap_or_default()
}

/// A CSV field: quoted when it holds a comma, a quote or a line break.
fn field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// `results.csv`.
pub fn results_csv(rows: &[RunOutcome]) -> String {
    let mut s = String::from("run,controller,sample");
    for q in Quantity::ALL {
        let _ = write!(s, ",{}", q.name());
    }
    s.push_str(
        ",success,completed,goal_distance,rms_load_error,max_load_error,min_clearance,\
         clearance_quadrotor,clearance_load,clearance_link,slack_time,time_at_limit,error\n",
    );
    for row in rows {
        let spec = &row.spec;
        let _ = write!(
            s,
            "{},{},{}",
            spec.index,
            spec.controller.name(),
            spec.sample.map(|k| k.to_string()).unwrap_or_default()
        );
        for v in spec.values {
            let _ = write!(s, ",{}", number(v));
        }
        let _ = write!(s, ",{}", row.success);
        match &row.flown {
            Ok((m, goal)) => {
                let by_body = m
                    .clearance_by_body
                    .map(|c| c.map(Some))
                    .unwrap_or([None; 3]);
                let _ = writeln!(
                    s,
                    ",{},{},{},{},{},{},{},{},{},{},",
                    m.completed,
                    number(*goal),
                    number(m.rms_load_error),
                    number(m.max_load_error),
                    optional(m.min_clearance),
                    optional(by_body[0]),
                    optional(by_body[1]),
                    optional(by_body[2]),
                    number(m.slack_time),
                    number(m.time_at_limit),
                );
            }
            Err(message) => {
                let _ = writeln!(s, ",false,,,,,,,,,,{}", field(message));
            }
        }
    }
    s
}

/// `timings.csv`: wall time per run and the MPC's QP solve times (median, worst).
pub fn timings_csv(rows: &[RunOutcome]) -> String {
    let mut s = String::from("run,controller,wall_seconds,qp_solve_median,qp_solve_max\n");
    for row in rows {
        let (median, max) = match &row.flown {
            Ok((m, _)) => (m.qp_solve_median, m.qp_solve_max),
            Err(_) => (None, None),
        };
        let _ = writeln!(
            s,
            "{},{},{},{},{}",
            row.spec.index,
            row.spec.controller.name(),
            number(row.seconds),
            optional(median),
            optional(max)
        );
    }
    s
}

/// Success count and runs of the rows that `keep` selects.
fn rate(rows: &[RunOutcome], keep: impl Fn(&RunOutcome) -> bool) -> (usize, usize) {
    let selected: Vec<&RunOutcome> = rows.iter().filter(|r| keep(r)).collect();
    (
        selected.iter().filter(|r| r.success).count(),
        selected.len(),
    )
}

/// `summary.json` (as a value) and `summary.md`.
pub fn summary(
    file: &SweepFile,
    rows: &[RunOutcome],
    wall_seconds: f64,
) -> (serde_json::Value, String) {
    let mut md = format!(
        "# Sweep {}\n\n{} runs in {:.1} s ({:.2} runs/s). Success: goal within {} m, every body's \
         clearance above {} m, cable slack at most {} s, run completed.\n\n",
        file.path.display(),
        rows.len(),
        wall_seconds,
        rows.len() as f64 / wall_seconds.max(1e-9),
        file.success.goal_tolerance,
        file.success.min_clearance,
        file.success.max_slack_time
    );
    md.push_str("| controller | runs | successes | rate | failed runs | least clearance (m) |\n|---|---|---|---|---|---|\n");
    let mut per_controller = Vec::new();
    for &c in &file.controllers {
        let (ok, n) = rate(rows, |r| r.spec.controller == c);
        let failed = rows
            .iter()
            .filter(|r| r.spec.controller == c && r.flown.is_err())
            .count();
        let least = rows
            .iter()
            .filter(|r| r.spec.controller == c)
            .filter_map(|r| r.flown.as_ref().ok().and_then(|(m, _)| m.min_clearance))
            .fold(f64::INFINITY, f64::min);
        let _ = writeln!(
            md,
            "| {} | {n} | {ok} | {:.1} % | {failed} | {} |",
            c.name(),
            100.0 * ok as f64 / n.max(1) as f64,
            if least.is_finite() {
                format!("{least:.4}")
            } else {
                "-".into()
            }
        );
        per_controller.push(serde_json::json!({
            "controller": c.name(),
            "runs": n,
            "successes": ok,
            "failed_runs": failed,
            "least_clearance": least.is_finite().then_some(least),
        }));
    }
    let mut per_value = Vec::new();
    for (q, values) in &file.grid {
        let _ = writeln!(md, "\n## Success rate by {}\n", q.name());
        md.push_str("| value |");
        for c in &file.controllers {
            let _ = write!(md, " {} |", c.name());
        }
        md.push_str("\n|---|");
        md.push_str(&"---|".repeat(file.controllers.len()));
        md.push('\n');
        for &v in values {
            let _ = write!(md, "| {v} |");
            for &c in &file.controllers {
                let (ok, n) = rate(rows, |r| r.spec.controller == c && r.spec.value(*q) == v);
                let _ = write!(
                    md,
                    " {:.1} % ({ok}/{n}) |",
                    100.0 * ok as f64 / n.max(1) as f64
                );
                per_value.push(serde_json::json!({
                    "quantity": q.name(), "value": v, "controller": c.name(),
                    "runs": n, "successes": ok,
                }));
            }
            md.push('\n');
        }
    }
    let json = serde_json::json!({
        "sweep": file.path,
        "runs": rows.len(),
        "wall_seconds": wall_seconds,
        "success": file.success,
        "by_controller": per_controller,
        "by_grid_value": per_value,
    });
    (json, md)
}
