//! Measurement noise in the tracker FMUs through their real shared libraries: the noise
//! parameters, closed loops with the plant FMUs whose commands differ from the noiseless ones
//! but stay within the thrust limits and keep tracking, the noise reproduced by a reset and
//! by a restored FMU state, seeds that differ, zero deviations that change nothing, and bad
//! deviations refused with the parameter's name.

use quadload_model_description::ModelInfo;
use quadload_tests::raw::{self, Instance, RawFmu, ERROR, OK};

const SIGMAS: [&str; 4] = [
    "sigma_position",
    "sigma_angle",
    "sigma_velocity",
    "sigma_rate",
];

fn load(name: &str) -> RawFmu {
    RawFmu::packaged(name)
}

fn md(f: &RawFmu) -> ModelInfo {
    f.description()
}

fn vr(m: &ModelInfo, name: &str) -> u32 {
    raw::value_reference(m, name)
}

/// The plant, the controllers, the states the controllers measure (the tracked position first).
const FAMILIES: [(&str, [&str; 2], &[&str]); 2] = [
    (
        "QuadLoadPlant",
        ["LqrTracker", "MpcTracker"],
        &[
            "y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q",
        ],
    ),
    (
        "QuadrotorPlant",
        ["QuadrotorLqr", "QuadrotorMpc"],
        &["y", "z", "phi", "dy", "dz", "dphi"],
    ),
];

/// Sets the noise parameters between entering and leaving initialization.
fn set_noise(c: &Instance, m: &ModelInfo, sigma: [f64; 4], seed: i32) {
    let vrs: Vec<u32> = SIGMAS.iter().map(|n| vr(m, n)).collect();
    assert_eq!(c.set_real(&vrs, &sigma), OK);
    assert_eq!(c.set_integer(&[vr(m, "noise_seed")], &[seed]), OK);
}

struct Flight {
    commands: Vec<f64>,
    /// The mean distance of the plant's tracked point from the reference over the last second.
    late_error: f64,
}

/// A closed loop (Gauss-Seidel: the controller first) over `seconds` of the embedded
/// reference, with the controller's noise set; `reset_first` resets the controller once
/// after a first initialization and flies with the reset instance.
fn fly(
    plant: &RawFmu,
    controller: &RawFmu,
    states: &[&str],
    name: &str,
    (sigma, seed): ([f64; 4], i32),
    seconds: f64,
    reset_first: bool,
) -> Flight {
    let (pm, cm) = (md(plant), md(controller));
    let p = plant.instantiate(&format!("{name}-plant"));
    let c = controller.instantiate(name);
    if reset_first {
        assert_eq!(c.enter_init(), OK);
        set_noise(&c, &cm, [0.3, 0.3, 0.3, 0.3], seed.wrapping_add(1));
        assert_eq!(c.exit_init(), OK);
        assert_eq!(c.reset(), OK);
    }
    let p_states: Vec<u32> = states.iter().map(|s| vr(&pm, s)).collect();
    let c_states: Vec<u32> = states.iter().map(|s| vr(&cm, s)).collect();
    for i in [&p, &c] {
        assert_eq!(i.setup(Some(1e-8), 0.0, None), OK);
        assert_eq!(i.enter_init(), OK);
    }
    set_noise(&c, &cm, sigma, seed);
    assert_eq!(p.exit_init(), OK);
    assert_eq!(c.set_real(&c_states, &p.get_real(&p_states).unwrap()), OK);
    assert_eq!(c.exit_init(), OK, "{:?}", raw::log_of(name));
    let (f, pf) = (
        [vr(&cm, "F1"), vr(&cm, "F2")],
        [vr(&pm, "F1"), vr(&pm, "F2")],
    );
    let position_ref = [
        vr(&cm, &format!("{}_ref", states[0])),
        vr(&cm, &format!("{}_ref", states[1])),
    ];
    let h = 0.01;
    let steps = (seconds / h).round() as usize;
    let mut commands = Vec::new();
    let mut late_error = 0.0;
    for k in 0..steps {
        let t = k as f64 * h;
        let x = p.get_real(&p_states).unwrap();
        assert_eq!(c.set_real(&c_states, &x), OK);
        let u = c.get_real(&f).unwrap();
        commands.extend(&u);
        assert_eq!(p.set_real(&pf, &u), OK);
        assert_eq!(c.do_step(t, h), OK, "{:?}", raw::log_of(name));
        assert_eq!(p.do_step(t, h), OK);
        if k + 100 >= steps {
            let (x, r) = (
                p.get_real(&p_states[..2]).unwrap(),
                c.get_real(&position_ref).unwrap(),
            );
            late_error += (x[0] - r[0]).hypot(x[1] - r[1]) / 100.0;
        }
    }
    Flight {
        commands,
        late_error,
    }
}

#[test]
fn noisy_measurements_change_the_commands_within_bounds_and_reproducibly() {
    // Millimetres, milliradians, millimetres per second: a good sensor's noise. (Ten times as
    // much made the LQR's thrusts chatter until the plant refused a step as Zeno behaviour of
    // the cable; physics/tests/contact.rs keeps that state, which now settles.)
    let noisy = [0.001, 0.001, 0.003, 0.005];
    for (plant, controllers, states) in FAMILIES {
        let plant = load(plant);
        for name in controllers {
            let c = load(name);
            let m = md(&c);
            for s in SIGMAS {
                let v = m.variable_by_name(s).unwrap();
                assert_eq!(
                    v.start,
                    quadload_model_description::Start::Real(0.0),
                    "{name}"
                );
            }
            let seconds = 4.0;
            let clean = fly(
                &plant,
                &c,
                states,
                &format!("{name}-clean"),
                ([0.0; 4], 0),
                seconds,
                false,
            );
            // Zero deviations with any seed: the noiseless controller, to the bit.
            let seeded = fly(
                &plant,
                &c,
                states,
                &format!("{name}-seeded"),
                ([0.0; 4], 99),
                seconds,
                false,
            );
            assert_eq!(clean.commands, seeded.commands, "{name}");
            let a = fly(
                &plant,
                &c,
                states,
                &format!("{name}-a"),
                (noisy, 1),
                seconds,
                false,
            );
            let again = fly(
                &plant,
                &c,
                states,
                &format!("{name}-again"),
                (noisy, 1),
                seconds,
                true,
            );
            let other = fly(
                &plant,
                &c,
                states,
                &format!("{name}-other"),
                (noisy, 2),
                seconds,
                false,
            );
            assert_eq!(
                a.commands, again.commands,
                "{name}: reset reproduces the noise"
            );
            assert_ne!(a.commands, clean.commands, "{name}: the noise shows");
            assert_ne!(a.commands, other.commands, "{name}: seeds differ");
            // Bounded: inside the thrust limits (0, 5.7 N), and the load still tracked.
            for u in a.commands.iter().chain(&other.commands) {
                assert!((0.0..=5.7 + 1e-9).contains(u), "{name}: command {u}");
            }
            let largest_change = a
                .commands
                .iter()
                .zip(&clean.commands)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            assert!(largest_change > 1e-3, "{name}: {largest_change}");
            assert!(
                a.late_error < 0.05 && clean.late_error < 0.01,
                "{name}: position error {} (noisy), {} (clean)",
                a.late_error,
                clean.late_error
            );
        }
    }
}

#[test]
fn a_restored_fmu_state_continues_with_the_same_noise() {
    let (_, [_, mpc], states) = FAMILIES[0];
    let fmu = load(mpc);
    let m = md(&fmu);
    let c_states: Vec<u32> = states.iter().map(|s| vr(&m, s)).collect();
    let f = [vr(&m, "F1"), vr(&m, "F2")];
    let run = |i: &Instance, k0: usize, n: usize| -> Vec<f64> {
        let mut out = Vec::new();
        for k in k0..k0 + n {
            let x: Vec<f64> = (0..states.len())
                .map(|s| 0.01 * ((k + s) as f64).sin())
                .collect();
            assert_eq!(i.set_real(&c_states, &x), OK);
            out.extend(i.get_real(&f).unwrap());
            assert_eq!(i.do_step(k as f64 * 0.01, 0.01), OK);
        }
        out
    };
    let c = fmu.instantiate("noisy-state");
    assert_eq!(c.enter_init(), OK);
    set_noise(&c, &m, [0.01, 0.01, 0.02, 0.05], 5);
    assert_eq!(c.exit_init(), OK);
    run(&c, 0, 10);
    let mut s = std::ptr::null_mut();
    assert_eq!(c.get_state(&mut s), OK);
    let bytes = c.serialize(s).unwrap();
    let continued = run(&c, 10, 20);
    assert_eq!(c.set_state(s), OK);
    assert_eq!(run(&c, 10, 20), continued);
    let d = fmu.instantiate("noisy-restored");
    let mut s2 = std::ptr::null_mut();
    assert_eq!(d.deserialize(&bytes, &mut s2), OK);
    assert_eq!(d.set_state(s2), OK);
    assert_eq!(run(&d, 10, 20), continued);
    assert_eq!(
        d.get_real(&[vr(&m, "sigma_rate")]).unwrap()[0],
        0.05,
        "the parameters are in the state"
    );
    assert_eq!(c.free_state(&mut s), OK);
    assert_eq!(d.free_state(&mut s2), OK);
}

#[test]
fn negative_or_non_finite_deviations_are_refused_naming_the_parameter() {
    for (_, controllers, _) in FAMILIES {
        for name in controllers {
            let fmu = load(name);
            let m = md(&fmu);
            for sigma in SIGMAS {
                let instance = format!("{name}-{sigma}");
                let c = fmu.instantiate(&instance);
                assert_eq!(c.enter_init(), OK);
                assert_eq!(c.set_real(&[vr(&m, sigma)], &[f64::NAN]), ERROR);
                assert!(raw::logged_error(&instance, sigma), "{name}: {sigma} NaN");
                assert_eq!(c.set_real(&[vr(&m, sigma)], &[-0.1]), OK);
                assert_eq!(c.exit_init(), ERROR);
                assert!(
                    raw::logged_error(&instance, &format!("{sigma} = -0.1")),
                    "{name}: {:?}",
                    raw::log_of(&instance)
                );
            }
        }
    }
}
