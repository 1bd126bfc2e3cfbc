//! `quadload sweep SWEEP.toml --out DIR`: a robustness campaign, thousands of closed-loop
//! flights of one plan with varied load mass, rotor limits, start offsets, sensor noise and
//! gusts, on every core of one machine or on a dask cluster (issue 14).
//!
//! The scenario is planned once (or its `reference` table read), each controller's closed
//! loop is packaged once (`DIR/packages/*.ssp`, ours: offset-free tracking, the MPC with the
//! plan's corridor), and every thread flies its share of the runs through sessions of our
//! master that instantiate the FMUs once and reset them between runs. Results: see
//! [`table`], [`parquet`] and [`figures`]; the file format: see [`file`]; the run list: see
//! [`design`]; runs flown by other processes (dask workers): see [`bundle`] and `cluster`.
//!
//! What must hold (cli/tests/sweep.rs): the same file gives the same `results.csv`, byte for
//! byte, with 1 and with several threads; each run's row equals a run of the same closed loop
//! flown alone; a bad file is refused naming the field.

pub mod bundle;
mod cluster;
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
use design::RunSpec;
use execute::{Prepared, RunOutcome};
use file::SweepFile;

#[derive(clap::Args, Debug, Clone)]
pub struct SweepArgs {
    /// The sweep file (TOML; see `scenarios/sweeps/README.md`).
    pub sweep: PathBuf,
    /// Output folder: results.csv and .parquet, timings.csv and .parquet, summary.json,
    /// summary.md, figures/, the plan and the packages.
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
    /// Fly the runs on the dask.distributed cluster whose scheduler is at ADDRESS
    /// (`tcp://host:8786`) instead of this machine's cores: the Python package's driver
    /// (`python -m quadload.dask_sweep`, from `QUADLOAD_PYTHON`, else the `.venv` beside the
    /// working folder, else `python3`) hands the workers chunks of runs.
    #[arg(long, value_name = "ADDRESS")]
    pub dask: Option<String>,
    /// Runs per dask task (default: about four tasks per worker thread, at most 50 runs).
    #[arg(long, requires = "dask")]
    pub chunk: Option<usize>,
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
    let scenario_text =
        std::fs::read_to_string(&file.scenario).map_err(|e| CliError::io(&file.scenario, e))?;
    let scenario = Scenario::from_str(&scenario_text, &file.scenario.display().to_string())?;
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
            free_inputs: match &file.gust {
                Some(gust) => execute::gust_inputs(gust).map(String::from).to_vec(),
                None => Vec::new(),
            },
            variant: Some(Variant::Ours),
            ..ClosedLoop::new(controller, table.clone())
        };
        packages.push((controller, closed_loop.write_ssp(&dir, lib_dirs)?));
    }
    Ok(Prepared {
        scenario,
        scenario_text,
        table,
        packages,
    })
}

/// A sweep ready to fly: the checked file, its prepared closed loops and its run list, with
/// the folder its outputs go to.
pub struct Campaign {
    pub file: SweepFile,
    pub prepared: Prepared,
    pub runs: Vec<RunSpec>,
    pub out: PathBuf,
}

impl Campaign {
    /// Reads the sweep file, plans its scenario (or reads its reference) and packages each
    /// controller's closed loop into `out` (`plan/`, `packages/`).
    pub fn prepare(
        sweep: &Path,
        out: &Path,
        lib_dir: Option<&Path>,
        quiet: bool,
    ) -> Result<Campaign, CliError> {
        let file = SweepFile::load(sweep)?;
        std::fs::create_dir_all(out).map_err(|e| CliError::io(out, e))?;
        let lib_dirs = package::library_search_dirs(lib_dir);
        let prepared = prepare(&file, out, &lib_dirs, quiet)?;
        Ok(Campaign {
            runs: design::runs(&file),
            file,
            prepared,
            out: out.to_path_buf(),
        })
    }

    /// Flies every run on `threads` threads of this process.
    pub fn fly_here(&self, threads: usize, progress: bool) -> Result<Vec<RunOutcome>, CliError> {
        if progress {
            eprintln!("sweep: {} runs on {threads} threads", self.runs.len());
        }
        execute::execute(&self.file, &self.prepared, &self.runs, threads, progress)
    }

    /// Everything another process needs to fly the runs ([`bundle`]).
    pub fn bundle(&self) -> Result<Vec<u8>, CliError> {
        bundle::write(&self.file, &self.prepared)
    }

    /// Writes the outputs of `rows` (every run, in run order), flown in `flying_seconds`.
    pub fn finish(
        &self,
        rows: Vec<RunOutcome>,
        flying_seconds: f64,
    ) -> Result<SweepOutput, CliError> {
        let out = &self.out;
        let results_csv = out.join("results.csv");
        write(&results_csv, &table::results_csv(&rows))?;
        write(&out.join("timings.csv"), &table::timings_csv(&rows))?;
        for (name, bytes) in [
            ("results.parquet", parquet::results_parquet(&rows)?),
            ("timings.parquet", parquet::timings_parquet(&rows)?),
        ] {
            let path = out.join(name);
            std::fs::write(&path, bytes).map_err(|e| CliError::io(&path, e))?;
        }
        let (json, md) = table::summary(&self.file, &rows, flying_seconds);
        let summary_md = out.join("summary.md");
        write(&summary_md, &md)?;
        let text = serde_json::to_string_pretty(&json).unwrap_or_default();
        write(&out.join("summary.json"), &text)?;
        figures::write(&self.file, &rows, &out.join("figures"))?;
        Ok(SweepOutput {
            rows,
            results_csv,
            summary_md,
            wall_seconds: flying_seconds,
        })
    }
}

/// Runs the sweep of `args` (see the module documentation).
pub fn run(args: &SweepArgs) -> Result<SweepOutput, CliError> {
    let t0 = Instant::now();
    if args.threads == Some(0) {
        return Err(CliError::BadOption {
            option: "--threads",
            value: "0".into(),
            expected: "must be at least 1".into(),
        });
    }
    if args.chunk == Some(0) {
        return Err(CliError::BadOption {
            option: "--chunk",
            value: "0".into(),
            expected: "must be at least 1 run".into(),
        });
    }
    let campaign = Campaign::prepare(&args.sweep, &args.out, args.lib_dir.as_deref(), args.quiet)?;
    let flying = Instant::now();
    let rows = match &args.dask {
        None => {
            let threads = args
                .threads
                .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
            campaign.fly_here(threads, !args.quiet)?
        }
        Some(address) => cluster::fly(&campaign, address, args.chunk, args.quiet)?,
    };
    let mut output = campaign.finish(rows, flying.elapsed().as_secs_f64())?;
    output.wall_seconds = t0.elapsed().as_secs_f64();
    Ok(output)
}
