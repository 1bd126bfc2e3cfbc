//! The corridor of a plan: at every knot, for every body near an obstacle, a line that
//! separates the body from the obstacle, and the one place that reads and writes its file,
//! `corridor.csv`.
//!
//! What must hold, for the knot state `x_k` of the plan and each written line
//! `(n, c, d)` of body `b` and obstacle `o` at knot `k`:
//! - `n` is a unit normal pointing from the body towards the obstacle;
//! - the obstacle lies in `{p : n . p >= c}`: `c` is the least `n . q` over its vertices;
//! - the body at `x_k` lies in `{p : n . p <= c - d}`, `d` its exact distance to the
//!   obstacle (at least the plan's `d_min` for an accepted plan): `n` is the direction
//!   between the closest points of the two convex polygons, so the line is the separating
//!   line of largest margin, and `max n . v` over the body's vertices is `c - d`;
//! - the body's vertices are those of [`quadload_physics::bodies`] at `x_k` with the half
//!   extents of the file's first section and the vehicle's link length `l`, so a controller
//!   reconstructs them (and their Jacobian in the state) from this file and its parameters.
//!
//! Between knots nothing is claimed: [`Corridor::lines_at`] gives the lines of both knots
//! that bracket `t`, for a controller that wants the conservative union.
//!
//! # File format
//!
//! Comma-separated, three sections, each a header line and its rows (blank lines ignored),
//! numbers with 17 significant digits after the point (`{:.17e}`, so a file read back is
//! the same corridor to the last bit):
//!
//! 1. `body,g_y_pos,g_z_pos,g_y_neg,g_z_neg`, one row per body of the vehicle (`quadrotor`,
//!    `load`, `link`; each at most once, at least one; all zero for a point): its half extents `g` as `{y : G y <= g}` in its own frame, `G` the
//!    rows `(1,0), (0,1), (-1,0), (0,-1)` ([`quadload_physics::bodies::G_MATRIX`]);
//! 2. `knot,time`, one row per knot of the plan, `knot` = 0, 1, 2, ... and `time`
//!    increasing (knots without a nearby obstacle have no lines but are listed);
//! 3. `time,knot,body,obstacle,n_y,n_z,offset,distance`, one row per (knot, body, obstacle)
//!    within the planner's "nearby" distance, knots in order: `time` is the knot's time (as
//!    in section 2), `obstacle` the 0-based index in the scenario's obstacle list,
//!    `(n_y, n_z)` the unit normal `n`, `offset` `c` and `distance` `d` (m).
//!
//! Columns of a section are found by name, so their order may change; extra columns are
//! ignored.

use std::fmt::Write as _;
use std::path::Path;

use nalgebra::SVector;
use quadload_physics::bodies::BodyKind;
use quadload_physics::Vehicle;
use thiserror::Error;

/// Header of the bodies section.
pub const BODIES_HEADER: &str = "body,g_y_pos,g_z_pos,g_y_neg,g_z_neg";
/// Header of the knots section.
pub const KNOTS_HEADER: &str = "knot,time";
/// Header of the lines section.
pub const LINES_HEADER: &str = "time,knot,body,obstacle,n_y,n_z,offset,distance";

/// How far from 1 a normal's length may be (the writer's normals are unit to rounding).
pub const UNIT_TOLERANCE: f64 = 1e-12;

const BODY_COLUMNS: [&str; 5] = ["body", "g_y_pos", "g_z_pos", "g_y_neg", "g_z_neg"];
const KNOT_COLUMNS: [&str; 2] = ["knot", "time"];
const LINE_COLUMNS: [&str; 8] = [
    "time", "knot", "body", "obstacle", "n_y", "n_z", "offset", "distance",
];

/// A problem with a corridor file; the message names the file, the line and the field.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum CorridorError {
    #[error("{file}: cannot read the corridor: {message}")]
    Io { file: String, message: String },
    #[error("{file}: line {line}: expected the {section} section's header ({expected}), found \"{found}\"")]
    ExpectedHeader {
        file: String,
        line: usize,
        section: &'static str,
        expected: &'static str,
        found: String,
    },
    #[error("{file}: the {section} section is missing (expected a header line {expected})")]
    MissingSection {
        file: String,
        section: &'static str,
        expected: &'static str,
    },
    #[error(
        "{file}: line {line}: the {section} header lacks column \"{column}\" (expected {expected})"
    )]
    MissingColumn {
        file: String,
        line: usize,
        section: &'static str,
        column: &'static str,
        expected: &'static str,
    },
    #[error("{file}: line {line}: {found} fields, expected {expected} as in the header")]
    ShortRow {
        file: String,
        line: usize,
        found: usize,
        expected: usize,
    },
    #[error("{file}: line {line}, column {column} ({name}): \"{text}\" is not {expected}")]
    BadField {
        file: String,
        line: usize,
        column: usize,
        name: &'static str,
        text: String,
        expected: &'static str,
    },
    #[error("{file}: line {line}, column {column} (body): unknown body \"{text}\" (expected quadrotor, load or link)")]
    UnknownBody {
        file: String,
        line: usize,
        column: usize,
        text: String,
    },
    #[error("{file}: line {line}: body {body} is listed twice")]
    DuplicateBody {
        file: String,
        line: usize,
        body: &'static str,
    },
    #[error("{file}: the bodies section lists no body (expected a row for each of the vehicle's bodies: quadrotor, load, link)")]
    NoBodies { file: String },
    #[error("{file}: line {line}: body {body} has a line but no row in the bodies section")]
    UnlistedBody {
        file: String,
        line: usize,
        body: &'static str,
    },
    #[error("{file}: line {line}: knot {found}, expected {expected} (knots are numbered 0, 1, 2, ... in order)")]
    KnotOutOfOrder {
        file: String,
        line: usize,
        found: usize,
        expected: usize,
    },
    #[error("{file}: line {line}: time {time} does not increase (previous: {previous})")]
    TimeNotIncreasing {
        file: String,
        line: usize,
        time: f64,
        previous: f64,
    },
    #[error("{file}: the knots section has no rows: a corridor needs at least one knot")]
    NoKnots { file: String },
    #[error("{file}: line {line}: knot {knot} is not in the knots section ({knots} knots)")]
    UnknownKnot {
        file: String,
        line: usize,
        knot: usize,
        knots: usize,
    },
    #[error(
        "{file}: line {line}: knot {knot} comes after knot {previous} (lines are in knot order)"
    )]
    KnotsNotInOrder {
        file: String,
        line: usize,
        knot: usize,
        previous: usize,
    },
    #[error("{file}: line {line}: time {time} is not knot {knot}'s time {knot_time}")]
    TimeMismatch {
        file: String,
        line: usize,
        time: f64,
        knot: usize,
        knot_time: f64,
    },
    #[error("{file}: line {line}: normal ({n_y}, {n_z}) has length {length}, expected a unit vector (to {UNIT_TOLERANCE:e})")]
    NotUnit {
        file: String,
        line: usize,
        n_y: f64,
        n_z: f64,
        length: f64,
    },
}

/// A separating line of one body and one obstacle at one knot: the obstacle lies in
/// `{p : normal . p >= offset}`, the body at the knot in `{p : normal . p <= offset -
/// distance}`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line {
    pub body: BodyKind,
    /// 0-based index in the scenario's obstacle list.
    pub obstacle: usize,
    /// Unit normal, from the body towards the obstacle.
    pub normal: [f64; 2],
    /// `c`: the least `normal . q` over the obstacle's vertices.
    pub offset: f64,
    /// The body's exact distance to the obstacle at the knot (m).
    pub distance: f64,
}

impl Line {
    /// `offset - normal . p`: how far `p` lies on the body's side of the line (negative on
    /// the obstacle's side). At least `distance` for every vertex of the body at its knot.
    pub fn margin(&self, p: [f64; 2]) -> f64 {
        self.offset - (self.normal[0] * p[0] + self.normal[1] * p[1])
    }
}

/// One knot of the corridor: its time and the lines that hold there.
#[derive(Clone, Debug, PartialEq)]
pub struct Knot {
    pub time: f64,
    pub lines: Vec<Line>,
}

/// The corridor of a plan (see the module documentation for what holds).
#[derive(Clone, Debug, PartialEq)]
pub struct Corridor {
    /// Half extents `g` of each body, in the order of [`BodyKind::ALL`] (`None`: the vehicle
    /// has no such body).
    pub half_extents: [Option<[f64; 4]>; 3],
    /// Every knot of the plan, in time order.
    pub knots: Vec<Knot>,
}

fn body_index(body: BodyKind) -> usize {
    match body {
        BodyKind::Quadrotor => 0,
        BodyKind::Load => 1,
        BodyKind::Link => 2,
    }
}

impl Corridor {
    /// The half extents `g` of `body` (`+y, +z, -y, -z` in its own frame).
    pub fn half_extents(&self, body: BodyKind) -> Option<[f64; 4]> {
        self.half_extents[body_index(body)]
    }

    /// The bodies the file lists, in the order of [`BodyKind::ALL`].
    pub fn bodies(&self) -> impl Iterator<Item = BodyKind> + '_ {
        BodyKind::ALL
            .into_iter()
            .filter(|&body| self.half_extents(body).is_some())
    }

    /// The world vertices of `body` at state `x` ([`quadload_physics::bodies`] with this
    /// file's half extents and the vehicle's geometry); `None` for a body the file lacks.
    pub fn vertices<V: Vehicle<NX, NU>, const NX: usize, const NU: usize>(
        &self,
        body: BodyKind,
        vehicle: &V,
        x: &SVector<f64, NX>,
    ) -> Option<[[f64; 2]; 4]> {
        let g = self.half_extents(body)?;
        Some(quadload_physics::vehicle::world_vertices(
            body, &g, vehicle, x,
        ))
    }

    /// The lines of `body` at knot `k` (none for a knot past the end).
    pub fn at_knot(&self, k: usize, body: BodyKind) -> impl Iterator<Item = &Line> + '_ {
        self.knots
            .get(k)
            .map(|knot| knot.lines.as_slice())
            .unwrap_or_default()
            .iter()
            .filter(move |line| line.body == body)
    }

    /// The knots that bracket `t`: `(k, k + 1)` with `t_k <= t < t_{k+1}`; `(0, 0)` before
    /// the first knot and `(N, N)` from the last one on.
    pub fn bracketing_knots(&self, t: f64) -> (usize, usize) {
        let last = self.knots.len().saturating_sub(1);
        let after = self.knots.partition_point(|knot| knot.time <= t);
        match after {
            0 => (0, 0),
            a if a > last => (last, last),
            a => (a - 1, a),
        }
    }

    /// The knot whose time is nearest to `t` (the earlier one on a tie; the first before the
    /// first knot, the last after the last).
    pub fn nearest_knot(&self, t: f64) -> usize {
        let (a, b) = self.bracketing_knots(t);
        let time = |k: usize| self.knots.get(k).map_or(f64::INFINITY, |knot| knot.time);
        if (time(b) - t).abs() < (t - time(a)).abs() {
            b
        } else {
            a
        }
    }

    /// The lines of `body` at both knots that bracket `t` ([`bracketing_knots`]; each knot
    /// once): the conservative union for a controller between knots.
    ///
    /// [`bracketing_knots`]: Self::bracketing_knots
    pub fn lines_at(&self, t: f64, body: BodyKind) -> impl Iterator<Item = &Line> + '_ {
        let (a, b) = self.bracketing_knots(t);
        let second = (b != a).then_some(b);
        self.at_knot(a, body)
            .chain(second.into_iter().flat_map(move |b| self.at_knot(b, body)))
    }

    /// Number of lines over all knots.
    pub fn line_count(&self) -> usize {
        self.knots.iter().map(|knot| knot.lines.len()).sum()
    }

    /// `corridor.csv` text (see the module documentation).
    pub fn to_csv(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "{BODIES_HEADER}");
        for body in BodyKind::ALL {
            if let Some(g) = self.half_extents(body) {
                let g = g.map(|v| format!("{v:.17e}"));
                let _ = writeln!(s, "{},{}", body.name(), g.join(","));
            }
        }
        let _ = writeln!(s, "{KNOTS_HEADER}");
        for (k, knot) in self.knots.iter().enumerate() {
            let _ = writeln!(s, "{k},{:.17e}", knot.time);
        }
        let _ = writeln!(s, "{LINES_HEADER}");
        for (k, knot) in self.knots.iter().enumerate() {
            for line in &knot.lines {
                let _ = writeln!(
                    s,
                    "{:.17e},{k},{},{},{:.17e},{:.17e},{:.17e},{:.17e}",
                    knot.time,
                    line.body.name(),
                    line.obstacle,
                    line.normal[0],
                    line.normal[1],
                    line.offset,
                    line.distance
                );
            }
        }
        s
    }

    pub fn load(path: &Path) -> Result<Self, CorridorError> {
        let file = path.display().to_string();
        let text = crate::read_table(path).map_err(|message| CorridorError::Io {
            file: file.clone(),
            message,
        })?;
        Self::parse(&text, &file)
    }

    /// Parses the CSV text; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Self, CorridorError> {
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l))
            .filter(|(_, l)| !l.trim().is_empty())
            .peekable();
        let mut reader = Reader {
            file,
            lines: &mut lines,
        };

        let bodies = reader.section("bodies", BODIES_HEADER, &BODY_COLUMNS)?;
        let mut half_extents: [Option<[f64; 4]>; 3] = [None; 3];
        for row in &bodies.rows {
            let body = row.body(0)?;
            let slot = &mut half_extents[body_index(body)];
            if slot.is_some() {
                return Err(CorridorError::DuplicateBody {
                    file: file.to_string(),
                    line: row.line,
                    body: body.name(),
                });
            }
            let mut g = [0.0; 4];
            for (j, value) in g.iter_mut().enumerate() {
                *value = row.number(1 + j, "a finite number >= 0", |v| v >= 0.0)?;
            }
            *slot = Some(g);
        }
        if half_extents.iter().all(Option::is_none) {
            return Err(CorridorError::NoBodies {
                file: file.to_string(),
            });
        }

        let knot_rows = reader.section("knots", KNOTS_HEADER, &KNOT_COLUMNS)?;
        let mut knots: Vec<Knot> = Vec::with_capacity(knot_rows.rows.len());
        for row in &knot_rows.rows {
            let k = row.index(0)?;
            if k != knots.len() {
                return Err(CorridorError::KnotOutOfOrder {
                    file: file.to_string(),
                    line: row.line,
                    found: k,
                    expected: knots.len(),
                });
            }
            let time = row.number(1, "a finite number", |_| true)?;
            if let Some(previous) = knots.last().map(|knot| knot.time) {
                if time <= previous {
                    return Err(CorridorError::TimeNotIncreasing {
                        file: file.to_string(),
                        line: row.line,
                        time,
                        previous,
                    });
                }
            }
            knots.push(Knot {
                time,
                lines: Vec::new(),
            });
        }
        if knots.is_empty() {
            return Err(CorridorError::NoKnots {
                file: file.to_string(),
            });
        }

        let line_rows = reader.section("lines", LINES_HEADER, &LINE_COLUMNS)?;
        let mut previous_knot = 0;
        for row in &line_rows.rows {
            let time = row.number(0, "a finite number", |_| true)?;
            let k = row.index(1)?;
            let Some(knot) = knots.get(k) else {
                return Err(CorridorError::UnknownKnot {
                    file: file.to_string(),
                    line: row.line,
                    knot: k,
                    knots: knots.len(),
                });
            };
            if time < knots[previous_knot].time {
                return Err(CorridorError::TimeNotIncreasing {
                    file: file.to_string(),
                    line: row.line,
                    time,
                    previous: knots[previous_knot].time,
                });
            }
            if k < previous_knot {
                return Err(CorridorError::KnotsNotInOrder {
                    file: file.to_string(),
                    line: row.line,
                    knot: k,
                    previous: previous_knot,
                });
            }
            if time != knot.time {
                return Err(CorridorError::TimeMismatch {
                    file: file.to_string(),
                    line: row.line,
                    time,
                    knot: k,
                    knot_time: knot.time,
                });
            }
            let body = row.body(2)?;
            if half_extents[body_index(body)].is_none() {
                return Err(CorridorError::UnlistedBody {
                    file: file.to_string(),
                    line: row.line,
                    body: body.name(),
                });
            }
            let obstacle = row.index(3)?;
            let normal = [
                row.number(4, "a finite number", |_| true)?,
                row.number(5, "a finite number", |_| true)?,
            ];
            let length = normal[0].hypot(normal[1]);
            if (length - 1.0).abs() > UNIT_TOLERANCE {
                return Err(CorridorError::NotUnit {
                    file: file.to_string(),
                    line: row.line,
                    n_y: normal[0],
                    n_z: normal[1],
                    length,
                });
            }
            let offset = row.number(6, "a finite number", |_| true)?;
            let distance = row.number(7, "a finite number > 0", |v| v > 0.0)?;
            knots[k].lines.push(Line {
                body,
                obstacle,
                normal,
                offset,
                distance,
            });
            previous_knot = k;
        }
        Ok(Corridor {
            half_extents,
            knots,
        })
    }
}

/// The non-blank lines of a file, numbered from 1, read one section at a time.
struct Reader<'a, I: Iterator<Item = (usize, &'a str)>> {
    file: &'a str,
    lines: &'a mut std::iter::Peekable<I>,
}

/// A section's rows, their cells in the order of the section's wanted columns.
struct Section<'a> {
    rows: Vec<Row<'a>>,
}

struct Row<'a> {
    file: &'a str,
    line: usize,
    /// `(column number from 1, column name, text)` for each wanted column.
    cells: Vec<(usize, &'static str, &'a str)>,
}

impl<'a, I: Iterator<Item = (usize, &'a str)>> Reader<'a, I> {
    /// The next section: its header (which must hold `columns`), then its rows up to the
    /// next header line.
    fn section(
        &mut self,
        section: &'static str,
        expected: &'static str,
        columns: &[&'static str],
    ) -> Result<Section<'a>, CorridorError> {
        let file = self.file;
        let Some((line, header)) = self.lines.next() else {
            return Err(CorridorError::MissingSection {
                file: file.to_string(),
                section,
                expected,
            });
        };
        let names: Vec<&str> = header.split(',').map(str::trim).collect();
        if !is_header(&names) {
            return Err(CorridorError::ExpectedHeader {
                file: file.to_string(),
                line,
                section,
                expected,
                found: header.to_string(),
            });
        }
        let wanted = columns
            .iter()
            .map(|&column| {
                names.iter().position(|n| *n == column).ok_or_else(|| {
                    CorridorError::MissingColumn {
                        file: file.to_string(),
                        line,
                        section,
                        column,
                        expected,
                    }
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let mut rows = Vec::new();
        while let Some(&(line, text)) = self.lines.peek() {
            let cells: Vec<&str> = text.split(',').map(str::trim).collect();
            if is_header(&cells) {
                break;
            }
            self.lines.next();
            if cells.len() != names.len() {
                return Err(CorridorError::ShortRow {
                    file: file.to_string(),
                    line,
                    found: cells.len(),
                    expected: names.len(),
                });
            }
            rows.push(Row {
                file,
                line,
                cells: wanted
                    .iter()
                    .zip(columns)
                    .map(|(&c, &name)| (c + 1, name, cells[c]))
                    .collect(),
            });
        }
        Ok(Section { rows })
    }
}

/// A header line names columns: it holds one of the sections' column names and no number
/// (a data row's body name is not a column name).
fn is_header(cells: &[&str]) -> bool {
    let known =
        |c: &&str| BODY_COLUMNS.contains(c) || KNOT_COLUMNS.contains(c) || LINE_COLUMNS.contains(c);
    cells.iter().any(known) && cells.iter().all(|c| c.parse::<f64>().is_err())
}

impl Row<'_> {
    fn field(&self, i: usize, text: &str, expected: &'static str) -> CorridorError {
        let (column, name, _) = self.cells[i];
        CorridorError::BadField {
            file: self.file.to_string(),
            line: self.line,
            column,
            name,
            text: text.to_string(),
            expected,
        }
    }

    fn number(
        &self,
        i: usize,
        expected: &'static str,
        ok: impl Fn(f64) -> bool,
    ) -> Result<f64, CorridorError> {
        let text = self.cells[i].2;
        text.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite() && ok(*v))
            .ok_or_else(|| self.field(i, text, expected))
    }

    fn index(&self, i: usize) -> Result<usize, CorridorError> {
        let text = self.cells[i].2;
        text.parse::<usize>()
            .map_err(|_| self.field(i, text, "a whole number >= 0"))
    }

    fn body(&self, i: usize) -> Result<BodyKind, CorridorError> {
        let (column, _, text) = self.cells[i];
        BodyKind::from_name(text).ok_or_else(|| CorridorError::UnknownBody {
            file: self.file.to_string(),
            line: self.line,
            column,
            text: text.to_string(),
        })
    }
}
