//! The engine's one error type. Every message names what it is about (the file, the option
//! or field, and what was expected), because the `quadload` command and the Python package
//! show it as it is. Options are named as the `quadload` command spells them (`--f-max`),
//! the one front end that takes them one by one.

use std::path::{Path, PathBuf};

use thiserror::Error;

#[derive(Debug, Error)]
pub enum ExperimentError {
    /// A file or folder could not be read, written or created.
    #[error("{}: {message}", path.display())]
    Io { path: PathBuf, message: String },
    /// A command-line value is out of its range.
    #[error("{option} {value} {expected}")]
    BadOption {
        option: &'static str,
        value: String,
        expected: String,
    },
    /// A named thing (scenario, controller, variable) that does not exist.
    #[error("unknown {what} \"{name}\" ({expected})")]
    Unknown {
        what: &'static str,
        name: String,
        expected: String,
    },
    /// A compiled FMU library that cannot be found.
    #[error("cannot find {library} (searched: {searched}); build it with `cargo build --release --workspace`, or pass --lib-dir")]
    MissingLibrary { library: String, searched: String },
    /// A file found where a compiled FMU library was expected that is not one.
    #[error("{path}: not a shared library for this platform ({why}); build it with `cargo build --release --workspace`")]
    NotALibrary { path: PathBuf, why: String },
    /// A model description that the CLI cannot use (a bug of the shipped files).
    #[error("model description of {model}: {message}")]
    ModelDescription { model: String, message: String },
    #[error(transparent)]
    Reference(#[from] quadload_reference::ReferenceError),
    #[error(transparent)]
    Corridor(#[from] quadload_reference::corridor::CorridorError),
    #[error(transparent)]
    Scenario(#[from] quadload_planner::scenario::ScenarioError),
    /// Planning a scenario failed before IPOPT could report a status.
    #[error("{scenario}: {message}")]
    Plan { scenario: String, message: String },
    /// A plan that was solved but is not accepted as a reference.
    #[error("{}: no reference written: {reason}{hint}", scenario.display())]
    Rejected {
        scenario: PathBuf,
        reason: String,
        hint: &'static str,
    },
    /// The master refused or failed a run.
    #[error("{}: {message}", path.display())]
    Simulation { path: PathBuf, message: String },
    #[error(transparent)]
    Master(#[from] quadload_master::MasterError),
    /// An option that does not apply to what it was given for.
    #[error("{option} {reason}")]
    NotApplicable {
        option: &'static str,
        reason: &'static str,
    },
    /// A run's result lacks a column the command needs.
    #[error("the run did not record {column}")]
    MissingColumn { column: String },
    /// A field of an input file (a sweep file) that is missing, of the wrong kind or out of
    /// range.
    #[error("{}: {field}: expected {expected}", path.display())]
    BadField {
        path: PathBuf,
        field: String,
        expected: String,
    },
    /// A table could not be encoded as Parquet (the rows are in memory: a bug, not the input).
    #[error("{file}: cannot encode as Parquet: {message}")]
    Parquet { file: &'static str, message: String },
    /// A figure could not be drawn.
    #[error("{}: {message}", path.display())]
    Figure { path: PathBuf, message: String },
}

impl ExperimentError {
    /// An I/O failure on `path`.
    pub fn io(path: &Path, e: impl std::fmt::Display) -> Self {
        ExperimentError::Io {
            path: path.to_path_buf(),
            message: e.to_string(),
        }
    }
}
