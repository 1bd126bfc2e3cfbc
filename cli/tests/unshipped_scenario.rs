//! Our controllers on a scenario the project does not ship, end to end through the command
//! line as a user would wire them: `quadload plan` (reference.csv and corridor.csv),
//! `quadload ssp --variant ours` (the MPC FMU embeds both), `quadload simulate`; the flight
//! is judged on the plant's flown states with the scenario's exact geometry, for the nominal
//! plant and for a load 10% heavier than the controller's model.

use std::path::Path;
use std::process::Command;

use quadload_physics::taut::STATE_NAMES;
use quadload_physics::State;
use quadload_planner::scenario::Scenario;

const SCENARIO: &str = r#"
name = "pillar"
description = "A pillar from the floor between start and goal: over it, with the load swinging."

[vehicle]
m_Q = 0.5
m_L = 0.08
l = 1.0
J_Q = 2.32e-3
l_Q = 0.2
g = 9.81
link = "cable"

[bodies.quadrotor]
width = 0.5
height = 0.12

[bodies.load]
width = 0.2
height = 0.2

[[obstacles]]
name = "pillar"
vertices = [[1.8, -2.5], [2.3, -2.5], [2.3, 0.2], [1.8, 0.2]]

[start]
y_L = 0.0
z_L = 0.0

[goal]
y_L = 4.0
z_L = 0.3

[bounds]
F_min = 0.0
F_max = 5.7
phi_Q_max = 1.2
dphi_Q_max = 10.0
world = { y = [-1.5, 5.5], z = [-2.5, 3.0] }

[problem]
N = 40
q1 = 1.0
q2 = 0.1
R = 0.01
d_min = 0.05
h_min = 0.005
h_max = 0.2
"#;

fn quadload(args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_quadload"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "quadload {args:?}: {}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The least clearance of each body over every recorded row, and the RMS load error.
fn judge(csv: &Path, scenario: &Scenario) -> ([f64; 3], f64) {
    let text = std::fs::read_to_string(csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| {
        header
            .iter()
            .position(|h| *h == n)
            .unwrap_or_else(|| panic!("{n}"))
    };
    let states: Vec<usize> = STATE_NAMES
        .iter()
        .map(|s| col(&format!("plant.{s}")))
        .collect();
    let (y_ref, z_ref) = (col("controller.y_L_ref"), col("controller.z_L_ref"));
    let rows: Vec<Vec<f64>> = lines
        .filter(|l| !l.is_empty())
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let mut least = [f64::INFINITY; 3];
    let mut sum = 0.0;
    for (k, row) in rows.iter().enumerate() {
        let x = State::from_fn(|i, _| row[states[i]]);
        for (b, c) in scenario.world().body_clearances(&x).iter().enumerate() {
            if let Some(c) = c {
                least[b] = least[b].min(c.distance);
            }
        }
        if let Some(next) = rows.get(k + 1) {
            let e = (x[0] - next[y_ref]).hypot(x[1] - next[z_ref]);
            sum += e * e;
        }
    }
    (least, (sum / (rows.len() - 1) as f64).sqrt())
}

#[test]
fn our_mpc_flies_an_unshipped_scenario_clear_of_its_obstacle_through_ssp_and_simulate() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let scenario_file = dir.join("pillar.toml");
    std::fs::write(&scenario_file, SCENARIO).unwrap();
    let scenario = Scenario::load(&scenario_file).unwrap();
    let plan = dir.join("plan");
    let s = |p: &Path| p.display().to_string();
    quadload(&["plan", &s(&scenario_file), "--out", &s(&plan), "--quiet"]);
    assert!(plan.join("corridor.csv").is_file());
    let plan_json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(plan.join("plan.json")).unwrap()).unwrap();
    let stop = plan_json["final_time"].as_f64().unwrap() + 2.0;
    for (name, plant_m_l) in [("nominal", "0.08"), ("heavy", "0.088")] {
        let ssp = dir.join(name);
        quadload(&[
            "ssp",
            "--controller",
            "mpc",
            "--variant",
            "ours",
            "--reference",
            &s(&plan.join("reference.csv")),
            "--out",
            &s(&ssp),
            "--plant-m-L",
            plant_m_l,
        ]);
        let result = dir.join(format!("{name}.csv"));
        quadload(&[
            "simulate",
            &s(&ssp.join("QuadLoadMpc.ssp")),
            "--gauss-seidel",
            "--step",
            "0.01",
            "--stop-time",
            &format!("{stop}"),
            "--output",
            &s(&result),
            "--quiet",
        ]);
        let (least, rms) = judge(&result, &scenario);
        println!("pillar, {name}: least clearance quadrotor / load / link {least:?}, RMS load error {rms:.5} m");
        assert!(least.iter().all(|c| *c > 0.0), "{name}: {least:?}");
        assert!(rms < 2e-3, "{name}: RMS load error {rms} m");
    }
}
