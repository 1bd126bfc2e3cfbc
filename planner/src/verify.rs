//! Independent verification of a plan, not using the optimizer's constraint values: exact
//! polygon distances at every knot and densely between knots along the nonlinear model
//! integrated with the planned inputs ([`crate::vehicle::PlannedVehicle::plant`]; every body
//! of the vehicle: for the load vehicle quadrotor, load and link), every box vertex against
//! the world box, pitch, pitch rate and (for a cable) tension along the way, the
//! one-interval defects against the exact model, and the goal error.

use serde::Serialize;

use nalgebra::SVector;
use quadload_physics::integrator::Settings;

use crate::scenario::Scenario;
use crate::trajectory::Trajectory;
use crate::vehicle::PlannedVehicle;
use crate::world::Body;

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
    /// Minimum body-obstacle distance over the knots (quadrotor, load and link boxes).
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
    /// world box (to 1e-6)? (What a plan solved with pruned constraints must show not to be
    /// solved again with all of them.)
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
/// interval keep the bodies from cutting corners, and a plan closer than this anywhere
/// between knots is solved again with every constraint, and refused if it still is.
pub fn between_knots_clearance(d_min: f64) -> f64 {
    0.5 * d_min
}

/// The closest body-obstacle pair at `x` and the link's own least distance.
fn closest<V: quadload_physics::vehicle::Vehicle<NX, NU>, const NX: usize, const NU: usize>(
    scenario: &Scenario<V, NX, NU>,
    x: &SVector<f64, NX>,
    time: f64,
) -> (Option<Closest>, f64) {
    let per_body = scenario.world().body_clearances(x);
    let link = per_body
        .iter()
        .flatten()
        .filter(|c| c.body == Body::Link)
        .map(|c| c.distance)
        .fold(f64::INFINITY, f64::min);
    let best = per_body
        .into_iter()
        .flatten()
        .min_by(|a, b| a.distance.total_cmp(&b.distance))
        .map(|c| Closest {
            distance: c.distance,
            time,
            body: c.body.name().to_string(),
            obstacle: scenario.obstacles[c.obstacle].name.clone(),
        });
    (best, link)
}

fn keep_min(best: &mut Option<Closest>, c: Option<Closest>) {
    if let Some(c) = c {
        if best.as_ref().is_none_or(|b| c.distance < b.distance) {
            *best = Some(c);
        }
    }
}

pub fn verify<V: PlannedVehicle<NX, NU, NR>, const NX: usize, const NU: usize, const NR: usize>(
    scenario: &Scenario<V, NX, NU>,
    traj: &Trajectory<NX, NU>,
) -> Verification {
    let params = &scenario.params;
    let world = scenario.world();
    let (world_y, world_z) = (scenario.bounds.world_y, scenario.bounds.world_z);
    let n = traj.n();
    let mut at_knots = None;
    let mut link = f64::INFINITY;
    let mut world_at_knots = f64::NEG_INFINITY;
    for (k, x) in traj.states.iter().enumerate() {
        let (best, link_here) = closest(scenario, x, traj.time(k));
        keep_min(&mut at_knots, best);
        link = link.min(link_here);
        world_at_knots = world_at_knots.max(world.world_excess(x, world_y, world_z).0);
    }
    let settings = Settings {
        rtol: 1e-11,
        atol: 1e-11,
        ..Settings::default()
    };
    let mut between = None;
    let mut world_between = f64::NEG_INFINITY;
    let mut pitch: f64 = 0.0;
    let mut pitch_rate: f64 = 0.0;
    let mut min_t_knots = f64::INFINITY;
    let mut min_t_dense = f64::INFINITY;
    let mut slack = false;
    let mut max_defect: f64 = 0.0;
    let mut thrust = [f64::INFINITY, f64::NEG_INFINITY];
    let dt = traj.h / DENSE_SUBSTEPS as f64;
    for k in 0..n {
        let u = traj.inputs[k];
        thrust = [thrust[0].min(u.min()), thrust[1].max(u.max())];
        let tension = params.cable_tension(&traj.states[k].into(), &u.into());
        min_t_knots = min_t_knots.min(tension.unwrap_or(f64::INFINITY));
        let mut plant = params.plant(traj.states[k], traj.time(k), settings);
        for j in 1..=DENSE_SUBSTEPS {
            if plant.advance(&u, dt).is_err() {
                max_defect = f64::INFINITY;
                break;
            }
            let x = plant.state();
            let t = traj.time(k) + j as f64 * dt;
            let (best, link_here) = closest(scenario, &x, t);
            keep_min(&mut between, best);
            link = link.min(link_here);
            world_between = world_between.max(world.world_excess(&x, world_y, world_z).0);
            pitch = pitch.max(x[V::PITCH].abs());
            pitch_rate = pitch_rate.max(x[V::PITCH_RATE].abs());
            slack |= plant.is_slack();
            min_t_dense = min_t_dense.min(plant.tension(&u));
        }
        let next = traj.states[k + 1];
        max_defect = max_defect.max((plant.state() - next).amax() / next.amax().max(1.0));
    }
    Verification {
        clearance_at_knots: at_knots,
        clearance_between_knots: between,
        link_clearance: (!scenario.obstacles.is_empty()).then_some(link),
        world_excess_at_knots: world_at_knots,
        world_excess_between_knots: world_between,
        max_pitch_between_knots: pitch,
        max_pitch_rate_between_knots: pitch_rate,
        min_tension_at_knots: min_t_knots,
        min_tension_between_knots: min_t_dense,
        slack_between_knots: slack,
        max_defect,
        goal_error: (traj.states[n] - scenario.goal).amax(),
        thrust_range: thrust,
    }
}
