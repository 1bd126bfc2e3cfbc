//! `quadload plan` with several starts: the same plan whether the starts are solved in one
//! process or two at a time in `quadload plan-worker` processes; plan.json lists every start;
//! a worker that dies costs its start, not the plan.

use std::path::Path;
use std::process::Command;
use std::time::Duration;

use quadload_planner::plan::{plan, PlanOptions};
use quadload_planner::scenario::Scenario;
use quadload_planner::worker::WorkerCommand;

fn scenario_path(name: &str) -> String {
    format!("{}/../scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"))
}

fn run(name: &str, out: &Path, workers: &str) -> String {
    let result = Command::new(env!("CARGO_BIN_EXE_quadload"))
        .arg("plan")
        .arg(scenario_path(name))
        .arg("--out")
        .arg(out)
        .args(["--workers", workers])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&result.stderr).into_owned();
    assert!(result.status.success(), "{err}");
    err
}

#[test]
fn one_process_or_two_workers_give_the_same_plan_and_list_every_start() {
    let dir = tempfile::tempdir().unwrap();
    let (one, two) = (dir.path().join("one"), dir.path().join("two"));
    run("window", &one, "1");
    let progress = run("window", &two, "2");
    let read = |dir: &Path, file: &str| std::fs::read_to_string(dir.join(file)).unwrap();
    assert_eq!(read(&one, "reference.csv"), read(&two, "reference.csv"));
    // One progress line per start.
    assert!(
        progress.contains("start 0 (") && progress.contains("start 1 ("),
        "{progress}"
    );
    let json = |dir: &Path| -> serde_json::Value {
        serde_json::from_str(&read(dir, "plan.json")).unwrap()
    };
    let (a, b) = (json(&one), json(&two));
    assert_eq!(a["workers"], 0);
    assert_eq!(b["workers"], 2);
    assert_eq!(a["objective"], b["objective"]);
    let starts = b["starts"].as_array().unwrap();
    assert!(starts.len() >= 2);
    let chosen: Vec<_> = starts.iter().filter(|s| s["chosen"] == true).collect();
    assert_eq!(chosen.len(), 1);
    assert_eq!(chosen[0]["objective"], b["objective"]);
    for start in starts {
        for field in [
            "index",
            "status",
            "signature",
            "objective",
            "final_time",
            "iterations",
            "solve_seconds",
        ] {
            assert!(!start[field].is_null(), "{field} missing in {start}");
        }
        assert_eq!(start["status"], "SolveSucceeded");
    }
    assert!(b["objective"].as_f64().unwrap() <= 4.50);
}

#[test]
fn a_crashed_worker_is_its_starts_status_and_the_other_start_is_kept() {
    let path = scenario_path("window");
    let text = std::fs::read_to_string(&path).unwrap();
    let scenario = Scenario::from_str(&text, &path).unwrap();
    // A worker that kills itself on start 1 and solves every other start.
    let script = r#"job=$(cat); case "$job" in *'"start":1,'*) kill -9 $$;; esac; printf '%s' "$job" | "$0" plan-worker"#;
    let options = PlanOptions {
        worker: Some(WorkerCommand {
            program: "sh".into(),
            args: vec![
                "-c".into(),
                script.into(),
                env!("CARGO_BIN_EXE_quadload").into(),
            ],
            scenario_text: text,
        }),
        start_timeout: Duration::from_secs(60),
        ..PlanOptions::default()
    };
    let result = plan(&scenario, &options).unwrap();
    let starts = &result.summary.starts;
    assert_eq!(starts[1].status, "Failed", "{starts:?}");
    assert!(
        starts[1]
            .message
            .as_deref()
            .unwrap_or("")
            .contains("without a result"),
        "{starts:?}"
    );
    assert!(starts[0].chosen && starts[0].accepted, "{starts:?}");
    assert_eq!(result.summary.objective, starts[0].objective.unwrap());
}
