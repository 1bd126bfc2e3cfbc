//! Bad input gives a clear error naming the file or variable, before any FMU is instantiated
//! (checked through the CLI module with debug logging on: the counter FMU then logs
//! "instantiated" as soon as fmi2Instantiate runs).

mod common;

use std::path::Path;
use std::process::Command;

use quadload_master::single::{simulate, SimulateOptions};
use quadload_master::{InputTable, MasterError};

fn cli_fails(fmu: &Path, args: &[&str], expected: &str) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r.csv");
    let run = Command::new(common::simulate_exe())
        .arg(fmu)
        .arg("--debug-logging")
        .args(args)
        .arg("--output")
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success(), "{args:?} succeeded");
    assert!(
        stderr.contains(expected),
        "expected {expected:?} in:\n{stderr}"
    );
    assert!(
        !stderr.contains("instantiated"),
        "instantiated first:\n{stderr}"
    );
    assert!(!out.exists());
}

#[test]
fn missing_corrupt_and_unsupported_fmus() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let missing = d.join("nope.fmu");
    let e = simulate(&missing, &SimulateOptions::default()).unwrap_err();
    assert!(matches!(e, MasterError::FmuNotFound(_)));
    cli_fails(&missing, &[], "nope.fmu does not exist");

    let corrupt = d.join("corrupt.fmu");
    std::fs::write(&corrupt, b"this is not a zip archive").unwrap();
    cli_fails(
        &corrupt,
        &[],
        "corrupt.fmu is not a valid FMU: it is not a readable zip",
    );

    let empty = d.join("empty.fmu");
    common::write_zip(&empty, &[("readme.txt", b"hi".to_vec())]);
    cli_fails(&empty, &[], "has no modelDescription.xml");

    let fmi3 =
        common::counter_description(true).replace(r#"fmiVersion="2.0""#, r#"fmiVersion="3.0""#);
    let fmi3 = common::counter_fmu_with(d, "fmi3.fmu", &fmi3);
    cli_fails(
        &fmi3,
        &[],
        "fmi3.fmu is an FMI 3.0 FMU; only FMI 2.0 is supported",
    );

    let me = common::counter_description(true).replace("<CoSimulation ", "<ModelExchange ");
    let me = common::counter_fmu_with(d, "me.fmu", &me);
    cli_fails(&me, &[], "me.fmu does not support Co-Simulation");

    let broken =
        common::counter_description(true).replace("<ModelVariables>", "<ModelVariables><Bogus/>");
    let broken = common::counter_fmu_with(d, "broken.fmu", &broken);
    cli_fails(
        &broken,
        &[],
        "modelDescription.xml cannot be parsed as FMI 2.0",
    );

    let no_binary = d.join("nobinary.fmu");
    common::write_zip(
        &no_binary,
        &[(
            "modelDescription.xml",
            common::counter_description(true).into_bytes(),
        )],
    );
    cli_fails(&no_binary, &[], "has no binary for this platform");
}

#[test]
fn bad_start_and_output_variables() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = common::counter_fmu(dir.path(), true);
    cli_fails(
        &fmu,
        &["--start", "speed=3"],
        "counter: unknown start value variable \"speed\"",
    );
    cli_fails(
        &fmu,
        &["--start", "n=3"],
        "a start value cannot be set for \"n\"",
    );
    cli_fails(
        &fmu,
        &["--start", "enable=maybe"],
        "bad value \"maybe\" for Boolean variable \"enable\"",
    );
    cli_fails(
        &fmu,
        &["--start", "gain=1.5"],
        "for Integer variable \"gain\"",
    );
    cli_fails(&fmu, &["--start", "x"], "expected NAME=VALUE");
    cli_fails(
        &fmu,
        &["--output-variables", "x,y"],
        "unknown output variable \"y\"",
    );
    cli_fails(
        &fmu,
        &["--stop-time", "-1"],
        "stop time -1 is before start time 0",
    );
    // Booleans as 1/0, Integers, Strings
    let o = SimulateOptions {
        start_values: vec![
            ("enable".into(), "0".into()),
            ("gain".into(), "-2".into()),
            ("label".into(), "a b=c".into()),
        ],
        ..Default::default()
    };
    let r = simulate(&fmu, &o).unwrap();
    assert_eq!(r.column("label_len").unwrap()[0], 5.0);
}

#[test]
fn bad_input_tables() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = common::counter_fmu(dir.path(), true);
    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let unknown = write("unknown.csv", "time,u,speed,accel\n0,1,2,3\n");
    cli_fails(
        &fmu,
        &["--input", unknown.to_str().unwrap()],
        "unknown.csv: unknown columns \"speed\", \"accel\"",
    );
    let unsorted = write("unsorted.csv", "time,u\n0,1\n0.5,2\n0.4,3\n");
    cli_fails(
        &fmu,
        &["--input", unsorted.to_str().unwrap()],
        "unsorted.csv: time is not sorted: 0.4 (row 3) comes after 0.5 (row 2)",
    );
    let output = write("output.csv", "time,x\n0,1\n");
    cli_fails(
        &fmu,
        &["--input", output.to_str().unwrap()],
        "column \"x\": the variable is not an input",
    );
    cli_fails(
        &fmu,
        &["--input", "/nonexistent/in.csv"],
        "/nonexistent/in.csv: cannot read it",
    );
    let t = InputTable::parse_csv("time,u\n", "x.csv").unwrap_err();
    assert!(
        t.to_string().contains("x.csv: the table has no rows"),
        "{t}"
    );
}
