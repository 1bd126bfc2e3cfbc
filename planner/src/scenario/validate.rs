//! The one validation pass: from the file's shape ([`ScenarioFile`]) to a [`Scenario`].
//!
//! Fields are checked in file-format order and the first problem is reported. Every error
//! names the field by its full path and quotes the value as written in the file; the checks
//! that involve several fields (hover thrust, start and goal against bodies, obstacles, link
//! and cable tension) come after the single fields they build on.
//!
//! Here: the pass itself (`scenario`, `Checker::build`) and the start and goal against the
//! rest (`Checker::endpoint`); the checks of single values are in `values`, the vehicle's
//! sections in `vehicle`, the others in `sections`.

mod sections;
mod values;
mod vehicle;

use nalgebra::SVector;
use quadload_physics::Params;

use super::error::ScenarioError;
use super::file::ScenarioFile;
use super::model::{AnyScenario, Scenario, SolverSettings, DEFAULT_T_MIN_FRACTION};
use crate::geometry::signed_distance;
use crate::robust::{Envelope, Pendulum, PlanMargins};
use crate::scenario::MarginField;
use crate::vehicle::PlannedVehicle;
use crate::world::Body;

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
    /// The load on its cable, for the envelope's rule (`None`: no load).
    pendulum: Option<Pendulum>,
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
                pendulum: Some(Pendulum {
                    l: params.l,
                    m_l: params.m_l,
                    g: params.g,
                }),
                hover_formula: "(m_Q + m_L) g / 2",
                t_min_default: DEFAULT_T_MIN_FRACTION * params.m_l * params.g,
            };
            Ok(AnyScenario::Load(check.build(file, named, params, &facts)?))
        }
        "quadrotor" => {
            let params = check.quadrotor(file)?;
            let facts = VehicleFacts {
                link_length: 0.0,
                pendulum: None,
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
        let mut scenario = Scenario {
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
            margins: PlanMargins::default(),
            envelope: None,
        };
        for (which, x) in [("start", &scenario.start), ("goal", &scenario.goal)] {
            self.endpoint(&scenario, which, x)?;
        }
        self.margins(file, &mut scenario, facts)?;
        Ok(scenario)
    }

    /// `[margins]` or `[envelope]` (not both), checked against the scenario.
    fn margins<V: PlannedVehicle<NX, NU, NR>, const NX: usize, const NU: usize, const NR: usize>(
        &self,
        file: &ScenarioFile,
        scenario: &mut Scenario<V, NX, NU>,
        facts: &VehicleFacts,
    ) -> Result<()> {
        let number = |path: &str, value: &Option<toml::Value>, positive: bool| {
            let (expected, ok): (&str, fn(f64) -> bool) = if positive {
                ("a finite number > 0", |x| x.is_finite() && x > 0.0)
            } else {
                ("a finite number >= 0", |x| x.is_finite() && x >= 0.0)
            };
            self.number_where(path, value.as_ref(), expected, ok)
        };
        let (margins, from_envelope) = match (&file.margins, &file.envelope) {
            (Some(_), Some(_)) => return Err(self.rejected(
                "envelope",
                "give [margins] or [envelope], not both (the envelope's rule picks the margins)",
            )),
            (Some(m), None) => (
                PlanMargins {
                    clearance: number("margins.clearance", &m.clearance, false)?.unwrap_or(0.0),
                    quadrotor: number("margins.quadrotor", &m.quadrotor, false)?,
                    load: number("margins.load", &m.load, false)?,
                    link: number("margins.link", &m.link, false)?,
                    tension: number("margins.tension", &m.tension, false)?.unwrap_or(0.0),
                },
                false,
            ),
            (None, Some(e)) => {
                let defaults = Envelope::default();
                let envelope = Envelope {
                    gust: number("envelope.gust", &e.gust, false)?.unwrap_or(0.0),
                    noise: number("envelope.noise", &e.noise, false)?.unwrap_or(0.0),
                    gust_duration: number("envelope.duration", &e.duration, true)?
                        .unwrap_or(defaults.gust_duration),
                    sigma_position: number("envelope.sigma_position", &e.sigma_position, true)?
                        .unwrap_or(defaults.sigma_position),
                };
                let Some(pendulum) = facts.pendulum else {
                    return Err(self.rejected(
                        "envelope",
                        "the envelope's rule is for the quadrotor with a load (it sizes the \
                         load's swing); give [margins] instead",
                    ));
                };
                scenario.envelope = Some(envelope);
                (envelope.margins(pendulum).margins, true)
            }
            (None, None) => return Ok(()),
        };
        if let Err(problem) = crate::scenario::check_margins::<V, NX, NU, NR>(scenario, margins) {
            let path = match (from_envelope, problem.field) {
                (true, _) => "envelope".to_string(),
                (false, MarginField::Tension) => "margins.tension".to_string(),
                (false, MarginField::Clearance(None)) => "margins.clearance".to_string(),
                (false, MarginField::Clearance(Some(body))) => format!("margins.{}", body.name()),
            };
            return Err(self.invalid(
                &path,
                if from_envelope {
                    format!("(its rule's margin {})", problem.value)
                } else {
                    problem.value.to_string()
                },
                problem.expected,
            ));
        }
        scenario.margins = margins;
        Ok(())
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
