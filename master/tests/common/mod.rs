//! Test support: the counter FMU of `quadload-tests` (an independent C FMU).
#![allow(dead_code)]

pub use quadload_tests::counter::*;
