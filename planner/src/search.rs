//! Warm-start path: A* over a grid of vehicle configurations `(y, z, swing)`
//! ([`crate::vehicle::search_state`]; for the load vehicle `(y_L, z_L, phi_L)`, the vehicle
//! as a rigid shape: quadrotor level, link at angle `phi_L`; for the plain quadrotor its
//! position, level, on a single angle cell), keeping every body clear of every obstacle and
//! inside the world box. The result is kinematically plausible: it passes gaps the hanging
//! vehicle does not fit by swinging the load, and never cuts through an obstacle.
//!
//! [`routes`] returns several such paths from distinct homotopy classes: after each path, the
//! cells near it cost [`PENALTY`] times as much and A* runs again; a path whose
//! [`Route::signature`] (which side of each obstacle each body passes, and which body passes
//! first: the load swinging forward or back) was seen before is dropped.

use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::time::Instant;

use crate::scenario::Scenario;
use crate::vehicle::{search_configuration, PlannedVehicle};
use crate::warm::Waypoint;

/// Grid resolution in position (m) and angle (rad).
pub const POSITION_STEP: f64 = 0.1;
pub const ANGLE_STEP: f64 = 0.1;
/// Extra clearance the search keeps beyond `d_min`, so that the optimizer starts inside the
/// feasible region.
pub const SEARCH_MARGIN: f64 = 0.05;
/// Angle range searched beyond the start and goal angles.
const ANGLE_SLACK: f64 = 1.2;
/// Cost factor of the cells near an earlier route, when searching for the next one.
pub const PENALTY: f64 = 4.0;
/// Radius (m, in the configuration metric of the search) of the penalized corridor around an
/// earlier route.
pub const CORRIDOR: f64 = 0.4;
/// A* runs per requested route at most (the others found an already seen class).
const ATTEMPTS_PER_ROUTE: usize = 3;
/// The search stops after this many runs in a row found only known classes.
const REPEATS: usize = 1;

/// The most cells of the search grid: each costs 17 bytes while A* runs (its state, cost
/// and parent), so 2e7 cells are 340 MB. The shipped scenarios need at most about a million;
/// a world box of kilometres would ask for tens of gigabytes.
pub const MAX_GRID_CELLS: usize = 20_000_000;

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SearchError {
    #[error("no collision-free path for the vehicle between start and goal on a {0} grid (try waypoints in [warm_start])")]
    NoPath(String),
    #[error("bounds.world (y in {world_y:?}, z in {world_z:?}) makes a search grid of {cells:e} cells at {POSITION_STEP} m, more than {MAX_GRID_CELLS} (expected a smaller world box, or waypoints in [warm_start])")]
    GridTooLarge {
        world_y: [f64; 2],
        world_z: [f64; 2],
        cells: f64,
    },
}

struct Grid {
    y0: f64,
    z0: f64,
    phi0: f64,
    ny: usize,
    nz: usize,
    nphi: usize,
    /// Cell sizes in position (m) and angle (rad): [`POSITION_STEP`] and [`ANGLE_STEP`]
    /// divided by the refinement.
    step: f64,
    angle_step: f64,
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
            self.y0 + c[0] as f64 * self.step,
            self.z0 + c[1] as f64 * self.step,
            self.phi0 + c[2] as f64 * self.angle_step,
        ]
    }
    fn nearest(&self, q: [f64; 3]) -> [usize; 3] {
        let cell = |value: f64, origin: f64, step: f64, count: usize| {
            (((value - origin) / step).round().max(0.0) as usize).min(count - 1)
        };
        [
            cell(q[0], self.y0, self.step, self.ny),
            cell(q[1], self.z0, self.step, self.nz),
            cell(q[2], self.phi0, self.angle_step, self.nphi),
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

/// The scenario of the search, with its vehicle's const parameters.
type Sc<V, const NX: usize, const NU: usize> = Scenario<V, NX, NU>;

mod clearing;
mod signature;

use clearing::Clearing;
use signature::dense;
pub use signature::signature;

/// Metric of the configuration space: the swinging part's far end moves
/// [`PlannedVehicle::swing_arm`] per radian of the swing (the quadrotor `l` per radian of
/// `phi_L`).
fn cost<V: PlannedVehicle<NX, NU, NR>, const NX: usize, const NU: usize, const NR: usize>(
    scenario: &Sc<V, NX, NU>,
    a: [f64; 3],
    b: [f64; 3],
) -> f64 {
    let dphi = (b[2] - a[2]) * scenario.params.swing_arm();
    ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + dphi * dphi).sqrt()
}

/// The swing angles the search explores: [`ANGLE_SLACK`] beyond the start's and the goal's,
/// within `bounds.phi_L_max`; `(0, 0)` for a vehicle without a swing.
pub fn swing_range<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    scenario: &Sc<V, NX, NU>,
) -> (f64, f64) {
    let q_start = search_configuration::<V, NX, NU, NR>(&scenario.start);
    let q_goal = search_configuration::<V, NX, NU, NR>(&scenario.goal);
    match V::SWING {
        Some(_) => {
            let (lo, hi) = (
                q_start[2].min(q_goal[2]) - ANGLE_SLACK,
                q_start[2].max(q_goal[2]) + ANGLE_SLACK,
            );
            match scenario.bounds.phi_l_max {
                Some(m) => (lo.max(-m), hi.min(m)),
                None => (lo, hi),
            }
        }
        None => (0.0, 0.0),
    }
}

/// One warm-start route: waypoints, its length and its homotopy class.
#[derive(Clone, Debug, PartialEq)]
pub struct Route {
    /// Waypoints without the start and the goal, each with its cable angle.
    pub waypoints: Vec<Waypoint>,
    /// Length of the path in the configuration metric (m; the quadrotor moves `l` per radian
    /// of `phi_L`), start and goal included.
    pub length: f64,
    /// The homotopy class: the crossings, in path order, of each of the vehicle's
    /// [`PlannedVehicle::route_points`] (`L` load, `Q` quadrotor) with the vertical ray up from the top vertex of each obstacle (0-based
    /// index), `+` in the `+y` direction and `-` against it; e.g. `"L0+ Q0+"` for the load
    /// passing over obstacle 0 before the quadrotor. Empty when no ray is crossed.
    pub signature: String,
}

/// Waypoints (without the start and goal) from the start configuration to the goal one: the
/// first of [`routes`].
pub fn search<V: PlannedVehicle<NX, NU, NR>, const NX: usize, const NU: usize, const NR: usize>(
    scenario: &Sc<V, NX, NU>,
) -> Result<Vec<Waypoint>, SearchError> {
    let mut found = routes(scenario, 1)?;
    Ok(found.swap_remove(0).waypoints)
}

/// Up to `count` (at least one) paths from the start configuration to the goal one, from
/// distinct homotopy classes, the first the shortest on the grid.
pub fn routes<V: PlannedVehicle<NX, NU, NR>, const NX: usize, const NU: usize, const NR: usize>(
    scenario: &Sc<V, NX, NU>,
    count: usize,
) -> Result<Vec<Route>, SearchError> {
    routes_besides(scenario, count, &[])
}

/// As [`routes`], but besides the `known` paths (configurations, start and goal included):
/// their classes are not returned again and the search starts away from them.
pub fn routes_besides<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    scenario: &Sc<V, NX, NU>,
    count: usize,
    known: &[Vec<[f64; 3]>],
) -> Result<Vec<Route>, SearchError> {
    routes_with(scenario, count, known, &mut |_| true)
}

/// As [`routes_besides`], calling `on_route` with each route as soon as it is found (so that
/// it can be solved while the search goes on); the search ends when `on_route` returns
/// `false` (a planning budget spent: a route found later could not be solved).
pub fn routes_with<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    scenario: &Sc<V, NX, NU>,
    count: usize,
    known: &[Vec<[f64; 3]>],
    on_route: &mut dyn FnMut(&Route) -> bool,
) -> Result<Vec<Route>, SearchError> {
    routes_refined(scenario, count, known, 1, None, on_route)
}

/// Refinement of the search grid tried when the grid of [`POSITION_STEP`] and [`ANGLE_STEP`]
/// finds no route though every body fits the openings alone (the caller's decision,
/// [`crate::plan::starts`]): cells of half the size, eight times as many.
pub const FINER_GRID: usize = 2;

/// As [`routes_with`], on a grid `refine` times finer in each coordinate (at least 1); past
/// `deadline` every A* run gives up (a finer grid of a world with no passage is eight times
/// the cells to exhaust, seconds on a loaded machine).
pub fn routes_refined<
    V: PlannedVehicle<NX, NU, NR>,
    const NX: usize,
    const NU: usize,
    const NR: usize,
>(
    scenario: &Sc<V, NX, NU>,
    count: usize,
    known: &[Vec<[f64; 3]>],
    refine: usize,
    deadline: Option<Instant>,
    on_route: &mut dyn FnMut(&Route) -> bool,
) -> Result<Vec<Route>, SearchError> {
    let refine = refine.max(1);
    let mut searcher = Searcher::new(scenario, SEARCH_MARGIN, refine)?;
    searcher.deadline = deadline;
    // A world the margin closes may still be open at d_min itself. Nothing is penalized yet,
    // so the path of this first run is the first attempt's (kept: A* is most of the time to
    // the first route, which a worker waits for).
    let mut first = None;
    if known.is_empty() {
        first = searcher.astar(&[], None);
        if first.is_none() {
            searcher = Searcher::new(scenario, 0.0, refine)?;
            searcher.deadline = deadline;
        }
    }
    let mut penalized = vec![false; searcher.total];
    let mut seen: Vec<String> = Vec::new();
    for path in known {
        searcher.mark(path, &mut penalized);
        seen.push(signature(scenario, path));
    }
    let mut found: Vec<Route> = Vec::new();
    let attempts = count.max(1) * ATTEMPTS_PER_ROUTE;
    let mut repeated = 0;
    for attempt in 0..attempts {
        let path = match first.take() {
            Some(nodes) => Some(nodes),
            None => searcher.astar(&penalized, None),
        };
        let Some(nodes) = path else {
            if attempt == 0 && known.is_empty() {
                return Err(SearchError::NoPath(searcher.describe()));
            }
            break;
        };
        let configs = searcher.shortcut(&nodes);
        let class = signature(scenario, &configs);
        let is_new = !seen.contains(&class);
        // The shortest path within the corridor of this one (same class, no detours the
        // penalties forced).
        let configs = if attempt > 0 || !known.is_empty() {
            let mut tube = vec![false; searcher.total];
            searcher.mark(&configs, &mut tube);
            match searcher.astar(&[], Some(&tube)) {
                Some(nodes) => {
                    let straight = searcher.shortcut(&nodes);
                    if signature(scenario, &straight) == class {
                        straight
                    } else {
                        configs
                    }
                }
                None => configs,
            }
        } else {
            configs
        };
        searcher.mark(&configs, &mut penalized);
        if is_new {
            repeated = 0;
            seen.push(class);
            let route = searcher.route(&configs);
            let go_on = on_route(&route);
            found.push(route);
            if found.len() >= count.max(1) || !go_on {
                break;
            }
        } else {
            repeated += 1;
            if repeated >= REPEATS {
                break;
            }
        }
    }
    Ok(found)
}

struct Searcher<'a, V, const NX: usize, const NU: usize, const NR: usize> {
    scenario: &'a Sc<V, NX, NU>,
    clearing: Clearing<'a, V, NX, NU, NR>,
    near: Vec<usize>,
    grid: Grid,
    total: usize,
    start: usize,
    goal: usize,
    q_start: [f64; 3],
    q_goal: [f64; 3],
    /// 0 unknown, 1 free, 2 blocked (shared by every A* run).
    state: Vec<u8>,
    /// A* gives up past this instant.
    deadline: Option<Instant>,
}

impl<'a, V: PlannedVehicle<NX, NU, NR>, const NX: usize, const NU: usize, const NR: usize>
    Searcher<'a, V, NX, NU, NR>
{
    /// The search of `scenario`, keeping `d_min + margin` from the obstacles.
    fn new(scenario: &'a Sc<V, NX, NU>, margin: f64, refine: usize) -> Result<Self, SearchError> {
        let b = &scenario.bounds;
        let (step, angle_step) = (POSITION_STEP / refine as f64, ANGLE_STEP / refine as f64);
        let q_start = search_configuration::<V, NX, NU, NR>(&scenario.start);
        let q_goal = search_configuration::<V, NX, NU, NR>(&scenario.goal);
        let (lo, hi) = swing_range(scenario);
        // Counted in f64 first: a world box of 1e308 m overflows any integer count.
        let cells = ((b.world_y[1] - b.world_y[0]) / step + 1.0)
            * ((b.world_z[1] - b.world_z[0]) / step + 1.0)
            * (((hi - lo) / angle_step).max(0.0) + 1.0);
        if cells.is_nan() || cells > MAX_GRID_CELLS as f64 {
            return Err(SearchError::GridTooLarge {
                world_y: b.world_y,
                world_z: b.world_z,
                cells,
            });
        }
        let grid = Grid {
            y0: b.world_y[0],
            z0: b.world_z[0],
            phi0: lo,
            ny: ((b.world_y[1] - b.world_y[0]) / step) as usize + 1,
            nz: ((b.world_z[1] - b.world_z[0]) / step) as usize + 1,
            nphi: ((hi - lo) / angle_step).max(0.0) as usize + 1,
            step,
            angle_step,
        };
        let start = grid.index(grid.nearest(q_start));
        let goal = grid.index(grid.nearest(q_goal));
        let total = grid.ny * grid.nz * grid.nphi;
        Ok(Self {
            scenario,
            clearing: Clearing::new(scenario, margin),
            near: Vec::new(),
            grid,
            total,
            start,
            goal,
            q_start,
            q_goal,
            state: vec![0u8; total],
            deadline: None,
        })
    }

    fn describe(&self) -> String {
        format!("{}x{}x{}", self.grid.ny, self.grid.nz, self.grid.nphi)
    }

    fn is_free(&mut self, i: usize) -> bool {
        if self.state[i] == 0 {
            let q = self.grid.config(self.grid.coords(i));
            self.state[i] = if self.clearing.free(q, &mut self.near) {
                1
            } else {
                2
            };
        }
        self.state[i] == 1
    }

    /// A* from the start cell to the goal cell; steps into a penalized cell cost
    /// [`PENALTY`] times their length (`penalized` empty: none is); with `within`, only
    /// through the cells it marks (and the start and goal cells).
    fn astar(&mut self, penalized: &[bool], within: Option<&[bool]>) -> Option<Vec<usize>> {
        let scenario = self.scenario;
        let (start, goal) = (self.start, self.goal);
        let mut g_cost = vec![f64::INFINITY; self.total];
        let mut parent = vec![usize::MAX; self.total];
        let mut heap = BinaryHeap::new();
        g_cost[start] = 0.0;
        let goal_q = self.grid.config(self.grid.coords(goal));
        heap.push(Entry {
            f: cost(scenario, self.grid.config(self.grid.coords(start)), goal_q),
            node: start,
        });
        let mut found = false;
        let mut expanded = 0usize;
        while let Some(Entry { f: _, node }) = heap.pop() {
            if node == goal {
                found = true;
                break;
            }
            expanded += 1;
            if expanded.is_multiple_of(4096) && self.deadline.is_some_and(|d| Instant::now() >= d) {
                return None;
            }
            let c = self.grid.coords(node);
            let qc = self.grid.config(c);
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
                        if nc[0] >= self.grid.ny || nc[1] >= self.grid.nz || nc[2] >= self.grid.nphi
                        {
                            continue;
                        }
                        let ni = self.grid.index(nc);
                        if within.is_some_and(|w| !w[ni] && ni != goal) || !self.is_free(ni) {
                            continue;
                        }
                        let qn = self.grid.config(nc);
                        let factor = if penalized.get(ni).copied().unwrap_or(false) {
                            PENALTY
                        } else {
                            1.0
                        };
                        let tentative = g_cost[node] + factor * cost(scenario, qc, qn);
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
            return None;
        }
        let mut nodes = vec![goal];
        while let Some(&last) = nodes.last() {
            if last == start {
                break;
            }
            nodes.push(parent[last]);
        }
        nodes.reverse();
        Some(nodes)
    }

    /// The configurations of a grid path, start and goal exact, with a configuration kept
    /// only where the straight segment past it would collide.
    fn shortcut(&self, nodes: &[usize]) -> Vec<[f64; 3]> {
        let mut configs: Vec<[f64; 3]> = nodes
            .iter()
            .map(|&i| self.grid.config(self.grid.coords(i)))
            .collect();
        configs[0] = self.q_start;
        if let Some(last) = configs.last_mut() {
            *last = self.q_goal;
        }
        if configs.len() == 1 {
            configs.push(self.q_goal);
        }
        let mut kept = vec![configs[0]];
        let mut i = 0;
        while i + 1 < configs.len() {
            let mut j = configs.len() - 1;
            while j > i + 1 && !self.clearing.segment_free(configs[i], configs[j]) {
                j -= 1;
            }
            kept.push(configs[j]);
            i = j;
        }
        kept
    }

    /// Marks every cell within [`CORRIDOR`] of the polyline through `configs`.
    fn mark(&self, configs: &[[f64; 3]], penalized: &mut [bool]) {
        let l = self.scenario.params.swing_arm().max(1e-9);
        let reach = [
            (CORRIDOR / self.grid.step).ceil() as i64,
            (CORRIDOR / self.grid.step).ceil() as i64,
            (CORRIDOR / (l * self.grid.angle_step)).ceil() as i64,
        ];
        let size = [self.grid.ny, self.grid.nz, self.grid.nphi];
        for q in dense(self.scenario, configs, 0.5 * self.grid.step) {
            let c = self.grid.nearest(q);
            let range = |axis: usize| {
                let lo = (c[axis] as i64 - reach[axis]).max(0) as usize;
                let hi = ((c[axis] as i64 + reach[axis]) as usize).min(size[axis] - 1);
                lo..=hi
            };
            for iy in range(0) {
                for iz in range(1) {
                    for ip in range(2) {
                        let cell = [iy, iz, ip];
                        if cost(self.scenario, q, self.grid.config(cell)) <= CORRIDOR {
                            penalized[self.grid.index(cell)] = true;
                        }
                    }
                }
            }
        }
    }

    fn route(&self, configs: &[[f64; 3]]) -> Route {
        let length = configs
            .windows(2)
            .map(|w| cost(self.scenario, w[0], w[1]))
            .sum();
        Route {
            waypoints: configs[1..configs.len() - 1]
                .iter()
                .map(|q| Waypoint {
                    y: q[0],
                    z: q[1],
                    phi_l: Some(q[2]),
                })
                .collect(),
            length,
            signature: signature(self.scenario, configs),
        }
    }
}
