//! `quadload demo` on the window scenario: the report's numbers are those recomputed from the
//! written CSVs, and the paper's conclusions hold (tight limits: MPC's RMS load error below
//! LQR's; heavier load: MPC's not above LQR's).

use std::path::{Path, PathBuf};

use quadload_cli::demo::{run, DemoArgs};

/// Reads a CSV written by the master: header and rows of f64.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .filter(|l| !l.is_empty())
        .map(|l| l.split(',').map(|v| v.parse::<f64>().unwrap()).collect())
        .collect();
    (header, rows)
}

/// RMS of the load-position error: row k's plant state against row k+1's reference (the
/// convention documented in `demo`), computed here independently of the library.
fn rms_from_csv(path: &Path) -> f64 {
    let (h, rows) = read_csv(path);
    let col = |n: &str| h.iter().position(|x| x == n).unwrap();
    let (y, z, yr, zr) = (
        col("plant.y_L"),
        col("plant.z_L"),
        col("controller.y_L_ref"),
        col("controller.z_L_ref"),
    );
    let mut sum = 0.0;
    let mut n = 0usize;
    for k in 0..rows.len() - 1 {
        let e = (rows[k][y] - rows[k + 1][yr]).hypot(rows[k][z] - rows[k + 1][zr]);
        sum += e * e;
        n += 1;
    }
    (sum / n as f64).sqrt()
}

#[test]
fn window_demo_report_matches_csvs_and_paper_conclusions() {
    let tmp = tempfile::tempdir().unwrap();
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let report = run(&DemoArgs {
        out: tmp.path().to_path_buf(),
        scenario: Some("window".into()),
        scenarios_dir: root.join("scenarios"),
        lib_dir: None,
        no_gif: true,
        // The starts of the plan solved two at a time in `quadload plan-worker` processes.
        worker_program: Some(PathBuf::from(env!("CARGO_BIN_EXE_quadload"))),
    })
    .expect("demo runs");
    let md = std::fs::read_to_string(tmp.path().join("report.md")).unwrap();
    let html = std::fs::read_to_string(tmp.path().join("report.html")).unwrap();
    assert!(html.contains("data:image/png;base64,"));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("report.json")).unwrap())
            .unwrap();
    let sc = &report.scenarios[0];
    assert_eq!(sc.name, "window");
    assert!(sc.rejected.is_none(), "{:?}", sc.rejected);
    assert_eq!(sc.experiments.len(), 3);
    for f in [
        "fig2_plan.png",
        "fig3_load_tight.png",
        "fig4_thrust_tight.png",
        "fig5_error_heavy.png",
    ] {
        let p = tmp.path().join("window/figures").join(f);
        assert!(
            std::fs::metadata(&p).unwrap().len() > 1000,
            "{}",
            p.display()
        );
    }
    let mut rms = std::collections::HashMap::new();
    let mut ours = Vec::new();
    for (ei, e) in sc.experiments.iter().enumerate() {
        for (ri, r) in e.runs.iter().enumerate() {
            let csv = tmp
                .path()
                .join("window/runs")
                .join(format!("{}_{}_{}.csv", e.name, r.controller, r.variant));
            assert!(tmp
                .path()
                .join("window/runs")
                .join(format!("{}_{}_{}.json", e.name, r.controller, r.variant))
                .exists());
            let recomputed = rms_from_csv(&csv);
            let reported = json["scenarios"][0]["experiments"][ei]["runs"][ri]["metrics"]
                ["rms_load_error"]
                .as_f64()
                .unwrap();
            assert!(
                (recomputed - reported).abs() <= 1e-12 * reported.abs().max(1.0),
                "{} {}: CSV {recomputed} vs report {reported}",
                e.name,
                r.controller
            );
            assert!(
                md.contains(&quadload_cli::demo::report::fmt_m(recomputed)),
                "report.md lacks {} {} RMS {recomputed:.4}",
                e.name,
                r.controller
            );
            rms.insert(
                (
                    e.name.clone(),
                    r.controller.to_string(),
                    r.variant.to_string(),
                ),
                recomputed,
            );
            if r.variant.to_string() == "ours" {
                ours.push((e.name.clone(), r.controller.to_string(), r.metrics.clone()));
            }
        }
    }
    // The paper's conclusions, for the paper's controllers.
    let get = |e: &str, c: &str| rms[&(e.to_string(), c.to_string(), "paper".to_string())];
    assert!(
        get("tight", "mpc") < get("tight", "lqr"),
        "tight limits: MPC {} vs LQR {}",
        get("tight", "mpc"),
        get("tight", "lqr")
    );
    assert!(
        get("heavy", "mpc") <= get("heavy", "lqr"),
        "heavier load: MPC {} vs LQR {}",
        get("heavy", "mpc"),
        get("heavy", "lqr")
    );
    // Ours: the obstacle-aware MPC keeps every body clear of every obstacle at every sample
    // (under the tight limits on the plan made for them), the LQR keeps the load within 1 m
    // under the tight limits, and offset-free tracking holds the heavier load's RMS error to
    // 2 mm (MPC) and 3 mm (LQR, whose own tracking error on the nominal plant is about
    // 1.5 mm).
    assert_eq!(ours.len(), 6);
    let tight = sc.experiments.iter().find(|e| e.name == "tight").unwrap();
    let replan = tight
        .replanned
        .as_ref()
        .expect("the tight limits are planned again");
    assert!(
        replan.final_time >= replan.nominal_final_time,
        "the plan for tighter limits is not faster: {} vs {}",
        replan.final_time,
        replan.nominal_final_time
    );
    for (experiment, controller, m) in &ours {
        assert!(m.completed, "{experiment} {controller} (ours) ended early");
        if controller == "mpc" {
            let clearance = m.clearance_by_body.expect("the window has obstacles");
            assert!(
                clearance.iter().all(|c| *c > 0.0),
                "{experiment} MPC (ours): least clearance quadrotor / load / link {clearance:?}"
            );
        }
        if experiment == "tight" && controller == "lqr" {
            assert!(
                m.max_load_error < 1.0,
                "tight LQR (ours): max load error {}",
                m.max_load_error
            );
        }
        if experiment == "heavy" {
            let bound = if controller == "mpc" { 2e-3 } else { 3e-3 };
            assert!(
                m.rms_load_error <= bound,
                "heavy {controller} (ours): RMS load error {} m",
                m.rms_load_error
            );
        }
    }
}
