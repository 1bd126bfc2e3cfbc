//! The text of a result's CSV file, row by row: a header `time,<names>` (names with a
//! comma, quote or newline quoted), then one line per row; Reals in the shortest form that
//! reads back to the same f64, Integers and Booleans (0/1) as integers. [`CsvStream`] writes
//! a file as a run records its rows; [`crate::csv`] writes a result held in memory.

use std::io::{BufWriter, Write};
use std::path::Path;

use crate::variable::VarType;

pub(crate) fn write_header(w: &mut impl Write, names: &[String]) -> std::io::Result<()> {
    write!(w, "time")?;
    for n in names {
        if n.contains([',', '"', '\n']) {
            write!(w, ",\"{}\"", n.replace('"', "\"\""))?;
        } else {
            write!(w, ",{n}")?;
        }
    }
    writeln!(w)
}

pub(crate) fn write_row(w: &mut impl Write, row: &[f64], types: &[VarType]) -> std::io::Result<()> {
    write!(w, "{:?}", row[0])?;
    for (v, ty) in row[1..].iter().zip(types) {
        match ty {
            VarType::Real => write!(w, ",{v:?}")?,
            _ => write!(w, ",{}", *v as i64)?,
        }
    }
    writeln!(w)
}

/// A CSV result file written row by row as a run records them (the same text as
/// [`SimulationResult::write_csv`]).
#[derive(Debug)]
pub(crate) struct CsvStream {
    out: BufWriter<std::fs::File>,
}

impl CsvStream {
    pub(crate) fn create(path: &Path, names: &[String]) -> std::io::Result<CsvStream> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)?;
        }
        let file = std::fs::File::create(path)?;
        let mut out = BufWriter::with_capacity(1 << 16, file);
        write_header(&mut out, names)?;
        Ok(CsvStream { out })
    }

    pub(crate) fn row(&mut self, row: &[f64], types: &[VarType]) -> std::io::Result<()> {
        write_row(&mut self.out, row, types)
    }

    pub(crate) fn finish(mut self) -> std::io::Result<()> {
        self.out.flush()
    }
}
