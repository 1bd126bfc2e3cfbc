//! The command's error type: the engine's errors as they are (a bad option or file among
//! them), and what only the command line can get wrong. Every message names what it is about (the file, the option or field,
//! and what was expected), because the `quadload` binary prints it as it is and exits
//! non-zero.

use std::path::Path;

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
    /// An `--ipopt` option that is not `NAME=VALUE`.
    #[error("--ipopt {0}: expected NAME=VALUE, e.g. --ipopt mu_strategy=monotone")]
    IpoptOption(String),
    /// A run that failed after recording rows; `partial` says where they went.
    #[error("{error} ({partial})")]
    RunFailed {
        error: quadload_master::MasterError,
        partial: String,
    },
}

impl CliError {
    /// A command-line value out of its range (the engine's kind of error).
    pub fn bad_option(option: &'static str, value: impl ToString, expected: &str) -> Self {
        ExperimentError::BadOption {
            option,
            value: value.to_string(),
            expected: expected.to_string(),
        }
        .into()
    }

    /// An option that does not apply to what it was given for.
    pub fn not_applicable(option: &'static str, reason: &'static str) -> Self {
        ExperimentError::NotApplicable { option, reason }.into()
    }

    /// Planning `scenario` failed before IPOPT could report a status.
    pub fn plan(scenario: impl ToString, message: impl ToString) -> Self {
        ExperimentError::Plan {
            scenario: scenario.to_string(),
            message: message.to_string(),
        }
        .into()
    }

    /// An I/O failure on `path`.
    pub fn io(path: &Path, e: impl std::fmt::Display) -> Self {
        ExperimentError::io(path, e).into()
    }
}
