//! `quadload ssp --ssp-version 2`: the closed loop as SSP 2.0 over the FMI 3.0 archives of the
//! same libraries flies, under our master, as the SSP 1.0 package over the FMI 2.0 archives
//! (every recorded column to 1e-9), for both controllers on the estimate (plant, sensor,
//! estimator and tracker all FMI 3.0), and the SSD says what it is.

mod common;

use std::io::Read;
use std::path::Path;
use std::process::Command;

use common::simulate_ssp;
use quadload_physics::{taut, Params, State};

fn entry(archive: &Path, name: &str) -> Vec<u8> {
    let mut zip = zip::ZipArchive::new(std::fs::File::open(archive).unwrap()).unwrap();
    let mut bytes = Vec::new();
    zip.by_name(name).unwrap().read_to_end(&mut bytes).unwrap();
    bytes
}

#[test]
fn the_ssp_2_package_flies_as_the_ssp_1_package() {
    let dir = tempfile::tempdir().unwrap();
    // A reference no scenario ships: the load 0.5 m sideways and 0.2 m down within 2 s.
    let p = Params::default();
    let mut knots = [State::zeros(); 5];
    for (k, x) in knots.iter_mut().enumerate() {
        x[0] = 0.125 * k as f64;
        x[1] = -0.05 * k as f64;
    }
    let table =
        quadload_reference::Reference::from_uniform_knots(0.5, &knots, &[taut::hover_input(&p); 4]);
    let reference = dir.path().join("reference.csv");
    std::fs::write(&reference, table.to_csv(&p)).unwrap();
    for (controller, system) in [("lqr", "QuadLoadLqr"), ("mpc", "QuadLoadMpc")] {
        let mut results = Vec::new();
        for (version, fmi) in [("1", "2.0"), ("2", "3.0")] {
            let out = dir.path().join(format!("{controller}-{version}"));
            let run = Command::new(env!("CARGO_BIN_EXE_quadload"))
                .args(["ssp", "--controller", controller, "--ssp-version", version])
                .arg("--reference")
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
            let ssp = out.join(format!("{system}.ssp"));
            let ssd = String::from_utf8(entry(&ssp, "SystemStructure.ssd")).unwrap();
            assert!(ssd.contains(&format!("version=\"{version}.0\" name=\"{system}\"")));
            let plant = entry(&ssp, "resources/QuadLoadPlant.fmu");
            let mut inner = zip::ZipArchive::new(std::io::Cursor::new(plant)).unwrap();
            let mut xml = String::new();
            inner
                .by_name("modelDescription.xml")
                .unwrap()
                .read_to_string(&mut xml)
                .unwrap();
            assert!(
                xml.contains(&format!("fmiVersion=\"{fmi}\"")),
                "{controller} SSP {version}"
            );
            if version == "2" {
                assert!(ssd.contains("<ssc:Float64/>") && !ssd.contains("<ssc:Real/>"));
            }
            results.push(simulate_ssp(&ssp));
        }
        let (v1, v2) = (&results[0], &results[1]);
        assert_eq!(v1.names, v2.names);
        assert_eq!(v1.len(), v2.len());
        for name in &v1.names {
            if name.contains("qp_solve_time") {
                continue;
            }
            let (a, b) = (v1.column(name).unwrap(), v2.column(name).unwrap());
            for (k, (x, y)) in a.iter().zip(&b).enumerate() {
                assert!(
                    (x - y).abs() <= 1e-9,
                    "{controller} {name}[{k}]: {x} vs {y}"
                );
            }
        }
        let y = v2.column("plant.y_L").unwrap();
        assert!(
            y[y.len() - 1] > 0.4,
            "{controller}: the loop must fly: y_L = {}",
            y[y.len() - 1]
        );
    }
}
