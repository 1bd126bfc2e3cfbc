//! Independent verification of a plan, not using the optimizer's constraint values: exact
//! polygon distances at every knot and densely between knots along the nonlinear model
//! integrated with the planned inputs ([`crate::vehicle::PlannedVehicle::plant`]; every body
//! of the vehicle: for the load vehicle quadrotor, load and link), every box vertex against
//! the world box, pitch, pitch rate and (for a cable) tension along the way, the
//! one-interval defects against the exact model, and the goal error.
//!
//! [`dense_check`] keeps what it saw per knot and per interval ([`DenseCheck`]), so that the
//! repair ([`crate::repair`]) knows where a limit was missed and by how much; [`verify`]
//! sums it up for `plan.json` ([`Verification`]). The limits an accepted plan keeps are
//! [`Acceptance`]. Nothing here reads the NLP: the integration is the vehicle's own (adaptive
//! Dormand-Prince at 1e-11 from each knot, a cable free to go slack), the geometry the exact
//! distances of [`crate::geometry`] (asking only the obstacles an [`ObstacleIndex`] places
//! near each body, which gives the same minimum as asking all of them).

use serde::Serialize;

use nalgebra::SVector;
use quadload_physics::integrator::Settings;

use crate::scenario::Scenario;
use crate::trajectory::Trajectory;
use crate::vehicle::PlannedVehicle;
use crate::world::{Body, Clearance, ObstacleIndex};

/// Sub-steps per interval for the dense check.
pub const DENSE_SUBSTEPS: usize = 20;

/// The closest approach found.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Closest {
    /// Signed distance (m); negative means penetration.
    pub distance: f64,
    pub time: f64,
    pub body: String,
    pub obstacle: String,
}

#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Verification {
    /// Minimum body-obstacle distance over the knots (quadrotor, load and link boxes); with
    /// clearance margins that differ between bodies, the approach nearest its own body's
    /// limit (least distance minus margin).
    pub clearance_at_knots: Option<Closest>,
    /// Minimum body-obstacle distance along the integrated trajectory between knots.
    pub clearance_between_knots: Option<Closest>,
    /// Minimum distance between the link's box and any obstacle, at and between knots.
    pub link_clearance: Option<f64>,
    /// How far a box vertex (of any of the three bodies) lies outside the world box at the
    /// knots (m; `<= 0`: every vertex inside).
    pub world_excess_at_knots: f64,
    /// The same along the integrated trajectory between knots.
    pub world_excess_between_knots: f64,
    /// Largest `|phi_Q|` along the integrated trajectory (rad).
    pub max_pitch_between_knots: f64,
    /// Largest `|dphi_Q|` along the integrated trajectory (rad/s).
    pub max_pitch_rate_between_knots: f64,
    /// Minimum tension at the knots (with the input of the interval that starts there);
    /// infinite (`null` in JSON) without a cable.
    pub min_tension_at_knots: f64,
    /// Minimum tension along the integrated trajectory.
    pub min_tension_between_knots: f64,
    /// Time of the minimum tension between knots (s).
    pub min_tension_time: f64,
    /// Did the integrated cable go slack anywhere?
    pub slack_between_knots: bool,
    /// Largest one-interval defect of the plan against the exact model:
    /// `|x_{k+1} - integrate(x_k, u_k, h)|_inf / max(1, |x_{k+1}|_inf)`, the integration
    /// adaptive Dormand-Prince at tolerance 1e-11.
    pub max_defect: f64,
    /// `|x_N - goal|_inf`.
    pub goal_error: f64,
    /// Smallest thrust and largest thrust used.
    pub thrust_range: [f64; 2],
}

impl Verification {
    /// Do the knots keep `d_min` (to 1e-6), the trajectory between them at least
    /// `d_min / 2` ([`between_knots_clearance`]), and every box corner at the knots the
    /// world box (to 1e-6)?
    pub fn keeps_distance(&self, d_min: f64) -> bool {
        self.world_excess_at_knots <= 1e-6
            && self
                .clearance_at_knots
                .as_ref()
                .is_none_or(|c| c.distance >= d_min - 1e-6)
            && self
                .clearance_between_knots
                .as_ref()
                .is_none_or(|c| c.distance >= between_knots_clearance(d_min))
    }

    /// Does every clearance stay positive?
    pub fn collision_free(&self) -> bool {
        [&self.clearance_at_knots, &self.clearance_between_knots]
            .iter()
            .all(|c| c.as_ref().is_none_or(|c| c.distance > 0.0))
    }
}

/// The least clearance accepted between knots: `d_min / 2`. At the knots the OBCA
/// constraints keep `d_min`; between them the collision sites at 1/3 and 2/3 of each
/// interval keep the bodies from cutting corners, and the repair backs them off where the
/// integrated trajectory comes closer than this.
pub fn between_knots_clearance(d_min: f64) -> f64 {
    0.5 * d_min
}

/// The limits an accepted plan keeps, checked on the independent check: at the knots and
/// along the densely integrated trajectory between them.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Acceptance {
    /// Least clearance of every body (quadrotor, load and link boxes) at the knots (m):
    /// `d_min`; each body keeps its margin more ([`Acceptance::clearance_margins`]).
    pub min_clearance_at_knots: f64,
    /// Least clearance between knots (m): `d_min / 2` ([`between_knots_clearance`]); each
    /// body keeps its margin more.
    pub min_clearance_between_knots: f64,
    /// Per body, in the vehicle's order: the clearance it keeps beyond the two limits above
    /// ([`crate::robust::PlanMargins::of`]; all 0 for the plain problem).
    pub clearance_margins: Vec<BodyMargin>,
    /// `|phi_Q|` bound, at and between knots (rad).
    pub phi_q_max: f64,
    /// `|dphi_Q|` bound, at and between knots (rad/s).
    pub dphi_q_max: f64,
    /// Least cable tension at and between knots (N): `T_min` plus the tension margin; `None`
    /// for a rod and a vehicle without a cable.
    pub t_min: Option<f64>,
    /// Every box corner inside `world_y x world_z`, at and between knots.
    pub world_y: [f64; 2],
    pub world_z: [f64; 2],
    /// Slack allowed on each of these limits for the solver's tolerance.
    pub tolerance: f64,
}

/// A body's clearance margin (m), as `plan.json` lists it.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct BodyMargin {
    pub body: String,
    pub margin: f64,
}

impl Acceptance {
    /// The margin of body `index` (vehicle order; 0 past the list).
    pub fn margin(&self, index: usize) -> f64 {
        self.clearance_margins.get(index).map_or(0.0, |m| m.margin)
    }

    /// The margin of the body named `name` (0 for an unknown name).
    pub fn margin_named(&self, name: &str) -> f64 {
        self.clearance_margins
            .iter()
            .find(|m| m.body == name)
            .map_or(0.0, |m| m.margin)
    }

    /// The limits of a scenario.
    pub fn of<V: PlannedVehicle<NX, NU, NR>, const NX: usize, const NU: usize, const NR: usize>(
        scenario: &Scenario<V, NX, NU>,
    ) -> Self {
        let d_min = scenario.problem.d_min;
        Self {
            min_clearance_at_knots: d_min,
            min_clearance_between_knots: between_knots_clearance(d_min),
            clearance_margins: scenario
                .bodies
                .iter()
                .map(|(body, _)| BodyMargin {
                    body: body.name().to_string(),
                    margin: scenario.margins.of(*body),
                })
                .collect(),
            phi_q_max: scenario.bounds.phi_q_max,
            dphi_q_max: scenario.bounds.dphi_q_max,
            t_min: scenario
                .params
                .t_min(scenario.bounds.t_min)
                .map(|t_min| t_min + scenario.margins.tension),
            world_y: scenario.bounds.world_y,
            world_z: scenario.bounds.world_z,
            tolerance: 1e-6,
        }
    }
}

/// A body's closest obstacle (index into the scenario's obstacles) and when.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Near {
    pub distance: f64,
    pub obstacle: usize,
    pub time: f64,
}

/// What the check saw at one knot.
#[derive(Clone, Debug, PartialEq)]
pub struct KnotCheck {
    pub time: f64,
    /// Per body, in the vehicle's order: its closest obstacle.
    pub clearance: Vec<Option<Near>>,
    /// Per body: how far a corner sticks out of the world box (m, `<= 0` inside).
    pub world_excess: Vec<f64>,
}

/// What the check saw along the integrated trajectory of one interval, `(t_k, t_{k+1}]`.
#[derive(Clone, Debug, PartialEq)]
pub struct IntervalCheck {
    /// Per body, in the vehicle's order: its closest obstacle.
    pub clearance: Vec<Option<Near>>,
    /// Per body: the largest world-box excess and when.
    pub world_excess: Vec<(f64, f64)>,
    /// The least tension along the interval and when; infinite without a cable.
    pub min_tension: (f64, f64),
    /// The largest `|phi_Q|` and `|dphi_Q|`, and when.
    pub max_pitch: (f64, f64),
    pub max_pitch_rate: (f64, f64),
    pub slack: bool,
    /// The defect at the interval's end (see [`Verification::max_defect`]).
    pub defect: f64,
}

/// Everything the independent check saw, per knot and per interval.
#[derive(Clone, Debug, PartialEq)]
pub struct DenseCheck {
    /// The bodies, in the vehicle's order.
    pub bodies: Vec<Body>,
    /// Their clearance margins, in the same order (the summary's closest approach is the
    /// one nearest its own body's limit).
    pub margins: Vec<f64>,
    pub knots: Vec<KnotCheck>,
    pub intervals: Vec<IntervalCheck>,
    /// The tension at each knot with the input of the interval that starts there.
    pub knot_tension: Vec<f64>,
    pub goal_error: f64,
    pub thrust_range: [f64; 2],
}

fn near(clearances: Vec<Option<Clearance>>, time: f64) -> Vec<Option<Near>> {
    clearances
        .into_iter()
        .map(|c| {
            c.map(|c| Near {
                distance: c.distance,
                obstacle: c.obstacle,
                time,
            })
        })
        .collect()
}

fn keep_nearer(best: &mut Option<Near>, candidate: Option<Near>) {
    if let Some(c) = candidate {
        if best.is_none_or(|b| c.distance < b.distance) {
            *best = Some(c);
        }
    }
}

/// The independent check of `traj` (see the module documentation), [`DENSE_SUBSTEPS`] points
/// per interval.
pub fn dense_check<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    scenario: &Scenario<V, NX, NU>,
    traj: &Trajectory<NX, NU>,
) -> DenseCheck {
    dense_check_with(scenario, traj, DENSE_SUBSTEPS)
}

/// [`dense_check`] at `substeps` points per interval (at least 1).
pub fn dense_check_with<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    scenario: &Scenario<V, NX, NU>,
    traj: &Trajectory<NX, NU>,
    substeps: usize,
) -> DenseCheck {
    let substeps = substeps.max(1);
    let params = &scenario.params;
    let world = scenario.world();
    let (world_y, world_z) = (scenario.bounds.world_y, scenario.bounds.world_z);
    let index = ObstacleIndex::new(&scenario.obstacles, world_y, world_z);
    let bodies: Vec<Body> = scenario.bodies.iter().map(|(b, _)| *b).collect();
    let excess = |x: &SVector<f64, NX>| -> Vec<f64> {
        world
            .body_polygons(x)
            .iter()
            .map(|(_, polygon)| {
                polygon
                    .vertices()
                    .iter()
                    .map(|v| {
                        (world_y[0] - v[0])
                            .max(v[0] - world_y[1])
                            .max(world_z[0] - v[1])
                            .max(v[1] - world_z[1])
                    })
                    .fold(f64::NEG_INFINITY, f64::max)
            })
            .collect()
    };
    let knots = traj
        .states
        .iter()
        .enumerate()
        .map(|(k, x)| KnotCheck {
            time: traj.time(k),
            clearance: near(world.body_clearances_in(x, &index), traj.time(k)),
            world_excess: excess(x),
        })
        .collect();
    let settings = Settings {
        rtol: 1e-11,
        atol: 1e-11,
        ..Settings::default()
    };
    let n = traj.n();
    let dt = traj.h / substeps as f64;
    let t_min = params.t_min(scenario.bounds.t_min);
    let mut thrust = [f64::INFINITY, f64::NEG_INFINITY];
    let mut knot_tension = Vec::with_capacity(n);
    let mut intervals = Vec::with_capacity(n);
    for k in 0..n {
        let u = traj.inputs[k];
        thrust = [thrust[0].min(u.min()), thrust[1].max(u.max())];
        let at_knot = params
            .cable_tension(&traj.states[k].into(), &u.into())
            .unwrap_or(f64::INFINITY);
        knot_tension.push(at_knot);
        let mut check = IntervalCheck {
            clearance: vec![None; bodies.len()],
            world_excess: vec![(f64::NEG_INFINITY, traj.time(k)); bodies.len()],
            min_tension: (f64::INFINITY, traj.time(k)),
            max_pitch: (0.0, traj.time(k)),
            max_pitch_rate: (0.0, traj.time(k)),
            slack: false,
            defect: 0.0,
        };
        let mut plant = params.plant(traj.states[k], traj.time(k), settings);
        // The state at every sample, for the refinement of the least tension below.
        let mut samples = Vec::with_capacity(substeps + 1);
        samples.push(traj.states[k]);
        let mut least_at = 0;
        for j in 1..=substeps {
            if plant.advance(&u, dt).is_err() {
                check.defect = f64::INFINITY;
                break;
            }
            let x = plant.state();
            samples.push(x);
            let t = traj.time(k) + j as f64 * dt;
            for (b, c) in near(world.body_clearances_in(&x, &index), t)
                .into_iter()
                .enumerate()
            {
                keep_nearer(&mut check.clearance[b], c);
            }
            for (b, e) in excess(&x).into_iter().enumerate() {
                if e > check.world_excess[b].0 {
                    check.world_excess[b] = (e, t);
                }
            }
            let pitch = x[V::PITCH].abs();
            if pitch > check.max_pitch.0 {
                check.max_pitch = (pitch, t);
            }
            let rate = x[V::PITCH_RATE].abs();
            if rate > check.max_pitch_rate.0 {
                check.max_pitch_rate = (rate, t);
            }
            check.slack |= plant.is_slack();
            let tension = plant.tension(&u);
            if tension < check.min_tension.0 {
                check.min_tension = (tension, t);
                least_at = j;
            }
        }
        if let Some(t_min) = t_min.filter(|_| check.defect.is_finite() && least_at > 0) {
            if check.min_tension.0 < REFINE_TENSION_BELOW * t_min {
                let from = least_at - 1;
                let t0 = traj.time(k) + from as f64 * dt;
                let span = (least_at + 1).min(substeps) - from;
                check.min_tension = finer_least_tension(
                    params,
                    (samples[from], t0),
                    &u,
                    dt * span as f64,
                    settings,
                    check.min_tension,
                );
            }
        }
        if check.defect.is_finite() {
            let next = traj.states[k + 1];
            check.defect = (plant.state() - next).amax() / next.amax().max(1.0);
        }
        intervals.push(check);
    }
    DenseCheck {
        margins: bodies.iter().map(|b| scenario.margins.of(*b)).collect(),
        bodies,
        knots,
        intervals,
        knot_tension,
        goal_error: (traj.states[n] - scenario.goal).amax(),
        thrust_range: thrust,
    }
}

/// The least tension of an interval is looked at more closely ([`finer_least_tension`]) when
/// its samples come within this factor of `T_min`: a dip between two samples escaped the
/// check at 20 points per interval (3.9229e-2 N against T_min = 3.9240e-2 N, found at 60
/// points per interval by the campaign's check of a written plan).
pub const REFINE_TENSION_BELOW: f64 = 1.05;

/// Points of the finer look at the least tension, over the two sample spans around it.
const REFINE_POINTS: usize = 40;

/// The least tension over `span` seconds from `(x0, t0)` with input `u`, at
/// [`REFINE_POINTS`] points, or `least` (a tension and its time) if that is lower; integrated
/// afresh from the sample's state, as the check integrates from each knot.
fn finer_least_tension<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    params: &V,
    (x0, t0): (SVector<f64, NX>, f64),
    u: &SVector<f64, NU>,
    span: f64,
    settings: Settings,
    least: (f64, f64),
) -> (f64, f64) {
    let mut plant = params.plant(x0, t0, settings);
    let step = span / REFINE_POINTS as f64;
    let mut least = least;
    for j in 1..REFINE_POINTS {
        if plant.advance(u, step).is_err() {
            break;
        }
        let tension = plant.tension(u);
        if tension < least.0 {
            least = (tension, t0 + j as f64 * step);
        }
    }
    least
}

impl DenseCheck {
    /// The summary of `plan.json`; `obstacle_name` names an obstacle by its index.
    pub fn summary(&self, obstacle_name: impl Fn(usize) -> String) -> Verification {
        let closest = |best: Option<(Near, Body)>| {
            best.map(|(near, body)| Closest {
                distance: near.distance,
                time: near.time,
                body: body.name().to_string(),
                obstacle: obstacle_name(near.obstacle),
            })
        };
        let least = |rows: &mut dyn Iterator<Item = &Vec<Option<Near>>>| {
            let mut best: Option<(Near, usize)> = None;
            for row in rows {
                for (b, c) in row.iter().enumerate() {
                    if let Some(c) = c {
                        // Nearest its own limit: with equal margins, the least distance.
                        let margin = |b: usize| self.margins.get(b).copied().unwrap_or(0.0);
                        let short = c.distance - margin(b);
                        if best.is_none_or(|(n, nb)| short < n.distance - margin(nb)) {
                            best = Some((*c, b));
                        }
                    }
                }
            }
            best.map(|(near, b)| (near, self.bodies[b]))
        };
        let link = self.bodies.iter().position(|b| *b == Body::Link);
        let link_clearance = link.and_then(|l| {
            self.knots
                .iter()
                .map(|k| &k.clearance[l])
                .chain(self.intervals.iter().map(|i| &i.clearance[l]))
                .flatten()
                .map(|c| c.distance)
                .reduce(f64::min)
        });
        let any_obstacle = self
            .knots
            .iter()
            .any(|k| k.clearance.iter().any(Option::is_some));
        let fold = |values: &mut dyn Iterator<Item = f64>, init: f64, f: fn(f64, f64) -> f64| {
            values.fold(init, f)
        };
        let tension = self
            .intervals
            .iter()
            .map(|i| i.min_tension)
            .fold((f64::INFINITY, 0.0), |a, b| if b.0 < a.0 { b } else { a });
        Verification {
            clearance_at_knots: closest(least(&mut self.knots.iter().map(|k| &k.clearance))),
            clearance_between_knots: closest(least(
                &mut self.intervals.iter().map(|i| &i.clearance),
            )),
            link_clearance: if any_obstacle {
                Some(link_clearance.unwrap_or(f64::INFINITY))
            } else {
                None
            },
            world_excess_at_knots: fold(
                &mut self
                    .knots
                    .iter()
                    .flat_map(|k| k.world_excess.iter().copied()),
                f64::NEG_INFINITY,
                f64::max,
            ),
            world_excess_between_knots: fold(
                &mut self
                    .intervals
                    .iter()
                    .flat_map(|i| i.world_excess.iter().map(|e| e.0)),
                f64::NEG_INFINITY,
                f64::max,
            ),
            max_pitch_between_knots: fold(
                &mut self.intervals.iter().map(|i| i.max_pitch.0),
                0.0,
                f64::max,
            ),
            max_pitch_rate_between_knots: fold(
                &mut self.intervals.iter().map(|i| i.max_pitch_rate.0),
                0.0,
                f64::max,
            ),
            min_tension_at_knots: fold(
                &mut self.knot_tension.iter().copied(),
                f64::INFINITY,
                f64::min,
            ),
            min_tension_between_knots: tension.0,
            min_tension_time: tension.1,
            slack_between_knots: self.intervals.iter().any(|i| i.slack),
            max_defect: fold(&mut self.intervals.iter().map(|i| i.defect), 0.0, f64::max),
            goal_error: self.goal_error,
            thrust_range: self.thrust_range,
        }
    }
}

/// The independent check of `traj`, summed up ([`dense_check`], [`DenseCheck::summary`]).
pub fn verify<V: PlannedVehicle<NX, NU, NR>, const NX: usize, const NU: usize, const NR: usize>(
    scenario: &Scenario<V, NX, NU>,
    traj: &Trajectory<NX, NU>,
) -> Verification {
    dense_check(scenario, traj).summary(|i| scenario.obstacles[i].name.clone())
}
