//! `quadload simulate` without the `quadload` binary: the CLI's own module
//! (cli/src/simulate_cmd.rs) behind a minimal clap parser. Used by the tests of this crate and
//! handy while the subcommand is not wired.
//!
//! `cargo run -p quadload-master --example simulate -- X.fmu --stop-time 1 --output r.csv`

#[path = "../../../cli/src/simulate_cmd.rs"]
mod simulate_cmd;

use clap::Parser;

#[derive(Parser)]
#[command(name = "simulate", about = "Simulate one FMI 2.0 Co-Simulation FMU")]
struct Cli {
    #[command(flatten)]
    args: simulate_cmd::SimulateArgs,
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    match simulate_cmd::run(&cli.args) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("quadload: error: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
