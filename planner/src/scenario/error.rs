//! Why a scenario file was refused: every variant names the file (the origin) and, past
//! reading and TOML syntax, the field path.

use thiserror::Error;

/// Why a scenario file was refused. `Display` starts with the file name (the `origin`).
#[derive(Debug, Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{origin}: cannot read the scenario file: {source}")]
    Io {
        origin: String,
        #[source]
        source: std::io::Error,
    },
    /// Not valid TOML (line and column 1-based).
    #[error("{origin}:{line}:{column}: invalid TOML: {message}")]
    Syntax {
        origin: String,
        line: usize,
        column: usize,
        message: String,
    },
    /// A required field is absent.
    #[error("{origin}: missing field {path}")]
    Missing { origin: String, path: String },
    /// A field that the format does not have (a typo, usually).
    #[error("{origin}: unknown field {path}: expected one of {expected}")]
    Unknown {
        origin: String,
        path: String,
        expected: String,
    },
    /// A field has the wrong type or is out of range.
    #[error("{origin}: {path} = {value}: expected {expected}")]
    Invalid {
        origin: String,
        path: String,
        value: String,
        expected: String,
    },
    /// Fields that are each valid but do not make a feasible scenario together.
    #[error("{origin}: {path}: {message}")]
    Rejected {
        origin: String,
        path: String,
        message: String,
    },
}

impl ScenarioError {
    /// The file (or origin name) the error is about.
    pub fn origin(&self) -> &str {
        match self {
            ScenarioError::Io { origin, .. }
            | ScenarioError::Syntax { origin, .. }
            | ScenarioError::Missing { origin, .. }
            | ScenarioError::Unknown { origin, .. }
            | ScenarioError::Invalid { origin, .. }
            | ScenarioError::Rejected { origin, .. } => origin,
        }
    }

    /// The field path the error is about (`None` for I/O and syntax errors).
    pub fn path(&self) -> Option<&str> {
        match self {
            ScenarioError::Missing { path, .. }
            | ScenarioError::Unknown { path, .. }
            | ScenarioError::Invalid { path, .. }
            | ScenarioError::Rejected { path, .. } => Some(path),
            _ => None,
        }
    }
}
