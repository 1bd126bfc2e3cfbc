//! # quadload-cli
//!
//! The library behind the `quadload` command: each subcommand lives in its own module.
//!
//! - [`package`]: `quadload fmu` builds the `.fmu` archives from the compiled shared
//!   libraries and the hand-written model descriptions;
//! - [`plan_cmd`]: `quadload plan` plans a scenario and writes the reference table.

pub mod package;
pub mod plan_cmd;
