//! # quadload-fmu-controller
//!
//! Will own the LQR and MPC tracking controllers as FMUs (`LqrTracker.fmu`,
//! `MpcTracker.fmu`), reading the planner's reference table. Not built yet: see issue 4.
//! They will linearize with the exact Jacobians of `quadload-physics` and export the C API
//! through `quadload-fmi-export`, like the plant.
