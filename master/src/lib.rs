//! # quadload-master
//!
//! The project's co-simulation master for FMI 2.0 FMUs, built on the `fmi` crate: Co-Simulation
//! FMUs stepped, Model Exchange FMUs integrated by the master itself. It runs any conformant
//! FMU (not only this project's) and is meant to give the same trajectories as fmpy.
//!
//! Runs:
//! - [`single`]: one FMU, as `fmpy.simulate_fmu` runs it (start values, input tables, default
//!   experiment, recorded outputs); `quadload simulate X.fmu` in the CLI. One short loop per
//!   interface: Co-Simulation steps, Model Exchange integrates with `exchange`
//!   (crate-private: the physics core's Dormand-Prince over the FMU's states, state events
//!   located on its dense output, step and time events, the event iteration).
//! - [`system`]: systems of FMUs described by SSP 1.0 (`.ssp` / `.ssd`, read by [`ssd`]),
//!   stepped with a fixed communication step, Jacobi (as fmpy's `simulate_ssp`) or
//!   Gauss-Seidel; `quadload simulate X.ssp` in the CLI. A folder: the checked
//!   [`system::structure`], one module per check of `System::open` (components, connections,
//!   parameters), the run.
//!
//! Both run FMUs through one instance layer, `instance` (crate-private): instantiation and its
//! errors, start values before and after `fmi2EnterInitializationMode`, typed value-reference
//! buffers, termination, the fatal-error path; [`input`] (input tables, fmpy's interpolation
//! and input events) sets its values through it. Below it:
//! - [`variable`]: an FMU's model variables and their types, with the standard's defaults;
//! - [`value`]: typed values and their conversion from and to text;
//! - `calls` (crate-private): the thin FMI call wrappers (one typed `fmi2Set*`, status and
//!   function names, a failed call as its name and status);
//! - [`result`]: the recorded rows (in memory, or streamed to their file as they come) and
//!   why a run ended; [`csv`]: their CSV form (`csv_format`, crate-private: its text);
//! - [`archive`]: unpacking FMU and SSP archives within limits of size, count and paths;
//! - [`error`]: [`MasterError`], naming the file, variable, call or time;
//! - [`fmu`]: opening an FMU with clear errors before anything is instantiated;
//! - [`logger`]: FMU log messages on stderr, prefixed with the instance name.
//!
//! What must hold: the modules' `use crate::...` imports form no circle. From the bottom, each
//! layer importing only from those below it: `variable`, `logger`, `archive`; `csv_format`;
//! `result`; `error`; `value`, `fmu`, `ssd`, `csv`; `calls`; `instance`; `input`, `exchange`; `single`, `system`. Inside
//! `system`: `options`, `structure` and `error` at the bottom, then the checks, then the
//! folder's root and `run`.

pub mod archive;
mod calls;
pub mod csv;
mod csv_format;
mod description_text;
pub mod error;
mod exchange;
mod fmi2;
pub mod fmi3;
pub mod fmu;
pub mod input;
pub mod logger;
pub mod result;
pub mod single;
pub mod ssd;
pub mod ssd_write;
pub mod system;
mod unit;
pub mod value;
pub mod variable;

pub use error::MasterError;
pub use fmu::{FmiVersion, Interface};
pub use input::InputTable;
pub use result::{SimulationResult, StopReason};
pub use single::{
    simulate, simulate_checked, simulate_with, simulate_with_progress, CoSimulationMode,
    SimulateOptions, MODEL_EXCHANGE_TOLERANCE,
};
pub use system::{simulate_system, Stepping, System, SystemOptions, Timing};
