//! Recorded trajectories: rows of the time and the recorded variables, and why the run ended.
//! Their CSV form is in [`crate::csv`]; this module depends only on [`crate::variable`].

use crate::variable::VarType;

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
#[derive(Clone, Debug)]
pub struct SimulationResult {
    /// Column names after `time`.
    pub names: Vec<String>,
    pub types: Vec<VarType>,
    /// Row-major: `1 + names.len()` values per row, the time first.
    pub data: Vec<f64>,
    pub stop_reason: StopReason,
    /// Notes for the user (e.g. inputs the table does not give, as fmpy warns).
    pub warnings: Vec<String>,
}

impl SimulationResult {
    pub(crate) fn new(names: Vec<String>, types: Vec<VarType>) -> SimulationResult {
        SimulationResult {
            names,
            types,
            data: Vec::new(),
            stop_reason: StopReason::Completed,
            warnings: Vec::new(),
        }
    }

    pub fn width(&self) -> usize {
        1 + self.names.len()
    }

    pub fn len(&self) -> usize {
        self.data.len() / self.width()
    }

    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    pub fn row(&self, i: usize) -> &[f64] {
        let w = self.width();
        &self.data[i * w..(i + 1) * w]
    }

    pub fn time(&self) -> Vec<f64> {
        self.data.iter().step_by(self.width()).copied().collect()
    }

    /// The values of a recorded variable, or `None` if it was not recorded.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let j = 1 + self.names.iter().position(|n| n == name)?;
        Some(self.data.chunks_exact(self.width()).map(|r| r[j]).collect())
    }
}
