//! `quadload fmu --out DIR [--reference reference.csv] [--lib-dir DIR]`: every FMU of the
//! project as an FMI 2.0 archive; the controllers embed the reference (checked first), the MPC
//! also the plan's corridor.csv beside it when there is one.

use std::path::PathBuf;

use crate::closed_loop::ReferenceTable;
use crate::error::CliError;
use crate::package;

/// Arguments of `quadload fmu`.
#[derive(clap::Args, Debug, Clone)]
pub struct FmuArgs {
    /// Folder to write the .fmu files into (created if missing).
    #[arg(long, default_value = "out/fmus")]
    pub out: PathBuf,
    /// Folder holding the compiled FMU libraries (default: next to this executable).
    #[arg(long)]
    pub lib_dir: Option<PathBuf>,
    /// Reference table (reference.csv of `quadload plan`) to embed in the controller FMUs; the
    /// corridor.csv beside it, when there is one, goes into the MPC (its obstacle rows).
    #[arg(long)]
    pub reference: Option<PathBuf>,
}

/// Runs `quadload fmu`; returns the archives written.
pub fn run(args: &FmuArgs) -> Result<Vec<PathBuf>, CliError> {
    let reference = args
        .reference
        .as_deref()
        .map(ReferenceTable::load)
        .transpose()?;
    let dirs = package::library_search_dirs(args.lib_dir.as_deref());
    package::write_all(&dirs, &args.out, |spec| {
        reference
            .as_ref()
            .map(|table| table.resources(spec))
            .unwrap_or_default()
    })
}
