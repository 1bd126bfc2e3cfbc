//! # quadload-cli
//!
//! The library behind the `quadload` command: each subcommand lives in its own module.
//!
//! - [`package`]: `quadload fmu` builds the `.fmu` archives from the compiled shared
//!   libraries and the hand-written model descriptions;
//! - [`plan_cmd`]: `quadload plan` plans a scenario and writes the reference table;
//! - [`simulate_cmd`]: `quadload simulate` runs one FMU with the project's master, as fmpy's
//!   `simulate_fmu` does, or an SSP system of FMUs;
//! - [`ssp_cmd`]: `quadload ssp` writes the closed loop plant + controller as an SSP package;
//! - [`demo_cmd`]: `quadload demo` runs the paper's experiments: plans, flights, figures, report.

pub mod demo_cmd;
pub mod package;
pub mod plan_cmd;
pub mod simulate_cmd;
pub mod ssp_cmd;
