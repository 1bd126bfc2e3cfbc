//! QuadrotorPlant.fmu (the plain planar quadrotor, no load) through its real shared library:
//! the symbol table and the shipped description; hover, free fall and a maneuver against
//! closed forms and the physics core's RK4; reset and FMU states bit for bit; and every kind
//! of bad input refused with `fmi2Error` and a message.

use quadload_model_description::{parse, Causality, Initial, ModelInfo, Start, ValueType};
use quadload_physics::quadrotor::{idx, QuadrotorParams, QuadrotorState};
use quadload_physics::rk4::vehicle_step;
use quadload_physics::{Input, Vehicle};
use quadload_tests::raw::{self, RawFmu, ERROR, OK};
use quadload_tests::{reseal_state, unique_position};

const H: f64 = 0.01;

fn quadrotor() -> RawFmu {
    RawFmu::load(&quadload_tests::fmu_path("QuadrotorPlant"))
}

fn md(fmu: &RawFmu) -> ModelInfo {
    parse(&fmu.xml).unwrap()
}

fn vr(md: &ModelInfo, name: &str) -> u32 {
    md.variable_by_name(name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .value_reference
}

/// The value references of the six states, in the physics core's order.
fn state_vrs(md: &ModelInfo) -> Vec<u32> {
    QuadrotorParams::STATE_NAMES
        .iter()
        .map(|n| vr(md, n))
        .collect()
}

fn input_vrs(md: &ModelInfo) -> [u32; 2] {
    [vr(md, "F1"), vr(md, "F2")]
}

/// An initialized instance: `start` values set before initialization, tolerance `tol`.
fn initialized<'a>(
    fmu: &'a RawFmu,
    md: &ModelInfo,
    name: &str,
    tol: Option<f64>,
    start: &[(&str, f64)],
) -> raw::Instance<'a> {
    let inst = fmu.instantiate(name);
    for (n, v) in start {
        assert_eq!(inst.set_real(&[vr(md, n)], &[*v]), OK, "{n} = {v}");
    }
    assert_eq!(inst.setup(tol, 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    inst
}

fn state_of(inst: &raw::Instance, md: &ModelInfo) -> QuadrotorState {
    QuadrotorState::from_column_slice(&inst.get_real(&state_vrs(md)).unwrap())
}

/// Thrusts at time `t` of a maneuver around hover: a pitching moment that reverses, over a
/// collective thrust that breathes.
fn maneuver(t: f64) -> [f64; 2] {
    let hover = QuadrotorParams::default().hover_input()[0];
    let common = 1.0 * (3.0 * t).sin();
    let moment = 0.05 * (7.0 * t).cos();
    [hover + common - moment, hover + common + moment]
}

/// `steps` communication steps of length `h` from step `k0`, the maneuver's thrusts at each
/// step's start held over it; the state after each.
fn fly_steps(
    inst: &raw::Instance,
    md: &ModelInfo,
    h: f64,
    k0: usize,
    steps: usize,
) -> Vec<QuadrotorState> {
    (k0..k0 + steps)
        .map(|k| {
            let t = k as f64 * h;
            assert_eq!(inst.set_real(&input_vrs(md), &maneuver(t)), OK);
            assert_eq!(inst.do_step(t, h), OK, "step {k}");
            state_of(inst, md)
        })
        .collect()
}

/// [`fly_steps`] at the usual 10 ms.
fn fly(inst: &raw::Instance, md: &ModelInfo, k0: usize, steps: usize) -> Vec<QuadrotorState> {
    fly_steps(inst, md, H, k0, steps)
}

/// The physics core's RK4 over the same held thrusts as [`fly_steps`], with `substeps` RK4
/// steps per communication step.
fn rk4_reference(x0: QuadrotorState, h: f64, steps: usize, substeps: usize) -> Vec<QuadrotorState> {
    let p = QuadrotorParams::default();
    let mut x = x0;
    (0..steps)
        .map(|k| {
            let u = Input::from(maneuver(k as f64 * h));
            for _ in 0..substeps {
                x = vehicle_step(&p, &x, &u, h / substeps as f64);
            }
            x
        })
        .collect()
}

fn worst_error(a: &[QuadrotorState], b: &[QuadrotorState]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(a, b)| (a - b).amax())
        .fold(0.0, f64::max)
}

#[test]
fn all_34_functions_are_exported_and_the_shipped_xml_is_the_hand_written_one() {
    let fmu = quadrotor();
    let missing: Vec<&str> = raw::FMI2_CS_FUNCTIONS
        .into_iter()
        .filter(|n| !fmu.has_symbol(n))
        .collect();
    assert!(missing.is_empty(), "missing symbols: {missing:?}");
    assert_eq!(
        fmu.xml,
        quadload_model_description::files::QUADROTOR,
        "the FMU must ship modelDescription/QuadrotorPlant.xml unchanged"
    );
    let md = md(&fmu);
    assert_ne!(
        md.guid,
        parse(quadload_model_description::files::PLANT)
            .unwrap()
            .guid
    );
    assert!(md.can_get_and_set_fmu_state && md.can_serialize_fmu_state);
    let inst = fmu.instantiate("xml-vs-binary");
    // Every start value of the XML is what the binary reports at the reference the XML gives.
    for v in md.variables.iter() {
        assert_eq!(v.value_type, ValueType::Real, "{}", v.name);
        let got = inst.get_real(&[v.value_reference]).unwrap()[0];
        match v.start {
            Start::Real(x) => assert_eq!(got, x, "{} at vr {}", v.name, v.value_reference),
            Start::None => assert!(got.is_finite(), "{}", v.name),
            ref other => panic!("{}: unexpected start {other:?}", v.name),
        }
    }
    // Writing each settable Real changes exactly that variable (and the outputs derived
    // from it: the thrust and the moment).
    for v in md.variables.iter().filter(|v| v.initial == Initial::Exact) {
        let others: Vec<_> = md.variables.iter().filter(|o| o.name != v.name).collect();
        let before: Vec<f64> = others
            .iter()
            .map(|o| inst.get_real(&[o.value_reference]).unwrap()[0])
            .collect();
        let new_value = if v.name == "rtol" { 1e-5 } else { 0.123 };
        assert_eq!(
            inst.set_real(&[v.value_reference], &[new_value]),
            OK,
            "{}",
            v.name
        );
        assert_eq!(inst.get_real(&[v.value_reference]).unwrap()[0], new_value);
        for (o, b) in others.iter().zip(&before) {
            let derived = o.causality == Causality::Output && o.initial == Initial::Calculated;
            if !derived {
                let after = inst.get_real(&[o.value_reference]).unwrap()[0];
                assert_eq!(after, *b, "setting {} changed {}", v.name, o.name);
            }
        }
    }
    // The thrust and the moment follow the inputs and the arm at once.
    let inst = fmu.instantiate("thrust-and-moment");
    assert_eq!(inst.set_real(&input_vrs(&md), &[1.0, 1.75]), OK);
    assert_eq!(inst.set_real(&[vr(&md, "l_Q")], &[0.25]), OK);
    let fm = inst.get_real(&[vr(&md, "F"), vr(&md, "M")]).unwrap();
    assert_eq!(fm, [2.75, 0.25 * 0.75]);
}

#[test]
fn hover_holds_exactly() {
    let fmu = quadrotor();
    let md = md(&fmu);
    let p = QuadrotorParams::default();
    for (y, z) in [(0.0, 0.0), (1.5, -2.0)] {
        // The start inputs are the hover thrusts: nothing but the position is set.
        let inst = initialized(&fmu, &md, "hover", Some(1e-6), &[("y", y), ("z", z)]);
        let hover = p.hover_state(y, z);
        assert_eq!(state_of(&inst, &md), hover);
        let fm = inst.get_real(&[vr(&md, "F"), vr(&md, "M")]).unwrap();
        assert_eq!(fm, [p.m_q * p.g, 0.0]);
        for k in 0..1000 {
            assert_eq!(inst.do_step(k as f64 * H, H), OK);
            assert_eq!(state_of(&inst, &md), hover, "step {k}");
        }
    }
}

#[test]
fn free_fall_follows_the_closed_form_to_the_integrators_tolerance() {
    let fmu = quadrotor();
    let md = md(&fmu);
    let g = QuadrotorParams::default().g;
    // Tilted, moving and spinning, rotors off: a parabola and a constant pitch rate.
    let (y0, z0, phi0, dy0, dz0, dphi0) = (0.3, 2.0, 0.4, 1.0, 2.0, -3.0);
    let start = [
        ("y", y0),
        ("z", z0),
        ("phi", phi0),
        ("dy", dy0),
        ("dz", dz0),
        ("dphi", dphi0),
        ("F1", 0.0),
        ("F2", 0.0),
    ];
    // Steps of varying length: the FMU declares canHandleVariableCommunicationStepSize.
    let steps = [H, 0.023, 0.005, 0.1];
    for tol in [1e-3, 1e-6, 1e-10] {
        let inst = initialized(&fmu, &md, "free-fall", Some(tol), &start);
        let mut t = 0.0;
        for k in 0..100 {
            let h = steps[k % steps.len()];
            assert_eq!(inst.do_step(t, h), OK);
            t += h;
            let want = [
                y0 + dy0 * t,
                z0 + dz0 * t - 0.5 * g * t * t,
                phi0 + dphi0 * t,
                dy0,
                dz0 - g * t,
                dphi0,
            ];
            let got = state_of(&inst, &md);
            for (i, name) in QuadrotorParams::STATE_NAMES.iter().enumerate() {
                let err = (got[i] - want[i]).abs();
                assert!(
                    err <= tol * want[i].abs().max(1.0),
                    "tol {tol:e}, t = {t}: {name} = {} against {} (error {err:e})",
                    got[i],
                    want[i]
                );
            }
        }
    }
}

#[test]
fn a_maneuver_matches_the_physics_cores_rk4_with_small_steps() {
    let fmu = quadrotor();
    let md = md(&fmu);
    let x0 = QuadrotorState::from([0.2, 1.0, 0.05, -0.1, 0.3, 0.2]);
    let start: Vec<(&str, f64)> = QuadrotorParams::STATE_NAMES
        .iter()
        .copied()
        .zip(x0.iter().copied())
        .collect();
    // 3 s at 10 ms against RK4 at 0.1 ms, whose error (order 4) is near rounding here.
    let reference = rk4_reference(x0, H, 300, 100);
    let peak = |i: usize| reference.iter().map(|x| x[i].abs()).fold(0.0, f64::max);
    assert!(
        peak(idx::PHI) > 0.3 && peak(idx::Y) > 0.5,
        "test design: the maneuver must pitch and travel (phi {}, y {})",
        peak(idx::PHI),
        peak(idx::Y)
    );
    let inst = initialized(&fmu, &md, "maneuver", Some(1e-6), &start);
    let worst = worst_error(&fly(&inst, &md, 0, 300), &reference);
    // Each 10 ms step bounds the integrator's own step, which is then far more accurate
    // than the tolerance asks.
    assert!(worst <= 1e-9, "worst state error {worst:e}");
    // With 0.25 s communication steps the integrator's step follows the tolerance: the
    // error follows it down.
    let (h, steps) = (0.25, 12);
    let reference = rk4_reference(x0, h, steps, 2500);
    let mut worst_of = Vec::new();
    for tol in [1e-3, 1e-6, 1e-9] {
        let inst = initialized(&fmu, &md, "maneuver-long-steps", Some(tol), &start);
        let worst = worst_error(&fly_steps(&inst, &md, h, 0, steps), &reference);
        assert!(
            worst <= 100.0 * tol,
            "tol {tol:e}: worst state error {worst:e}"
        );
        worst_of.push(worst);
    }
    // (Not in proportion: at 1e-3 the step-size control already keeps well inside it.)
    assert!(
        worst_of[0] > worst_of[1] && worst_of[1] > worst_of[2] && worst_of[2] < worst_of[0] / 1e3,
        "a tighter tolerance must come closer: {worst_of:?}"
    );
}

#[test]
fn reset_reproduces_a_run_bit_for_bit() {
    let fmu = quadrotor();
    let md = md(&fmu);
    let fresh = fly(
        &initialized(&fmu, &md, "fresh", Some(1e-8), &[]),
        &md,
        0,
        100,
    );
    let inst = initialized(
        &fmu,
        &md,
        "reused",
        None,
        &[("m_Q", 0.6), ("rtol", 1e-3), ("y", 0.3), ("dphi", 1.0)],
    );
    let first = fly(&inst, &md, 0, 100);
    assert_ne!(first, fresh, "test design: the runs must differ");
    assert_eq!(inst.reset(), OK);
    for (name, start) in [("m_Q", 0.5), ("rtol", 1e-6), ("y", 0.0), ("dphi", 0.0)] {
        assert_eq!(
            inst.get_real(&[vr(&md, name)]).unwrap()[0],
            start,
            "reset restores the start value of {name}"
        );
    }
    assert_eq!(inst.setup(Some(1e-8), 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    assert_eq!(fly(&inst, &md, 0, 100), fresh);
}

#[test]
fn fmu_states_and_their_serialization_reproduce_the_continuation_bit_for_bit() {
    let fmu = quadrotor();
    let md = md(&fmu);
    let inst = initialized(&fmu, &md, "stateful", Some(1e-8), &[]);
    fly(&inst, &md, 0, 50);
    let at_save = state_of(&inst, &md);
    let mut state = std::ptr::null_mut();
    assert_eq!(inst.get_state(&mut state), OK);
    let bytes = inst.serialize(state).unwrap();
    let first = fly(&inst, &md, 50, 50);
    assert_eq!(inst.set_state(state), OK);
    assert_eq!(state_of(&inst, &md), at_save);
    assert!((inst.last_successful_time().unwrap() - 50.0 * H).abs() < 1e-12);
    assert_eq!(fly(&inst, &md, 50, 50), first);
    // Through serialization, into another instance that was never initialized.
    let other = fmu.instantiate("restored");
    let mut restored = std::ptr::null_mut();
    assert_eq!(other.deserialize(&bytes, &mut restored), OK);
    assert_eq!(other.set_state(restored), OK);
    assert_eq!(state_of(&other, &md), at_save);
    assert_eq!(fly(&other, &md, 50, 50), first);
    // Serialized again, the restored state gives the same bytes.
    assert_eq!(other.serialize(restored).unwrap(), bytes);
    assert_eq!(other.free_state(&mut restored), OK);
    assert!(restored.is_null());
    assert_eq!(inst.free_state(&mut state), OK);
    // A state taken before initialization restores an instance that initializes as new.
    let before = fmu.instantiate("before-init");
    assert_eq!(before.set_real(&[vr(&md, "z")], &[3.0]), OK);
    let mut early = std::ptr::null_mut();
    assert_eq!(before.get_state(&mut early), OK);
    let early_bytes = before.serialize(early).unwrap();
    let late = initialized(&fmu, &md, "late", None, &[]);
    let mut s = std::ptr::null_mut();
    assert_eq!(late.deserialize(&early_bytes, &mut s), OK);
    assert_eq!(late.set_state(s), OK);
    assert_eq!(late.do_step(0.0, H), ERROR, "restored to instantiated");
    assert_eq!(late.enter_init(), OK);
    assert_eq!(late.exit_init(), OK);
    assert_eq!(late.get_real(&[vr(&md, "z")]).unwrap()[0], 3.0);
    assert_eq!(late.free_state(&mut s), OK);
    assert_eq!(before.free_state(&mut early), OK);
}

#[test]
fn edited_foreign_and_broken_states_are_refused_with_the_field_named() {
    let fmu = quadrotor();
    let md = md(&fmu);
    // Distinctive values, so that each field occurs once in the bytes.
    let inst = initialized(
        &fmu,
        &md,
        "to-edit",
        None,
        &[("m_Q", 0.4375), ("y", 0.8125), ("F2", 2.0625)],
    );
    assert_eq!(inst.do_step(0.0, H), OK);
    let mut state = std::ptr::null_mut();
    assert_eq!(inst.get_state(&mut state), OK);
    let bytes = inst.serialize(state).unwrap();
    assert_eq!(inst.free_state(&mut state), OK);
    let reader = fmu.instantiate("state-reader");
    let edited = |old: f64, new: f64| {
        let at = unique_position(&bytes, &old.to_le_bytes());
        let mut out = bytes.clone();
        out[at..at + 8].copy_from_slice(&new.to_le_bytes());
        out
    };
    let mut unsealed = edited(0.4375, 0.0);
    let mut s = std::ptr::null_mut();
    assert_eq!(reader.deserialize(&unsealed, &mut s), ERROR);
    assert!(raw::logged_error("state-reader", "checksum"));
    reseal_state(&mut unsealed);
    for (what, mut changed, message) in [
        ("m_Q = 0", unsealed, "parameter m_Q = 0 is invalid"),
        (
            "m_Q = -1",
            edited(0.4375, -1.0),
            "parameter m_Q = -1 is invalid",
        ),
        (
            "y = NaN",
            edited(0.8125, f64::NAN),
            "the initial state y is NaN",
        ),
        (
            "F2 = inf",
            edited(2.0625, f64::INFINITY),
            "the input F2 is inf",
        ),
    ] {
        reseal_state(&mut changed);
        assert_eq!(reader.deserialize(&changed, &mut s), ERROR, "{what}");
        assert!(s.is_null(), "{what}");
        assert!(
            raw::logged_error("state-reader", message),
            "{what}: no error containing {message:?} in {:?}",
            raw::log_of("state-reader")
        );
    }
    // The flight's own state: its y moved off 0.8125 by the step, so found by value.
    let y_now = inst.get_real(&[vr(&md, "y")]).unwrap()[0];
    let mut nan_flight = bytes.clone();
    let at = unique_position(&bytes, &y_now.to_le_bytes());
    nan_flight[at..at + 8].copy_from_slice(&f64::NAN.to_le_bytes());
    reseal_state(&mut nan_flight);
    assert_eq!(reader.deserialize(&nan_flight, &mut s), ERROR);
    assert!(raw::logged_error("state-reader", "the state y is NaN"));
    // Garbage, truncated, longer, and another FMU's state.
    assert_eq!(reader.deserialize(b"not a state", &mut s), ERROR);
    assert_eq!(reader.deserialize(&bytes[..bytes.len() - 3], &mut s), ERROR);
    let mut longer = bytes.clone();
    longer.insert(bytes.len() - 4, 0);
    reseal_state(&mut longer);
    assert_eq!(reader.deserialize(&longer, &mut s), ERROR);
    assert!(raw::logged_error("state-reader", "trailing bytes"));
    let plant = RawFmu::load(&quadload_tests::fmu_path("QuadLoadPlant"));
    let p = plant.instantiate("plant-state");
    let mut ps = std::ptr::null_mut();
    assert_eq!(p.get_state(&mut ps), OK);
    let plant_bytes = p.serialize(ps).unwrap();
    assert_eq!(reader.deserialize(&plant_bytes, &mut s), ERROR);
    assert!(raw::logged_error("state-reader", "belongs to another FMU"));
    assert_eq!(
        reader.set_state(ps),
        ERROR,
        "a plant state is no quadrotor state"
    );
    assert_eq!(p.free_state(&mut ps), OK);
    assert!(s.is_null());
    // The original still restores.
    assert_eq!(reader.deserialize(&bytes, &mut s), OK);
    assert_eq!(reader.free_state(&mut s), OK);
}

#[test]
fn bad_values_are_refused_with_a_message_naming_the_variable_and_its_range() {
    let fmu = quadrotor();
    let md = md(&fmu);
    let name = "bad-values";
    let inst = fmu.instantiate(name);
    for (variable, value, message) in [
        ("F1", f64::NAN, "F1 = NaN is not a finite number"),
        ("F2", f64::INFINITY, "F2 = inf is not a finite number"),
        ("y", f64::NEG_INFINITY, "y = -inf is not a finite number"),
        ("dphi", f64::NAN, "dphi = NaN is not a finite number"),
        (
            "m_Q",
            0.0,
            "parameter m_Q = 0 is invalid: expected a finite number > 0",
        ),
        ("m_Q", -0.5, "m_Q = -0.5 is below its minimum 0"),
        (
            "J_Q",
            0.0,
            "parameter J_Q = 0 is invalid: expected a finite number > 0",
        ),
        (
            "l_Q",
            0.0,
            "parameter l_Q = 0 is invalid: expected a finite number > 0",
        ),
        ("g", -9.81, "g = -9.81 is below its minimum 0"),
        ("g", f64::NAN, "g = NaN is not a finite number"),
        ("rtol", 1.0, "rtol = 1 is above its maximum 0.1"),
        (
            "rtol",
            0.0,
            "rtol = 0 is below its minimum 0.00000000000001",
        ),
        ("F", 1.0, "cannot be set"),
        ("M", 1.0, "cannot be set"),
    ] {
        assert_eq!(
            inst.set_real(&[vr(&md, variable)], &[value]),
            ERROR,
            "{variable} = {value}"
        );
        assert!(
            raw::logged_error(name, message),
            "{variable} = {value}: no error containing {message:?} in {:?}",
            raw::log_of(name)
        );
    }
    assert_eq!(inst.get_real(&[999]), Err(ERROR));
    assert!(raw::logged_error(name, "unknown value reference 999"));
    assert_eq!(inst.set_real(&[999], &[1.0]), ERROR);
    assert_eq!(inst.get_integer(&[0]), ERROR);
    assert_eq!(inst.get_boolean(&[0]), Err(ERROR));
    // An experiment tolerance the integrator cannot use is refused where it is given.
    assert_eq!(inst.setup(Some(2.0), 0.0, None), ERROR);
    assert!(raw::logged_error(
        name,
        "integrator tolerance 2 must be a number in (0, 1)"
    ));
    assert_eq!(inst.setup(Some(-1.0), 0.0, None), ERROR);
    // The refused values changed nothing: the instance initializes with its start values.
    for v in md.variables.iter() {
        if let Start::Real(x) = v.start {
            assert_eq!(
                inst.get_real(&[v.value_reference]).unwrap()[0],
                x,
                "{}",
                v.name
            );
        }
    }
    assert_eq!(inst.setup(None, 0.0, Some(1.0)), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    assert_eq!(inst.do_step(0.0, H), OK);
    // After initialization: fixed parameters and the initial state are not settable, the
    // inputs are, and the steps are checked.
    assert_eq!(inst.set_real(&[vr(&md, "m_Q")], &[0.6]), ERROR);
    assert!(raw::logged_error(
        name,
        "cannot be set in state \"step complete\""
    ));
    assert_eq!(inst.set_real(&[vr(&md, "z")], &[1.0]), ERROR);
    assert_eq!(inst.set_real(&input_vrs(&md), &[2.0, 2.5]), OK);
    for (t, h, message) in [
        (H, 0.0, "communicationStepSize 0 must be"),
        (H, -H, "communicationStepSize -0.01 must be"),
        (H, f64::NAN, "communicationStepSize NaN must be"),
        (0.5, H, "does not match the FMU's time"),
        (H, 2.0, "goes past the stop time"),
    ] {
        assert_eq!(inst.do_step(t, h), ERROR, "doStep({t}, {h})");
        assert!(raw::logged_error(name, message), "{message}");
    }
    assert_eq!(inst.do_step(H, H), OK, "the refused steps changed nothing");
    assert_eq!(inst.directional_derivative(), ERROR);
    assert_eq!(inst.set_debug_logging(true, &["noSuchCategory"]), ERROR);
    assert!(raw::logged_error(
        name,
        "unknown log category \"noSuchCategory\""
    ));
    assert_eq!(inst.terminate(), OK);
    assert_eq!(inst.do_step(2.0 * H, H), ERROR, "doStep after terminate");
}

#[test]
fn instantiation_errors_null_instances_and_failed_integrations_are_errors_not_crashes() {
    let fmu = quadrotor();
    let md = md(&fmu);
    let uri = fmu.resource_uri();
    let plant_guid = parse(quadload_model_description::files::PLANT)
        .unwrap()
        .guid;
    assert!(fmu
        .instantiate_with(Some("wrong-guid"), 1, Some(&plant_guid), Some(&uri))
        .is_none());
    assert!(raw::logged_error("wrong-guid", "wrong GUID"));
    assert!(fmu
        .instantiate_with(Some("as-me"), 0, Some(&fmu.guid), Some(&uri))
        .is_none());
    assert!(raw::logged_error("as-me", "Co-Simulation only"));
    assert!(fmu
        .instantiate_with(None, 1, Some(&fmu.guid), Some(&uri))
        .is_none());
    for (function, status) in fmu.null_component_status() {
        assert_eq!(status, ERROR, "{function}(NULL)");
    }
    // Thrusts whose sum overflows: the integration fails with a message and the instance
    // is in the error state; the library keeps serving others.
    let inst = initialized(&fmu, &md, "overflow", None, &[]);
    assert_eq!(inst.set_real(&input_vrs(&md), &[1e308, 1e308]), OK);
    assert_eq!(inst.do_step(0.0, H), ERROR);
    assert!(
        raw::logged_error("overflow", "integration from t = 0 failed"),
        "{:?}",
        raw::log_of("overflow")
    );
    assert_eq!(inst.do_step(0.0, H), ERROR, "no step after an error");
    let after = initialized(&fmu, &md, "after-overflow", None, &[]);
    assert_eq!(after.do_step(0.0, H), OK);
}

#[test]
fn instances_side_by_side_share_nothing() {
    let fmu = quadrotor();
    let md = md(&fmu);
    let light = [("m_Q", 0.5)];
    let heavy = [("m_Q", 0.7)];
    let alone_a = fly(
        &initialized(&fmu, &md, "alone-a", None, &light),
        &md,
        0,
        100,
    );
    let alone_b = fly(
        &initialized(&fmu, &md, "alone-b", None, &heavy),
        &md,
        0,
        100,
    );
    assert_ne!(alone_a, alone_b);
    let a = initialized(&fmu, &md, "pair-a", None, &light);
    let b = initialized(&fmu, &md, "pair-b", None, &heavy);
    let (mut pa, mut pb) = (Vec::new(), Vec::new());
    for k in 0..100 {
        pa.extend(fly(&a, &md, k, 1));
        pb.extend(fly(&b, &md, k, 1));
    }
    assert_eq!(pa, alone_a);
    assert_eq!(pb, alone_b);
}

#[test]
fn log_events_name_the_tolerance_and_the_integrators_steps() {
    let fmu = quadrotor();
    let md = md(&fmu);
    let inst = fmu.instantiate("events");
    assert_eq!(inst.set_debug_logging(true, &["logEvents"]), OK);
    assert_eq!(inst.setup(Some(1e-7), 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    fly(&inst, &md, 0, 3);
    let log = raw::log_of("events");
    let events: Vec<&str> = log
        .iter()
        .filter(|m| m.category == "logEvents")
        .map(|m| m.message.as_str())
        .collect();
    assert!(
        events[0].contains("rtol = atol = 1e-7 (from fmi2SetupExperiment)"),
        "{events:?}"
    );
    assert_eq!(events.len(), 4, "{events:?}");
    assert!(
        events[3].starts_with("t = 0.030000000: ")
            && events[3].ends_with("rejected Dormand-Prince steps"),
        "{events:?}"
    );
}
