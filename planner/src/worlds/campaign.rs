//! The planner judged on generated worlds: is every plan it writes valid, and does it write
//! one wherever one exists?
//!
//! For each world, [`judge`] plans it as `quadload plan` does (the given options), writes an
//! accepted plan with [`crate::output::write_plan`], reads `reference.csv` back and checks it
//! again ([`check_written`]: the independent check at [`WRITTEN_CHECK_SUBSTEPS`] points per
//! interval, three times as many as the planner's acceptance uses, against the same limits).
//! Where the planner refuses, a second formulation ([`second_formulation`]) tries: twice the
//! knots, more warm starts and no time budget, and then the scenario's knots with every
//! collision constraint; a world counts as solvable when the planner or the second
//! formulation gives a plan that passes the independent check. [`Tally`] sums a batch up:
//! planned, solvable, invalid plans written, the slowest world.

use std::path::Path;
use std::time::{Duration, Instant};

use quadload_reference::Reference;

use super::{Family, GeneratedWorld};
use crate::output::write_plan;
use crate::plan::{plan, Plan, PlanOptions};
use crate::repair::shortfalls;
use crate::scenario::{Scenario, MAX_INTERVALS};
use crate::trajectory::Trajectory;
use crate::verify::{dense_check_with, Acceptance, DENSE_SUBSTEPS};

/// Points per interval of the check of a written plan.
pub const WRITTEN_CHECK_SUBSTEPS: usize = 3 * DENSE_SUBSTEPS;

/// How one world went.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Judged {
    pub name: String,
    pub family: Family,
    /// The planner wrote a plan.
    pub planned: bool,
    /// Wall time of planning it (or refusing it), s.
    pub seconds: f64,
    /// Why the planner refused it.
    pub refusal: Option<String>,
    pub objective: Option<f64>,
    /// What the check of the written plan found missed (`None`: nothing, or no plan).
    pub written_invalid: Option<String>,
    /// The second formulation's plan, when the planner refused: which formulation, its
    /// objective (`None`: it found no valid plan either; not run when the planner planned).
    pub second: Option<(String, f64)>,
    /// Whether the second formulation ran.
    pub second_tried: bool,
}

impl Judged {
    /// Did the planner or the second formulation find a valid plan?
    pub fn solvable(&self) -> bool {
        (self.planned && self.written_invalid.is_none()) || self.second.is_some()
    }
}

impl std::fmt::Display for Judged {
    /// One line: planned or refused and why, the wall time, the second formulation's verdict
    /// where the planner refused, what a written plan misses.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let verdict = if self.planned { "planned" } else { "refused" };
        write!(f, "{:<40} {verdict:<8} {:6.2} s", self.name, self.seconds)?;
        if let Some(refusal) = &self.refusal {
            write!(f, "  refusal: {refusal}")?;
        }
        match (&self.second, self.second_tried) {
            (Some((how, objective)), _) => {
                write!(f, "  second formulation ({how}): {objective:.4}")?
            }
            (None, true) => write!(f, "  second formulation: no valid plan")?,
            _ => {}
        }
        if let Some(missed) = &self.written_invalid {
            write!(f, "  INVALID: {missed}")?;
        }
        Ok(())
    }
}

/// A batch's figures.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Tally {
    pub worlds: usize,
    pub planned: usize,
    pub solvable: usize,
    /// Plans written that fail the check of the written plan (must be 0).
    pub invalid_written: usize,
    /// The slowest world and its wall time (s).
    pub slowest: Option<(String, f64)>,
}

impl Tally {
    pub fn of(judged: &[Judged]) -> Self {
        let slowest = judged
            .iter()
            .max_by(|a, b| a.seconds.total_cmp(&b.seconds))
            .map(|j| (j.name.clone(), j.seconds));
        Self {
            worlds: judged.len(),
            planned: judged.iter().filter(|j| j.planned).count(),
            solvable: judged.iter().filter(|j| j.solvable()).count(),
            invalid_written: judged
                .iter()
                .filter(|j| j.written_invalid.is_some())
                .count(),
            slowest,
        }
    }

    /// Planned over solvable (1 when nothing is solvable).
    pub fn rate(&self) -> f64 {
        if self.solvable == 0 {
            1.0
        } else {
            self.planned as f64 / self.solvable as f64
        }
    }
}

impl std::fmt::Display for Tally {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} worlds: {} planned of {} solvable ({:.1}%), {} invalid plans written",
            self.worlds,
            self.planned,
            self.solvable,
            100.0 * self.rate(),
            self.invalid_written
        )?;
        if let Some((name, seconds)) = &self.slowest {
            write!(f, ", slowest {name} {seconds:.2} s")?;
        }
        Ok(())
    }
}

/// Plans `world` with `options`, writes an accepted plan into `dir` and checks it there, and
/// tries the second formulation where the planner refuses.
pub fn judge(world: &GeneratedWorld, options: &PlanOptions, dir: &Path) -> Judged {
    let mut judged = Judged {
        name: world.name.clone(),
        family: world.family,
        planned: false,
        seconds: 0.0,
        refusal: None,
        objective: None,
        written_invalid: None,
        second: None,
        second_tried: false,
    };
    let scenario = match Scenario::from_str(&world.text, &world.name) {
        Ok(scenario) => scenario,
        Err(e) => {
            judged.refusal = Some(e.to_string());
            return judged;
        }
    };
    let started = Instant::now();
    let result = plan(&scenario, options);
    let written = result.as_ref().map_err(|e| e.to_string()).and_then(|p| {
        let why = p.summary.rejection_of();
        write_plan(dir, &scenario, p, why.is_none(), false)
            .map_err(|e| e.to_string())
            .and_then(|_| why.map_or(Ok(p.summary.objective), Err))
    });
    judged.seconds = started.elapsed().as_secs_f64();
    match written {
        Ok(objective) => {
            judged.planned = true;
            judged.objective = Some(objective);
            judged.written_invalid = check_written(&scenario, dir).err();
        }
        Err(why) => {
            judged.refusal = Some(why);
            judged.second_tried = true;
            judged.second = second_formulation(&scenario)
                .map(|(label, p)| (label.to_string(), p.summary.objective));
        }
    }
    judged
}

/// Reads `dir/reference.csv` back and runs the independent check on it at
/// [`WRITTEN_CHECK_SUBSTEPS`] points per interval; `Err` names the first limit missed.
pub fn check_written(scenario: &Scenario, dir: &Path) -> Result<(), String> {
    let path = dir.join("reference.csv");
    let reference = Reference::load(&path).map_err(|e| e.to_string())?;
    let n = reference.times.len() - 1;
    let traj = Trajectory {
        h: reference.times[n] / n as f64,
        states: reference.states.clone(),
        inputs: reference.inputs[..n].to_vec(),
    };
    let check = dense_check_with(scenario, &traj, WRITTEN_CHECK_SUBSTEPS);
    match shortfalls(&check, &Acceptance::of(scenario)).first() {
        None => Ok(()),
        Some(s) => Err(format!(
            "{}: {}",
            path.display(),
            s.describe(&check.bodies, |i| scenario.obstacles[i].name.clone())
        )),
    }
}

/// A second formulation of `scenario`'s plan, for worlds the planner refuses: twice the
/// knots (at most [`MAX_INTERVALS`]) with eight warm starts of routes up to three times the
/// shortest and no time budget; then the scenario's knots with every collision constraint
/// from the start. The first plan the independent check accepts, with which formulation
/// gave it.
pub fn second_formulation(scenario: &Scenario) -> Option<(&'static str, Plan)> {
    let generous = PlanOptions {
        starts: 8,
        start_length_ratio: 3.0,
        time_budget: None,
        worker: None,
        start_timeout: Duration::from_secs(600),
        ..PlanOptions::default()
    };
    let finer = {
        let mut s = scenario.clone();
        s.problem.n = (2 * s.problem.n).min(MAX_INTERVALS);
        s
    };
    let tries = [
        ("twice the knots, 8 starts", finer, generous.clone()),
        (
            "every collision constraint, 8 starts",
            scenario.clone(),
            PlanOptions {
                prune_distance: None,
                ..generous
            },
        ),
    ];
    for (label, scenario, options) in tries {
        if let Ok(p) = plan(&scenario, &options) {
            if p.summary.rejection_of().is_none() {
                return Some((label, p));
            }
        }
    }
    None
}
