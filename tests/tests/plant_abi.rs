//! QuadLoadPlant.fmu through its real shared library: the symbol table, agreement between the
//! shipped XML and the compiled value references, and every kind of bad input.

use quadload_model_description::{parse, Initial, ModelInfo, Start, ValueType};
use quadload_tests::raw::{self, RawFmu, ERROR, OK};

fn plant() -> RawFmu {
    RawFmu::load(&quadload_tests::fmu_path("QuadLoadPlant"))
}

fn md(fmu: &RawFmu) -> ModelInfo {
    parse(&fmu.xml).unwrap()
}

fn vr(md: &ModelInfo, name: &str) -> u32 {
    md.variable_by_name(name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .value_reference
}

#[test]
fn all_34_cosimulation_functions_are_exported() {
    let fmu = plant();
    let missing: Vec<&str> = raw::FMI2_CS_FUNCTIONS
        .into_iter()
        .filter(|n| !fmu.has_symbol(n))
        .collect();
    assert!(missing.is_empty(), "missing symbols: {missing:?}");
}

#[test]
fn shipped_xml_is_the_hand_written_file_and_matches_the_compiled_value_references() {
    let fmu = plant();
    assert_eq!(
        fmu.xml,
        quadload_model_description::files::PLANT,
        "the FMU must ship modelDescription/QuadLoadPlant.xml unchanged"
    );
    let md = md(&fmu);
    let inst = fmu.instantiate("xml-vs-binary");
    // Every start value of the XML is what the binary reports at the value reference the XML
    // gives, so names, references and start values cannot drift apart unnoticed.
    for v in md.variables.iter() {
        match (&v.start, v.value_type) {
            (Start::Real(x), ValueType::Real) => {
                let got = inst.get_real(&[v.value_reference]).unwrap()[0];
                assert_eq!(got, *x, "{} at vr {}", v.name, v.value_reference);
            }
            (Start::Boolean(b), ValueType::Boolean) => {
                assert_eq!(
                    inst.get_boolean(&[v.value_reference]).unwrap()[0],
                    *b,
                    "{}",
                    v.name
                );
            }
            (Start::None, ValueType::Real) => {
                assert!(inst.get_real(&[v.value_reference]).is_ok(), "{}", v.name)
            }
            (Start::None, ValueType::Boolean) => {
                assert!(inst.get_boolean(&[v.value_reference]).is_ok(), "{}", v.name)
            }
            other => panic!("unexpected variable kind {other:?}"),
        }
    }
    // Writing each settable Real at its reference changes exactly that variable.
    for v in md
        .variables
        .iter()
        .filter(|v| v.value_type == ValueType::Real && v.initial == Initial::Exact)
    {
        let others: Vec<&quadload_model_description::Variable> = md
            .variables
            .iter()
            .filter(|o| o.value_type == ValueType::Real && o.name != v.name)
            .collect();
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
            let after = inst.get_real(&[o.value_reference]).unwrap()[0];
            // Calculated outputs and locals (the derivatives, r, dr) follow what they depend on.
            let derived = o.initial == Initial::Calculated;
            if !derived {
                assert_eq!(after, *b, "setting {} changed {}", v.name, o.name);
            }
        }
    }
}

#[test]
fn value_references_of_no_variable_or_the_wrong_type_are_errors() {
    let fmu = plant();
    let md = md(&fmu);
    let inst = fmu.instantiate("unknown-vr");
    assert_eq!(inst.get_real(&[999]), Err(ERROR));
    assert!(raw::logged_error(
        "unknown-vr",
        "unknown value reference 999"
    ));
    assert_eq!(inst.set_real(&[999], &[1.0]), ERROR);
    // cable_slack is a Boolean: asking for it as a Real is an error, not a silent zero.
    let slack = vr(&md, "cable_slack");
    if md.variable(ValueType::Real, slack).is_none() {
        assert_eq!(inst.get_real(&[slack]), Err(ERROR));
    }
    assert_eq!(inst.get_integer(&[0]), ERROR);
}

#[test]
fn instantiate_refuses_a_wrong_guid_an_unknown_type_and_a_bad_resource_location() {
    let fmu = plant();
    let guid = fmu.guid.clone();
    let uri = fmu.resource_uri();
    assert!(fmu
        .instantiate_with(
            Some("wrong-guid"),
            1,
            Some("{00000000-0000-0000-0000-000000000000}"),
            Some(&uri)
        )
        .is_none());
    assert!(raw::logged_error("wrong-guid", "wrong GUID"));
    assert!(fmu
        .instantiate_with(Some("as-me"), 0, Some(&guid), Some(&uri))
        .is_some());
    assert!(fmu
        .instantiate_with(Some("as-type-7"), 7, Some(&guid), Some(&uri))
        .is_none());
    assert!(raw::logged_error(
        "as-type-7",
        "supports Co-Simulation and Model Exchange (fmuType = 7 requested"
    ));
    assert!(fmu
        .instantiate_with(Some("bad-uri"), 1, Some(&guid), Some("http://example/x"))
        .is_none());
    assert!(raw::logged_error("bad-uri", "not a file: URI"));
    assert!(fmu
        .instantiate_with(None, 1, Some(&guid), Some(&uri))
        .is_none());
    assert!(fmu
        .instantiate_with(Some("no-guid"), 1, None, Some(&uri))
        .is_none());
    // Every spelling of a file URI that hosts send is accepted, percent-escapes decoded.
    let dir = fmu.extracted();
    let path = dir.join("resources").display().to_string();
    for u in [
        format!("file://{path}"),
        format!("file:{path}"),
        format!("file://{}", path.replace('/', "//")),
        format!("file://{}", path.replace(' ', "%20")),
    ] {
        assert!(
            fmu.instantiate_with(Some("uri-ok"), 1, Some(&guid), Some(&u))
                .is_some(),
            "{u}"
        );
    }
    assert!(fmu
        .instantiate_with(Some("no-resources"), 1, Some(&guid), None)
        .is_some());
}

#[test]
fn a_null_instance_is_an_error_everywhere_and_nothing_crashes() {
    let fmu = plant();
    for (name, status) in fmu.null_component_status() {
        assert_eq!(status, ERROR, "{name}(NULL)");
    }
}

#[test]
fn non_finite_and_out_of_range_values_are_refused_with_a_message() {
    let fmu = plant();
    let md = md(&fmu);
    let inst = fmu.instantiate("bad-values");
    let f1 = vr(&md, "F1");
    assert_eq!(inst.set_real(&[f1], &[f64::NAN]), ERROR);
    assert!(raw::logged_error(
        "bad-values",
        "F1 = NaN is not a finite number"
    ));
    assert_eq!(inst.set_real(&[f1], &[f64::INFINITY]), ERROR);
    assert_eq!(
        inst.set_real(&[vr(&md, "y_L")], &[f64::NEG_INFINITY]),
        ERROR
    );
    for name in ["m_Q", "m_L", "l", "J_Q", "l_Q"] {
        assert_eq!(inst.set_real(&[vr(&md, name)], &[0.0]), ERROR, "{name} = 0");
        assert_eq!(
            inst.set_real(&[vr(&md, name)], &[-1.0]),
            ERROR,
            "{name} = -1"
        );
        assert!(raw::logged_error("bad-values", name));
    }
    assert_eq!(inst.set_real(&[vr(&md, "rtol")], &[1.0]), ERROR);
    // The refused values changed nothing: the instance still initializes with its defaults.
    assert_eq!(inst.get_real(&[vr(&md, "m_L")]).unwrap()[0], 0.08);
    assert_eq!(inst.get_real(&[f1]).unwrap()[0], 2.8449);
    assert_eq!(inst.setup(None, 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    assert_eq!(inst.do_step(0.0, 0.01), OK);
}

#[test]
fn bad_steps_and_communication_points_are_errors() {
    let fmu = plant();
    let inst = fmu.instantiate("bad-steps");
    assert_eq!(
        inst.do_step(0.0, 0.01),
        ERROR,
        "doStep before initialization"
    );
    assert!(raw::logged_error(
        "bad-steps",
        "not allowed in state \"instantiated\""
    ));
    assert_eq!(inst.exit_init(), ERROR, "exit before enter");
    assert_eq!(inst.setup(Some(-1.0), 0.0, None), ERROR);
    assert_eq!(inst.setup(Some(1e-6), 0.0, Some(10.0)), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(
        inst.setup(Some(1e-6), 0.0, None),
        ERROR,
        "setup in initialization mode"
    );
    assert_eq!(inst.exit_init(), OK);
    assert_eq!(inst.do_step(0.0, 0.0), ERROR);
    assert!(raw::logged_error(
        "bad-steps",
        "communicationStepSize 0 must be"
    ));
    assert_eq!(inst.do_step(0.0, -0.01), ERROR);
    assert_eq!(inst.do_step(0.0, f64::NAN), ERROR);
    assert_eq!(
        inst.do_step(0.5, 0.01),
        ERROR,
        "communication point ahead of the FMU"
    );
    assert!(raw::logged_error(
        "bad-steps",
        "does not match the FMU's time"
    ));
    assert_eq!(inst.do_step(0.0, 10.5), ERROR, "past the stop time");
    // Communication points that drift by round-off are accepted.
    let mut t = 0.0;
    for _ in 0..100 {
        assert_eq!(inst.do_step(t, 0.1 / 3.0), OK);
        t += 0.1 / 3.0;
    }
    let t_fmu = inst.last_successful_time().unwrap();
    assert!(
        (t_fmu - t).abs() < 1e-12,
        "FMU time {t_fmu} vs master time {t}"
    );
    let md = md(&fmu);
    assert_eq!(
        inst.set_real(&[vr(&md, "m_L")], &[0.1]),
        ERROR,
        "fixed parameter after initialization"
    );
    assert!(raw::logged_error(
        "bad-steps",
        "cannot be set in state \"step complete\""
    ));
    assert_eq!(
        inst.set_real(&[vr(&md, "y_L")], &[1.0]),
        ERROR,
        "state output after initialization"
    );
    assert_eq!(inst.set_debug_logging(true, &["noSuchCategory"]), ERROR);
    assert_eq!(inst.set_debug_logging(true, &["logEvents"]), OK);
    // Asking for no derivatives is no error; bad requests are in plant_me_abi.rs.
    assert_eq!(inst.directional_derivative(), OK);
    assert_eq!(inst.terminate(), OK);
    assert_eq!(inst.do_step(t, 0.01), ERROR, "doStep after terminate");
}

#[test]
fn a_refused_tolerance_changes_nothing_and_the_library_keeps_serving() {
    let fmu = plant();
    let md = md(&fmu);
    let inst = fmu.instantiate("bad-init");
    // The host's tolerance is refused by the call that gives it (as the quadrotor's), and
    // the instance keeps its own.
    assert_eq!(inst.setup(Some(2.0), 0.0, None), ERROR);
    assert!(raw::logged_error(
        "bad-init",
        "integrator tolerance 2 must be a number in (0, 1)"
    ));
    // Every parameter write is checked, so initialization finds a consistent set.
    assert_eq!(inst.setup(None, 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    // The same library keeps serving new instances.
    let ok = fmu.instantiate("after-bad-init");
    assert_eq!(ok.set_real(&[vr(&md, "m_L")], &[0.1]), OK);
    assert_eq!(ok.enter_init(), OK);
    assert_eq!(ok.exit_init(), OK);
}

/// Runs a swinging maneuver and returns the final states.
fn fly(inst: &raw::Instance, md: &ModelInfo, t0: f64, steps: usize) -> Vec<f64> {
    let (f1, f2) = (vr(md, "F1"), vr(md, "F2"));
    let states: Vec<u32> = [
        "y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q",
    ]
    .iter()
    .map(|n| vr(md, n))
    .collect();
    let mut t = t0;
    for _ in 0..steps {
        let d = 0.02 * (3.0 * t).cos();
        assert_eq!(inst.set_real(&[f1, f2], &[2.9 - d, 2.9 + d]), OK);
        assert_eq!(inst.do_step(t, 0.01), OK);
        t += 0.01;
    }
    inst.get_real(&states).unwrap()
}

fn initialized<'a>(fmu: &'a RawFmu, md: &ModelInfo, name: &str, m_l: f64) -> raw::Instance<'a> {
    let inst = fmu.instantiate(name);
    assert_eq!(inst.set_real(&[vr(md, "m_L")], &[m_l]), OK);
    assert_eq!(inst.setup(Some(1e-8), 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    inst
}

#[test]
fn instances_side_by_side_share_nothing() {
    let fmu = plant();
    let md = md(&fmu);
    let alone_a = fly(&initialized(&fmu, &md, "alone-a", 0.08), &md, 0.0, 100);
    let alone_b = fly(&initialized(&fmu, &md, "alone-b", 0.2), &md, 0.0, 100);
    assert_ne!(alone_a, alone_b);
    let a = initialized(&fmu, &md, "pair-a", 0.08);
    let b = initialized(&fmu, &md, "pair-b", 0.2);
    let mut t = 0.0;
    let mut last = (Vec::new(), Vec::new());
    for _ in 0..100 {
        last = (fly(&a, &md, t, 1), fly(&b, &md, t, 1));
        t += 0.01;
    }
    assert_eq!(last.0, alone_a);
    assert_eq!(last.1, alone_b);
}

#[test]
fn reset_and_fmu_state_restore_reproduce_runs_bit_for_bit() {
    let fmu = plant();
    let md = md(&fmu);
    let fresh_instance = initialized(&fmu, &md, "fresh", 0.08);
    fly(&fresh_instance, &md, 0.0, 50);
    // The second half starts from t = 0.5 exactly, as the restored runs below do.
    let fresh = fly(&fresh_instance, &md, 0.5, 50);

    let inst = initialized(&fmu, &md, "reused", 0.3);
    fly(&inst, &md, 0.0, 50);
    assert_eq!(inst.reset(), OK);
    assert_eq!(
        inst.get_real(&[vr(&md, "m_L")]).unwrap()[0],
        0.08,
        "reset restores start values"
    );
    assert_eq!(inst.setup(Some(1e-8), 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    fly(&inst, &md, 0.0, 50);
    assert_eq!(fly(&inst, &md, 0.5, 50), fresh);

    // Save at t = 0.5, fly on, come back, fly on again.
    let inst = initialized(&fmu, &md, "stateful", 0.08);
    fly(&inst, &md, 0.0, 50);
    let mut state = std::ptr::null_mut();
    assert_eq!(inst.get_state(&mut state), OK);
    let bytes = inst.serialize(state).unwrap();
    let first = fly(&inst, &md, 0.5, 50);
    assert_eq!(first, fresh);
    assert_eq!(inst.set_state(state), OK);
    assert_eq!(fly(&inst, &md, 0.5, 50), fresh);
    // Through serialization, into another instance.
    let other = fmu.instantiate("restored");
    let mut restored = std::ptr::null_mut();
    assert_eq!(other.deserialize(&bytes, &mut restored), OK);
    assert_eq!(other.set_state(restored), OK);
    assert_eq!(fly(&other, &md, 0.5, 50), fresh);
    assert_eq!(other.free_state(&mut restored), OK);
    assert!(restored.is_null());
    // Garbage and truncated bytes are refused.
    let mut junk = std::ptr::null_mut();
    assert_eq!(other.deserialize(b"not a state", &mut junk), ERROR);
    assert_eq!(
        other.deserialize(&bytes[..bytes.len() - 3], &mut junk),
        ERROR
    );
    assert!(junk.is_null());
    // A state whose time is not a number is refused when restored, not at a later step: the
    // time field is the last f64 near 0.5 in the bytes (the optional step sizes follow it).
    let time_at = (0..bytes.len() - 8)
        .rev()
        .find(|&i| {
            let t = f64::from_le_bytes(bytes[i..i + 8].try_into().unwrap());
            (t - 0.5).abs() < 1e-9
        })
        .expect("the plant's time in its state");
    let mut nan_time = bytes.clone();
    nan_time[time_at..time_at + 8].copy_from_slice(&f64::NAN.to_le_bytes());
    assert_eq!(
        other.deserialize(&nan_time, &mut junk),
        ERROR,
        "the checksum"
    );
    quadload_tests::reseal_state(&mut nan_time);
    assert_eq!(
        other.deserialize(&nan_time, &mut junk),
        ERROR,
        "the time itself"
    );
    let last = raw::log_of("restored").pop().expect("a logged error");
    assert!(
        last.message.contains("NaN") && !last.message.contains("checksum"),
        "{last:?}"
    );
    assert!(junk.is_null());
    assert_eq!(inst.free_state(&mut state), OK);
}

#[test]
fn switches_are_logged_when_events_are_enabled() {
    let fmu = plant();
    let md = md(&fmu);
    let inst = initialized(&fmu, &md, "event-log", 0.08);
    assert_eq!(inst.set_debug_logging(true, &["logEvents"]), OK);
    let (f1, f2) = (vr(&md, "F1"), vr(&md, "F2"));
    let slack = vr(&md, "cable_slack");
    let mut t = 0.0;
    let mut seen_slack = false;
    for k in 0..100 {
        let u = quadload_tests::flip_thrusts(k);
        assert_eq!(inst.set_real(&[f1, f2], &u), OK);
        assert_eq!(inst.do_step(t, 0.01), OK);
        seen_slack |= inst.get_boolean(&[slack]).unwrap()[0];
        t += 0.01;
    }
    assert!(seen_slack);
    let log = raw::log_of("event-log");
    assert!(
        log.iter()
            .any(|m| m.category == "logEvents" && m.message.contains("goes slack")),
        "{log:?}"
    );
    assert!(
        log.iter().any(|m| m.message.contains("taut again")),
        "{log:?}"
    );
}
