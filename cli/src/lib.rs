//! # quadload-cli
//!
//! The library behind the `quadload` command: each subcommand lives in its own module.
//!
//! - [`package`]: `quadload fmu` builds the `.fmu` archives from the compiled shared
//!   libraries and the hand-written model descriptions.

pub mod package;
