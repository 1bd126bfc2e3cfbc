//! A restored tracker continues bit for bit as the original, whichever way it was restored
//! and however often: each tracker FMU of both vehicles in a closed loop with its plant FMU,
//! under rotor limits tight enough that the MPC's QPs have active bounds (and, for the load
//! vehicle, the corridor's obstacle rows), saved mid-flight. The original's continuation
//! (commands, held outputs, the QP's path and iterations at every step) is compared to the
//! bit with the continuations after `fmi2SetFMUstate`, after `fmi2DeSerializeFMUstate` into
//! the same instance and into instances that were only instantiated or initialized with
//! other parameters, and with a host that rolls back every step (saves, steps, restores,
//! steps again), through FMU states and through their bytes.

use quadload_model_description::ModelInfo;
use quadload_tests::raw::{self, FmuState, Instance, RawFmu, OK};

const H: f64 = 0.01;

struct Family {
    plant: &'static str,
    trackers: [&'static str; 2],
    states: &'static [&'static str],
    /// Rotor limit of the tight flights (N): below the reference's peak thrust.
    tight_f_max: f64,
    /// Outputs recorded besides `F1`, `F2` (the MPC adds its QP's).
    outputs: &'static [&'static str],
    /// The MPC's pitch bound, and a value that its QPs reach.
    pitch_bound: (&'static str, f64),
}

const LOAD: Family = Family {
    plant: "QuadLoadPlant",
    trackers: ["LqrTracker", "MpcTracker"],
    states: &[
        "y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q",
    ],
    tight_f_max: 3.6,
    outputs: &[
        "tracking_error",
        "y_L_ref",
        "z_L_ref",
        "load_force_y",
        "load_mass_error",
    ],
    pitch_bound: ("phi_Q_max", 0.3),
};

const QUADROTOR: Family = Family {
    plant: "QuadrotorPlant",
    trackers: ["QuadrotorLqr", "QuadrotorMpc"],
    states: &["y", "z", "phi", "dy", "dz", "dphi"],
    tight_f_max: 2.9,
    outputs: &["tracking_error", "y_ref", "z_ref", "force_y", "mass_error"],
    pitch_bound: ("phi_max", 0.03),
};

fn vrs(md: &ModelInfo, names: &[&str]) -> Vec<u32> {
    names.iter().map(|n| raw::value_reference(md, n)).collect()
}

/// A plant and tracker in a loop (Gauss-Seidel, the tracker first).
struct Loop<'a> {
    plant: Instance<'a>,
    tracker: Instance<'a>,
    plant_states: Vec<u32>,
    tracker_states: Vec<u32>,
    plant_thrusts: Vec<u32>,
    /// `F1`, `F2` and the family's outputs; the MPC's integers.
    reals: Vec<u32>,
    integers: Vec<u32>,
}

impl Loop<'_> {
    /// Step `k` with the tracker `tracker`: what it output, to the bit.
    fn step_with(&self, tracker: &Instance, k: usize) -> Vec<u64> {
        let t = k as f64 * H;
        let x = self.plant.get_real(&self.plant_states).unwrap();
        assert_eq!(tracker.set_real(&self.tracker_states, &x), OK);
        let mut out: Vec<u64> = tracker
            .get_real(&self.reals)
            .unwrap()
            .iter()
            .map(|v| v.to_bits())
            .collect();
        if !self.integers.is_empty() {
            out.extend(
                tracker
                    .get_integers(&self.integers)
                    .unwrap()
                    .iter()
                    .map(|&i| i as u64),
            );
        }
        let u = tracker.get_real(&self.reals[..2]).unwrap();
        assert_eq!(self.plant.set_real(&self.plant_thrusts, &u), OK);
        assert_eq!(tracker.do_step(t, H), OK);
        assert_eq!(self.plant.do_step(t, H), OK);
        out
    }

    fn fly(&self, tracker: &Instance, ks: std::ops::Range<usize>) -> Vec<Vec<u64>> {
        ks.map(|k| self.step_with(tracker, k)).collect()
    }
}

fn initialize(i: &Instance, md: &ModelInfo, parameters: &[(&str, f64)]) {
    assert_eq!(i.setup(None, 0.0, None), OK);
    assert_eq!(i.enter_init(), OK);
    for (name, value) in parameters {
        assert_eq!(i.set_real(&vrs(md, &[name]), &[*value]), OK, "{name}");
    }
}

#[test]
fn restored_trackers_continue_bit_for_bit_under_active_constraints() {
    let (save, end) = (120, 220);
    for family in [&LOAD, &QUADROTOR] {
        let plant_fmu = RawFmu::packaged(family.plant);
        let pm = plant_fmu.description();
        for tracker in family.trackers {
            let fmu = RawFmu::packaged(tracker);
            let md = fmu.description();
            let is_mpc = md.variable_by_name("qp_path").is_some();
            let tight = [("F_max", family.tight_f_max)];
            let mut setups = vec![(tracker.to_string(), tight.to_vec())];
            if is_mpc {
                let bounded = vec![tight[0], family.pitch_bound];
                setups.push((format!("{tracker}-pitch"), bounded));
            }
            for (name, parameters) in setups {
                let name = name.as_str();
                let mut reals = vec!["F1", "F2"];
                reals.extend(family.outputs);
                let integers: &[&str] = if is_mpc {
                    &["qp_path", "qp_iterations", "fallback_count"]
                } else {
                    &[]
                };
                let l = Loop {
                    plant: plant_fmu.instantiate(&format!("{name}-plant")),
                    tracker: fmu.instantiate(&format!("{name}-original")),
                    plant_states: vrs(&pm, family.states),
                    tracker_states: vrs(&md, family.states),
                    plant_thrusts: vrs(&pm, &["F1", "F2"]),
                    reals: vrs(&md, &reals),
                    integers: vrs(&md, integers),
                };
                assert_eq!(l.plant.setup(None, 0.0, None), OK);
                assert_eq!(l.plant.enter_init(), OK);
                assert_eq!(l.plant.exit_init(), OK);
                initialize(&l.tracker, &md, &parameters);
                let x = l.plant.get_real(&l.plant_states).unwrap();
                assert_eq!(l.tracker.set_real(&l.tracker_states, &x), OK);
                assert_eq!(l.tracker.exit_init(), OK);
                let before = l.fly(&l.tracker, 0..save);
                let (mut plant_saved, mut saved): (FmuState, FmuState) =
                    (std::ptr::null_mut(), std::ptr::null_mut());
                assert_eq!(l.plant.get_state(&mut plant_saved), OK);
                assert_eq!(l.tracker.get_state(&mut saved), OK);
                let bytes = l.tracker.serialize(saved).unwrap();
                let original = l.fly(&l.tracker, save..end);
                if is_mpc {
                    // The tight limits make the QPs' bounds active: the fast paths beyond the
                    // unconstrained one solve some samples.
                    let paths: Vec<u64> = before
                        .iter()
                        .chain(&original)
                        .map(|o| o[reals.len()])
                        .collect();
                    let count = |p: u64| paths.iter().filter(|&&q| q == p).count();
                    eprintln!(
                        "{name}: samples by QP path 0 to 5: {:?}",
                        (0..6).map(count).collect::<Vec<_>>()
                    );
                    assert!(
                        paths.iter().any(|&p| (1..=4).contains(&p)),
                        "{name}: no sample with an active constraint: {paths:?}"
                    );
                }
                let restart_plant = || assert_eq!(l.plant.set_state(plant_saved), OK);
                // 1. fmi2SetFMUstate.
                restart_plant();
                assert_eq!(l.tracker.set_state(saved), OK);
                assert_eq!(
                    l.fly(&l.tracker, save..end),
                    original,
                    "{name}: after setFMUstate"
                );
                // 2. The bytes, into the same instance.
                restart_plant();
                let mut read: FmuState = std::ptr::null_mut();
                assert_eq!(l.tracker.deserialize(&bytes, &mut read), OK);
                assert_eq!(l.tracker.set_state(read), OK);
                assert_eq!(
                    l.fly(&l.tracker, save..end),
                    original,
                    "{name}: after deSerializeFMUstate"
                );
                assert_eq!(l.tracker.free_state(&mut read), OK);
                // 3. Into an instance only instantiated, and one initialized otherwise.
                let fresh = fmu.instantiate(&format!("{name}-fresh"));
                let other = fmu.instantiate(&format!("{name}-other"));
                initialize(&other, &md, &[("F_max", 5.7)]);
                assert_eq!(other.exit_init(), OK);
                for (what, reader) in [("an instantiated", &fresh), ("another initialized", &other)]
                {
                    restart_plant();
                    let mut s: FmuState = std::ptr::null_mut();
                    assert_eq!(reader.deserialize(&bytes, &mut s), OK);
                    assert_eq!(reader.set_state(s), OK);
                    assert_eq!(
                        l.fly(reader, save..end),
                        original,
                        "{name}: deserialized into {what} instance"
                    );
                    assert_eq!(reader.free_state(&mut s), OK);
                }
                // 4. A host that rolls back every step: the step taken again after restoring is
                // the original's, and so is the flight (every 5th rollback through the bytes).
                restart_plant();
                assert_eq!(l.tracker.set_state(saved), OK);
                let mut step_saved: FmuState = std::ptr::null_mut();
                let mut plant_step: FmuState = std::ptr::null_mut();
                for (i, k) in (save..end).enumerate() {
                    assert_eq!(l.tracker.get_state(&mut step_saved), OK);
                    assert_eq!(l.plant.get_state(&mut plant_step), OK);
                    let first = l.step_with(&l.tracker, k);
                    if i % 5 == 0 {
                        let step_bytes = l.tracker.serialize(step_saved).unwrap();
                        assert_eq!(l.tracker.deserialize(&step_bytes, &mut step_saved), OK);
                    }
                    assert_eq!(l.tracker.set_state(step_saved), OK);
                    assert_eq!(l.plant.set_state(plant_step), OK);
                    let again = l.step_with(&l.tracker, k);
                    assert_eq!(again, first, "{name}: step {k} after a rollback");
                    assert_eq!(
                        again, original[i],
                        "{name}: step {k} of the rolled-back flight"
                    );
                }
                for (i, mut s) in [
                    (&l.tracker, saved),
                    (&l.tracker, step_saved),
                    (&l.plant, plant_saved),
                    (&l.plant, plant_step),
                ] {
                    assert_eq!(i.free_state(&mut s), OK);
                }
            }
        }
    }
}

/// Where the MPC's warm start sits in serialized bytes (it ends the model's payload, before
/// the checksum): the position of its count and the count, found as the one count `c` whose
/// `4 c` bytes of rows end the payload.
fn warm_start_at(bytes: &[u8]) -> (usize, usize) {
    let end = bytes.len() - 4;
    let u32_at = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
    (0..64)
        .filter(|c| end >= 4 + 4 * c && u32_at(end - 4 - 4 * c) == *c)
        .map(|c| (end - 4 - 4 * c, c))
        .max_by_key(|&(_, c)| c)
        .expect("a warm start ends the state")
}

#[test]
fn forged_warm_starts_are_refused_with_the_row_named() {
    let plant_fmu = RawFmu::packaged(LOAD.plant);
    let fmu = RawFmu::packaged("MpcTracker");
    let (pm, md) = (plant_fmu.description(), fmu.description());
    let l = Loop {
        plant: plant_fmu.instantiate("forged-plant"),
        tracker: fmu.instantiate("forged-original"),
        plant_states: vrs(&pm, LOAD.states),
        tracker_states: vrs(&md, LOAD.states),
        plant_thrusts: vrs(&pm, &["F1", "F2"]),
        reals: vrs(&md, &["F1", "F2"]),
        integers: vrs(&md, &["qp_path"]),
    };
    assert_eq!(l.plant.enter_init(), OK);
    assert_eq!(l.plant.exit_init(), OK);
    initialize(&l.tracker, &md, &[("F_max", LOAD.tight_f_max)]);
    assert_eq!(l.tracker.exit_init(), OK);
    // Fly until a sample leaves a warm start of two rows or more.
    let mut bytes = Vec::new();
    for k in 0..300 {
        l.step_with(&l.tracker, k);
        let mut s: FmuState = std::ptr::null_mut();
        assert_eq!(l.tracker.get_state(&mut s), OK);
        bytes = l.tracker.serialize(s).unwrap();
        assert_eq!(l.tracker.free_state(&mut s), OK);
        if warm_start_at(&bytes).1 >= 2 {
            break;
        }
    }
    let (at, count) = warm_start_at(&bytes);
    assert!(count >= 2, "no sample left a warm start of two rows");
    let row = |k: usize| at + 4 + 4 * k;
    let edit = |at: usize, value: u32| {
        let mut out = bytes.clone();
        out[at..at + 4].copy_from_slice(&value.to_le_bytes());
        quadload_tests::reseal_state(&mut out);
        out
    };
    let first = u32::from_le_bytes(bytes[row(0)..row(0) + 4].try_into().unwrap());
    let reader = fmu.instantiate("forged-reader");
    initialize(&reader, &md, &[("F_max", LOAD.tight_f_max)]);
    assert_eq!(reader.exit_init(), OK);
    for (what, forged, message) in [
        (
            "a row beyond the QP",
            edit(row(count - 1), 999_999),
            "names row 999999",
        ),
        ("a row twice", edit(row(count - 1), first), "twice"),
        (
            "a huge count",
            edit(at, u32::MAX),
            "a warm start of 4294967295 QP rows",
        ),
    ] {
        let mut s: FmuState = std::ptr::null_mut();
        assert_eq!(reader.deserialize(&forged, &mut s), raw::ERROR, "{what}");
        assert!(s.is_null(), "{what}");
        assert!(
            raw::logged_error("forged-reader", message),
            "{what}: no error containing {message:?} in {:?}",
            raw::log_of("forged-reader")
        );
    }
    // The state as saved restores.
    let mut s: FmuState = std::ptr::null_mut();
    assert_eq!(reader.deserialize(&bytes, &mut s), OK);
    assert_eq!(reader.free_state(&mut s), OK);
}
