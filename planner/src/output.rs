//! Writing a plan: `reference.csv` (the table the controllers read), the same table as a
//! Modelica `CombiTimeTable` text file, and `plan.json`.
//!
//! Each row is a knot: its time, state, the input held from that knot to the next (the last
//! row repeats the last input) and the tension under that input.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use quadload_physics::{taut, Params};

use crate::plan::PlanSummary;
use crate::trajectory::Trajectory;

/// Header of `reference.csv`.
pub const REFERENCE_HEADER: &str = "time,y_L,z_L,phi_L,phi_Q,dy_L,dz_L,dphi_L,dphi_Q,F1,F2,T";

/// The rows of the reference table.
pub fn reference_rows(p: &Params, traj: &Trajectory) -> Vec<[f64; 12]> {
    let n = traj.n();
    (0..=n)
        .map(|k| {
            let x = traj.states[k];
            let u = traj.inputs[k.min(n - 1)];
            let mut row = [0.0; 12];
            row[0] = traj.time(k);
            row[1..9].copy_from_slice(x.as_slice());
            row[9] = u[0];
            row[10] = u[1];
            row[11] = taut::tension(p, &x, &u);
            row
        })
        .collect()
}

/// `reference.csv` text; numbers with 17 significant digits so the table is exact.
pub fn reference_csv(p: &Params, traj: &Trajectory) -> String {
    let mut s = String::from(REFERENCE_HEADER);
    s.push('\n');
    for row in reference_rows(p, traj) {
        let cells: Vec<String> = row.iter().map(|v| format!("{v:.17e}")).collect();
        s.push_str(&cells.join(","));
        s.push('\n');
    }
    s
}

/// The same table in the Modelica Standard Library's text format for `CombiTimeTable`
/// (`tableName = "reference"`, columns as in `reference.csv`). Use `smoothness =
/// Modelica.Blocks.Types.Smoothness.ConstantSegments` for the inputs, which are held.
pub fn combi_time_table(p: &Params, traj: &Trajectory) -> String {
    let rows = reference_rows(p, traj);
    let mut s = String::from("#1\n");
    let _ = writeln!(
        s,
        "# quadload reference trajectory; columns: {REFERENCE_HEADER}"
    );
    let _ = writeln!(s, "double reference({}, 12)", rows.len());
    for row in rows {
        let cells: Vec<String> = row.iter().map(|v| format!("{v:.17e}")).collect();
        let _ = writeln!(s, "{}", cells.join(" "));
    }
    s
}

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
    traj: &Trajectory,
    accepted: bool,
    keep_partial: bool,
) -> Result<Written, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let reference = dir.join("reference.csv");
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
        write(&reference, &reference_csv(p, traj))?;
        write(&combi, &combi_time_table(p, traj))?;
        let _ = std::fs::remove_file(&partial);
        out.reference = Some(reference);
        out.combi_table = Some(combi);
    } else {
        let _ = std::fs::remove_file(&reference);
        let _ = std::fs::remove_file(&combi);
        if keep_partial {
            write(&partial, &reference_csv(p, traj))?;
            out.partial = Some(partial);
        }
    }
    Ok(out)
}
