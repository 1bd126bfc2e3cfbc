//! # quadload-master
//!
//! The project's co-simulation master for FMI 2.0 Co-Simulation FMUs, built on the `fmi`
//! crate. It runs any conformant FMU (not only this project's) and is meant to give the same
//! trajectories as fmpy.
//!
//! - [`single`]: one FMU, as `fmpy.simulate_fmu` runs it (start values, input tables, default
//!   experiment, recorded outputs); `quadload simulate X.fmu` in the CLI.
//! - [`fmu`]: opening an FMU with clear errors before anything is instantiated.
//! - [`input`]: input tables and fmpy's interpolation and input events.
//! - [`result`]: the recorded rows and their CSV form.
//! - [`logger`]: FMU log messages on stderr, prefixed with the instance name.
//!
//! - [`system`]: systems of FMUs described by SSP 1.0 (`.ssp` / `.ssd`, read by [`ssd`]),
//!   stepped with a fixed communication step, Jacobi (as fmpy's `simulate_ssp`) or
//!   Gauss-Seidel; `quadload simulate X.ssp` in the CLI.

pub mod error;
pub mod fmu;
pub mod input;
pub mod logger;
pub mod result;
pub mod single;
pub mod ssd;
pub mod system;

pub use error::MasterError;
pub use input::InputTable;
pub use result::{SimulationResult, StopReason};
pub use single::{simulate, simulate_with_progress, SimulateOptions};
pub use system::{simulate_system, Stepping, System, SystemOptions, Timing};
