//! Bad input through the library: typed errors and conversions. The messages for each kind of
//! bad input, and that nothing is instantiated before them, are checked on the real
//! `quadload simulate` binary in cli/tests/simulate_cli.rs.

mod common;

use quadload_master::single::{simulate, SimulateOptions};
use quadload_master::{InputTable, MasterError};

#[test]
fn a_missing_fmu_is_a_typed_error() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nope.fmu");
    let e = simulate(&missing, &SimulateOptions::default()).unwrap_err();
    assert!(matches!(e, MasterError::FmuNotFound(_)));
}

#[test]
fn start_values_convert_to_each_type() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = common::counter_fmu(dir.path(), true);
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
fn an_input_table_without_rows_is_refused() {
    let t = InputTable::parse_csv("time,u\n", "x.csv").unwrap_err();
    assert!(
        t.to_string().contains("x.csv: the table has no rows"),
        "{t}"
    );
}
