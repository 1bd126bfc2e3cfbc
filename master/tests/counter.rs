//! The master runs an FMU this project did not produce: "counter", a few lines of C
//! (tests/data/counter.c) compiled with `cc` and zipped here, with a model description that
//! carries what the `fmi` crate's parser alone would reject (xmlns:xsi,
//! canHandleMultipleSetPerTimeInstant, ScalarVariable Annotations).

mod common;

use quadload_master::single::{simulate, SimulateOptions};
use quadload_master::{InputTable, MasterError, StopReason};

fn opts(start: &[(&str, &str)]) -> SimulateOptions {
    SimulateOptions {
        start_values: start
            .iter()
            .map(|(n, v)| (n.to_string(), v.to_string()))
            .collect(),
        ..Default::default()
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12
}

#[test]
fn input_table_start_values_and_events_on_a_variable_step_fmu() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = common::counter_fmu(dir.path(), true);
    // u steps from 1 to 2 at t = 0.25 (repeated time stamp); enable and gain change at 0.65.
    let table = InputTable::parse_csv(
        "time,u,enable,gain\n0,1,1,1\n0.25,1,1,1\n0.25,2,1,1\n0.65,2,0,3\n1.0,0,0,3\n",
        "table.csv",
    )
    .unwrap();
    let mut o = opts(&[("x", "2"), ("label", "hello")]);
    o.input = Some(table);
    // stop time and step from the DefaultExperiment (1 s, 0.1 s)
    let r = simulate(&fmu, &o).unwrap();
    assert_eq!(r.names, ["x", "n", "label_len"]);
    assert_eq!(r.stop_reason, StopReason::Completed);
    let t = r.time();
    let expected_t = [
        0.0, 0.1, 0.2, 0.25, 0.3, 0.4, 0.5, 0.6, 0.65, 0.7, 0.8, 0.9, 1.0,
    ];
    assert_eq!(t.len(), expected_t.len(), "{t:?}");
    for (a, b) in t.iter().zip(expected_t) {
        assert!(close(*a, b), "{t:?}");
    }
    // x += gain * u * h while enabled, u taken at the start of each step (after an event)
    let x = r.column("x").unwrap();
    let expected_x = [
        2.0, 2.1, 2.2, 2.25, 2.35, 2.55, 2.75, 2.95, 3.05, 3.05, 3.05, 3.05, 3.05,
    ];
    for (a, b) in x.iter().zip(expected_x) {
        assert!(close(*a, b), "x = {x:?}");
    }
    let n = r.column("n").unwrap();
    assert_eq!(n, (0..13).map(f64::from).collect::<Vec<_>>());
    assert!(r.column("label_len").unwrap().iter().all(|&l| l == 5.0));
}

#[test]
fn fixed_step_fmu_gets_no_event_points_and_no_partial_last_step() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = common::counter_fmu(dir.path(), false);
    let table = InputTable::parse_csv("time,u\n0,1\n0.25,1\n0.25,2\n", "table.csv").unwrap();
    let mut o = opts(&[]);
    o.input = Some(table);
    o.stop_time = Some(0.95);
    let r = simulate(&fmu, &o).unwrap();
    let t = r.time();
    assert_eq!(t.len(), 10, "{t:?}");
    assert!(close(*t.last().unwrap(), 0.9));
    // steps from 0.0, 0.1, 0.2 use u = 1; from 0.3 on, u = 2 (the right value)
    let x = r.column("x").unwrap();
    assert!(close(x[3], 1.3) && close(x[4], 1.5), "{x:?}");
}

#[test]
fn discard_ends_the_run_cleanly_at_the_last_successful_time() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = common::counter_fmu(dir.path(), true);
    let r = simulate(&fmu, &opts(&[("discard_at", "0.35")])).unwrap();
    assert!(
        matches!(r.stop_reason, StopReason::Discarded { last_successful_time } if close(last_successful_time, 0.3))
    );
    let t = r.time();
    assert_eq!(t.len(), 4, "{t:?}");
    assert!(close(t[3], 0.3));
}

#[test]
fn error_names_the_call_and_time_and_keeps_the_rows_so_far() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = common::counter_fmu(dir.path(), true);
    let e = simulate(&fmu, &opts(&[("error_at", "0.35")])).unwrap_err();
    match &e {
        MasterError::Fmi {
            component,
            call,
            status,
            time,
            ..
        } => {
            assert_eq!(component, "counter");
            assert_eq!(*call, "fmi2DoStep");
            assert_eq!(status, "fmi2Error");
            assert!(close(*time, 0.3));
        }
        other => panic!("unexpected error {other}"),
    }
    assert_eq!(e.partial_result().unwrap().len(), 4);
    assert!(e
        .to_string()
        .contains("counter: fmi2DoStep returned fmi2Error at t = 0.3"));
}
