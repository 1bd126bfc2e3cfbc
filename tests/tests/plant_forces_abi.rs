//! The plant FMU's external-force inputs (`F_Ly`, `F_Lz`, `F_Qy`, `F_Qz`) through the real
//! shared library: declared as inputs starting at 0, refused when not finite, held over a
//! step as the physics core's hybrid plant holds them, a steady push on the load leans the
//! cable by the analytic angle, and reset and FMU states keep or restore them.

use quadload_model_description::{parse, Causality, ModelInfo, Start, ValueType};
use quadload_physics::integrator::Settings;
use quadload_physics::{Forces, HybridPlant, Input, Params, State};
use quadload_tests::raw::{self, Instance, RawFmu, ERROR, OK};

const FORCES: [&str; 4] = ["F_Ly", "F_Lz", "F_Qy", "F_Qz"];
const STATES: [&str; 8] = [
    "y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q",
];

fn plant() -> RawFmu {
    RawFmu::load(&quadload_tests::fmu_path("QuadLoadPlant"))
}

fn md(fmu: &RawFmu) -> ModelInfo {
    parse(&std::fs::read_to_string(fmu.extracted().join("modelDescription.xml")).unwrap()).unwrap()
}

fn vrs(md: &ModelInfo, names: &[&str]) -> Vec<u32> {
    names
        .iter()
        .map(|n| md.variable_by_name(n).unwrap().value_reference)
        .collect()
}

fn initialized<'a>(fmu: &'a RawFmu, md: &ModelInfo, name: &str, forces: &[f64; 4]) -> Instance<'a> {
    let inst = fmu.instantiate(name);
    assert_eq!(inst.set_real(&vrs(md, &FORCES), forces), OK);
    assert_eq!(inst.setup(Some(1e-8), 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    inst
}

#[test]
fn the_forces_are_real_inputs_starting_at_zero_and_refuse_non_finite_values() {
    let fmu = plant();
    let md = md(&fmu);
    for (name, vr) in FORCES.iter().zip([22, 23, 24, 25]) {
        let v = md.variable_by_name(name).unwrap();
        assert_eq!(v.value_reference, vr, "{name}");
        assert_eq!(v.value_type, ValueType::Real);
        assert_eq!(v.causality, Causality::Input);
        assert_eq!(v.start, Start::Real(0.0));
    }
    let inst = fmu.instantiate("bad-forces");
    for (name, vr) in FORCES.iter().zip(vrs(&md, &FORCES)) {
        assert_eq!(inst.get_real(&[vr]).unwrap()[0], 0.0);
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(inst.set_real(&[vr], &[bad]), ERROR, "{name} = {bad}");
        }
        assert!(raw::logged_error(
            "bad-forces",
            &format!("{name} = NaN is not a finite number")
        ));
    }
    // Refused values changed nothing; after initialization the forces are settable still.
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    let all = vrs(&md, &FORCES);
    assert_eq!(inst.get_real(&all).unwrap(), vec![0.0; 4]);
    assert_eq!(inst.set_real(&all, &[0.1, 0.2, 0.3, 0.4]), OK);
    assert_eq!(inst.set_real(&all[..1], &[f64::NAN]), ERROR);
    assert_eq!(inst.get_real(&all).unwrap(), vec![0.1, 0.2, 0.3, 0.4]);
    assert_eq!(inst.do_step(0.0, 0.01), OK);
}

/// Flies 100 steps of 0.01 s with thrusts and forces varying per step, as the FMU and as the
/// physics core's hybrid plant, the same tolerance: both must land on the same bits.
#[test]
fn forces_held_over_each_step_fly_as_the_physics_core_flies_them() {
    let fmu = plant();
    let md = md(&fmu);
    let inst = initialized(&fmu, &md, "gusty", &[0.0; 4]);
    let mut plant = HybridPlant::new(
        Params::default(),
        State::zeros(),
        0.0,
        Settings::with_tolerance(1e-8),
    );
    let (thrusts, forces) = (vrs(&md, &["F1", "F2"]), vrs(&md, &FORCES));
    let mut t = 0.0;
    let mut slack = false;
    for k in 0..100 {
        let s = (k as f64 * 0.3).sin();
        let u = [2.9 - 0.05 * s, 2.9 + 0.05 * s];
        // A gust that lifts the load beyond its weight for a while: the cable goes slack.
        let lift = if (30..45).contains(&k) { 2.5 } else { 0.0 };
        let f = [0.3 * s, lift, -0.2 * s, 0.1];
        assert_eq!(inst.set_real(&thrusts, &u), OK);
        assert_eq!(inst.set_real(&forces, &f), OK);
        assert_eq!(inst.do_step(t, 0.01), OK);
        plant.set_forces(Forces::from(f));
        plant.advance(&Input::from(u), 0.01).unwrap();
        slack |= plant.is_slack();
        t += 0.01;
        let fmu_state = inst.get_real(&vrs(&md, &STATES)).unwrap();
        let core: Vec<f64> = plant.state().iter().copied().collect();
        assert_eq!(fmu_state, core, "step {k}");
    }
    assert!(slack, "the gust slackens the cable");
}

#[test]
fn a_steady_push_on_the_load_leans_the_cable_by_the_analytic_angle() {
    // tan phi_L = F / (m_L g) for the load at rest; the quadrotor pitched by
    // tan phi_Q = F / ((m_Q + m_L) g) with thrust sqrt(F^2 + ((m_Q + m_L) g)^2) holds both.
    let fmu = plant();
    let md = md(&fmu);
    let p = Params::default();
    let push = 0.3;
    let phi_l = (push / (p.m_l * p.g)).atan();
    let phi_q = (push / (p.total_mass() * p.g)).atan();
    let thrust = push.hypot(p.total_mass() * p.g);
    let inst = fmu.instantiate("leaning");
    assert_eq!(
        inst.set_real(&vrs(&md, &["phi_L", "phi_Q"]), &[phi_l, phi_q]),
        OK
    );
    assert_eq!(
        inst.set_real(
            &vrs(&md, &["F1", "F2", "F_Ly"]),
            &[0.5 * thrust, 0.5 * thrust, push]
        ),
        OK
    );
    assert_eq!(inst.setup(Some(1e-10), 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    let tension = inst.get_real(&vrs(&md, &["T"])).unwrap()[0];
    assert!((tension - push.hypot(p.m_l * p.g)).abs() < 1e-12);
    for k in 0..200 {
        assert_eq!(inst.do_step(k as f64 * 0.01, 0.01), OK);
    }
    let x = inst.get_real(&vrs(&md, &STATES)).unwrap();
    let expected = [0.0, 0.0, phi_l, phi_q, 0.0, 0.0, 0.0, 0.0];
    for (i, (a, b)) in x.iter().zip(expected).enumerate() {
        assert!((a - b).abs() < 1e-9, "{}: {a} vs {b}", STATES[i]);
    }
    // Without the push the same start swings back toward the vertical.
    let inst = fmu.instantiate("unpushed");
    assert_eq!(
        inst.set_real(&vrs(&md, &["phi_L", "phi_Q"]), &[phi_l, phi_q]),
        OK
    );
    assert_eq!(
        inst.set_real(&vrs(&md, &["F1", "F2"]), &[0.5 * thrust, 0.5 * thrust]),
        OK
    );
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    assert_eq!(inst.do_step(0.0, 0.1), OK);
    let phi = inst.get_real(&vrs(&md, &["phi_L"])).unwrap()[0];
    assert!(phi < phi_l - 1e-3, "{phi} vs {phi_l}");
}

fn fly(inst: &Instance, md: &ModelInfo, t0: f64, steps: usize) -> Vec<f64> {
    let forces = vrs(md, &FORCES);
    let mut t = t0;
    for _ in 0..steps {
        let s = (5.0 * t).sin();
        assert_eq!(inst.set_real(&forces[..2], &[0.2 * s, 0.1 * s]), OK);
        assert_eq!(inst.do_step(t, 0.01), OK);
        t += 0.01;
    }
    inst.get_real(&vrs(md, &STATES)).unwrap()
}

#[test]
fn reset_zeroes_the_forces_and_an_fmu_state_keeps_them() {
    let fmu = plant();
    let md = md(&fmu);
    let all = vrs(&md, &FORCES);
    let quad_push = [0.0, 0.0, 0.15, -0.05];

    let reference = initialized(&fmu, &md, "reference", &quad_push);
    fly(&reference, &md, 0.0, 30);
    // The forces on the load follow fly's gust; those on the quadrotor stay as set.
    assert_eq!(reference.set_real(&all[..2], &[0.0, 0.0]), OK);
    let at_saved = reference.get_real(&all).unwrap();
    let continued = fly(&reference, &md, 0.3, 30);

    let inst = initialized(&fmu, &md, "stateful", &quad_push);
    fly(&inst, &md, 0.0, 30);
    assert_eq!(inst.set_real(&all[..2], &[0.0, 0.0]), OK);
    let mut state = std::ptr::null_mut();
    assert_eq!(inst.get_state(&mut state), OK);
    let bytes = inst.serialize(state).unwrap();
    // Other forces after the save; the restored state brings the saved ones back.
    assert_eq!(inst.set_real(&all, &[1.0, -1.0, 0.5, 0.5]), OK);
    fly(&inst, &md, 0.3, 10);
    assert_eq!(inst.set_state(state), OK);
    assert_eq!(inst.get_real(&all).unwrap(), at_saved);
    assert_eq!(fly(&inst, &md, 0.3, 30), continued);
    let other = fmu.instantiate("restored");
    let mut restored = std::ptr::null_mut();
    assert_eq!(other.deserialize(&bytes, &mut restored), OK);
    assert_eq!(other.set_state(restored), OK);
    assert_eq!(other.get_real(&all).unwrap(), at_saved);
    assert_eq!(fly(&other, &md, 0.3, 30), continued);
    // A saved force that is not a number is refused when restored.
    let push_at = quadload_tests::unique_position(&bytes, &0.15f64.to_le_bytes());
    let mut nan_force = bytes.clone();
    nan_force[push_at..push_at + 8].copy_from_slice(&f64::NAN.to_le_bytes());
    quadload_tests::reseal_state(&mut nan_force);
    let mut junk = std::ptr::null_mut();
    assert_eq!(other.deserialize(&nan_force, &mut junk), ERROR);
    assert!(junk.is_null());
    assert!(raw::logged_error("restored", "F_Qy"));

    assert_eq!(inst.reset(), OK);
    assert_eq!(
        inst.get_real(&all).unwrap(),
        vec![0.0; 4],
        "reset restores 0"
    );
    assert_eq!(inst.free_state(&mut state), OK);
    assert_eq!(other.free_state(&mut restored), OK);
}
