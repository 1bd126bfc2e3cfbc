//! `quadload sweep SWEEP.toml --out DIR`: a robustness campaign, thousands of closed-loop
//! flights of one plan with varied load mass, rotor limits and start offsets, on every core of
//! one machine (issue 14; the disturbances, the Python package and dask are still to come).
//!
//! The scenario is planned once (or its `reference` table read), each controller's closed
//! loop is packaged once (`DIR/packages/*.ssp`, ours: offset-free tracking, the MPC with the
//! plan's corridor), and every thread flies its share of the runs through sessions of our
//! master that instantiate the FMUs once and reset them between runs. Results: see
//! [`table`] and [`figures`]; the file format: see [`file`]; the run list: see [`design`].
//!
//! What must hold (cli/tests/sweep.rs): the same file gives the same `results.csv`, byte for
//! byte, with 1 and with several threads; each run's row equals a run of the same closed loop
//! flown alone; a bad file is refused naming the field.

pub mod design;
pub mod execute;
pub mod figures;
pub mod file;
pub mod parquet;
pub mod table;

use std::path::{Path, PathBuf};
use std::time::Instant;

use quadload_physics::Link;
use quadload_planner::plan::{plan, PlanOptions};
use quadload_planner::scenario::Scenario;

use crate::closed_loop::{ClosedLoop, Controller, ReferenceTable, Variant, QP_SOLVE_TIME};
use crate::error::CliError;
use crate::package;
use execute::{Prepared, RunOutcome};
use file::SweepFile;

#[derive(clap::Args, Debug, Clone)]
pub struct SweepArgs {
    /// The sweep file (TOML; see `scenarios/sweeps/README.md`).
    pub sweep: PathBuf,
    /// Output folder: results.csv, timings.csv, summary.json, summary.md, the plan and the
    /// packages.
    #[arg(long, default_value = "out/sweep")]
    pub out: PathBuf,
    /// Threads (default: every core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Folder with the compiled FMU libraries (default: target/release next to the binary).
    #[arg(long)]
    pub lib_dir: Option<PathBuf>,
    /// No progress lines.
    #[arg(long)]
    pub quiet: bool,
}

/// What a sweep wrote.
pub struct SweepOutput {
    pub rows: Vec<RunOutcome>,
    pub results_csv: PathBuf,
    pub summary_md: PathBuf,
    pub wall_seconds: f64,
}

fn write(path: &Path, text: &str) -> Result<(), CliError> {
    std::fs::write(path, text).map_err(|e| CliError::io(path, e))
}

/// The scenario, its reference table (planned, or read from the file's `reference`) and
/// each controller's closed-loop package in `out/packages`.
pub fn prepare(
    file: &SweepFile,
    out: &Path,
    lib_dirs: &[PathBuf],
    quiet: bool,
) -> Result<Prepared, CliError> {
    let scenario = Scenario::load(&file.scenario)?;
    let table = match &file.reference {
        Some(path) => ReferenceTable::load(path)?,
        None => {
            if !quiet {
                eprintln!("sweep: planning {}", file.scenario.display());
            }
            let planned = plan(&scenario, &PlanOptions::default()).map_err(|e| CliError::Plan {
                scenario: file.scenario.display().to_string(),
                message: e.to_string(),
            })?;
            if let Some(reason) = planned.summary.rejection(Link::Cable) {
                return Err(CliError::Rejected {
                    scenario: file.scenario.clone(),
                    reason,
                    hint: "",
                });
            }
            let corridor = quadload_planner::corridor::corridor(&scenario, &planned.trajectory)
                .map_err(|e| CliError::Plan {
                    scenario: file.scenario.display().to_string(),
                    message: e.to_string(),
                })?
                .to_csv();
            let mut table = ReferenceTable::from_reference(planned.reference(), &scenario.params);
            let dir = out.join("plan");
            std::fs::create_dir_all(&dir).map_err(|e| CliError::io(&dir, e))?;
            write(&dir.join("reference.csv"), &table.csv)?;
            write(&dir.join(crate::closed_loop::CORRIDOR_FILE), &corridor)?;
            table.corridor = Some(corridor);
            table
        }
    };
    let dir = out.join("packages");
    std::fs::create_dir_all(&dir).map_err(|e| CliError::io(&dir, e))?;
    let mut packages = Vec::new();
    for &controller in &file.controllers {
        let closed_loop = ClosedLoop {
            plant_m_l: Some(scenario.params.m_l),
            f_min: scenario.bounds.f_min,
            f_max: scenario.bounds.f_max,
            extra_outputs: match controller {
                Controller::Mpc => vec![QP_SOLVE_TIME.to_string()],
                Controller::Lqr => Vec::new(),
            },
            variant: Some(Variant::Ours),
            ..ClosedLoop::new(controller, table.clone())
        };
        packages.push((controller, closed_loop.write_ssp(&dir, lib_dirs)?));
    }
    Ok(Prepared {
        scenario,
        table,
        packages,
    })
}

/// Runs the sweep of `args` (see the module documentation).
pub fn run(args: &SweepArgs) -> Result<SweepOutput, CliError> {
    let t0 = Instant::now();
    let file = SweepFile::load(&args.sweep)?;
    if args.threads == Some(0) {
        return Err(CliError::BadOption {
            option: "--threads",
            value: "0".into(),
            expected: "must be at least 1".into(),
        });
    }
    std::fs::create_dir_all(&args.out).map_err(|e| CliError::io(&args.out, e))?;
    let lib_dirs = package::library_search_dirs(args.lib_dir.as_deref());
    let prepared = prepare(&file, &args.out, &lib_dirs, args.quiet)?;
    let runs = design::runs(&file);
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if !args.quiet {
        eprintln!("sweep: {} runs on {threads} threads", runs.len());
    }
    let flying = Instant::now();
    let rows = execute::execute(&file, &prepared, &runs, threads, !args.quiet)?;
    let flying_seconds = flying.elapsed().as_secs_f64();
    let results_csv = args.out.join("results.csv");
    write(&results_csv, &table::results_csv(&rows))?;
    write(&args.out.join("timings.csv"), &table::timings_csv(&rows))?;
    for (name, bytes) in [
        ("results.parquet", parquet::results_parquet(&rows)?),
        ("timings.parquet", parquet::timings_parquet(&rows)?),
    ] {
        let path = args.out.join(name);
        std::fs::write(&path, bytes).map_err(|e| CliError::io(&path, e))?;
    }
    let (json, md) = table::summary(&file, &rows, flying_seconds);
    let summary_md = args.out.join("summary.md");
    write(&summary_md, &md)?;
    let text = serde_json::to_string_pretty(&json).unwrap_or_default();
    write(&args.out.join("summary.json"), &text)?;
    figures::write(&file, &rows, &args.out.join("figures"))?;
    Ok(SweepOutput {
        rows,
        results_csv,
        summary_md,
        wall_seconds: t0.elapsed().as_secs_f64(),
    })
}
