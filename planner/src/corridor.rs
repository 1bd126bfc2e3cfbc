//! The corridor of a plan: at every knot, for every body of the vehicle (for the load
//! vehicle quadrotor, load, link) and every obstacle within [`NEARBY`] of it, the separating line of largest margin, recomputed
//! exactly from the geometry of the knot state (not from the optimizer's duals).
//!
//! What must hold, for the knot state `x_k`, body `b` placed by
//! [`quadload_physics::bodies`] (the vertices a controller computes) and obstacle `o` at
//! exact distance `d < NEARBY`:
//! - `n` is the unit vector from `p` to `q`, the closest points of the two convex polygons
//!   ([`crate::geometry::closest_points`]), so it points from the body to the obstacle;
//! - `c = min n . q'` over the obstacle's vertices `q'`: the obstacle lies in `{n . p >= c}`;
//! - the body lies in `{n . p <= c - d}` (to rounding): for disjoint convex polygons the
//!   closest-point direction separates them with margin exactly their distance, and `d` is
//!   the exact distance of [`crate::geometry::distance`], at least `d_min` (to the solver's
//!   tolerance) at the knots of an accepted plan;
//! - a body that touches or overlaps an obstacle at a knot is an error
//!   ([`CorridorError::Overlap`]): there is no separating line to write.
//!
//! The file (`corridor.csv`, beside `reference.csv`) and its reader are
//! [`quadload_reference::corridor`]: its format is documented there.

use quadload_physics::bodies::BodyKind;
use quadload_reference::corridor::{Corridor, Knot, Line};
use thiserror::Error;

use crate::geometry::{closest_points, signed_distance, ConvexPolygon};
use crate::scenario::Scenario;
use crate::trajectory::Trajectory;
use crate::vehicle::PlannedVehicle;
use crate::world::ObstacleIndex;

/// A body-obstacle pair gets a line at a knot when their distance there is below this (m).
/// In the shipped plans no body vertex moves more than about 0.75 m over one knot interval
/// (load speeds up to 7.3 m/s, link rates up to 5.4 rad/s, `h` up to 0.067 s), so an
/// obstacle farther than this at both knots of an interval is out of reach in between.
/// Leaving such pairs out keeps the file and the controller's constraints small: the
/// window's plan has 62 lines (9.5 kB) instead of all 306 pairs, the beam's 70 of 153.
pub const NEARBY: f64 = 1.0;

/// Why a plan has no corridor.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum CorridorError {
    #[error("knot {knot} (t = {time} s): the {body} touches or overlaps obstacle \"{obstacle}\" (signed distance {distance} m), so no line separates them; a corridor needs every body apart from every obstacle at the knots (an accepted plan keeps d_min)")]
    Overlap {
        knot: usize,
        time: f64,
        body: &'static str,
        obstacle: String,
        distance: f64,
    },
}

/// The separating line of largest margin between two disjoint convex polygons: unit normal
/// `n` from `body` towards `obstacle`, offset `c = min n . q` over the obstacle's vertices,
/// and their distance `d`, so that the obstacle lies in `{n . p >= c}` and the body in
/// `{n . p <= c - d}`; `None` when they touch or overlap.
pub fn separating_line(
    body: &ConvexPolygon,
    obstacle: &ConvexPolygon,
) -> Option<([f64; 2], f64, f64)> {
    let (p, q) = closest_points(body, obstacle)?;
    let v = [q[0] - p[0], q[1] - p[1]];
    let distance = v[0].hypot(v[1]);
    if distance <= 0.0 {
        return None;
    }
    let n = [v[0] / distance, v[1] / distance];
    let offset = obstacle
        .vertices()
        .iter()
        .map(|w| n[0] * w[0] + n[1] * w[1])
        .fold(f64::INFINITY, f64::min);
    Some((n, offset, distance))
}

/// The corridor of `traj` in `scenario`'s world: every knot, with a line for every
/// (body, obstacle) pair closer than [`NEARBY`] there, bodies in the vehicle's order
/// (for the load vehicle that of [`BodyKind::ALL`]), obstacles in the scenario's order.
pub fn corridor<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    scenario: &Scenario<V, NX, NU>,
    traj: &Trajectory<NX, NU>,
) -> Result<Corridor, CorridorError> {
    let world = scenario.world();
    let half_extents = BodyKind::ALL.map(|body| scenario.body(body).map(|b| b.half_extents()));
    // An obstacle whose bounding box is farther than NEARBY neither overlaps the body nor
    // gets a line.
    let nearby = ObstacleIndex::new(
        &scenario.obstacles,
        scenario.bounds.world_y,
        scenario.bounds.world_z,
    );
    let mut candidates = Vec::new();
    let mut knots = Vec::with_capacity(traj.states.len());
    for (k, x) in traj.states.iter().enumerate() {
        let time = traj.time(k);
        let mut lines = Vec::new();
        for &body in V::BODIES {
            let polygon = world.body_polygon(body, x);
            let (lo, hi) = polygon.bounding_box();
            nearby.near(lo, hi, NEARBY, &mut candidates);
            for &index in &candidates {
                let obstacle = &scenario.obstacles[index];
                let Some((normal, offset, distance)) = separating_line(&polygon, &obstacle.polygon)
                else {
                    return Err(CorridorError::Overlap {
                        knot: k,
                        time,
                        body: body.name(),
                        obstacle: obstacle.name.clone(),
                        distance: signed_distance(&polygon, &obstacle.polygon),
                    });
                };
                if distance < NEARBY {
                    lines.push(Line {
                        body,
                        obstacle: index,
                        normal,
                        offset,
                        distance,
                    });
                }
            }
        }
        knots.push(Knot { time, lines });
    }
    Ok(Corridor {
        half_extents,
        knots,
    })
}
