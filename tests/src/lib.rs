//! # quadload-tests
//!
//! Support for the cross-crate tests: finding (or building) the packaged FMUs; [`raw`],
//! a minimal FMI 2.0 host over `libloading` that can also make the calls a conforming host
//! never would (NULL instances, wrong states, bad values), to test the FMUs' defences; and
//! [`raw3`], the same for the FMI 3.0 archives; [`counter`], an independent C FMU for the master's tests, and [`fmi3`], an independent C FMI 3.0 FMU.

pub mod counter;
pub mod exchange;
pub mod fmi3;
pub mod raw;
pub mod raw3;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// Repository root.
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default()
}

/// The folder with the packaged FMUs: `QUADLOAD_FMU_DIR` when set (the test script sets
/// it), else `target/test-fmus`, built once per test binary with the release profile and
/// packaged as `scripts/test.sh` packages them (`scripts/package-fmus.sh`: the controller
/// FMUs embed their vehicle's reference).
pub fn fmu_dir() -> PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        if let Some(d) = std::env::var_os("QUADLOAD_FMU_DIR") {
            return PathBuf::from(d);
        }
        let root = repo_root();
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let status = Command::new(&cargo)
            .current_dir(&root)
            .args(["build", "--release", "--workspace", "--quiet"])
            .status()
            .expect("cannot run cargo to build the FMU libraries");
        assert!(status.success(), "building the FMU libraries failed");
        let out = root.join("target/test-fmus");
        let status = Command::new("bash")
            .current_dir(&root)
            .arg("scripts/package-fmus.sh")
            .arg(&out)
            .arg(root.join("target/test-references"))
            .status()
            .expect("cannot run bash scripts/package-fmus.sh");
        assert!(status.success(), "scripts/package-fmus.sh failed");
        out
    })
    .clone()
}

/// Path of one packaged FMU, e.g. `fmu_path("QuadLoadPlant")`.
pub fn fmu_path(model_identifier: &str) -> PathBuf {
    let p = fmu_dir().join(format!("{model_identifier}.fmu"));
    assert!(
        p.is_file(),
        "{} is missing: run scripts/test.sh or `quadload fmu --out {}`",
        p.display(),
        fmu_dir().display()
    );
    p
}

/// Rotor thrusts at 10 ms step `k` of a flip: a strong moment pitches the quadrotor past 90
/// degrees from the cable (its thrust then pushes it toward the load, so the cable goes
/// slack), the opposite moment stops the rotation, then equal thrusts.
pub fn flip_thrusts(k: usize) -> [f64; 2] {
    if k < 12 {
        [0.0, 4.0]
    } else if k < 24 {
        [4.0, 0.0]
    } else {
        [2.0, 2.0]
    }
}

/// Gives a serialized FMU state edited by a test a valid checksum again (the CRC-32 trailer
/// of `quadload_fmi_export::instance::SavedState::to_bytes`), so that what the FMU refuses
/// is the edited field itself and not the checksum.
pub fn reseal_state(bytes: &mut [u8]) {
    let body = bytes.len() - 4;
    let crc = crc32fast::hash(&bytes[..body]);
    bytes[body..].copy_from_slice(&crc.to_le_bytes());
}

/// The one position where `needle` occurs in `haystack` (a test edits the field there).
pub fn unique_position(haystack: &[u8], needle: &[u8]) -> usize {
    let hits: Vec<usize> = haystack
        .windows(needle.len())
        .enumerate()
        .filter(|(_, w)| *w == needle)
        .map(|(i, _)| i)
        .collect();
    assert_eq!(hits.len(), 1, "{needle:?} occurs {} times", hits.len());
    hits[0]
}
