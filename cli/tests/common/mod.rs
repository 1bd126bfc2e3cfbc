//! Test support for `quadload simulate` and `quadload ssp`: the real binary, the counter FMU
//! of `quadload-tests`, and a package flown by our master.
#![allow(dead_code)]

use std::path::Path;
use std::process::Command;

use quadload_master::system::{Stepping, System, SystemOptions};

#[allow(unused_imports)]
pub use quadload_tests::counter::*;

/// `quadload simulate`, the real binary.
pub fn quadload_simulate() -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_quadload"));
    command.arg("simulate");
    command
}

/// The SSP package `ssp` flown by our master, Gauss-Seidel (the loops' stepping order).
pub fn simulate_ssp(ssp: &Path) -> quadload_master::SimulationResult {
    System::open(ssp)
        .unwrap()
        .simulate(
            &SystemOptions {
                stepping: Stepping::GaussSeidel,
                ..Default::default()
            },
            &mut |_, _| {},
        )
        .unwrap()
}
