//! A flight's companions found as the module documentation of `files` says (the demo's
//! layout, a scenario found by its hash and not by its name), the refusals, and the page:
//! its data decodes to the flight's numbers and nothing in it can break out of its script.

use std::path::{Path, PathBuf};

use base64::Engine as _;
use quadload_physics::{taut, Params};
use quadload_planner::scenario::{fnv1a64, Scenario};
use quadload_reference::Reference;
use quadload_viewer::files::{read_flight, FlightFiles};
use quadload_viewer::page::{render, Page};
use quadload_viewer::ViewerError;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The demo's layout in `root`: `scenarios/` (the window under another file name, and a
/// decoy named `window.toml` that is not what was planned), `out/window/plan/{reference,
/// corridor}.csv, plan.json` and `out/window/runs/nominal_lqr_ours.{csv,json}`.
fn demo_layout(root: &Path) -> PathBuf {
    let scenarios = root.join("scenarios");
    std::fs::create_dir_all(scenarios.join("nested")).unwrap();
    let text = std::fs::read_to_string(repo().join("scenarios/window.toml")).unwrap();
    std::fs::write(scenarios.join("nested/planned_one.toml"), &text).unwrap();
    std::fs::write(
        scenarios.join("window.toml"),
        text.replace("[[obstacles]]", "# decoy\n[[obstacles]]"),
    )
    .unwrap();
    let plan = root.join("out/window/plan");
    let runs = root.join("out/window/runs");
    std::fs::create_dir_all(&plan).unwrap();
    std::fs::create_dir_all(&runs).unwrap();
    for f in ["reference.csv", "corridor.csv"] {
        std::fs::copy(repo().join("fuzz/fixtures").join(f), plan.join(f)).unwrap();
    }
    std::fs::write(
        plan.join("plan.json"),
        format!(
            "{{\"scenario\": \"window\", \"scenario_hash\": \"{}\"}}",
            fnv1a64(text.as_bytes())
        ),
    )
    .unwrap();
    let scenario = Scenario::from_str(&text, "window.toml").unwrap();
    let reference = Reference::load(&plan.join("reference.csv")).unwrap();
    let mut csv = String::from("time,plant.y_L,plant.z_L,plant.phi_L,plant.phi_Q,plant.dy_L,plant.dz_L,plant.dphi_L,plant.dphi_Q,plant.y_Q,plant.z_Q,plant.T,plant.cable_slack,controller.F1,controller.F2\n");
    for k in 0..30 {
        let t = reference.start_time() + 0.01 * k as f64;
        let x = reference.at(&scenario.params, t).0;
        let q = taut::quad_position(&Params::default(), &x);
        let cells: Vec<String> = x.iter().map(|v| v.to_string()).collect();
        csv.push_str(&format!(
            "{t},{},{},{},0.7,0,3,3\n",
            cells.join(","),
            q[0],
            q[1]
        ));
    }
    let result = runs.join("nominal_lqr_ours.csv");
    std::fs::write(&result, csv).unwrap();
    std::fs::write(
        result.with_extension("json"),
        r#"{"scenario": "window", "experiment": "nominal", "controller": "lqr", "variant": "ours", "F_min": 0.5, "F_max": 4.25,
            "reference": "/nowhere/window/plan/reference.csv"}"#,
    )
    .unwrap();
    result
}

#[test]
fn companions_are_found_from_the_run_record_and_the_planned_hash() {
    let dir = tempfile::tempdir().unwrap();
    let result = demo_layout(dir.path());
    let files = FlightFiles {
        result: result.clone(),
        scenarios_dir: dir.path().join("scenarios"),
        ..Default::default()
    };
    let opened = read_flight(&files).unwrap();
    assert!(opened.warnings.is_empty(), "{:?}", opened.warnings);
    // The record's path does not exist: the same plan folder beside the runs.
    assert!(opened
        .sources
        .reference
        .ends_with("runs/../plan/reference.csv"));
    assert!(opened
        .sources
        .corridor
        .as_ref()
        .unwrap()
        .ends_with("corridor.csv"));
    // By the hash, not by the name: the decoy window.toml is not what was planned.
    assert!(opened.sources.scenario.ends_with("nested/planned_one.toml"));
    let f = &opened.flight;
    assert_eq!(f.title, "window: nominal, lqr (ours)");
    assert_eq!(f.id, "nominal_lqr_ours");
    let thrusts = f.panels.iter().find(|p| p.id == "thrusts").unwrap();
    let limits: Vec<f64> = thrusts.limits.iter().map(|l| l.value).collect();
    assert_eq!(limits, [0.5, 4.25]);
    assert!(f.corridor.is_some());

    // Given a scenario that is not the planned one: viewed, with a warning naming both.
    let decoy = dir.path().join("scenarios/window.toml");
    let opened = read_flight(&FlightFiles {
        scenario: Some(decoy.clone()),
        ..files.clone()
    })
    .unwrap();
    assert_eq!(opened.warnings.len(), 1);
    assert!(opened.warnings[0].contains(&decoy.display().to_string()));
    assert!(opened.warnings[0].contains("plan.json"));

    // No plan.json, no run record: the scenario must be given.
    std::fs::remove_file(result.parent().unwrap().join("../plan/plan.json")).unwrap();
    std::fs::remove_file(result.with_extension("json")).unwrap();
    let e = read_flight(&files).unwrap_err();
    assert!(matches!(
        e,
        ViewerError::MissingCompanion {
            what: "scenario",
            ..
        }
    ));
    assert!(e.to_string().contains("--scenario"), "{e}");
    // Without the run record the limits are the scenario's bounds, and the page says so.
    let opened = read_flight(&FlightFiles {
        scenario: Some(decoy),
        ..files.clone()
    })
    .unwrap();
    assert!(opened
        .flight
        .facts
        .iter()
        .any(|f| f.label == "rotor limits from"));
}

#[test]
fn missing_and_bad_companions_are_refused_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let result = demo_layout(dir.path());
    let files = FlightFiles {
        result: result.clone(),
        scenarios_dir: dir.path().join("scenarios"),
        ..Default::default()
    };
    std::fs::write(result.with_extension("json"), r#"{"F_min": "low"}"#).unwrap();
    let e = read_flight(&files).unwrap_err().to_string();
    assert!(
        e.contains("nominal_lqr_ours.json") && e.contains("F_min"),
        "{e}"
    );
    std::fs::write(result.with_extension("json"), "{").unwrap();
    let e = read_flight(&files).unwrap_err().to_string();
    assert!(
        e.contains("nominal_lqr_ours.json") && e.contains("JSON"),
        "{e}"
    );
    std::fs::remove_file(result.with_extension("json")).unwrap();
    std::fs::remove_dir_all(result.parent().unwrap().join("../plan")).unwrap();
    let e = read_flight(&files).unwrap_err().to_string();
    assert!(
        e.contains("nominal_lqr_ours.csv") && e.contains("reference") && e.contains("--reference"),
        "{e}"
    );
    let e = read_flight(&FlightFiles {
        result: dir.path().to_path_buf(),
        ..files.clone()
    })
    .unwrap_err()
    .to_string();
    assert!(e.contains("a folder"), "{e}");
    // A corridor of another scenario (its bodies' boxes differ) is refused, naming it.
    let dir = tempfile::tempdir().unwrap();
    let result = demo_layout(dir.path());
    let corridor = result.parent().unwrap().join("../plan/corridor.csv");
    let text = std::fs::read_to_string(&corridor).unwrap();
    let load_row = text.lines().find(|l| l.starts_with("load,")).unwrap();
    std::fs::write(
        &corridor,
        text.replace(
            load_row,
            "load,3.0e-1,1.00000000000000006e-1,1.00000000000000006e-1,1.00000000000000006e-1",
        ),
    )
    .unwrap();
    let e = read_flight(&FlightFiles {
        result,
        scenarios_dir: dir.path().join("scenarios"),
        ..Default::default()
    })
    .unwrap_err()
    .to_string();
    assert!(e.contains("corridor.csv") && e.contains("body load"), "{e}");
}

fn decode_f32(text: &str) -> Vec<f32> {
    base64::engine::general_purpose::STANDARD
        .decode(text)
        .unwrap()
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

fn decode_f64(text: &str) -> Vec<f64> {
    base64::engine::general_purpose::STANDARD
        .decode(text)
        .unwrap()
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

/// The text of each `<script type="application/json" class="quadload-flight">`.
fn flight_scripts(html: &str) -> Vec<serde_json::Value> {
    let open = "class=\"quadload-flight\"";
    html.match_indices(open)
        .map(|(i, _)| {
            let start = i + html[i..].find('>').unwrap() + 1;
            let end = start + html[start..].find("</script>").unwrap();
            serde_json::from_str(&html[start..end]).unwrap()
        })
        .collect()
}

#[test]
fn the_page_holds_each_flight_s_numbers_and_no_markup_from_the_data() {
    let dir = tempfile::tempdir().unwrap();
    let result = demo_layout(dir.path());
    let mut flight = read_flight(&FlightFiles {
        result,
        scenarios_dir: dir.path().join("scenarios"),
        ..Default::default()
    })
    .unwrap()
    .flight;
    flight.title = "</script><script>alert(1)</script> & {{FLIGHTS}}".into();
    flight.world.obstacles[0].name = "</script>".into();
    let mut second = flight.clone();
    second.id = "second".into();
    let page = Page {
        title: "two <flights>".into(),
        flights: vec![flight.clone(), second],
    };
    let html = render(&page).unwrap();
    // Two flight scripts, the page index, the viewer's script: nothing else closes a script.
    assert_eq!(html.matches("</script>").count(), 4);
    assert!(html.contains("<title>two &lt;flights&gt;</title>"));
    assert!(!html.contains("<script>alert"));
    assert!(
        !html.contains("http://") && !html.contains("https://"),
        "nothing fetched"
    );
    let scripts = flight_scripts(&html);
    assert_eq!(scripts.len(), 2);
    let json = &scripts[0];
    assert_eq!(json["title"], flight.title.as_str());
    assert_eq!(decode_f64(json["time"].as_str().unwrap()), flight.time);
    let flown = decode_f32(json["bodies"][1]["flown"].as_str().unwrap());
    assert_eq!(flown.len(), 8 * flight.frames());
    for (k, quad) in flight.bodies[1].flown.iter().enumerate() {
        for (i, p) in quad.iter().enumerate() {
            for (j, v) in p.iter().enumerate() {
                assert_eq!(flown[8 * k + 2 * i + j], *v as f32);
            }
        }
    }
    let values = decode_f32(json["panels"][1]["series"][0]["values"].as_str().unwrap());
    let expected: Vec<f32> = flight.panels[1].series[0]
        .values
        .iter()
        .map(|v| *v as f32)
        .collect();
    assert_eq!(values, expected);
    // Each event names the frame a click shows: the last at or before its start.
    for (e, j) in flight.events.iter().zip(json["events"].as_array().unwrap()) {
        let k = j["frame"].as_u64().unwrap() as usize;
        assert!(flight.time[k] <= e.start && flight.time.get(k + 1).is_none_or(|t| *t > e.start));
    }
}

#[test]
fn inconsistent_flights_are_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let result = demo_layout(dir.path());
    let flight = read_flight(&FlightFiles {
        result,
        scenarios_dir: dir.path().join("scenarios"),
        ..Default::default()
    })
    .unwrap()
    .flight;
    let refused = |f: quadload_viewer::Flight, what: &str| {
        let out = dir.path().join("page.html");
        let e = quadload_viewer::page::write(
            &Page {
                title: "t".into(),
                flights: vec![f],
            },
            &out,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains(what), "{e}");
        assert!(!out.exists());
    };
    let mut f = flight.clone();
    f.bodies[0].flown.pop();
    refused(f, "body quadrotor");
    let mut f = flight.clone();
    f.panels[0].series[0].values.push(1.0);
    refused(f, "panel tracking");
    let mut f = flight.clone();
    f.id = "a b".into();
    refused(f, "expected letters");
    let mut f = flight.clone();
    f.events[0].end = f.time[f.frames() - 1] + 1.0;
    refused(f, "is not an interval within");
    let mut f = flight.clone();
    f.time.swap(0, 1);
    refused(f, "is before");
    let mut f = flight.clone();
    f.panels[0].range = Some([1.0, 1.0]);
    refused(f, "range");
    let twice = Page {
        title: "t".into(),
        flights: vec![flight.clone(), flight],
    };
    assert!(render(&twice)
        .unwrap_err()
        .to_string()
        .contains("two flights"));
}
