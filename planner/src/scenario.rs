//! Scenario files (TOML): the vehicle, its two bodies, the obstacles, the start and goal
//! states, the bounds, the problem settings, an optional warm-start path and IPOPT options.
//!
//! The format is documented in `scenarios/README.md`. [`Scenario::load`] reads and validates
//! a file; every error names the file, the field path and what was expected, for example
//!
//! ```text
//! scenarios/x.toml: bodies.load.width = -0.2: expected a number > 0
//! scenarios/x.toml: obstacles[1] ("wall"): vertices are not convex (turn changes direction at vertex 3)
//! scenarios/x.toml: missing field problem.N
//! scenarios/x.toml: unknown field bounds.Fmax: expected one of F_min, F_max, ...
//! ```
//!
//! Unknown fields are errors, so a misspelt key never silently falls back to a default.
//! [`Scenario::hash`] is the 64-bit FNV-1a hash of the file's bytes as 16 lowercase hex
//! digits ([`fnv1a64`]): it identifies the exact scenario text a result was computed from.

use std::path::Path;

use quadload_physics::taut::{self, idx, STATE_NAMES};
use quadload_physics::{Link, Params, State};
use thiserror::Error;
use toml::{Table, Value};

use crate::geometry::{segment_distance, signed_distance, BoxBody, ConvexPolygon, Point};

/// Default `bounds.phi_Q_max` (rad).
pub const DEFAULT_PHI_Q_MAX: f64 = 1.5;
/// Default `bounds.T_min` as a fraction of the load's weight `m_L g`.
pub const DEFAULT_T_MIN_FRACTION: f64 = 0.05;
/// Default `solver.max_iter`.
pub const DEFAULT_MAX_ITER: i32 = 3000;
/// Default `solver.tol`.
pub const DEFAULT_TOL: f64 = 1e-8;
/// Default `solver.print_level`.
pub const DEFAULT_PRINT_LEVEL: i32 = 0;

/// A validated planning scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Short name (`name`).
    pub name: String,
    /// Free text (`description`, empty when omitted).
    pub description: String,
    /// Vehicle parameters (`[vehicle]`, defaults [`Params::default`]).
    pub params: Params,
    /// Box centred at the quadrotor `(y_Q, z_Q)`, rotated by `phi_Q`.
    pub quad_body: BoxBody,
    /// Box centred at the load `(y_L, z_L)`, rotated by `phi_L`.
    pub load_body: BoxBody,
    /// Convex obstacles, in file order.
    pub obstacles: Vec<Obstacle>,
    /// Initial state (omitted components are 0).
    pub start: State,
    /// Final state (omitted components are 0).
    pub goal: State,
    /// State and input bounds.
    pub bounds: Bounds,
    /// Discretization, cost and clearance.
    pub problem: ProblemSettings,
    /// Intermediate load positions `[y_L, z_L]` for the warm start, in order. The full
    /// initial path is start load position, these points, goal load position. `None`: the
    /// planner searches a path itself.
    pub waypoints: Option<Vec<Point>>,
    /// IPOPT options.
    pub solver: SolverSettings,
    /// FNV-1a 64-bit hash of the file's bytes, 16 lowercase hex digits.
    pub hash: String,
}

/// A named convex obstacle.
#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    /// `name`, or `obstacle <i>` when omitted.
    pub name: String,
    /// The polygon (vertices counter-clockwise).
    pub polygon: ConvexPolygon,
}

/// Bounds on the inputs and the state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// Minimum thrust per rotor (N), `F_min >= 0`.
    pub f_min: f64,
    /// Maximum thrust per rotor (N), `F_max > F_min`.
    pub f_max: f64,
    /// `|phi_Q| <= phi_q_max` (rad); default 1.5.
    pub phi_q_max: f64,
    /// `|dphi_Q| <= dphi_q_max` (rad/s); `f64::INFINITY` (no bound) when omitted.
    pub dphi_q_max: f64,
    /// `|phi_L| <= phi_l_max` (rad) when given.
    pub phi_l_max: Option<f64>,
    /// Minimum cable tension (N); default `0.05 m_L g`. Meaningless for a rod (the planner
    /// ignores it when `params.link` is [`Link::RigidRod`]).
    pub t_min: f64,
    /// `[y_min, y_max]` of the world box that both the load and the quadrotor stay inside.
    pub world_y: [f64; 2],
    /// `[z_min, z_max]` of the world box.
    pub world_z: [f64; 2],
}

impl Bounds {
    /// `true` when `p` lies in the world box (closed).
    pub fn world_contains(&self, p: Point) -> bool {
        (self.world_y[0]..=self.world_y[1]).contains(&p[0])
            && (self.world_z[0]..=self.world_z[1]).contains(&p[1])
    }
}

/// Discretization, cost weights and clearance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProblemSettings {
    /// Number of knots `N >= 2` (the time step is `h = T / N`).
    pub n: usize,
    /// Weight of the final time `T` in the cost.
    pub q1: f64,
    /// Weight of `T^2`.
    pub q2: f64,
    /// Input weight: cost term `sum_k (u_k - u_hover)' R (u_k - u_hover)`; symmetric PSD.
    pub r: [[f64; 2]; 2],
    /// Minimum distance between each body and each obstacle (m).
    pub d_min: f64,
    /// Lower bound on the time step `h` (s), `> 0`.
    pub h_min: f64,
    /// Upper bound on the time step `h` (s), `> h_min`.
    pub h_max: f64,
}

/// IPOPT options.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverSettings {
    /// `max_iter` (default 3000).
    pub max_iter: i32,
    /// `tol` (default 1e-8).
    pub tol: f64,
    /// `print_level`, 0 to 12 (default 0).
    pub print_level: i32,
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self {
            max_iter: DEFAULT_MAX_ITER,
            tol: DEFAULT_TOL,
            print_level: DEFAULT_PRINT_LEVEL,
        }
    }
}

/// Which body of the vehicle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Body {
    Quadrotor,
    Load,
}

impl Body {
    /// `"quadrotor"` or `"load"`.
    pub fn name(self) -> &'static str {
        match self {
            Body::Quadrotor => "quadrotor",
            Body::Load => "load",
        }
    }
}

/// The closest body-obstacle pair at one state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clearance {
    /// Signed distance (negative: penetration depth) (m).
    pub distance: f64,
    /// The body.
    pub body: Body,
    /// Index into [`Scenario::obstacles`].
    pub obstacle: usize,
}

/// Why a scenario file was refused. `Display` starts with the file name (the `origin`).
#[derive(Debug, Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{origin}: cannot read the scenario file: {source}")]
    Io {
        origin: String,
        #[source]
        source: std::io::Error,
    },
    /// Not valid TOML (line and column 1-based).
    #[error("{origin}:{line}:{column}: invalid TOML: {message}")]
    Syntax {
        origin: String,
        line: usize,
        column: usize,
        message: String,
    },
    /// A required field is absent.
    #[error("{origin}: missing field {path}")]
    Missing { origin: String, path: String },
    /// A field that the format does not have (a typo, usually).
    #[error("{origin}: unknown field {path}: expected one of {expected}")]
    Unknown {
        origin: String,
        path: String,
        expected: String,
    },
    /// A field has the wrong type or is out of range.
    #[error("{origin}: {path} = {value}: expected {expected}")]
    Invalid {
        origin: String,
        path: String,
        value: String,
        expected: String,
    },
    /// Fields that are each valid but do not make a feasible scenario together.
    #[error("{origin}: {path}: {message}")]
    Rejected {
        origin: String,
        path: String,
        message: String,
    },
}

impl ScenarioError {
    /// The file (or origin name) the error is about.
    pub fn origin(&self) -> &str {
        match self {
            ScenarioError::Io { origin, .. }
            | ScenarioError::Syntax { origin, .. }
            | ScenarioError::Missing { origin, .. }
            | ScenarioError::Unknown { origin, .. }
            | ScenarioError::Invalid { origin, .. }
            | ScenarioError::Rejected { origin, .. } => origin,
        }
    }

    /// The field path the error is about (`None` for I/O and syntax errors).
    pub fn path(&self) -> Option<&str> {
        match self {
            ScenarioError::Missing { path, .. }
            | ScenarioError::Unknown { path, .. }
            | ScenarioError::Invalid { path, .. }
            | ScenarioError::Rejected { path, .. } => Some(path),
            _ => None,
        }
    }
}

type Result<T> = std::result::Result<T, ScenarioError>;

/// 64-bit FNV-1a hash of `bytes` as 16 lowercase hex digits (the scenario hash).
pub fn fnv1a64(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

impl Scenario {
    /// Reads and validates a scenario file; errors are prefixed with `path` as given.
    pub fn load(path: impl AsRef<Path>) -> Result<Scenario> {
        let path = path.as_ref();
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
            origin: origin.clone(),
            source,
        })?;
        Self::from_str(&text, &origin)
    }

    /// Parses and validates scenario text; `origin` names it in error messages.
    #[allow(clippy::should_implement_trait)]
    pub fn from_str(text: &str, origin: &str) -> Result<Scenario> {
        let table: Table = text.parse().map_err(|e: toml::de::Error| {
            let (line, column) = line_column(text, e.span().map_or(0, |s| s.start));
            ScenarioError::Syntax {
                origin: origin.to_string(),
                line,
                column,
                message: e.message().trim().to_string(),
            }
        })?;
        let mut s = parse(&Ctx { origin }, &table)?;
        s.hash = fnv1a64(text.as_bytes());
        check_endpoints(&Ctx { origin }, &s)?;
        Ok(s)
    }

    /// The quadrotor's box at state `x`: centred at `(y_Q, z_Q)`, rotated by `phi_Q`.
    pub fn quad_polygon(&self, x: &State) -> ConvexPolygon {
        let q = taut::quad_position(&self.params, x);
        self.quad_body.placed([q[0], q[1]], x[idx::PHI_Q])
    }

    /// The load's box at state `x`: centred at `(y_L, z_L)`, rotated by `phi_L`.
    pub fn load_polygon(&self, x: &State) -> ConvexPolygon {
        self.load_body
            .placed([x[idx::Y_L], x[idx::Z_L]], x[idx::PHI_L])
    }

    /// The link (cable or rod) as a segment from the load to the quadrotor.
    pub fn link_segment(&self, x: &State) -> (Point, Point) {
        let q = taut::quad_position(&self.params, x);
        ([x[idx::Y_L], x[idx::Z_L]], [q[0], q[1]])
    }

    /// The closest body-obstacle pair at `x` by exact signed distance; `None` without
    /// obstacles.
    pub fn clearance(&self, x: &State) -> Option<Clearance> {
        let bodies = [
            (Body::Quadrotor, self.quad_polygon(x)),
            (Body::Load, self.load_polygon(x)),
        ];
        let mut best: Option<Clearance> = None;
        for (body, poly) in &bodies {
            for (obstacle, o) in self.obstacles.iter().enumerate() {
                let distance = signed_distance(poly, &o.polygon);
                if best.is_none_or(|b| distance < b.distance) {
                    best = Some(Clearance {
                        distance,
                        body: *body,
                        obstacle,
                    });
                }
            }
        }
        best
    }
}

// ------------------------------------------------------------------------ parsing

struct Ctx<'a> {
    origin: &'a str,
}

impl Ctx<'_> {
    fn missing(&self, path: &str) -> ScenarioError {
        ScenarioError::Missing {
            origin: self.origin.to_string(),
            path: path.to_string(),
        }
    }

    fn invalid(&self, path: &str, value: impl ToString, expected: impl ToString) -> ScenarioError {
        ScenarioError::Invalid {
            origin: self.origin.to_string(),
            path: path.to_string(),
            value: value.to_string(),
            expected: expected.to_string(),
        }
    }

    fn rejected(&self, path: &str, message: impl ToString) -> ScenarioError {
        ScenarioError::Rejected {
            origin: self.origin.to_string(),
            path: path.to_string(),
            message: message.to_string(),
        }
    }
}

/// One TOML table of the file, at a known path, with its keys checked.
struct Section<'a> {
    ctx: &'a Ctx<'a>,
    path: String,
    table: &'a Table,
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

impl<'a> Section<'a> {
    fn new(ctx: &'a Ctx<'a>, path: String, table: &'a Table, allowed: &[&str]) -> Result<Self> {
        if let Some(key) = table.keys().find(|k| !allowed.contains(&k.as_str())) {
            return Err(ScenarioError::Unknown {
                origin: ctx.origin.to_string(),
                path: join(&path, key),
                expected: allowed.join(", "),
            });
        }
        Ok(Self { ctx, path, table })
    }

    fn at(&self, key: &str) -> String {
        join(&self.path, key)
    }

    fn get(&self, key: &str) -> Option<&'a Value> {
        self.table.get(key)
    }

    fn require(&self, key: &str) -> Result<&'a Value> {
        self.get(key).ok_or_else(|| self.ctx.missing(&self.at(key)))
    }

    fn section(&self, key: &str, allowed: &[&str]) -> Result<Option<Section<'a>>> {
        match self.get(key) {
            None => Ok(None),
            Some(Value::Table(t)) => Section::new(self.ctx, self.at(key), t, allowed).map(Some),
            Some(v) => Err(self.ctx.invalid(&self.at(key), v, "a table")),
        }
    }

    fn require_section(&self, key: &str, allowed: &[&str]) -> Result<Section<'a>> {
        self.section(key, allowed)?
            .ok_or_else(|| self.ctx.missing(&self.at(key)))
    }

    fn string(&self, key: &str) -> Result<Option<&'a str>> {
        match self.get(key) {
            None => Ok(None),
            Some(Value::String(s)) => Ok(Some(s)),
            Some(v) => Err(self.ctx.invalid(&self.at(key), v, "a string")),
        }
    }

    /// An optional number (integers are accepted), any value including NaN and infinities.
    fn number(&self, key: &str) -> Result<Option<f64>> {
        match self.get(key) {
            None => Ok(None),
            Some(v) => as_number(v)
                .map(Some)
                .ok_or_else(|| self.ctx.invalid(&self.at(key), v, "a number")),
        }
    }

    /// An optional number that must satisfy `ok` (described by `expected`).
    fn number_where(
        &self,
        key: &str,
        expected: &str,
        ok: impl Fn(f64) -> bool,
    ) -> Result<Option<f64>> {
        match self.number(key)? {
            Some(x) if !ok(x) => {
                Err(self
                    .ctx
                    .invalid(&self.at(key), self.get(key).unwrap(), expected))
            }
            x => Ok(x),
        }
    }

    fn require_number_where(
        &self,
        key: &str,
        expected: &str,
        ok: impl Fn(f64) -> bool,
    ) -> Result<f64> {
        self.require(key)?;
        Ok(self.number_where(key, expected, ok)?.unwrap())
    }

    fn integer_where(
        &self,
        key: &str,
        expected: &str,
        ok: impl Fn(i64) -> bool,
    ) -> Result<Option<i64>> {
        match self.get(key) {
            None => Ok(None),
            Some(Value::Integer(i)) if ok(*i) => Ok(Some(*i)),
            Some(v) => Err(self.ctx.invalid(&self.at(key), v, expected)),
        }
    }
}

fn as_number(v: &Value) -> Option<f64> {
    match v {
        Value::Float(x) => Some(*x),
        Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// `[a, b]` of two finite numbers.
fn as_pair(v: &Value) -> Option<[f64; 2]> {
    match v {
        Value::Array(a) if a.len() == 2 => {
            let (x, y) = (as_number(&a[0])?, as_number(&a[1])?);
            (x.is_finite() && y.is_finite()).then_some([x, y])
        }
        _ => None,
    }
}

fn positive(x: f64) -> bool {
    x.is_finite() && x > 0.0
}

fn non_negative(x: f64) -> bool {
    x.is_finite() && x >= 0.0
}

fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

const ROOT_KEYS: &[&str] = &[
    "name",
    "description",
    "vehicle",
    "bodies",
    "obstacles",
    "start",
    "goal",
    "bounds",
    "problem",
    "warm_start",
    "solver",
];
const VEHICLE_KEYS: &[&str] = &["m_Q", "m_L", "l", "J_Q", "l_Q", "g", "link"];
const BODIES_KEYS: &[&str] = &["quadrotor", "load"];
const BOX_KEYS: &[&str] = &["width", "height"];
const OBSTACLE_KEYS: &[&str] = &["name", "vertices"];
const BOUNDS_KEYS: &[&str] = &[
    "F_min",
    "F_max",
    "phi_Q_max",
    "dphi_Q_max",
    "phi_L_max",
    "T_min",
    "world",
];
const WORLD_KEYS: &[&str] = &["y", "z"];
const PROBLEM_KEYS: &[&str] = &["N", "q1", "q2", "R", "d_min", "h_min", "h_max"];
const WARM_START_KEYS: &[&str] = &["waypoints"];
const SOLVER_KEYS: &[&str] = &["max_iter", "tol", "print_level"];

fn parse(ctx: &Ctx, table: &Table) -> Result<Scenario> {
    let root = Section::new(ctx, String::new(), table, ROOT_KEYS)?;

    let name = root
        .string("name")?
        .ok_or_else(|| ctx.missing("name"))?
        .to_string();
    if name.trim().is_empty() {
        return Err(ctx.invalid("name", "\"\"", "a non-empty string"));
    }
    let description = root.string("description")?.unwrap_or_default().to_string();

    let params = parse_vehicle(ctx, &root)?;

    let bodies = root.require_section("bodies", BODIES_KEYS)?;
    let quad_body = parse_box(&bodies.require_section("quadrotor", BOX_KEYS)?)?;
    let load_body = parse_box(&bodies.require_section("load", BOX_KEYS)?)?;

    let obstacles = parse_obstacles(ctx, &root)?;

    let start = parse_state(&root.require_section("start", &STATE_NAMES)?)?;
    let goal = parse_state(&root.require_section("goal", &STATE_NAMES)?)?;

    let bounds = parse_bounds(ctx, &root, &params)?;
    let problem = parse_problem(ctx, &root)?;
    let waypoints = parse_warm_start(ctx, &root, &bounds)?;
    let solver = parse_solver(&root)?;

    Ok(Scenario {
        name,
        description,
        params,
        quad_body,
        load_body,
        obstacles,
        start,
        goal,
        bounds,
        problem,
        waypoints,
        solver,
        hash: String::new(),
    })
}

fn parse_vehicle(ctx: &Ctx, root: &Section) -> Result<Params> {
    let mut p = Params::default();
    let Some(v) = root.section("vehicle", VEHICLE_KEYS)? else {
        return Ok(p);
    };
    for (key, field) in [
        ("m_Q", &mut p.m_q),
        ("m_L", &mut p.m_l),
        ("l", &mut p.l),
        ("J_Q", &mut p.j_q),
        ("l_Q", &mut p.l_q),
        ("g", &mut p.g),
    ] {
        if let Some(x) = v.number(key)? {
            *field = x;
        }
    }
    p.link = match v.string("link")? {
        None | Some("cable") => Link::Cable,
        Some("rod") => Link::RigidRod,
        Some(other) => {
            return Err(ctx.invalid(&v.at("link"), format!("{other:?}"), "\"cable\" or \"rod\""))
        }
    };
    p.validate().map_err(|e| {
        // Quote the value as written in the file when it is there.
        let value = v
            .get(e.name)
            .map_or_else(|| e.value.to_string(), Value::to_string);
        ctx.invalid(&v.at(e.name), value, e.expected)
    })?;
    Ok(p)
}

fn parse_box(s: &Section) -> Result<BoxBody> {
    Ok(BoxBody {
        width: s.require_number_where("width", "a number > 0", positive)?,
        height: s.require_number_where("height", "a number > 0", positive)?,
    })
}

fn parse_obstacles(ctx: &Ctx, root: &Section) -> Result<Vec<Obstacle>> {
    let items = match root.get("obstacles") {
        None => return Ok(Vec::new()),
        Some(Value::Array(items)) => items,
        Some(v) => {
            return Err(ctx.invalid(
                "obstacles",
                v,
                "an array of tables ([[obstacles]] sections)",
            ))
        }
    };
    let mut out = Vec::with_capacity(items.len());
    for (i, item) in items.iter().enumerate() {
        let path = format!("obstacles[{i}]");
        let Value::Table(t) = item else {
            return Err(ctx.invalid(&path, item, "a table with name and vertices"));
        };
        let s = Section::new(ctx, path.clone(), t, OBSTACLE_KEYS)?;
        let name = s
            .string("name")?
            .map_or_else(|| format!("obstacle {i}"), str::to_string);
        let label = format!("{path} ({name:?})");
        let vertices = match s.require("vertices")? {
            Value::Array(vs) => vs,
            v => return Err(ctx.invalid(&s.at("vertices"), v, "an array of [y, z] pairs")),
        };
        let mut pts = Vec::with_capacity(vertices.len());
        for (k, v) in vertices.iter().enumerate() {
            let p = as_pair(v).ok_or_else(|| {
                ctx.invalid(
                    &format!("{}[{k}]", s.at("vertices")),
                    v,
                    "a pair [y, z] of finite numbers",
                )
            })?;
            pts.push(p);
        }
        let polygon = ConvexPolygon::from_vertices(&pts).map_err(|e| ctx.rejected(&label, e))?;
        out.push(Obstacle { name, polygon });
    }
    Ok(out)
}

fn parse_state(s: &Section) -> Result<State> {
    let mut x = State::zeros();
    for (i, key) in STATE_NAMES.iter().enumerate() {
        if let Some(v) = s.number_where(key, "a finite number", f64::is_finite)? {
            x[i] = v;
        }
    }
    Ok(x)
}

fn parse_bounds(ctx: &Ctx, root: &Section, params: &Params) -> Result<Bounds> {
    let b = root.require_section("bounds", BOUNDS_KEYS)?;
    let f_min = b.require_number_where("F_min", "a number >= 0", non_negative)?;
    let f_max = b.require_number_where(
        "F_max",
        &format!("a finite number > bounds.F_min = {f_min}"),
        |x| x.is_finite() && x > f_min,
    )?;
    let hover = 0.5 * params.hover_thrust();
    if hover > f_max || hover < f_min {
        let (side, key, limit) = if hover > f_max {
            ("more than", "F_max", f_max)
        } else {
            ("less than", "F_min", f_min)
        };
        return Err(ctx.rejected(
            &b.at(key),
            format!(
                "the vehicle cannot hover: it needs (m_Q + m_L) g / 2 = {hover:.4} N per rotor, \
                 {side} {key} = {limit} N"
            ),
        ));
    }
    let phi_q_max = b
        .number_where("phi_Q_max", "a number > 0", positive)?
        .unwrap_or(DEFAULT_PHI_Q_MAX);
    let dphi_q_max = b
        .number_where("dphi_Q_max", "a number > 0 (inf for none)", |x| x > 0.0)?
        .unwrap_or(f64::INFINITY);
    let phi_l_max = b.number_where("phi_L_max", "a number > 0 (omit for none)", |x| {
        x > 0.0 && !x.is_nan()
    })?;
    let t_min = b
        .number_where("T_min", "a number >= 0", non_negative)?
        .unwrap_or(DEFAULT_T_MIN_FRACTION * params.m_l * params.g);

    let w = b.require_section("world", WORLD_KEYS)?;
    let range = |key: &str| -> Result<[f64; 2]> {
        let v = w.require(key)?;
        match as_pair(v) {
            Some([lo, hi]) if lo < hi => Ok([lo, hi]),
            _ => Err(ctx.invalid(
                &w.at(key),
                v,
                "[min, max] with finite min < max (a non-empty world box)",
            )),
        }
    };
    let world_y = range("y")?;
    let world_z = range("z")?;
    Ok(Bounds {
        f_min,
        f_max,
        phi_q_max,
        dphi_q_max,
        phi_l_max,
        t_min,
        world_y,
        world_z,
    })
}

fn parse_problem(ctx: &Ctx, root: &Section) -> Result<ProblemSettings> {
    let p = root.require_section("problem", PROBLEM_KEYS)?;
    p.require("N")?;
    let n = p
        .integer_where("N", "an integer >= 2", |n| n >= 2)?
        .unwrap() as usize;
    let q1 = p.require_number_where("q1", "a number >= 0", non_negative)?;
    let q2 = p.require_number_where("q2", "a number >= 0", non_negative)?;
    let r = parse_r(ctx, &p)?;
    let d_min = p.require_number_where("d_min", "a number >= 0", non_negative)?;
    let h_min = p.require_number_where("h_min", "a number > 0", positive)?;
    let h_max = p.require_number_where(
        "h_max",
        &format!("a finite number > problem.h_min = {h_min}"),
        |x| x.is_finite() && x > h_min,
    )?;
    Ok(ProblemSettings {
        n,
        q1,
        q2,
        r,
        d_min,
        h_min,
        h_max,
    })
}

fn parse_r(ctx: &Ctx, p: &Section) -> Result<[[f64; 2]; 2]> {
    let v = p.require("R")?;
    let path = p.at("R");
    let expected = "a number >= 0 or a symmetric positive semidefinite [[r11, r12], [r21, r22]]";
    if let Some(x) = as_number(v) {
        return if non_negative(x) {
            Ok([[x, 0.0], [0.0, x]])
        } else {
            Err(ctx.invalid(&path, v, expected))
        };
    }
    let rows = match v {
        Value::Array(rows) if rows.len() == 2 => rows,
        _ => return Err(ctx.invalid(&path, v, expected)),
    };
    let (Some(r0), Some(r1)) = (as_pair(&rows[0]), as_pair(&rows[1])) else {
        return Err(ctx.invalid(&path, v, expected));
    };
    let r = [r0, r1];
    let scale = r
        .iter()
        .flatten()
        .fold(0.0f64, |m, x| m.max(x.abs()))
        .max(1e-300);
    if (r[0][1] - r[1][0]).abs() > 1e-12 * scale {
        return Err(ctx.invalid(&path, v, format!("{expected} (it is not symmetric)")));
    }
    // Eigenvalues of the symmetric 2x2 matrix.
    let (a, b, d) = (r[0][0], 0.5 * (r[0][1] + r[1][0]), r[1][1]);
    let mean = 0.5 * (a + d);
    let radius = (0.25 * (a - d) * (a - d) + b * b).sqrt();
    let (lo, hi) = (mean - radius, mean + radius);
    if lo < -1e-12 * scale {
        return Err(ctx.invalid(
            &path,
            v,
            format!("{expected} (its eigenvalues are {lo:.6} and {hi:.6})"),
        ));
    }
    Ok([[a, b], [b, d]])
}

fn parse_warm_start(ctx: &Ctx, root: &Section, bounds: &Bounds) -> Result<Option<Vec<Point>>> {
    let Some(w) = root.section("warm_start", WARM_START_KEYS)? else {
        return Ok(None);
    };
    let items = match w.get("waypoints") {
        None => return Ok(None),
        Some(Value::Array(items)) if !items.is_empty() => items,
        Some(v) => {
            return Err(ctx.invalid(
                &w.at("waypoints"),
                v,
                "a non-empty array of [y_L, z_L] pairs (omit it to let the planner search)",
            ))
        }
    };
    let mut pts = Vec::with_capacity(items.len());
    for (k, v) in items.iter().enumerate() {
        let path = format!("{}[{k}]", w.at("waypoints"));
        let p = as_pair(v)
            .ok_or_else(|| ctx.invalid(&path, v, "a pair [y_L, z_L] of finite numbers"))?;
        if !bounds.world_contains(p) {
            return Err(ctx.invalid(
                &path,
                v,
                format!(
                    "a load position inside the world box (y in {:?}, z in {:?})",
                    bounds.world_y, bounds.world_z
                ),
            ));
        }
        pts.push(p);
    }
    Ok(Some(pts))
}

fn parse_solver(root: &Section) -> Result<SolverSettings> {
    let mut s = SolverSettings::default();
    let Some(t) = root.section("solver", SOLVER_KEYS)? else {
        return Ok(s);
    };
    if let Some(i) = t.integer_where("max_iter", "an integer >= 1", |i| {
        (1..=i64::from(i32::MAX)).contains(&i)
    })? {
        s.max_iter = i as i32;
    }
    if let Some(x) = t.number_where("tol", "a number > 0", positive)? {
        s.tol = x;
    }
    if let Some(i) = t.integer_where("print_level", "an integer from 0 to 12", |i| {
        (0..=12).contains(&i)
    })? {
        s.print_level = i as i32;
    }
    Ok(s)
}

// ------------------------------------------------------------------------ start and goal

/// Start and goal: within the bounds, bodies inside the world box and clear of obstacles by
/// `d_min`, the link not through an obstacle, and (for a cable) in tension at rest.
fn check_endpoints(ctx: &Ctx, s: &Scenario) -> Result<()> {
    for (which, x) in [("start", &s.start), ("goal", &s.goal)] {
        check_endpoint(ctx, s, which, x)?;
    }
    Ok(())
}

fn check_endpoint(ctx: &Ctx, s: &Scenario, which: &str, x: &State) -> Result<()> {
    let b = &s.bounds;
    let field = |i: usize| format!("{which}.{}", STATE_NAMES[i]);
    let limits = [
        (idx::PHI_Q, Some(b.phi_q_max), "bounds.phi_Q_max"),
        (idx::DPHI_Q, Some(b.dphi_q_max), "bounds.dphi_Q_max"),
        (idx::PHI_L, b.phi_l_max, "bounds.phi_L_max"),
    ];
    for (i, limit, name) in limits {
        if let Some(limit) = limit {
            if x[i].abs() > limit {
                return Err(ctx.invalid(
                    &field(i),
                    x[i],
                    format!("|{}| <= {name} = {limit}", STATE_NAMES[i]),
                ));
            }
        }
    }

    if s.params.link == Link::Cable {
        let t = taut::tension(&s.params, x, &taut::hover_input(&s.params));
        if t < b.t_min {
            return Err(ctx.rejected(
                which,
                format!(
                    "a cable cannot hold the load above the quadrotor at rest (tension at the \
                     {which} would be {t:.4} N < T_min = {:.4} N); declare vehicle.link = \"rod\"",
                    b.t_min
                ),
            ));
        }
    }

    let bodies = [
        (Body::Quadrotor, s.quad_polygon(x)),
        (Body::Load, s.load_polygon(x)),
    ];
    for (body, poly) in &bodies {
        let (lo, hi) = poly.bounding_box();
        if !(b.world_contains(lo) && b.world_contains(hi)) {
            return Err(ctx.rejected(
                which,
                format!(
                    "the {} box (y in [{:.4}, {:.4}], z in [{:.4}, {:.4}]) is not inside the \
                     world box bounds.world (y in {:?}, z in {:?})",
                    body.name(),
                    lo[0],
                    hi[0],
                    lo[1],
                    hi[1],
                    b.world_y,
                    b.world_z
                ),
            ));
        }
        for (i, o) in s.obstacles.iter().enumerate() {
            let d = signed_distance(poly, &o.polygon);
            if d < s.problem.d_min {
                let message = if d <= 0.0 {
                    format!(
                        "the {} box overlaps obstacles[{i}] ({:?}) (penetration depth {:.4} m)",
                        body.name(),
                        o.name,
                        -d
                    )
                } else {
                    format!(
                        "the {} box is {d:.4} m from obstacles[{i}] ({:?}), less than \
                         problem.d_min = {} m",
                        body.name(),
                        o.name,
                        s.problem.d_min
                    )
                };
                return Err(ctx.rejected(which, message));
            }
        }
    }
    let (p0, p1) = s.link_segment(x);
    for (i, o) in s.obstacles.iter().enumerate() {
        if segment_distance(p0, p1, &o.polygon) <= 0.0 {
            return Err(ctx.rejected(
                which,
                format!(
                    "the link between the load and the quadrotor passes through obstacles[{i}] \
                     ({:?})",
                    o.name
                ),
            ));
        }
    }
    Ok(())
}

/// A short human-readable summary (name, hash, sizes), for logs.
impl std::fmt::Display for Scenario {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} ({}): {} obstacle(s), N = {}, link = {}",
            self.name,
            self.hash,
            self.obstacles.len(),
            self.problem.n,
            match self.params.link {
                Link::Cable => "cable",
                Link::RigidRod => "rod",
            }
        )
    }
}
