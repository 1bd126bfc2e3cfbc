//! `quadload simulate` tells how many communication steps a run takes, refuses a run of
//! more than `--max-steps` before any FMU is instantiated (single FMUs and systems alike),
//! and shows how far a long run got on stderr when that is a pipe (never with `--quiet`).
//! The FMU is the independent C "counter" (tests/common).

mod common;

use std::io::Read;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::Duration;

fn simulate(target: &Path, out: &Path, args: &[&str]) -> Output {
    common::quadload_simulate()
        .arg(target)
        .arg("--debug-logging")
        .args(args)
        .arg("--output")
        .arg(out)
        .output()
        .unwrap()
}

/// A system of one counter (`resources/counter.fmu`) in `dir`.
fn counter_system(dir: &Path) -> std::path::PathBuf {
    std::fs::create_dir_all(dir.join("resources")).unwrap();
    common::counter_fmu(&dir.join("resources"), false);
    let ssd = dir.join("SystemStructure.ssd");
    std::fs::write(
        &ssd,
        r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" version="1.0" name="one">
<ssd:System name="root"><ssd:Elements>
<ssd:Component name="c" type="application/x-fmu-sharedlibrary" source="resources/counter.fmu">
<ssd:Connectors><ssd:Connector name="x" kind="output"><ssc:Real/></ssd:Connector></ssd:Connectors>
</ssd:Component>
</ssd:Elements></ssd:System></ssd:SystemStructureDescription>
"#,
    )
    .unwrap();
    ssd
}

#[test]
fn every_run_tells_its_steps_and_one_past_max_steps_is_refused_before_anything_runs() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = common::counter_fmu(dir.path(), true);
    let system = counter_system(&dir.path().join("system"));
    for target in [&fmu, &system] {
        let out = dir.path().join("r.csv");
        // 10^15 steps: refused at the default limit, naming the option, nothing instantiated
        // or written.
        let run = simulate(target, &out, &["--stop-time", "1e12", "--step", "0.001"]);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(!run.status.success(), "{stderr}");
        assert!(
            stderr.contains("1000000000000000 communication steps")
                && stderr.contains("more than --max-steps 100000000"),
            "{stderr}"
        );
        assert!(!stderr.contains("instantiated"), "{stderr}");
        assert!(!out.exists());
        // The limit is the option's, and a run of exactly as many steps runs.
        // (A step of 0.125 s adds up exactly, as a system's accumulated time must.)
        let eight = ["--stop-time", "1", "--step", "0.125"];
        let run = simulate(target, &out, &[&eight[..], &["--max-steps", "7"]].concat());
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(!run.status.success() && stderr.contains("more than --max-steps 7"));
        assert!(!out.exists());
        let run = simulate(target, &out, &[&eight[..], &["--max-steps", "8"]].concat());
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(run.status.success(), "{stderr}");
        assert!(
            stderr.contains("simulate: 8 communication steps of 0.125 s from t = 0 to 1"),
            "{stderr}"
        );
        let (_, rows) = common::read_csv(&out);
        assert_eq!(rows.len(), 9, "the initial row and the 8 steps told");
        // --quiet tells nothing.
        let run = simulate(target, &out, &[&eight[..], &["--quiet"]].concat());
        assert!(run.status.success());
        assert!(!String::from_utf8_lossy(&run.stderr).contains("communication steps"));
        std::fs::remove_file(&out).unwrap();
        for (option, value) in [
            ("--max-steps", "0"),
            ("--progress-every", "-1"),
            ("--progress-every", "NaN"),
        ] {
            let run = simulate(target, &out, &[option, value]);
            let stderr = String::from_utf8_lossy(&run.stderr);
            assert!(!run.status.success() && stderr.contains(option), "{stderr}");
            assert!(!out.exists());
        }
    }
}

/// Runs `target` far past what it can finish for `seconds`, then kills it; its stderr.
fn stderr_of_a_long_run(target: &Path, out: &Path, extra: &[&str], seconds: f64) -> String {
    let mut child = Command::new(env!("CARGO_BIN_EXE_quadload"))
        .arg("simulate")
        .arg(target)
        .args(["--stop-time", "1e12", "--step", "0.001"])
        .args(["--max-steps", "1000000000000000", "--progress-every", "0.2"])
        .args(extra)
        .arg("--output")
        .arg(out)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_secs_f64(seconds));
    let _ = child.kill();
    let _ = child.wait();
    let mut stderr = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut stderr)
        .unwrap();
    stderr
}

#[test]
fn a_long_run_on_a_pipe_says_how_far_it_got_and_quiet_says_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = common::counter_fmu(dir.path(), true);
    let system = counter_system(&dir.path().join("system"));
    for target in [&fmu, &system] {
        let out = dir.path().join("long.csv");
        let stderr = stderr_of_a_long_run(target, &out, &[], 2.0);
        let lines: Vec<&str> = stderr
            .lines()
            .filter(|l| l.starts_with("simulate: t = "))
            .collect();
        assert!(lines.len() >= 2, "{stderr}");
        assert!(
            lines
                .iter()
                .all(|l| l.contains(" of 1000000000000 (") && l.contains(" left")),
            "{stderr}"
        );
        assert!(!stderr.contains('\r'), "a bar on a pipe: {stderr}");
        let quiet = stderr_of_a_long_run(target, &out, &["--quiet"], 1.0);
        assert!(quiet.is_empty(), "{quiet}");
    }
}
