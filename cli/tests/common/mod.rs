//! Test support for `quadload simulate`: the real binary, and the counter FMU of
//! `quadload-tests`.
#![allow(dead_code)]

use std::process::Command;

pub use quadload_tests::counter::*;

/// `quadload simulate`, the real binary.
pub fn quadload_simulate() -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_quadload"));
    command.arg("simulate");
    command
}
