//! `quadload`: plan, package and fly the quadrotor-with-load experiments.

use std::process::ExitCode;

use clap::{Parser, Subcommand};
use quadload_cli::*;

mod view_cmd;
mod worlds_cmd;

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
    /// Build the FMI 2.0 archives (QuadLoadPlant.fmu, ...) into a folder, and the FMI 3.0
    /// ones into its fmi3/.
    Fmu(fmu_cmd::FmuArgs),
    /// Simulate one FMU, FMI 2.0 or 3.0, Co-Simulation or Model Exchange (as fmpy's simulate),
    /// or an SSP system of FMUs (.ssp, .ssd; SSP 1.0 or 2.0) with the project's own master.
    Simulate(simulate_cmd::SimulateArgs),
    /// Write the closed loop plant + controller (LQR or MPC) as an SSP 1.0 package.
    Ssp(ssp_cmd::SspArgs),
    /// The paper's experiments end to end: plan, package, fly with LQR and MPC, figures, report.
    Demo(demo_cmd::DemoArgs),
    /// Plan a minimum-time, collision-free trajectory (OBCA + IPOPT) and write reference.csv.
    Plan(plan_cmd::PlanArgs),
    /// A robustness campaign: many closed-loop flights with varied load mass, rotor limits and
    /// start offsets on every core (sweep file: scenarios/sweeps/README.md).
    Sweep(sweep_cmd::SweepArgs),
    /// A flight's result (its CSV, with its reference and scenario) as an interactive page.
    View(view_cmd::ViewArgs),
    /// Seeded worlds (windows, ceilings, walls, pillars, triangles, staircases, corridors)
    /// written as scenario files.
    Worlds(worlds_cmd::WorldsArgs),
    /// Solve one warm start of a plan: a job (JSON) on stdin, the result on stdout. `quadload
    /// plan` and `quadload demo` run it as child processes, two starts at a time.
    #[command(hide = true)]
    PlanWorker,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // Starts of a plan are solved in child processes running this executable.
    let me = std::env::current_exe().ok();
    let result = match cli.command {
        Command::View(args) => return view_cmd::main(&args),
        Command::Worlds(args) => worlds_cmd::run(&args).map(|written| {
            for path in written {
                println!("wrote {}", path.display());
            }
        }),
        Command::Fmu(args) => fmu_cmd::run(&args).map(|written| {
            for path in written {
                println!("wrote {}", path.display());
            }
        }),
        Command::Simulate(args) => simulate_cmd::run(&args),
        Command::Ssp(args) => ssp_cmd::run(&args).map(|p| println!("wrote {}", p.display())),
        Command::Demo(args) => demo_cmd::run(&args, me).map(|_| ()),
        Command::Plan(mut args) => {
            args.worker_program = me;
            plan_cmd::run(&args)
        }
        Command::Sweep(args) => sweep_cmd::run(&args).map(|_| ()),
        Command::PlanWorker => plan_cmd::run_worker(),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("quadload: error: {e}");
            ExitCode::FAILURE
        }
    }
}
