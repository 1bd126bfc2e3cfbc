//! A flight's recorded table as the project's master writes it (`quadload simulate`, the
//! demo's and the sweeps' runs): a header `time,<names>` (names with a comma or a quote in
//! double quotes), then one row of numbers per communication point; Booleans as 0/1.
//!
//! What must hold: columns are found by name (a closed loop's are prefixed by their
//! component, `plant.y_L`; a single FMU's are not, [`FlownTable::state_column`] accepts
//! both); every row has every column; every number is finite (the master writes no NaN);
//! time never decreases. Each refusal names the file, the line and the column.

use std::path::Path;

use crate::error::ViewerError;

/// The largest table read (256 MiB: 10^6 rows of 30 columns is about 200 MB).
pub const MAX_TABLE_BYTES: u64 = 256 << 20;

/// The columns of a recorded flight.
#[derive(Clone, Debug, PartialEq)]
pub struct FlownTable {
    /// The file the table came from (for messages).
    pub file: String,
    /// Column names, `time` first.
    pub names: Vec<String>,
    /// One vector per column, in the order of `names`.
    pub columns: Vec<Vec<f64>>,
}

impl FlownTable {
    /// Reads a result file.
    pub fn load(path: &Path) -> Result<Self, ViewerError> {
        let file = path.display().to_string();
        let io = |message: String| ViewerError::Io {
            path: path.to_path_buf(),
            message,
        };
        let meta = std::fs::metadata(path).map_err(|e| io(e.to_string()))?;
        if !meta.is_file() {
            return Err(io("not a regular file".into()));
        }
        if meta.len() > MAX_TABLE_BYTES {
            return Err(io(format!(
                "{} bytes: larger than the {MAX_TABLE_BYTES} bytes a flight table may have",
                meta.len()
            )));
        }
        let text = std::fs::read_to_string(path).map_err(|e| io(e.to_string()))?;
        Self::parse(&text, &file)
    }

    /// Parses the CSV text; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Self, ViewerError> {
        let bad = |line: usize, what: String| ViewerError::Table {
            file: file.to_string(),
            line,
            what,
        };
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let (_, header) = lines
            .next()
            .ok_or_else(|| bad(1, "empty: expected a header time,<names>".into()))?;
        let names = split_header(header).map_err(|what| bad(1, what))?;
        if names.first().map(String::as_str) != Some("time") {
            return Err(bad(
                1,
                format!(
                    "the first column is {:?}: expected time (a result of the project's master)",
                    names.first().map(String::as_str).unwrap_or("")
                ),
            ));
        }
        let mut seen = std::collections::HashSet::new();
        if let Some(twice) = names.iter().find(|n| !seen.insert(n.as_str())) {
            return Err(bad(1, format!("column {twice:?} appears twice")));
        }
        let mut columns = vec![Vec::new(); names.len()];
        for (i, line) in lines {
            let line_no = i + 1;
            let cells: Vec<&str> = line.split(',').map(str::trim).collect();
            if cells.len() != names.len() {
                return Err(bad(
                    line_no,
                    format!("{} cells: expected {}", cells.len(), names.len()),
                ));
            }
            for (c, cell) in cells.iter().enumerate() {
                let v = cell
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| {
                        bad(
                            line_no,
                            format!("column {} = {cell:?}: expected a finite number", names[c]),
                        )
                    })?;
                columns[c].push(v);
            }
            let time = &columns[0];
            if time.len() > 1 && time[time.len() - 1] < time[time.len() - 2] {
                return Err(bad(
                    line_no,
                    format!(
                        "time {} is before the previous row's {}",
                        time[time.len() - 1],
                        time[time.len() - 2]
                    ),
                ));
            }
        }
        if columns[0].is_empty() {
            return Err(bad(1, "no rows: expected at least one".into()));
        }
        Ok(Self {
            file: file.to_string(),
            names,
            columns,
        })
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.columns[0].len()
    }

    /// Always `false`: a table has at least one row.
    pub fn is_empty(&self) -> bool {
        self.columns[0].is_empty()
    }

    /// The time column.
    pub fn time(&self) -> &[f64] {
        &self.columns[0]
    }

    /// The column named `name`, if recorded.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|c| self.columns[c].as_slice())
    }

    /// The first of `names` that is recorded, with its name.
    pub fn first_of<'a>(&self, names: &[&'a str]) -> Option<(&'a str, &[f64])> {
        names
            .iter()
            .find_map(|name| self.column(name).map(|c| (*name, c)))
    }

    /// A plant variable: `plant.NAME` (a closed loop) or `NAME` (the plant FMU alone).
    pub fn state_column(&self, name: &str) -> Option<&[f64]> {
        self.column(&format!("plant.{name}"))
            .or_else(|| self.column(name))
    }

    /// [`state_column`](Self::state_column), or the error naming the file and the column.
    pub fn require_state(&self, name: &str, vehicle: &str) -> Result<&[f64], ViewerError> {
        self.state_column(name)
            .ok_or_else(|| ViewerError::MissingColumn {
                file: self.file.clone(),
                column: format!("plant.{name}"),
                why: format!("a state of the {vehicle} (the scenario's vehicle)"),
            })
    }
}

/// The header's names; a name in double quotes may hold commas (`""` is a quote).
fn split_header(header: &str) -> Result<Vec<String>, String> {
    let mut names = Vec::new();
    let mut chars = header.chars().peekable();
    loop {
        let mut name = String::new();
        while chars.peek() == Some(&' ') {
            chars.next();
        }
        if chars.peek() == Some(&'"') {
            chars.next();
            loop {
                match chars.next() {
                    Some('"') if chars.peek() == Some(&'"') => {
                        chars.next();
                        name.push('"');
                    }
                    Some('"') => break,
                    Some(c) => name.push(c),
                    None => return Err("a quoted column name is not closed".into()),
                }
            }
            while chars.peek().is_some_and(|c| *c != ',') {
                if chars.next() != Some(' ') {
                    return Err(format!("text after the quoted column name {name:?}"));
                }
            }
        } else {
            while let Some(c) = chars.peek().copied().filter(|c| *c != ',') {
                name.push(c);
                chars.next();
            }
            name = name.trim().to_string();
        }
        if name.is_empty() {
            return Err(format!("column {} has no name", names.len() + 1));
        }
        names.push(name);
        match chars.next() {
            Some(',') => continue,
            _ => return Ok(names),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_are_found_by_name_with_or_without_the_component() {
        let t =
            FlownTable::parse("time,plant.y_L,\"a,\"\"b\"\"\"\n0,1,2\n0.5,3,4\n", "x.csv").unwrap();
        assert_eq!(t.names, ["time", "plant.y_L", "a,\"b\""]);
        assert_eq!(t.state_column("y_L"), Some(&[1.0, 3.0][..]));
        assert_eq!(t.column("a,\"b\""), Some(&[2.0, 4.0][..]));
        let single = FlownTable::parse("time,y_L\n0,1\n", "y.csv").unwrap();
        assert_eq!(single.state_column("y_L"), Some(&[1.0][..]));
    }

    #[test]
    fn bad_tables_are_refused_naming_file_line_and_column() {
        let cases = [
            ("", "x.csv:1"),
            ("y,time\n1,2\n", "expected time"),
            ("time,a\n", "no rows"),
            ("time,a\n0,1\n1\n", "x.csv:3: 1 cells: expected 2"),
            ("time,a\n0,nan\n", "column a = \"nan\""),
            ("time,a\n0,1e999\n", "expected a finite number"),
            ("time,a\n1,0\n0.5,0\n", "x.csv:3: time 0.5 is before"),
            ("time,a,a\n0,1,2\n", "appears twice"),
            ("time,\"a\n0,1\n", "not closed"),
            ("time,,b\n0,1,2\n", "column 2 has no name"),
        ];
        for (text, expected) in cases {
            let e = FlownTable::parse(text, "x.csv").unwrap_err().to_string();
            assert!(e.contains(expected), "{text:?}: {e}");
        }
    }
}
