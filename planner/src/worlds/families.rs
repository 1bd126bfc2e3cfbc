//! The families of generated worlds: each draws its obstacles, start and goal from a stream.
//! Coordinates are in metres, the load's position `(y_L, z_L)` for start and goal; walls
//! and slabs reach past the world box (as the shipped scenarios' do), so no route goes
//! around them.

use super::rng::Rng;

/// Floor and ceiling of every generated world box (m).
pub const FLOOR: f64 = -2.5;
pub const CEILING: f64 = 3.0;
/// How far walls and slabs reach past the world box.
const PAST: f64 = 0.5;

/// A family of worlds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Family {
    /// A wall with a window (a gap of random height and place) between start and goal.
    Window,
    /// A low window, flown from the far side (start on the right, goal on the left).
    LowWindowFromBehind,
    /// A ceiling over a low wall: under the one and over the other.
    CeilingOverWall,
    /// One or two walls rising from the floor.
    LowWalls,
    /// Two to four pillars from the floor, from the ceiling, or floating.
    Pillars,
    /// Two offset triangles, one from the floor and one from the ceiling, overlapping in `y`.
    OffsetTriangles,
    /// Two to four steps up (or down) to the goal.
    Staircase,
    /// A corridor between a floor slab and a ceiling slab.
    Corridor,
}

impl Family {
    /// Every family, in the order world indices cycle through them.
    pub const ALL: [Family; 8] = [
        Family::Window,
        Family::LowWindowFromBehind,
        Family::CeilingOverWall,
        Family::LowWalls,
        Family::Pillars,
        Family::OffsetTriangles,
        Family::Staircase,
        Family::Corridor,
    ];

    /// The family's name in file names and reports.
    pub fn name(self) -> &'static str {
        match self {
            Family::Window => "window",
            Family::LowWindowFromBehind => "low_window_from_behind",
            Family::CeilingOverWall => "ceiling_over_wall",
            Family::LowWalls => "low_walls",
            Family::Pillars => "pillars",
            Family::OffsetTriangles => "offset_triangles",
            Family::Staircase => "staircase",
            Family::Corridor => "corridor",
        }
    }
}

/// A named convex obstacle (vertices counter-clockwise).
#[derive(Clone, Debug, PartialEq)]
pub struct DraftObstacle {
    pub name: String,
    pub vertices: Vec<[f64; 2]>,
}

/// A world before it is written: what the scenario file holds beyond the shared defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct Draft {
    pub family: Family,
    /// What the world is, in words, with its drawn sizes.
    pub description: String,
    pub world_y: [f64; 2],
    pub world_z: [f64; 2],
    /// Start and goal load positions `(y_L, z_L)`, at rest, hovering.
    pub start: [f64; 2],
    pub goal: [f64; 2],
    pub obstacles: Vec<DraftObstacle>,
    /// `problem.N`.
    pub n: usize,
}

/// Millimetres: what the files hold.
fn mm(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}

fn rectangle(name: impl Into<String>, y: [f64; 2], z: [f64; 2]) -> DraftObstacle {
    let (y, z) = ([mm(y[0]), mm(y[1])], [mm(z[0]), mm(z[1])]);
    DraftObstacle {
        name: name.into(),
        vertices: vec![[y[0], z[0]], [y[1], z[0]], [y[1], z[1]], [y[0], z[1]]],
    }
}

fn polygon(name: impl Into<String>, vertices: &[[f64; 2]]) -> DraftObstacle {
    DraftObstacle {
        name: name.into(),
        vertices: vertices.iter().map(|v| [mm(v[0]), mm(v[1])]).collect(),
    }
}

/// The load heights the vehicle may start or end at, hanging at rest inside the world box.
fn height(rng: &mut Rng) -> f64 {
    mm(rng.uniform(-1.2, 0.8))
}

/// Draws a world of `family` from `rng`.
pub fn draw(family: Family, rng: &mut Rng) -> Draft {
    let span = mm(rng.uniform(5.0, 7.0));
    let n = rng.integer(40, 70);
    let mut draft = Draft {
        family,
        description: String::new(),
        world_y: [-1.5, mm(span + 1.5)],
        world_z: [FLOOR, CEILING],
        start: [0.0, height(rng)],
        goal: [span, height(rng)],
        obstacles: Vec::new(),
        n,
    };
    let (low, high) = (FLOOR - PAST, CEILING + PAST);
    match family {
        Family::Window | Family::LowWindowFromBehind => {
            let centre = rng.uniform(2.2, span - 2.2);
            let thickness = rng.uniform(0.1, 0.4);
            let (gap, bottom) = if family == Family::Window {
                let gap = rng.uniform(0.8, 1.8);
                (gap, rng.uniform(-2.0, 2.4 - gap))
            } else {
                let gap = rng.uniform(0.8, 1.6);
                (gap, rng.uniform(-2.2, -1.2))
            };
            let y = [centre - 0.5 * thickness, centre + 0.5 * thickness];
            draft.obstacles = vec![
                rectangle("wall below the window", y, [low, bottom]),
                rectangle("wall above the window", y, [bottom + gap, high]),
            ];
            if family == Family::LowWindowFromBehind {
                std::mem::swap(&mut draft.start, &mut draft.goal);
            }
            draft.description = format!(
                "A wall {:.2} m thick at y = {:.2} m with a window {:.2} m high, z in [{:.2}, {:.2}] m{}.",
                thickness,
                centre,
                gap,
                bottom,
                bottom + gap,
                if family == Family::LowWindowFromBehind {
                    ", flown from the far side"
                } else {
                    ""
                }
            );
        }
        Family::CeilingOverWall => {
            let length = rng.uniform(1.2, (span - 3.0).min(3.0));
            let from = rng.uniform(1.5, span - 1.5 - length);
            let width = rng.uniform(0.2, 0.6).min(length - 0.2);
            let middle = rng.uniform(from + 0.5 * width, from + length - 0.5 * width);
            let wall_top = rng.uniform(-1.8, 0.0);
            let passage = rng.uniform(1.3, 2.0);
            draft.obstacles = vec![
                rectangle("ceiling", [from, from + length], [wall_top + passage, high]),
                rectangle(
                    "low wall",
                    [middle - 0.5 * width, middle + 0.5 * width],
                    [low, wall_top],
                ),
            ];
            draft.description = format!(
                "A ceiling at z = {:.2} m over y in [{:.2}, {:.2}] m and below it a wall {:.2} m wide up to z = {:.2} m: a passage {:.2} m high.",
                wall_top + passage,
                from,
                from + length,
                width,
                wall_top,
                passage
            );
        }
        Family::LowWalls => {
            let count = rng.integer(1, 2);
            let mut texts = Vec::new();
            for i in 0..count {
                let slot = (span - 4.0) / count as f64;
                let centre = rng.uniform(2.0 + i as f64 * slot, 2.0 + (i + 1) as f64 * slot);
                let width = rng.uniform(0.2, 1.0);
                let top = rng.uniform(-1.5, 1.0);
                draft.obstacles.push(rectangle(
                    format!("low wall {}", i + 1),
                    [centre - 0.5 * width, centre + 0.5 * width],
                    [low, top],
                ));
                texts.push(format!(
                    "{width:.2} m wide at y = {centre:.2} m up to z = {top:.2} m"
                ));
            }
            draft.description = format!("Walls from the floor: {}.", texts.join("; "));
        }
        Family::Pillars => {
            let count = rng.integer(2, 4);
            let slot = (span - 3.6) / count as f64;
            let mut texts = Vec::new();
            for i in 0..count {
                let centre = 1.8 + (i as f64 + rng.uniform(0.25, 0.75)) * slot;
                let width = rng.uniform(0.2, 0.5);
                let y = [centre - 0.5 * width, centre + 0.5 * width];
                let (kind, z) = match rng.integer(0, 2) {
                    0 => ("from the floor", [low, rng.uniform(-1.5, 0.5)]),
                    1 => ("from the ceiling", [rng.uniform(0.6, 2.0), high]),
                    _ => {
                        let middle = rng.uniform(-1.0, 1.5);
                        let half = 0.5 * rng.uniform(0.3, 0.8);
                        ("floating", [middle - half, middle + half])
                    }
                };
                draft
                    .obstacles
                    .push(rectangle(format!("pillar {} ({kind})", i + 1), y, z));
                texts.push(format!(
                    "{kind} at y = {centre:.2} m, z in [{:.2}, {:.2}] m",
                    z[0].max(FLOOR),
                    z[1].min(CEILING)
                ));
            }
            draft.description = format!("Pillars: {}.", texts.join("; "));
        }
        Family::OffsetTriangles => {
            let lower_left = rng.uniform(0.8, 1.3);
            let lower_right = rng.uniform(0.8, 1.3);
            let upper_half = rng.uniform(0.8, 1.3);
            let gap_y = rng.uniform(0.9, 1.5);
            let lower_y = rng.uniform(0.7 + lower_left, span - 0.7 - upper_half - gap_y);
            let upper_y = lower_y + gap_y;
            let lower_z = rng.uniform(0.2, 1.2);
            let upper_z = lower_z - rng.uniform(0.6, 1.2);
            draft.obstacles = vec![
                polygon(
                    "triangle rising from the floor",
                    &[
                        [lower_y - lower_left, FLOOR - 0.1],
                        [lower_y + lower_right, FLOOR - 0.1],
                        [lower_y, lower_z],
                    ],
                ),
                polygon(
                    "triangle hanging from the ceiling",
                    &[
                        [upper_y - upper_half, CEILING + 0.6],
                        [upper_y, upper_z],
                        [upper_y + upper_half, CEILING + 0.6],
                    ],
                ),
            ];
            draft.description = format!(
                "A triangle from the floor with its apex at ({lower_y:.2}, {lower_z:.2}) and one from the ceiling with its apex at ({upper_y:.2}, {upper_z:.2}): an S-shaped corridor between their faces."
            );
        }
        Family::Staircase => {
            let steps = rng.integer(2, 4);
            let rise = rng.uniform(0.35, 0.6);
            let first = rng.uniform(1.2, 2.0);
            let tread = (span - 0.8 - first) / steps as f64;
            for i in 0..steps {
                let from = first + i as f64 * tread;
                let to = if i + 1 == steps {
                    draft.world_y[1] + PAST
                } else {
                    from + tread
                };
                draft.obstacles.push(rectangle(
                    format!("step {}", i + 1),
                    [from, to],
                    [low, FLOOR + (i + 1) as f64 * rise],
                ));
            }
            let top = FLOOR + steps as f64 * rise;
            draft.goal[1] = mm(rng.uniform(top + 0.3, 1.0));
            let down = rng.chance(0.5);
            if down {
                // The same stairs mirrored: from the top down to the left.
                // (y -> span - y keeps the world box.)
                for obstacle in &mut draft.obstacles {
                    for v in &mut obstacle.vertices {
                        v[0] = mm(span - v[0]);
                    }
                    obstacle.vertices.reverse();
                }
                let (start, goal) = (draft.start, draft.goal);
                draft.start = [mm(span - goal[0]), goal[1]];
                draft.goal = [mm(span - start[0]), start[1]];
            }
            draft.description = format!(
                "A staircase of {steps} steps, {rise:.2} m high, {tread:.2} m deep, {} to the top at z = {top:.2} m.",
                if down { "flown down from" } else { "up" }
            );
        }
        Family::Corridor => {
            let length = rng.uniform(1.5, (span - 3.0).min(3.5));
            let from = rng.uniform(1.5, span - 1.5 - length);
            let floor_top = rng.uniform(-2.0, 0.0);
            let clear = rng.uniform(1.35, 2.0);
            let y = [from, from + length];
            draft.obstacles = vec![
                rectangle("corridor floor", y, [low, floor_top]),
                rectangle("corridor ceiling", y, [floor_top + clear, high]),
            ];
            draft.description = format!(
                "A corridor {length:.2} m long, y in [{from:.2}, {:.2}] m, between a floor at z = {floor_top:.2} m and a ceiling {clear:.2} m above it.",
                from + length
            );
        }
    }
    draft
}

/// A user's map of `count` small obstacles (squares 0.1 to 0.3 m, turned at random) over a
/// world box of 60 m by 25 m: a few of them (one in a hundred, at least ten) around the
/// 8 m flight from start to goal, the rest elsewhere, far from any route between them.
pub fn draw_scattered(count: usize, rng: &mut Rng) -> Draft {
    let mut draft = Draft {
        family: Family::Pillars,
        description: String::new(),
        world_y: [-20.0, 40.0],
        world_z: [-10.0, 15.0],
        start: [0.0, mm(rng.uniform(-0.5, 0.5))],
        goal: [8.0, mm(rng.uniform(0.0, 1.0))],
        obstacles: Vec::with_capacity(count),
        n: 50,
    };
    let near = (count / 100).max(10).min(count);
    let keep_clear = |p: [f64; 2], centre: [f64; 2]| {
        // The hanging vehicle at rest spans the load box to the quadrotor box above it.
        let dy = (p[0] - centre[0]).abs();
        let dz = p[1] - centre[1];
        !(dy < 1.0 && dz > -0.8 && dz < 1.8)
    };
    while draft.obstacles.len() < count {
        let i = draft.obstacles.len();
        let centre = if i < near {
            [rng.uniform(1.5, 6.5), rng.uniform(-2.5, 3.5)]
        } else {
            let p = [rng.uniform(-19.5, 39.5), rng.uniform(-9.5, 14.5)];
            if p[0] > -3.0 && p[0] < 11.0 && p[1] > -5.0 && p[1] < 6.0 {
                continue;
            }
            p
        };
        if !(keep_clear(centre, draft.start) && keep_clear(centre, draft.goal)) {
            continue;
        }
        let half = 0.5 * rng.uniform(0.1, 0.3);
        let turn = rng.uniform(0.0, std::f64::consts::FRAC_PI_2);
        let (s, c) = turn.sin_cos();
        let corners: Vec<[f64; 2]> = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]
            .iter()
            .map(|v| {
                [
                    centre[0] + half * (c * v[0] - s * v[1]),
                    centre[1] + half * (s * v[0] + c * v[1]),
                ]
            })
            .collect();
        draft
            .obstacles
            .push(polygon(format!("obstacle {}", i + 1), &corners));
    }
    draft.description = format!(
        "A map of {count} small obstacles over 60 m by 25 m, {near} of them around the flight from start to goal."
    );
    draft
}
