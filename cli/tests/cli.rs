//! The `quadload` binary: packaging and its error messages.

use std::io::Read;
use std::process::Command;

fn quadload() -> Command {
    Command::new(env!("CARGO_BIN_EXE_quadload"))
}

#[test]
fn fmu_packaging_writes_a_complete_archive_from_the_given_library() {
    let dir = tempfile::tempdir().unwrap();
    let libs = dir.path().join("libs");
    std::fs::create_dir_all(&libs).unwrap();
    // Any bytes stand in for the library: packaging copies it, it does not load it.
    std::fs::write(libs.join("libquadload_plant.so"), b"\x7fELF stand-in").unwrap();
    let out = dir.path().join("fmus");
    let status = quadload()
        .args(["fmu", "--out"])
        .arg(&out)
        .arg("--lib-dir")
        .arg(&libs)
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let file = std::fs::File::open(out.join("QuadLoadPlant.fmu")).unwrap();
    let mut zip = zip::ZipArchive::new(file).unwrap();
    let mut xml = String::new();
    zip.by_name("modelDescription.xml")
        .unwrap()
        .read_to_string(&mut xml)
        .unwrap();
    assert_eq!(xml, quadload_model_description::files::PLANT);
    let mut so = Vec::new();
    zip.by_name("binaries/linux64/QuadLoadPlant.so")
        .unwrap()
        .read_to_end(&mut so)
        .unwrap();
    assert_eq!(so, b"\x7fELF stand-in");
    let mut doc = String::new();
    zip.by_name("documentation/index.html")
        .unwrap()
        .read_to_string(&mut doc)
        .unwrap();
    for name in ["phi_L", "cable_slack", "rigid_rod", "kg.m2"] {
        assert!(doc.contains(name), "documentation lacks {name}");
    }
    assert!(zip.by_name("resources/").is_ok());
}

#[test]
fn a_missing_library_is_a_clear_error_and_leaves_no_fmu() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fmus");
    let result = quadload()
        .args(["fmu", "--out"])
        .arg(&out)
        .arg("--lib-dir")
        .arg(dir.path().join("nowhere"))
        .output()
        .unwrap();
    assert!(!result.status.success());
    let err = String::from_utf8_lossy(&result.stderr);
    assert!(err.contains("cannot find libquadload_plant.so"), "{err}");
    assert!(err.contains("--lib-dir"), "{err}");
    assert!(!out.join("QuadLoadPlant.fmu").exists());
}

#[test]
fn an_unknown_option_names_itself() {
    let result = quadload().args(["fmu", "--outt", "x"]).output().unwrap();
    assert!(!result.status.success());
    assert!(String::from_utf8_lossy(&result.stderr).contains("--outt"));
}
