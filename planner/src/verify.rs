//! Independent verification of a plan, not using the optimizer's constraint values: exact
//! polygon distances at every knot and densely between knots along the nonlinear model
//! integrated with the planned inputs, the tension along the way, the one-step defects of the
//! integration scheme, and the goal error.

use serde::Serialize;

use quadload_physics::integrator::Settings;
use quadload_physics::{taut, HybridPlant, Link};

use crate::geometry::segment_distance;
use crate::scenario::Scenario;
use crate::trajectory::Trajectory;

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
    /// Minimum body-obstacle distance over the knots.
    pub clearance_at_knots: Option<Closest>,
    /// Minimum body-obstacle distance along the integrated trajectory between knots.
    pub clearance_between_knots: Option<Closest>,
    /// Minimum distance between the link (the segment load-quadrotor) and any obstacle,
    /// along the integrated trajectory. The OBCA constraints cover the boxes, not the link.
    pub link_clearance: Option<f64>,
    /// Minimum tension at the knots (with the input of the interval that starts there).
    pub min_tension_at_knots: f64,
    /// Minimum tension along the integrated trajectory.
    pub min_tension_between_knots: f64,
    /// Did the integrated cable go slack anywhere?
    pub slack_between_knots: bool,
    /// Largest one-interval defect `|x_{k+1} - integrate(x_k, u_k, h)|_inf` (tight tolerance).
    pub max_defect: f64,
    /// `|x_N - goal|_inf`.
    pub goal_error: f64,
    /// Smallest thrust and largest thrust used.
    pub thrust_range: [f64; 2],
}

impl Verification {
    /// Do the knots keep `d_min` (to 1e-6) and the trajectory between them stay clear?
    pub fn keeps_distance(&self, d_min: f64) -> bool {
        self.clearance_at_knots
            .as_ref()
            .is_none_or(|c| c.distance >= d_min - 1e-6)
            && self
                .clearance_between_knots
                .as_ref()
                .is_none_or(|c| c.distance > 0.0)
    }

    /// Does every clearance stay positive?
    pub fn collision_free(&self) -> bool {
        [&self.clearance_at_knots, &self.clearance_between_knots]
            .iter()
            .all(|c| c.as_ref().is_none_or(|c| c.distance > 0.0))
    }
}

fn closest(scenario: &Scenario, x: &quadload_physics::State, time: f64) -> Option<Closest> {
    scenario.world().clearance(x).map(|c| Closest {
        distance: c.distance,
        time,
        body: c.body.name().to_string(),
        obstacle: scenario.obstacles[c.obstacle].name.clone(),
    })
}

fn keep_min(best: &mut Option<Closest>, c: Option<Closest>) {
    if let Some(c) = c {
        if best.as_ref().is_none_or(|b| c.distance < b.distance) {
            *best = Some(c);
        }
    }
}

pub fn verify(scenario: &Scenario, traj: &Trajectory) -> Verification {
    let params = &scenario.params;
    let n = traj.n();
    let mut at_knots = None;
    for (k, x) in traj.states.iter().enumerate() {
        keep_min(&mut at_knots, closest(scenario, x, traj.time(k)));
    }
    let settings = Settings {
        rtol: 1e-11,
        atol: 1e-11,
        ..Settings::default()
    };
    let mut between = None;
    let mut link = f64::INFINITY;
    let mut min_t_knots = f64::INFINITY;
    let mut min_t_dense = f64::INFINITY;
    let mut slack = false;
    let mut max_defect: f64 = 0.0;
    let mut thrust = [f64::INFINITY, f64::NEG_INFINITY];
    let dt = traj.h / DENSE_SUBSTEPS as f64;
    for k in 0..n {
        let u = traj.inputs[k];
        thrust = [thrust[0].min(u.min()), thrust[1].max(u.max())];
        min_t_knots = min_t_knots.min(taut::tension(params, &traj.states[k], &u));
        let mut plant = HybridPlant::new(*params, traj.states[k], traj.time(k), settings);
        for j in 1..=DENSE_SUBSTEPS {
            if plant.advance(&u, dt).is_err() {
                max_defect = f64::INFINITY;
                break;
            }
            let x = plant.state();
            let t = traj.time(k) + j as f64 * dt;
            keep_min(&mut between, closest(scenario, &x, t));
            slack |= plant.is_slack();
            min_t_dense = min_t_dense.min(plant.tension(&u));
            let q = plant.quad_position();
            for obstacle in &scenario.obstacles {
                link = link.min(segment_distance(
                    [x[0], x[1]],
                    [q[0], q[1]],
                    &obstacle.polygon,
                ));
            }
        }
        max_defect = max_defect.max((plant.state() - traj.states[k + 1]).amax());
    }
    if scenario.params.link == Link::RigidRod {
        slack = false;
    }
    Verification {
        clearance_at_knots: at_knots,
        clearance_between_knots: between,
        link_clearance: (!scenario.obstacles.is_empty()).then_some(link),
        min_tension_at_knots: min_t_knots,
        min_tension_between_knots: min_t_dense,
        slack_between_knots: slack,
        max_defect,
        goal_error: (traj.states[n] - scenario.goal).amax(),
        thrust_range: thrust,
    }
}
