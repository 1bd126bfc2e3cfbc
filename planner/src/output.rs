//! Writing a plan: `reference.csv` (the table the controllers read), the same table as a
//! Modelica `CombiTimeTable` text file (both written by [`quadload_reference::Reference`]),
//! `corridor.csv` (the separating lines at the knots, [`crate::corridor`], written by
//! [`quadload_reference::corridor::Corridor`]) and `plan.json`.

use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::corridor::{corridor, CorridorError};
use crate::plan::Plan;
use crate::scenario::Scenario;
use crate::vehicle::PlannedVehicle;

/// Files written for a plan.
pub struct Written {
    /// `reference.csv`, for an accepted plan.
    pub reference: Option<PathBuf>,
    /// `reference.txt` (the `CombiTimeTable`), for an accepted plan.
    pub combi_table: Option<PathBuf>,
    /// `corridor.csv`, for an accepted plan.
    pub corridor: Option<PathBuf>,
    /// `plan.json`, always.
    pub plan_json: PathBuf,
    /// `reference.partial.csv`, for a rejected plan with `keep_partial`.
    pub partial: Option<PathBuf>,
}

/// Why a plan could not be written. `Display` names the file.
#[derive(Debug, Error)]
pub enum OutputError {
    /// Creating the directory or writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The summary could not be serialized for `plan.json`.
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    /// The accepted plan has no corridor (a body touches an obstacle at a knot).
    #[error("corridor.csv: {0}")]
    Corridor(#[from] CorridorError),
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn write(path: &Path, text: &str) -> Result<(), OutputError> {
    std::fs::write(path, text).map_err(io_error(path))
}

/// Writes the plan into `dir`. Only an optimal, verified plan gets `reference.csv`,
/// `reference.txt` and `corridor.csv`; otherwise any old ones are removed so nothing stale
/// looks valid, and with `keep_partial` the trajectory goes to `reference.partial.csv` (with
/// no corridor: a rejected plan may come too close, and its lines would promise nothing).
/// `plan.json` is always written. The corridor is computed before anything but `plan.json`
/// is written, so a plan without one leaves no reference behind either.
pub fn write_plan<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    dir: &Path,
    scenario: &Scenario<V, NX, NU>,
    plan: &Plan<NX, NU>,
    accepted: bool,
    keep_partial: bool,
) -> Result<Written, OutputError> {
    std::fs::create_dir_all(dir).map_err(io_error(dir))?;
    let params = &scenario.params;
    let reference = plan.reference();
    let reference_path = dir.join("reference.csv");
    let combi = dir.join("reference.txt");
    let corridor_path = dir.join("corridor.csv");
    let partial = dir.join("reference.partial.csv");
    let json = serde_json::to_string_pretty(&plan.summary)?;
    write(&dir.join("plan.json"), &json)?;
    let mut written = Written {
        reference: None,
        combi_table: None,
        corridor: None,
        plan_json: dir.join("plan.json"),
        partial: None,
    };
    let stale = [&reference_path, &combi, &corridor_path];
    let corridor = if accepted {
        match corridor(scenario, &plan.trajectory) {
            Ok(corridor) => Some(corridor),
            Err(e) => {
                for path in stale {
                    let _ = std::fs::remove_file(path);
                }
                return Err(e.into());
            }
        }
    } else {
        None
    };
    if let Some(corridor) = corridor {
        write(&reference_path, &reference.to_csv(params))?;
        write(&combi, &reference.to_combi_time_table(params))?;
        write(&corridor_path, &corridor.to_csv())?;
        let _ = std::fs::remove_file(&partial);
        written.reference = Some(reference_path);
        written.combi_table = Some(combi);
        written.corridor = Some(corridor_path);
    } else {
        for path in stale {
            let _ = std::fs::remove_file(path);
        }
        if keep_partial {
            write(&partial, &reference.to_csv(params))?;
            written.partial = Some(partial);
        }
    }
    Ok(written)
}
