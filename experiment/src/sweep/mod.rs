//! Robustness campaigns (`quadload sweep SWEEP.toml --out DIR`): thousands of closed-loop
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
pub mod estimate_band;
pub mod execute;
pub mod figures;
pub mod file;
pub mod parquet;
pub mod table;

use std::path::{Path, PathBuf};

use quadload_physics::Link;
use quadload_planner::plan::{plan, PlanOptions};
use quadload_planner::scenario::Scenario;

use crate::closed_loop::{
    ClosedLoop, Controller, Estimation, ReferenceTable, Variant, QP_SOLVE_TIME,
};
use crate::error::ExperimentError;
use crate::package;
use crate::Progress;
use design::RunSpec;
use execute::{Prepared, RunOutcome};
use file::SweepFile;

/// What a sweep wrote.
pub struct SweepOutput {
    pub rows: Vec<RunOutcome>,
    pub results_csv: PathBuf,
    pub summary_md: PathBuf,
    pub wall_seconds: f64,
    /// What the outputs lack (the figures' font).
    pub warnings: Vec<String>,
}

fn write(path: &Path, text: &str) -> Result<(), ExperimentError> {
    std::fs::write(path, text).map_err(|e| ExperimentError::io(path, e))
}

/// The scenario, its reference table (planned, or read from the file's `reference`) and
/// each controller's closed-loop package in `out/packages`.
pub fn prepare(
    file: &SweepFile,
    out: &Path,
    lib_dirs: &[PathBuf],
    progress: Progress<'_>,
) -> Result<Prepared, ExperimentError> {
    let scenario_text = std::fs::read_to_string(&file.scenario)
        .map_err(|e| ExperimentError::io(&file.scenario, e))?;
    let scenario = Scenario::from_str(&scenario_text, &file.scenario.display().to_string())?;
    let table = match &file.reference {
        Some(path) => ReferenceTable::load(path)?,
        None => {
            progress(&format!("planning {}", file.scenario.display()));
            let planned =
                plan(&scenario, &PlanOptions::default()).map_err(|e| ExperimentError::Plan {
                    scenario: file.scenario.display().to_string(),
                    message: e.to_string(),
                })?;
            if let Some(reason) = planned.summary.rejection(Link::Cable) {
                return Err(ExperimentError::Rejected {
                    scenario: file.scenario.clone(),
                    reason,
                    hint: "",
                });
            }
            let corridor = quadload_planner::corridor::corridor(&scenario, &planned.trajectory)
                .map_err(|e| ExperimentError::Plan {
                    scenario: file.scenario.display().to_string(),
                    message: e.to_string(),
                })?
                .to_csv();
            let mut table = ReferenceTable::from_reference(planned.reference(), &scenario.params);
            let dir = out.join("plan");
            std::fs::create_dir_all(&dir).map_err(|e| ExperimentError::io(&dir, e))?;
            write(&dir.join("reference.csv"), &table.csv)?;
            write(&dir.join(crate::closed_loop::CORRIDOR_FILE), &corridor)?;
            table.corridor = Some(corridor);
            table
        }
    };
    let dir = out.join("packages");
    std::fs::create_dir_all(&dir).map_err(|e| ExperimentError::io(&dir, e))?;
    let mut packages = Vec::new();
    for (controller, estimation) in file.loops() {
        // The estimate's loops in packages/, the others each in a folder of their own.
        let dir = match estimation {
            Estimation::Estimate => dir.clone(),
            other => dir.join(other.name()),
        };
        let closed_loop = ClosedLoop {
            estimation,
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
        packages.push((
            (controller, estimation),
            closed_loop.write_ssp(&dir, lib_dirs)?,
        ));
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
        progress: Progress<'_>,
    ) -> Result<Campaign, ExperimentError> {
        let file = SweepFile::load(sweep)?;
        std::fs::create_dir_all(out).map_err(|e| ExperimentError::io(out, e))?;
        let lib_dirs = package::library_search_dirs(lib_dir);
        let prepared = prepare(&file, out, &lib_dirs, progress)?;
        Ok(Campaign {
            runs: design::runs(&file),
            file,
            prepared,
            out: out.to_path_buf(),
        })
    }

    /// Flies every run on `threads` threads of this process (at least 1).
    pub fn fly_here(
        &self,
        threads: usize,
        progress: Progress<'_>,
    ) -> Result<Vec<RunOutcome>, ExperimentError> {
        progress(&format!("{} runs on {threads} threads", self.runs.len()));
        execute::execute(&self.file, &self.prepared, &self.runs, threads, progress)
    }

    /// Flies every run on the dask.distributed cluster whose scheduler is at `address`, in
    /// chunks of `chunk` runs (default: the driver's choice) (see `cluster`); `quiet`
    /// silences the driver.
    pub fn fly_on_dask(
        &self,
        address: &str,
        chunk: Option<usize>,
        quiet: bool,
    ) -> Result<Vec<RunOutcome>, ExperimentError> {
        cluster::fly(self, address, chunk, quiet)
    }

    /// Everything another process needs to fly the runs ([`bundle`]).
    pub fn bundle(&self) -> Result<Vec<u8>, ExperimentError> {
        bundle::write(&self.file, &self.prepared)
    }

    /// Writes the outputs of `rows` (every run, in run order), flown in `flying_seconds`.
    pub fn finish(
        &self,
        rows: Vec<RunOutcome>,
        flying_seconds: f64,
    ) -> Result<SweepOutput, ExperimentError> {
        let out = &self.out;
        let results_csv = out.join("results.csv");
        write(&results_csv, &table::results_csv(&rows))?;
        write(&out.join("timings.csv"), &table::timings_csv(&rows))?;
        for (name, bytes) in [
            ("results.parquet", parquet::results_parquet(&rows)?),
            ("timings.parquet", parquet::timings_parquet(&rows)?),
        ] {
            let path = out.join(name);
            std::fs::write(&path, bytes).map_err(|e| ExperimentError::io(&path, e))?;
        }
        let (json, md) = table::summary(&self.file, &rows, flying_seconds);
        let summary_md = out.join("summary.md");
        write(&summary_md, &md)?;
        let text = serde_json::to_string_pretty(&json).unwrap_or_default();
        write(&out.join("summary.json"), &text)?;
        let warnings = match crate::font::init_font() {
            Ok(()) => Vec::new(),
            Err(warning) => vec![warning.to_string()],
        };
        figures::write(&self.file, &rows, &out.join("figures"))?;
        Ok(SweepOutput {
            rows,
            results_csv,
            summary_md,
            wall_seconds: flying_seconds,
            warnings,
        })
    }
}
