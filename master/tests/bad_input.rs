//! Bad input through the library: each kind gives a typed error whose message names the file
//! or variable, before anything is instantiated (the counter FMU is run with debug logging
//! off here; that it does not log "instantiated" first, and what the command line prints, is
//! checked on the real `quadload simulate` binary in cli/tests/simulate_cli.rs).

mod common;

use std::path::Path;

use quadload_master::single::{parse_start_value, simulate, SimulateOptions};
use quadload_master::{InputTable, MasterError};

fn fails(fmu: &Path, options: &SimulateOptions, expected: &str) -> MasterError {
    let e = simulate(fmu, options).unwrap_err();
    assert!(
        e.to_string().contains(expected),
        "expected {expected:?} in: {e}"
    );
    assert!(e.partial_result().is_none(), "{e}: rows before the error");
    e
}

fn with_start(name: &str, value: &str) -> SimulateOptions {
    SimulateOptions {
        start_values: vec![(name.into(), value.into())],
        ..Default::default()
    }
}

#[test]
fn missing_corrupt_and_unsupported_fmus() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let none = SimulateOptions::default();
    let missing = d.join("nope.fmu");
    let e = fails(&missing, &none, "nope.fmu does not exist");
    assert!(matches!(e, MasterError::FmuNotFound(_)));

    let corrupt = d.join("corrupt.fmu");
    std::fs::write(&corrupt, b"this is not a zip archive").unwrap();
    let e = fails(
        &corrupt,
        &none,
        "corrupt.fmu is not a valid FMU: it is not a readable zip",
    );
    assert!(matches!(e, MasterError::CorruptArchive { .. }));

    // An FMI 2.0 description labelled 3.0 is read as FMI 3.0, and refused as one.
    let fmi3 =
        common::counter_description(true).replace(r#"fmiVersion="2.0""#, r#"fmiVersion="3.0""#);
    let fmi3 = common::counter_fmu_with(d, "fmi3.fmu", &fmi3);
    let e = fails(
        &fmi3,
        &none,
        "fmi3.fmu is not a valid FMU: modelDescription.xml cannot be read as FMI 3.0",
    );
    assert!(e.to_string().contains("instantiationToken"), "{e}");
    let fmi4 =
        common::counter_description(true).replace(r#"fmiVersion="2.0""#, r#"fmiVersion="4.0""#);
    let fmi4 = common::counter_fmu_with(d, "fmi4.fmu", &fmi4);
    let e = fails(
        &fmi4,
        &none,
        "fmi4.fmu is an FMI 4.0 FMU; only FMI 2.0 and FMI 3.0 are supported",
    );
    assert!(matches!(e, MasterError::NotFmi2 { .. }));

    let me = common::counter_description(true).replace("<CoSimulation ", "<ModelExchange ");
    let me = common::counter_fmu_with(d, "me.fmu", &me);
    // Asked for Co-Simulation (without a choice the master would run it as Model Exchange).
    let cs = SimulateOptions {
        interface: Some(quadload_master::Interface::CoSimulation),
        ..Default::default()
    };
    let e = fails(&me, &cs, "me.fmu does not support Co-Simulation");
    assert!(matches!(e, MasterError::NoCoSimulation { .. }));

    let no_binary = d.join("nobinary.fmu");
    common::write_zip(
        &no_binary,
        &[(
            "modelDescription.xml",
            common::counter_description(true).into_bytes(),
        )],
    );
    let e = fails(&no_binary, &none, "has no binary for this platform");
    assert!(matches!(e, MasterError::Binary { .. }));
}

#[test]
fn bad_start_and_output_variables() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = common::counter_fmu(dir.path(), true);
    let e = fails(
        &fmu,
        &with_start("speed", "3"),
        "counter: unknown start value variable \"speed\"",
    );
    assert!(matches!(e, MasterError::UnknownVariable { .. }));
    let e = fails(
        &fmu,
        &with_start("n", "3"),
        "a start value cannot be set for \"n\"",
    );
    assert!(matches!(e, MasterError::NotSettable { .. }));
    let e = fails(
        &fmu,
        &with_start("enable", "maybe"),
        "bad value \"maybe\" for Boolean variable \"enable\"",
    );
    assert!(matches!(e, MasterError::BadValue { .. }));
    fails(
        &fmu,
        &with_start("gain", "1.5"),
        "for Integer variable \"gain\"",
    );
    let e = parse_start_value("x").unwrap_err();
    assert!(matches!(e, MasterError::BadStartSyntax(_)));
    assert!(e.to_string().contains("expected NAME=VALUE"), "{e}");
    fails(
        &fmu,
        &SimulateOptions {
            output_variables: Some(vec!["x".into(), "y".into()]),
            ..Default::default()
        },
        "unknown output variable \"y\"",
    );
    let e = fails(
        &fmu,
        &SimulateOptions {
            stop_time: Some(-1.0),
            ..Default::default()
        },
        "stop time -1 is before start time 0",
    );
    assert!(matches!(e, MasterError::Experiment(_)));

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
    let with_table = |name: &str, text: &str| {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        SimulateOptions {
            input: Some(InputTable::read_csv(&path).unwrap()),
            ..Default::default()
        }
    };
    let e = fails(
        &fmu,
        &with_table("unknown.csv", "time,u,speed,accel\n0,1,2,3\n"),
        "unknown.csv: unknown columns \"speed\", \"accel\"",
    );
    assert!(matches!(e, MasterError::Input { .. }));
    fails(
        &fmu,
        &with_table("output.csv", "time,x\n0,1\n"),
        "column \"x\": the variable is not an input",
    );
    let e = InputTable::read_csv(Path::new("/nonexistent/in.csv")).unwrap_err();
    assert!(
        e.to_string()
            .contains("/nonexistent/in.csv: cannot read it"),
        "{e}"
    );
    let e = InputTable::parse_csv("time,u\n0,1\n0.5,2\n0.4,3\n", "unsorted.csv").unwrap_err();
    assert!(
        e.to_string()
            .contains("unsorted.csv: time is not sorted: 0.4 (row 3) comes after 0.5 (row 2)"),
        "{e}"
    );
    let t = InputTable::parse_csv("time,u\n", "x.csv").unwrap_err();
    assert!(
        t.to_string().contains("x.csv: the table has no rows"),
        "{t}"
    );
}
