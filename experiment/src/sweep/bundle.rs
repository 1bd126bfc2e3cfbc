//! A sweep's work carried to other processes and machines (dask workers): the bundle, one
//! zip archive with everything a run needs, and the crew that flies runs from it.
//!
//! The bundle holds the sweep file's text, the scenario's text, the reference table and its
//! corridor as they were flown locally, and each controller's closed-loop package (stored,
//! not compressed again: the packages are zip archives already). A [`Crew`] unpacks it once
//! per process, rebuilds the run list from the sweep file, and flies any runs asked of it by
//! index, one set of opened systems per concurrent caller (each call instantiates the FMUs
//! of the controllers it flies once and resets them between its runs); the outcomes travel
//! back as
//! [`encode`]d bytes (postcard: every `f64` bit for bit, NaN included, which JSON cannot).
//!
//! What must hold (python/tests/test_dask.py; the unit tests below): a run flown by a crew
//! equals the same run flown locally, row for row in `results.csv`; a bundle that is not
//! one, or records of another sweep, twice or missing, are refused with a message.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use quadload_planner::scenario::Scenario;
use zip::write::SimpleFileOptions;

use crate::closed_loop::{ReferenceTable, CORRIDOR_FILE};
use crate::error::ExperimentError;
use crate::sweep::design::{self, RunSpec};
use crate::sweep::execute::{LoopKey, Prepared, RunOutcome, Systems};
use crate::sweep::file::SweepFile;

const SWEEP: &str = "sweep.toml";
const SCENARIO: &str = "scenario.toml";
const REFERENCE: &str = "reference.csv";

fn package_entry((controller, estimation): LoopKey) -> String {
    format!("packages/{}-{}.ssp", controller.name(), estimation.name())
}

/// The bundle of a prepared sweep (see the module documentation).
pub fn write(file: &SweepFile, prepared: &Prepared) -> Result<Vec<u8>, ExperimentError> {
    let mut entries: Vec<(String, Vec<u8>)> = vec![
        (SWEEP.into(), file.text.clone().into_bytes()),
        (SCENARIO.into(), prepared.scenario_text.clone().into_bytes()),
        (REFERENCE.into(), prepared.table.csv.clone().into_bytes()),
    ];
    if let Some(corridor) = &prepared.table.corridor {
        entries.push((CORRIDOR_FILE.into(), corridor.clone().into_bytes()));
    }
    for (key, path) in &prepared.packages {
        let bytes = std::fs::read(path).map_err(|e| ExperimentError::io(path, e))?;
        entries.push((package_entry(*key), bytes));
    }
    let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let stored = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    let here = Path::new("(bundle)");
    for (name, bytes) in entries {
        zip.start_file(name, stored)
            .map_err(|e| ExperimentError::io(here, e))?;
        zip.write_all(&bytes)
            .map_err(|e| ExperimentError::io(here, e))?;
    }
    let cursor = zip.finish().map_err(|e| ExperimentError::io(here, e))?;
    Ok(cursor.into_inner())
}

/// A bundle unpacked once: the sweep, its runs, and idle opened systems to fly them with.
pub struct Crew {
    file: SweepFile,
    prepared: Prepared,
    runs: Vec<RunSpec>,
    idle: Mutex<Vec<Systems>>,
    /// Holds the packages the systems were opened from.
    _dir: tempfile::TempDir,
}

fn bad_bundle(message: impl std::fmt::Display) -> ExperimentError {
    ExperimentError::BadField {
        path: PathBuf::from("(sweep bundle)"),
        field: "(bundle)".into(),
        expected: format!("a sweep bundle written by quadload: {message}"),
    }
}

impl Crew {
    /// Unpacks `bundle` into a scratch folder and opens one set of systems.
    pub fn open(bundle: &[u8]) -> Result<Crew, ExperimentError> {
        let mut zip = zip::ZipArchive::new(std::io::Cursor::new(bundle)).map_err(bad_bundle)?;
        let dir = tempfile::Builder::new()
            .prefix("quadload-crew-")
            .tempdir()
            .map_err(|e| ExperimentError::io(Path::new("(temporary folder)"), e))?;
        let mut read = |name: &str| -> Result<Vec<u8>, ExperimentError> {
            let mut entry = zip
                .by_name(name)
                .map_err(|e| bad_bundle(format!("{name}: {e}")))?;
            let mut bytes = Vec::new();
            entry
                .read_to_end(&mut bytes)
                .map_err(|e| bad_bundle(format!("{name}: {e}")))?;
            Ok(bytes)
        };
        let text = |bytes: Vec<u8>, name: &str| {
            String::from_utf8(bytes).map_err(|_| bad_bundle(format!("{name} is not UTF-8")))
        };
        let sweep_text = text(read(SWEEP)?, SWEEP)?;
        let scenario_text = text(read(SCENARIO)?, SCENARIO)?;
        let reference = read(REFERENCE)?;
        let corridor = read(CORRIDOR_FILE).ok();
        let file = SweepFile::parse(&sweep_text, &dir.path().join(SWEEP))?;
        let scenario = Scenario::from_str(&scenario_text, SCENARIO)?;
        let reference_path = dir.path().join(REFERENCE);
        std::fs::write(&reference_path, reference)
            .map_err(|e| ExperimentError::io(&reference_path, e))?;
        if let Some(corridor) = corridor {
            let path = dir.path().join(CORRIDOR_FILE);
            std::fs::write(&path, corridor).map_err(|e| ExperimentError::io(&path, e))?;
        }
        let table = ReferenceTable::load(&reference_path)?;
        let mut packages = Vec::new();
        for key in file.loops() {
            let entry = package_entry(key);
            let path = dir.path().join(entry.trim_start_matches("packages/"));
            let bytes = read(&entry)?;
            std::fs::write(&path, bytes).map_err(|e| ExperimentError::io(&path, e))?;
            packages.push((key, path));
        }
        let prepared = Prepared {
            scenario,
            scenario_text,
            table,
            packages,
        };
        let systems = Systems::open(&prepared)?;
        Ok(Crew {
            runs: design::runs(&file),
            file,
            prepared,
            idle: Mutex::new(vec![systems]),
            _dir: dir,
        })
    }

    /// How many runs the sweep has.
    pub fn runs(&self) -> usize {
        self.runs.len()
    }

    /// Flies the runs `indices` (in that order) and returns their outcomes; an index past
    /// the run list is an error before anything flies. Callers at the same time each get a
    /// set of systems of their own.
    pub fn fly(&self, indices: &[usize]) -> Result<Vec<RunOutcome>, ExperimentError> {
        let specs = indices
            .iter()
            .map(|&i| {
                self.runs.get(i).ok_or_else(|| ExperimentError::BadOption {
                    option: "run index",
                    value: i.to_string(),
                    expected: format!("below the sweep's {} runs", self.runs.len()),
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let taken = self.idle.lock().unwrap_or_else(|e| e.into_inner()).pop();
        let systems = match taken {
            Some(systems) => systems,
            None => Systems::open(&self.prepared)?,
        };
        let mut outcomes = Vec::with_capacity(specs.len());
        let flown = systems.fly(
            &self.file,
            &self.prepared,
            specs.into_iter().enumerate(),
            |_, outcome| outcomes.push(outcome),
        );
        self.idle
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(systems);
        flown.map(|()| outcomes)
    }
}

/// Outcomes as bytes for the trip back to the driver.
pub fn encode(outcomes: &[RunOutcome]) -> Result<Vec<u8>, ExperimentError> {
    postcard::to_allocvec(outcomes).map_err(|e| bad_bundle(format!("encoding outcomes: {e}")))
}

/// The outcomes of [`encode`]d records, each checked against run list `runs` (a record of
/// another sweep, or a run twice, is refused); the rows in run order, every run present.
pub fn collect(runs: &[RunSpec], records: &[&[u8]]) -> Result<Vec<RunOutcome>, ExperimentError> {
    let bad = |expected: String| ExperimentError::BadField {
        path: PathBuf::from("(records of the sweep's runs)"),
        field: "(records)".into(),
        expected,
    };
    let mut rows: Vec<Option<RunOutcome>> = vec![None; runs.len()];
    for (k, bytes) in records.iter().enumerate() {
        let outcomes: Vec<RunOutcome> = postcard::from_bytes(bytes)
            .map_err(|e| bad(format!("record {k}: encoded outcomes of runs ({e})")))?;
        for outcome in outcomes {
            let i = outcome.spec.index;
            let (Some(spec), Some(slot)) = (runs.get(i), rows.get_mut(i)) else {
                return Err(bad(format!(
                    "record {k}: runs of this sweep (0 to {}), not run {i}",
                    runs.len().saturating_sub(1)
                )));
            };
            if *spec != outcome.spec {
                return Err(bad(format!(
                    "record {k}: run {i} as this sweep has it ({spec:?}), not {:?}",
                    outcome.spec
                )));
            }
            if slot.is_some() {
                return Err(bad(format!("record {k}: run {i} once, not twice")));
            }
            *slot = Some(outcome);
        }
    }
    let missing: Vec<usize> = (0..runs.len()).filter(|&i| rows[i].is_none()).collect();
    if let Some(first) = missing.first() {
        return Err(bad(format!(
            "every run; {} never came back (the first: run {first})",
            missing.len()
        )));
    }
    Ok(rows.into_iter().flatten().collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::closed_loop::Controller;

    fn outcome(index: usize) -> RunOutcome {
        RunOutcome {
            spec: RunSpec {
                index,
                controller: Controller::Lqr,
                estimation: Default::default(),
                sample: Some(index),
                values: [1.0, 1.0, 0.01 * index as f64, 0.0, 0.0, 0.0, 0.0],
            },
            flown: Err(format!("run {index} refused")),
            success: false,
            seconds: f64::NAN,
            estimate_error: None,
        }
    }

    #[test]
    fn records_come_back_in_run_order_bit_for_bit_and_anything_else_is_refused() {
        let all: Vec<RunOutcome> = (0..5).map(outcome).collect();
        let runs: Vec<RunSpec> = all.iter().map(|o| o.spec.clone()).collect();
        let a = encode(&[all[3].clone(), all[0].clone()]).unwrap();
        let b = encode(&all[1..3]).unwrap();
        let c = encode(&all[4..]).unwrap();
        let rows = collect(&runs, &[&b, &a, &c]).unwrap();
        assert_eq!(
            rows.iter().map(|r| r.spec.index).collect::<Vec<_>>(),
            [0, 1, 2, 3, 4]
        );
        assert!(
            rows.iter().all(|r| r.seconds.is_nan()),
            "NaN travels as NaN"
        );
        assert_eq!(
            rows[2].flown.as_ref().err().map(String::as_str),
            Some("run 2 refused")
        );

        let refused = |records: &[&[u8]]| collect(&runs, records).err().unwrap().to_string();
        assert!(refused(&[&a, &b]).contains("never came back (the first: run 4)"));
        assert!(refused(&[&a, &b, &c, &c]).contains("run 4 once, not twice"));
        assert!(refused(&[&a, &b, &c[..c.len() - 1]]).contains("record 2"));
        let mut foreign = all[4].clone();
        foreign.spec.values[0] = 2.0;
        let f = encode(&[foreign]).unwrap();
        assert!(refused(&[&a, &b, &f]).contains("as this sweep has it"));
        let g = encode(&[outcome(9)]).unwrap();
        assert!(refused(&[&g]).contains("not run 9"));
    }

    #[test]
    fn a_bundle_that_is_not_one_is_refused_naming_what_is_missing() {
        let e = Crew::open(b"not a zip").err().unwrap().to_string();
        assert!(e.contains("sweep bundle"), "{e}");
        let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
        zip.start_file(SWEEP, SimpleFileOptions::default()).unwrap();
        zip.write_all(b"scenario = \"x.toml\"\n").unwrap();
        let bytes = zip.finish().unwrap().into_inner();
        let e = Crew::open(&bytes).err().unwrap().to_string();
        assert!(e.contains(SCENARIO), "{e}");
    }
}
