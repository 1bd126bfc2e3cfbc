//! `input-table`: the master's reader of input tables (`InputTable::parse_csv`, the
//! `--input` of `quadload simulate`).
//!
//! What must hold: refusals name the file; an accepted table has a header of distinct
//! names, one column per name, as many values in each column as time stamps, and finite,
//! non-decreasing times (a repeated time stamp is a step); the columns rebuilt through
//! `InputTable::new` are accepted again.

use quadload_master::InputTable;

use super::{text, Format, Outcome, Target, TIME_LIMIT_SECONDS};

const ORIGIN: &str = "fuzz-input.csv";

pub const TARGET: Target = Target {
    name: "input-table",
    about: "the master's input-table CSV reader (quadload simulate --input), the table's shape and time order",
    format: Format::Text,
    dictionary: &[
        "time", "\"time\"", "F1", "F2", "m_L", "rigid_rod", "u", "\"a,b\"", "\"", ",", "\n",
        "\r\n", " ", "true", "false", "TRUE", "False", "time,F1,F2\n", "0,2.8449,2.8449\n",
    ],
    time_limit_seconds: TIME_LIMIT_SECONDS,
    run,
};

fn run(bytes: &[u8]) -> Outcome {
    let text = text(bytes);
    let table = match InputTable::parse_csv(&text, ORIGIN) {
        Ok(table) => table,
        Err(error) => {
            let message = error.to_string();
            assert!(message.contains(ORIGIN), "names the file: {message}");
            return Outcome::refused(message);
        }
    };
    assert!(!table.time.is_empty(), "a table without rows accepted");
    assert_eq!(
        table.names.len(),
        table.columns.len(),
        "one column per name"
    );
    for (j, name) in table.names.iter().enumerate() {
        assert!(
            !table.names[..j].contains(name),
            "column {name} twice accepted"
        );
        assert_eq!(table.columns[j].len(), table.time.len(), "column {name}");
    }
    assert!(
        table.time.iter().all(|t| t.is_finite()),
        "non-finite time accepted"
    );
    assert!(
        table.time.windows(2).all(|w| w[0] <= w[1]),
        "unsorted time accepted"
    );
    let rebuilt = InputTable::new(
        ORIGIN,
        table.names.clone(),
        table.time.clone(),
        table.columns.clone(),
    );
    assert!(rebuilt.is_ok(), "the same columns must be accepted again");
    Outcome::Accepted
}
