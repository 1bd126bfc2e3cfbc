//! Obstacle-aware tracking: the planner's corridor (`quadload_reference::corridor`) as linear
//! constraints on the predicted body vertices, for any vehicle (its bodies,
//! `Vehicle::BODIES`, placed by `Vehicle::body_vertices`).
//!
//! At every schedule sample `m`, every body, every corridor line of the knot nearest to `t_m`
//! and each of the body's [`VERTICES_PER_LINE`] vertices farthest towards the line at the
//! reference state give a candidate row
//!
//! ```text
//! n . p_v(x) <= c - margin,   linearized:   g (x - x_ref) <= c - margin - n . p_v(x_ref),
//! g = n' dp_v/dx (x_ref)
//! ```
//!
//! (the vertices and their Jacobian from `quadload_physics::bodies`, with the corridor's half
//! extents). A line separates the body from its obstacle at its knot; between knots the
//! reference's body can reach past it (the plan keeps clear of the obstacle itself, not of
//! the line), so a row's room is never less than zero: where the reference has less room
//! than the margin, the row only keeps the vertex from moving farther towards the line than
//! the reference's. Per sample the [`ROWS_PER_STEP`] candidates with the least room are
//! kept: the others are farther from their lines than all of those, and a fixed number of
//! rows keeps the QP's sparsity pattern fixed from sample to sample.
//!
//! A predicted step takes the rows of the reference sample nearest to its predicted tracked
//! point (the load; the plain quadrotor's centre) ([`row_sample`]), so that a vehicle that lags its reference keeps the lines of
//! where it is.
//!
//! What must hold (tests): the reference satisfies every row (room >= 0); a state that moves
//! the vertex towards the obstacle by more than the room violates the linearized row; rows
//! are ordered by room; a corridor listing a body the vehicle does not have is refused.

use nalgebra::SVector;
use quadload_physics::Vehicle;
use quadload_reference::corridor::Corridor;
use quadload_reference::Reference;

use crate::error::ScheduleError;
pub use crate::schedule::ObstacleRow;
use crate::schedule::{Schedule, TrackerSettings};

/// Obstacle rows kept per constrained step. Measured on the window flight (N = 20, one run
/// each, the shared 2-core machine): 6 rows at every step, 3.2 ms median per QP; 2 rows,
/// 1.6 ms; 2 rows at every second step ([`STEP_STRIDE`]), 1.2 ms, and 0.85-1.2 ms once
/// unused rows stopped slowing the iterations (against 0.44-0.64 ms without obstacle rows).
/// On the shipped window plan a sample has 1.4 candidate rows on average, 0.56 kept.
pub const ROWS_PER_STEP: usize = 2;
/// The obstacle rows hold at every `STEP_STRIDE`-th predicted step (2, 4, ..., N): a body
/// moves less than a centimetre over one 10 ms step at the plans' speeds near obstacles,
/// which `obstacle_margin` covers, and half the rows halve what the QP costs for them.
pub const STEP_STRIDE: usize = 2;

/// How far back along the reference (samples) [`row_sample`] looks for the rows of a lagging
/// vehicle: 1 s at the default 10 ms sample period.
pub const LAG_SEARCH: usize = 100;

/// The schedule sample whose obstacle rows hold at a predicted step of sample `at` with
/// predicted state `predicted`: the one among `at - LAG_SEARCH ..= at` whose reference
/// tracked point (`Vehicle::TRACKED`) is nearest to the predicted one (the latest on ties, so `at` itself while the
/// vehicle follows its reference). A line separates the reference's bodies near its own
/// time; a vehicle that lags its reference (tighter limits than the plan's, a gust) is near
/// an earlier part of the plan, and the lines of the reference's current time can lie behind
/// it (a wall it has not passed yet, on the wrong side).
pub fn row_sample<V: Vehicle<NX, NU>, const NX: usize, const NU: usize>(
    s: &Schedule<V, NX, NU>,
    at: usize,
    predicted: &SVector<f64, NX>,
) -> usize {
    let [y, z] = V::TRACKED;
    let distance = |m: usize| (s.x[m][y] - predicted[y]).hypot(s.x[m][z] - predicted[z]);
    let mut best = (distance(at), at);
    for m in (at.saturating_sub(LAG_SEARCH)..at).rev() {
        let d = distance(m);
        if d < best.0 {
            best = (d, m);
        }
    }
    best.1
}

/// The predicted steps (1-based, up to `horizon`) that get obstacle rows.
pub fn constrained_steps(horizon: usize) -> impl Iterator<Item = usize> {
    (1..=horizon).filter(|i| i % STEP_STRIDE == 0)
}
/// Vertices of a body constrained per corridor line: the ones farthest towards it.
pub const VERTICES_PER_LINE: usize = 2;

/// The rows of every schedule sample, at most [`ROWS_PER_STEP`] each, least room first.
pub fn obstacle_rows<V: Vehicle<NX, NU>, const NX: usize, const NU: usize>(
    s: &Schedule<V, NX, NU>,
    corridor: &Corridor,
    margin: f64,
) -> Vec<Vec<ObstacleRow<NX>>> {
    let p = &s.settings.params;
    (0..s.len())
        .map(|m| {
            let x = &s.x[m];
            let t = s.t0 + m as f64 * s.settings.dt;
            let mut rows = Vec::new();
            for body in corridor.bodies() {
                let Some(g) = corridor.half_extents(body) else {
                    continue;
                };
                let (vertices, jacobian) =
                    quadload_physics::vehicle::vertices_jacobian(body, &g, p, x);
                for line in corridor.at_knot(corridor.nearest_knot(t), body) {
                    let n = line.normal;
                    let mut reach: Vec<(f64, usize)> = vertices
                        .iter()
                        .enumerate()
                        .map(|(v, q)| (n[0] * q[0] + n[1] * q[1], v))
                        .collect();
                    reach.sort_by(|a, b| b.0.total_cmp(&a.0));
                    for &(along, v) in reach.iter().take(VERTICES_PER_LINE) {
                        let gradient = SVector::<f64, NX>::from_fn(|state, _| {
                            n[0] * jacobian[(2 * v, state)] + n[1] * jacobian[(2 * v + 1, state)]
                        });
                        rows.push(ObstacleRow {
                            body,
                            obstacle: line.obstacle,
                            gradient,
                            bound: (line.offset - margin - along).max(0.0),
                        });
                    }
                }
            }
            rows.sort_by(|a, b| a.bound.total_cmp(&b.bound));
            rows.truncate(ROWS_PER_STEP);
            rows
        })
        .collect()
}

impl<V: Vehicle<NX, NU>, const NX: usize, const NU: usize> Schedule<V, NX, NU> {
    /// Like [`Schedule::new`], with the obstacle rows of `corridor` (the plan's corridor, for
    /// the obstacle-aware MPC) when the settings ask for them; a corridor with a body the
    /// vehicle does not have is refused.
    pub fn with_corridor(
        reference: &Reference<NX, NU>,
        settings: TrackerSettings<V, NX, NU>,
        corridor: Option<&Corridor>,
    ) -> Result<Self, ScheduleError> {
        if let Some(body) = corridor.and_then(|c| c.bodies().find(|b| !V::BODIES.contains(b))) {
            return Err(ScheduleError::CorridorBody {
                body: body.name(),
                vehicle: V::NAME,
            });
        }
        let mut schedule = Self::new(reference, settings)?;
        if let (Some(corridor), true) = (corridor, schedule.settings.obstacle_constraints) {
            schedule.obstacles =
                obstacle_rows(&schedule, corridor, schedule.settings.obstacle_margin);
        }
        Ok(schedule)
    }
}
