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
    Fmu(quadload_cli::fmu_cmd::FmuArgs),
    /// Simulate one FMI 2.0 Co-Simulation FMU (as fmpy's simulate) or an SSP system of FMUs
    /// (.ssp, .ssd) with the project's own master.
    Simulate(quadload_cli::simulate_cmd::SimulateArgs),
    /// Write the closed loop plant + controller (LQR or MPC) as an SSP 1.0 package.
    Ssp(quadload_cli::ssp_cmd::SspArgs),
    /// The paper's experiments end to end: plan, package, fly with LQR and MPC, figures, report.
    Demo(quadload_cli::demo::DemoArgs),
    /// Plan a minimum-time, collision-free trajectory (OBCA + IPOPT) and write reference.csv.
    Plan {
        /// Scenario file (TOML), e.g. scenarios/window.toml.
        scenario: PathBuf,
        /// Folder for reference.csv, reference.txt (CombiTimeTable) and plan.json.
        #[arg(long, default_value = "out/plan")]
        out: PathBuf,
        /// When the plan is not accepted, still write the trajectory as reference.partial.csv.
        #[arg(long)]
        keep_partial: bool,
        /// No progress lines.
        #[arg(long, short)]
        quiet: bool,
        /// Write IPOPT's full log (print level 5) to this file.
        #[arg(long)]
        ipopt_log: Option<PathBuf>,
        /// IPOPT's console print level (0 quiet .. 12).
        #[arg(long)]
        print_level: Option<i32>,
        /// Impose collision constraints at knots only (not also at interval midpoints).
        #[arg(long)]
        no_midpoints: bool,
        /// Extra IPOPT option NAME=VALUE (repeatable).
        #[arg(long = "ipopt", value_name = "NAME=VALUE")]
        ipopt_options: Vec<String>,
        /// Also write the NLP (layout, bounds, warm start) as JSON (used by bench/casadi_window.py).
        #[arg(long)]
        export_nlp: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Demo(args) => quadload_cli::demo::run(&args)
            .map(|r| {
                println!("wrote {}", r.report_md.display());
                println!("wrote {}", r.report_html.display());
                eprintln!("demo: wall time {:.2} s", r.wall_seconds);
            })
            .map_err(|e| e.to_string()),
        Command::Simulate(args) => {
            quadload_cli::simulate_cmd::run(&args).map_err(|e| e.to_string())
        }
        Command::Ssp(args) => quadload_cli::ssp_cmd::run(&args)
            .map(|p| println!("wrote {}", p.display()))
            .map_err(|e| e.to_string()),
        Command::Plan {
            scenario,
            out,
            keep_partial,
            quiet,
            ipopt_log,
            print_level,
            no_midpoints,
            ipopt_options,
            export_nlp,
        } => quadload_cli::plan_cmd::run(&quadload_cli::plan_cmd::PlanArgs {
            scenario: &scenario,
            out: &out,
            keep_partial,
            quiet,
            ipopt_log: ipopt_log.as_deref(),
            print_level,
            no_midpoints,
            ipopt_options: &ipopt_options,
            export_nlp: export_nlp.as_deref(),
        }),
        Command::Fmu(args) => quadload_cli::fmu_cmd::run(&args)
            .map(|written| {
                for path in written {
                    println!("wrote {}", path.display());
                }
            })
            .map_err(|e| e.to_string()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("quadload: error: {e}");
            ExitCode::FAILURE
        }
    }
}
