//! # quadload-cli
//!
//! The library behind the `quadload` command: one module per subcommand (`*_cmd`, holding
//! its clap arguments and its `run`), over a few library types that other programs can use
//! without the command line.
//!
//! - [`closed_loop`]: a plant + tracking controller loop as a value (controller, reference,
//!   parameters, limits, link, recorded outputs) that writes the SSP 1.0 package;
//! - [`package`]: the `.fmu` archives from the compiled shared libraries and the hand-written
//!   model descriptions;
//! - [`metrics`]: what a flight is judged by (load error, time at a limit, slack time, every
//!   body's least clearance of the flown states, the MPC's solve times), for the demo and
//!   the sweeps;
//! - [`error`]: the one error type, whose messages name the file, the option or field and
//!   what was expected;
//! - [`fmu_cmd`]: `quadload fmu` builds the FMUs, optionally embedding a reference;
//! - [`plan_cmd`]: `quadload plan` plans a scenario and writes the reference table;
//! - [`simulate_cmd`]: `quadload simulate` runs one FMU with the project's master, as fmpy's
//!   `simulate_fmu` does, or an SSP system of FMUs;
//! - [`ssp_cmd`]: `quadload ssp` writes the closed loop as an SSP package;
//! - [`demo`]: `quadload demo` runs the paper's experiments: plans, flights, figures, report.

pub mod closed_loop;
pub mod demo;
pub mod error;
pub mod fmu_cmd;
pub mod metrics;
pub mod package;
pub mod plan_cmd;
pub mod simulate_cmd;
pub mod ssp_cmd;
pub mod sweep;

pub use error::CliError;
