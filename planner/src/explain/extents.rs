//! What the vehicle needs to cross an opening, per direction: each body's longest chord along
//! it at its best orientation within the limits (and with any pitch), and the whole vehicle
//! hanging straight, each plus `d_min` on both sides; a table over half a turn of
//! directions, built once per world.

use nalgebra::SVector;

use crate::geometry::Point;
use crate::scenario::Scenario;
use crate::search::swing_range;
use crate::vehicle::{search_state, PlannedVehicle};

/// Steps of the pose scans (rad).
const POSE_STEP: f64 = 0.05;
/// Directions of the extent table (over half a turn).
const DIRECTIONS: usize = 180;

/// What one body needs to cross an opening along a direction: its least extent along it,
/// plus `2 d_min`.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyNeed {
    pub body: &'static str,
    /// Its longest chord along the direction, plus `2 d_min`, at its best orientation within
    /// the limits.
    pub least: f64,
    /// That orientation (rad: the pitch for the quadrotor, the swing for the others).
    pub turned: f64,
    /// At its best orientation with any pitch.
    pub any_pitch: f64,
}

/// What the vehicle needs across one direction.
#[derive(Clone, Debug, PartialEq)]
pub struct Need {
    /// The whole vehicle hanging straight and level, as one rigid shape: the longest span of
    /// a line along the direction from its first to its last body point, plus `2 d_min`.
    pub hanging: f64,
    /// Each body on its own.
    pub bodies: Vec<BodyNeed>,
}

impl Need {
    /// The most demanding body.
    pub fn widest(&self) -> Option<&BodyNeed> {
        self.bodies
            .iter()
            .max_by(|a, b| a.least.total_cmp(&b.least))
    }
}

/// What the vehicle needs across each of [`DIRECTIONS`] directions.
pub(super) struct Extents {
    pub(super) table: Vec<Need>,
}

impl Extents {
    pub(super) fn new<
        V: PlannedVehicle<NX, NU, NR>,
        const NX: usize,
        const NU: usize,
        const NR: usize,
    >(
        scenario: &Scenario<V, NX, NU>,
    ) -> Self {
        use quadload_physics::bodies::BodyKind;
        let world = scenario.world();
        let (lo, hi) = swing_range(scenario);
        let limit = scenario.bounds.phi_q_max.min(std::f64::consts::FRAC_PI_2);
        let steps = |from: f64, to: f64| {
            let count = ((to - from) / POSE_STEP).ceil().max(0.0) as usize;
            (0..=count).map(move |i| from + (to - from) * i as f64 / count.max(1) as f64)
        };
        let place = |swing: f64, pitch: f64| -> Vec<Vec<Point>> {
            let mut x: SVector<f64, NX> = search_state::<V, NX, NU, NR>([0.0, 0.0, swing]);
            x[V::PITCH] = pitch;
            V::BODIES
                .iter()
                .map(|&body| world.body_polygon(body, &x).vertices().to_vec())
                .collect()
        };
        // (swing, pitch, pitch within the limit, each body's vertices)
        let poses: Vec<(f64, f64, bool, Vec<Vec<Point>>)> = steps(lo, hi)
            .flat_map(|swing| {
                steps(-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2)
                    .map(move |pitch| (swing, pitch))
            })
            .map(|(swing, pitch)| {
                (
                    swing,
                    pitch,
                    pitch.abs() <= limit + 1e-12,
                    place(swing, pitch),
                )
            })
            .collect();
        let hanging = place(0.0, 0.0);
        let margin = 2.0
            * (scenario.problem.d_min
                + scenario
                    .margins
                    .least(scenario.bodies.iter().map(|(b, _)| *b)));
        let table = (0..DIRECTIONS)
            .map(|i| {
                let angle = std::f64::consts::PI * i as f64 / DIRECTIONS as f64;
                let n = [angle.cos(), angle.sin()];
                let bodies = V::BODIES
                    .iter()
                    .enumerate()
                    .map(|(b, &kind)| {
                        let mut need = BodyNeed {
                            body: kind.name(),
                            least: f64::INFINITY,
                            turned: 0.0,
                            any_pitch: f64::INFINITY,
                        };
                        for (swing, pitch, within, vertices) in &poses {
                            let e = span(&[&vertices[b]], n) + margin;
                            need.any_pitch = need.any_pitch.min(e);
                            if *within && e < need.least {
                                need.least = e;
                                need.turned = if kind == BodyKind::Quadrotor {
                                    *pitch
                                } else {
                                    *swing
                                };
                            }
                        }
                        need
                    })
                    .collect();
                Need {
                    hanging: span(&hanging.iter().map(Vec::as_slice).collect::<Vec<_>>(), n)
                        + margin,
                    bodies,
                }
            })
            .collect();
        Self { table }
    }

    /// What the vehicle needs across the direction `n` (either sense).
    pub(super) fn across(&self, n: Point) -> Need {
        let mut angle = n[1].atan2(n[0]);
        if angle < 0.0 {
            angle += std::f64::consts::PI;
        }
        let i = (angle / std::f64::consts::PI * DIRECTIONS as f64).round() as usize % DIRECTIONS;
        self.table[i].clone()
    }
}

/// Where the line `origin + t n` meets the convex polygon `vertices` (counter-clockwise):
/// `(t_in, t_out)`, or `None` when it misses it. A polygon of no extent (a point body) meets
/// the line through it at one `t`.
fn meets(vertices: &[Point], origin: Point, n: Point) -> Option<(f64, f64)> {
    let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
    let count = vertices.len();
    let mut any_edge = false;
    for i in 0..count {
        let (a, b) = (vertices[i], vertices[(i + 1) % count]);
        let edge = [b[0] - a[0], b[1] - a[1]];
        if edge == [0.0, 0.0] {
            continue;
        }
        any_edge = true;
        // Inside: left of every edge, cross(edge, p - a) >= 0.
        let cross = |p: Point| edge[0] * (p[1] - a[1]) - edge[1] * (p[0] - a[0]);
        let at = cross(origin);
        let slope = edge[0] * n[1] - edge[1] * n[0];
        if slope.abs() < 1e-15 {
            if at < -1e-12 {
                return None;
            }
        } else if slope > 0.0 {
            t0 = t0.max(-at / slope);
        } else {
            t1 = t1.min(-at / slope);
        }
    }
    if !any_edge {
        let p = vertices.first()?;
        let t = (p[0] - origin[0]) * n[0] + (p[1] - origin[1]) * n[1];
        return Some((t, t));
    }
    (t0 <= t1 + 1e-12).then_some((t0, t1.max(t0)))
}

/// How much of a line along the unit direction `n` the bodies (convex polygons) take up at
/// most, from their first to their last point on it: what a slit across `n` must leave for
/// them when they cross it together, one rigid shape translating. The longest such span lies
/// on a line through a vertex.
fn span(bodies: &[&[Point]], n: Point) -> f64 {
    let mut longest: f64 = 0.0;
    for origin in bodies.iter().flat_map(|b| b.iter()) {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for body in bodies {
            if let Some((t0, t1)) = meets(body, *origin, n) {
                lo = lo.min(t0);
                hi = hi.max(t1);
            }
        }
        if hi >= lo {
            longest = longest.max(hi - lo);
        }
    }
    longest
}
