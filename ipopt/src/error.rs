//! Errors on the wrapper's side; IPOPT's own outcomes are [`crate::SolveStatus`]es.

use std::path::PathBuf;

/// Errors on the wrapper's side (IPOPT's own outcomes are [`SolveStatus`](crate::SolveStatus)es).
#[derive(Debug, thiserror::Error)]
pub enum IpoptError {
    /// IPOPT refused an option (unknown name, wrong type, value out of range or not allowed).
    #[error("IPOPT rejected option `{name}` = {value}")]
    InvalidOption { name: String, value: String },
    /// The problem is inconsistent (dimensions, sparsity pattern, bounds, starting point).
    #[error("invalid problem: {0}")]
    InvalidProblem(String),
    /// A callback (a [`Problem`](crate::Problem) method, `on_iteration` or [`Options::progress`](crate::Options::progress)) panicked.
    #[error("callback `{callback}` panicked: {message}")]
    CallbackPanicked {
        callback: &'static str,
        message: String,
    },
    /// IPOPT accepted each option but refused them when the solve started (status
    /// `Invalid_Option`), typically a `linear_solver` that this IPOPT build can't load (only
    /// `mumps` exists in Debian's); IPOPT's log (`print_level`, `output_file`) says why.
    #[error(
        "IPOPT refused the options when the solve started (Invalid_Option; linear_solver = \
         {linear_solver:?}); see IPOPT's log for the cause"
    )]
    OptionsRefused { linear_solver: String },
    /// IPOPT could not open [`Options::output_file`](crate::Options::output_file).
    #[error("IPOPT could not open the output file {}", path.display())]
    OutputFile { path: PathBuf },
    /// The C shim could not create the IPOPT problem.
    #[error("could not create the IPOPT problem (cnlp status {0})")]
    CreateFailed(u32),
    /// [`solve`](crate::solve) was called from inside one of its own callbacks.
    #[error("ipopt::solve called from inside an IPOPT callback (IPOPT is not re-entrant)")]
    Reentrant,
}
