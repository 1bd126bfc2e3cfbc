//! The CSV form of a [`SimulationResult`]: a header `time,<names>` (names with a comma, quote
//! or newline quoted), then one line per row; Reals in the shortest form that reads back to
//! the same f64 (what the fmpy comparisons rely on to the last bit), Integers and Booleans
//! (0/1) as integers.

use std::io::Write;
use std::path::Path;

use crate::csv_format::{write_header, write_row};
use crate::error::MasterError;
use crate::result::SimulationResult;

impl SimulationResult {
    /// The CSV text: a header `time,<names>`, then one line per row; Reals in the shortest
    /// form that reads back to the same f64, Integers and Booleans (0/1) as integers.
    pub fn write_csv_to(&self, mut w: impl Write) -> std::io::Result<()> {
        write_header(&mut w, &self.names)?;
        for row in self.data.chunks_exact(self.width()) {
            write_row(&mut w, row, &self.types)?;
        }
        Ok(())
    }

    /// Writes the CSV file (see [`SimulationResult::write_csv_to`]). A streamed result's rows
    /// are in its own file, not here: refused rather than writing a header alone.
    pub fn write_csv(&self, path: &Path) -> Result<(), MasterError> {
        let write_error = |source| MasterError::Write {
            path: path.to_path_buf(),
            source,
        };
        if let Some(streamed) = self.streamed_to() {
            return Err(write_error(std::io::Error::other(format!(
                "the rows were streamed to {} and are not held in memory",
                streamed.display()
            ))));
        }
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(write_error)?;
        }
        let file = std::fs::File::create(path).map_err(write_error)?;
        let mut w = std::io::BufWriter::new(file);
        self.write_csv_to(&mut w).map_err(write_error)?;
        w.flush().map_err(write_error)
    }
}
