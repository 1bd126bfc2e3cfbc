//! # quadload-physics
//!
//! The one place where the physics of quadload lives: a planar quadrotor carrying a load on
//! a cable (or a rigid rod). The plant FMU, the planner and the controllers all use it.
//!
//! - [`params`]: vehicle parameters and their validation;
//! - [`bodies`]: the collision bodies (quadrotor, load, link boxes): where they sit at a
//!   state, their world vertices and the vertices' exact Jacobian in the state;
//! - [`taut`]: taut-link equations of motion, tension, exact Jacobians, energy and momentum;
//!   the external forces on the load and the quadrotor ([`Forces`]: disturbances, zero
//!   giving the undisturbed equations to the bit);
//! - [`slack`]: slack-cable free flight (under the same forces) and the re-tautening jerk;
//! - [`contact`]: the cable's complementarity (taut while the tension is non-negative, a
//!   jerk where a slack cable reaches its length), the one switching rule of both plants;
//! - [`hybrid`]: the hybrid plant that switches between them at located event times;
//! - [`integrator`]: adaptive Dormand-Prince 5(4) with dense output and event location;
//! - [`rk4`]: the classic RK4 step of the taut model and of any vehicle, generic over dual
//!   numbers (the planner's discretization, the controllers' reference between knots);
//! - [`vehicle`]: what the planner and the controllers know of a vehicle ([`Vehicle`]),
//!   implemented by [`Params`] (the quadrotor with a load, 8 states) and by
//!   [`quadrotor::QuadrotorParams`] (the plain planar quadrotor, 6 states: the paper's first
//!   vehicle), and their parameters by the FMUs' names ([`vehicle::NamedParameters`]).
//!
//! Equations: `shared/physics.md` (Sreenath et al. 2013, corrected).

pub mod bodies;
pub mod contact;
pub mod hybrid;
pub mod integrator;
pub mod link_coordinates;
pub mod params;
pub mod quadrotor;
pub mod rk4;
pub mod slack;
pub mod taut;
pub mod vehicle;

pub use hybrid::{HybridPlant, Mode};
pub use params::{Link, ParamError, Params};
pub use taut::{Forces, Input, State};
pub use vehicle::Vehicle;
