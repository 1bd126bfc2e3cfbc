//! The one validation pass: from the file's shape ([`ScenarioFile`]) to a [`Scenario`].
//!
//! Fields are checked in file-format order and the first problem is reported. Every error
//! names the field by its full path and quotes the value as written in the file; the checks
//! that involve several fields (hover thrust, start and goal against bodies, obstacles, link
//! and cable tension) come after the single fields they build on.

use nalgebra::SVector;
use quadload_physics::bodies::BodyKind;
use quadload_physics::quadrotor::QuadrotorParams;
use quadload_physics::vehicle::Vehicle;
use quadload_physics::{Link, Params};
use toml::Value;

use super::error::ScenarioError;
use super::file::{
    BodiesFile, BoundsFile, BoxFile, ObstacleFile, ProblemFile, ScenarioFile, SolverFile,
    VehicleFile, WarmStartFile,
};
use super::model::{
    AnyScenario, Bounds, ProblemSettings, Scenario, SolverSettings, DEFAULT_LINK_DIAMETER,
    DEFAULT_PHI_Q_MAX, DEFAULT_T_MIN_FRACTION,
};
use crate::geometry::{signed_distance, BoxBody, ConvexPolygon, Point};
use crate::vehicle::PlannedVehicle;
use crate::world::{Body, Obstacle};

/// The most intervals `problem.N` may ask for: the shipped scenarios use 50 and 60, and the
/// NLP (about 40 variables and 30 constraints per interval, plus the collision blocks) is
/// built in memory before IPOPT starts, so a typo such as `N = 1e9` must not allocate it.
pub const MAX_INTERVALS: usize = 1000;

type Result<T> = std::result::Result<T, ScenarioError>;

/// What the generic part of the validation needs to know of the file's vehicle besides
/// its type: the link's length (its box is that long), how the hover thrust is written in
/// messages, and the default `T_min`.
struct VehicleFacts {
    link_length: f64,
    hover_formula: &'static str,
    t_min_default: f64,
}

/// Checks `file` (read from `origin`) and builds the scenario of the vehicle it names;
/// `hash` identifies the text.
pub(super) fn scenario(file: &ScenarioFile, origin: &str, hash: String) -> Result<AnyScenario> {
    let check = Checker { origin };

    let name = check
        .string("name", file.name.as_ref())?
        .ok_or_else(|| check.missing("name"))?
        .to_string();
    if name.trim().is_empty() {
        return Err(check.invalid("name", "\"\"", "a non-empty string"));
    }
    let description = check
        .string("description", file.description.as_ref())?
        .unwrap_or_default()
        .to_string();
    let kind = match &file.vehicle {
        Some(vehicle) => check.string("vehicle.kind", vehicle.kind.as_ref())?,
        None => None,
    };
    let named = (name, description, hash);
    match kind.unwrap_or(<Params as PlannedVehicle<8, 2, 7>>::KIND) {
        "load" => {
            let params = match &file.vehicle {
                Some(vehicle) => check.vehicle(vehicle)?,
                None => Params::default(),
            };
            let facts = VehicleFacts {
                link_length: params.l,
                hover_formula: "(m_Q + m_L) g / 2",
                t_min_default: DEFAULT_T_MIN_FRACTION * params.m_l * params.g,
            };
            Ok(AnyScenario::Load(check.build(file, named, params, &facts)?))
        }
        "quadrotor" => {
            let params = check.quadrotor(file)?;
            let facts = VehicleFacts {
                link_length: 0.0,
                hover_formula: "m_Q g / 2",
                t_min_default: 0.0,
            };
            Ok(AnyScenario::Quadrotor(
                check.build(file, named, params, &facts)?,
            ))
        }
        other => Err(check.invalid(
            "vehicle.kind",
            format!("{other:?}"),
            "\"load\" (the quadrotor with a load, the default) or \"quadrotor\"",
        )),
    }
}

/// The origin every error names, and the checks of single values.
struct Checker<'a> {
    origin: &'a str,
}

impl Checker<'_> {
    /// Everything but the vehicle's parameters, in file-format order, then the start and
    /// the goal against the rest.
    fn build<V: PlannedVehicle<NX, NU, NR>, const NX: usize, const NU: usize, const NR: usize>(
        &self,
        file: &ScenarioFile,
        (name, description, hash): (String, String, String),
        params: V,
        facts: &VehicleFacts,
    ) -> Result<Scenario<V, NX, NU>> {
        let bodies = self.bodies::<V, NX, NU>(self.section("bodies", &file.bodies)?, facts)?;
        let obstacles = match &file.obstacles {
            Some(obstacles) => self.obstacles(obstacles)?,
            None => Vec::new(),
        };
        let start = self.state::<V, NX, NU>("start", self.section("start", &file.start)?)?;
        let goal = self.state::<V, NX, NU>("goal", self.section("goal", &file.goal)?)?;
        let bounds = self.bounds(self.section("bounds", &file.bounds)?, &params, facts)?;
        let problem = self.problem(self.section("problem", &file.problem)?)?;
        let waypoints = match &file.warm_start {
            Some(warm_start) => self.waypoints(warm_start, &bounds)?,
            None => None,
        };
        let solver = match &file.solver {
            Some(solver) => self.solver(solver)?,
            None => SolverSettings::default(),
        };
        let scenario = Scenario {
            name,
            description,
            params,
            bodies,
            obstacles,
            start,
            goal,
            bounds,
            problem,
            waypoints,
            solver,
            hash,
        };
        for (which, x) in [("start", &scenario.start), ("goal", &scenario.goal)] {
            self.endpoint(&scenario, which, x)?;
        }
        Ok(scenario)
    }

    /// `[bodies]`: a table per body of the vehicle (the link's optional), no others.
    fn bodies<V: Vehicle<NX, NU>, const NX: usize, const NU: usize>(
        &self,
        bodies: &BodiesFile,
        facts: &VehicleFacts,
    ) -> Result<Vec<(BodyKind, BoxBody)>> {
        let has = |kind| V::BODIES.contains(&kind);
        let names: Vec<&str> = V::BODIES.iter().map(|b| b.name()).collect();
        for (kind, present) in [
            (BodyKind::Quadrotor, bodies.quadrotor.is_some()),
            (BodyKind::Load, bodies.load.is_some()),
            (BodyKind::Link, bodies.link.is_some()),
        ] {
            if present && !has(kind) {
                return Err(self.unknown(
                    &format!("bodies.{}", kind.name()),
                    &format!("{} (the bodies of the {})", names.join(", "), V::NAME),
                ));
            }
        }
        let mut checked = Vec::with_capacity(V::BODIES.len());
        for &kind in V::BODIES {
            let body = match kind {
                BodyKind::Quadrotor => self.box_body(
                    "bodies.quadrotor",
                    self.section("bodies.quadrotor", &bodies.quadrotor)?,
                )?,
                BodyKind::Load => {
                    self.box_body("bodies.load", self.section("bodies.load", &bodies.load)?)?
                }
                BodyKind::Link => {
                    let diameter = match &bodies.link {
                        Some(link) => self
                            .number_where(
                                "bodies.link.diameter",
                                link.diameter.as_ref(),
                                "a number > 0",
                                positive,
                            )?
                            .unwrap_or(DEFAULT_LINK_DIAMETER),
                        None => DEFAULT_LINK_DIAMETER,
                    };
                    BoxBody {
                        width: diameter,
                        height: facts.link_length,
                    }
                }
            };
            checked.push((kind, body));
        }
        Ok(checked)
    }

    /// `[vehicle]` of `kind = "quadrotor"`: `m_Q`, `J_Q`, `l_Q`, `g` (defaults those of
    /// [`QuadrotorParams::default`]); the load's parameters and the load's bounds are refused.
    fn quadrotor(&self, file: &ScenarioFile) -> Result<QuadrotorParams> {
        let mut params = QuadrotorParams::default();
        let expected = "kind, m_Q, J_Q, l_Q, g (the quadrotor has no load)";
        if let Some(vehicle) = &file.vehicle {
            for (key, value) in vehicle.numbers() {
                let field = match key {
                    "m_Q" => &mut params.m_q,
                    "J_Q" => &mut params.j_q,
                    "l_Q" => &mut params.l_q,
                    "g" => &mut params.g,
                    _ if value.is_some() => {
                        return Err(self.unknown(&format!("vehicle.{key}"), expected))
                    }
                    _ => continue,
                };
                if let Some(number) = self.number(&format!("vehicle.{key}"), value)? {
                    *field = number;
                }
            }
            if vehicle.link.is_some() {
                return Err(self.unknown("vehicle.link", expected));
            }
            params.validate().map_err(|error| {
                let written = vehicle
                    .numbers()
                    .into_iter()
                    .find(|(key, _)| *key == error.name)
                    .and_then(|(_, value)| value);
                let value = written.map_or_else(|| error.value.to_string(), Value::to_string);
                self.invalid(&format!("vehicle.{}", error.name), value, error.expected)
            })?;
        }
        if let Some(bounds) = &file.bounds {
            let expected = "F_min, F_max, phi_Q_max, dphi_Q_max, world (the quadrotor has no load)";
            if bounds.phi_l_max.is_some() {
                return Err(self.unknown("bounds.phi_L_max", expected));
            }
            if bounds.t_min.is_some() {
                return Err(self.unknown("bounds.T_min", expected));
            }
        }
        Ok(params)
    }

    fn unknown(&self, path: &str, expected: &str) -> ScenarioError {
        ScenarioError::Unknown {
            origin: self.origin.to_string(),
            path: path.to_string(),
            expected: expected.to_string(),
        }
    }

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

    /// A required table.
    fn section<'s, T>(&self, path: &str, section: &'s Option<T>) -> Result<&'s T> {
        section.as_ref().ok_or_else(|| self.missing(path))
    }

    /// A required value.
    fn required<'v>(&self, path: &str, value: Option<&'v Value>) -> Result<&'v Value> {
        value.ok_or_else(|| self.missing(path))
    }

    fn string<'v>(&self, path: &str, value: Option<&'v Value>) -> Result<Option<&'v str>> {
        match value {
            None => Ok(None),
            Some(Value::String(text)) => Ok(Some(text)),
            Some(other) => Err(self.invalid(path, other, "a string")),
        }
    }

    /// An optional number (integers are accepted), any value including NaN and infinities.
    fn number(&self, path: &str, value: Option<&Value>) -> Result<Option<f64>> {
        match value {
            None => Ok(None),
            Some(raw) => as_number(raw)
                .map(Some)
                .ok_or_else(|| self.invalid(path, raw, "a number")),
        }
    }

    /// An optional number that must satisfy `ok` (described by `expected`).
    fn number_where(
        &self,
        path: &str,
        value: Option<&Value>,
        expected: &str,
        ok: impl Fn(f64) -> bool,
    ) -> Result<Option<f64>> {
        match (self.number(path, value)?, value) {
            (Some(number), Some(raw)) if !ok(number) => Err(self.invalid(path, raw, expected)),
            (number, _) => Ok(number),
        }
    }

    fn require_number_where(
        &self,
        path: &str,
        value: Option<&Value>,
        expected: &str,
        ok: impl Fn(f64) -> bool,
    ) -> Result<f64> {
        let raw = self.required(path, value)?;
        let number = as_number(raw).ok_or_else(|| self.invalid(path, raw, "a number"))?;
        if ok(number) {
            Ok(number)
        } else {
            Err(self.invalid(path, raw, expected))
        }
    }

    fn integer_where(
        &self,
        path: &str,
        value: Option<&Value>,
        expected: &str,
        ok: impl Fn(i64) -> bool,
    ) -> Result<Option<i64>> {
        match value {
            None => Ok(None),
            Some(Value::Integer(integer)) if ok(*integer) => Ok(Some(*integer)),
            Some(other) => Err(self.invalid(path, other, expected)),
        }
    }

    fn vehicle(&self, vehicle: &VehicleFile) -> Result<Params> {
        let mut params = Params::default();
        let numbers = vehicle.numbers();
        for ((key, value), field) in numbers.iter().zip([
            &mut params.m_q,
            &mut params.m_l,
            &mut params.l,
            &mut params.j_q,
            &mut params.l_q,
            &mut params.g,
        ]) {
            if let Some(number) = self.number(&format!("vehicle.{key}"), *value)? {
                *field = number;
            }
        }
        params.link = match self.string("vehicle.link", vehicle.link.as_ref())? {
            None | Some("cable") => Link::Cable,
            Some("rod") => Link::RigidRod,
            Some(other) => {
                return Err(self.invalid(
                    "vehicle.link",
                    format!("{other:?}"),
                    "\"cable\" or \"rod\"",
                ))
            }
        };
        params.validate().map_err(|error| {
            // Quote the value as written in the file when it is there.
            let written = numbers
                .iter()
                .find(|(key, _)| *key == error.name)
                .and_then(|(_, value)| *value);
            let value = written.map_or_else(|| error.value.to_string(), Value::to_string);
            self.invalid(&format!("vehicle.{}", error.name), value, error.expected)
        })?;
        Ok(params)
    }

    /// A box (`width`, `height`, both > 0) or `shape = "point"` (a box of no extent; no
    /// width or height then).
    fn box_body(&self, path: &str, body: &BoxFile) -> Result<BoxBody> {
        let shape_path = format!("{path}.shape");
        match self.string(&shape_path, body.shape.as_ref())? {
            None | Some("box") => {}
            Some("point") => {
                for (key, value) in [("width", &body.width), ("height", &body.height)] {
                    if let Some(value) = value {
                        return Err(self.invalid(
                            &format!("{path}.{key}"),
                            value,
                            "no width or height for shape = \"point\"",
                        ));
                    }
                }
                return Ok(BoxBody {
                    width: 0.0,
                    height: 0.0,
                });
            }
            Some(other) => {
                return Err(self.invalid(
                    &shape_path,
                    format!("{other:?}"),
                    "\"box\" (the default: width and height) or \"point\"",
                ))
            }
        }
        Ok(BoxBody {
            width: self.require_number_where(
                &format!("{path}.width"),
                body.width.as_ref(),
                "a number > 0",
                positive,
            )?,
            height: self.require_number_where(
                &format!("{path}.height"),
                body.height.as_ref(),
                "a number > 0",
                positive,
            )?,
        })
    }

    fn obstacles(&self, obstacles: &[ObstacleFile]) -> Result<Vec<Obstacle>> {
        let mut checked = Vec::with_capacity(obstacles.len());
        for (index, obstacle) in obstacles.iter().enumerate() {
            let path = format!("obstacles[{index}]");
            let name = self
                .string(&format!("{path}.name"), obstacle.name.as_ref())?
                .map_or_else(|| format!("obstacle {index}"), str::to_string);
            let label = format!("{path} ({name:?})");
            let vertices_path = format!("{path}.vertices");
            let vertices = match self.required(&vertices_path, obstacle.vertices.as_ref())? {
                Value::Array(vertices) => vertices,
                other => {
                    return Err(self.invalid(&vertices_path, other, "an array of [y, z] pairs"))
                }
            };
            let mut points = Vec::with_capacity(vertices.len());
            for (k, vertex) in vertices.iter().enumerate() {
                let point = as_pair(vertex).ok_or_else(|| {
                    self.invalid(
                        &format!("{vertices_path}[{k}]"),
                        vertex,
                        "a pair [y, z] of finite numbers",
                    )
                })?;
                points.push(point);
            }
            let polygon = ConvexPolygon::from_vertices(&points)
                .map_err(|error| self.rejected(&label, error))?;
            checked.push(Obstacle { name, polygon });
        }
        Ok(checked)
    }

    /// `[start]` or `[goal]`: any of the vehicle's state names, omitted ones 0.
    fn state<V: Vehicle<NX, NU>, const NX: usize, const NU: usize>(
        &self,
        path: &str,
        state: &toml::Table,
    ) -> Result<SVector<f64, NX>> {
        if let Some(key) = state
            .keys()
            .find(|key| !V::STATE_NAMES.contains(&key.as_str()))
        {
            return Err(self.unknown(&format!("{path}.{key}"), &V::STATE_NAMES.join(", ")));
        }
        let mut x = SVector::<f64, NX>::zeros();
        for (i, name) in V::STATE_NAMES.iter().enumerate() {
            let key = format!("{path}.{name}");
            if let Some(number) =
                self.number_where(&key, state.get(*name), "a finite number", f64::is_finite)?
            {
                x[i] = number;
            }
        }
        Ok(x)
    }

    fn bounds<V: Vehicle<NX, NU>, const NX: usize, const NU: usize>(
        &self,
        bounds: &BoundsFile,
        params: &V,
        facts: &VehicleFacts,
    ) -> Result<Bounds> {
        let f_min = self.require_number_where(
            "bounds.F_min",
            bounds.f_min.as_ref(),
            "a number >= 0",
            non_negative,
        )?;
        let f_max = self.require_number_where(
            "bounds.F_max",
            bounds.f_max.as_ref(),
            &format!("a finite number > bounds.F_min = {f_min}"),
            |x| x.is_finite() && x > f_min,
        )?;
        let hover_input = params.hover_input();
        let (low, high) = (hover_input.min(), hover_input.max());
        if high > f_max || low < f_min {
            let (hover, side, key, limit) = if high > f_max {
                (high, "more than", "F_max", f_max)
            } else {
                (low, "less than", "F_min", f_min)
            };
            let formula = facts.hover_formula;
            return Err(self.rejected(
                &format!("bounds.{key}"),
                format!(
                    "the vehicle cannot hover: it needs {formula} = {hover:.4} N per \
                     rotor, {side} {key} = {limit} N"
                ),
            ));
        }
        let phi_q_max = self
            .number_where(
                "bounds.phi_Q_max",
                bounds.phi_q_max.as_ref(),
                "a number > 0",
                positive,
            )?
            .unwrap_or(DEFAULT_PHI_Q_MAX);
        let dphi_q_max = self
            .number_where(
                "bounds.dphi_Q_max",
                bounds.dphi_q_max.as_ref(),
                "a number > 0 (inf for none)",
                |x| x > 0.0,
            )?
            .unwrap_or(f64::INFINITY);
        let phi_l_max = self.number_where(
            "bounds.phi_L_max",
            bounds.phi_l_max.as_ref(),
            "a number > 0 (omit for none)",
            |x| x > 0.0 && !x.is_nan(),
        )?;
        let t_min = self
            .number_where(
                "bounds.T_min",
                bounds.t_min.as_ref(),
                "a number >= 0",
                non_negative,
            )?
            .unwrap_or(facts.t_min_default);

        let world = self.section("bounds.world", &bounds.world)?;
        let range = |path: &str, value: Option<&Value>| -> Result<[f64; 2]> {
            let raw = self.required(path, value)?;
            match as_pair(raw) {
                Some([low, high]) if low < high => Ok([low, high]),
                _ => Err(self.invalid(
                    path,
                    raw,
                    "[min, max] with finite min < max (a non-empty world box)",
                )),
            }
        };
        let world_y = range("bounds.world.y", world.y.as_ref())?;
        let world_z = range("bounds.world.z", world.z.as_ref())?;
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

    fn problem(&self, problem: &ProblemFile) -> Result<ProblemSettings> {
        let knots = self.required("problem.N", problem.n.as_ref())?;
        let expected = format!(
            "an integer in [2, {MAX_INTERVALS}] (the NLP grows with N and is allocated before IPOPT starts)"
        );
        let n = match self.integer_where("problem.N", Some(knots), &expected, |n| {
            (2..=MAX_INTERVALS as i64).contains(&n)
        })? {
            Some(n) => {
                usize::try_from(n).map_err(|_| self.invalid("problem.N", knots, &expected))?
            }
            None => return Err(self.missing("problem.N")),
        };
        let weight = |path: &str, value: &Option<Value>| {
            self.require_number_where(path, value.as_ref(), "a number >= 0", non_negative)
        };
        let q1 = weight("problem.q1", &problem.q1)?;
        let q2 = weight("problem.q2", &problem.q2)?;
        let r = self.input_weight(self.required("problem.R", problem.r.as_ref())?)?;
        let d_min = weight("problem.d_min", &problem.d_min)?;
        let h_min = self.require_number_where(
            "problem.h_min",
            problem.h_min.as_ref(),
            "a number > 0",
            positive,
        )?;
        let h_max = self.require_number_where(
            "problem.h_max",
            problem.h_max.as_ref(),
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

    /// `problem.R`: a number (times the identity) or a symmetric PSD 2x2 matrix.
    fn input_weight(&self, value: &Value) -> Result<[[f64; 2]; 2]> {
        let path = "problem.R";
        let expected =
            "a number >= 0 or a symmetric positive semidefinite [[r11, r12], [r21, r22]]";
        if let Some(number) = as_number(value) {
            return if non_negative(number) {
                Ok([[number, 0.0], [0.0, number]])
            } else {
                Err(self.invalid(path, value, expected))
            };
        }
        let rows = match value {
            Value::Array(rows) if rows.len() == 2 => rows,
            _ => return Err(self.invalid(path, value, expected)),
        };
        let (Some(first), Some(second)) = (as_pair(&rows[0]), as_pair(&rows[1])) else {
            return Err(self.invalid(path, value, expected));
        };
        let matrix = [first, second];
        let scale = matrix
            .iter()
            .flatten()
            .fold(0.0f64, |largest, entry| largest.max(entry.abs()))
            .max(1e-300);
        if (matrix[0][1] - matrix[1][0]).abs() > 1e-12 * scale {
            return Err(self.invalid(path, value, format!("{expected} (it is not symmetric)")));
        }
        // Eigenvalues of the symmetric 2x2 matrix [[a, b], [b, d]].
        let (a, b, d) = (
            matrix[0][0],
            0.5 * (matrix[0][1] + matrix[1][0]),
            matrix[1][1],
        );
        let mean = 0.5 * (a + d);
        let radius = (0.25 * (a - d) * (a - d) + b * b).sqrt();
        let (low, high) = (mean - radius, mean + radius);
        if low < -1e-12 * scale {
            return Err(self.invalid(
                path,
                value,
                format!("{expected} (its eigenvalues are {low:.6} and {high:.6})"),
            ));
        }
        Ok([[a, b], [b, d]])
    }

    fn waypoints(&self, warm_start: &WarmStartFile, bounds: &Bounds) -> Result<Option<Vec<Point>>> {
        let path = "warm_start.waypoints";
        let items = match &warm_start.waypoints {
            None => return Ok(None),
            Some(Value::Array(items)) if !items.is_empty() => items,
            Some(other) => {
                return Err(self.invalid(
                    path,
                    other,
                    "a non-empty array of [y_L, z_L] pairs (omit it to let the planner search)",
                ))
            }
        };
        let mut points = Vec::with_capacity(items.len());
        for (k, item) in items.iter().enumerate() {
            let item_path = format!("{path}[{k}]");
            let point = as_pair(item).ok_or_else(|| {
                self.invalid(&item_path, item, "a pair [y_L, z_L] of finite numbers")
            })?;
            if !bounds.world_contains(point) {
                return Err(self.invalid(
                    &item_path,
                    item,
                    format!(
                        "a load position inside the world box (y in {:?}, z in {:?})",
                        bounds.world_y, bounds.world_z
                    ),
                ));
            }
            points.push(point);
        }
        Ok(Some(points))
    }

    fn solver(&self, solver: &SolverFile) -> Result<SolverSettings> {
        let mut settings = SolverSettings::default();
        if let Some(max_iter) = self.integer_where(
            "solver.max_iter",
            solver.max_iter.as_ref(),
            "an integer >= 1",
            |i| (1..=i64::from(i32::MAX)).contains(&i),
        )? {
            settings.max_iter = max_iter as i32;
        }
        if let Some(tol) =
            self.number_where("solver.tol", solver.tol.as_ref(), "a number > 0", positive)?
        {
            settings.tol = tol;
        }
        if let Some(print_level) = self.integer_where(
            "solver.print_level",
            solver.print_level.as_ref(),
            "an integer from 0 to 12",
            |i| (0..=12).contains(&i),
        )? {
            settings.print_level = print_level as i32;
        }
        Ok(settings)
    }

    /// The start or the goal: within the bounds, in tension at rest (for a cable), bodies
    /// inside the world box and clear of the obstacles by `d_min`, the link not through an
    /// obstacle.
    fn endpoint<
        V: PlannedVehicle<NX, NU, NR>,
        const NX: usize,
        const NU: usize,
        const NR: usize,
    >(
        &self,
        scenario: &Scenario<V, NX, NU>,
        which: &str,
        x: &SVector<f64, NX>,
    ) -> Result<()> {
        let bounds = &scenario.bounds;
        let names = V::STATE_NAMES;
        let field = |i: usize| format!("{which}.{}", names[i]);
        let limits = [
            (Some(V::PITCH), Some(bounds.phi_q_max), "bounds.phi_Q_max"),
            (
                Some(V::PITCH_RATE),
                Some(bounds.dphi_q_max),
                "bounds.dphi_Q_max",
            ),
            (
                V::SWING.map(|(angle, _)| angle),
                bounds.phi_l_max,
                "bounds.phi_L_max",
            ),
        ];
        for (i, limit, name) in limits {
            if let (Some(i), Some(limit)) = (i, limit) {
                if x[i].abs() > limit {
                    return Err(self.invalid(
                        &field(i),
                        x[i],
                        format!("|{}| <= {name} = {limit}", names[i]),
                    ));
                }
            }
        }

        if let Some(t_min) = scenario.params.t_min(bounds.t_min) {
            let hover = scenario.params.hover_input();
            let tension = scenario
                .params
                .cable_tension(&(*x).into(), &hover.into())
                .unwrap_or(f64::INFINITY);
            if tension < t_min {
                return Err(self.rejected(
                    which,
                    format!(
                        "a cable cannot hold the load above the quadrotor at rest (tension at \
                         the {which} would be {tension:.4} N < T_min = {t_min:.4} N); declare \
                         vehicle.link = \"rod\""
                    ),
                ));
            }
        }

        let world = scenario.world();
        for (body, polygon) in &world.body_polygons(x) {
            let (low, high) = polygon.bounding_box();
            if !(bounds.world_contains(low) && bounds.world_contains(high)) {
                return Err(self.rejected(
                    which,
                    format!(
                        "the {} box (y in [{:.4}, {:.4}], z in [{:.4}, {:.4}]) is not inside the \
                         world box bounds.world (y in {:?}, z in {:?})",
                        body.name(),
                        low[0],
                        high[0],
                        low[1],
                        high[1],
                        bounds.world_y,
                        bounds.world_z
                    ),
                ));
            }
            for (i, obstacle) in scenario.obstacles.iter().enumerate() {
                let distance = signed_distance(polygon, &obstacle.polygon);
                if distance < scenario.problem.d_min {
                    let message = if distance <= 0.0 && *body == Body::Link {
                        format!(
                            "the link between the load and the quadrotor passes through \
                             obstacles[{i}] ({:?})",
                            obstacle.name
                        )
                    } else if distance <= 0.0 {
                        format!(
                            "the {} box overlaps obstacles[{i}] ({:?}) (penetration depth {:.4} m)",
                            body.name(),
                            obstacle.name,
                            -distance
                        )
                    } else {
                        format!(
                            "the {} box is {distance:.4} m from obstacles[{i}] ({:?}), less than \
                             problem.d_min = {} m",
                            body.name(),
                            obstacle.name,
                            scenario.problem.d_min
                        )
                    };
                    return Err(self.rejected(which, message));
                }
            }
        }
        if let Some(i) = world.link_blocked_by(x) {
            return Err(self.rejected(
                which,
                format!(
                    "the link between the load and the quadrotor passes through obstacles[{i}] \
                     ({:?})",
                    scenario.obstacles[i].name
                ),
            ));
        }
        Ok(())
    }
}

fn as_number(value: &Value) -> Option<f64> {
    match value {
        Value::Float(number) => Some(*number),
        Value::Integer(integer) => Some(*integer as f64),
        _ => None,
    }
}

/// `[a, b]` of two finite numbers.
fn as_pair(value: &Value) -> Option<[f64; 2]> {
    match value {
        Value::Array(items) if items.len() == 2 => {
            let (first, second) = (as_number(&items[0])?, as_number(&items[1])?);
            (first.is_finite() && second.is_finite()).then_some([first, second])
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
