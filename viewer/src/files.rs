//! A flight from its files: the recorded CSV (`quadload simulate` of a closed loop, the
//! demo's `NAME/runs/*.csv`), its `reference.csv`, the `corridor.csv` beside it and the
//! scenario `.toml`, each given or found.
//!
//! How the companions are found when not given (first that exists):
//! - the run record `RESULT.json` beside the result (the demo writes one per run) names the
//!   reference, the scenario, the controller's rotor limits and what the run was;
//! - reference: the record's `reference` (as written, else the same last two path parts
//!   next to the result's folder: the demo's folders moved elsewhere), `../plan/reference.csv`,
//!   `reference.csv` beside the result;
//! - corridor: `corridor.csv` beside the reference (none: the page draws no corridor);
//! - scenario: the `.toml` under the scenarios folder whose FNV-1a hash is the
//!   `scenario_hash` of the `plan.json` beside the reference (the exact text that was
//!   planned), else the record's `scenario` name as `NAME.toml` there;
//! - rotor limits: the record's `F_min`, `F_max`, else the scenario's bounds.
//!
//! A scenario given that is not the planned one (its hash differs from plan.json's) is
//! viewed all the same, with a warning: the obstacles drawn may not be the ones planned
//! around.

use std::path::{Path, PathBuf};

use quadload_planner::scenario::{fnv1a64, AnyScenario};
use quadload_reference::corridor::Corridor;
use quadload_reference::Reference;
use serde_json::Value;

use crate::assemble::{assemble, FlightInputs, PanelRequest};
use crate::error::ViewerError;
use crate::flight::{Fact, Flight};
use crate::table::FlownTable;

/// How deep under the scenarios folder a scenario is looked for by its hash.
const SCENARIO_SEARCH_DEPTH: usize = 4;

/// What to open, with the companions that were given.
#[derive(Clone, Debug, Default)]
pub struct FlightFiles {
    /// The flight's CSV.
    pub result: PathBuf,
    pub reference: Option<PathBuf>,
    pub corridor: Option<PathBuf>,
    /// No corridor even when one is found.
    pub no_corridor: bool,
    pub scenario: Option<PathBuf>,
    /// Where scenarios are looked for (`scenarios` of the repository by default).
    pub scenarios_dir: PathBuf,
    pub title: Option<String>,
    /// `(F_min, F_max)` of the controller that flew.
    pub thrust_limits: Option<(f64, f64)>,
    pub extra_panels: Vec<PanelRequest>,
}

/// The files a flight was read from, once found.
#[derive(Clone, Debug, PartialEq)]
pub struct Sources {
    pub result: PathBuf,
    pub reference: PathBuf,
    pub corridor: Option<PathBuf>,
    pub scenario: PathBuf,
}

/// A flight read from its files.
#[derive(Clone, Debug)]
pub struct Opened {
    pub flight: Flight,
    pub sources: Sources,
    /// What a person should know (a scenario that is not the planned one).
    pub warnings: Vec<String>,
}

/// The run record beside a result, when there is one.
struct RunRecord {
    path: PathBuf,
    json: Value,
}

impl RunRecord {
    fn beside(result: &Path) -> Result<Option<Self>, ViewerError> {
        let path = result.with_extension("json");
        if !path.is_file() {
            return Ok(None);
        }
        let json = read_json(&path)?;
        if !json.is_object() {
            return Err(ViewerError::BadField {
                path,
                field: "(document)".into(),
                expected: "a JSON object (the demo's run record)".into(),
            });
        }
        Ok(Some(Self { path, json }))
    }

    fn text(&self, field: &str) -> Result<Option<&str>, ViewerError> {
        match self.json.get(field) {
            None | Some(Value::Null) => Ok(None),
            Some(Value::String(s)) => Ok(Some(s)),
            Some(_) => Err(self.bad(field, "a string")),
        }
    }

    fn number(&self, field: &str) -> Result<Option<f64>, ViewerError> {
        match self.json.get(field) {
            None | Some(Value::Null) => Ok(None),
            Some(v) => v
                .as_f64()
                .filter(|v| v.is_finite())
                .map(Some)
                .ok_or_else(|| self.bad(field, "a finite number")),
        }
    }

    fn bad(&self, field: &str, expected: &str) -> ViewerError {
        ViewerError::BadField {
            path: self.path.clone(),
            field: field.into(),
            expected: expected.into(),
        }
    }
}

fn read_json(path: &Path) -> Result<Value, ViewerError> {
    let text = std::fs::read_to_string(path).map_err(|e| ViewerError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    serde_json::from_str(&text).map_err(|e| ViewerError::BadField {
        path: path.to_path_buf(),
        field: format!("line {} column {}", e.line(), e.column()),
        expected: format!("JSON ({e})"),
    })
}

fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

fn first_file(candidates: &[PathBuf]) -> Option<PathBuf> {
    candidates.iter().find(|p| p.is_file()).cloned()
}

fn listed(candidates: &[PathBuf]) -> String {
    candidates
        .iter()
        .map(|p| p.display().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

fn find_reference(files: &FlightFiles, record: Option<&RunRecord>) -> Result<PathBuf, ViewerError> {
    if let Some(path) = &files.reference {
        return Ok(path.clone());
    }
    let folder = folder_of(&files.result);
    let mut candidates = Vec::new();
    if let Some(named) = record.map(|r| r.text("reference")).transpose()?.flatten() {
        let named = PathBuf::from(named);
        candidates.push(named.clone());
        // The demo's folders moved: the same plan folder next to the result's.
        let tail: Vec<_> = named.iter().rev().take(2).collect();
        if tail.len() == 2 {
            candidates.push(folder.join("..").join(tail[1]).join(tail[0]));
        }
    }
    candidates.push(folder.join("..").join("plan").join("reference.csv"));
    candidates.push(folder.join("reference.csv"));
    first_file(&candidates).ok_or_else(|| ViewerError::MissingCompanion {
        result: files.result.clone(),
        what: "reference",
        looked: listed(&candidates),
        option: "--reference",
    })
}

/// Every `.toml` under `dir`, `depth` folders down at most, in a stable order.
fn scenario_files(dir: &Path, depth: usize, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut paths: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    paths.sort();
    for path in paths {
        if path.is_dir() && depth > 0 {
            scenario_files(&path, depth - 1, out);
        } else if path.extension().is_some_and(|e| e == "toml") && path.is_file() {
            out.push(path);
        }
    }
}

/// The planned scenario's hash, from the plan.json beside the reference.
fn planned_hash(reference: &Path) -> Result<Option<(PathBuf, String)>, ViewerError> {
    let path = folder_of(reference).join("plan.json");
    if !path.is_file() {
        return Ok(None);
    }
    match read_json(&path)?.get("scenario_hash") {
        Some(Value::String(h)) => Ok(Some((path, h.clone()))),
        None => Ok(None),
        Some(_) => Err(ViewerError::BadField {
            path,
            field: "scenario_hash".into(),
            expected: "a string (16 hex digits)".into(),
        }),
    }
}

fn find_scenario(
    files: &FlightFiles,
    record: Option<&RunRecord>,
    reference: &Path,
    warnings: &mut Vec<String>,
) -> Result<PathBuf, ViewerError> {
    let planned = planned_hash(reference)?;
    if let Some(path) = &files.scenario {
        if let Some((plan, hash)) = &planned {
            let bytes = std::fs::read(path).map_err(|e| ViewerError::Io {
                path: path.clone(),
                message: e.to_string(),
            })?;
            let given = fnv1a64(&bytes);
            if &given != hash {
                warnings.push(format!(
                    "{}: not the scenario {} was planned for (hash {given}, planned {hash}); \
                     the obstacles drawn may not be the ones planned around",
                    path.display(),
                    plan.display()
                ));
            }
        }
        return Ok(path.clone());
    }
    let mut looked = Vec::new();
    if let Some((_, hash)) = &planned {
        let mut all = Vec::new();
        scenario_files(&files.scenarios_dir, SCENARIO_SEARCH_DEPTH, &mut all);
        let found = all.into_iter().find(|p| {
            std::fs::read(p)
                .map(|bytes| &fnv1a64(&bytes) == hash)
                .unwrap_or(false)
        });
        if let Some(path) = found {
            return Ok(path);
        }
        looked.push(format!(
            "a .toml of hash {hash} under {}",
            files.scenarios_dir.display()
        ));
    }
    if let Some(name) = record.map(|r| r.text("scenario")).transpose()?.flatten() {
        let path = files.scenarios_dir.join(format!("{name}.toml"));
        if path.is_file() {
            return Ok(path);
        }
        looked.push(path.display().to_string());
    }
    if looked.is_empty() {
        looked.push(format!(
            "a plan.json beside {} or a run record {}",
            reference.display(),
            files.result.with_extension("json").display()
        ));
    }
    Err(ViewerError::MissingCompanion {
        result: files.result.clone(),
        what: "scenario",
        looked: looked.join("; "),
        option: "--scenario (or --scenarios-dir)",
    })
}

/// `name` made into an identifier (other characters become `-`).
pub fn identifier(name: &str) -> String {
    let id: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                c
            } else {
                '-'
            }
        })
        .collect();
    if id.is_empty() {
        "flight".into()
    } else {
        id
    }
}

/// Reads the flight `files` describe (the module documentation says how companions are
/// found).
pub fn read_flight(files: &FlightFiles) -> Result<Opened, ViewerError> {
    let result = &files.result;
    if result.is_dir() {
        return Err(ViewerError::NotAFlight {
            path: result.clone(),
            why: "a folder: expected a flight's CSV (a sweep's folder is not viewed yet)".into(),
        });
    }
    let table = FlownTable::load(result)?;
    let record = RunRecord::beside(result)?;
    let mut warnings = Vec::new();
    let reference = find_reference(files, record.as_ref())?;
    let corridor = match (&files.corridor, files.no_corridor) {
        (_, true) => None,
        (Some(path), false) => Some(path.clone()),
        (None, false) => first_file(&[folder_of(&reference).join("corridor.csv")]),
    };
    let scenario_path = find_scenario(files, record.as_ref(), &reference, &mut warnings)?;
    let scenario = AnyScenario::load(&scenario_path)?;

    let mut notes = vec![
        Fact::new("result", result.display().to_string()),
        Fact::new("reference", reference.display().to_string()),
        Fact::new("scenario", scenario_path.display().to_string()),
        Fact::new(
            "corridor",
            corridor
                .as_ref()
                .map_or("none".into(), |c| c.display().to_string()),
        ),
    ];
    let recorded_limits = match &record {
        Some(r) => match (r.number("F_min")?, r.number("F_max")?) {
            (Some(lo), Some(hi)) => Some((lo, hi)),
            _ => None,
        },
        None => None,
    };
    let title = match (&files.title, &record) {
        (Some(t), _) => t.clone(),
        (None, Some(r)) => {
            let part = |f: &str| r.text(f).map(|t| t.unwrap_or("?").to_string());
            format!(
                "{}: {}, {} ({})",
                part("scenario")?,
                part("experiment")?,
                part("controller")?,
                part("variant")?
            )
        }
        (None, None) => format!(
            "{}: {}",
            scenario.name(),
            result
                .file_name()
                .map_or(String::new(), |n| n.to_string_lossy().into_owned())
        ),
    };
    let id = identifier(
        &result
            .file_stem()
            .map_or("flight".into(), |s| s.to_string_lossy().into_owned()),
    );
    let corridor_read = corridor.as_ref().map(|p| Corridor::load(p)).transpose()?;
    let corridor_file = corridor.as_ref().map(|p| p.display().to_string());
    let limits = |bounds_lo: f64, bounds_hi: f64, notes: &mut Vec<Fact>| {
        files.thrust_limits.or(recorded_limits).unwrap_or_else(|| {
            notes.push(Fact::new(
                "rotor limits from",
                "the scenario's bounds (no run record)",
            ));
            (bounds_lo, bounds_hi)
        })
    };
    let flight = match scenario {
        AnyScenario::Load(s) => {
            let thrust_limits = limits(s.bounds.f_min, s.bounds.f_max, &mut notes);
            let r = Reference::load_for::<quadload_physics::Params>(&reference)?;
            assemble(FlightInputs {
                id,
                title,
                scenario: &s,
                reference: &r,
                corridor: corridor_read.as_ref().zip(corridor_file.as_deref()),
                table: &table,
                thrust_limits,
                extra_panels: &files.extra_panels,
                notes,
            })?
        }
        AnyScenario::Quadrotor(s) => {
            let thrust_limits = limits(s.bounds.f_min, s.bounds.f_max, &mut notes);
            let r =
                Reference::load_for::<quadload_physics::quadrotor::QuadrotorParams>(&reference)?;
            assemble(FlightInputs {
                id,
                title,
                scenario: &s,
                reference: &r,
                corridor: corridor_read.as_ref().zip(corridor_file.as_deref()),
                table: &table,
                thrust_limits,
                extra_panels: &files.extra_panels,
                notes,
            })?
        }
    };
    Ok(Opened {
        flight,
        sources: Sources {
            result: result.clone(),
            reference,
            corridor,
            scenario: scenario_path,
        },
        warnings,
    })
}
