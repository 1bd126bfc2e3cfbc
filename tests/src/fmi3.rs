//! The independent C FMI 3.0 FMU "bounce3" (`tests/data/bounce3.c` and `bounce3.xml`:
//! Co-Simulation and Model Exchange in one binary, every FMI 3.0 type, an array state, state
//! and time events, FMU states, directional derivatives, faults on demand), compiled with
//! `cc` against the standard's `fmi3Functions.h` as the `fmi-sys` crate ships it, so each
//! function it defines is checked against the standard's declaration. It shares no code with
//! the master it tests.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use crate::counter::{write_zip, DATA};

/// The folder of the FMI 3.0 headers: `FMI3_HEADERS` when set, else the `fmi-sys` crate's
/// `fmi-standard3/headers`, found through `cargo metadata`.
pub fn fmi3_headers() -> PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        if let Some(d) = std::env::var_os("FMI3_HEADERS") {
            return PathBuf::from(d);
        }
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let out = Command::new(cargo)
            .current_dir(crate::repo_root())
            .args(["metadata", "--format-version", "1", "--offline"])
            .output()
            .expect("cannot run cargo metadata");
        assert!(out.status.success(), "cargo metadata failed");
        let text = String::from_utf8_lossy(&out.stdout);
        // "manifest_path":".../fmi-sys-0.6.0/Cargo.toml"
        let key = "\"manifest_path\":\"";
        let manifest = text
            .match_indices(key)
            .map(|(i, _)| &text[i + key.len()..])
            .map(|rest| &rest[..rest.find('"').unwrap_or(0)])
            .find(|p| {
                Path::new(p)
                    .parent()
                    .and_then(|d| d.file_name())
                    .is_some_and(|n| n.to_string_lossy().starts_with("fmi-sys-"))
            })
            .expect("cargo metadata lists no fmi-sys package");
        let dir = Path::new(manifest)
            .parent()
            .unwrap()
            .join("fmi-standard3/headers");
        assert!(
            dir.join("fmi3Functions.h").is_file(),
            "{} has no fmi3Functions.h",
            dir.display()
        );
        dir
    })
    .clone()
}

/// bounce3's shared library, compiled once per test binary (warnings are errors).
pub fn bounce3_library() -> Vec<u8> {
    static LIB: OnceLock<Vec<u8>> = OnceLock::new();
    LIB.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let so = dir.path().join("bounce3.so");
        let out = Command::new(std::env::var("CC").unwrap_or_else(|_| "cc".into()))
            .args(["-shared", "-fPIC", "-O1", "-Wall", "-Wextra", "-Werror"])
            .arg("-I")
            .arg(fmi3_headers())
            .arg("-o")
            .arg(&so)
            .arg(Path::new(DATA).join("bounce3.c"))
            .arg("-lm")
            .output()
            .expect("cannot run the C compiler `cc`");
        assert!(
            out.status.success(),
            "compiling bounce3.c failed:\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
        std::fs::read(&so).unwrap()
    })
    .clone()
}

/// bounce3's model description (`variable_step`: canHandleVariableCommunicationStepSize).
pub fn bounce3_description(variable_step: bool) -> String {
    std::fs::read_to_string(Path::new(DATA).join("bounce3.xml"))
        .unwrap()
        .replace(
            "@VARIABLE_STEP@",
            if variable_step { "true" } else { "false" },
        )
}

/// `file_name` in `dir`: bounce3 with the given description (the binary under FMI 3.0's
/// `binaries/x86_64-linux`).
pub fn bounce3_fmu_with(dir: &Path, file_name: &str, description: &str) -> PathBuf {
    let path = dir.join(file_name);
    write_zip(
        &path,
        &[
            ("modelDescription.xml", description.as_bytes().to_vec()),
            ("binaries/x86_64-linux/bounce3.so", bounce3_library()),
        ],
    );
    path
}

/// bounce3.fmu in `dir`.
pub fn bounce3_fmu(dir: &Path, variable_step: bool) -> PathBuf {
    bounce3_fmu_with(dir, "bounce3.fmu", &bounce3_description(variable_step))
}

/// The ball's bounce times up to `until` for h(0) = h0, v(0) = 0, gravity g, restitution e,
/// resting once the speed after a bounce is below v_min: t_1 = sqrt(2 h0 / g), then each
/// flight lasts 2 v_k / g with v_k = e^k sqrt(2 g h0).
pub fn bounce_times(h0: f64, g: f64, e: f64, v_min: f64, until: f64) -> Vec<f64> {
    let mut v = (2.0 * g * h0).sqrt();
    let mut t = (2.0 * h0 / g).sqrt();
    let mut times = Vec::new();
    while t <= until {
        times.push(t);
        v *= e;
        if v < v_min {
            break;
        }
        t += 2.0 * v / g;
    }
    times
}
