//! Planning a scenario file into a folder, for any vehicle: what `quadload plan` and the
//! Python package's `plan` do after their arguments, and what the demo plans with.
//!
//! What must hold: the scenario file is read once and its text is what worker processes get
//! (`quadload plan-worker` reads the scenario from it, so a worker never sees another file);
//! a plan that is not accepted writes `plan.json` (and, when asked, the trajectory as
//! `reference.partial.csv`) but no reference, and is an error naming the scenario file.

use std::path::{Path, PathBuf};

use quadload_planner::output::{write_plan, Written};
use quadload_planner::plan::{plan, PlanOptions};
use quadload_planner::scenario::{AnyScenario, ForVehicle, Scenario};
use quadload_planner::vehicle::PlannedVehicle;
use quadload_planner::worker::WorkerCommand;

use crate::error::ExperimentError;
use crate::Progress;

/// The worker of `PROGRAM plan-worker` (the `quadload` executable's hidden subcommand) for a
/// scenario file's text.
pub fn worker_command(program: &Path, scenario_text: &str) -> WorkerCommand {
    WorkerCommand {
        program: program.to_path_buf(),
        args: vec!["plan-worker".into()],
        scenario_text: scenario_text.to_string(),
    }
}

/// Reads a load vehicle's scenario file, keeping its text for the workers.
pub fn load_scenario(path: &Path) -> Result<(Scenario, String), ExperimentError> {
    let text = std::fs::read_to_string(path).map_err(|e| ExperimentError::io(path, e))?;
    let scenario = Scenario::from_str(&text, &path.display().to_string())?;
    Ok((scenario, text))
}

/// A scenario file of any vehicle (`vehicle.kind`), read and checked once.
pub struct ScenarioFile {
    pub path: PathBuf,
    /// The file's text, as the worker processes get it.
    pub text: String,
    pub scenario: AnyScenario,
}

/// What planning a scenario file wrote, and why its plan was not accepted (`None`: accepted).
pub struct PlanWritten {
    pub written: Written,
    pub rejection: Option<String>,
}

impl ScenarioFile {
    pub fn read(path: &Path) -> Result<ScenarioFile, ExperimentError> {
        let text = std::fs::read_to_string(path).map_err(|e| ExperimentError::io(path, e))?;
        let scenario = AnyScenario::from_str(&text, &path.display().to_string())?;
        Ok(ScenarioFile {
            path: path.to_path_buf(),
            text,
            scenario,
        })
    }

    /// The worker command of `program` for this file.
    pub fn worker(&self, program: &Path) -> WorkerCommand {
        worker_command(program, &self.text)
    }

    /// Plans, verifies and writes into `out` (`reference.csv`, `reference.txt`,
    /// `corridor.csv`, `plan.json`; with `keep_partial` a rejected plan's trajectory as
    /// `reference.partial.csv`); the lines `quadload plan` shows go to `progress`.
    pub fn plan_and_write(
        self,
        out: &Path,
        options: &PlanOptions,
        keep_partial: bool,
        progress: Progress<'_>,
    ) -> Result<PlanWritten, ExperimentError> {
        self.scenario.run(PlanTask {
            path: &self.path,
            out,
            options,
            keep_partial,
            progress,
        })
    }
}

impl PlanWritten {
    /// The files written when the plan was accepted, else the rejection as an error naming
    /// `scenario` (with a hint about `--keep-partial`, given or not).
    pub fn accepted(self, scenario: &Path, keep_partial: bool) -> Result<Written, ExperimentError> {
        match self.rejection {
            None => Ok(self.written),
            Some(reason) => Err(ExperimentError::Rejected {
                scenario: scenario.to_path_buf(),
                reason,
                hint: if keep_partial {
                    " (the trajectory is in reference.partial.csv)"
                } else {
                    "; --keep-partial writes the trajectory as reference.partial.csv"
                },
            }),
        }
    }
}

/// Planning after the file is read: one code path for every vehicle.
struct PlanTask<'a> {
    path: &'a Path,
    out: &'a Path,
    options: &'a PlanOptions,
    keep_partial: bool,
    progress: Progress<'a>,
}

impl ForVehicle for PlanTask<'_> {
    type Output = Result<PlanWritten, ExperimentError>;
    fn run<V: PlannedVehicle<NX, NU, NR>, const NX: usize, const NU: usize, const NR: usize>(
        self,
        scenario: Scenario<V, NX, NU>,
    ) -> Self::Output {
        let progress = self.progress;
        let plan_error = |e: &dyn std::fmt::Display| ExperimentError::Plan {
            scenario: self.path.display().to_string(),
            message: e.to_string(),
        };
        progress(&format!(
            "{}: {} knots, {} obstacles",
            scenario.name,
            scenario.problem.n + 1,
            scenario.obstacles.len()
        ));
        let result = plan(&scenario, self.options).map_err(|e| plan_error(&e))?;
        let summary = &result.summary;
        let why = summary.rejection_of();
        let written = write_plan(
            self.out,
            &scenario,
            &result,
            why.is_none(),
            self.keep_partial,
        )
        .map_err(|e| ExperimentError::Io {
            path: self.out.to_path_buf(),
            message: e.to_string(),
        })?;
        let verification = &summary.verification;
        progress(&format!(
            "{}: {} after {} iterations in {:.3} s (warm start {:.3} s); final time {:.3} s, objective {:.6}",
            scenario.name, summary.status, summary.iterations, summary.solve_seconds, summary.warm_start_seconds, summary.final_time, summary.objective
        ));
        if let Some(chosen) = summary.starts.iter().find(|s| s.chosen) {
            progress(&format!(
                "{}: start {} of {} chosen ({} {}); {} worker processes, {:.3} s in all",
                scenario.name,
                chosen.index,
                summary.starts.len(),
                chosen.source,
                chosen.signature,
                summary.workers,
                summary.wall_seconds
            ));
        }
        if let (Some(at_knots), Some(between)) = (
            &verification.clearance_at_knots,
            &verification.clearance_between_knots,
        ) {
            progress(&format!(
                "{}: clearance {:.4} m at knots ({} / {}), {:.4} m between knots; max defect {:.2e}",
                scenario.name, at_knots.distance, at_knots.body, at_knots.obstacle, between.distance, verification.max_defect
            ));
        }
        Ok(PlanWritten {
            written,
            rejection: why,
        })
    }
}
