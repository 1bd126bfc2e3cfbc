//! `quadload`: plan, package and fly the quadrotor-with-load experiments.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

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
    /// Build the FMI 2.0 Co-Simulation archives (QuadLoadPlant.fmu, ...) into a folder.
    Fmu(quadload_cli::fmu_cmd::FmuArgs),
    /// Simulate one FMI 2.0 Co-Simulation FMU (as fmpy's simulate) or an SSP system of FMUs
    /// (.ssp, .ssd) with the project's own master.
    Simulate(quadload_cli::simulate_cmd::SimulateArgs),
    /// Write the closed loop plant + controller (LQR or MPC) as an SSP 1.0 package.
    Ssp(quadload_cli::ssp_cmd::SspArgs),
    /// The paper's experiments end to end: plan, package, fly with LQR and MPC, figures, report.
    Demo(quadload_cli::demo::DemoArgs),
    /// Plan a minimum-time, collision-free trajectory (OBCA + IPOPT) and write reference.csv.
    Plan(quadload_cli::plan_cmd::PlanArgs),
    /// A robustness campaign: many closed-loop flights with varied load mass, rotor limits and
    /// start offsets on every core (sweep file: scenarios/sweeps/README.md).
    Sweep(quadload_cli::sweep::SweepArgs),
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
        Command::Sweep(args) => quadload_cli::sweep::run(&args).map(|r| {
            println!("wrote {}", r.results_csv.display());
            println!(
                "wrote {}",
                r.results_csv.with_file_name("results.parquet").display()
            );
            println!("wrote {}", r.summary_md.display());
            let ok = r.rows.iter().filter(|row| row.success).count();
            eprintln!(
                "sweep: {ok} of {} runs succeeded; wall time {:.2} s",
                r.rows.len(),
                r.wall_seconds
            );
        }),
        Command::Demo(mut args) => {
            args.worker_program = me;
            quadload_cli::demo::run(&args).map(|r| {
                println!("wrote {}", r.report_md.display());
                println!("wrote {}", r.report_html.display());
                eprintln!("demo: wall time {:.2} s", r.wall_seconds);
            })
        }
        Command::Simulate(args) => quadload_cli::simulate_cmd::run(&args),
        Command::Ssp(args) => {
            quadload_cli::ssp_cmd::run(&args).map(|p| println!("wrote {}", p.display()))
        }
        Command::Plan(mut args) => {
            args.worker_program = me;
            quadload_cli::plan_cmd::run(&args)
        }
        Command::Worlds(args) => worlds_cmd::run(&args).map(|written| {
            for path in written {
                println!("wrote {}", path.display());
            }
        }),
        Command::PlanWorker => quadload_cli::plan_cmd::run_worker(),
        Command::Fmu(args) => quadload_cli::fmu_cmd::run(&args).map(|written| {
            for path in written {
                println!("wrote {}", path.display());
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
