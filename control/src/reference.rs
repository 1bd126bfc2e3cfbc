//! The planner's reference table: `time,y_L,z_L,phi_L,phi_Q,dy_L,dz_L,dphi_L,dphi_Q,F1,F2,T`.

use std::path::Path;

use quadload_physics::taut::{self, STATE_NAMES};
use quadload_physics::{Input, Params, State};
use thiserror::Error;

/// A problem with a reference table; the message names the file, the line and the column.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum ReferenceError {
    #[error("{file}: cannot read the reference table: {message}")]
    Io { file: String, message: String },
    #[error("{file}: the reference table is empty (expected a header line and at least two rows)")]
    Empty { file: String },
    #[error("{file}: line 1: the header lacks column \"{column}\" (expected time,y_L,z_L,phi_L,phi_Q,dy_L,dz_L,dphi_L,dphi_Q,F1,F2[,T])")]
    MissingColumn { file: String, column: String },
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

/// A reference trajectory: knots with states and the inputs held from each knot to the next.
#[derive(Clone, Debug, PartialEq)]
pub struct Reference {
    pub times: Vec<f64>,
    pub states: Vec<State>,
    /// `inputs[k]` is held on `[times[k], times[k + 1])`.
    pub inputs: Vec<Input>,
}

impl Reference {
    pub fn load(path: &Path) -> Result<Self, ReferenceError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ReferenceError::Io {
            file: file.clone(),
            message: e.to_string(),
        })?;
        Self::parse(&text, &file)
    }

    /// Parses the CSV text; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Self, ReferenceError> {
        let f = || file.to_string();
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let (_, header) = lines
            .next()
            .ok_or_else(|| ReferenceError::Empty { file: f() })?;
        let names: Vec<&str> = header.split(',').map(str::trim).collect();
        let column = |name: &str| {
            names
                .iter()
                .position(|n| *n == name)
                .ok_or_else(|| ReferenceError::MissingColumn {
                    file: f(),
                    column: name.to_string(),
                })
        };
        let time_col = column("time")?;
        let state_cols = STATE_NAMES
            .iter()
            .map(|n| column(n))
            .collect::<Result<Vec<_>, _>>()?;
        let input_cols = [column("F1")?, column("F2")?];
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
            let mut x = State::zeros();
            for (s, &c) in state_cols.iter().enumerate() {
                x[s] = num(c)?;
            }
            r.times.push(t);
            r.states.push(x);
            r.inputs
                .push(Input::new(num(input_cols[0])?, num(input_cols[1])?));
        }
        if r.times.len() < 2 {
            return Err(ReferenceError::TooShort {
                file: f(),
                rows: r.times.len(),
            });
        }
        Ok(r)
    }

    pub fn start_time(&self) -> f64 {
        self.times[0]
    }

    pub fn end_time(&self) -> f64 {
        self.times[self.times.len() - 1]
    }

    /// The reference state and input at `t`: the input held from the last knot, the state one
    /// RK4 step of the planner's model (`params`) from that knot; before the first knot the
    /// first row; after the last knot the final state with hover input.
    pub fn at(&self, params: &Params, t: f64) -> (State, Input) {
        let n = self.times.len();
        if t >= self.end_time() {
            return (self.states[n - 1], taut::hover_input(params));
        }
        if t <= self.start_time() {
            return (self.states[0], self.inputs[0]);
        }
        let k = self.times.partition_point(|&tk| tk <= t) - 1;
        let tau = t - self.times[k];
        let u = self.inputs[k];
        (rk4(params, &self.states[k], &u, tau), u)
    }
}

/// One classic RK4 step (the planner's scheme).
pub fn rk4(p: &Params, x: &State, u: &Input, h: f64) -> State {
    let f = |x: &State| taut::derivative(p, x, u);
    let k1 = f(x);
    let k2 = f(&(x + k1 * (h / 2.0)));
    let k3 = f(&(x + k2 * (h / 2.0)));
    let k4 = f(&(x + k3 * h));
    x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
}
