//! The command's error type: the engine's errors as they are, and what only the command
//! line can get wrong. Every message names what it is about (the file, the option or field,
//! and what was expected), because the `quadload` binary prints it as it is and exits
//! non-zero.

use std::path::{Path, PathBuf};

use quadload_experiment::ExperimentError;
use thiserror::Error;

#[derive(Debug, Error)]
pub enum CliError {
    #[error(transparent)]
    Experiment(#[from] ExperimentError),
    #[error(transparent)]
    Master(#[from] quadload_master::MasterError),
    #[error(transparent)]
    Scenario(#[from] quadload_planner::scenario::ScenarioError),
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
    /// An `--ipopt` option that is not `NAME=VALUE`.
    #[error("--ipopt {0}: expected NAME=VALUE, e.g. --ipopt mu_strategy=monotone")]
    IpoptOption(String),
    /// Planning failed before IPOPT could report a status.
    #[error("{scenario}: {message}")]
    Plan { scenario: String, message: String },
    /// An option of `quadload simulate` that applies to single FMUs or systems only.
    #[error("{option} {reason}")]
    NotApplicable {
        option: &'static str,
        reason: &'static str,
    },
    /// A run that failed after recording rows; `partial` says where they went.
    #[error("{error} ({partial})")]
    RunFailed {
        error: quadload_master::MasterError,
        partial: String,
    },
}

impl CliError {
    /// An I/O failure on `path`.
    pub fn io(path: &Path, e: impl std::fmt::Display) -> Self {
        CliError::Io {
            path: path.to_path_buf(),
            message: e.to_string(),
        }
    }
}
