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
//! - [`mpc`]: the MPC of paper eq. 10 as a condensed QP, solved exactly by the fastest path
//!   that can: the unconstrained optimum by a Riccati recursion ([`riccati`]), a guess of the
//!   active input bounds ([`bounded`]), the dual active-set method ([`active_set`]), the
//!   softened obstacle rows ([`soft`]), and Clarabel as the robust fallback and the tests'
//!   reference (`control/MPC_SPEED.md` has the figures);
//! - [`replay`]: a closed-loop MPC flight on the hybrid plant that records every QP, for the
//!   benchmarks and tests of the QP paths;
//! - [`schedule`]: the reference, models and gains precomputed at every controller sample,
//!   and how commands are brought inside the rotor limits ([`Saturation`]);
//! - [`obstacles`]: the planner's corridor as linearized rows on the predicted body vertices
//!   (the obstacle-aware MPC, softened with slacks under an exact penalty);
//! - [`pilot`]: a reference for any vehicle without a planner (its model flown by a
//!   hover-LQR pilot along a smooth path), for tests and the quadrotor trackers' FMUs;
//! - [`guard`]: the LQR kept bounded beyond its linearization's reach (hover-and-hold
//!   fallback, a documented reach criterion, hysteresis);
//! - [`offset_free`]: the estimate of a force on the tracked point (the load; the plain
//!   quadrotor's centre) and the shifted reference that cancels it (offset-free tracking
//!   under model error).
//!
//! ## One code path for every vehicle
//!
//! Everything here is written once over a vehicle `V: quadload_physics::Vehicle<NX, NU>`,
//! with the state and input dimensions const generics (the hot matrices are `SMatrix`es):
//! [`TrackerSettings<V, NX, NU>`], [`Schedule<V, NX, NU>`], [`mpc::Mpc<NX, NU>`],
//! [`offset_free::LoadForceObserver<NX, NU>`], [`Target<NX, NU>`]. The defaults
//! (`V = Params`, `NX = 8`, `NU = 2`) are the quadrotor with a load, so its callers write
//! `Schedule`, `TrackerSettings::default()` as before; the plain planar quadrotor is
//! `Schedule<QuadrotorParams, 6, 2>` with `TrackerSettings::new(params, q)`.
//!
//! What must hold: no module names a vehicle's states or parameters. What differs between
//! vehicles comes from the trait: the equations and Jacobians (linearization, residuals, the
//! observer's predictions), `PITCH` (the MPC's pitch bound), `TRACKED` and `KINEMATIC` (the
//! offset-free target keeps the tracked point on the reference and gives the shifted
//! coordinates their rates; the obstacle rows' lag search), `tracked_force_jacobian`,
//! `tracked_mass`, `gravity` (the force estimate), `BODIES` and `body_vertices` (the
//! obstacle rows), `STATE_NAMES`/`INPUT_NAMES` (messages). `tests/vehicles.rs` flies both
//! vehicles through the same code with their nonlinear models, and checks the load
//! vehicle's schedule and commands against an independent computation.
//!
//! ## Adding a third vehicle
//!
//! Write `impl quadload_physics::Vehicle<NX, NU> for MyVehicle` (its names, bodies,
//! `PITCH`, `TRACKED`, `KINEMATIC`, `derivative` over dual numbers, `body_vertices`,
//! `tracked_force_jacobian`, `tracked_mass`, `gravity`, hover input and state,
//! `tracked_position`, `validate`), then use `Schedule::<MyVehicle, NX, NU>::new(&reference,
//! TrackerSettings::new(my_params, q))` with `Mpc::<NX, NU>::new(horizon)` and
//! `LoadForceObserver::<NX, NU>::default()`: nothing in this crate changes. (`KeepMoment`
//! saturation keeps the rotors' deviations from their mean for any number of rotors.)

pub mod active_set;
pub mod bounded;
pub mod error;
pub mod guard;
pub mod linearize;
pub mod lqr;
pub mod mpc;
pub mod obstacles;
pub mod offset_free;
pub mod pilot;
pub mod replay;
pub mod riccati;
pub mod schedule;
pub mod soft;
pub mod unconstrained;

pub use error::{ScheduleError, SettingsError};
pub use offset_free::{Disturbance, LoadForceObserver, Target};
pub use quadload_reference::Reference;
pub use schedule::{Saturation, Schedule, TrackerSettings};
