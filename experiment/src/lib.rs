//! # quadload-experiment
//!
//! The experiment engine: what the `quadload` command, the Python package and the benches
//! fly, without a command line.
//!
//! - [`closed_loop`]: a plant + tracking controller loop as a value (controller, reference,
//!   parameters, limits, link, recorded outputs) that writes the SSP 1.0 package;
//! - [`package`]: the `.fmu` archives from the compiled shared libraries and the hand-written
//!   model descriptions; [`references`]: every FMU, each reference embedded in the
//!   controllers of its vehicle;
//! - [`planning`]: a scenario file of any vehicle planned into a folder;
//! - [`flight`]: a closed loop flown by the project's master;
//! - [`metrics`]: what a flight is judged by (load error, time at a limit, slack time, every
//!   body's least clearance of the flown states, the MPC's solve times);
//! - [`sweep`]: robustness campaigns, flown on this machine's cores or on a dask cluster;
//! - [`demo`]: the paper's experiments as data, flown, drawn and reported;
//! - [`error`]: the one error type, whose messages name the file, the option or field and
//!   what was expected.
//!
//! What must hold: nothing here prints; progress lines go to the caller's [`Progress`] and
//! results come back as values. The import graph has no circle: `closed_loop` and `package`
//! know nothing of flights, `flight` and `metrics` nothing of sweeps or the demo, and the
//! sweep and the demo share only what lies below them (the figures' [`font`]).

pub mod closed_loop;
pub mod demo;
pub mod error;
pub mod flight;
pub mod font;
pub mod metrics;
pub mod package;
pub mod package_fmi3;
pub mod planning;
pub(crate) mod plots;
pub mod references;
pub mod sweep;

pub use error::ExperimentError;

/// Where the engine's progress lines go, one line per call (no line break): the `quadload`
/// command prints them on stderr after its subcommand's name, the Python package when not
/// quiet; [`quiet`] drops them. Called from the sweep's threads, hence `Sync`.
pub type Progress<'a> = &'a (dyn Fn(&str) + Sync);

/// The [`Progress`] that drops every line.
pub fn quiet(_line: &str) {}
