//! `quadload plan`: a planned reference, and every kind of bad input refused with a message
//! that names the file and the field, a non-zero exit, and no reference.csv.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn scenario_text(name: &str) -> String {
    std::fs::read_to_string(format!(
        "{}/../scenarios/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

fn plan(file: &Path, out: &Path, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_quadload"))
        .arg("plan")
        .arg(file)
        .arg("--out")
        .arg(out)
        .arg("--quiet")
        .args(extra)
        .output()
        .unwrap()
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Runs a scenario that must be refused; returns stderr.
fn refused(text: &str, extra: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let file = write(dir.path(), "bad.toml", text);
    let out = dir.path().join("out");
    let result = plan(&file, &out, extra);
    let err = String::from_utf8_lossy(&result.stderr).into_owned();
    assert!(!result.status.success(), "accepted: {err}");
    assert!(
        !out.join("reference.csv").exists() && !out.join("corridor.csv").exists(),
        "a refused plan left reference.csv or corridor.csv"
    );
    assert!(
        err.contains("bad.toml"),
        "the message does not name the file: {err}"
    );
    err
}

#[test]
fn the_triangles_scenario_plans_into_a_reference_table() {
    let dir = tempfile::tempdir().unwrap();
    let file = write(dir.path(), "triangles.toml", &scenario_text("triangles"));
    let out = dir.path().join("out");
    let result = plan(&file, &out, &[]);
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    let csv = std::fs::read_to_string(out.join("reference.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("time,y_L,z_L,phi_L,phi_Q,dy_L,dz_L,dphi_L,dphi_Q,F1,F2,T")
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    assert!(
        rows.len() > 10
            && rows
                .iter()
                .all(|r| r.len() == 12 && r.iter().all(|v| v.is_finite()))
    );
    assert!(
        rows.windows(2).all(|w| w[1][0] > w[0][0]),
        "time must increase"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("plan.json")).unwrap()).unwrap();
    assert_eq!(json["status"], "SolveSucceeded");
    assert!(json["scenario_hash"].as_str().unwrap().len() == 16);
    let table = std::fs::read_to_string(out.join("reference.txt")).unwrap();
    assert!(table.starts_with("#1\n"));
    assert!(table.contains(&format!("double reference({}, 12)", rows.len())));
    // The corridor beside it, one knot per reference row, and said so.
    let corridor = quadload_reference::corridor::Corridor::load(&out.join("corridor.csv"))
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(corridor.knots.len(), rows.len());
    assert!(corridor.line_count() > 0);
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert!(stdout.contains("corridor.csv"), "{stdout}");
}

/// The issue-10 beam across the straight route: planned with the link (and both boxes) clear,
/// and plan.json states the acceptance limits it was checked against.
#[test]
fn the_beam_is_passed_with_the_link_clear() {
    let dir = tempfile::tempdir().unwrap();
    let file = write(dir.path(), "beam.toml", &scenario_text("beam"));
    let out = dir.path().join("out");
    let result = plan(&file, &out, &[]);
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    assert!(out.join("reference.csv").exists());
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("plan.json")).unwrap()).unwrap();
    let d_min = 0.05;
    assert_eq!(json["acceptance"]["min_clearance_at_knots"], d_min);
    assert_eq!(
        json["acceptance"]["min_clearance_between_knots"],
        d_min / 2.0
    );
    let link = json["verification"]["link_clearance"].as_f64().unwrap();
    assert!(link >= d_min / 2.0, "link clearance {link}");
    let between = json["verification"]["clearance_between_knots"]["distance"]
        .as_f64()
        .unwrap();
    assert!(between >= d_min / 2.0, "clearance between knots {between}");
}

#[test]
fn a_missing_file_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let result = plan(&dir.path().join("nope.toml"), &dir.path().join("out"), &[]);
    assert!(!result.status.success());
    assert!(String::from_utf8_lossy(&result.stderr).contains("nope.toml"));
}

#[test]
fn a_missing_field_is_named() {
    let text = scenario_text("triangles").replace("\nN = ", "\nknots_typo = ");
    let err = refused(&text, &[]);
    assert!(err.contains("problem"), "{err}");
}

#[test]
fn a_negative_size_is_named_with_what_was_expected() {
    let text = scenario_text("triangles").replacen("width = 0.5", "width = -0.5", 1);
    let err = refused(&text, &[]);
    assert!(
        err.contains("bodies.quadrotor.width") && err.contains("> 0"),
        "{err}"
    );
}

#[test]
fn a_non_convex_obstacle_is_refused() {
    let mut text = scenario_text("triangles");
    text.push_str("\n[[obstacles]]\nname = \"dart\"\nvertices = [[10.0, 0.0], [11.0, 0.5], [10.2, 0.5], [11.0, 1.0]]\n");
    let err = refused(&text, &[]);
    assert!(
        err.contains("dart") && (err.contains("convex") || err.contains("intersect")),
        "{err}"
    );
}

#[test]
fn an_open_obstacle_is_refused() {
    let mut text = scenario_text("triangles");
    text.push_str("\n[[obstacles]]\nname = \"stick\"\nvertices = [[10.0, 0.0], [11.0, 0.5]]\n");
    let err = refused(&text, &[]);
    assert!(err.contains("stick") && err.contains("not closed"), "{err}");
}

#[test]
fn a_start_inside_an_obstacle_is_refused() {
    let text = scenario_text("window").replacen("[start]\ny_L = 0.0", "[start]\ny_L = 3.0", 1);
    let err = refused(&text, &[]);
    assert!(err.contains("start"), "{err}");
}

#[test]
fn the_inverted_pendulum_with_a_cable_is_refused_with_the_reason() {
    let text = scenario_text("inverted_pendulum").replace("link = \"rod\"", "link = \"cable\"");
    let err = refused(&text, &[]);
    assert!(
        err.contains("cable cannot hold the load above the quadrotor"),
        "{err}"
    );
    assert!(err.contains("rod"), "{err}");
}

#[test]
fn an_iteration_limit_gives_no_reference_but_a_partial_one_on_request() {
    let text = scenario_text("triangles").replace("max_iter = 3000", "max_iter = 3");
    let err = refused(&text, &[]);
    assert!(err.contains("MaximumIterationsExceeded"), "{err}");
    let dir = tempfile::tempdir().unwrap();
    let file = write(dir.path(), "bad.toml", &text);
    let out = dir.path().join("out");
    let result = plan(&file, &out, &["--keep-partial"]);
    assert!(!result.status.success());
    assert!(out.join("reference.partial.csv").exists());
    assert!(!out.join("reference.csv").exists());
    assert!(!out.join("corridor.csv").exists());
}

#[test]
fn an_infeasible_problem_gives_no_reference() {
    // Thrust barely above hover cannot fly the course in the time the step bounds allow.
    let text = scenario_text("triangles").replace("h_max = ", "h_max = 0.011 #");
    let err = refused(&text, &[]);
    assert!(err.contains("no reference written"), "{err}");
}

#[test]
fn bad_margins_and_envelopes_are_refused_naming_the_option() {
    let window = scenario_text("window");
    for (extra, needle) in [
        (
            &["--clearance-margin", "-0.1"][..],
            "--clearance-margin -0.1 is not a clearance margin in [0, 0.5] m",
        ),
        (
            &["--clearance-margin", "0.8"][..],
            "--clearance-margin 0.8 is not a clearance margin in [0, 0.5] m",
        ),
        (
            &["--body-margin", "load=x"][..],
            "--body-margin load=x is not BODY=M",
        ),
        (
            &["--body-margin", "wing=0.1"][..],
            "--body-margin wing=0.1 is not BODY=M",
        ),
        (
            &["--tension-margin", "1"][..],
            "--tension-margin 1 is not at most 0.7456 N",
        ),
        (
            &["--envelope", "gust=-1"][..],
            "--envelope gust=-1 is refused: gust = -1 is not a finite number >= 0",
        ),
        (&["--envelope", "wind=1"][..], "unknown item \"wind\""),
        (
            &["--envelope", "gust=0.2", "--margin-scale", "-1"][..],
            "--margin-scale -1 is not a finite number >= 0",
        ),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let file = write(dir.path(), "window.toml", &window);
        let out = dir.path().join("out");
        let result = plan(&file, &out, extra);
        let err = String::from_utf8_lossy(&result.stderr).into_owned();
        assert!(!result.status.success(), "{extra:?} accepted: {err}");
        assert!(
            !out.join("reference.csv").exists(),
            "{extra:?} wrote a reference"
        );
        assert!(err.contains(needle), "{extra:?}: {err}");
    }
}
