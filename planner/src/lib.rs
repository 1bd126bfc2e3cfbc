//! # quadload-planner
//!
//! Plans a minimum-time, collision-free trajectory for a planar vehicle (the quadrotor with
//! a cable-suspended load, or the plain quadrotor as a point or a box) with the
//! optimization-based collision avoidance (OBCA) reformulation, solved by IPOPT.
//!
//! One pipeline for every vehicle: the NLP, the warm start, the search, the verification,
//! the corridor and the output are generic over [`vehicle::PlannedVehicle`] (the physics'
//! `Vehicle` and the planner's facts about it), the scenario file names the vehicle
//! (`vehicle.kind`) and [`scenario::AnyScenario::run`] is the one place that turns it into a
//! type.
//!
//! - [`vehicle`]: what the planner knows of a vehicle, one small file per vehicle;
//! - [`scenario`]: scenario files (TOML) and their validation;
//! - [`geometry`]: convex polygons, H-representations, exact distances (verification);
//! - [`world`]: where the bodies and obstacles are (placed boxes, link, clearance);
//! - [`ipopt`]: the IPOPT wrapper (crate `quadload-ipopt`), re-exported because
//!   [`plan::PlanOptions`] and [`plan::PlanError`] carry its types;
//! - [`nlp`]: the OBCA nonlinear program and its exact derivatives;
//! - [`search`], [`warm`]: the warm starts (grid routes of distinct homotopy classes, then a
//!   trajectory and duals along each);
//! - [`solve`]: one start (the NLP of a scenario, IPOPT, the re-solve with every constraint);
//!   [`worker`]: one start solved in a child process (IPOPT is not known to be re-entrant);
//!   [`plan`]: the pipeline (every start solved and verified, the best accepted plan kept);
//!   [`verify`]: the independent check; [`trajectory`]: the result;
//! - [`corridor`]: the separating lines between bodies and nearby obstacles at the knots of
//!   a plan (the file's reader is `quadload_reference::corridor`);
//! - [`output`]: `reference.csv`, `reference.txt`, `corridor.csv` and `plan.json`;
//! - [`robust`]: margins beyond `d_min` and `T_min`, and the rule that picks them from a
//!   disturbance envelope (depends on nothing else here).
//!
//! Modules import each other in one direction only (`a <- b`: `b` imports `a`):
//! `geometry` <- `vehicle` <- `world` <- `scenario`; `vehicle` <- `nlp` <- `trajectory` <-
//! `warm` <- `search` (which also reads the `scenario`); `scenario`, `trajectory` <- `verify`;
//! all of these <- `solve` <- `worker` <- `plan` <- `output`; `geometry`, `scenario`,
//! `trajectory` <- `corridor` <- `output`. No circle: a worker runs `solve::solve_start`, the
//! pipeline hands starts to workers or solves them itself.

pub mod corridor;
pub mod explain;
pub mod geometry;
pub mod nlp;
pub mod output;
pub mod plan;
pub mod repair;
pub mod robust;
pub mod scenario;
pub mod search;
pub mod solve;
pub mod trajectory;
pub mod vehicle;
pub mod verify;
pub mod warm;
pub mod worker;
pub mod world;
pub mod worlds;

/// The IPOPT wrapper the planner solves with; its types appear in the planner's API.
pub use quadload_ipopt as ipopt;
