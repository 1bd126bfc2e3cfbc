//! FMI 3.0 import: our own loader over `libloading`, not the `fmi` crate's FMI 3 import (it
//! has neither directional derivatives nor FMU states, its getters' defaults panic with
//! `unimplemented!`, and a missing symbol panics when called), reading the model description
//! with `serde-xml-rs`.
//!
//! - `description`: the model description into the master's variables (types, arrays,
//!   units), clocks refused;
//! - `library`: the binary's functions by name, each optional, with the standard's types;
//! - `instance`: one instance behind the version-neutral [`crate::unit`] traits, its typed
//!   values in `values`;
//! - [`host`]: one instance driven call by call (FMU states, directional derivatives).
//!
//! What must hold: opening (`crate::fmu`, which builds the `Fmu` from these parts) checks
//! everything a run needs (the interface, the binary, the functions it will call) before
//! anything is instantiated, and names what is missing. `description`, `library` and
//! `instance` import nothing of the crate above [`crate::unit`]; `host` sits above
//! [`crate::fmu`].

pub mod description;
pub mod host;
pub(crate) mod instance;
pub(crate) mod library;
mod values;

use std::sync::Arc;

pub use host::{Host, StateId};
pub(crate) use instance::{Instance3, Kind};
use library::Library;

/// What an opened FMI 3.0 FMU keeps for instantiating it.
pub(crate) struct Fmi3Parts {
    /// The extracted archive (removed on drop, after the library).
    pub(crate) library: Arc<Library>,
    pub(crate) token: String,
    /// The resources folder as FMI 3.0 passes it: absolute, with a trailing separator.
    pub(crate) resources: String,
    pub(crate) _dir: tempfile::TempDir,
}
