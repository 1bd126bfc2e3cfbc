//! A Model Exchange component in an SSP system: the closed loop plant + LQR with the plant
//! repackaged as a Model Exchange FMU only (its description without `<CoSimulation>`, as a
//! Modelica tool's export may be) flies as the Co-Simulation plant flies it.

mod common;

use std::io::{Read, Write};
use std::process::Command;

use common::simulate_ssp;
use quadload_physics::{taut, Params, State};

/// `archive` with the entry `name` replaced by `edit(bytes)`.
fn rewrite_entry(archive: &[u8], name: &str, edit: &dyn Fn(Vec<u8>) -> Vec<u8>) -> Vec<u8> {
    let mut zip = zip::ZipArchive::new(std::io::Cursor::new(archive)).unwrap();
    let mut out = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    for i in 0..zip.len() {
        let mut entry = zip.by_index(i).unwrap();
        let entry_name = entry.name().unwrap().to_string();
        let mut bytes = Vec::new();
        entry.read_to_end(&mut bytes).unwrap();
        if entry_name == name {
            bytes = edit(bytes);
        }
        out.start_file(entry_name, zip::write::SimpleFileOptions::default())
            .unwrap();
        out.write_all(&bytes).unwrap();
    }
    out.finish().unwrap().into_inner()
}

/// The description without its `<CoSimulation ... />` element.
fn without_co_simulation(xml: Vec<u8>) -> Vec<u8> {
    let text = String::from_utf8(xml).unwrap();
    let start = text.find("<CoSimulation").unwrap();
    let end = start + text[start..].find("/>").unwrap() + 2;
    format!("{}{}", &text[..start], &text[end..]).into_bytes()
}

#[test]
fn a_model_exchange_plant_in_a_system_flies_as_the_co_simulation_plant() {
    let dir = tempfile::tempdir().unwrap();
    // A reference that moves the load 0.6 m sideways and 0.3 m up within 2 s.
    let p = Params::default();
    let mut knots = [State::zeros(); 5];
    for (k, x) in knots.iter_mut().enumerate() {
        x[0] = 0.15 * k as f64;
        x[1] = 0.075 * k as f64;
    }
    let table =
        quadload_reference::Reference::from_uniform_knots(0.5, &knots, &[taut::hover_input(&p); 4]);
    let reference = dir.path().join("reference.csv");
    std::fs::write(&reference, table.to_csv(&p)).unwrap();
    let out = dir.path().join("ssp");
    let run = Command::new(env!("CARGO_BIN_EXE_quadload"))
        .args(["ssp", "--controller", "lqr", "--reference"])
        .arg(&reference)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let cs_ssp = out.join("QuadLoadLqr.ssp");
    let me_ssp = dir.path().join("QuadLoadLqrME.ssp");
    let package = std::fs::read(&cs_ssp).unwrap();
    let edited = rewrite_entry(&package, "resources/QuadLoadPlant.fmu", &|fmu| {
        rewrite_entry(&fmu, "modelDescription.xml", &without_co_simulation)
    });
    std::fs::write(&me_ssp, &edited).unwrap();
    // The edit took: the package's plant has no Co-Simulation interface any more.
    let mut outer = zip::ZipArchive::new(std::io::Cursor::new(&edited)).unwrap();
    let mut plant = Vec::new();
    outer
        .by_name("resources/QuadLoadPlant.fmu")
        .unwrap()
        .read_to_end(&mut plant)
        .unwrap();
    let mut inner = zip::ZipArchive::new(std::io::Cursor::new(plant)).unwrap();
    let mut xml = String::new();
    inner
        .by_name("modelDescription.xml")
        .unwrap()
        .read_to_string(&mut xml)
        .unwrap();
    assert!(!xml.contains("<CoSimulation") && xml.contains("<ModelExchange"));

    let cs = simulate_ssp(&cs_ssp);
    let me = simulate_ssp(&me_ssp);
    assert_eq!(cs.names, me.names);
    assert_eq!(cs.len(), me.len());
    let y = me.column("plant.y_L").unwrap();
    assert!(
        y[y.len() - 1] > 0.5,
        "the loop must fly the maneuver: y_L = {}",
        y[y.len() - 1]
    );
    for name in [
        "y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q",
    ] {
        let column = format!("plant.{name}");
        let (a, b) = (cs.column(&column).unwrap(), me.column(&column).unwrap());
        let worst = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        // Both run Dormand-Prince to 1e-6 (the plant's rtol; the master takes the FMU's
        // default tolerance): on a smooth flight both take one step per 10 ms and agree to
        // round-off, else their step sequences differ within the tolerance.
        eprintln!("{column}: ME and CS differ by at most {worst:e}");
        assert!(worst < 1e-4, "{column}: ME and CS differ by {worst:e}");
    }
}
