//! `report.md` and `report.html` (figures embedded as base64 data URIs).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use base64::Engine as _;

use super::progression::Progression;
use super::{RunResult, ScenarioResult};
use crate::closed_loop::Controller;
use crate::error::ExperimentError;

/// Format of a length in the report (the test compares against this).
pub fn fmt_m(x: f64) -> String {
    format!("{x:.4}")
}

fn opt(x: Option<f64>, scale: f64, digits: usize) -> String {
    x.map(|v| format!("{:.*}", digits, v * scale))
        .unwrap_or_else(|| "-".into())
}

fn touches(r: &RunResult) -> bool {
    r.metrics.min_clearance.is_some_and(|c| c <= 0.0)
}

fn clearance_text(r: &RunResult) -> String {
    match (&r.metrics.min_clearance, &r.metrics.min_clearance_body) {
        (Some(c), Some(b)) => format!(
            "{} ({b} / {}, t = {:.2} s)",
            fmt_m(*c),
            r.metrics.min_clearance_obstacle.as_deref().unwrap_or("?"),
            r.metrics.min_clearance_time.unwrap_or(0.0)
        ),
        _ => "- (no obstacles)".into(),
    }
}

/// The column a run that touches an obstacle is marked in ([`HEADER`]'s, by name: a column
/// added before it must not move the mark onto another figure).
const CLEARANCE_HEADER: &str = "min clearance flown (m)";

const HEADER: [&str; 10] = [
    "controller",
    "RMS load error (m)",
    "RMS estimate error (m)",
    "max load error (m)",
    "time at input limit (s)",
    CLEARANCE_HEADER,
    "least clearance quadrotor / load / link (m)",
    "slack-cable time (s)",
    "MPC QP median (ms)",
    "MPC QP max (ms)",
];

fn cells(r: &RunResult) -> Vec<String> {
    let m = &r.metrics;
    vec![
        format!(
            "{} ({}){}",
            r.controller.name().to_uppercase(),
            r.variant,
            if m.completed { "" } else { " (ended early)" }
        ),
        fmt_m(m.rms_load_error),
        m.rms_estimate_error.map_or_else(|| "-".into(), fmt_m),
        fmt_m(m.max_load_error),
        format!("{:.2}", m.time_at_limit),
        clearance_text(r),
        m.clearance_by_body
            .map(|c| c.map(fmt_m).join(" / "))
            .unwrap_or_else(|| "-".into()),
        format!("{:.2}", m.slack_time),
        opt(m.qp_solve_median, 1e3, 3),
        opt(m.qp_solve_max, 1e3, 3),
    ]
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The figure at `rel` (under `out`) in Markdown and in HTML (embedded as a data URI).
fn figure(md: &mut String, html: &mut String, out: &Path, title: &str, rel: &Path) {
    let rel_s = rel.display().to_string();
    let _ = writeln!(md, "![{title}]({rel_s})\n");
    let mime = if rel_s.ends_with(".gif") {
        "image/gif"
    } else {
        "image/png"
    };
    let src = match std::fs::read(out.join(rel)) {
        Ok(bytes) => format!(
            "data:{mime};base64,{}",
            base64::engine::general_purpose::STANDARD.encode(bytes)
        ),
        Err(_) => rel_s.clone(),
    };
    let _ = writeln!(
        html,
        "<figure><img src=\"{src}\" alt=\"{}\"><figcaption>{}</figcaption></figure>",
        esc(title),
        esc(title)
    );
}

const PROGRESSION_HEADER: [&str; 8] = [
    "stage",
    "vehicle (scenario)",
    "plan",
    "final time (s)",
    "iterations",
    "least clearance planned: bodies / quadrotor centre (m)",
    "LQR (ours) flown: final error / least clearance bodies / centre (m)",
    "MPC (ours) flown: final error / least clearance bodies / centre (m)",
];

fn progression_cells(stage: &super::progression::Stage) -> Vec<String> {
    let flight = |controller| {
        stage
            .flights
            .iter()
            .find(|f| f.controller == controller)
            .map(|f| {
                format!(
                    "{:.1e} / {} / {}{}",
                    f.final_position_error,
                    f.least_clearance.map_or("-".into(), fmt_m),
                    f.least_centre_clearance.map_or("-".into(), fmt_m),
                    if f.completed { "" } else { " (ended early)" }
                )
            })
            .unwrap_or_else(|| "-".into())
    };
    vec![
        stage.stage.clone(),
        format!("{} ({})", stage.vehicle, stage.scenario),
        stage.rejected.as_deref().map_or(stage.status.clone(), |w| {
            format!("{}: REJECTED: {w}", stage.status)
        }),
        format!("{:.3}", stage.final_time),
        stage.iterations.to_string(),
        format!(
            "{} / {}",
            stage.plan_clearance.map_or("-".into(), fmt_m),
            stage.plan_centre_clearance.map_or("-".into(), fmt_m)
        ),
        flight(Controller::Lqr),
        flight(Controller::Mpc),
    ]
}

/// The progression's section.
fn progression_section(md: &mut String, html: &mut String, out: &Path, progression: &Progression) {
    let title = "The paper's progression: point, box, with load";
    let intro =
        "The paper first tried its planner and trackers on the plain quadrotor as a point, \
                 then as a box, and only then added the load. Each stage below is planned (OBCA \
                 with IPOPT, verified by exact geometry at and between knots), packaged (the \
                 vehicle's plant FMU with its LQR or MPC FMU, the plan embedded) and flown under \
                 the project's master by one generic pipeline. The plain quadrotor flies a window \
                 narrowed to 0.4 m (the load vehicle's 0.9 m window is no obstacle for it); the \
                 last row is the window scenario above, planned again by the same pipeline. \
                 Final error: the tracked point (the quadrotor's centre; the load for the load \
                 vehicle) from the goal at the end of the flight. Clearances: the least signed \
                 distance of any body to any obstacle, of the plan (exact geometry at and between \
                 knots) and of every sample of the plant's flown states; and the least distance \
                 of the quadrotor's centre to an obstacle: a point keeps d_min with its centre, \
                 a box with its corners, so the point's plan passes closer and no slower.";
    let _ = writeln!(md, "## {title}\n\n{intro}\n");
    let _ = writeln!(html, "<h2>{}</h2>\n<p>{}</p>", esc(title), esc(intro));
    let header = &PROGRESSION_HEADER;
    let _ = writeln!(md, "| {} |", header.join(" | "));
    let _ = writeln!(md, "|{}", "---|".repeat(header.len()));
    let _ = writeln!(
        html,
        "<table><tr>{}</tr>",
        header
            .iter()
            .map(|h| format!("<th>{}</th>", esc(h)))
            .collect::<String>()
    );
    for stage in &progression.stages {
        let cells = progression_cells(stage);
        let _ = writeln!(md, "| {} |", cells.join(" | "));
        let _ = writeln!(
            html,
            "<tr>{}</tr>",
            cells
                .iter()
                .map(|c| format!("<td>{}</td>", esc(c)))
                .collect::<String>()
        );
    }
    let _ = writeln!(md);
    let _ = writeln!(html, "</table>");
    figure(
        md,
        html,
        out,
        "The progression: planned and flown paths of the quadrotor's centre with each stage's obstacles",
        &progression.figure,
    );
}

/// Writes `out/report.md` and `out/report.html`.
pub fn write(
    out: &Path,
    scenarios: &[ScenarioResult],
    progression: Option<&Progression>,
) -> Result<(PathBuf, PathBuf), ExperimentError> {
    let mut md = String::from("# quadload demo: the paper's experiments\n\n");
    let mut html = String::from(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>quadload demo</title>\n<style>\
         body{font-family:sans-serif;max-width:1100px;margin:auto}\
         table{border-collapse:collapse;margin:8px 0}td,th{border:1px solid #999;padding:3px 8px;text-align:right}\
         th{background:#eee}td:first-child{text-align:left}.touch{color:#fff;background:#c00;font-weight:bold}\
         img{max-width:100%;border:1px solid #ccc}</style></head><body>\n<h1>quadload demo: the paper's experiments</h1>\n",
    );
    let intro = "Closed loop under the project's master: plant -> sensor -> estimator -> \
                 controller -> plant, Gauss-Seidel (sensor, estimator, controller, plant: no delay), \
                 10 ms communication step, from the reference's start to its final time + 2 s. The \
                 demo's sensor is noise-free (its defaults); the estimate error is the estimator's \
                 load position against the plant's at the same instant (RMS; Fig. 6 draws it over time \
                 beside the load's tracking error). Load error: \
                 the plant's load position against the controller's y_L_ref, z_L_ref at the same \
                 instant. Time at an input limit: either rotor within 1e-6 N of F_min or F_max. \
                 Clearance: the smallest signed distance between a body (the quadrotor box, the \
                 load box, the link) and an obstacle over every sample of the plant's flown states \
                 (the quadrotor placed at the link's length from the load), never of the reference. \
                 The paper's controllers (per-rotor clipping, no force estimate, the LQR's \
                 per-point gains) fly beside ours (the moment first, offset-free tracking of a \
                 force on the load, the LQR's time-varying gains).";
    let _ = writeln!(md, "{intro}\n");
    let _ = writeln!(html, "<p>{}</p>", esc(intro));
    for scenario in scenarios {
        let summary = &scenario.plan;
        let _ = writeln!(
            md,
            "## {} ({})\n\nPlanner: status **{}**, {} iterations, IPOPT solve {:.3} s, final time {:.3} s, objective {:.6}.{}\n",
            scenario.name,
            if scenario.rigid_rod { "rigid rod" } else { "cable" },
            summary.status,
            summary.iterations,
            summary.solve_seconds,
            summary.final_time,
            summary.objective,
            scenario.rejected
                .as_deref()
                .map(|w| format!(" **Plan rejected: {w}; no flights.**"))
                .unwrap_or_default()
        );
        let _ = writeln!(
            html,
            "<h2>{} ({})</h2>\n<p>Planner: status <b>{}</b>, {} iterations, IPOPT solve {:.3} s, final time {:.3} s, objective {:.6}.{}</p>",
            esc(&scenario.name),
            if scenario.rigid_rod { "rigid rod" } else { "cable" },
            esc(&summary.status),
            summary.iterations,
            summary.solve_seconds,
            summary.final_time,
            summary.objective,
            scenario.rejected
                .as_deref()
                .map(|w| format!(" <span class=\"touch\">Plan rejected: {}; no flights.</span>", esc(w)))
                .unwrap_or_default()
        );
        if let Some((page, bytes)) = &scenario.viewer {
            let flights: usize = scenario.experiments.iter().map(|e| e.runs.len()).sum();
            let link = page.display().to_string();
            let text = format!(
                "one self-contained page ({:.1} MB, no network): play, pause and scrub the bodies, the cable and the reference's ghost, with the plots of tracking error, clearance per body, tension and thrusts following the time; the closest approach and every slack interval one click away",
                *bytes as f64 / 1e6
            );
            let _ = writeln!(
                md,
                "**Interactive viewer of its {flights} flights:** [{link}]({link}), {text}.\n"
            );
            let _ = writeln!(
                html,
                "<p><b>Interactive viewer of its {flights} flights:</b> <a href=\"{}\">{}</a>, {}.</p>",
                esc(&link),
                esc(&link),
                esc(&text)
            );
        }
        for experiment in &scenario.experiments {
            let _ = writeln!(
                md,
                "### {}: {}\n\nF in [{:.2}, {:.2}] N; plant m_L = {:.3} kg, controllers' model m_L = {:.3} kg.\n",
                experiment.name, experiment.title, experiment.f_min, experiment.f_max, experiment.plant_m_l, experiment.model_m_l
            );
            if let Some(replan) = &experiment.replanned {
                let text = format!(
                    "Ours flies the plan made again for F_max = {:.2} N ({}): final time {:.3} s against the nominal plan's {:.3} s; the safer plan costs {:+.3} s.",
                    replan.f_max,
                    replan.status,
                    replan.final_time,
                    replan.nominal_final_time,
                    replan.final_time - replan.nominal_final_time
                );
                let _ = writeln!(md, "{text}\n");
                let _ = writeln!(html, "<p>{}</p>", esc(&text));
            } else if experiment.name == "tight" {
                let text = "Planning again for the tight limits gave no accepted plan: ours flies the nominal plan.";
                let _ = writeln!(md, "{text}\n");
                let _ = writeln!(html, "<p>{}</p>", esc(text));
            }
            let _ = writeln!(md, "| {} |", HEADER.join(" | "));
            let _ = writeln!(md, "|{}", "---|".repeat(HEADER.len()));
            let _ = writeln!(
                html,
                "<h3>{}: {}</h3>\n<p>F in [{:.2}, {:.2}] N; plant m_L = {:.3} kg, controllers' model m_L = {:.3} kg.</p>\n<table><tr>{}</tr>",
                esc(&experiment.name),
                esc(&experiment.title),
                experiment.f_min,
                experiment.f_max,
                experiment.plant_m_l,
                experiment.model_m_l,
                HEADER.iter().map(|h| format!("<th>{}</th>", esc(h))).collect::<String>()
            );
            for run in &experiment.runs {
                let mut md_cells = cells(run);
                let mut html_cells: Vec<String> = md_cells
                    .iter()
                    .map(|x| format!("<td>{}</td>", esc(x)))
                    .collect();
                if let Some(column) = HEADER
                    .iter()
                    .position(|h| *h == CLEARANCE_HEADER)
                    .filter(|_| touches(run))
                {
                    md_cells[column] = format!("**TOUCHES OBSTACLE** {}", md_cells[column]);
                    html_cells[column] = format!(
                        "<td class=\"touch\">TOUCHES OBSTACLE {}</td>",
                        esc(&clearance_text(run))
                    );
                }
                let _ = writeln!(md, "| {} |", md_cells.join(" | "));
                let _ = writeln!(html, "<tr>{}</tr>", html_cells.concat());
            }
            let _ = writeln!(md);
            let _ = writeln!(html, "</table>");
        }
        for (title, rel) in &scenario.figures {
            figure(&mut md, &mut html, out, title, rel);
        }
    }
    if let Some(progression) = progression {
        progression_section(&mut md, &mut html, out, progression);
    }
    let _ = writeln!(html, "</body></html>");
    let md_path = out.join("report.md");
    let html_path = out.join("report.html");
    std::fs::write(&md_path, md).map_err(|e| ExperimentError::io(&md_path, e))?;
    std::fs::write(&html_path, html).map_err(|e| ExperimentError::io(&html_path, e))?;
    Ok((md_path, html_path))
}
