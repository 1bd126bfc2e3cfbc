//! Seeded worlds for the quadrotor with a load, written as scenario files: the planner's
//! test bed beyond the shipped scenarios, and a user's first worlds (`quadload worlds --seed S
//! --count K --out DIR`).
//!
//! World `i` of seed `S` is drawn from its own stream ([`Rng::for_world`]), so it does not
//! depend on how many worlds are drawn; its family is `Family::ALL[i % 8]`, so any eight
//! consecutive worlds hold every family once. The families ([`Family`]): a wall with a window
//! of random height, width and place; a low window flown from the far side; a ceiling over a
//! low wall; one or two low walls; two to four pillars (from the floor, the ceiling, or
//! floating); offset triangles; a staircase up or down; a corridor between two slabs. Start
//! and goal are at rest, hovering, at random load heights in `[-1.2, 0.8]` m (a staircase's
//! goal above its top step), 5 to 7 m apart; `N` is random in `[40, 70]`. Everything else is
//! the shipped scenarios' (the default vehicle, `F_max` 5.7 N, `phi_Q_max` 1.2 rad,
//! `dphi_Q_max` 10 rad/s, `d_min` 0.05 m, the window's cost and step bounds; no waypoints:
//! the planner's search finds the routes).
//!
//! What must hold: every world written is a valid scenario (it is read back through the
//! scenario reader; a draw it refuses, e.g. an obstacle within `d_min` of the start, is drawn
//! again from the next attempt's stream), and the same seed and index give the same file on
//! every machine. Nothing promises that a world has a plan: some draws are impassable (a
//! window too low for the swung vehicle), and the planner must then refuse them and say why.

pub mod campaign;
mod families;
mod rng;

use std::fmt::Write;

pub use families::{draw, draw_scattered, Draft, DraftObstacle, Family, CEILING, FLOOR};
pub use rng::Rng;

use crate::scenario::AnyScenario;

/// Draws per world before giving up (a draw the scenario reader refuses is drawn again).
pub const ATTEMPTS: u64 = 64;

/// One generated world.
#[derive(Clone, Debug, PartialEq)]
pub struct GeneratedWorld {
    pub seed: u64,
    pub index: usize,
    pub family: Family,
    /// `world-<seed>-<index>-<family>`: the scenario's `name` and its file's stem.
    pub name: String,
    /// The scenario file's text.
    pub text: String,
}

#[derive(Debug, thiserror::Error)]
pub enum WorldsError {
    #[error("world {index} of seed {seed} ({family}): no draw in {ATTEMPTS} attempts was a valid scenario; the last: {last}")]
    NoValidDraw {
        seed: u64,
        index: usize,
        family: &'static str,
        last: String,
    },
}

/// World `index` of `seed`.
pub fn world(seed: u64, index: usize) -> Result<GeneratedWorld, WorldsError> {
    let family = Family::ALL[index % Family::ALL.len()];
    let name = format!("world-{seed}-{index}-{}", family.name());
    let mut last = String::new();
    for attempt in 0..ATTEMPTS {
        let mut rng = Rng::for_world(seed, index as u64, attempt);
        let draft = draw(family, &mut rng);
        let origin = format!(
            "`quadload worlds --seed {seed}` (world {index}, family {})",
            draft.family.name()
        );
        let text = scenario_text(&draft, &name, &origin);
        match AnyScenario::from_str(&text, &name) {
            Ok(_) => {
                return Ok(GeneratedWorld {
                    seed,
                    index,
                    family,
                    name,
                    text,
                })
            }
            Err(e) => last = e.to_string(),
        }
    }
    Err(WorldsError::NoValidDraw {
        seed,
        index,
        family: family.name(),
        last,
    })
}

/// A user's map of `obstacles` small obstacles ([`draw_scattered`]), most far from any
/// route: the planner's test of scale (obstacles no route can reach must not cost the NLP).
pub fn scattered_map(seed: u64, obstacles: usize) -> Result<GeneratedWorld, WorldsError> {
    let name = format!("map-{seed}-{obstacles}");
    let mut last = String::new();
    for attempt in 0..ATTEMPTS {
        let mut rng = Rng::for_world(seed, u64::MAX, attempt);
        let draft = draw_scattered(obstacles, &mut rng);
        let origin = format!("`quadload_planner::worlds::scattered_map({seed}, {obstacles})`");
        let text = scenario_text(&draft, &name, &origin);
        match AnyScenario::from_str(&text, &name) {
            Ok(_) => {
                return Ok(GeneratedWorld {
                    seed,
                    index: 0,
                    family: draft.family,
                    name,
                    text,
                })
            }
            Err(e) => last = e.to_string(),
        }
    }
    Err(WorldsError::NoValidDraw {
        seed,
        index: 0,
        family: "map",
        last,
    })
}

/// Worlds `0..count` of `seed`.
pub fn worlds(seed: u64, count: usize) -> Result<Vec<GeneratedWorld>, WorldsError> {
    (0..count).map(|index| world(seed, index)).collect()
}

fn point(p: [f64; 2]) -> String {
    format!("[{}, {}]", p[0], p[1])
}

/// The scenario file of a draft (format: `scenarios/README.md`); `origin`: what draws it
/// again, for the description.
pub fn scenario_text(draft: &Draft, name: &str, origin: &str) -> String {
    let mut text = String::new();
    // Writing to a String cannot fail.
    let _ = writeln!(text, "name = \"{name}\"");
    let _ = writeln!(
        text,
        "description = \"\"\"\n{}\nGenerated by {origin}.\"\"\"\n",
        draft.description
    );
    text.push_str(
        "[vehicle]\nm_Q = 0.5\nm_L = 0.08\nl = 1.0\nJ_Q = 2.32e-3\nl_Q = 0.2\ng = 9.81\nlink = \"cable\"\n\n\
         [bodies.quadrotor]\nwidth = 0.5\nheight = 0.12\n\n[bodies.load]\nwidth = 0.2\nheight = 0.2\n\n",
    );
    for obstacle in &draft.obstacles {
        let vertices: Vec<String> = obstacle.vertices.iter().map(|v| point(*v)).collect();
        let _ = writeln!(
            text,
            "[[obstacles]]\nname = \"{}\"\nvertices = [{}]\n",
            obstacle.name,
            vertices.join(", ")
        );
    }
    let _ = writeln!(
        text,
        "[start]\ny_L = {}\nz_L = {}\n\n[goal]\ny_L = {}\nz_L = {}\n",
        draft.start[0], draft.start[1], draft.goal[0], draft.goal[1]
    );
    let _ = writeln!(
        text,
        "[bounds]\nF_min = 0.0\nF_max = 5.7\nphi_Q_max = 1.2\ndphi_Q_max = 10.0\nworld = {{ y = {}, z = {} }}\n",
        point(draft.world_y),
        point(draft.world_z)
    );
    let _ = writeln!(
        text,
        "[problem]\nN = {}\nq1 = 1.0\nq2 = 0.1\nR = 0.01\nd_min = 0.05\nh_min = 0.005\nh_max = 0.2",
        draft.n
    );
    text
}
