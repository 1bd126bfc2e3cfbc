//! # quadload-master
//!
//! Will own the co-simulation master: any FMI 2.0 Co-Simulation FMU or SSP system, imported
//! with the `fmi` crate, stepped Jacobi or Gauss-Seidel, results as CSV. Not built yet: see
//! issue 5. `tests/tests/fmi_crate.rs` already flies the plant FMU through the `fmi` crate.
