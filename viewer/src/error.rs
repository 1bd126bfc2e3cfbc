//! The viewer's one error type: every message names the file (and the line, field or
//! column) and what was expected, since `quadload view` prints it as it is.

use std::path::PathBuf;

use thiserror::Error;

use crate::flight::FlightError;

#[derive(Debug, Error)]
pub enum ViewerError {
    /// A file or folder that could not be read or written.
    #[error("{}: {message}", path.display())]
    Io { path: PathBuf, message: String },
    /// A flight table that is not the master's CSV.
    #[error("{file}:{line}: {what}")]
    Table {
        file: String,
        line: usize,
        what: String,
    },
    /// A column the flight needs that the table does not have.
    #[error("{file}: no column {column} ({why})")]
    MissingColumn {
        file: String,
        column: String,
        why: String,
    },
    /// A companion file (reference, scenario) that was neither given nor found.
    #[error("{}: cannot find its {what} (looked for {looked}); give {option}", result.display())]
    MissingCompanion {
        result: PathBuf,
        what: &'static str,
        looked: String,
        option: &'static str,
    },
    /// A field of a JSON file beside the result (the demo's run record, a plan.json).
    #[error("{}: {field}: expected {expected}", path.display())]
    BadField {
        path: PathBuf,
        field: String,
        expected: String,
    },
    /// A command-line value that is out of its form.
    #[error("{option} {value:?}: expected {expected}")]
    BadOption {
        option: &'static str,
        value: String,
        expected: String,
    },
    /// A result the viewer cannot open as a flight.
    #[error("{}: {why}", path.display())]
    NotAFlight { path: PathBuf, why: String },
    #[error(transparent)]
    Reference(#[from] quadload_reference::ReferenceError),
    #[error(transparent)]
    Corridor(#[from] quadload_reference::corridor::CorridorError),
    #[error(transparent)]
    Scenario(#[from] quadload_planner::scenario::ScenarioError),
    #[error(transparent)]
    Flight(#[from] FlightError),
}
