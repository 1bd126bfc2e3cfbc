//! # quadload-planner
//!
//! Plans a minimum-time, collision-free trajectory for the quadrotor and its load with the
//! optimization-based collision avoidance (OBCA) reformulation, solved by IPOPT.
//!
//! - [`scenario`]: scenario files (TOML) and their validation;
//! - [`geometry`]: convex polygons, H-representations, exact distances (verification);
//! - [`ipopt`]: a small safe wrapper over `ipopt-sys`;
//! - [`nlp`]: the OBCA nonlinear program and its exact derivatives.

pub mod geometry;
pub mod ipopt;
pub mod nlp;
pub mod output;
pub mod plan;
pub mod scenario;
pub mod search;
pub mod trajectory;
pub mod verify;
pub mod warm;
