//! Recorded trajectories and their CSV form.

use std::io::Write;
use std::path::Path;

use crate::error::MasterError;
use crate::fmu::VarType;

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

    /// The CSV text: a header `time,<names>`, then one line per row; Reals in the shortest
    /// form that reads back to the same f64, Integers and Booleans (0/1) as integers.
    pub fn write_csv_to(&self, mut w: impl Write) -> std::io::Result<()> {
        write!(w, "time")?;
        for n in &self.names {
            if n.contains([',', '"', '\n']) {
                write!(w, ",\"{}\"", n.replace('"', "\"\""))?;
            } else {
                write!(w, ",{n}")?;
            }
        }
        writeln!(w)?;
        for row in self.data.chunks_exact(self.width()) {
            write!(w, "{:?}", row[0])?;
            for (v, ty) in row[1..].iter().zip(&self.types) {
                match ty {
                    VarType::Real => write!(w, ",{v:?}")?,
                    _ => write!(w, ",{}", *v as i64)?,
                }
            }
            writeln!(w)?;
        }
        Ok(())
    }

    /// Writes the CSV file (see [`SimulationResult::write_csv_to`]).
    pub fn write_csv(&self, path: &Path) -> Result<(), MasterError> {
        let werr = |source| MasterError::Write {
            path: path.to_path_buf(),
            source,
        };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(werr)?;
        }
        let file = std::fs::File::create(path).map_err(werr)?;
        let mut w = std::io::BufWriter::new(file);
        self.write_csv_to(&mut w).map_err(werr)?;
        w.flush().map_err(werr)
    }
}
