//! A closed loop of the FMI 3.0 plant (`fmi3/QuadLoadPlant.fmu`) and the FMI 2.0 LQR tracker
//! (its embedded reference, the window scenario's plan) in one SSP 2.0 system written by the
//! master's SSD writer, flown by the master: every recorded value equals the all-FMI-2.0 loop
//! (the same system with the FMI 2.0 plant, in SSP 2.0 and in SSP 1.0) to 1e-9, in both
//! stepping schemes. The loop is not idle: the load follows the plan off its start and the
//! cable's tension changes.

use std::path::{Path, PathBuf};

use quadload_master::fmu::Fmu;
use quadload_master::ssd_write::{ComponentSpec, SspVersion, SystemSpec};
use quadload_master::{SimulationResult, Stepping, StopReason, System, SystemOptions};
use quadload_tests::{fmu_dir, fmu_path};

const STATES: [&str; 8] = [
    "y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q",
];
const STOP: f64 = 3.0;

/// The loop in `dir` as `version`, the plant from `plant`: the plant's states into the
/// tracker's measurements, its thrusts into the plant.
fn write_loop(dir: &Path, plant: &Path, version: SspVersion, file: &str) -> PathBuf {
    let ctrl = fmu_path("LqrTracker");
    let (plant_file, ctrl_file) = (format!("{file}.plant.fmu"), format!("{file}.ctrl.fmu"));
    std::fs::copy(plant, dir.join(&plant_file)).unwrap();
    std::fs::copy(&ctrl, dir.join(&ctrl_file)).unwrap();
    let plant_fmu = Fmu::open(plant).unwrap();
    let ctrl_fmu = Fmu::open(&ctrl).unwrap();
    let mut plant_connectors: Vec<&str> = STATES.to_vec();
    plant_connectors.extend(["F1", "F2", "T"]);
    let mut ctrl_connectors: Vec<&str> = STATES.to_vec();
    ctrl_connectors.extend(["F1", "F2"]);
    let mut connections: Vec<(String, String, String, String)> = STATES
        .iter()
        .map(|s| ("plant".into(), s.to_string(), "ctrl".into(), s.to_string()))
        .collect();
    for f in ["F1", "F2"] {
        connections.push(("ctrl".into(), f.into(), "plant".into(), f.into()));
    }
    let spec = SystemSpec {
        name: "fmi3_loop".into(),
        version,
        components: vec![
            ComponentSpec::from_fmu("plant", &plant_file, &plant_fmu, &plant_connectors, &[])
                .unwrap(),
            ComponentSpec::from_fmu("ctrl", &ctrl_file, &ctrl_fmu, &ctrl_connectors, &[]).unwrap(),
        ],
        connections,
        start: 0.0,
        stop: STOP,
        step: Some(0.01),
    };
    let path = dir.join(file);
    std::fs::write(&path, spec.to_xml()).unwrap();
    path
}

fn fly(ssd: &Path, stepping: Stepping) -> SimulationResult {
    let result = System::open(ssd)
        .unwrap()
        .simulate(
            &SystemOptions {
                stepping,
                ..Default::default()
            },
            &mut |_, _| {},
        )
        .unwrap();
    assert_eq!(
        result.stop_reason,
        StopReason::Completed,
        "{}",
        ssd.display()
    );
    result
}

#[test]
fn the_fmi3_plant_with_the_fmi2_tracker_flies_as_the_all_fmi2_loop() {
    let dir = tempfile::tempdir().unwrap();
    let plant2 = fmu_path("QuadLoadPlant");
    let plant3 = fmu_dir().join("fmi3").join("QuadLoadPlant.fmu");
    assert_eq!(
        Fmu::open(&plant3).unwrap().version(),
        quadload_master::FmiVersion::Fmi3
    );
    let mixed = write_loop(dir.path(), &plant3, SspVersion::V2, "mixed.ssd");
    let xml = std::fs::read_to_string(&mixed).unwrap();
    assert!(xml.contains("version=\"2.0\"") && xml.contains("<ssc:Float64/>"));
    let all2_v2 = write_loop(dir.path(), &plant2, SspVersion::V2, "all2_v2.ssd");
    let all2_v1 = write_loop(dir.path(), &plant2, SspVersion::V1, "all2_v1.ssd");
    for stepping in [Stepping::GaussSeidel, Stepping::Jacobi] {
        let got = fly(&mixed, stepping);
        for reference in [&all2_v2, &all2_v1] {
            let want = fly(reference, stepping);
            assert_eq!(got.len(), want.len());
            assert!(got.len() > 250);
            let mut worst = 0.0f64;
            for k in 0..want.len() {
                for (a, b) in got.row(k).iter().zip(want.row(k).iter()) {
                    assert!(a.is_finite() && b.is_finite(), "row {k}");
                    worst = worst.max((a - b).abs());
                }
            }
            assert!(worst <= 1e-9, "{stepping:?}: worst difference {worst:e}");
        }
        let y = got.column("plant.z_L").unwrap();
        let t = got.column("plant.T").unwrap();
        let moved = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(moved > 1e-2, "{stepping:?}: the load stayed put ({moved})");
        let (lo, hi) = t
            .iter()
            .fold((f64::MAX, f64::MIN), |(l, h), v| (l.min(*v), h.max(*v)));
        assert!(hi - lo > 1e-2, "{stepping:?}: the tension never changed");
    }
}
