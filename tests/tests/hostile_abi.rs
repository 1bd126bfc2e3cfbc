//! The FMUs as a hostile host uses them (issue 16; the sensors and estimators of issue 26 in
//! the changed-byte test, the rest of theirs in `estimation_abi.rs`): another FMU's instances and states,
//! edited FMU-state bytes, and references or settings whose derived sizes are huge. Each
//! must give `fmi2Error` with a message, never an abort, a hang, or a silent accept.

use std::mem::ManuallyDrop;
use std::time::Instant;

use quadload_model_description::{parse, ModelInfo};
use quadload_tests::raw::{self, RawFmu, ERROR, OK};
use quadload_tests::{reseal_state, unique_position};

fn load(name: &str) -> RawFmu {
    RawFmu::packaged(name)
}

fn vr(m: &ModelInfo, name: &str) -> u32 {
    raw::value_reference(m, name)
}

fn initialized<'a>(fmu: &'a RawFmu, name: &str) -> raw::Instance<'a> {
    let i = fmu.instantiate(name);
    assert_eq!(i.setup(None, 0.0, None), OK);
    assert_eq!(i.enter_init(), OK);
    assert_eq!(i.exit_init(), OK);
    i
}

/// Every call that takes an instance, made with `c`, a pointer `fmu` never handed out.
fn calls_with_foreign_instance(fmu: &RawFmu, c: raw::Component) -> Vec<(&'static str, i32)> {
    // A real state of `fmu`, so that fmi2SetFMUstate can fail only for the instance.
    let own = fmu.instantiate("state-donor");
    let mut own_state = std::ptr::null_mut();
    assert_eq!(own.get_state(&mut own_state), OK);
    let alien = raw::Instance::foreign(fmu, c);
    let mut state = std::ptr::null_mut();
    let mut statuses = vec![
        ("fmi2DoStep", alien.do_step(0.0, 0.01)),
        ("fmi2SetReal", alien.set_real(&[0], &[1.0])),
        ("fmi2GetReal", alien.get_real(&[0]).err().unwrap_or(OK)),
        ("fmi2Reset", alien.reset()),
        ("fmi2GetFMUstate", alien.get_state(&mut state)),
        ("fmi2Terminate", alien.terminate()),
    ];
    statuses.push(("fmi2SetFMUstate", alien.set_state(own_state)));
    let mut borrowed = own_state;
    statuses.push(("fmi2FreeFMUstate", alien.free_state(&mut borrowed)));
    assert_eq!(own.free_state(&mut own_state), OK);
    assert!(
        state.is_null(),
        "no state handed out for a foreign instance"
    );
    // fmi2FreeInstance of a foreign pointer must leave it alone (checked by the caller, which
    // goes on using the instance).
    drop(ManuallyDrop::into_inner(alien));
    statuses
}

#[test]
fn instances_and_states_of_another_fmu_are_refused_unread() {
    let plant = load("QuadLoadPlant");
    let quadrotor = load("QuadrotorPlant");
    let lqr = load("LqrTracker");
    let mpc = load("MpcTracker");
    let p = initialized(&plant, "plant-alien");
    let q = initialized(&quadrotor, "quadrotor-alien");
    let l = initialized(&lqr, "lqr-alien");
    let m = initialized(&mpc, "mpc-alien");
    for (host, guest, what) in [
        (&lqr, p.c, "a plant instance passed to the LQR"),
        (&mpc, p.c, "a plant instance passed to the MPC"),
        (&mpc, l.c, "an LQR instance passed to the MPC"),
        (&lqr, m.c, "an MPC instance passed to the LQR"),
        (&plant, m.c, "an MPC instance passed to the plant"),
        (&quadrotor, p.c, "a plant instance passed to the quadrotor"),
        (&plant, q.c, "a quadrotor instance passed to the plant"),
    ] {
        for (function, status) in calls_with_foreign_instance(host, guest) {
            assert_eq!(status, ERROR, "{function} with {what}");
        }
    }
    // A pointer into the middle of an instance, and a stack address, are not instances.
    let mut local = [0u64; 64];
    for c in [
        (p.c as usize + 8) as raw::Component,
        local.as_mut_ptr() as raw::Component,
    ] {
        for (function, status) in calls_with_foreign_instance(&plant, c) {
            assert_eq!(
                status, ERROR,
                "{function} with a pointer that is no instance"
            );
        }
    }
    // The states of one FMU are not states of another, nor are instances states.
    let (mut sp, mut sl) = (std::ptr::null_mut(), std::ptr::null_mut());
    assert_eq!(p.get_state(&mut sp), OK);
    assert_eq!(l.get_state(&mut sl), OK);
    assert_eq!(m.set_state(sl), ERROR, "an LQR state restored into the MPC");
    assert_eq!(
        l.set_state(sp),
        ERROR,
        "a plant state restored into the LQR"
    );
    assert_eq!(
        q.set_state(sp),
        ERROR,
        "a plant state restored into the quadrotor"
    );
    assert_eq!(p.set_state(p.c), ERROR, "an instance restored as a state");
    assert!(
        m.serialize(sl).is_err(),
        "an LQR state serialized by the MPC"
    );
    let mut borrowed = sl;
    assert_eq!(
        m.free_state(&mut borrowed),
        ERROR,
        "the MPC freeing an LQR state"
    );
    assert!(raw::logged_error(
        "mpc-alien",
        "not a live state of this FMU"
    ));
    // Everything still works after the refusals, and the owners free their own.
    assert_eq!(p.do_step(0.0, 0.01), OK);
    assert_eq!(q.do_step(0.0, 0.01), OK);
    assert_eq!(l.do_step(0.0, 0.01), OK);
    assert_eq!(m.do_step(0.0, 0.01), OK);
    assert_eq!(l.set_state(sl), OK);
    assert_eq!(l.free_state(&mut sl), OK);
    assert_eq!(p.free_state(&mut sp), OK);
    // A freed state is not a state any more, even when a new state takes its memory (the
    // allocator hands the next state of the same size the same address).
    assert_eq!(p.set_state(sp), ERROR, "freed state is NULL now");
    let mut first = std::ptr::null_mut();
    assert_eq!(p.get_state(&mut first), OK);
    let stale = first;
    assert_eq!(p.free_state(&mut first), OK);
    let mut second = std::ptr::null_mut();
    assert_eq!(p.get_state(&mut second), OK);
    assert_eq!(p.set_state(stale), ERROR, "a freed state");
    assert_eq!(p.set_state(second), OK);
    // Only the instance that made a state frees it; freeing an instance frees its states.
    let q = initialized(&plant, "plant-other");
    let mut theirs = second;
    assert_eq!(
        q.free_state(&mut theirs),
        ERROR,
        "freed by another instance"
    );
    assert!(raw::logged_error(
        "plant-other",
        "created by another instance"
    ));
    let mut q_state = std::ptr::null_mut();
    assert_eq!(q.get_state(&mut q_state), OK);
    assert_eq!(p.set_state(q_state), OK, "another instance may restore it");
    drop(q);
    assert_eq!(p.set_state(q_state), ERROR, "freed with its instance");
    assert_eq!(p.free_state(&mut second), OK);
}

/// A serialized state of `fmu` after a few steps of `h`.
fn state_bytes(fmu: &RawFmu, name: &str, h: f64, before_init: impl Fn(&raw::Instance)) -> Vec<u8> {
    let i = fmu.instantiate(name);
    before_init(&i);
    assert_eq!(i.enter_init(), OK);
    assert_eq!(i.exit_init(), OK);
    for k in 0..5 {
        assert_eq!(i.do_step(k as f64 * h, h), OK);
    }
    let mut s = std::ptr::null_mut();
    assert_eq!(i.get_state(&mut s), OK);
    let bytes = i.serialize(s).unwrap();
    assert_eq!(i.free_state(&mut s), OK);
    bytes
}

#[test]
fn every_single_changed_byte_of_a_state_is_refused() {
    for name in [
        "QuadLoadPlant",
        "QuadrotorPlant",
        "LqrTracker",
        "MpcTracker",
        "QuadLoadSensor",
        "QuadrotorSensor",
        "QuadLoadEstimator",
        "QuadrotorEstimator",
    ] {
        let fmu = load(name);
        let bytes = state_bytes(&fmu, &format!("{name}-flip"), 0.01, |_| {});
        let reader = fmu.instantiate(&format!("{name}-reader"));
        let mut accepted = Vec::new();
        for at in 0..bytes.len() {
            for bit in [0u8, 7] {
                let mut changed = bytes.clone();
                changed[at] ^= 1 << bit;
                let mut s = std::ptr::null_mut();
                if reader.deserialize(&changed, &mut s) != ERROR || !s.is_null() {
                    accepted.push((at, bit));
                }
            }
        }
        assert!(
            accepted.is_empty(),
            "{name} accepted changed bytes at {accepted:?}"
        );
        assert!(raw::logged_error(&format!("{name}-reader"), "checksum"));
        // The original is still accepted, and an appended byte is not.
        let mut s = std::ptr::null_mut();
        assert_eq!(reader.deserialize(&bytes, &mut s), OK, "{name}");
        assert_eq!(reader.free_state(&mut s), OK);
        let mut longer = bytes.clone();
        longer.push(0);
        assert_eq!(reader.deserialize(&longer, &mut s), ERROR, "{name}");
        let mut other_version = bytes.clone();
        other_version[8] = 1;
        reseal_state(&mut other_version);
        assert_eq!(reader.deserialize(&other_version, &mut s), ERROR, "{name}");
        assert!(raw::logged_error(
            &format!("{name}-reader"),
            "format version 1"
        ));
    }
}

/// `bytes` with the field `old` (its one occurrence) replaced by `new`, checksum renewed.
fn edited(bytes: &[u8], old: &[u8], new: &[u8]) -> Vec<u8> {
    let at = unique_position(bytes, old);
    let mut out = bytes.to_vec();
    out[at..at + new.len()].copy_from_slice(new);
    reseal_state(&mut out);
    out
}

#[test]
fn restored_states_with_huge_or_invalid_fields_are_refused_quickly() {
    let mpc = load("MpcTracker");
    let md = parse(&mpc.xml).unwrap();
    let (n, dt) = (vr(&md, "N"), vr(&md, "sample_period"));
    // Distinctive values, so that each field is found once in the bytes.
    let bytes = state_bytes(&mpc, "mpc-fields", 0.0125, |i| {
        assert_eq!(i.set_integer(&[n], &[437]), OK);
        assert_eq!(i.set_real(&[dt], &[0.0125]), OK);
    });
    let horizon_at = |value: i32| edited(&bytes, &437i32.to_le_bytes(), &value.to_le_bytes());
    let period = |value: f64| edited(&bytes, &0.0125f64.to_le_bytes(), &value.to_le_bytes());
    let cases = [
        ("N = 100000", horizon_at(100_000), "N = 100000"),
        ("N = 2^31-1", horizon_at(i32::MAX), "N = 2147483647"),
        ("N = -1", horizon_at(-1), "N = -1"),
        (
            "N = 0",
            horizon_at(0),
            "N = 0: expected a horizon of 1 to 500",
        ),
        (
            "sample period 1e-12",
            period(1e-12),
            "sample_period = 1e-12",
        ),
        ("sample period NaN", period(f64::NAN), "sample_period"),
        ("sample period 1e-6", period(1e-6), "at most 100000"),
    ];
    for (k, (what, changed, message)) in cases.into_iter().enumerate() {
        // One reader per case: each message is looked for in its own log.
        let name = format!("mpc-fields-reader-{k}");
        let reader = mpc.instantiate(&name);
        let started = Instant::now();
        let mut s = std::ptr::null_mut();
        assert_eq!(reader.deserialize(&changed, &mut s), ERROR, "{what}");
        assert!(s.is_null(), "{what}");
        assert!(
            raw::logged_error(&name, message),
            "{what}: no error containing {message:?} in {:?}",
            raw::log_of(&name)
        );
        // A guard against hangs, not a speed test: building the refused schedule took minutes.
        assert!(
            started.elapsed().as_secs_f64() < 30.0,
            "{what} took {:?}",
            started.elapsed()
        );
    }
    // The LQR keeps a horizon in its state too (its default, which nothing uses): a value it
    // could never hold is refused as well.
    let lqr = load("LqrTracker");
    let lqr_bytes = state_bytes(&lqr, "lqr-fields", 0.01, |_| {});
    let lqr_mode_and_horizon = [1i32.to_le_bytes(), 20i32.to_le_bytes()].concat();
    let huge = [1i32.to_le_bytes(), i32::MAX.to_le_bytes()].concat();
    let changed = edited(&lqr_bytes, &lqr_mode_and_horizon, &huge);
    let reader = lqr.instantiate("lqr-fields-reader");
    let mut s = std::ptr::null_mut();
    assert_eq!(reader.deserialize(&changed, &mut s), ERROR);
    assert!(raw::logged_error(
        "lqr-fields-reader",
        "horizon of 1 to 500"
    ));
}

#[test]
fn references_whose_schedule_would_be_huge_are_refused_at_initialization() {
    let dir = tempfile::tempdir().unwrap();
    let header = "time,y_L,z_L,phi_L,phi_Q,dy_L,dz_L,dphi_L,dphi_Q,F1,F2,T\n";
    let hover = "0,0,0,0,0,0,0,0,0,2.8449,2.8449,0.7848";
    for (fmu_name, span) in [
        ("LqrTracker", 1e5),
        ("MpcTracker", 1e12),
        ("LqrTracker", 1e12),
    ] {
        let fmu = load(fmu_name);
        let md = parse(&fmu.xml).unwrap();
        let path = dir.path().join(format!("span-{span}.csv"));
        let end = hover.replacen('0', &span.to_string(), 1);
        std::fs::write(&path, format!("{header}{hover}\n{end}\n")).unwrap();
        let name = format!("{fmu_name}-span-{span}");
        let i = fmu.instantiate(&name);
        assert_eq!(i.enter_init(), OK);
        let path_text = path.display().to_string();
        assert_eq!(i.set_string(&[vr(&md, "reference")], &[&path_text]), OK);
        let started = Instant::now();
        assert_eq!(i.exit_init(), ERROR, "{name}");
        assert!(
            started.elapsed().as_secs_f64() < 30.0,
            "{name}: {:?}",
            started.elapsed()
        );
        assert!(
            raw::logged_error(&name, "at most 100000"),
            "{name}: {:?}",
            raw::log_of(&name)
        );
    }
    // The declared minimum sample period with the embedded 6.4 s plan: refused at once, not
    // minutes of set-up.
    let fmu = load("MpcTracker");
    let md = parse(&fmu.xml).unwrap();
    let i = fmu.instantiate("mpc-min-period");
    assert_eq!(i.enter_init(), OK);
    assert_eq!(i.set_real(&[vr(&md, "sample_period")], &[1e-6]), OK);
    let started = Instant::now();
    assert_eq!(i.exit_init(), ERROR);
    assert!(
        started.elapsed().as_secs_f64() < 30.0,
        "{:?}",
        started.elapsed()
    );
    assert!(raw::logged_error(
        "mpc-min-period",
        "use a longer sample_period"
    ));
}
