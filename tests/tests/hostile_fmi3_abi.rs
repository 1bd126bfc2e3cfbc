//! The FMI 3.0 units as a hostile host uses them: NULL and foreign instances, a wrong token,
//! a relative resource path, calls in the wrong state, unknown or mistyped value references,
//! wrong counts, NULL out-arguments, non-finite or out-of-range values, Booleans that are no
//! 0 or 1, garbage state bytes, Model Exchange calls on a Co-Simulation instance. Each must
//! give `fmi3Error` with a message through the host's logger (where there is an instance to
//! log for), never an abort, and leave the instance usable.

use std::ptr;

use fmi_sys::fmi3::*;
use quadload_tests::raw3::{logged, RawFmu3, ERROR, OK};

const UNITS: [&str; 6] = [
    "QuadLoadPlant",
    "QuadrotorPlant",
    "LqrTracker",
    "MpcTracker",
    "QuadrotorLqr",
    "QuadrotorMpc",
];

struct Calls {
    enter_init: fmi3EnterInitializationModeTYPE,
    exit_init: fmi3ExitInitializationModeTYPE,
    do_step: fmi3DoStepTYPE,
    get_f64: fmi3GetFloat64TYPE,
    set_f64: fmi3SetFloat64TYPE,
    set_bool: fmi3SetBooleanTYPE,
    get_bool: fmi3GetBooleanTYPE,
    get_i64: fmi3GetInt64TYPE,
    deserialize: fmi3DeserializeFMUStateTYPE,
    set_state: fmi3SetFMUStateTYPE,
    derivatives: fmi3GetContinuousStateDerivativesTYPE,
    adjoint: fmi3GetAdjointDerivativeTYPE,
    terminate: fmi3TerminateTYPE,
    reset: fmi3ResetTYPE,
    free: fmi3FreeInstanceTYPE,
}

impl Calls {
    fn of(fmu: &RawFmu3) -> Self {
        Self {
            enter_init: fmu.function("fmi3EnterInitializationMode"),
            exit_init: fmu.function("fmi3ExitInitializationMode"),
            do_step: fmu.function("fmi3DoStep"),
            get_f64: fmu.function("fmi3GetFloat64"),
            set_f64: fmu.function("fmi3SetFloat64"),
            set_bool: fmu.function("fmi3SetBoolean"),
            get_bool: fmu.function("fmi3GetBoolean"),
            get_i64: fmu.function("fmi3GetInt64"),
            deserialize: fmu.function("fmi3DeserializeFMUState"),
            set_state: fmu.function("fmi3SetFMUState"),
            derivatives: fmu.function("fmi3GetContinuousStateDerivatives"),
            adjoint: fmu.function("fmi3GetAdjointDerivative"),
            terminate: fmu.function("fmi3Terminate"),
            reset: fmu.function("fmi3Reset"),
            free: fmu.function("fmi3FreeInstance"),
        }
    }

    unsafe fn step(&self, c: fmi3Instance, t: f64, h: f64) -> fmi3Status {
        let (mut a, mut b, mut e, mut last) = (false, false, false, 0.0);
        self.do_step.unwrap()(c, t, h, false, &mut a, &mut b, &mut e, &mut last)
    }
}

#[test]
fn null_and_foreign_instances_are_refused_unread() {
    for id in UNITS {
        let fmu = RawFmu3::packaged(id);
        let calls = Calls::of(&fmu);
        // Not a handle this library gave out: NULL, a small number, a pointer into the stack.
        let mut local = 0u64;
        for c in [
            ptr::null_mut(),
            16usize as fmi3Instance,
            (&mut local as *mut u64).cast(),
        ] {
            unsafe {
                assert_eq!(calls.step(c, 0.0, 0.01), ERROR, "{id}");
                assert_eq!(calls.exit_init.unwrap()(c), ERROR, "{id}");
                assert_eq!(calls.terminate.unwrap()(c), ERROR, "{id}");
                assert_eq!(calls.reset.unwrap()(c), ERROR, "{id}");
                let vr = [0u32];
                let mut v = [0.0];
                assert_eq!(
                    calls.get_f64.unwrap()(c, vr.as_ptr(), 1, v.as_mut_ptr(), 1),
                    ERROR
                );
                calls.free.unwrap()(c);
            }
        }
        assert_eq!(local, 0, "{id}: nothing written through a foreign pointer");
    }
}

#[test]
fn a_wrong_token_or_a_relative_resource_path_instantiates_nothing_and_says_why() {
    for id in UNITS {
        let fmu = RawFmu3::packaged(id);
        let (c, log) = fmu.instantiate(
            false,
            "{00000000-0000-0000-0000-000000000000}",
            &fmu.resources,
        );
        assert!(c.is_null(), "{id}");
        assert!(
            logged(&log, "wrong GUID"),
            "{id}: {:?}",
            log.lock().unwrap()
        );
        let (c, log) = fmu.instantiate(false, &fmu.token.clone(), "resources/");
        assert!(c.is_null(), "{id}");
        assert!(logged(&log, "not an absolute path"), "{id}");
    }
    // A tracker offers no Model Exchange.
    let fmu = RawFmu3::packaged("LqrTracker");
    let (c, log) = fmu.instantiate(true, &fmu.token.clone(), &fmu.resources);
    assert!(c.is_null());
    assert!(logged(&log, "Co-Simulation only"));
}

#[test]
fn misuse_of_a_live_instance_is_refused_with_a_message_and_leaves_it_usable() {
    for id in UNITS {
        let fmu = RawFmu3::packaged(id);
        let calls = Calls::of(&fmu);
        let (c, log) = fmu.co_simulation();
        assert!(!c.is_null(), "{id}: {:?}", log.lock().unwrap());
        let refused = |status: fmi3Status, text: &str, what: &str| {
            assert_eq!(status, ERROR, "{id}: {what}");
            assert!(
                logged(&log, text),
                "{id}: {what}: no message with \"{text}\""
            );
        };
        unsafe {
            refused(
                calls.step(c, 0.0, 0.01),
                "not allowed in state",
                "a step before initialization",
            );
            let unknown = [123_456u32];
            let mut v = [0.0f64; 2];
            refused(
                calls.get_f64.unwrap()(c, unknown.as_ptr(), 1, v.as_mut_ptr(), 1),
                "unknown value reference 123456",
                "an unknown reference",
            );
            let time = [quadload_model_description::fmi3::TIME];
            refused(
                calls.get_f64.unwrap()(c, time.as_ptr(), 1, v.as_mut_ptr(), 2),
                "nValues = 2",
                "a count that is not the references'",
            );
            refused(
                calls.get_f64.unwrap()(c, time.as_ptr(), 1, ptr::null_mut(), 1),
                "NULL",
                "a NULL value buffer",
            );
            let any = [0u32];
            refused(
                calls.get_i64.unwrap()(c, any.as_ptr(), 1, ptr::null_mut(), 1),
                "no Int64 variables",
                "a type without variables",
            );
            let f1 = [fmu.vr("F1")];
            let f_value = [f64::NAN];
            let nan_status = calls.set_f64.unwrap()(c, f1.as_ptr(), 1, f_value.as_ptr(), 1);
            // F1 is the plants' input and the trackers' output: refused as NaN or as unsettable.
            assert_eq!(nan_status, ERROR, "{id}: F1 = NaN");
            let garbage = [0x51u8; 40];
            let mut state: fmi3FMUState = ptr::null_mut();
            refused(
                calls.deserialize.unwrap()(c, garbage.as_ptr(), garbage.len(), &mut state),
                "not a serialized quadload FMU state",
                "garbage state bytes",
            );
            assert!(state.is_null(), "{id}");
            refused(
                calls.set_state.unwrap()(c, 32usize as fmi3FMUState),
                "not a live state",
                "a state handle never given out",
            );
            let mut dx = [0.0; 10];
            refused(
                calls.derivatives.unwrap()(c, dx.as_mut_ptr(), dx.len()),
                "Model Exchange",
                "a Model Exchange call on a Co-Simulation instance",
            );
            // Still usable: initialize and step.
            assert_eq!(
                calls.enter_init.unwrap()(c, false, 0.0, 0.0, true, 1.0),
                OK,
                "{id}"
            );
            assert_eq!(calls.exit_init.unwrap()(c), OK, "{id}");
            refused(
                calls.step(c, 0.5, 0.01),
                "does not match",
                "a step from another time",
            );
            refused(
                calls.step(c, 0.0, f64::INFINITY),
                "must be a finite number",
                "an infinite step",
            );
            refused(
                calls.step(c, 0.0, 2.0),
                "past the stop time",
                "a step past the stop time",
            );
            let (mut a, mut b, mut e) = (false, false, false);
            refused(
                calls.do_step.unwrap()(
                    c,
                    0.0,
                    0.01,
                    false,
                    &mut a,
                    &mut b,
                    &mut e,
                    ptr::null_mut(),
                ),
                "lastSuccessfulTime is NULL",
                "a NULL out-argument",
            );
            assert_eq!(calls.step(c, 0.0, 0.01), OK, "{id}");
            assert_eq!(calls.terminate.unwrap()(c), OK, "{id}");
            calls.free.unwrap()(c);
        }
    }
}

#[test]
fn a_boolean_byte_other_than_0_or_1_is_read_as_true_and_read_back_as_1() {
    let fmu = RawFmu3::packaged("QuadLoadPlant");
    let calls = Calls::of(&fmu);
    let (c, _log) = fmu.co_simulation();
    let rod = [fmu.vr("rigid_rod")];
    unsafe {
        // Two bytes the host wrote as "true": the Rust side never sees them as a `bool`.
        let raw = [2u8];
        let status = calls.set_bool.unwrap()(c, rod.as_ptr(), 1, raw.as_ptr().cast(), 1);
        assert_eq!(status, OK);
        let mut back = [7u8];
        let status = calls.get_bool.unwrap()(c, rod.as_ptr(), 1, back.as_mut_ptr().cast(), 1);
        assert_eq!(status, OK);
        assert_eq!(back, [1]);
        calls.free.unwrap()(c);
    }
}

#[test]
fn adjoint_derivatives_refuse_mismatched_lengths_and_foreign_references() {
    let fmu = RawFmu3::packaged("QuadLoadPlant");
    let calls = Calls::of(&fmu);
    let (c, log) = fmu.instantiate(true, &fmu.token.clone(), &fmu.resources);
    assert!(!c.is_null());
    unsafe {
        assert_eq!(
            calls.enter_init.unwrap()(c, false, 0.0, 0.0, false, 0.0),
            OK
        );
        assert_eq!(calls.exit_init.unwrap()(c), OK);
        let unknowns = [fmu.vr("der(y_L)"), fmu.vr("der(dz_L)")];
        let knowns = [fmu.vr("F1")];
        let seed = [1.0, 1.0];
        let mut out = [0.0; 1];
        let adjoint = calls.adjoint.unwrap();
        assert_eq!(
            adjoint(
                c,
                unknowns.as_ptr(),
                2,
                knowns.as_ptr(),
                1,
                seed.as_ptr(),
                1,
                out.as_mut_ptr(),
                1
            ),
            ERROR
        );
        assert!(logged(&log, "nSeed = 1 but nUnknowns = 2"));
        let boolean = [fmu.vr("rigid_rod")];
        assert_eq!(
            adjoint(
                c,
                unknowns.as_ptr(),
                2,
                boolean.as_ptr(),
                1,
                seed.as_ptr(),
                2,
                out.as_mut_ptr(),
                1
            ),
            ERROR
        );
        assert!(logged(&log, "names no Float64 variable"));
        let bad_seed = [f64::NAN, 0.0];
        assert_eq!(
            adjoint(
                c,
                unknowns.as_ptr(),
                2,
                knowns.as_ptr(),
                1,
                bad_seed.as_ptr(),
                2,
                out.as_mut_ptr(),
                1
            ),
            ERROR
        );
        assert_eq!(
            adjoint(
                c,
                unknowns.as_ptr(),
                2,
                knowns.as_ptr(),
                1,
                seed.as_ptr(),
                2,
                out.as_mut_ptr(),
                1
            ),
            OK
        );
        // d(der(dz_L))/dF1 is nonzero at hover (the thrust lifts the load through the cable): the accepted call computed something.
        assert!(out[0].abs() > 1e-3, "{out:?}");
        calls.free.unwrap()(c);
    }
}

#[test]
fn every_unit_exports_every_function_of_the_standards_header() {
    // The names from the standard's own header (as fmi-sys ships it), not from the export
    // layer: fmpy loads each function of its FMI 3.0 classes by name.
    let header = quadload_tests::fmi3::fmi3_headers().join("fmi3FunctionTypes.h");
    let text = std::fs::read_to_string(&header).unwrap();
    let names: Vec<String> = text
        .split("typedef ")
        .filter_map(|t| {
            let end = t.find("TYPE")?;
            let name = t[..end]
                .rsplit(|c: char| !c.is_ascii_alphanumeric())
                .next()?;
            name.starts_with("fmi3").then(|| name.to_string())
        })
        .collect();
    assert!(
        names.len() >= 74,
        "{} names read from {}",
        names.len(),
        header.display()
    );
    for id in UNITS {
        let fmu = RawFmu3::packaged(id);
        let missing: Vec<&String> = names
            .iter()
            .filter(|n| unsafe { fmu.lib.get::<*const ()>(format!("{n}\0").as_bytes()) }.is_err())
            .collect();
        assert!(missing.is_empty(), "{id} lacks {missing:?}");
    }
}
