//! QuadLoadPlant.fmu's Model Exchange interface and its directional derivatives, through the
//! real shared library: a host written here (classic RK4 with bisection on the event
//! indicators) flies the cable slack and taut again and lands where the physics core's
//! hybrid plant lands; every directional derivative equals central differences of what the
//! C API returns, in both modes, in ME and CS; and every ill-timed or ill-sized call is
//! refused with a message.

use quadload_model_description::{parse, ModelInfo};
use quadload_physics::integrator::Settings;
use quadload_physics::{HybridPlant, Input, Params, State};
use quadload_tests::raw::{self, Instance, RawFmu, ERROR, OK};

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

const NX: usize = 10;
const NZ: usize = 2;

/// The value references of the continuous states, in `fmi2GetContinuousStates` order.
fn state_vrs(md: &ModelInfo) -> Vec<u32> {
    md.continuous_states
        .iter()
        .map(|s| md.variables[s.state].value_reference)
        .collect()
}

fn derivative_vrs(md: &ModelInfo) -> Vec<u32> {
    md.continuous_states
        .iter()
        .map(|s| md.variables[s.derivative].value_reference)
        .collect()
}

/// An ME instance initialized at `x0` (taut state) with input `u`, in continuous-time mode.
fn me_instance<'a>(
    fmu: &'a RawFmu,
    md: &ModelInfo,
    name: &str,
    x0: &[f64; 8],
    u: [f64; 2],
) -> Instance<'a> {
    let inst = fmu.instantiate_me(name);
    let names = [
        "y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q",
    ];
    let vrs: Vec<u32> = names.iter().map(|n| vr(md, n)).collect();
    assert_eq!(inst.set_real(&vrs, x0), OK);
    assert_eq!(inst.set_real(&[vr(md, "F1"), vr(md, "F2")], &u), OK);
    assert_eq!(inst.setup(None, 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    let info = inst.new_discrete_states().unwrap();
    assert_eq!(info.new_discrete_states_needed, 0);
    assert_eq!(inst.enter_continuous_time_mode(), OK);
    inst
}

#[test]
fn all_model_exchange_and_co_simulation_functions_are_exported() {
    let fmu = plant();
    let missing: Vec<&str> = raw::FMI2_ME_FUNCTIONS
        .into_iter()
        .chain(raw::FMI2_CS_FUNCTIONS)
        .filter(|n| !fmu.has_symbol(n))
        .collect();
    assert!(missing.is_empty(), "missing symbols: {missing:?}");
    let md = md(&fmu);
    assert_eq!(md.continuous_states.len(), NX);
    assert_eq!(md.number_of_event_indicators, NZ);
    assert!(md.provides_directional_derivative);
    assert!(md.model_exchange.unwrap().provides_directional_derivative);
}

/// The hybrid tests' flip: slack at about 0.1 s, taut again before 1.5 s.
fn flip_inputs(t: f64) -> [f64; 2] {
    if t < 0.12 - 1e-9 {
        [0.0, 4.0]
    } else if t < 0.24 - 1e-9 {
        [4.0, 0.0]
    } else {
        [2.0, 2.0]
    }
}

/// `dx/dt` at `(t, x)` through the C API.
fn derivative(inst: &Instance, t: f64, x: &[f64]) -> Vec<f64> {
    assert_eq!(inst.set_time(t), OK);
    assert_eq!(inst.set_continuous_states(x), OK);
    inst.get_derivatives(NX).unwrap()
}

fn rk4(inst: &Instance, t: f64, x: &[f64], h: f64) -> Vec<f64> {
    let add = |x: &[f64], k: &[f64], c: f64| -> Vec<f64> {
        x.iter().zip(k).map(|(a, b)| a + c * b).collect()
    };
    let k1 = derivative(inst, t, x);
    let k2 = derivative(inst, t + h / 2.0, &add(x, &k1, h / 2.0));
    let k3 = derivative(inst, t + h / 2.0, &add(x, &k2, h / 2.0));
    let k4 = derivative(inst, t + h, &add(x, &k3, h));
    (0..NX)
        .map(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
        .collect()
}

fn indicators(inst: &Instance, t: f64, x: &[f64]) -> Vec<f64> {
    assert_eq!(inst.set_time(t), OK);
    assert_eq!(inst.set_continuous_states(x), OK);
    inst.get_event_indicators(NZ).unwrap()
}

/// Event mode at `t` with the states `x`: iterate, return the states after the event.
fn handle_event(inst: &Instance, t: f64, x: &[f64]) -> Vec<f64> {
    assert_eq!(inst.set_time(t), OK);
    assert_eq!(inst.set_continuous_states(x), OK);
    assert_eq!(inst.enter_event_mode(), OK);
    loop {
        let info = inst.new_discrete_states().unwrap();
        if info.new_discrete_states_needed == 0 {
            break;
        }
    }
    assert_eq!(inst.enter_continuous_time_mode(), OK);
    inst.get_continuous_states(NX).unwrap()
}

#[test]
fn a_host_written_here_flies_the_flip_where_the_hybrid_plant_flies_it() {
    let fmu = plant();
    let md = md(&fmu);
    let cable_slack = md.variable_by_name("cable_slack").unwrap().value_reference;
    let inst = me_instance(&fmu, &md, "me-flip", &[0.0; 8], flip_inputs(0.0));
    let (f1, f2) = (vr(&md, "F1"), vr(&md, "F2"));
    let (h, communication, t_end): (f64, f64, f64) = (2e-4, 0.01, 1.5);
    let mut x = inst.get_continuous_states(NX).unwrap();
    let mut switches: Vec<(f64, bool)> = Vec::new();
    let mut t = 0.0;
    for k in 0..(t_end / communication).round() as usize {
        let t_next = (k + 1) as f64 * communication;
        // Inputs change at communication points: an event, for the mode may change at once.
        assert_eq!(inst.set_real(&[f1, f2], &flip_inputs(t)), OK);
        x = handle_event(&inst, t, &x);
        while t < t_next - 1e-12 {
            let step = h.min(t_next - t);
            let z0 = indicators(&inst, t, &x);
            let next = rk4(&inst, t, &x, step);
            let z1 = indicators(&inst, t + step, &next);
            let crossed = (0..NZ).any(|i| z0[i] > 0.0 && z1[i] <= 0.0);
            if !crossed {
                (x, t) = (next, t + step);
                continue;
            }
            // Bisection on the step length for the first crossing.
            let (mut lo, mut hi) = (0.0, step);
            while hi - lo > 1e-13 {
                let mid = 0.5 * (lo + hi);
                let z = indicators(&inst, t + mid, &rk4(&inst, t, &x, mid));
                if (0..NZ).any(|i| z0[i] > 0.0 && z[i] <= 0.0) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            let at = rk4(&inst, t, &x, hi);
            t += hi;
            x = handle_event(&inst, t, &at);
            let slack = inst.get_boolean(&[cable_slack]).unwrap()[0];
            switches.push((t, slack));
        }
    }
    // The physics core, tightly.
    let p = Params::default();
    let mut hybrid = HybridPlant::new(p, State::zeros(), 0.0, Settings::with_tolerance(1e-12));
    let mut hybrid_switches = Vec::new();
    for k in 0..(t_end / communication).round() as usize {
        let [a, b] = flip_inputs(k as f64 * communication);
        hybrid.advance(&Input::new(a, b), communication).unwrap();
        hybrid_switches.extend(
            hybrid
                .last_switches()
                .iter()
                .map(|s| (s.time, s.to == quadload_physics::Mode::Slack)),
        );
    }
    assert!(switches.len() >= 2, "{switches:?}");
    assert_eq!(
        switches.len(),
        hybrid_switches.len(),
        "{switches:?} vs {hybrid_switches:?}"
    );
    for (ours, theirs) in switches.iter().zip(&hybrid_switches) {
        assert_eq!(ours.1, theirs.1);
        assert!(
            (ours.0 - theirs.0).abs() < 1e-8,
            "switch at {} vs {}",
            ours.0,
            theirs.0
        );
    }
    let names = [
        "y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q",
    ];
    let flown = inst
        .get_real(&names.iter().map(|n| vr(&md, n)).collect::<Vec<_>>())
        .unwrap();
    let expected = hybrid.state();
    for (i, name) in names.iter().enumerate() {
        assert!(
            (flown[i] - expected[i]).abs() < 1e-6,
            "{name}: {} vs {}",
            flown[i],
            expected[i]
        );
    }
}

/// A state in the middle of things, and a seed direction.
fn random_point(seed: u64) -> ([f64; 8], [f64; 2]) {
    let mut s = seed;
    let mut next = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let x: [f64; 8] = std::array::from_fn(|_| 0.5 * next());
    let u = [2.5 + next(), 2.5 + next()];
    (x, u)
}

/// The inputs: the thrusts, then the external forces on the load and on the quadrotor.
fn input_vrs(md: &ModelInfo) -> Vec<u32> {
    ["F1", "F2", "F_Ly", "F_Lz", "F_Qy", "F_Qz"]
        .iter()
        .map(|n| vr(md, n))
        .collect()
}

/// The thrusts and some external forces (different for each case, a tenth of the weights).
fn with_forces(thrusts: [f64; 2], case: u64) -> [f64; 6] {
    let c = case as f64;
    [
        thrusts[0],
        thrusts[1],
        0.05 * c,
        -0.03 * c,
        0.1 - 0.04 * c,
        0.02 * c,
    ]
}

/// Central differences of `read` along each known, against the directional derivatives with
/// unit seeds and with one mixed seed.
fn check_against_differences(
    inst: &Instance,
    unknowns: &[u32],
    knowns: &[u32],
    mut read: impl FnMut(usize, f64) -> Vec<f64>,
    what: &str,
) {
    let h = 1e-6;
    let mut columns = Vec::new();
    for (j, &known) in knowns.iter().enumerate() {
        let exact = inst
            .directional_derivative_of(unknowns, &[known], &[1.0])
            .unwrap();
        let (plus, minus) = (read(j, h), read(j, -h));
        for (i, e) in exact.iter().enumerate() {
            let fd = (plus[i] - minus[i]) / (2.0 * h);
            assert!(
                (e - fd).abs() <= 1e-6 * fd.abs().max(1.0),
                "{what}: d[{i}]/d[{j}] exact {e} vs differences {fd}"
            );
        }
        columns.push(exact);
    }
    // Linear in the seed: a mixed seed gives the combination of the columns.
    let seed: Vec<f64> = (0..knowns.len()).map(|j| 0.3 - 0.1 * j as f64).collect();
    let mixed = inst
        .directional_derivative_of(unknowns, knowns, &seed)
        .unwrap();
    for (i, m) in mixed.iter().enumerate() {
        let combined: f64 = columns.iter().zip(&seed).map(|(c, s)| c[i] * s).sum();
        assert!(
            (m - combined).abs() <= 1e-12 * combined.abs().max(1.0),
            "{what}: mixed seed"
        );
    }
}

#[test]
fn model_exchange_derivatives_equal_central_differences_in_both_modes() {
    let fmu = plant();
    let md = md(&fmu);
    let states = state_vrs(&md);
    let outputs: Vec<u32> = ["y_Q", "z_Q", "dy_Q", "dz_Q", "T"]
        .iter()
        .map(|n| vr(&md, n))
        .collect();
    let unknowns: Vec<u32> = derivative_vrs(&md).into_iter().chain(outputs).collect();
    let inputs = input_vrs(&md);
    let knowns: Vec<u32> = states.iter().copied().chain(inputs.clone()).collect();
    let cable_slack = md.variable_by_name("cable_slack").unwrap().value_reference;
    for (case, upside_down) in [(1, false), (2, true), (3, false), (4, true)] {
        let (mut x0, thrusts) = random_point(case);
        let u = with_forces(thrusts, case);
        // Upside down, the thrust pushes the quadrotor toward the load: slack from the start.
        if upside_down {
            x0[3] = 3.0;
        }
        let inst = me_instance(&fmu, &md, "me-derivatives", &x0, thrusts);
        assert_eq!(inst.set_real(&inputs, &u), OK);
        assert_eq!(inst.get_boolean(&[cable_slack]).unwrap()[0], upside_down);
        let mut x = inst.get_continuous_states(NX).unwrap();
        if upside_down {
            // A slack state off the circle: the bodies 0.2 m closer, moving apart.
            x[8] -= 0.2;
            x[9] = 0.3;
        }
        assert_eq!(inst.set_continuous_states(&x), OK);
        let point = x.clone();
        let read = |j: usize, step: f64| -> Vec<f64> {
            let mut values = Vec::new();
            if j < NX {
                let mut moved = point.clone();
                moved[j] += step;
                assert_eq!(inst.set_continuous_states(&moved), OK);
                values = inst.get_real(&unknowns).unwrap();
                assert_eq!(inst.set_continuous_states(&point), OK);
            } else {
                let mut moved = u;
                moved[j - NX] += step;
                assert_eq!(inst.set_real(&inputs, &moved), OK);
                values.extend(inst.get_real(&unknowns).unwrap());
                assert_eq!(inst.set_real(&inputs, &u), OK);
            }
            values
        };
        check_against_differences(&inst, &unknowns, &knowns, read, &format!("ME case {case}"));
        // fmi2GetDerivatives is the der() variables.
        let dx = inst.get_derivatives(NX).unwrap();
        assert_eq!(dx, inst.get_real(&derivative_vrs(&md)).unwrap());
    }
}

#[test]
fn co_simulation_derivatives_equal_central_differences_in_both_modes() {
    let fmu = plant();
    let md = md(&fmu);
    let names = [
        "y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q",
    ];
    let states: Vec<u32> = names.iter().map(|n| vr(&md, n)).collect();
    let inputs = input_vrs(&md);
    let unknowns: Vec<u32> = ["y_Q", "z_Q", "dy_Q", "dz_Q", "T", "y_L", "dphi_L"]
        .iter()
        .map(|n| vr(&md, n))
        .collect();
    let knowns: Vec<u32> = states.iter().copied().chain(inputs.clone()).collect();
    for (case, upside_down) in [(5, false), (6, true)] {
        let (mut x0, thrusts) = random_point(case);
        let u = with_forces(thrusts, case);
        if upside_down {
            x0[3] = 3.0;
        }
        let initialized = |name: &str, x0: &[f64; 8], u: &[f64; 6]| {
            let inst = fmu.instantiate(name);
            assert_eq!(inst.set_real(&states, x0), OK);
            assert_eq!(inst.set_real(&inputs, u), OK);
            assert_eq!(inst.enter_init(), OK);
            assert_eq!(inst.exit_init(), OK);
            inst
        };
        let inst = initialized("cs-derivatives", &x0, &u);
        // A state is moved in a second instance initialized there (the states of a
        // Co-Simulation FMU are set only before initialization).
        let read = |j: usize, step: f64| -> Vec<f64> {
            if j < 8 {
                let mut moved = x0;
                moved[j] += step;
                initialized("cs-moved", &moved, &u)
                    .get_real(&unknowns)
                    .unwrap()
            } else {
                let mut moved = u;
                moved[j - 8] += step;
                initialized("cs-moved", &x0, &moved)
                    .get_real(&unknowns)
                    .unwrap()
            }
        };
        check_against_differences(&inst, &unknowns, &knowns, read, &format!("CS case {case}"));
    }
}

#[test]
fn ill_timed_ill_sized_and_unknown_requests_are_refused_with_a_message() {
    let fmu = plant();
    let md = md(&fmu);
    let (x0, u) = random_point(9);
    let me = me_instance(&fmu, &md, "me-bad", &x0, u);
    assert_eq!(me.set_continuous_states(&[0.0; 9]), ERROR);
    assert!(raw::logged_error("me-bad", "nx = 9, the model has 10"));
    assert_eq!(me.get_event_indicators(3).unwrap_err(), ERROR);
    assert!(raw::logged_error("me-bad", "ni = 3, the model has 2"));
    let mut x = me.get_continuous_states(NX).unwrap();
    x[2] = f64::NAN;
    assert_eq!(me.set_continuous_states(&x), ERROR);
    assert!(raw::logged_error(
        "me-bad",
        "x[2] (phi_L) = NaN is not a finite number"
    ));
    assert_eq!(me.set_time(f64::INFINITY), ERROR);
    assert_eq!(me.new_discrete_states().unwrap_err(), ERROR);
    assert!(raw::logged_error("me-bad", "fmi2NewDiscreteStates: fmi2NewDiscreteStates is not allowed in state \"continuous-time mode\""));
    assert_eq!(me.do_step(0.0, 0.01), ERROR);
    assert_eq!(me.completed_integrator_step(), Ok((false, false)));
    let y_q = vr(&md, "y_Q");
    let m_l = vr(&md, "m_L");
    let f1 = vr(&md, "F1");
    assert_eq!(
        me.directional_derivative_of(&[y_q], &[m_l], &[1.0])
            .unwrap_err(),
        ERROR
    );
    assert!(raw::logged_error("me-bad", "m_L is no state or input"));
    assert_eq!(
        me.directional_derivative_of(&[m_l], &[f1], &[1.0])
            .unwrap_err(),
        ERROR
    );
    assert!(raw::logged_error("me-bad", "m_L is a parameter"));
    assert_eq!(
        me.directional_derivative_of(&[9999], &[f1], &[1.0])
            .unwrap_err(),
        ERROR
    );
    assert!(raw::logged_error(
        "me-bad",
        "no Real variable with value reference 9999"
    ));
    assert_eq!(
        me.directional_derivative_of(&[y_q], &[f1], &[f64::NAN])
            .unwrap_err(),
        ERROR
    );
    assert!(raw::logged_error("me-bad", "dvKnown[0] = NaN"));
    // Event mode: no states may be set there.
    assert_eq!(me.enter_event_mode(), OK);
    assert_eq!(me.set_continuous_states(&[0.0; NX]), ERROR);
    assert_eq!(me.enter_continuous_time_mode(), OK);
    // A state saved by the ME instance is refused by a CS instance.
    let mut state = std::ptr::null_mut();
    assert_eq!(me.get_state(&mut state), OK);
    let bytes = me.serialize(state).unwrap();
    assert_eq!(me.free_state(&mut state), OK);
    let cs = fmu.instantiate("cs-bad");
    // Every Model Exchange function is refused by a Co-Simulation instance.
    assert_eq!(cs.enter_event_mode(), ERROR);
    assert_eq!(cs.enter_continuous_time_mode(), ERROR);
    assert_eq!(cs.set_time(0.0), ERROR);
    assert_eq!(cs.set_continuous_states(&[0.0; NX]), ERROR);
    assert_eq!(cs.get_derivatives(NX).unwrap_err(), ERROR);
    assert_eq!(cs.get_event_indicators(NZ).unwrap_err(), ERROR);
    assert_eq!(cs.get_continuous_states(NX).unwrap_err(), ERROR);
    assert_eq!(cs.get_nominals(NX).unwrap_err(), ERROR);
    assert_eq!(cs.new_discrete_states().unwrap_err(), ERROR);
    assert!(cs.completed_integrator_step().is_err());
    assert!(raw::logged_error(
        "cs-bad",
        "instantiated for Co-Simulation"
    ));
    let mut restored = std::ptr::null_mut();
    assert_eq!(cs.deserialize(&bytes, &mut restored), ERROR);
    assert!(raw::logged_error(
        "cs-bad",
        "saved by a Model Exchange instance; this instance was instantiated for Co-Simulation"
    ));
    // The ME instance restores its own state exactly.
    let mut again = std::ptr::null_mut();
    let me2 = me_instance(&fmu, &md, "me-restore", &[0.0; 8], u);
    assert_eq!(me2.deserialize(&bytes, &mut again), OK);
    assert_eq!(me2.set_state(again), OK);
    assert_eq!(
        me2.get_continuous_states(NX).unwrap(),
        me.get_continuous_states(NX).unwrap()
    );
    assert_eq!(me2.free_state(&mut again), OK);
}
