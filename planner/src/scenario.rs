//! Scenario files (TOML): the vehicle, its two bodies, the obstacles, the start and goal
//! states, the bounds, the problem settings, an optional warm-start path and IPOPT options.
//!
//! The format is documented in `scenarios/README.md`. [`Scenario::load`] reads and validates
//! a file; every error names the file, the field path and what was expected, for example
//!
//! ```text
//! scenarios/x.toml: bodies.load.width = -0.2: expected a number > 0
//! scenarios/x.toml: obstacles[1] ("wall"): vertices are not convex (turn changes direction at vertex 3)
//! scenarios/x.toml: missing field problem.N
//! scenarios/x.toml: unknown field bounds.Fmax: expected one of F_min, F_max, ...
//! ```
//!
//! Unknown fields are errors, so a misspelt key never silently falls back to a default.
//! [`Scenario::hash`] is the 64-bit FNV-1a hash of the file's bytes as 16 lowercase hex
//! digits ([`fnv1a64`]): it identifies the exact scenario text a result was computed from.
//!
//! Reading goes in one direction: `read` parses the TOML, `file` gives its shape (serde
//! structs that deny unknown fields), `validate` checks every value once and builds the
//! [`Scenario`] of `model`. Questions about where the bodies and obstacles are belong to
//! [`crate::world`] ([`Scenario::world`]).

mod error;
mod file;
mod margins;
mod model;
mod read;
mod validate;

pub use error::ScenarioError;
pub use margins::{check_margins, MarginField, MarginProblem};
pub use model::{
    AnyScenario, Bounds, ForVehicle, ProblemSettings, Scenario, SolverSettings,
    DEFAULT_LINK_DIAMETER, DEFAULT_MAX_ITER, DEFAULT_PHI_Q_MAX, DEFAULT_PRINT_LEVEL, DEFAULT_TOL,
    DEFAULT_T_MIN_FRACTION,
};
pub use read::fnv1a64;
pub use validate::MAX_INTERVALS;
