//! # quadload-cli
//!
//! The `quadload` command: one module per subcommand (`*_cmd`), each holding its clap
//! arguments and its `run`, which turns the arguments into the options of the engine
//! (`quadload-experiment`, `quadload-master`, `quadload-planner`) and prints what came back.
//! Nothing here plans, packages, flies or judges.
//!
//! - [`fmu_cmd`]: `quadload fmu` builds the FMUs, optionally embedding references;
//! - [`plan_cmd`]: `quadload plan` plans a scenario and writes the reference table;
//! - [`simulate_cmd`]: `quadload simulate` runs one FMU with the project's master, as fmpy's
//!   `simulate_fmu` does, or an SSP system of FMUs, with the step count and a progress bar;
//! - [`ssp_cmd`]: `quadload ssp` writes the closed loop as an SSP package;
//! - [`demo_cmd`]: `quadload demo` runs the paper's experiments;
//! - [`sweep_cmd`]: `quadload sweep` runs a robustness campaign;
//! - [`error`]: the command's error type, the engine's errors and the command line's own.

pub mod demo_cmd;
pub mod error;
pub mod fmu_cmd;
pub mod plan_cmd;
pub mod simulate_cmd;
pub mod ssp_cmd;
pub mod sweep_cmd;

pub use error::CliError;
