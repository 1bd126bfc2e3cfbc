//! Flying a closed loop: packaged as SSP, run by the project's master, recorded.
//!
//! What must hold: every flight of the demo and of the progression is stepped alike:
//! Gauss-Seidel in the package's connection order (the tracker first, so its command reaches
//! the plant without delay), at the given communication step, from the reference's start
//! until [`AFTER_REFERENCE`] past its end; a sweep's runs are stepped the same way at the
//! sweep file's step and span (`sweep::execute::run_options`).

use std::path::{Path, PathBuf};

use quadload_master::{SimulationResult, Stepping, System, SystemOptions};

use crate::closed_loop::{ClosedLoop, AFTER_REFERENCE};
use crate::closed_loop::{Controller, Variant};
use crate::error::ExperimentError;

/// A flight as the master recorded it.
pub struct Flight {
    pub controller: Controller,
    pub variant: Variant,
    pub result: SimulationResult,
}

/// Flies `closed_loop` under the project's master: packaged into `ssp_dir`, Gauss-Seidel
/// (the tracker first), `step`, from the reference's start until [`AFTER_REFERENCE`] after
/// its end; the master's columns go to `csv`. Returns the run and the package's path.
pub fn fly_closed_loop<const NX: usize, const NU: usize>(
    closed_loop: &ClosedLoop<NX, NU>,
    ssp_dir: &Path,
    csv: &Path,
    lib_dirs: &[PathBuf],
    step: f64,
) -> Result<(SimulationResult, PathBuf), ExperimentError> {
    let reference = &closed_loop.reference.reference;
    let stop = reference.end_time() + AFTER_REFERENCE;
    let ssp = closed_loop.write_ssp(ssp_dir, lib_dirs)?;
    let simulation_error = |e: quadload_master::MasterError| ExperimentError::Simulation {
        path: ssp.clone(),
        message: e.to_string(),
    };
    let system = System::open(&ssp).map_err(simulation_error)?;
    let result = system
        .simulate(
            &SystemOptions {
                start_time: Some(reference.start_time()),
                stop_time: Some(stop),
                step: Some(step),
                stepping: Stepping::GaussSeidel,
                debug_logging: false,
                stream_to: None,
            },
            &mut |_, _| {},
        )
        .map_err(simulation_error)?;
    let file = std::fs::File::create(csv).map_err(|e| ExperimentError::io(csv, e))?;
    result
        .write_csv_to(std::io::BufWriter::new(file))
        .map_err(|e| ExperimentError::io(csv, e))?;
    Ok((result, ssp))
}
