//! # quadload-estimation
//!
//! What a real vehicle knows of its state: the readings of its sensors and a state estimator
//! that filters them, without FMI (the sensor and estimator FMUs in `fmu-estimation/` map
//! their variables onto these types).
//!
//! - [`channels`]: what a sensor suite measures, by kind (positions, angles, velocities,
//!   angular rates);
//! - [`sensor`]: the simulated sensor (white noise, bias random walk, sample period, latency,
//!   dropouts, outliers), every draw a pure function of seed, sample and channel;
//! - [`model`]: the vehicles as the filter sees them ([`model::ProcessModel`]): the load
//!   vehicle over the link coordinates of both cable modes, the plain quadrotor, with
//!   external forces and a mass error, all through the physics core's equations over dual
//!   numbers;
//! - [`ekf`]: the extended Kalman filter over the hybrid model, augmented with the forces, the
//!   mass error and the sensor's biases, with innovation gating;
//! - [`estimator`]: the filter in a closed loop, fed readings and commands, the sensor's
//!   latency undone;
//! - [`chi2`]: chi-square quantiles for consistency checks and gates.
//!
//! What must hold: physics lives in `quadload-physics` only (nothing here writes an equation
//! of motion); the filter's noise model is the sensor's parameters by default (the same
//! names, the same values), so no scenario is tuned by hand.

pub mod channels;
pub mod chi2;
pub mod ekf;
pub mod estimator;
pub mod model;
pub mod sensor;

pub use channels::{Channel, Kind, PerKind};
pub use ekf::{Ekf, FilterError, FilterSettings, Update};
pub use estimator::{Estimate, Estimator};
pub use model::ProcessModel;
pub use sensor::{Reading, Sensor, SensorError, SensorSettings};
