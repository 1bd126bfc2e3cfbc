//! The plant FMUs' behaviour to the bit, as a fingerprint: deterministic flights of
//! QuadLoadPlant.fmu (Co-Simulation with a cable, with external forces and another tolerance
//! and start time, with a rigid rod; Model Exchange with a cable and with a rod under a host
//! written here) and of QuadrotorPlant.fmu, recording every variable at every step, every
//! status, every directional derivative, event indicator and event iteration, the bytes of
//! serialized FMU states, flights continued after `fmi2SetFMUstate` and
//! `fmi2DeSerializeFMUstate` (also in other instances), after `fmi2Reset`, and everything
//! logged. Each scenario's record (text, the values as the hex of their bits) is reduced to
//! an FNV-1a 64 digest and compared with the one recorded.
//!
//! This is a refactoring guard, not a physics test (those are the other suites): a digest
//! changes with any change of behaviour, intended or not. When one is intended (the physics
//! changed), record the new digests, on x86_64 Linux, with
//!
//! ```sh
//! QUADLOAD_PLANT_TRACE_RECORD=1 cargo test --release -p quadload-tests --test plant_trace -- --nocapture
//! ```
//!
//! and `QUADLOAD_PLANT_TRACE_DIR=DIR` writes each scenario's record to `DIR/NAME.txt`, to
//! compare two builds line by line (`QUADLOAD_FMU_DIR` chooses the FMUs). The digests are of
//! this platform's floating point (its `libm`): elsewhere the test only runs the scenarios.

use std::fmt::Write as _;

use quadload_model_description::{parse, Causality, ModelInfo, ValueType};
use quadload_tests::raw::{self, FmuState, Instance, RawFmu, Status, OK};

/// The digests recorded (scenario, FNV-1a 64 of its record). The flights' digests are those
/// of the plants before they were written once over the vehicle (issue 24); `refusals` is
/// not: the load plant now refuses `m_Q = 0` with the physics core's message, as the plain
/// quadrotor did ("parameter m_Q = 0 is invalid: expected a finite number > 0", before
/// "m_Q = 0 must be > 0"); nor is `load_cs_cable`: the cable's switching as a complementarity
/// condition (issue 26) changed its states in the last bits from step 9 on (at most 3.5e-10
/// relative, the same statuses, events and record lines).
const RECORDED: &[(&str, u64)] = &[
    ("load_cs_cable", 0x0e48b42b6709c15c),
    ("load_cs_forces_tolerance_start_time", 0x105cffbe0b59ad7a),
    ("load_cs_rod", 0x2d18a94dfb111032),
    ("load_me_cable", 0xe13d235bcf61bc7d),
    ("load_me_rod", 0xfcfdb0d1fc7a3f61),
    ("quadrotor_cs", 0xfcab14a1316d1077),
    ("quadrotor_cs_tolerance", 0xc1d6ef9bb78a1d5b),
    ("refusals", 0x3821e93da77969f3),
];

/// One scenario's record.
struct Trace {
    name: &'static str,
    text: String,
}

impl Trace {
    fn new(name: &'static str) -> Self {
        Self {
            name,
            text: String::new(),
        }
    }

    fn line(&mut self, line: &str) {
        self.text.push_str(line);
        self.text.push('\n');
    }

    fn values(&mut self, label: &str, values: &[f64]) {
        let mut line = format!("{label}:");
        for v in values {
            let _ = write!(line, " {:016x}", v.to_bits());
        }
        self.line(&line);
    }

    fn status(&mut self, label: &str, status: Status) {
        self.line(&format!("{label}: status {status}"));
    }

    fn bytes(&mut self, label: &str, bytes: &[u8]) {
        let mut line = format!("{label}: {} bytes ", bytes.len());
        for b in bytes {
            let _ = write!(line, "{b:02x}");
        }
        self.line(&line);
    }

    /// Everything logged by the instances named `names`, in order.
    fn logs(&mut self, names: &[&str]) {
        for name in names {
            for m in raw::log_of(name) {
                self.line(&format!(
                    "log {name} [{} {}] {}",
                    m.status, m.category, m.message
                ));
            }
        }
    }

    fn digest(&self) -> u64 {
        self.text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
        })
    }
}

/// An FMU's variables, by type, and the value references the scenarios use.
struct Vars {
    md: ModelInfo,
    reals: Vec<u32>,
    booleans: Vec<u32>,
}

impl Vars {
    fn of(fmu: &RawFmu) -> Self {
        let md = parse(&fmu.xml).unwrap();
        let of_type = |t: ValueType| -> Vec<u32> {
            md.variables
                .iter()
                .filter(|v| v.value_type == t)
                .map(|v| v.value_reference)
                .collect()
        };
        let (reals, booleans) = (of_type(ValueType::Real), of_type(ValueType::Boolean));
        Self {
            md,
            reals,
            booleans,
        }
    }

    fn vr(&self, name: &str) -> u32 {
        raw::value_reference(&self.md, name)
    }

    fn vrs(&self, names: &[&str]) -> Vec<u32> {
        names.iter().map(|n| self.vr(n)).collect()
    }

    /// Every Real and Boolean variable of `inst`, recorded.
    fn record(&self, trace: &mut Trace, label: &str, inst: &Instance) {
        match inst.get_real(&self.reals) {
            Ok(v) => trace.values(&format!("{label} reals"), &v),
            Err(s) => trace.status(&format!("{label} reals"), s),
        }
        if !self.booleans.is_empty() {
            match inst.get_boolean(&self.booleans) {
                Ok(v) => trace.line(&format!("{label} booleans: {v:?}")),
                Err(s) => trace.status(&format!("{label} booleans"), s),
            }
        }
    }

    /// The Real variables that have directional derivatives (all but the parameters).
    fn unknowns(&self) -> Vec<u32> {
        self.md
            .variables
            .iter()
            .filter(|v| v.value_type == ValueType::Real && v.causality != Causality::Parameter)
            .map(|v| v.value_reference)
            .collect()
    }
}

/// The load plant's 16 knowns of its directional derivatives.
const LOAD_KNOWNS: [&str; 16] = [
    "y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q", "r", "dr", "F1", "F2",
    "F_Ly", "F_Lz", "F_Qy", "F_Qz",
];

/// Every column of the Jacobian of `unknowns` by `knowns`, one call per seed column.
fn jacobian(trace: &mut Trace, label: &str, inst: &Instance, unknowns: &[u32], knowns: &[u32]) {
    for (j, &known) in knowns.iter().enumerate() {
        match inst.directional_derivative_of(unknowns, &[known], &[1.0]) {
            Ok(column) => trace.values(&format!("{label} d/d{j}"), &column),
            Err(s) => trace.status(&format!("{label} d/d{j}"), s),
        }
    }
}

/// The inputs a Co-Simulation flight sets before step `k`.
type Inputs<'a> = &'a dyn Fn(usize) -> Vec<(u32, f64)>;

/// Steps `k0..k1` of `h` from `k0 h`, recording every variable after each.
fn fly(
    trace: &mut Trace,
    vars: &Vars,
    inst: &Instance,
    inputs: Inputs,
    ks: (usize, usize),
    h: f64,
) {
    for k in ks.0..ks.1 {
        let (vrs, values): (Vec<u32>, Vec<f64>) = inputs(k).into_iter().unzip();
        let set = inst.set_real(&vrs, &values);
        let step = inst.do_step(k as f64 * h, h);
        trace.line(&format!("step {k}: set {set}, doStep {step}"));
        vars.record(trace, &format!("step {k}"), inst);
    }
}

/// A Co-Simulation scenario: `prepare` sets the instance up before initialization; it flies
/// 0..save, saves the state (and its bytes), flies on to `end`; flies save..end again after
/// `fmi2SetFMUstate`, after deserializing the bytes into the same instance and into another
/// one (and serializes that one's state again); then resets and flies 0..20; `jacobian_every`
/// takes the directional-derivative Jacobian every so many steps of the first flight.
struct CoSimulation<'a> {
    name: &'static str,
    fmu: &'a str,
    prepare: &'a dyn Fn(&Instance, &Vars),
    inputs: Inputs<'a>,
    h: f64,
    save: usize,
    end: usize,
    jacobian_every: Option<usize>,
}

fn co_simulation(s: &CoSimulation) -> Trace {
    let mut trace = Trace::new(s.name);
    let fmu = RawFmu::load(&quadload_tests::fmu_path(s.fmu));
    let vars = Vars::of(&fmu);
    let (first, second) = (format!("{}-a", s.name), format!("{}-b", s.name));
    let inst = fmu.instantiate(&first);
    let initialize = |inst: &Instance, trace: &mut Trace| {
        trace.status("logging", inst.set_debug_logging(true, &["logEvents"]));
        (s.prepare)(inst, &vars);
        trace.status("enter", inst.enter_init());
        vars.record(trace, "initialization mode", inst);
        trace.status("exit", inst.exit_init());
        vars.record(trace, "initialized", inst);
    };
    initialize(&inst, &mut trace);
    let unknowns = vars.unknowns();
    let knowns = s.jacobian_every.map(|_| vars.vrs(&LOAD_KNOWNS));
    for k in 0..s.save {
        fly(&mut trace, &vars, &inst, s.inputs, (k, k + 1), s.h);
        if let (Some(n), Some(knowns)) = (s.jacobian_every, &knowns) {
            if k % n == 0 {
                jacobian(&mut trace, &format!("step {k}"), &inst, &unknowns, knowns);
            }
        }
    }
    let mut saved: FmuState = std::ptr::null_mut();
    trace.status("getFMUstate", inst.get_state(&mut saved));
    let bytes = inst.serialize(saved).unwrap();
    trace.bytes("serialized", &bytes);
    trace.line("original continuation");
    fly(&mut trace, &vars, &inst, s.inputs, (s.save, s.end), s.h);
    trace.status("setFMUstate", inst.set_state(saved));
    vars.record(&mut trace, "restored", &inst);
    fly(&mut trace, &vars, &inst, s.inputs, (s.save, s.end), s.h);
    let mut read: FmuState = std::ptr::null_mut();
    trace.status("deSerializeFMUstate", inst.deserialize(&bytes, &mut read));
    trace.status("setFMUstate (deserialized)", inst.set_state(read));
    fly(&mut trace, &vars, &inst, s.inputs, (s.save, s.end), s.h);
    let other = fmu.instantiate(&second);
    let mut other_state: FmuState = std::ptr::null_mut();
    trace.status(
        "deSerializeFMUstate (other)",
        other.deserialize(&bytes, &mut other_state),
    );
    trace.status("setFMUstate (other)", other.set_state(other_state));
    vars.record(&mut trace, "other restored", &other);
    fly(&mut trace, &vars, &other, s.inputs, (s.save, s.end), s.h);
    let mut again: FmuState = std::ptr::null_mut();
    trace.status("getFMUstate (other)", other.get_state(&mut again));
    trace.bytes("serialized again", &other.serialize(again).unwrap());
    for (i, mut state) in [
        (&inst, saved),
        (&inst, read),
        (&other, other_state),
        (&other, again),
    ] {
        trace.status("freeFMUstate", i.free_state(&mut state));
    }
    trace.status("reset", inst.reset());
    initialize(&inst, &mut trace);
    fly(&mut trace, &vars, &inst, s.inputs, (0, 20), s.h);
    trace.status("terminate", inst.terminate());
    trace.logs(&[&first, &second]);
    trace
}

/// The flip of the tests' other suites (the cable goes slack and taut again), and the
/// forces of the disturbed scenario.
fn flip(vars: &Vars, k: usize) -> Vec<(u32, f64)> {
    let [f1, f2] = quadload_tests::flip_thrusts(k);
    vec![(vars.vr("F1"), f1), (vars.vr("F2"), f2)]
}

fn disturbed(vars: &Vars, k: usize) -> Vec<(u32, f64)> {
    let mut inputs = flip(vars, k);
    let on = |from: usize, to: usize, value: f64| if (from..to).contains(&k) { value } else { 0.0 };
    inputs.extend([
        (vars.vr("F_Ly"), on(30, 120, 0.25)),
        (vars.vr("F_Lz"), on(60, 90, -0.3)),
        (vars.vr("F_Qy"), on(100, 400, -0.15)),
        (vars.vr("F_Qz"), on(0, 50, 0.4)),
    ]);
    inputs
}

/// The thrusts of the plain quadrotor: climb, pitch one way and the other, hover.
fn maneuver(vars: &Vars, k: usize) -> Vec<(u32, f64)> {
    let (f1, f2) = match k {
        0..=29 => (2.9, 2.9),
        30..=44 => (2.3, 2.7),
        45..=69 => (2.7, 2.3),
        70..=84 => (2.45, 2.6),
        _ => (2.4525, 2.4525),
    };
    vec![(vars.vr("F1"), f1), (vars.vr("F2"), f2)]
}

fn set(inst: &Instance, vars: &Vars, values: &[(&str, f64)]) {
    for (name, v) in values {
        assert_eq!(inst.set_real(&[vars.vr(name)], &[*v]), OK, "{name} = {v}");
    }
}

/// A Model Exchange flight under classic RK4 with a fixed step `h`, events where an indicator
/// changes sign at a step's end (the event iteration run, the states read back), the inputs
/// of `flip` (one 10 ms row per 10 steps); every step records the states, derivatives,
/// indicators and variables, every 100th the Jacobian; the state saved at `save` is restored
/// (in this instance and, deserialized, in another) and flown 100 steps again.
fn model_exchange(name: &'static str, rigid_rod: bool) -> Trace {
    let mut trace = Trace::new(name);
    let fmu = RawFmu::load(&quadload_tests::fmu_path("QuadLoadPlant"));
    let vars = Vars::of(&fmu);
    let md = &vars.md;
    let states: Vec<u32> = md
        .continuous_states
        .iter()
        .map(|s| md.variables[s.state].value_reference)
        .collect();
    let (nx, nz) = (states.len(), md.number_of_event_indicators);
    let unknowns = vars.unknowns();
    let knowns = vars.vrs(&LOAD_KNOWNS);
    let (first, second) = (format!("{name}-a"), format!("{name}-b"));
    let inst = fmu.instantiate_me(&first);
    let h = 1e-3;
    let event_iteration = |inst: &Instance, trace: &mut Trace, label: &str| {
        for _ in 0..10 {
            let info = inst.new_discrete_states();
            trace.line(&format!("{label} event iteration: {info:?}"));
            if !info.is_ok_and(|i| i.new_discrete_states_needed != 0) {
                break;
            }
        }
    };
    trace.status("logging", inst.set_debug_logging(true, &["logEvents"]));
    trace.status(
        "rigid_rod",
        inst.set_boolean(&[vars.vr("rigid_rod")], &[rigid_rod]),
    );
    set(&inst, &vars, &[("m_L", 0.1), ("dphi_L", 0.4)]);
    trace.status("setup", inst.setup(None, 0.0, None));
    trace.status("enter", inst.enter_init());
    trace.status("exit", inst.exit_init());
    event_iteration(&inst, &mut trace, "initial");
    trace.status("continuous time", inst.enter_continuous_time_mode());
    let derivative_at = |inst: &Instance, t: f64, x: &[f64]| -> Vec<f64> {
        assert_eq!(inst.set_time(t), OK);
        assert_eq!(inst.set_continuous_states(x), OK);
        inst.get_derivatives(nx).unwrap()
    };
    // Steps k0..k1 from the continuous states `x` at k0 h.
    let flight = |inst: &Instance, trace: &mut Trace, mut x: Vec<f64>, ks: (usize, usize)| {
        let mut z = inst.get_event_indicators(nz).unwrap();
        for k in ks.0..ks.1 {
            let t = k as f64 * h;
            if k % 10 == 0 {
                let (vrs, values): (Vec<u32>, Vec<f64>) = flip(&vars, k / 10).into_iter().unzip();
                trace.status(&format!("step {k} inputs"), inst.set_real(&vrs, &values));
            }
            let k1 = derivative_at(inst, t, &x);
            let at = |k: &[f64], c: f64| -> Vec<f64> {
                x.iter().zip(k).map(|(x, k)| x + c * h * k).collect()
            };
            let k2 = derivative_at(inst, t + 0.5 * h, &at(&k1, 0.5));
            let k3 = derivative_at(inst, t + 0.5 * h, &at(&k2, 0.5));
            let k4 = derivative_at(inst, t + h, &at(&k3, 1.0));
            x = (0..nx)
                .map(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
                .collect();
            assert_eq!(inst.set_time(t + h), OK);
            trace.status(&format!("step {k} states"), inst.set_continuous_states(&x));
            trace.line(&format!(
                "step {k} completed: {:?}",
                inst.completed_integrator_step()
            ));
            let now = inst.get_event_indicators(nz).unwrap();
            if now.iter().zip(&z).any(|(a, b)| (*a > 0.0) != (*b > 0.0)) {
                trace.status(&format!("step {k} event mode"), inst.enter_event_mode());
                event_iteration(inst, trace, &format!("step {k}"));
                x = inst.get_continuous_states(nx).unwrap();
                trace.status(
                    &format!("step {k} continuous time"),
                    inst.enter_continuous_time_mode(),
                );
            }
            z = inst.get_event_indicators(nz).unwrap();
            trace.values(&format!("step {k} x"), &x);
            trace.values(&format!("step {k} der"), &inst.get_derivatives(nx).unwrap());
            trace.values(&format!("step {k} z"), &z);
            vars.record(trace, &format!("step {k}"), inst);
            if k % 100 == 0 {
                jacobian(trace, &format!("step {k}"), inst, &unknowns, &knowns);
            }
        }
        x
    };
    let save = 600;
    let x0 = inst.get_continuous_states(nx).unwrap();
    trace.values("initial x", &x0);
    let x_save = flight(&inst, &mut trace, x0, (0, save));
    let mut saved: FmuState = std::ptr::null_mut();
    trace.status("getFMUstate", inst.get_state(&mut saved));
    let bytes = inst.serialize(saved).unwrap();
    trace.bytes("serialized", &bytes);
    flight(&inst, &mut trace, x_save.clone(), (save, 1500));
    trace.status("setFMUstate", inst.set_state(saved));
    let x = inst.get_continuous_states(nx).unwrap();
    trace.values("restored x", &x);
    flight(&inst, &mut trace, x, (save, save + 100));
    let other = fmu.instantiate_me(&second);
    let mut read: FmuState = std::ptr::null_mut();
    trace.status(
        "deSerializeFMUstate (other)",
        other.deserialize(&bytes, &mut read),
    );
    trace.status("setFMUstate (other)", other.set_state(read));
    let x = other.get_continuous_states(nx).unwrap();
    trace.values("other restored x", &x);
    flight(&other, &mut trace, x, (save, save + 100));
    trace.status("freeFMUstate", inst.free_state(&mut saved));
    trace.status("freeFMUstate (other)", other.free_state(&mut read));
    trace.logs(&[&first, &second]);
    trace
}

/// Calls every plant refuses, and what it logs.
fn refusals() -> Trace {
    let mut trace = Trace::new("refusals");
    for (fmu_name, settable_output) in [("QuadLoadPlant", "T"), ("QuadrotorPlant", "F")] {
        let fmu = RawFmu::load(&quadload_tests::fmu_path(fmu_name));
        let vars = Vars::of(&fmu);
        let name = format!("refusals-{fmu_name}");
        let inst = fmu.instantiate(&name);
        trace.status("doStep before initialization", inst.do_step(0.0, 0.01));
        for (variable, value) in [
            ("m_Q", 0.0),
            ("J_Q", 0.0),
            ("l_Q", 0.0),
            ("F1", f64::NAN),
            ("rtol", 1.0),
            (settable_output, 1.0),
        ] {
            let status = inst.set_real(&[vars.vr(variable)], &[value]);
            trace.status(&format!("{variable} = {value}"), status);
        }
        trace.status("tolerance 2", inst.setup(Some(2.0), 0.0, None));
        let mut s: FmuState = std::ptr::null_mut();
        trace.status("garbage state", inst.deserialize(b"not a state", &mut s));
        vars.record(&mut trace, "after the refusals", &inst);
        trace.logs(&[&name]);
    }
    trace
}

fn scenarios() -> Vec<Trace> {
    let load = RawFmu::load(&quadload_tests::fmu_path("QuadLoadPlant"));
    let load_vars = Vars::of(&load);
    let quadrotor = RawFmu::load(&quadload_tests::fmu_path("QuadrotorPlant"));
    let quadrotor_vars = Vars::of(&quadrotor);
    let flipping = |k| flip(&load_vars, k);
    let disturbing = |k| disturbed(&load_vars, k);
    let maneuvering = |k| maneuver(&quadrotor_vars, k);
    let cable = CoSimulation {
        name: "load_cs_cable",
        fmu: "QuadLoadPlant",
        prepare: &|inst, _| {
            assert_eq!(inst.setup(None, 0.0, None), OK);
        },
        inputs: &flipping,
        h: 0.01,
        save: 20,
        end: 120,
        jacobian_every: Some(10),
    };
    let forces = CoSimulation {
        name: "load_cs_forces_tolerance_start_time",
        prepare: &|inst, vars| {
            set(inst, vars, &[("l", 0.8), ("phi_L", 0.2), ("rtol", 1e-4)]);
            assert_eq!(inst.setup(Some(1e-8), 0.5, None), OK);
        },
        inputs: &disturbing,
        save: 70,
        end: 200,
        jacobian_every: None,
        ..cable
    };
    let rod = CoSimulation {
        name: "load_cs_rod",
        prepare: &|inst, vars| {
            assert_eq!(inst.set_boolean(&[vars.vr("rigid_rod")], &[true]), OK);
            set(inst, vars, &[("m_L", 0.12), ("dphi_Q", -0.5)]);
            assert_eq!(inst.setup(None, 0.0, None), OK);
        },
        save: 40,
        end: 150,
        jacobian_every: Some(25),
        ..cable
    };
    let plain = CoSimulation {
        name: "quadrotor_cs",
        fmu: "QuadrotorPlant",
        prepare: &|inst, vars| {
            set(inst, vars, &[("m_Q", 0.55), ("phi", 0.1), ("dz", -0.2)]);
            assert_eq!(inst.setup(None, 0.0, None), OK);
        },
        inputs: &maneuvering,
        h: 0.01,
        save: 50,
        end: 150,
        jacobian_every: None,
    };
    let plain_tolerance = CoSimulation {
        name: "quadrotor_cs_tolerance",
        prepare: &|inst, vars| {
            set(inst, vars, &[("rtol", 1e-3), ("J_Q", 3e-3)]);
            assert_eq!(inst.setup(Some(1e-10), 0.0, None), OK);
        },
        h: 0.025,
        save: 30,
        end: 80,
        ..plain
    };
    vec![
        co_simulation(&cable),
        co_simulation(&forces),
        co_simulation(&rod),
        model_exchange("load_me_cable", false),
        model_exchange("load_me_rod", true),
        co_simulation(&plain),
        co_simulation(&plain_tolerance),
        refusals(),
    ]
}

#[test]
fn the_plant_fmus_behave_as_recorded_to_the_bit() {
    let traces = scenarios();
    if let Some(dir) = std::env::var_os("QUADLOAD_PLANT_TRACE_DIR") {
        std::fs::create_dir_all(&dir).unwrap();
        for t in &traces {
            let path = std::path::Path::new(&dir).join(format!("{}.txt", t.name));
            std::fs::write(path, &t.text).unwrap();
        }
    }
    let digests: Vec<(&str, u64)> = traces.iter().map(|t| (t.name, t.digest())).collect();
    if std::env::var_os("QUADLOAD_PLANT_TRACE_RECORD").is_some() {
        for (name, digest) in &digests {
            println!("    (\"{name}\", 0x{digest:016x}),");
        }
        return;
    }
    if !cfg!(all(target_arch = "x86_64", target_os = "linux")) {
        return;
    }
    let changed: Vec<String> = digests
        .iter()
        .filter(|(name, digest)| {
            RECORDED.iter().find(|(n, _)| n == name).map(|r| r.1) != Some(*digest)
        })
        .map(|(name, digest)| format!("{name}: 0x{digest:016x}"))
        .collect();
    assert!(
        changed.is_empty(),
        "the plant FMUs' behaviour changed in {changed:?}; if intended, record the new digests \
         (see this file's documentation)"
    );
}
