//! Why a world has no plan, in the world's terms: a cheap geometric pre-check of the
//! openings between start and goal ([`crossing`]) and, when IPOPT gives up, what its last
//! iterate misses ([`last_iterate`]).
//!
//! **Openings.** Between two obstacles (or an obstacle and the world box's floor or ceiling)
//! the opening is the segment between their closest points, its width their exact distance.
//! To get through, every body of the vehicle must cross that segment: translating across it
//! at a fixed orientation, a convex body meets the segment's line in chords parallel to it,
//! so its longest chord along the segment, at the best orientation it may take (the
//! quadrotor pitched within `phi_Q_max`, the load and the link swung within the search's
//! range, [`crate::search::swing_range`]), plus `d_min` on both sides, must fit the width.
//! That is necessary, not sufficient (the bodies are tied together by the link, they turn
//! while they cross, the wall has a thickness). A chain of obstacles from the floor to the ceiling, each lying between start
//! and goal, separates them; [`crossing`] finds the chain whose most open opening leaves the
//! most room (a bottleneck path), so when even that opening is too narrow for some body, no
//! route exists and the message names the opening, its width, the body and what it needs.
//! The vehicle hanging straight (its extent as one rigid shape) is given too, to say whether
//! it must swing the load through.
//!
//! What must hold: a world the pre-check calls impassable has no route (the condition is
//! necessary for every body and every chain it considers separates start from goal), and
//! every number it prints is measured on the world's geometry, not assumed.

use nalgebra::SVector;

use crate::geometry::{closest_points, ConvexPolygon, Point};
use crate::nlp::{ObcaNlp, RowLabel};
use crate::scenario::Scenario;
use crate::search::swing_range;
use crate::vehicle::{search_state, PlannedVehicle};
use crate::world::ObstacleIndex;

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

/// An opening between two sides, and what the vehicle needs to pass it.
#[derive(Clone, Debug, PartialEq)]
pub struct Opening {
    pub sides: [String; 2],
    /// Exact distance between the two sides (m).
    pub width: f64,
    /// Midpoint of the closest points.
    pub at: Point,
    pub need: Need,
}

impl Opening {
    /// Room left for the most demanding body at its best orientation (m; negative: it does
    /// not fit).
    pub fn room(&self) -> f64 {
        self.width - self.need.widest().map_or(0.0, |b| b.least)
    }

    /// The opening in words.
    pub fn describe(&self) -> String {
        let need = &self.need;
        let mut text = format!(
            "the opening between {} and {} (near y = {:.2} m, z = {:.2} m) is {:.3} m wide; the vehicle hanging straight needs {:.3} m (d_min on both sides)",
            self.sides[0], self.sides[1], self.at[0], self.at[1], self.width, need.hanging
        );
        if let Some(body) = need.widest() {
            let fits = body.least <= self.width;
            text.push_str(&format!(
                "{}; the {} alone needs {:.3} m at its narrowest (turned {:.2} rad){}",
                if need.hanging > self.width && fits {
                    ", so the bodies must pass one after the other"
                } else {
                    ""
                },
                body.body,
                body.least,
                body.turned,
                if !fits && body.any_pitch <= self.width {
                    format!(
                        ", and would fit only pitched beyond phi_Q_max ({:.3} m)",
                        body.any_pitch
                    )
                } else if !fits {
                    ", more than the opening".to_string()
                } else {
                    String::new()
                }
            ));
        }
        text
    }
}

/// The bottleneck of the chains between start and goal: its sides, in order from the floor,
/// and its widest opening.
#[derive(Clone, Debug, PartialEq)]
pub struct Crossing {
    pub chain: Vec<String>,
    pub widest: Opening,
}

impl Crossing {
    /// Does the vehicle fit through no opening of the chain?
    pub fn blocks(&self) -> bool {
        self.widest.room() < 0.0
    }
}

/// What the vehicle needs across each of [`DIRECTIONS`] directions.
struct Extents {
    table: Vec<Need>,
}

impl Extents {
    fn new<V: PlannedVehicle<NX, NU, NR>, const NX: usize, const NU: usize, const NR: usize>(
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
        let margin = 2.0 * scenario.problem.d_min;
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
    fn across(&self, n: Point) -> Need {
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

/// A side of an opening: an obstacle, or the world box's floor or ceiling.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Side {
    Floor,
    Ceiling,
    Obstacle(usize),
}

/// The bottleneck chain from the floor to the ceiling through obstacles lying between the
/// start and the goal (see the module documentation); `None` when no chain exists (nothing
/// stands between them).
pub fn crossing<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    scenario: &Scenario<V, NX, NU>,
) -> Option<Crossing> {
    let [py, _] = V::POSITION;
    let (y0, y1) = (
        scenario.start[py].min(scenario.goal[py]),
        scenario.start[py].max(scenario.goal[py]),
    );
    let (z_floor, z_ceiling) = (scenario.bounds.world_z[0], scenario.bounds.world_z[1]);
    let between: Vec<usize> = (0..scenario.obstacles.len())
        .filter(|&i| {
            let (lo, hi) = scenario.obstacles[i].polygon.bounding_box();
            lo[0] > y0 && hi[0] < y1 && hi[1] > z_floor && lo[1] < z_ceiling
        })
        .collect();
    if between.is_empty() {
        return None;
    }
    let extents = Extents::new(scenario);
    let polygon = |i: usize| &scenario.obstacles[i].polygon;
    let name = |side: Side| match side {
        Side::Floor => format!("the floor of the world box (z = {z_floor} m)"),
        Side::Ceiling => format!("the ceiling of the world box (z = {z_ceiling} m)"),
        Side::Obstacle(i) => format!("\"{}\"", scenario.obstacles[i].name),
    };
    let vertical = |p: &ConvexPolygon, to_floor: bool| -> Opening {
        let (lo, hi) = p.bounding_box();
        let lowest = p
            .vertices()
            .iter()
            .copied()
            .fold(lo, |a, v| if v[1] < a[1] { v } else { a });
        let highest = p
            .vertices()
            .iter()
            .copied()
            .fold(hi, |a, v| if v[1] > a[1] { v } else { a });
        let (width, at) = if to_floor {
            (
                lowest[1] - z_floor,
                [lowest[0], 0.5 * (lowest[1] + z_floor)],
            )
        } else {
            (
                z_ceiling - highest[1],
                [highest[0], 0.5 * (highest[1] + z_ceiling)],
            )
        };
        Opening {
            sides: [String::new(), String::new()],
            width,
            at,
            need: extents.across([0.0, 1.0]),
        }
    };
    let opening = |a: Side, b: Side| -> Opening {
        let mut o = match (a, b) {
            (Side::Floor, Side::Obstacle(i)) => vertical(polygon(i), true),
            (Side::Obstacle(i), Side::Ceiling) => vertical(polygon(i), false),
            (Side::Obstacle(i), Side::Obstacle(j)) => {
                match closest_points(polygon(i), polygon(j)) {
                    Some((p, q)) => {
                        let d = [q[0] - p[0], q[1] - p[1]];
                        let width = d[0].hypot(d[1]);
                        Opening {
                            sides: [String::new(), String::new()],
                            width,
                            at: [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])],
                            need: extents.across([d[0] / width, d[1] / width]),
                        }
                    }
                    None => Opening {
                        sides: [String::new(), String::new()],
                        width: 0.0,
                        at: polygon(i).centroid(),
                        need: extents.across([0.0, 1.0]),
                    },
                }
            }
            _ => Opening {
                sides: [String::new(), String::new()],
                width: z_ceiling - z_floor,
                at: [0.5 * (y0 + y1), 0.5 * (z_floor + z_ceiling)],
                need: extents.across([0.0, 1.0]),
            },
        };
        o.sides = [name(a), name(b)];
        o
    };
    // Bottleneck path over the sides: a path's value is the most room of its openings,
    // the chain sought the path of least value (Dijkstra with max for +).
    let sides: Vec<Side> = std::iter::once(Side::Floor)
        .chain(between.iter().map(|&i| Side::Obstacle(i)))
        .chain(std::iter::once(Side::Ceiling))
        .collect();
    let index = ObstacleIndex::new(
        &scenario.obstacles,
        scenario.bounds.world_y,
        scenario.bounds.world_z,
    );
    // An opening wider than the whole vehicle hanging straight in any direction leaves room
    // for every body: no chain through it is the bottleneck.
    let widest_need = extents.table.iter().map(|n| n.hanging).fold(0.0, f64::max);
    let position: std::collections::HashMap<usize, usize> = between
        .iter()
        .enumerate()
        .map(|(k, &i)| (i, k + 1))
        .collect();
    let neighbours = |s: usize| -> Vec<usize> {
        match sides[s] {
            Side::Floor => (1..sides.len()).collect(),
            Side::Ceiling => (0..sides.len() - 1).collect(),
            Side::Obstacle(i) => {
                let (lo, hi) = polygon(i).bounding_box();
                let mut near = Vec::new();
                index.near(lo, hi, widest_need, &mut near);
                let mut out: Vec<usize> = near
                    .iter()
                    .filter_map(|j| position.get(j).copied())
                    .filter(|&k| k != s)
                    .collect();
                out.push(0);
                out.push(sides.len() - 1);
                out
            }
        }
    };
    let n = sides.len();
    let mut value = vec![f64::INFINITY; n];
    let mut previous: Vec<Option<(usize, f64)>> = vec![None; n];
    let mut done = vec![false; n];
    value[0] = f64::NEG_INFINITY;
    loop {
        let next = (0..n)
            .filter(|&s| !done[s] && value[s] < f64::INFINITY)
            .min_by(|&a, &b| value[a].total_cmp(&value[b]));
        let Some(s) = next else { break };
        done[s] = true;
        if s == n - 1 {
            break;
        }
        for t in neighbours(s) {
            if done[t] {
                continue;
            }
            let (a, b) = if t == 0 { (t, s) } else { (s, t) };
            let room = opening(sides[a], sides[b]).room();
            let through = value[s].max(room);
            if through < value[t] {
                value[t] = through;
                previous[t] = Some((s, room));
            }
        }
    }
    // The chain back from the ceiling, and its opening of most room.
    let mut chain = vec![n - 1];
    let mut widest: Option<(usize, usize, f64)> = None;
    let mut at = n - 1;
    while let Some((from, room)) = previous[at] {
        if widest.is_none_or(|(_, _, r)| room > r) {
            widest = Some((from, at, room));
        }
        chain.push(from);
        at = from;
    }
    if at != 0 {
        return None;
    }
    chain.reverse();
    let (a, b, _) = widest?;
    Some(Crossing {
        chain: chain.iter().map(|&s| name(sides[s])).collect(),
        widest: opening(sides[a], sides[b]),
    })
}

/// Why the search found no route, in the world's terms.
pub fn no_route<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    scenario: &Scenario<V, NX, NU>,
) -> String {
    match crossing(scenario) {
        Some(c) if c.blocks() => format!(
            "no route: between start and goal {} leave no opening every body fits through: the most open, {}",
            c.chain.join(", "),
            c.widest.describe()
        ),
        Some(c) => format!(
            "every body fits the openings alone, so a passage may exist that the search's grid ({} m, {} rad) does not resolve (waypoints in [warm_start] can show it); the narrowest crossing between start and goal: {}",
            crate::search::POSITION_STEP,
            crate::search::ANGLE_STEP,
            c.widest.describe()
        ),
        None => "nothing stands between start and goal: the world box may be too tight for the vehicle".to_string(),
    }
}

/// What the solver's last iterate `z` of `nlp` misses, the worst of each kind, in the
/// world's terms (exact geometry at the iterate's knots; the NLP's own rows for the
/// dynamics, the tension and the pitch), and the world's narrowest crossing when it is
/// tight.
pub fn last_iterate<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    scenario: &Scenario<V, NX, NU>,
    nlp: &ObcaNlp<V, NX, NU, NR>,
    z: &[f64],
) -> String {
    use quadload_ipopt::Problem;
    let m = nlp.num_constraints();
    let (mut xl, mut xu, mut gl, mut gu) = (
        vec![0.0; nlp.num_variables()],
        vec![0.0; nlp.num_variables()],
        vec![0.0; m],
        vec![0.0; m],
    );
    nlp.bounds(&mut xl, &mut xu, &mut gl, &mut gu);
    let mut g = vec![0.0; m];
    nlp.constraints(z, &mut g);
    let h = z[crate::nlp::Layout::H];
    let mut worst_dynamics: Option<(f64, usize, usize)> = None;
    let mut worst_tension: Option<(f64, usize, f64)> = None;
    let mut worst_pitch: Option<(f64, usize)> = None;
    for row in 0..m {
        let miss = (gl[row] - g[row]).max(g[row] - gu[row]);
        if miss.is_nan() || miss <= 1e-6 {
            continue;
        }
        match nlp.row_label(row) {
            RowLabel::Dynamics { interval, state } if worst_dynamics.is_none_or(|w| miss > w.0) => {
                worst_dynamics = Some((miss, interval, state));
            }
            RowLabel::Tension { interval } if worst_tension.is_none_or(|w| miss > w.0) => {
                worst_tension = Some((miss, interval, g[row]));
            }
            RowLabel::Pitch { interval } if worst_pitch.is_none_or(|w| miss > w.0) => {
                worst_pitch = Some((miss, interval));
            }
            _ => {}
        }
    }
    let mut parts = Vec::new();
    let world = scenario.world();
    let index = ObstacleIndex::new(
        &scenario.obstacles,
        scenario.bounds.world_y,
        scenario.bounds.world_z,
    );
    let mut deepest: Option<(f64, usize, &'static str, usize)> = None;
    for k in 0..=nlp.layout.n {
        let x = nlp.layout.state::<NX>(z, k);
        for c in world.body_clearances_in(&x, &index).into_iter().flatten() {
            if c.distance < scenario.problem.d_min && deepest.is_none_or(|d| c.distance < d.0) {
                deepest = Some((c.distance, k, c.body.name(), c.obstacle));
            }
        }
    }
    if let Some((distance, k, body, obstacle)) = deepest {
        parts.push(if distance < 0.0 {
            format!(
                "the {body} overlaps \"{}\" by {:.3} m at t = {:.2} s",
                scenario.obstacles[obstacle].name,
                -distance,
                h * k as f64
            )
        } else {
            format!(
                "the {body} is {:.3} m from \"{}\" at t = {:.2} s (d_min = {} m)",
                distance,
                scenario.obstacles[obstacle].name,
                h * k as f64,
                scenario.problem.d_min
            )
        });
    }
    if let Some((miss, k, state)) = worst_dynamics {
        parts.push(format!(
            "its motion breaks the dynamics by {miss:.3} in {} over t = {:.2}..{:.2} s (the thrust limits F_min..F_max = {}..{} N may not reach that motion)",
            V::STATE_NAMES.get(state).copied().unwrap_or("a state"),
            h * k as f64,
            h * (k + 1) as f64,
            scenario.bounds.f_min,
            scenario.bounds.f_max
        ));
    }
    if let Some((_, k, tension)) = worst_tension {
        parts.push(format!(
            "the cable tension would be {tension:.4} N at t = {:.2} s, under T_min",
            h * k as f64
        ));
    }
    if let Some((miss, k)) = worst_pitch {
        parts.push(format!(
            "the pitch would pass phi_Q_max by {miss:.3} rad at t = {:.2} s",
            h * k as f64
        ));
    }
    if parts.is_empty() {
        parts.push("it meets every constraint to 1e-6, but is not optimal".to_string());
    }
    let mut text = format!("at the solver's last iterate {}", parts.join("; "));
    if let Some(c) = crossing(scenario) {
        if c.widest.room() < 0.2 || c.widest.need.hanging > c.widest.width {
            text.push_str(&format!(
                "; the narrowest crossing: {}",
                c.widest.describe()
            ));
        }
    }
    text
}
