//! QuadLoadPlant.fmu (the project's plant) under the master with an input table: linear
//! segments and a step at a repeated time stamp between grid points. The same run is replayed
//! by hand through the `fmi` crate (inputs written out explicitly) and must agree exactly.

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::traits::FmiImport;
use quadload_master::single::{simulate, SimulateOptions};
use quadload_master::InputTable;

const TABLE: &str =
    "time,F1,F2\n0,2.8449,2.8449\n0.5,3.0,2.7\n0.755,3.0,2.7\n0.755,2.0,3.5\n1.5,2.9,2.9\n";

/// The thrusts fmpy (and the master) apply at the start of a step from `t`.
fn thrusts(t: f64) -> [f64; 2] {
    let lerp = |t0: f64, t1: f64, a: [f64; 2], b: [f64; 2]| {
        let w0 = (t1 - t) / (t1 - t0);
        let w1 = 1.0 - w0;
        [w0 * a[0] + w1 * b[0], w0 * a[1] + w1 * b[1]]
    };
    if t <= 0.0 {
        [2.8449, 2.8449]
    } else if t <= 0.5 {
        lerp(0.0, 0.5, [2.8449, 2.8449], [3.0, 2.7])
    } else if t < 0.755 - 1e-12 {
        lerp(0.5, 0.755, [3.0, 2.7], [3.0, 2.7])
    } else if t <= 1.5 {
        // after the event at 0.755: the right value
        lerp(0.755, 1.5, [2.0, 3.5], [2.9, 2.9])
    } else {
        [2.9, 2.9]
    }
}

#[test]
fn plant_with_an_input_table_matches_a_hand_written_loop() {
    let path = quadload_tests::fmu_path("QuadLoadPlant");
    let options = SimulateOptions {
        stop_time: Some(2.0),
        output_interval: Some(0.01),
        start_values: vec![
            ("m_L".into(), "0.1".into()),
            ("y_L".into(), "0.3".into()),
            ("rigid_rod".into(), "false".into()),
        ],
        input: Some(InputTable::parse_csv(TABLE, "table").unwrap()),
        ..Default::default()
    };
    let r = simulate(&path, &options).unwrap();
    assert_eq!(r.names.len(), 14);
    assert_eq!(r.names.last().unwrap(), "cable_slack");
    let times = r.time();
    // 0, 0.01, ..., 2.0 plus the event at 0.755
    assert_eq!(times.len(), 202);
    assert!(times.contains(&0.755));
    assert!((times[201] - 2.0).abs() < 1e-12);

    // The same run by hand.
    let import: Fmi2Import = fmi::import::from_path(&path).unwrap();
    let md = import.model_description();
    let vr = |n: &str| md.model_variable_by_name(n).unwrap().value_reference;
    let (f1, f2) = (vr("F1"), vr("F2"));
    let real_vrs: Vec<u32> = r.names[..13].iter().map(|n| vr(n)).collect();
    let mut inst = import.instantiate_cs("hand", false, false).unwrap();
    inst.setup_experiment(Some(1e-6), 0.0, Some(2.0)).unwrap();
    inst.set_real(&[vr("y_L"), vr("m_L")], &[0.3, 0.1]).unwrap();
    inst.set_boolean(&[vr("rigid_rod")], &[0]).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.set_real(&[f1, f2], &[2.8449, 2.8449]).unwrap();
    inst.exit_initialization_mode().unwrap();
    let mut values = vec![0.0; 13];
    let mut slack = [0];
    for (k, &t) in times.iter().enumerate() {
        if k > 0 {
            let t0 = times[k - 1];
            inst.set_real(&[f1, f2], &thrusts(t0)).unwrap();
            inst.do_step(t0, t - t0, true).unwrap();
        }
        inst.get_real(&real_vrs, &mut values).unwrap();
        inst.get_boolean(&[vr("cable_slack")], &mut slack).unwrap();
        let row = r.row(k);
        for (j, v) in values.iter().enumerate() {
            assert!(
                (row[1 + j] - v).abs() <= 1e-12,
                "t = {t}: {} = {} (master) vs {v} (by hand)",
                r.names[j],
                row[1 + j]
            );
        }
        assert_eq!(row[14], slack[0] as f64);
    }
    // m_L reached the FMU: hover tension m_L * a at t = 0
    let t0 = r.column("T").unwrap()[0];
    assert!(
        (t0 - 0.1 * (2.0 * 2.8449) / 0.6).abs() < 1e-12,
        "T(0) = {t0}"
    );
}
