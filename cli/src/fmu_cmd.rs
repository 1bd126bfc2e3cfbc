//! `quadload fmu --out DIR [--reference reference.csv]... [--lib-dir DIR]`: every FMU of the
//! project as an FMI 2.0 archive (`DIR/<id>.fmu`) and as an FMI 3.0 one (`DIR/fmi3/<id>.fmu`:
//! one archive holds one description), each reference embedded in the controllers of its
//! vehicle ([`quadload_experiment::references`]).

use std::path::PathBuf;

use quadload_experiment::package::library_search_dirs;
use quadload_experiment::references::{write_fmus, write_fmus_fmi3};

use crate::error::CliError;

/// Arguments of `quadload fmu`.
#[derive(clap::Args, Debug, Clone)]
pub struct FmuArgs {
    /// Folder to write the .fmu files into (created if missing).
    #[arg(long, default_value = "out/fmus")]
    pub out: PathBuf,
    /// Folder holding the compiled FMU libraries (default: next to this executable).
    #[arg(long)]
    pub lib_dir: Option<PathBuf>,
    /// Reference table to embed in the controller FMUs of its vehicle, told by its header:
    /// a load vehicle's (reference.csv of `quadload plan`, `time,y_L,...`) goes into
    /// LqrTracker and MpcTracker, a plain quadrotor's (`time,y,z,phi,...`) into QuadrotorLqr
    /// and QuadrotorMpc; the corridor.csv beside it, when there is one, goes into that
    /// vehicle's MPC (its obstacle rows). Repeat the option for both vehicles.
    #[arg(long)]
    pub reference: Vec<PathBuf>,
}

/// Runs `quadload fmu`; returns the archives written.
pub fn run(args: &FmuArgs) -> Result<Vec<PathBuf>, CliError> {
    let dirs = library_search_dirs(args.lib_dir.as_deref());
    let mut written = write_fmus(&dirs, &args.out, &args.reference)?;
    written.extend(write_fmus_fmi3(&dirs, &args.out, &args.reference)?);
    Ok(written)
}
