//! The sections after the vehicle's: obstacles, start and goal states, bounds, problem
//! settings (with the input weight), warm-start waypoints and solver options.

use nalgebra::SVector;
use quadload_physics::vehicle::Vehicle;
use toml::Value;

use super::super::file::{BoundsFile, ObstacleFile, ProblemFile, SolverFile, WarmStartFile};
use super::super::model::{Bounds, ProblemSettings, SolverSettings, DEFAULT_PHI_Q_MAX};
use super::values::{as_number, as_pair, non_negative, positive};
use super::Checker;
use super::{Result, VehicleFacts, MAX_INTERVALS};
use crate::geometry::{ConvexPolygon, Point};
use crate::world::Obstacle;

impl Checker<'_> {
    pub(super) fn obstacles(&self, obstacles: &[ObstacleFile]) -> Result<Vec<Obstacle>> {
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
    pub(super) fn state<V: Vehicle<NX, NU>, const NX: usize, const NU: usize>(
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

    pub(super) fn bounds<V: Vehicle<NX, NU>, const NX: usize, const NU: usize>(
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

    pub(super) fn problem(&self, problem: &ProblemFile) -> Result<ProblemSettings> {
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
    pub(super) fn input_weight(&self, value: &Value) -> Result<[[f64; 2]; 2]> {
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

    pub(super) fn waypoints(
        &self,
        warm_start: &WarmStartFile,
        bounds: &Bounds,
    ) -> Result<Option<Vec<Point>>> {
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

    pub(super) fn solver(&self, solver: &SolverFile) -> Result<SolverSettings> {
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
}
