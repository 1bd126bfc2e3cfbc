//! `quadload demo` on the three scenarios: the report's numbers are those recomputed from the
//! written CSVs, the paper's conclusions hold for the paper's controllers (tight limits: MPC's
//! RMS load error below LQR's; heavier load: MPC's not above LQR's), and ours meet their
//! targets, judged on the plant's flown states in the run files: the obstacle-aware MPC keeps
//! every body, the link included, clear of every obstacle at every sample; our LQR keeps the
//! load within 1 m under the tight limits; with the heavier load, offset-free tracking holds
//! the RMS load error to 2 mm for both. The paper's progression on the window (the plain
//! quadrotor as a point and as a box, the quadrotor with the load) is judged from its run
//! files too: the box's plan no faster than the point's, the point's centre closer to the
//! obstacles, every flight clear and at the goal.

use std::path::{Path, PathBuf};

use quadload_experiment::demo::{run, DemoOptions};
use quadload_physics::taut::STATE_NAMES;
use quadload_physics::State;
use quadload_planner::scenario::Scenario;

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

/// The least clearance of each body (quadrotor, load, link) over every row's flown state,
/// recomputed from the CSV with the scenario's exact geometry.
fn clearances_from_csv(path: &Path, scenario: &Scenario) -> [f64; 3] {
    let (h, rows) = read_csv(path);
    let columns: Vec<usize> = STATE_NAMES
        .iter()
        .map(|s| h.iter().position(|x| *x == format!("plant.{s}")).unwrap())
        .collect();
    let mut least = [f64::INFINITY; 3];
    for row in &rows {
        let x = State::from_fn(|i, _| row[columns[i]]);
        for (b, c) in scenario.world().body_clearances(&x).iter().enumerate() {
            if let Some(c) = c {
                least[b] = least[b].min(c.distance);
            }
        }
    }
    least
}

#[test]
fn demo_report_matches_csvs_the_papers_conclusions_hold_and_ours_meet_their_targets() {
    let tmp = tempfile::tempdir().unwrap();
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let report = run(
        &DemoOptions {
            out: tmp.path().to_path_buf(),
            scenario: None,
            scenarios_dir: root.join("scenarios"),
            lib_dir: None,
            no_gif: true,
            // The starts of the plan solved two at a time in `quadload plan-worker` processes.
            worker_program: Some(PathBuf::from(env!("CARGO_BIN_EXE_quadload"))),
        },
        &|line: &str| eprintln!("demo: {line}"),
    )
    .expect("demo runs");
    let md = std::fs::read_to_string(tmp.path().join("report.md")).unwrap();
    let html = std::fs::read_to_string(tmp.path().join("report.html")).unwrap();
    assert!(html.contains("data:image/png;base64,"));
    // A run that touches an obstacle is marked in its clearance column, by the table's own
    // header, and that clearance is negative.
    let mut marked = 0;
    let mut column = None;
    for line in md.lines().filter(|l| l.starts_with("| ")) {
        let cells: Vec<&str> = line.trim_matches('|').split(" | ").map(str::trim).collect();
        if cells[0] == "controller" {
            column = cells.iter().position(|c| *c == "min clearance flown (m)");
            continue;
        }
        for (i, cell) in cells.iter().enumerate() {
            if let Some(rest) = cell.strip_prefix("**TOUCHES OBSTACLE** ") {
                assert_eq!(Some(i), column, "{line}");
                let value: f64 = rest.split(' ').next().unwrap().parse().unwrap();
                assert!(value < 0.0, "{line}");
                marked += 1;
            }
        }
    }
    assert!(marked > 0, "the paper's LQR touches in the tight limits");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("report.json")).unwrap())
            .unwrap();
    assert_eq!(report.scenarios.len(), 3);
    progression_holds(&json, tmp.path(), &root);
    for (si, sc) in report.scenarios.iter().enumerate() {
        let name = &sc.name;
        let scenario = Scenario::load(root.join(format!("scenarios/{name}.toml"))).unwrap();
        assert!(sc.rejected.is_none(), "{name}: {:?}", sc.rejected);
        assert_eq!(sc.experiments.len(), 3);
        for f in [
            "fig2_plan.png",
            "fig3_load_tight.png",
            "fig4_thrust_tight.png",
            "fig5_error_heavy.png",
            "fig3_load_tight_ours.png",
            "fig5_error_heavy_ours.png",
            "fig6_estimate_nominal.png",
            "fig6_estimate_tight.png",
            "fig6_estimate_heavy.png",
            "fig6_estimate_nominal_ours.png",
            "fig6_estimate_tight_ours.png",
            "fig6_estimate_heavy_ours.png",
        ] {
            let p = tmp.path().join(name).join("figures").join(f);
            assert!(
                std::fs::metadata(&p).unwrap().len() > 1000,
                "{}",
                p.display()
            );
        }
        let tight = sc.experiments.iter().find(|e| e.name == "tight").unwrap();
        let replan = tight
            .replanned
            .as_ref()
            .expect("the tight limits are planned again");
        assert!(
            replan.final_time >= replan.nominal_final_time - 1e-9,
            "{name}: the plan for tighter limits is faster: {} vs {}",
            replan.final_time,
            replan.nominal_final_time
        );
        let mut rms = std::collections::HashMap::new();
        for (ei, e) in sc.experiments.iter().enumerate() {
            for (ri, r) in e.runs.iter().enumerate() {
                let run_name = format!("{}_{}_{}", e.name, r.controller, r.variant);
                let runs = tmp.path().join(name).join("runs");
                let csv = runs.join(format!("{run_name}.csv"));
                assert!(runs.join(format!("{run_name}.json")).exists());
                let recomputed = rms_from_csv(&csv);
                let reported = json["scenarios"][si]["experiments"][ei]["runs"][ri]["metrics"]
                    ["rms_load_error"]
                    .as_f64()
                    .unwrap();
                assert!(
                    (recomputed - reported).abs() <= 1e-12 * reported.abs().max(1.0),
                    "{name} {run_name}: CSV {recomputed} vs report {reported}"
                );
                assert!(
                    md.contains(&quadload_experiment::demo::report::fmt_m(recomputed)),
                    "report.md lacks {name} {run_name} RMS {recomputed:.4}"
                );
                rms.insert(
                    (
                        e.name.clone(),
                        r.controller.to_string(),
                        r.variant.to_string(),
                    ),
                    recomputed,
                );
                if r.variant.to_string() != "ours" {
                    continue;
                }
                let m = &r.metrics;
                assert!(m.completed, "{name} {run_name} ended early");
                if r.controller.to_string() == "mpc" {
                    let least = clearances_from_csv(&csv, &scenario);
                    assert!(
                        least.iter().all(|c| *c > 0.0),
                        "{name} {run_name}: least clearance quadrotor / load / link {least:?}"
                    );
                }
                if e.name == "tight" && r.controller.to_string() == "lqr" {
                    assert!(
                        m.max_load_error < 1.0,
                        "{name} {run_name}: max load error {}",
                        m.max_load_error
                    );
                }
                if e.name == "heavy" {
                    assert!(
                        recomputed <= 2e-3,
                        "{name} {run_name}: RMS load error {recomputed} m"
                    );
                }
            }
        }
        // The paper's conclusions, for the paper's controllers.
        let get = |e: &str, c: &str| rms[&(e.to_string(), c.to_string(), "paper".to_string())];
        assert!(
            get("tight", "mpc") < get("tight", "lqr"),
            "{name}, tight limits: MPC {} vs LQR {}",
            get("tight", "mpc"),
            get("tight", "lqr")
        );
        assert!(
            get("heavy", "mpc") <= get("heavy", "lqr"),
            "{name}, heavier load: MPC {} vs LQR {}",
            get("heavy", "mpc"),
            get("heavy", "lqr")
        );
    }
}

/// The progression's rows in report.json against the scenario files and the run CSVs.
fn progression_holds(json: &serde_json::Value, out: &Path, root: &Path) {
    use quadload_planner::geometry::point_distance;
    use quadload_planner::scenario::AnyScenario;
    let stages = json["progression"]["stages"]
        .as_array()
        .expect("report.json has the progression's stages");
    let names: Vec<&str> = stages
        .iter()
        .map(|s| s["stage"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["point", "box", "with load"]);
    let num = |v: &serde_json::Value, key: &str| {
        v[key].as_f64().unwrap_or_else(|| panic!("{key} in {v}"))
    };
    for (stage, file) in stages.iter().zip([
        "quadrotor/window_point.toml",
        "quadrotor/window_box.toml",
        "window.toml",
    ]) {
        let name = stage["stage"].as_str().unwrap();
        assert!(stage["rejected"].is_null(), "{name}: {}", stage["rejected"]);
        let scenario = AnyScenario::load(root.join("scenarios").join(file)).unwrap();
        let (obstacles, d_min, centre_columns) = match &scenario {
            AnyScenario::Quadrotor(s) => (&s.obstacles, s.problem.d_min, ["plant.y", "plant.z"]),
            AnyScenario::Load(s) => (&s.obstacles, s.problem.d_min, ["plant.y_Q", "plant.z_Q"]),
        };
        // The planner keeps d_min at knots and d_min / 2 between them, by exact geometry.
        assert!(
            num(stage, "plan_clearance") >= d_min / 2.0,
            "{name}: {stage}"
        );
        let flights = stage["flights"].as_array().unwrap();
        assert_eq!(flights.len(), 2, "{name}: LQR and MPC");
        for flight in flights {
            let run = format!("{name} {}", flight["controller"]);
            assert_eq!(flight["completed"], true, "{run}");
            // Recomputed from the run: the quadrotor's centre against every obstacle.
            let (h, rows) = read_csv(Path::new(flight["csv"].as_str().unwrap()));
            assert!(Path::new(flight["csv"].as_str().unwrap()).starts_with(out));
            let col = |n: &str| h.iter().position(|x| x == n).unwrap();
            let (y, z) = (col(centre_columns[0]), col(centre_columns[1]));
            let least = rows
                .iter()
                .flat_map(|r| {
                    obstacles
                        .iter()
                        .map(move |o| point_distance([r[y], r[z]], &o.polygon))
                })
                .fold(f64::INFINITY, f64::min);
            let reported = num(flight, "least_centre_clearance");
            assert!(
                (least - reported).abs() <= 1e-12,
                "{run}: CSV {least} vs report {reported}"
            );
            assert!(
                num(flight, "least_clearance") > 0.0,
                "{run}: touches an obstacle"
            );
            assert!(
                num(flight, "final_position_error") < 1e-3,
                "{run}: {flight}"
            );
        }
    }
    let (point, boxed, load) = (&stages[0], &stages[1], &stages[2]);
    assert!(
        num(boxed, "final_time") >= num(point, "final_time") - 1e-6,
        "the box plan is faster than the point's: {} vs {}",
        num(boxed, "final_time"),
        num(point, "final_time")
    );
    assert!(
        num(point, "plan_centre_clearance") < num(boxed, "plan_centre_clearance"),
        "the point's centre passes no closer than the box's: {} vs {}",
        num(point, "plan_centre_clearance"),
        num(boxed, "plan_centre_clearance")
    );
    // The last stage is the window scenario's plan, made again by the same pipeline.
    let window = json["scenarios"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["name"] == "window")
        .unwrap();
    assert!((num(load, "final_time") - num(&window["plan"], "final_time")).abs() <= 1e-9);
    let figure = out.join(json["progression"]["figure"].as_str().unwrap());
    assert!(
        std::fs::metadata(&figure).unwrap().len() > 1000,
        "{}",
        figure.display()
    );
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("## The paper's progression"));
}
