//! `quadload demo [--out DIR] [--scenario NAME]`: the paper's experiments end to end
//! ([`quadload_experiment::demo`]), one progress line per stage on stderr.

use std::path::PathBuf;

use quadload_experiment::demo::{self, DemoOptions, DemoReport};

use crate::error::CliError;

/// Arguments of `quadload demo`.
#[derive(clap::Args, Debug, Clone)]
pub struct DemoArgs {
    /// Folder for everything the demo writes (created if missing).
    #[arg(long, default_value = "out/demo")]
    pub out: PathBuf,
    /// Only this scenario (window, inverted_pendulum or triangles; default: all three).
    #[arg(long)]
    pub scenario: Option<String>,
    /// Folder holding the scenario files NAME.toml.
    #[arg(long, default_value = "scenarios")]
    pub scenarios_dir: PathBuf,
    /// Folder holding the compiled FMU libraries (default: next to this executable).
    #[arg(long)]
    pub lib_dir: Option<PathBuf>,
    /// Do not draw the animated GIFs of the flights.
    #[arg(long)]
    pub no_gif: bool,
}

/// Runs `quadload demo`; `worker_program` solves the plans' starts (`PROGRAM plan-worker`).
pub fn run(args: &DemoArgs, worker_program: Option<PathBuf>) -> Result<DemoReport, CliError> {
    let options = DemoOptions {
        out: args.out.clone(),
        scenario: args.scenario.clone(),
        scenarios_dir: args.scenarios_dir.clone(),
        lib_dir: args.lib_dir.clone(),
        no_gif: args.no_gif,
        worker_program,
    };
    let report = demo::run(&options, &|line: &str| eprintln!("demo: {line}"))?;
    println!("wrote {}", report.report_md.display());
    println!("wrote {}", report.report_html.display());
    eprintln!("demo: wall time {:.2} s", report.wall_seconds);
    Ok(report)
}
