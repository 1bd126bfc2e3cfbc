//! # quadload-fuzz
//!
//! Fuzzing, on the stable toolchain and without coverage instrumentation, of every parser of
//! outside input: scenario TOML, `reference.csv`, `corridor.csv`, the master's input tables,
//! the model-description XML (ours, and the master's reading of a foreign FMU's), the SSD and
//! SSV XML, the FMU-state bytes of the plant and of both trackers, and sweep files.
//!
//! - [`targets`]: one [`Target`] per parser. A target feeds the bytes to the real parser and,
//!   when parsing succeeds, does what a user does next (a reference is evaluated and tracked,
//!   a state is serialized again and stepped) and asserts what must hold;
//! - [`mutate`]: the mutation engine (a seeded PRNG: the same seed gives the same inputs);
//! - [`guard`]: crash detection beyond panics: one allocation larger than
//!   [`guard::ALLOCATION_LIMIT`] aborts with a report, an input that runs longer than the time
//!   limit is reported by a watchdog, and the input a process dies on is saved first;
//! - [`engine`]: the loop (seeds, mutation, the guards, crash files named by hash), and the
//!   replay of one input;
//! - [`seeds`]: the FMU-state payloads of the corpora, written by `Model::serialize` at
//!   points of a flight.
//!
//! What must hold for every target: no input panics, aborts, allocates more than the limit or
//! runs longer than the time limit; a refusal is an `Err` with a message that names what was
//! refused; what a target's parser accepted satisfies the target's invariants (round trips
//! exact, checks of the format hold). Paths in the seeds (`fixtures/...`) are relative to
//! this crate's folder, which the binary and the tests run in.
//!
//! The allocator of every binary that links this crate is [`guard::GuardedAllocator`].

pub mod engine;
pub mod guard;
pub mod mutate;
pub mod seeds;
pub mod targets;

pub use engine::{fuzz, replay, Crash, FuzzOptions, FuzzReport};
pub use targets::{Format, Outcome, Target, TARGETS};

#[global_allocator]
static ALLOCATOR: guard::GuardedAllocator = guard::GuardedAllocator;

/// This crate's folder: the seeds' relative paths (`fixtures/reference.csv`) start here.
pub const CRATE_DIR: &str = env!("CARGO_MANIFEST_DIR");

/// The seed corpus of `target`: `corpus/TARGET/` in this crate.
pub fn corpus_dir(target: &str) -> std::path::PathBuf {
    std::path::Path::new(CRATE_DIR).join("corpus").join(target)
}

/// The kept crashing inputs of `target`: `regressions/TARGET/` in this crate.
pub fn regressions_dir(target: &str) -> std::path::PathBuf {
    std::path::Path::new(CRATE_DIR)
        .join("regressions")
        .join(target)
}

/// 64-bit FNV-1a of `bytes`: names a crash file after its content.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for &byte in bytes {
        hash ^= u64::from(byte);
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    hash
}

/// The files of a folder, sorted by name (hidden files such as `.gitkeep` left out); none if
/// the folder does not exist.
pub fn files_in(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|entry| entry.path())
        .filter(|path| {
            path.is_file()
                && !path
                    .file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with('.'))
        })
        .collect();
    files.sort();
    files
}
