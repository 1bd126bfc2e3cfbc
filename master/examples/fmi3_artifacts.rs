//! Writes what the Python checks of the FMI 3.0 import read (tests/python/test_fmi3_master.py):
//! the independent FMI 3.0 test FMU `bounce3.fmu`, the FMI 2.0 `counter.fmu`, and their
//! mixed closed loop as SSP 2.0 and SSP 1.0 packages written by the master's SSD writer, and
//! `arrays2.ssd` (array and Binary connectors and values, for the SSP 2.0 schema).
//!
//! ```sh
//! cargo run --release -p quadload-master --example fmi3_artifacts -- OUT_DIR
//! ```

use std::io::Write;
use std::path::Path;

use quadload_master::fmu::Fmu;
use quadload_master::ssd_write::{ComponentSpec, SspVersion, SystemSpec};

fn package(out: &Path, name: &str, ssd: &str, fmus: &[(&str, &Path)]) {
    let file = std::fs::File::create(out.join(name)).expect("cannot create the package");
    let mut zip = zip::ZipWriter::new(file);
    let opts = zip::write::SimpleFileOptions::default();
    zip.start_file("SystemStructure.ssd", opts).unwrap();
    zip.write_all(ssd.as_bytes()).unwrap();
    for (entry, path) in fmus {
        zip.start_file(format!("resources/{entry}"), opts).unwrap();
        zip.write_all(&std::fs::read(path).unwrap()).unwrap();
    }
    zip.finish().unwrap();
}

fn main() {
    let out = std::env::args_os()
        .nth(1)
        .map(std::path::PathBuf::from)
        .expect("usage: fmi3_artifacts OUT_DIR");
    std::fs::create_dir_all(&out).expect("cannot create OUT_DIR");
    let ball = quadload_tests::fmi3::bounce3_fmu(&out, true);
    let counter = quadload_tests::counter::counter_fmu(&out, true);
    let (ball_fmu, counter_fmu) = (Fmu::open(&ball).unwrap(), Fmu::open(&counter).unwrap());
    for (version, name) in [
        (SspVersion::V2, "mixed2.ssp"),
        (SspVersion::V1, "mixed1.ssp"),
    ] {
        let spec = SystemSpec {
            name: "mixed".into(),
            version,
            components: vec![
                ComponentSpec::from_fmu(
                    "ball",
                    "resources/bounce3.fmu",
                    &ball_fmu,
                    &["u", "h32", "bounces"],
                    &[("e", "0.6"), ("gain", "1"), ("label", "a <b> & 'c'")],
                )
                .unwrap(),
                ComponentSpec::from_fmu(
                    "counter",
                    "resources/counter.fmu",
                    &counter_fmu,
                    &["u", "x"],
                    &[],
                )
                .unwrap(),
            ],
            connections: vec![
                ("ball".into(), "h32".into(), "counter".into(), "u".into()),
                ("counter".into(), "x".into(), "ball".into(), "u".into()),
            ],
            start: 0.0,
            stop: 1.5,
            step: Some(0.01),
        };
        package(
            &out,
            name,
            &spec.to_xml(),
            &[("bounce3.fmu", &ball), ("counter.fmu", &counter)],
        );
        println!("{}", out.join(name).display());
    }
    // An array connector (SSP 2.0's <ssc:Dimension>), for the schema check only: the master
    // itself refuses array connectors.
    let arrays = SystemSpec {
        name: "arrays".into(),
        version: SspVersion::V2,
        components: vec![ComponentSpec::from_fmu(
            "ball",
            "resources/bounce3.fmu",
            &ball_fmu,
            &["x", "blob"],
            &[("x", "2 0"), ("blob", "00ff")],
        )
        .unwrap()],
        connections: Vec::new(),
        start: 0.0,
        stop: 1.0,
        step: None,
    };
    std::fs::write(out.join("arrays2.ssd"), arrays.to_xml()).unwrap();
    println!("{}", ball.display());
}
