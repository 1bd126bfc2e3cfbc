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

use crate::geometry::{closest_points, ConvexPolygon, Point};
use crate::scenario::Scenario;
use crate::vehicle::PlannedVehicle;
use crate::world::ObstacleIndex;

mod extents;
mod iterate;

use extents::Extents;
pub use extents::{BodyNeed, Need};
pub use iterate::last_iterate;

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
            "every body fits the openings alone, so a passage may exist that the search's grids ({} m, {} rad, and {} times finer) do not resolve (waypoints in [warm_start] can show it); the narrowest crossing between start and goal: {}",
            crate::search::POSITION_STEP,
            crate::search::ANGLE_STEP,
            crate::search::FINER_GRID,
            c.widest.describe()
        ),
        None => "nothing stands between start and goal: the world box may be too tight for the vehicle".to_string(),
    }
}
