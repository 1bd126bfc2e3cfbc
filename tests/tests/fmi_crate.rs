//! QuadLoadPlant.fmu loaded and flown by the `fmi` crate (rust-fmi), the FMI 2 importer our
//! co-simulation master builds on.

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::fmi2::schema::Causality;
use fmi::traits::FmiImport;
use quadload_physics::Params;

fn vr(import: &Fmi2Import, name: &str) -> u32 {
    import
        .model_description()
        .model_variable_by_name(name)
        .unwrap()
        .value_reference
}

#[test]
fn the_fmi_crate_reads_the_description_and_flies_hover_and_a_flip() {
    let path = quadload_tests::fmu_path("QuadLoadPlant");
    let import: Fmi2Import =
        fmi::import::from_path(&path).expect("the fmi crate opens QuadLoadPlant.fmu");
    let md = import.model_description();
    assert_eq!(
        md.co_simulation.as_ref().unwrap().model_identifier,
        "QuadLoadPlant"
    );
    let outputs = md
        .get_model_variables()
        .filter(|v| v.causality == Causality::Output)
        .count();
    assert_eq!(outputs, 14);

    let names = [
        "y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q",
    ];
    let states: Vec<u32> = names.iter().map(|n| vr(&import, n)).collect();
    let (f1, f2, tension, slack) = (
        vr(&import, "F1"),
        vr(&import, "F2"),
        vr(&import, "T"),
        vr(&import, "cable_slack"),
    );

    // Hover from a displaced start: nothing moves.
    let p = Params::default();
    let hover = 0.5 * p.hover_thrust();
    let mut inst = import
        .instantiate_cs("hover", false, true)
        .expect("instantiate");
    inst.setup_experiment(Some(1e-6), 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.set_real(&[states[0], states[1]], &[1.0, 2.0]).unwrap();
    inst.set_real(&[f1, f2], &[hover, hover]).unwrap();
    inst.exit_initialization_mode().unwrap();
    let mut t = 0.0;
    for _ in 0..500 {
        inst.do_step(t, 0.01, true).unwrap();
        t += 0.01;
    }
    let mut x = vec![0.0; 8];
    inst.get_real(&states, &mut x).unwrap();
    let expected = [1.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    for (got, want) in x.iter().zip(expected) {
        assert!((got - want).abs() < 1e-9, "hover drifted: {x:?}");
    }
    let mut tv = [0.0];
    inst.get_real(&[tension], &mut tv).unwrap();
    assert!((tv[0] - p.m_l * p.g).abs() < 1e-12);
    inst.terminate().unwrap();

    // A flip: the cable goes slack and the slack flag says so.
    let mut inst = import
        .instantiate_cs("flip", false, false)
        .expect("instantiate");
    inst.setup_experiment(Some(1e-8), 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    let (mut t, mut slack_steps) = (0.0, 0);
    for k in 0..100 {
        let u = quadload_tests::flip_thrusts(k);
        inst.set_real(&[f1, f2], &u).unwrap();
        inst.do_step(t, 0.01, true).unwrap();
        t += 0.01;
        let mut b = [0];
        inst.get_boolean(&[slack], &mut b).unwrap();
        if b[0] != 0 {
            slack_steps += 1;
            inst.get_real(&[tension], &mut tv).unwrap();
            assert_eq!(tv[0], 0.0);
        }
    }
    assert!(slack_steps > 0, "the flip never slackened the cable");

    // FMU state through the crate: restore and repeat a step exactly.
    let saved = inst.get_fmu_state().unwrap();
    inst.do_step(t, 0.01, true).unwrap();
    let mut a = vec![0.0; 8];
    inst.get_real(&states, &mut a).unwrap();
    let _ = inst.set_fmu_state(&saved);
    inst.do_step(t, 0.01, true).unwrap();
    let mut b = vec![0.0; 8];
    inst.get_real(&states, &mut b).unwrap();
    assert_eq!(a, b);
}
