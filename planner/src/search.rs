//! Warm-start path: A* over a grid of vehicle configurations `(y_L, z_L, phi_L)` (the vehicle
//! as a rigid shape: quadrotor level, link at angle `phi_L`), keeping both bodies clear of
//! every obstacle and inside the world box. The result is kinematically plausible: it passes
//! gaps the hanging vehicle does not fit by swinging the load, and never cuts through an
//! obstacle.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use quadload_physics::taut::idx;
use quadload_physics::State;

use crate::scenario::Scenario;
use crate::warm::Waypoint;

/// Grid resolution in position (m) and angle (rad).
pub const POSITION_STEP: f64 = 0.1;
pub const ANGLE_STEP: f64 = 0.1;
/// Extra clearance the search keeps beyond `d_min`, so that the optimizer starts inside the
/// feasible region.
pub const SEARCH_MARGIN: f64 = 0.05;
/// Angle range searched beyond the start and goal angles.
const ANGLE_SLACK: f64 = 1.2;

#[derive(Debug, thiserror::Error)]
pub enum SearchError {
    #[error("no collision-free path for the vehicle between start and goal on a {0} grid (try waypoints in [warm_start])")]
    NoPath(String),
}

struct Grid {
    y0: f64,
    z0: f64,
    phi0: f64,
    ny: usize,
    nz: usize,
    nphi: usize,
}

impl Grid {
    fn index(&self, c: [usize; 3]) -> usize {
        (c[0] * self.nz + c[1]) * self.nphi + c[2]
    }
    fn coords(&self, i: usize) -> [usize; 3] {
        [
            i / (self.nz * self.nphi),
            (i / self.nphi) % self.nz,
            i % self.nphi,
        ]
    }
    fn config(&self, c: [usize; 3]) -> [f64; 3] {
        [
            self.y0 + c[0] as f64 * POSITION_STEP,
            self.z0 + c[1] as f64 * POSITION_STEP,
            self.phi0 + c[2] as f64 * ANGLE_STEP,
        ]
    }
    fn nearest(&self, q: [f64; 3]) -> [usize; 3] {
        let cell = |value: f64, origin: f64, step: f64, count: usize| {
            (((value - origin) / step).round().max(0.0) as usize).min(count - 1)
        };
        [
            cell(q[0], self.y0, POSITION_STEP, self.ny),
            cell(q[1], self.z0, POSITION_STEP, self.nz),
            cell(q[2], self.phi0, ANGLE_STEP, self.nphi),
        ]
    }
}

#[derive(PartialEq)]
struct Entry {
    f: f64,
    node: usize,
}
impl Eq for Entry {}
impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        other.f.partial_cmp(&self.f).unwrap_or(Ordering::Equal)
    }
}
impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// The hanging-shape state of configuration `q`.
fn shape_state(q: [f64; 3]) -> State {
    let mut x = State::zeros();
    x[idx::Y_L] = q[0];
    x[idx::Z_L] = q[1];
    x[idx::PHI_L] = q[2];
    x
}

fn free(scenario: &Scenario, q: [f64; 3]) -> bool {
    let x = shape_state(q);
    let margin = scenario.problem.d_min + SEARCH_MARGIN;
    let world = scenario.world();
    let inside = |polygon: &crate::geometry::ConvexPolygon| {
        polygon
            .vertices()
            .iter()
            .all(|vertex| scenario.bounds.world_contains(*vertex))
    };
    inside(&world.quad_polygon(&x))
        && inside(&world.load_polygon(&x))
        && world.clearance(&x).is_none_or(|c| c.distance >= margin)
}

/// Metric of the configuration space: the quadrotor moves `l` per radian of `phi_L`.
fn cost(scenario: &Scenario, a: [f64; 3], b: [f64; 3]) -> f64 {
    let dphi = (b[2] - a[2]) * scenario.params.l;
    ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + dphi * dphi).sqrt()
}

/// Is the straight segment between two configurations collision-free (checked densely)?
fn segment_free(scenario: &Scenario, a: [f64; 3], b: [f64; 3]) -> bool {
    let steps = (cost(scenario, a, b) / (0.25 * POSITION_STEP))
        .ceil()
        .max(1.0) as usize;
    (0..=steps).all(|i| {
        let t = i as f64 / steps as f64;
        free(
            scenario,
            [
                a[0] + t * (b[0] - a[0]),
                a[1] + t * (b[1] - a[1]),
                a[2] + t * (b[2] - a[2]),
            ],
        )
    })
}

/// Waypoints (without the start and goal) from the start configuration to the goal one.
pub fn search(scenario: &Scenario) -> Result<Vec<Waypoint>, SearchError> {
    let (b, s, g) = (&scenario.bounds, &scenario.start, &scenario.goal);
    let (lo, hi) = (
        s[idx::PHI_L].min(g[idx::PHI_L]) - ANGLE_SLACK,
        s[idx::PHI_L].max(g[idx::PHI_L]) + ANGLE_SLACK,
    );
    let (lo, hi) = match b.phi_l_max {
        Some(m) => (lo.max(-m), hi.min(m)),
        None => (lo, hi),
    };
    let grid = Grid {
        y0: b.world_y[0],
        z0: b.world_z[0],
        phi0: lo,
        ny: ((b.world_y[1] - b.world_y[0]) / POSITION_STEP) as usize + 1,
        nz: ((b.world_z[1] - b.world_z[0]) / POSITION_STEP) as usize + 1,
        nphi: ((hi - lo) / ANGLE_STEP).max(0.0) as usize + 1,
    };
    let describe = format!("{}x{}x{}", grid.ny, grid.nz, grid.nphi);
    let q_start = [s[idx::Y_L], s[idx::Z_L], s[idx::PHI_L]];
    let q_goal = [g[idx::Y_L], g[idx::Z_L], g[idx::PHI_L]];
    let start = grid.index(grid.nearest(q_start));
    let goal = grid.index(grid.nearest(q_goal));
    let total = grid.ny * grid.nz * grid.nphi;
    // 0 unknown, 1 free, 2 blocked.
    let mut state = vec![0u8; total];
    let is_free = |i: usize, state: &mut Vec<u8>| {
        if state[i] == 0 {
            state[i] = if free(scenario, grid.config(grid.coords(i))) {
                1
            } else {
                2
            };
        }
        state[i] == 1
    };
    let mut g_cost = vec![f64::INFINITY; total];
    let mut parent = vec![usize::MAX; total];
    let mut heap = BinaryHeap::new();
    g_cost[start] = 0.0;
    let goal_q = grid.config(grid.coords(goal));
    heap.push(Entry {
        f: cost(scenario, grid.config(grid.coords(start)), goal_q),
        node: start,
    });
    let mut found = false;
    while let Some(Entry { f: _, node }) = heap.pop() {
        if node == goal {
            found = true;
            break;
        }
        let c = grid.coords(node);
        let qc = grid.config(c);
        for dy in -1i64..=1 {
            for dz in -1i64..=1 {
                for dp in -1i64..=1 {
                    if dy == 0 && dz == 0 && dp == 0 {
                        continue;
                    }
                    let nc = [c[0] as i64 + dy, c[1] as i64 + dz, c[2] as i64 + dp];
                    if nc[0] < 0 || nc[1] < 0 || nc[2] < 0 {
                        continue;
                    }
                    let nc = [nc[0] as usize, nc[1] as usize, nc[2] as usize];
                    if nc[0] >= grid.ny || nc[1] >= grid.nz || nc[2] >= grid.nphi {
                        continue;
                    }
                    let ni = grid.index(nc);
                    if !is_free(ni, &mut state) {
                        continue;
                    }
                    let qn = grid.config(nc);
                    let tentative = g_cost[node] + cost(scenario, qc, qn);
                    if tentative < g_cost[ni] {
                        g_cost[ni] = tentative;
                        parent[ni] = node;
                        heap.push(Entry {
                            f: tentative + cost(scenario, qn, goal_q),
                            node: ni,
                        });
                    }
                }
            }
        }
    }
    if !found {
        return Err(SearchError::NoPath(describe));
    }
    let mut nodes = vec![goal];
    while let Some(&last) = nodes.last() {
        if last == start {
            break;
        }
        nodes.push(parent[last]);
    }
    nodes.reverse();
    let mut configs: Vec<[f64; 3]> = nodes.iter().map(|&i| grid.config(grid.coords(i))).collect();
    configs[0] = q_start;
    if let Some(last) = configs.last_mut() {
        *last = q_goal;
    }
    // Shortcut: keep a configuration only where the straight segment would collide.
    let mut kept = vec![configs[0]];
    let mut i = 0;
    while i + 1 < configs.len() {
        let mut j = configs.len() - 1;
        while j > i + 1 && !segment_free(scenario, configs[i], configs[j]) {
            j -= 1;
        }
        kept.push(configs[j]);
        i = j;
    }
    Ok(kept[1..kept.len() - 1]
        .iter()
        .map(|q| Waypoint {
            y: q[0],
            z: q[1],
            phi_l: Some(q[2]),
        })
        .collect())
}
