//! # quadload-control
//!
//! The tracking controllers of the paper (section IV), without any FMI: the controller FMUs
//! in `fmu-controller/` map their variables onto these types.
//!
//! - [`reference`]: reading and checking `reference.csv`, and the reference at any time
//!   (inputs held between knots as the planner held them, states from the planner's own RK4
//!   step from the last knot; after the last row the final state with hover input);
//! - [`linearize`]: exact discretization of the Jacobians of `quadload-physics` along the
//!   reference, sampled at the controller's period;
//! - [`lqr`]: the discrete Riccati equation (doubling algorithm), per-point infinite-horizon
//!   gains (paper eqs. 7-9) and the finite-horizon time-varying LQR;
//! - [`mpc`]: the MPC of paper eq. 10 as a condensed QP solved by Clarabel, reusing the
//!   solver's symbolic factorization between samples;
//! - [`schedule`]: the reference, models and gains precomputed at every controller sample.

pub mod linearize;
pub mod lqr;
pub mod mpc;
pub mod reference;
pub mod schedule;

pub use schedule::{Schedule, TrackerSettings};
