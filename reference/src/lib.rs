//! # quadload-reference
//!
//! The reference trajectory: the one type that the planner returns and the controllers
//! track, for any vehicle ([`quadload_physics::Vehicle`]), and the one place that reads and
//! writes its table, `reference.csv` = `time`, the vehicle's states, its inputs and its
//! derived columns: for the quadrotor with a load
//! `time,y_L,z_L,phi_L,phi_Q,dy_L,dz_L,dphi_L,dphi_Q,F1,F2,T`, for the plain quadrotor
//! `time,y,z,phi,dy,dz,dphi,F1,F2`.
//!
//! What must hold:
//! - each row is a knot: its time, its state, the input held from it to the next knot (the
//!   last row repeats the last input) and the vehicle's derived columns under that input
//!   ([`Vehicle::DERIVED_NAMES`], the load vehicle's tension `T`: written for people and
//!   plots; reading ignores them);
//! - the columns are found by name, so a table of one vehicle read as another's fails
//!   naming the first state column it lacks;
//! - numbers are written with 17 significant digits, so a table read back is the same
//!   reference to the last bit, and passing a reference in memory or through a file are one;
//! - between knots the state follows the planner's own discretization of its model from the
//!   last knot: [`RK4_SUBSTEPS`] classic RK4 steps ([`quadload_physics::rk4`]) per interval
//!   of equal length, the last one shortened to end at `t`; after the last knot it is the
//!   final state with hover input. The table does not carry the number of substeps: it is
//!   this crate's constant, the planner's `nlp::SUBSTEPS`.
//!
//! [`corridor`]: the planner's corridor beside the reference, `corridor.csv` (at every knot,
//! a separating line between each body and each nearby obstacle), read and written.

pub mod corridor;

use std::fmt::Write as _;
use std::path::Path;

use nalgebra::SVector;
use quadload_physics::{rk4, Params, Vehicle};
use thiserror::Error;

/// RK4 steps per knot interval in the planner's dynamics constraints, hence in
/// [`Reference::at`] between knots: the state at `t_k + tau` is `j` steps of `h / RK4_SUBSTEPS`
/// from knot `k` followed by one step of the remainder (`h = t_{k+1} - t_k`), so the
/// interpolation passes through the planner's substep states and lands on its next knot.
pub const RK4_SUBSTEPS: usize = 3;

/// The header of `reference.csv` for `V`: `time`, its states, inputs and derived columns.
pub fn header<V: Vehicle<NX, NU>, const NX: usize, const NU: usize>() -> String {
    std::iter::once("time")
        .chain(V::STATE_NAMES)
        .chain(V::INPUT_NAMES)
        .chain(V::DERIVED_NAMES.iter().copied())
        .collect::<Vec<_>>()
        .join(",")
}

/// The largest table file read (64 MiB): a plan of 1000 intervals writes about 300 kB, and a
/// path from outside (an FMU parameter or state) may name anything.
pub const MAX_TABLE_BYTES: u64 = 64 << 20;

/// The text of a table file: a regular file (not a device such as `/dev/zero`, which never
/// ends, a FIFO or a folder) of at most [`MAX_TABLE_BYTES`], UTF-8. The error says which.
pub(crate) fn read_table(path: &Path) -> Result<String, String> {
    use std::io::Read;
    let file = std::fs::File::open(path).map_err(|e| e.to_string())?;
    let metadata = file.metadata().map_err(|e| e.to_string())?;
    if !metadata.is_file() {
        return Err("not a regular file (a folder, a device or a FIFO)".into());
    }
    let mut bytes = Vec::new();
    // The size is checked on what is read, not on the metadata alone: a file may grow.
    file.take(MAX_TABLE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| e.to_string())?;
    if bytes.len() as u64 > MAX_TABLE_BYTES {
        return Err(format!(
            "larger than {MAX_TABLE_BYTES} bytes, the most a table file may have"
        ));
    }
    String::from_utf8(bytes).map_err(|_| "stream did not contain valid UTF-8".into())
}

/// A problem with a reference table; the message names the file, the line and the column.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum ReferenceError {
    #[error("{file}: cannot read the reference table: {message}")]
    Io { file: String, message: String },
    #[error("{file}: the reference table is empty (expected a header line and at least two rows)")]
    Empty { file: String },
    #[error("{file}: line 1: the header lacks column \"{column}\" (expected the {vehicle}'s {expected})")]
    MissingColumn {
        file: String,
        column: String,
        vehicle: &'static str,
        expected: String,
    },
    #[error("{file}: line {line}: {found} fields, expected {expected} as in the header")]
    ShortRow {
        file: String,
        line: usize,
        found: usize,
        expected: usize,
    },
    #[error("{file}: line {line}, column {column} ({name}): \"{text}\" is not a finite number")]
    BadNumber {
        file: String,
        line: usize,
        column: usize,
        name: String,
        text: String,
    },
    #[error("{file}: line {line}: time {time} does not increase (previous row: {previous})")]
    TimeNotIncreasing {
        file: String,
        line: usize,
        time: f64,
        previous: f64,
    },
    #[error("{file}: only {rows} row(s): a reference needs at least two knots")]
    TooShort { file: String, rows: usize },
}

/// A reference trajectory of a vehicle with `NX` states and `NU` inputs (by default the
/// quadrotor with a load): knots with states and the inputs held from each knot to the next.
#[derive(Clone, Debug, PartialEq)]
pub struct Reference<const NX: usize = 8, const NU: usize = 2> {
    pub times: Vec<f64>,
    pub states: Vec<SVector<f64, NX>>,
    /// `inputs[k]` is held on `[times[k], times[k + 1])`.
    pub inputs: Vec<SVector<f64, NU>>,
}

impl Reference {
    /// Reads a load vehicle's `reference.csv` ([`Reference::load_for`] with [`Params`]).
    pub fn load(path: &Path) -> Result<Self, ReferenceError> {
        Self::load_for::<Params>(path)
    }

    /// Parses a load vehicle's table ([`Reference::parse_for`] with [`Params`]).
    pub fn parse(text: &str, file: &str) -> Result<Self, ReferenceError> {
        Self::parse_for::<Params>(text, file)
    }
}

impl<const NX: usize, const NU: usize> Reference<NX, NU> {
    /// The reference of a plan with uniform step `h`: knots `states[0..=n]` at `k h`, inputs
    /// `inputs[0..n]` (the last knot repeats the last input).
    pub fn from_uniform_knots(
        h: f64,
        states: &[SVector<f64, NX>],
        inputs: &[SVector<f64, NU>],
    ) -> Self {
        let n = inputs.len();
        Self {
            times: (0..states.len()).map(|k| h * k as f64).collect(),
            states: states.to_vec(),
            inputs: (0..states.len())
                .map(|k| inputs[k.min(n.saturating_sub(1))])
                .collect(),
        }
    }

    /// Reads the `reference.csv` of vehicle `V`.
    pub fn load_for<V: Vehicle<NX, NU>>(path: &Path) -> Result<Self, ReferenceError> {
        let file = path.display().to_string();
        let text = read_table(path).map_err(|message| ReferenceError::Io {
            file: file.clone(),
            message,
        })?;
        Self::parse_for::<V>(&text, &file)
    }

    /// Parses the CSV text of vehicle `V`'s table; `file` names it in errors.
    pub fn parse_for<V: Vehicle<NX, NU>>(text: &str, file: &str) -> Result<Self, ReferenceError> {
        let f = || file.to_string();
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let (_, header_line) = lines
            .next()
            .ok_or_else(|| ReferenceError::Empty { file: f() })?;
        let names: Vec<&str> = header_line.split(',').map(str::trim).collect();
        let column = |name: &str| {
            names
                .iter()
                .position(|n| *n == name)
                .ok_or_else(|| ReferenceError::MissingColumn {
                    file: f(),
                    column: name.to_string(),
                    vehicle: V::NAME,
                    expected: header::<V, NX, NU>(),
                })
        };
        let time_col = column("time")?;
        let (mut state_cols, mut input_cols) = ([0; NX], [0; NU]);
        for (c, name) in state_cols.iter_mut().zip(V::STATE_NAMES) {
            *c = column(name)?;
        }
        for (c, name) in input_cols.iter_mut().zip(V::INPUT_NAMES) {
            *c = column(name)?;
        }
        let mut r = Reference {
            times: Vec::new(),
            states: Vec::new(),
            inputs: Vec::new(),
        };
        for (i, line) in lines {
            let line_no = i + 1;
            let cells: Vec<&str> = line.split(',').map(str::trim).collect();
            if cells.len() != names.len() {
                return Err(ReferenceError::ShortRow {
                    file: f(),
                    line: line_no,
                    found: cells.len(),
                    expected: names.len(),
                });
            }
            let num = |c: usize| -> Result<f64, ReferenceError> {
                cells[c]
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| ReferenceError::BadNumber {
                        file: f(),
                        line: line_no,
                        column: c + 1,
                        name: names[c].to_string(),
                        text: cells[c].to_string(),
                    })
            };
            let t = num(time_col)?;
            if let Some(&prev) = r.times.last() {
                if t <= prev {
                    return Err(ReferenceError::TimeNotIncreasing {
                        file: f(),
                        line: line_no,
                        time: t,
                        previous: prev,
                    });
                }
            }
            let mut x = SVector::<f64, NX>::zeros();
            for (s, &c) in state_cols.iter().enumerate() {
                x[s] = num(c)?;
            }
            let mut u = SVector::<f64, NU>::zeros();
            for (s, &c) in input_cols.iter().enumerate() {
                u[s] = num(c)?;
            }
            r.times.push(t);
            r.states.push(x);
            r.inputs.push(u);
        }
        if r.times.len() < 2 {
            return Err(ReferenceError::TooShort {
                file: f(),
                rows: r.times.len(),
            });
        }
        Ok(r)
    }

    /// The rows of the table: time, state, held input, the vehicle's derived columns.
    pub fn rows<V: Vehicle<NX, NU>>(&self, vehicle: &V) -> Vec<Vec<f64>> {
        self.times
            .iter()
            .zip(&self.states)
            .zip(&self.inputs)
            .map(|((&t, x), u)| {
                let mut row = Vec::with_capacity(1 + NX + NU + V::DERIVED_NAMES.len());
                row.push(t);
                row.extend(x.iter());
                row.extend(u.iter());
                row.extend(vehicle.derived(x, u));
                row
            })
            .collect()
    }

    /// `reference.csv` text; numbers with 17 significant digits so the table is exact.
    pub fn to_csv<V: Vehicle<NX, NU>>(&self, vehicle: &V) -> String {
        let mut s = header::<V, NX, NU>();
        s.push('\n');
        for row in self.rows(vehicle) {
            let cells: Vec<String> = row.iter().map(|v| format!("{v:.17e}")).collect();
            s.push_str(&cells.join(","));
            s.push('\n');
        }
        s
    }

    /// The same table in the Modelica Standard Library's text format for `CombiTimeTable`
    /// (`tableName = "reference"`, columns as in `reference.csv`). Use `smoothness =
    /// Modelica.Blocks.Types.Smoothness.ConstantSegments` for the inputs, which are held.
    pub fn to_combi_time_table<V: Vehicle<NX, NU>>(&self, vehicle: &V) -> String {
        let rows = self.rows(vehicle);
        let columns = 1 + NX + NU + V::DERIVED_NAMES.len();
        let mut s = String::from("#1\n");
        let _ = writeln!(
            s,
            "# quadload reference trajectory; columns: {}",
            header::<V, NX, NU>()
        );
        let _ = writeln!(s, "double reference({}, {columns})", rows.len());
        for row in rows {
            let cells: Vec<String> = row.iter().map(|v| format!("{v:.17e}")).collect();
            let _ = writeln!(s, "{}", cells.join(" "));
        }
        s
    }

    pub fn start_time(&self) -> f64 {
        self.times[0]
    }

    pub fn end_time(&self) -> f64 {
        self.times[self.times.len() - 1]
    }

    /// The reference state and input at `t`: the input held from the last knot, the state
    /// the planner's discretization of its model (`vehicle`) gives from that knot
    /// ([`RK4_SUBSTEPS`] RK4 steps per interval, the last one partial); before the first knot
    /// the first row; after the last knot the final state with hover input.
    pub fn at<V: Vehicle<NX, NU>>(
        &self,
        vehicle: &V,
        t: f64,
    ) -> (SVector<f64, NX>, SVector<f64, NU>) {
        let n = self.times.len();
        if t >= self.end_time() {
            return (self.states[n - 1], vehicle.hover_input());
        }
        if t <= self.start_time() {
            return (self.states[0], self.inputs[0]);
        }
        let k = self.times.partition_point(|&tk| tk <= t) - 1;
        let tau = t - self.times[k];
        let u = self.inputs[k];
        let dt = (self.times[k + 1] - self.times[k]) / RK4_SUBSTEPS as f64;
        let full = ((tau / dt).floor() as usize).min(RK4_SUBSTEPS - 1);
        let mut x = self.states[k];
        for _ in 0..full {
            x = rk4::vehicle_step(vehicle, &x, &u, dt);
        }
        (
            rk4::vehicle_step(vehicle, &x, &u, tau - full as f64 * dt),
            u,
        )
    }
}
