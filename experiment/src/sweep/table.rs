//! A sweep's outputs: `results.csv` (one row per run: its inputs, success, the flown
//! metrics; deterministic), `timings.csv` (wall times and the MPC's solve times, which are
//! not), `summary.json` and `summary.md` (success rates per controller and per grid value).
//!
//! What must hold: `results.csv` holds only what the runs' inputs decide, printed in the
//! shortest form that reads back to the same number, so the same sweep file gives the same
//! bytes whatever the number of threads; a failed run is a row with `success = false` and its
//! message.

use std::fmt::Write as _;

use crate::closed_loop::{Controller, Estimation};
use crate::metrics::Metrics;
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
    let mut s = String::from("run,controller,estimation,sample");
    for q in Quantity::ALL {
        let _ = write!(s, ",{}", q.name());
    }
    s.push_str(
        ",success,completed,goal_distance,rms_load_error,max_load_error,rms_estimate_error,min_clearance,\
         clearance_quadrotor,clearance_load,clearance_link,slack_time,time_at_limit,error\n",
    );
    for row in rows {
        let spec = &row.spec;
        let _ = write!(
            s,
            "{},{},{},{}",
            spec.index,
            spec.controller.name(),
            spec.estimation.name(),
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
                    ",{},{},{},{},{},{},{},{},{},{},{},",
                    m.completed,
                    number(*goal),
                    number(m.rms_load_error),
                    number(m.max_load_error),
                    optional(m.rms_estimate_error),
                    optional(m.min_clearance),
                    optional(by_body[0]),
                    optional(by_body[1]),
                    optional(by_body[2]),
                    number(m.slack_time),
                    number(m.time_at_limit),
                );
            }
            Err(message) => {
                let _ = writeln!(s, ",false,,,,,,,,,,,{}", field(message));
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

/// The median of `v` (None when empty).
fn median(mut v: Vec<f64>) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    })
}

/// `summary.json` (as a value) and `summary.md`: per closed loop (controller and what it
/// flies on) the success rate, the failed runs (a plant refusal among them), the largest
/// final distance from the reference's end, the median RMS tracking and estimation errors
/// and the least clearance; the success rate per grid value.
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
    md.push_str(
        "| controller | flies on | runs | successes | rate | failed runs | largest goal distance (m) \
         | median RMS tracking (mm) | median RMS estimate (mm) | least clearance (m) |\n\
         |---|---|---|---|---|---|---|---|---|---|\n",
    );
    let loops = file.loops();
    let in_loop = |(c, e): (Controller, Estimation), r: &RunOutcome| {
        r.spec.controller == c && r.spec.estimation == e
    };
    let mm = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{:.2}", 1e3 * v));
    let mut per_controller = Vec::new();
    for &key in &loops {
        let (c, e) = key;
        let (ok, n) = rate(rows, |r| in_loop(key, r));
        let flown: Vec<(&Metrics, f64)> = rows
            .iter()
            .filter(|r| in_loop(key, r))
            .filter_map(|r| r.flown.as_ref().ok().map(|(m, g)| (m, *g)))
            .collect();
        let failed = n - flown.len();
        let least = flown
            .iter()
            .filter_map(|(m, _)| m.min_clearance)
            .fold(f64::INFINITY, f64::min);
        let farthest = flown.iter().map(|(_, g)| *g).fold(f64::NAN, f64::max);
        let tracking = median(flown.iter().map(|(m, _)| m.rms_load_error).collect());
        let estimate = median(
            flown
                .iter()
                .filter_map(|(m, _)| m.rms_estimate_error)
                .collect(),
        );
        let _ = writeln!(
            md,
            "| {} | {} | {n} | {ok} | {:.1} % | {failed} | {} | {} | {} | {} |",
            c.name(),
            e.name(),
            100.0 * ok as f64 / n.max(1) as f64,
            if farthest.is_finite() {
                format!("{farthest:.4}")
            } else {
                "-".into()
            },
            mm(tracking),
            mm(estimate),
            if least.is_finite() {
                format!("{least:.4}")
            } else {
                "-".into()
            }
        );
        per_controller.push(serde_json::json!({
            "controller": c.name(),
            "estimation": e.name(),
            "runs": n,
            "successes": ok,
            "failed_runs": failed,
            "largest_goal_distance": farthest.is_finite().then_some(farthest),
            "median_rms_load_error": tracking,
            "median_rms_estimate_error": estimate,
            "least_clearance": least.is_finite().then_some(least),
        }));
    }
    let label = |(c, e): (Controller, Estimation)| {
        if file.estimation.len() > 1 {
            format!("{} on the {}", c.name(), e.name())
        } else {
            c.name().to_string()
        }
    };
    let mut per_value = Vec::new();
    for (q, values) in &file.grid {
        let _ = writeln!(md, "\n## Success rate by {}\n", q.name());
        md.push_str("| value |");
        for &key in &loops {
            let _ = write!(md, " {} |", label(key));
        }
        md.push_str("\n|---|");
        md.push_str(&"---|".repeat(loops.len()));
        md.push('\n');
        for &v in values {
            let _ = write!(md, "| {v} |");
            for &key in &loops {
                let (ok, n) = rate(rows, |r| in_loop(key, r) && r.spec.value(*q) == v);
                let _ = write!(
                    md,
                    " {:.1} % ({ok}/{n}) |",
                    100.0 * ok as f64 / n.max(1) as f64
                );
                per_value.push(serde_json::json!({
                    "quantity": q.name(), "value": v, "controller": key.0.name(),
                    "estimation": key.1.name(), "runs": n, "successes": ok,
                }));
            }
            md.push('\n');
        }
    }
    estimate_section(&mut md, file, rows);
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

/// `summary.md`'s section on the error of the estimate over time: the figure's link
/// (`crate::sweep::estimate_band`) and, per loop on a sensor and noise level, the runs'
/// median and 90 % quantile of the RMS estimate error; nothing when no loop has a sensor.
fn estimate_section(md: &mut String, file: &SweepFile, rows: &[RunOutcome]) {
    let bands = crate::sweep::estimate_band::bands(file, rows);
    if bands.is_empty() {
        return;
    }
    md.push_str(
        "\n## Error of the estimate over time\n\n\
         ![error of the estimate over time](figures/estimate_error.png)\n\n\
         Median and 90 % band over runs at every time: `figures/estimate_error.csv`; each \
         run's series and its RMS: `figures/estimate_error_runs.csv`.\n\n\
         | controller | flies on | noise level | runs | median RMS estimate (mm) | 90 % of runs below (mm) |\n\
         |---|---|---|---|---|---|\n",
    );
    for band in &bands {
        let mut values: Vec<f64> = rows
            .iter()
            .filter(|r| (r.spec.controller, r.spec.estimation) == band.key)
            .filter(|r| r.spec.value(crate::sweep::file::Quantity::NoiseLevel) == band.noise_level)
            .filter_map(|r| {
                r.flown
                    .as_ref()
                    .ok()
                    .and_then(|(m, _)| m.rms_estimate_error)
            })
            .collect();
        values.sort_by(f64::total_cmp);
        let n = values.len();
        let p90 = (n > 0).then(|| values[((0.9 * (n - 1) as f64).ceil() as usize).min(n - 1)]);
        let _ = writeln!(
            md,
            "| {} | {} | {} | {n} | {} | {} |",
            band.key.0.name(),
            band.key.1.name(),
            band.noise_level,
            median(values.clone()).map_or("-".into(), |v| format!("{:.3}", 1e3 * v)),
            p90.map_or("-".into(), |v| format!("{:.3}", 1e3 * v)),
        );
    }
}
