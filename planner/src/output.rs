//! Writing a plan: `reference.csv` (the table the controllers read), the same table as a
//! Modelica `CombiTimeTable` text file (both written by [`quadload_reference::Reference`]),
//! and `plan.json`.

use std::path::{Path, PathBuf};

use quadload_physics::Params;
use quadload_reference::Reference;
use thiserror::Error;

use crate::plan::PlanSummary;

/// Files written for a plan.
pub struct Written {
    /// `reference.csv`, for an accepted plan.
    pub reference: Option<PathBuf>,
    /// `reference.txt` (the `CombiTimeTable`), for an accepted plan.
    pub combi_table: Option<PathBuf>,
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

/// Writes the plan into `dir`. Only an optimal, verified plan gets `reference.csv` and
/// `reference.txt`; otherwise any old ones are removed so nothing stale looks valid, and with
/// `keep_partial` the trajectory goes to `reference.partial.csv`. `plan.json` is always
/// written.
pub fn write_plan(
    dir: &Path,
    params: &Params,
    summary: &PlanSummary,
    reference: &Reference,
    accepted: bool,
    keep_partial: bool,
) -> Result<Written, OutputError> {
    std::fs::create_dir_all(dir).map_err(io_error(dir))?;
    let reference_path = dir.join("reference.csv");
    let combi = dir.join("reference.txt");
    let partial = dir.join("reference.partial.csv");
    let json = serde_json::to_string_pretty(summary)?;
    write(&dir.join("plan.json"), &json)?;
    let mut written = Written {
        reference: None,
        combi_table: None,
        plan_json: dir.join("plan.json"),
        partial: None,
    };
    if accepted {
        write(&reference_path, &reference.to_csv(params))?;
        write(&combi, &reference.to_combi_time_table(params))?;
        let _ = std::fs::remove_file(&partial);
        written.reference = Some(reference_path);
        written.combi_table = Some(combi);
    } else {
        let _ = std::fs::remove_file(&reference_path);
        let _ = std::fs::remove_file(&combi);
        if keep_partial {
            write(&partial, &reference.to_csv(params))?;
            written.partial = Some(partial);
        }
    }
    Ok(written)
}
