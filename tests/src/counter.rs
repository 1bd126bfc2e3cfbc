//! The independent C FMU "counter" (`tests/data/counter.c` and `counter.xml`, compiled here
//! with `cc`) that the master's and the CLI's tests run, FMU archives written on the fly, and
//! reading a result CSV. It is written against the FMI 2.0 headers alone, so it checks the
//! master against an FMU that shares no code with ours.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Folder of the counter's source and model description.
pub const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data");

/// Writes a zip archive with the given (name, bytes) entries.
pub fn write_zip(path: &Path, entries: &[(&str, Vec<u8>)]) {
    let file = std::fs::File::create(path).unwrap();
    let mut zip = zip::ZipWriter::new(file);
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o755);
    for (name, bytes) in entries {
        zip.start_file(*name, opts).unwrap();
        zip.write_all(bytes).unwrap();
    }
    zip.finish().unwrap();
}

/// The counter's shared library, compiled once per test binary.
pub fn counter_library() -> Vec<u8> {
    use std::sync::OnceLock;
    static LIB: OnceLock<Vec<u8>> = OnceLock::new();
    LIB.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let so = dir.path().join("counter.so");
        let out = Command::new(std::env::var("CC").unwrap_or_else(|_| "cc".into()))
            .args(["-shared", "-fPIC", "-O1", "-Wall", "-o"])
            .arg(&so)
            .arg(Path::new(DATA).join("counter.c"))
            .output()
            .expect("cannot run the C compiler `cc`");
        assert!(
            out.status.success(),
            "compiling counter.c failed:\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
        std::fs::read(&so).unwrap()
    })
    .clone()
}

/// The counter's model description (`variable_step`: canHandleVariableCommunicationStepSize).
pub fn counter_description(variable_step: bool) -> String {
    std::fs::read_to_string(Path::new(DATA).join("counter.xml"))
        .unwrap()
        .replace(
            "@VARIABLE_STEP@",
            if variable_step { "true" } else { "false" },
        )
}

/// counter.fmu in `dir`, with the given model description.
pub fn counter_fmu_with(dir: &Path, file_name: &str, description: &str) -> PathBuf {
    let path = dir.join(file_name);
    write_zip(
        &path,
        &[
            ("modelDescription.xml", description.as_bytes().to_vec()),
            ("binaries/linux64/counter.so", counter_library()),
        ],
    );
    path
}

pub fn counter_fmu(dir: &Path, variable_step: bool) -> PathBuf {
    counter_fmu_with(dir, "counter.fmu", &counter_description(variable_step))
}

/// Reads a result CSV: header names and rows.
pub fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    (header, rows)
}
