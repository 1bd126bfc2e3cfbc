//! `quadload`: plan, package and fly the quadrotor-with-load experiments.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "quadload",
    version,
    about = "Planar quadrotor with a cable-suspended load: FMUs, planning and tracking"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Build the FMI 2.0 Co-Simulation archives (QuadLoadPlant.fmu, ...) into a folder.
    Fmu {
        /// Folder to write the .fmu files into (created if missing).
        #[arg(long, default_value = "out/fmus")]
        out: PathBuf,
        /// Folder holding the compiled FMU libraries (default: next to this executable).
        #[arg(long)]
        lib_dir: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Fmu { out, lib_dir } => quadload_cli::package::write_all(lib_dir.as_deref(), &out)
            .map(|written| {
                for p in written {
                    println!("wrote {}", p.display());
                }
            }),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("quadload: error: {e}");
            ExitCode::FAILURE
        }
    }
}
