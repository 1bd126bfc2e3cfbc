//! # quadload-control
//!
//! The tracking controllers of the paper (section IV), without any FMI: the controller FMUs
//! in `fmu-controller/` map their variables onto these types.
//!
//! The reference they track is `quadload-reference`'s [`Reference`] (the planner's table).
//!
//! - [`linearize`]: exact discretization of any vehicle's Jacobians
//!   (`quadload_physics::Vehicle`) along the reference, sampled at the controller's period;
//! - [`lqr`]: the discrete Riccati equation (doubling algorithm), per-point infinite-horizon
//!   gains (paper eqs. 7-9) and the finite-horizon time-varying LQR, for any dimensions;
//! - [`mpc`]: the MPC of paper eq. 10 as a condensed QP solved by Clarabel, reusing the
//!   solver's symbolic factorization between samples;
//! - [`schedule`]: the reference, models and gains precomputed at every controller sample,
//!   and how commands are brought inside the rotor limits ([`Saturation`]);
//! - [`obstacles`]: the planner's corridor as linearized rows on the predicted body vertices
//!   (the obstacle-aware MPC, softened with slacks under an exact penalty);
//! - [`offset_free`]: the estimate of a force on the load and the shifted reference that
//!   cancels it (offset-free tracking under model error).
//!
//! The linearization and the Riccati numerics are written once over the vehicle's dimensions
//! (`tests/vehicles.rs` stabilizes the plain quadrotor and the load vehicle with the same
//! code); the schedule, the MPC, the obstacle rows and the force estimate still serve the
//! load vehicle only (issue 15 continues there).

pub mod error;
pub mod linearize;
pub mod lqr;
pub mod mpc;
pub mod obstacles;
pub mod offset_free;
pub mod schedule;

pub use error::{ScheduleError, SettingsError};
pub use offset_free::{Disturbance, LoadForceObserver, Target};
pub use quadload_reference::Reference;
pub use schedule::{Saturation, Schedule, TrackerSettings};
