//! Input tables (`time,<input names>`, as fmpy's `input=` arrays) and their application to an
//! FMU exactly as fmpy's `Input` class does it: continuous Real inputs linearly interpolated
//! (left value at a repeated time stamp before the event, right value after it), discrete and
//! non-Real inputs held; input events at repeated time stamps and at changes of discrete
//! inputs.

use std::path::Path;

use fmi::fmi2::schema::{Causality, Variability};

use crate::calls::CallError;
use crate::error::MasterError;
use crate::fmu::Fmu;
use crate::unit::{Common, Refs};
use crate::variable::{VarType, Variable, Wire};

/// `math.isclose(a, b)` with Python's defaults (rel_tol = 1e-9, abs_tol = 0).
pub fn isclose(a: f64, b: f64) -> bool {
    if a == b {
        return true;
    }
    if a.is_infinite() || b.is_infinite() {
        return false;
    }
    let diff = (a - b).abs();
    diff <= 1e-9 * a.abs().max(b.abs())
}

/// A table of input signals: a time column (non-decreasing; a repeated time stamp is a step
/// change) and one column per variable.
#[derive(Clone, Debug)]
pub struct InputTable {
    /// Where the table comes from (a file name), for error messages.
    pub source: String,
    pub names: Vec<String>,
    pub time: Vec<f64>,
    /// `columns[j][i]`: value of `names[j]` at `time[i]`.
    pub columns: Vec<Vec<f64>>,
}

impl InputTable {
    /// A table from columns; checks the shape, finiteness and order of time.
    pub fn new(
        source: impl Into<String>,
        names: Vec<String>,
        time: Vec<f64>,
        columns: Vec<Vec<f64>>,
    ) -> Result<InputTable, MasterError> {
        let table = InputTable {
            source: source.into(),
            names,
            time,
            columns,
        };
        table.check()?;
        Ok(table)
    }

    fn error(&self, message: String) -> MasterError {
        MasterError::Input {
            path: self.source.clone(),
            message,
        }
    }

    fn check(&self) -> Result<(), MasterError> {
        if self.time.is_empty() {
            return Err(self.error("the table has no rows".into()));
        }
        if self.names.len() != self.columns.len() {
            return Err(self.error(format!(
                "{} names for {} columns",
                self.names.len(),
                self.columns.len()
            )));
        }
        for (j, name) in self.names.iter().enumerate() {
            if self.names[..j].contains(name) {
                return Err(self.error(format!("column \"{name}\" appears twice")));
            }
            if self.columns[j].len() != self.time.len() {
                return Err(self.error(format!(
                    "column \"{name}\" has {} values for {} time stamps",
                    self.columns[j].len(),
                    self.time.len()
                )));
            }
        }
        for (i, t) in self.time.iter().enumerate() {
            if !t.is_finite() {
                return Err(self.error(format!("time stamp {t} (row {}) is not finite", i + 1)));
            }
            if i > 0 && *t < self.time[i - 1] {
                return Err(self.error(format!(
                    "time is not sorted: {} (row {}) comes after {} (row {})",
                    t,
                    i + 1,
                    self.time[i - 1],
                    i
                )));
            }
        }
        Ok(())
    }

    /// Reads a CSV file: a header line of names (the first is the time column; names may be
    /// double-quoted), then rows of numbers (`true`/`false` accepted for Booleans).
    pub fn read_csv(path: &Path) -> Result<InputTable, MasterError> {
        let text = std::fs::read_to_string(path).map_err(|e| MasterError::Input {
            path: path.display().to_string(),
            message: format!("cannot read it: {e}"),
        })?;
        InputTable::parse_csv(&text, &path.display().to_string())
    }

    /// Parses CSV text (see [`InputTable::read_csv`]); `source` names it in errors.
    pub fn parse_csv(text: &str, source: &str) -> Result<InputTable, MasterError> {
        let err = |message: String| MasterError::Input {
            path: source.to_string(),
            message,
        };
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let (_, header) = lines
            .next()
            .ok_or_else(|| err("the file is empty".into()))?;
        let header: Vec<String> = header
            .split(',')
            .map(|h| h.trim().trim_matches('"').to_string())
            .collect();
        if header.len() < 2 {
            return Err(err(
                "the header must name the time column and at least one input".into(),
            ));
        }
        let names = header[1..].to_vec();
        let mut time = Vec::new();
        let mut columns = vec![Vec::new(); names.len()];
        for (lineno, line) in lines {
            let cells: Vec<&str> = line.split(',').map(str::trim).collect();
            if cells.len() != header.len() {
                return Err(err(format!(
                    "line {} has {} values, the header has {} names",
                    lineno + 1,
                    cells.len(),
                    header.len()
                )));
            }
            for (j, cell) in cells.iter().enumerate() {
                let v = match cell.to_ascii_lowercase().as_str() {
                    "true" => 1.0,
                    "false" => 0.0,
                    _ => cell.parse::<f64>().map_err(|_| {
                        err(format!(
                            "line {}: \"{}\" in column \"{}\" is not a number",
                            lineno + 1,
                            cell,
                            header[j]
                        ))
                    })?,
                };
                if j == 0 {
                    time.push(v);
                } else {
                    columns[j - 1].push(v);
                }
            }
        }
        InputTable::new(source, names, time, columns)
    }
}

/// Which table entries give a value at a time (fmpy's `Input.interpolate`).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Pick {
    At(usize),
    Lerp {
        i0: usize,
        i1: usize,
        w0: f64,
        w1: f64,
    },
}

fn pick(t: &[f64], time: f64, discrete: bool, after_event: bool) -> Pick {
    let n = t.len();
    if n < 2 {
        return Pick::At(0);
    }
    // numpy.searchsorted(t, time) (side 'left')
    let i0 = t.partition_point(|&x| x < time);
    if i0 == 0 {
        return Pick::At(0);
    }
    if i0 == n {
        return Pick::At(n - 1);
    }
    if discrete {
        let mut i = i0 - 1;
        if after_event {
            while i + 1 < n && (t[i + 1] < time || isclose(time, t[i + 1])) {
                i += 1;
            }
        }
        return Pick::At(i);
    }
    if isclose(time, t[i0]) && i0 < n - 1 && isclose(t[i0], t[i0 + 1]) {
        let mut i0 = i0;
        if after_event {
            while i0 < n - 1 && isclose(t[i0], t[i0 + 1]) {
                i0 += 1;
            }
        }
        return Pick::At(i0);
    }
    let i0 = i0 - 1;
    let i1 = i0 + 1;
    let w0 = (t[i1] - time) / (t[i1] - t[i0]);
    Pick::Lerp {
        i0,
        i1,
        w0,
        w1: 1.0 - w0,
    }
}

/// The inputs of one wire type (and, for Reals, of one interpolation) with their table
/// columns.
struct Group {
    wire: Wire,
    /// One column per input; Integer, Enumeration and Boolean columns converted as numpy
    /// converts them to C int (FMI 3.0 integer types are truncated when set).
    columns: Vec<Vec<f64>>,
    variables: Vec<Variable>,
    /// The inputs' value references and the values to set.
    refs: Refs,
}

/// An input table bound to an FMU's variables.
pub(crate) struct Input {
    t: Vec<f64>,
    events: Vec<f64>,
    /// Continuous Reals by wire type (FMI 3.0: Float64, Float32).
    continuous: Vec<Group>,
    discrete: Vec<Group>,
    /// Settable-by-table variables the table does not give (fmpy prints a warning for inputs).
    pub missing_inputs: Vec<String>,
}

impl Input {
    /// Binds `table` to `fmu`; unknown columns and columns that are not inputs (nor tunable
    /// variables) are errors.
    pub fn bind(fmu: &Fmu, table: &InputTable) -> Result<Input, MasterError> {
        let err = |message: String| MasterError::Input {
            path: table.source.clone(),
            message,
        };
        let unknown: Vec<&str> = table
            .names
            .iter()
            .filter(|n| fmu.variable(n).is_none())
            .map(String::as_str)
            .collect();
        if !unknown.is_empty() {
            return Err(err(format!(
                "unknown column{} {} (no such variable in {})",
                if unknown.len() > 1 { "s" } else { "" },
                unknown
                    .iter()
                    .map(|n| format!("\"{n}\""))
                    .collect::<Vec<_>>()
                    .join(", "),
                fmu.path.display()
            )));
        }
        let mut continuous: Vec<Group> = Vec::new();
        let mut discrete: Vec<Group> = Vec::new();
        let mut missing_inputs = Vec::new();
        let mut used = vec![false; table.names.len()];
        for v in &fmu.variables {
            if v.causality != Causality::Input && v.variability != Variability::Tunable {
                continue;
            }
            let Some(j) = table.names.iter().position(|n| *n == v.name) else {
                if v.causality == Causality::Input {
                    missing_inputs.push(v.name.clone());
                }
                continue;
            };
            used[j] = true;
            if v.ty == VarType::String {
                return Err(err(format!(
                    "column \"{}\": String inputs cannot be given by a table",
                    v.name
                )));
            }
            if v.is_array() || v.wire() == Wire::Fmi3(crate::variable::Fmi3Type::Binary) {
                return Err(err(format!(
                    "column \"{}\": {} inputs cannot be given by a table",
                    v.name,
                    if v.is_array() { "array" } else { "Binary" }
                )));
            }
            let column = &table.columns[j];
            let groups = if v.is_continuous_real() {
                &mut continuous
            } else {
                &mut discrete
            };
            let k = match groups.iter().position(|g| g.wire == v.wire()) {
                Some(k) => k,
                None => {
                    groups.push(Group::new(v));
                    groups.len() - 1
                }
            };
            let group = &mut groups[k];
            group.variables.push(v.clone());
            group.columns.push(if v.ty == VarType::Real {
                column.clone()
            } else {
                column.iter().map(|&x| x as i32 as f64).collect()
            });
        }
        for g in continuous.iter_mut().chain(discrete.iter_mut()) {
            g.refs = Refs::new(g.variables.iter());
        }
        if let Some(j) = used.iter().position(|u| !u) {
            let v = fmu.variable(&table.names[j]).unwrap();
            return Err(err(format!(
                "column \"{}\": the variable is not an input (causality=\"{}\", \
                 variability=\"{}\")",
                v.name, v.causality, v.variability
            )));
        }

        // fmpy's Input.findEvents
        let t = table.time.clone();
        let mut events = vec![f64::INFINITY];
        if t.len() >= 2 {
            for i in 0..t.len() - 1 {
                if t[i + 1] == t[i] {
                    events.push(t[i]);
                }
            }
            for (j, name) in table.names.iter().enumerate() {
                let v = fmu.variable(name).unwrap();
                if matches!(v.variability, Variability::Discrete | Variability::Tunable) {
                    let y = &table.columns[j];
                    for i in 0..y.len() - 1 {
                        if y[i + 1] != y[i] {
                            events.push(t[i + 1]);
                        }
                    }
                }
            }
        }
        events.sort_by(f64::total_cmp);
        events.dedup();
        Ok(Input {
            t,
            events,
            continuous,
            discrete,
            missing_inputs,
        })
    }

    /// One input of each group: the setters `apply` calls are theirs.
    pub fn setter_variables(&self) -> Vec<&Variable> {
        self.continuous
            .iter()
            .chain(self.discrete.iter())
            .filter_map(|g| g.variables.first())
            .collect()
    }

    /// fmpy's `Input.nextEvent`: the first input event after `time` (not close to it).
    pub fn next_event(&self, time: f64) -> f64 {
        self.events
            .iter()
            .copied()
            .find(|&t| t > time && !isclose(t, time))
            .unwrap_or(f64::INFINITY)
    }

    /// fmpy's `Input.apply(time, after_event=...)`: the continuous Reals, then each discrete
    /// group in the order of its first variable. Returns the failing setter's name.
    pub fn apply(
        &mut self,
        instance: &mut (impl Common + ?Sized),
        time: f64,
        after_event: bool,
    ) -> Result<(), CallError> {
        self.apply_part(instance, time, after_event, true)?;
        self.apply_part(instance, time, after_event, false)
    }

    /// The continuous Reals only (`continuous`), or the discrete groups only: a Model
    /// Exchange run sets the latter in event mode only, as fmpy does and FMI 3.0 requires.
    pub fn apply_part(
        &mut self,
        instance: &mut (impl Common + ?Sized),
        time: f64,
        after_event: bool,
        continuous: bool,
    ) -> Result<(), CallError> {
        let groups = if continuous {
            &mut self.continuous
        } else {
            &mut self.discrete
        };
        for g in groups {
            let p = pick(&self.t, time, !continuous, after_event);
            g.fill(p);
            g.refs.set(instance)?;
        }
        Ok(())
    }
}

impl Group {
    /// The group of `first`'s wire type, empty.
    fn new(first: &Variable) -> Group {
        Group {
            wire: first.wire(),
            columns: Vec::new(),
            variables: Vec::new(),
            refs: Refs::default(),
        }
    }

    fn fill(&mut self, p: Pick) {
        let values = &mut self.refs.values;
        match p {
            Pick::At(i) => {
                for (b, col) in values.iter_mut().zip(&self.columns) {
                    *b = col[i];
                }
            }
            Pick::Lerp { i0, i1, w0, w1 } => {
                // Only continuous Real groups interpolate.
                for (b, col) in values.iter_mut().zip(&self.columns) {
                    *b = w0 * col[i0] + w1 * col[i1];
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pick_matches_fmpy_interpolate() {
        let t = [0.0, 1.0, 1.0, 2.0];
        assert_eq!(pick(&t, -1.0, false, true), Pick::At(0));
        assert_eq!(pick(&t, 3.0, false, true), Pick::At(3));
        assert_eq!(pick(&t, 1.0, false, false), Pick::At(1));
        assert_eq!(pick(&t, 1.0, false, true), Pick::At(2));
        assert_eq!(
            pick(&t, 0.25, false, true),
            Pick::Lerp {
                i0: 0,
                i1: 1,
                w0: 0.75,
                w1: 0.25
            }
        );
        assert_eq!(pick(&t, 1.0, true, false), Pick::At(0));
        assert_eq!(pick(&t, 1.0, true, true), Pick::At(2));
        assert_eq!(pick(&t, 1.5, true, true), Pick::At(2));
        assert_eq!(pick(&[0.5], 7.0, false, true), Pick::At(0));
    }

    #[test]
    fn csv_tables_are_checked() {
        let ok = InputTable::parse_csv("time,u\n0,1\n1,2\n1,3\n", "t.csv").unwrap();
        assert_eq!(ok.time, vec![0.0, 1.0, 1.0]);
        let e = InputTable::parse_csv("time,u\n0,1\n2,2\n1,3\n", "t.csv").unwrap_err();
        assert!(e.to_string().contains("not sorted"), "{e}");
        let e = InputTable::parse_csv("time,u\n0,x\n", "t.csv").unwrap_err();
        assert!(e.to_string().contains("not a number"), "{e}");
        let e = InputTable::parse_csv("time,u\n0\n", "t.csv").unwrap_err();
        assert!(e.to_string().contains("line 2"), "{e}");
    }

    #[test]
    fn isclose_is_pythons() {
        assert!(isclose(1.0, 1.0 + 1e-10));
        assert!(!isclose(0.0, 1e-300));
        assert!(isclose(f64::INFINITY, f64::INFINITY));
    }
}
