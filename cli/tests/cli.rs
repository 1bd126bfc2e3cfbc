//! The `quadload` binary: packaging and its error messages.

use std::io::Read;
use std::process::Command;

fn quadload() -> Command {
    Command::new(env!("CARGO_BIN_EXE_quadload"))
}

/// The ELF header of a 64-bit little-endian shared object (ET_DYN, x86-64), then `lib`.
fn stand_in(lib: &str) -> Vec<u8> {
    let mut bytes =
        b"\x7fELF\x02\x01\x01\x00\x00\x00\x00\x00\x00\x00\x00\x00\x03\x00\x3e\x00".to_vec();
    bytes.extend_from_slice(format!(" stand-in for {lib}").as_bytes());
    bytes
}

#[test]
fn fmu_packaging_writes_complete_archives_and_embeds_each_vehicle_its_reference() {
    let dir = tempfile::tempdir().unwrap();
    let libs = dir.path().join("libs");
    std::fs::create_dir_all(&libs).unwrap();
    // A shared object's ELF header and any bytes after it stand in for the libraries:
    // packaging checks the header and copies them, it does not load them.
    for lib in [
        "libquadload_plant.so",
        "libquadload_quadrotor.so",
        "libquadload_lqr.so",
        "libquadload_mpc.so",
        "libquadload_quadrotor_lqr.so",
        "libquadload_quadrotor_mpc.so",
        "libquadload_load_sensor.so",
        "libquadload_quadrotor_sensor.so",
        "libquadload_load_estimator.so",
        "libquadload_quadrotor_estimator.so",
    ] {
        std::fs::write(libs.join(lib), stand_in(lib)).unwrap();
    }
    let reference = dir.path().join("reference.csv");
    let load_table = "time,y_L,z_L,phi_L,phi_Q,dy_L,dz_L,dphi_L,dphi_Q,F1,F2,T\n0,0,0,0,0,0,0,0,0,2.8449,2.8449,0.78\n1,0,0,0,0,0,0,0,0,2.8449,2.8449,0.78\n";
    std::fs::write(&reference, load_table).unwrap();
    // The plain quadrotor's table, in a folder of its own so that each table is checked
    // with no corridor beside it.
    let plain = dir.path().join("plain");
    std::fs::create_dir_all(&plain).unwrap();
    let plain_reference = plain.join("reference.csv");
    let plain_table =
        "time,y,z,phi,dy,dz,dphi,F1,F2\n0,0,0,0,0,0,0,2.4525,2.4525\n1,0,0,0,0,0,0,2.4525,2.4525\n";
    std::fs::write(&plain_reference, plain_table).unwrap();
    let out = dir.path().join("fmus");
    let status = quadload()
        .args(["fmu", "--out"])
        .arg(&out)
        .arg("--lib-dir")
        .arg(&libs)
        .arg("--reference")
        .arg(&plain_reference)
        .arg("--reference")
        .arg(&reference)
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    use quadload_model_description::files;
    for (id, lib, xml, embeds) in [
        ("QuadLoadPlant", "libquadload_plant.so", files::PLANT, None),
        (
            "QuadrotorPlant",
            "libquadload_quadrotor.so",
            files::QUADROTOR,
            None,
        ),
        (
            "LqrTracker",
            "libquadload_lqr.so",
            files::LQR,
            Some(load_table),
        ),
        (
            "MpcTracker",
            "libquadload_mpc.so",
            files::MPC,
            Some(load_table),
        ),
        (
            "QuadrotorLqr",
            "libquadload_quadrotor_lqr.so",
            files::QUADROTOR_LQR,
            Some(plain_table),
        ),
        (
            "QuadrotorMpc",
            "libquadload_quadrotor_mpc.so",
            files::QUADROTOR_MPC,
            Some(plain_table),
        ),
        (
            "QuadLoadSensor",
            "libquadload_load_sensor.so",
            files::LOAD_SENSOR,
            None,
        ),
        (
            "QuadrotorSensor",
            "libquadload_quadrotor_sensor.so",
            files::QUADROTOR_SENSOR,
            None,
        ),
        (
            "QuadLoadEstimator",
            "libquadload_load_estimator.so",
            files::LOAD_ESTIMATOR,
            None,
        ),
        (
            "QuadrotorEstimator",
            "libquadload_quadrotor_estimator.so",
            files::QUADROTOR_ESTIMATOR,
            None,
        ),
    ] {
        let file = std::fs::File::open(out.join(format!("{id}.fmu"))).unwrap();
        let mut zip = zip::ZipArchive::new(file).unwrap();
        let mut text = String::new();
        zip.by_name("modelDescription.xml")
            .unwrap()
            .read_to_string(&mut text)
            .unwrap();
        assert_eq!(text, xml, "{id}");
        let mut so = Vec::new();
        zip.by_name(&format!("binaries/linux64/{id}.so"))
            .unwrap()
            .read_to_end(&mut so)
            .unwrap();
        assert_eq!(so, stand_in(lib));
        let mut doc = String::new();
        zip.by_name("documentation/index.html")
            .unwrap()
            .read_to_string(&mut doc)
            .unwrap();
        assert!(
            doc.contains(id) && doc.contains("<table>"),
            "{id} documentation"
        );
        let embedded = zip.by_name("resources/reference.csv").ok().map(|mut f| {
            let mut text = String::new();
            f.read_to_string(&mut text).unwrap();
            text
        });
        assert_eq!(embedded.as_deref(), embeds, "{id} reference");
    }
    assert_eq!(
        std::fs::read_dir(&out).unwrap().count(),
        11,
        "ten FMUs, the fmi3 folder and nothing else"
    );
    // The FMI 3.0 archives: the same ten, each with one FMI 3.0 description and the library.
    let fmi3 = out.join("fmi3");
    assert_eq!(std::fs::read_dir(&fmi3).unwrap().count(), 10);
    for id in [
        "QuadLoadPlant",
        "LqrTracker",
        "QuadrotorMpc",
        "QuadLoadEstimator",
    ] {
        let file = std::fs::File::open(fmi3.join(format!("{id}.fmu"))).unwrap();
        let mut zip = zip::ZipArchive::new(file).unwrap();
        let mut xml = String::new();
        zip.by_name("modelDescription.xml")
            .unwrap()
            .read_to_string(&mut xml)
            .unwrap();
        assert!(xml.contains("fmiVersion=\"3.0\""), "{id}");
        assert!(zip
            .by_name(&format!("binaries/x86_64-linux/{id}.so"))
            .is_ok());
    }
    let file = std::fs::File::open(out.join("QuadLoadPlant.fmu")).unwrap();
    let mut zip = zip::ZipArchive::new(file).unwrap();
    let mut doc = String::new();
    zip.by_name("documentation/index.html")
        .unwrap()
        .read_to_string(&mut doc)
        .unwrap();
    for name in ["phi_L", "cable_slack", "rigid_rod", "kg.m2"] {
        assert!(doc.contains(name), "documentation lacks {name}");
    }
    // A malformed reference is refused before anything is written.
    std::fs::write(&reference, "time,y_L\n0,0\n").unwrap();
    let again = dir.path().join("again");
    let result = quadload()
        .args(["fmu", "--out"])
        .arg(&again)
        .arg("--lib-dir")
        .arg(&libs)
        .arg("--reference")
        .arg(&reference)
        .output()
        .unwrap();
    assert!(!result.status.success());
    assert!(String::from_utf8_lossy(&result.stderr).contains("reference.csv"));
    assert!(!again.join("LqrTracker.fmu").exists());
    // Two tables of one vehicle are refused, naming the second.
    std::fs::write(&reference, plain_table).unwrap();
    let result = quadload()
        .args(["fmu", "--out"])
        .arg(&again)
        .arg("--lib-dir")
        .arg(&libs)
        .args(["--reference"])
        .arg(&plain_reference)
        .arg("--reference")
        .arg(&reference)
        .output()
        .unwrap();
    assert!(!result.status.success());
    let err = String::from_utf8_lossy(&result.stderr);
    assert!(
        err.contains(&reference.display().to_string()) && err.contains("second table"),
        "{err}"
    );
    assert!(!again.join("QuadrotorLqr.fmu").exists());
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

#[test]
fn ssp_values_outside_the_fmus_declared_ranges_are_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let reference = dir.path().join("reference.csv");
    // A hover of 2 s: enough for a package.
    let table = quadload_reference::Reference::from_uniform_knots(
        1.0,
        &[quadload_physics::State::zeros(); 3],
        &[quadload_physics::taut::hover_input(&quadload_physics::Params::default()); 2],
    );
    std::fs::write(
        &reference,
        table.to_csv(&quadload_physics::Params::default()),
    )
    .unwrap();
    let out = dir.path().join("ssp");
    let reference = reference.display().to_string();
    let output = out.display().to_string();
    for (option, value, expected) in [
        // Negative numbers are values, given with or without `=`.
        ("--f-min", "-1", "must be >= 0"),
        ("--f-max", "-1", "must be >= 0"),
        ("--plant-m-L", "-0.5", "must be positive"),
    ] {
        for args in [
            vec![option.to_string(), value.to_string()],
            vec![format!("{option}={value}")],
        ] {
            let result = quadload()
                .args([
                    "ssp",
                    "--controller",
                    "lqr",
                    "--reference",
                    &reference,
                    "--out",
                    &output,
                ])
                .args(&args)
                .output()
                .unwrap();
            let stderr = String::from_utf8_lossy(&result.stderr);
            assert!(!result.status.success(), "{args:?} accepted");
            assert!(
                stderr.contains(option) && stderr.contains(expected),
                "{args:?}: {stderr}"
            );
            assert!(
                !out.join("QuadLoadLqr.ssp").exists(),
                "{args:?} wrote a package"
            );
        }
    }
}

#[test]
fn a_file_that_is_not_a_shared_library_is_not_packaged() {
    let dir = tempfile::tempdir().unwrap();
    let libs = dir.path().join("libs");
    std::fs::create_dir_all(&libs).unwrap();
    let out = dir.path().join("fmus");
    let fake = libs.join("libquadload_plant.so");
    for (content, why) in [
        (
            &b"not a library at all, just text"[..],
            "no ELF magic number",
        ),
        (&b"\x7fELF"[..], "shorter than an ELF header"),
        // An ELF relocatable object (ET_REL = 1), 64-bit little-endian.
        (
            &b"\x7fELF\x02\x01\x01\x00\x00\x00\x00\x00\x00\x00\x00\x00\x01\x00\x3e\x00"[..],
            "not a shared object",
        ),
    ] {
        std::fs::write(&fake, content).unwrap();
        let result = quadload()
            .args(["fmu", "--out"])
            .arg(&out)
            .arg("--lib-dir")
            .arg(&libs)
            .output()
            .unwrap();
        assert!(!result.status.success());
        let err = String::from_utf8_lossy(&result.stderr);
        assert!(
            err.contains("libquadload_plant.so") && err.contains(why),
            "{err}"
        );
        assert!(!out.join("QuadLoadPlant.fmu").exists());
    }
}
