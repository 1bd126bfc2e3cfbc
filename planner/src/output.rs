//! Writing a plan: `reference.csv` (the table the controllers read), the same table as a
//! Modelica `CombiTimeTable` text file (both written by [`quadload_reference::Reference`]),
//! and `plan.json`.

use std::path::{Path, PathBuf};

use quadload_physics::Params;
use quadload_reference::Reference;

use crate::plan::PlanSummary;

/// Files written for a plan.
pub struct Written {
    pub reference: Option<PathBuf>,
    pub combi_table: Option<PathBuf>,
    pub plan_json: PathBuf,
    pub partial: Option<PathBuf>,
}

fn write(path: &Path, text: &str) -> Result<(), String> {
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}

/// Writes the plan into `dir`. Only an optimal, verified plan gets `reference.csv` and
/// `reference.txt`; otherwise any old ones are removed so nothing stale looks valid, and with
/// `keep_partial` the trajectory goes to `reference.partial.csv`. `plan.json` is always
/// written.
pub fn write_plan(
    dir: &Path,
    p: &Params,
    summary: &PlanSummary,
    reference: &Reference,
    accepted: bool,
    keep_partial: bool,
) -> Result<Written, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let reference_path = dir.join("reference.csv");
    let combi = dir.join("reference.txt");
    let partial = dir.join("reference.partial.csv");
    let json = serde_json::to_string_pretty(summary).map_err(|e| e.to_string())?;
    write(&dir.join("plan.json"), &json)?;
    let mut out = Written {
        reference: None,
        combi_table: None,
        plan_json: dir.join("plan.json"),
        partial: None,
    };
    if accepted {
        write(&reference_path, &reference.to_csv(p))?;
        write(&combi, &reference.to_combi_time_table(p))?;
        let _ = std::fs::remove_file(&partial);
        out.reference = Some(reference_path);
        out.combi_table = Some(combi);
    } else {
        let _ = std::fs::remove_file(&reference_path);
        let _ = std::fs::remove_file(&combi);
        if keep_partial {
            write(&partial, &reference.to_csv(p))?;
            out.partial = Some(partial);
        }
    }
    Ok(out)
}
