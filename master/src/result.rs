//! Recorded trajectories: rows of the time and the recorded variables, and why the run ended.
//! Their CSV form is in [`crate::csv`].
//!
//! What must hold: a result is either kept in memory (`data`) or streamed, each row written
//! to its CSV file as it is recorded ([`SimulationResult::stream_to`]); a streamed run's
//! memory does not grow with its length. Row `i` holds the state at its own time: the first
//! row is the initial state at the start time.

use std::path::{Path, PathBuf};

use crate::csv_format::CsvStream;
use crate::variable::VarType;

/// A streamed result's file could not be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}: {source}", path.display())]
pub struct StreamError {
    pub path: PathBuf,
    #[source]
    pub source: std::io::Error,
}

/// Why a run ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StopReason {
    /// The stop time was reached.
    Completed,
    /// An FMU returned fmi2Discard from fmi2DoStep; the last row is at its last successful time.
    Discarded { last_successful_time: f64 },
}

/// Rows of `time` and the recorded variables (Integer and Boolean values stored as exact
/// f64; Booleans as 0 and 1).
#[derive(Debug)]
pub struct SimulationResult {
    /// Column names after `time`.
    pub names: Vec<String>,
    pub types: Vec<VarType>,
    /// Row-major: `1 + names.len()` values per row, the time first (empty when streamed).
    pub data: Vec<f64>,
    pub stop_reason: StopReason,
    /// Notes for the user (e.g. inputs the table does not give, as fmpy warns).
    pub warnings: Vec<String>,
    /// Where the rows went instead of `data`, and how many.
    streamed: Option<Streamed>,
}

#[derive(Debug)]
struct Streamed {
    path: PathBuf,
    rows: usize,
    /// `None` in a clone, and after [`SimulationResult::finish_stream`].
    writer: Option<CsvStream>,
    /// The first write error; later rows are dropped and the run should end.
    failed: Option<std::io::Error>,
}

/// A copy keeps the rows in memory, or for a streamed result the file's name and row count
/// (the file stays with the original).
impl Clone for SimulationResult {
    fn clone(&self) -> Self {
        SimulationResult {
            names: self.names.clone(),
            types: self.types.clone(),
            data: self.data.clone(),
            stop_reason: self.stop_reason,
            warnings: self.warnings.clone(),
            streamed: self.streamed.as_ref().map(|s| Streamed {
                path: s.path.clone(),
                rows: s.rows,
                writer: None,
                failed: None,
            }),
        }
    }
}

impl SimulationResult {
    pub(crate) fn new(names: Vec<String>, types: Vec<VarType>) -> SimulationResult {
        SimulationResult {
            names,
            types,
            data: Vec::new(),
            stop_reason: StopReason::Completed,
            warnings: Vec::new(),
            streamed: None,
        }
    }

    /// From now on, rows go to the CSV file at `path` (created, header written) as they are
    /// recorded, not into `data`.
    pub(crate) fn stream_to(&mut self, path: &Path) -> Result<(), StreamError> {
        let writer = CsvStream::create(path, &self.names).map_err(|source| StreamError {
            path: path.to_path_buf(),
            source,
        })?;
        self.streamed = Some(Streamed {
            path: path.to_path_buf(),
            rows: 0,
            writer: Some(writer),
            failed: None,
        });
        Ok(())
    }

    /// Records one row (`width()` values, the time first).
    pub(crate) fn push_row(&mut self, row: &[f64]) {
        match &mut self.streamed {
            None => self.data.extend_from_slice(row),
            Some(s) => {
                if let (Some(w), None) = (&mut s.writer, &s.failed) {
                    match w.row(row, &self.types) {
                        Ok(()) => s.rows += 1,
                        Err(e) => s.failed = Some(e),
                    }
                }
            }
        }
    }

    /// Whether a streamed result could not write a row (the run should stop).
    pub(crate) fn stream_failed(&self) -> bool {
        self.streamed.as_ref().is_some_and(|s| s.failed.is_some())
    }

    /// Flushes a streamed result's file and reports its first write error; nothing for a
    /// result in memory.
    pub fn finish_stream(&mut self) -> Result<(), StreamError> {
        let Some(s) = &mut self.streamed else {
            return Ok(());
        };
        let write_error = |source| StreamError {
            path: s.path.clone(),
            source,
        };
        if let Some(e) = s.failed.take() {
            s.writer = None;
            return Err(write_error(e));
        }
        match s.writer.take() {
            Some(w) => w.finish().map_err(write_error),
            None => Ok(()),
        }
    }

    /// The file the rows were streamed to, if they were.
    pub fn streamed_to(&self) -> Option<&Path> {
        self.streamed.as_ref().map(|s| s.path.as_path())
    }

    pub fn width(&self) -> usize {
        1 + self.names.len()
    }

    /// Rows recorded (in memory or streamed).
    pub fn len(&self) -> usize {
        match &self.streamed {
            Some(s) => s.rows,
            None => self.data.len() / self.width(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Row `i` of a result kept in memory.
    pub fn row(&self, i: usize) -> &[f64] {
        let w = self.width();
        &self.data[i * w..(i + 1) * w]
    }

    pub fn time(&self) -> Vec<f64> {
        self.data.iter().step_by(self.width()).copied().collect()
    }

    /// The values of a recorded variable, or `None` if it was not recorded or the rows were
    /// streamed (they are in [`SimulationResult::streamed_to`]'s file).
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        if self.streamed.is_some() {
            return None;
        }
        let j = 1 + self.names.iter().position(|n| n == name)?;
        Some(self.data.chunks_exact(self.width()).map(|r| r[j]).collect())
    }
}
