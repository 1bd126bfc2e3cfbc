//! The controller FMUs of both vehicles (LqrTracker.fmu and MpcTracker.fmu for the
//! quadrotor with a load, QuadrotorLqr.fmu and QuadrotorMpc.fmu for the plain quadrotor)
//! through their real shared libraries: the symbol table, the descriptions, a closed loop with
//! the vehicle's plant FMU, and every kind of bad input. Each test runs for every vehicle.

use quadload_model_description::{files, parse, ModelInfo, ValueType};
use quadload_tests::raw::{self, RawFmu, ERROR, OK};

fn load(name: &str) -> RawFmu {
    RawFmu::packaged(name)
}

fn md(f: &RawFmu) -> ModelInfo {
    f.description()
}

fn vr(m: &ModelInfo, name: &str) -> u32 {
    raw::value_reference(m, name)
}

/// One vehicle's plant and controller FMUs, and the names the tests use.
struct Family {
    plant: &'static str,
    lqr: &'static str,
    mpc: &'static str,
    plant_xml: &'static str,
    lqr_xml: &'static str,
    mpc_xml: &'static str,
    estimator_xml: &'static str,
    /// The inputs of the estimator's force and mass error, named as its outputs.
    estimated: &'static [&'static str],
    /// The measured states, named as the plant's outputs; the first two are the tracked
    /// position.
    states: &'static [&'static str],
    /// The controllers' outputs of the reference's tracked position.
    position_ref: [&'static str; 2],
    /// A reference table's header and the inputs and derived columns of a row at rest.
    header: &'static str,
    rest_tail: &'static str,
    /// The first state weight, and a parameter of the controller's model.
    first_weight: &'static str,
    model_mass: &'static str,
}

const LOAD: Family = Family {
    plant: "QuadLoadPlant",
    lqr: "LqrTracker",
    mpc: "MpcTracker",
    plant_xml: files::PLANT,
    lqr_xml: files::LQR,
    mpc_xml: files::MPC,
    estimator_xml: files::LOAD_ESTIMATOR,
    estimated: &["F_Ly_est", "F_Lz_est", "mass_error_est"],
    states: &[
        "y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q",
    ],
    position_ref: ["y_L_ref", "z_L_ref"],
    header: "time,y_L,z_L,phi_L,phi_Q,dy_L,dz_L,dphi_L,dphi_Q,F1,F2,T",
    rest_tail: "2.8449,2.8449,0.78",
    first_weight: "Q_y_L",
    model_mass: "m_L",
};

const QUADROTOR: Family = Family {
    plant: "QuadrotorPlant",
    lqr: "QuadrotorLqr",
    mpc: "QuadrotorMpc",
    plant_xml: files::QUADROTOR,
    lqr_xml: files::QUADROTOR_LQR,
    mpc_xml: files::QUADROTOR_MPC,
    estimator_xml: files::QUADROTOR_ESTIMATOR,
    estimated: &["F_y_est", "F_z_est", "mass_error_est"],
    states: &["y", "z", "phi", "dy", "dz", "dphi"],
    position_ref: ["y_ref", "z_ref"],
    header: "time,y,z,phi,dy,dz,dphi,F1,F2",
    rest_tail: "2.4525,2.4525",
    first_weight: "Q_y",
    model_mass: "m_Q",
};

const FAMILIES: [Family; 2] = [LOAD, QUADROTOR];

impl Family {
    /// A reference row at time `t`, every state `state` (text), at rest otherwise.
    fn row(&self, t: &str, state: &str) -> String {
        let states = vec![state; self.states.len()].join(",");
        format!("{t},{states},{}", self.rest_tail)
    }
}

#[test]
fn every_controller_exports_everything_and_its_pair_shares_value_references() {
    for family in &FAMILIES {
        let (lqr, mpc) = (load(family.lqr), load(family.mpc));
        for f in [&lqr, &mpc] {
            for name in quadload_fmi_names() {
                assert!(f.has_symbol(name), "{}: missing {name}", family.lqr);
            }
        }
        assert_eq!(lqr.xml, family.lqr_xml);
        assert_eq!(mpc.xml, family.mpc_xml);
        let (a, b) = (md(&lqr), md(&mpc));
        for v in a.variables.iter() {
            if let Some(w) = b.variable_by_name(&v.name) {
                assert_eq!(
                    (v.value_reference, v.value_type),
                    (w.value_reference, w.value_type),
                    "{}: {}",
                    family.lqr,
                    v.name
                );
            }
        }
        // Inputs named as the plant's outputs, then the estimator's force and mass error
        // named as its outputs (so a loop wires them by name), and nothing else.
        let plant = parse(family.plant_xml).unwrap();
        let estimator = parse(family.estimator_xml).unwrap();
        for m in [&a, &b] {
            let inputs: Vec<&str> = m
                .variables
                .iter()
                .filter(|v| v.causality == quadload_model_description::Causality::Input)
                .map(|v| &*v.name)
                .collect();
            let expected: Vec<&str> = family
                .states
                .iter()
                .chain(family.estimated)
                .copied()
                .collect();
            assert_eq!(inputs, expected, "{}", m.model_identifier);
            for e in family.estimated {
                let output = estimator.variable_by_name(e).unwrap();
                assert_eq!(
                    output.causality,
                    quadload_model_description::Causality::Output
                );
            }
            for s in family.states {
                let output = plant.variable_by_name(s).unwrap();
                assert_eq!(
                    output.causality,
                    quadload_model_description::Causality::Output
                );
            }
        }
    }
}

fn quadload_fmi_names() -> Vec<&'static str> {
    "fmi2GetTypesPlatform fmi2GetVersion fmi2SetDebugLogging fmi2Instantiate fmi2FreeInstance fmi2SetupExperiment \
     fmi2EnterInitializationMode fmi2ExitInitializationMode fmi2Terminate fmi2Reset fmi2GetReal fmi2GetInteger \
     fmi2GetBoolean fmi2GetString fmi2SetReal fmi2SetInteger fmi2SetBoolean fmi2SetString fmi2GetFMUstate \
     fmi2SetFMUstate fmi2FreeFMUstate fmi2SerializedFMUstateSize fmi2SerializeFMUstate fmi2DeSerializeFMUstate \
     fmi2GetDirectionalDerivative fmi2SetRealInputDerivatives fmi2GetRealOutputDerivatives fmi2DoStep \
     fmi2CancelStep fmi2GetStatus fmi2GetRealStatus fmi2GetIntegerStatus fmi2GetBooleanStatus fmi2GetStringStatus"
        .split_whitespace()
        .collect()
}

struct Flight {
    final_position_error: f64,
    u_range: [f64; 2],
}

/// Gauss-Seidel closed loop of `family`'s plant with `controller`: plant outputs ->
/// controller inputs -> controller outputs -> plant inputs, then both step.
fn closed_loop(
    family: &Family,
    controller: &RawFmu,
    name: &str,
    f_max: Option<f64>,
    seconds: f64,
) -> Flight {
    let plant = load(family.plant);
    let (pm, cm) = (md(&plant), md(controller));
    let p = plant.instantiate(&format!("{name}-plant"));
    let c = controller.instantiate(name);
    let p_states: Vec<u32> = family.states.iter().map(|s| vr(&pm, s)).collect();
    let c_states: Vec<u32> = family.states.iter().map(|s| vr(&cm, s)).collect();
    for i in [&p, &c] {
        assert_eq!(i.setup(Some(1e-8), 0.0, None), OK);
        assert_eq!(i.enter_init(), OK);
    }
    if let Some(f) = f_max {
        assert_eq!(c.set_real(&[vr(&cm, "F_max")], &[f]), OK);
    }
    assert_eq!(p.exit_init(), OK);
    assert_eq!(c.set_real(&c_states, &p.get_real(&p_states).unwrap()), OK);
    assert_eq!(c.exit_init(), OK, "{:?}", raw::log_of(name));
    let (f1, f2) = (vr(&cm, "F1"), vr(&cm, "F2"));
    let (pf1, pf2) = (vr(&pm, "F1"), vr(&pm, "F2"));
    let position_ref = family.position_ref.map(|n| vr(&cm, n));
    let (h, mut t) = (0.01, 0.0);
    let mut u_range = [f64::INFINITY, f64::NEG_INFINITY];
    let mut err = 0.0;
    for _ in 0..(seconds / h).round() as usize {
        let x = p.get_real(&p_states).unwrap();
        assert_eq!(c.set_real(&c_states, &x), OK);
        let u = c.get_real(&[f1, f2]).unwrap();
        u_range = [
            u_range[0].min(u[0].min(u[1])),
            u_range[1].max(u[0].max(u[1])),
        ];
        assert_eq!(p.set_real(&[pf1, pf2], &u), OK);
        assert_eq!(c.do_step(t, h), OK, "{:?}", raw::log_of(name));
        assert_eq!(p.do_step(t, h), OK);
        t += h;
        let r = c.get_real(&position_ref).unwrap();
        err = ((x[0] - r[0]).powi(2) + (x[1] - r[1]).powi(2)).sqrt();
        if std::env::var("TRACE").is_ok() && ((t / h).round() as usize) % 25 == 1 {
            let te = c.get_real(&[vr(&cm, "tracking_error")]).unwrap()[0];
            eprintln!(
                "{name} t={t:.2} err={te:.4} u=({:.3},{:.3}) x=({:.4},{:.4},{:.4})",
                u[0], u[1], x[0], x[1], x[2]
            );
        }
    }
    Flight {
        final_position_error: err,
        u_range,
    }
}

#[test]
fn lqr_and_mpc_fmus_fly_the_embedded_reference_with_the_plant_fmu() {
    // The load vehicle's embedded reference is the window plan (3.1 s), the plain
    // quadrotor's a 6 s flight: both end at rest well before the time flown.
    for (family, seconds) in [(&LOAD, 5.0), (&QUADROTOR, 7.0)] {
        for fmu in [family.lqr, family.mpc] {
            let c = load(fmu);
            let flight = closed_loop(family, &c, &format!("loop-{fmu}"), None, seconds);
            assert!(
                flight.final_position_error < 0.02,
                "{fmu}: final position error {}",
                flight.final_position_error
            );
            assert!(
                flight.u_range[0] >= 0.0 && flight.u_range[1] <= 5.7 + 1e-9,
                "{fmu}: {:?}",
                flight.u_range
            );
        }
        let mpc = load(family.mpc);
        let tight = closed_loop(
            family,
            &mpc,
            &format!("loop-{}-tight", family.mpc),
            Some(3.8),
            seconds,
        );
        assert!(
            tight.u_range[1] <= 3.8 + 1e-9,
            "{}: exceeded its limit: {:?}",
            family.mpc,
            tight.u_range
        );
    }
}

fn initialize_with(
    fmu: &RawFmu,
    name: &str,
    set: impl Fn(&raw::Instance, &ModelInfo) -> i32,
) -> i32 {
    let m = md(fmu);
    let i = fmu.instantiate(name);
    assert_eq!(i.enter_init(), OK);
    let s = set(&i, &m);
    if s != OK {
        return s;
    }
    i.exit_init()
}

fn reference_file(dir: &std::path::Path, header: &str, rows: &[&str]) -> std::path::PathBuf {
    let mut text = format!("{header}\n");
    for r in rows {
        text.push_str(r);
        text.push('\n');
    }
    let p = dir.join("ref.csv");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn bad_references_and_settings_are_refused_with_file_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    for family in &FAMILIES {
        for fmu_name in [family.lqr, family.mpc] {
            let fmu = load(fmu_name);
            let tag = |s: &str| format!("{fmu_name}-{s}");
            let set_ref = |path: String| {
                move |i: &raw::Instance, m: &ModelInfo| {
                    i.set_string(&[vr(m, "reference")], &[&path])
                }
            };
            let table = |rows: &[&str]| reference_file(dir.path(), family.header, rows);
            let missing = dir.path().join("nope.csv").display().to_string();
            assert_eq!(
                initialize_with(&fmu, &tag("missing"), set_ref(missing.clone())),
                ERROR
            );
            assert!(raw::logged_error(&tag("missing"), &missing));
            let ok = family.row("0", "0");
            // The third state (column 4) is not a number.
            let mut cells: Vec<String> = family
                .row("0.1", "0")
                .split(',')
                .map(String::from)
                .collect();
            cells[3] = "abc".into();
            let bad = table(&[&ok, &cells.join(",")]);
            assert_eq!(
                initialize_with(
                    &fmu,
                    &tag("bad"),
                    set_ref(format!("file://{}", bad.display()))
                ),
                ERROR
            );
            let column_4 = family.header.split(',').nth(3).unwrap();
            assert!(
                raw::logged_error(&tag("bad"), &format!("line 3, column 4 ({column_4})")),
                "{:?}",
                raw::log_of(&tag("bad"))
            );
            let back = table(&[&ok, &family.row("0.5", "0"), &family.row("0.2", "0")]);
            assert_eq!(
                initialize_with(&fmu, &tag("back"), set_ref(back.display().to_string())),
                ERROR
            );
            assert!(raw::logged_error(
                &tag("back"),
                "line 4: time 0.2 does not increase"
            ));
            let short = table(&[&ok, "0.5,0,0"]);
            assert_eq!(
                initialize_with(&fmu, &tag("short"), set_ref(short.display().to_string())),
                ERROR
            );
            assert!(raw::logged_error(&tag("short"), "line 3: 3 fields"));
            // The other vehicle's table: refused naming the first state column it lacks.
            let other = FAMILIES.iter().find(|f| f.header != family.header).unwrap();
            let foreign = reference_file(
                dir.path(),
                other.header,
                &[&other.row("0", "0"), &other.row("1", "0")],
            );
            assert_eq!(
                initialize_with(
                    &fmu,
                    &tag("foreign"),
                    set_ref(foreign.display().to_string())
                ),
                ERROR
            );
            assert!(
                raw::logged_error(
                    &tag("foreign"),
                    &format!("the header lacks column \"{}\"", family.states[0])
                ),
                "{:?}",
                raw::log_of(&tag("foreign"))
            );
            let empty = table(&[]);
            assert_eq!(
                initialize_with(&fmu, &tag("empty"), set_ref(empty.display().to_string())),
                ERROR
            );
            // Settings.
            let weight = family.first_weight;
            assert_eq!(
                initialize_with(&fmu, &tag("q"), |i, m| i
                    .set_real(&[vr(m, weight)], &[-1.0])),
                ERROR
            );
            assert!(raw::logged_error(
                &tag("q"),
                &format!("{weight} = -1 is below its minimum 0")
            ));
            assert_eq!(
                initialize_with(&fmu, &tag("limits"), |i, m| i
                    .set_real(&[vr(m, "F_min"), vr(m, "F_max")], &[5.0, 1.0])),
                ERROR
            );
            assert!(raw::logged_error(&tag("limits"), "F_min = 5 and F_max = 1"));
            assert_eq!(
                initialize_with(&fmu, &tag("nan"), |i, m| i
                    .set_real(&[vr(m, family.model_mass)], &[f64::NAN])),
                ERROR
            );
            let int_param = if fmu_name == family.mpc {
                "N"
            } else {
                "lqr_mode"
            };
            assert_eq!(
                initialize_with(&fmu, &tag("int"), |i, m| i
                    .set_integer(&[vr(m, int_param)], &[0])),
                ERROR
            );
            assert!(raw::logged_error(&tag("int"), int_param));
        }
    }
}

#[test]
fn commands_are_held_between_samples_and_bad_steps_are_refused() {
    for family in &FAMILIES {
        held_commands_and_bad_steps(family.mpc, family.states[0]);
    }
}

fn held_commands_and_bad_steps(mpc: &str, first_state: &str) {
    let fmu = load(mpc);
    let m = md(&fmu);
    let tag = |s: &str| format!("{mpc}-{s}");
    let i = fmu.instantiate(&tag("hold"));
    assert_eq!(i.setup(None, 0.0, None), OK);
    assert_eq!(i.enter_init(), OK);
    assert_eq!(i.exit_init(), OK);
    let (f1, y) = (vr(&m, "F1"), vr(&m, first_state));
    let u0 = i.get_real(&[f1]).unwrap()[0];
    // Half a sample: the measurement changes, the held command does not.
    assert_eq!(i.do_step(0.0, 0.005), OK);
    assert_eq!(i.set_real(&[y], &[0.3]), OK);
    assert_eq!(i.get_real(&[f1]).unwrap()[0], u0);
    assert_eq!(i.do_step(0.005, 0.005), OK);
    // A read before any input is set at the next sample gives the held command; once the
    // measurement of that instant is set, its command.
    assert_eq!(i.get_real(&[f1]).unwrap()[0], u0);
    assert_eq!(i.set_real(&[y], &[0.3]), OK);
    assert_ne!(i.get_real(&[f1]).unwrap()[0], u0);
    assert_eq!(i.do_step(0.01, 0.015), ERROR, "1.5 samples");
    assert!(raw::logged_error(
        &tag("hold"),
        "not a whole number of sample periods"
    ));
    let j = fmu.instantiate(&tag("cross"));
    assert_eq!(j.enter_init(), OK);
    assert_eq!(j.exit_init(), OK);
    assert_eq!(j.do_step(0.0, 0.006), OK);
    assert_eq!(j.do_step(0.006, 0.006), ERROR, "crosses the sample at 0.01");
    assert!(raw::logged_error(
        &tag("cross"),
        "crosses the sample instant"
    ));
    let k = fmu.instantiate(&tag("multi"));
    assert_eq!(k.enter_init(), OK);
    assert_eq!(k.exit_init(), OK);
    assert_eq!(k.do_step(0.0, 0.02), OK, "two whole samples are accepted");
    assert!(raw::log_of(&tag("multi"))
        .iter()
        .any(|l| l.message.contains("spans 2 samples")));
}

#[test]
fn reset_state_restore_and_side_by_side_instances() {
    for family in &FAMILIES {
        reset_restore_side_by_side(family.mpc, family.states);
    }
}

fn reset_restore_side_by_side(mpc: &str, state_names: &[&str]) {
    let fmu = load(mpc);
    let m = md(&fmu);
    let states: Vec<u32> = state_names.iter().map(|s| vr(&m, s)).collect();
    let (f1, f2) = (vr(&m, "F1"), vr(&m, "F2"));
    let run = |i: &raw::Instance, t0: f64, n: usize| -> Vec<f64> {
        let mut out = Vec::new();
        let mut t = t0;
        for k in 0..n {
            let x: Vec<f64> = (0..states.len())
                .map(|s| 0.01 * ((k + s) as f64).sin())
                .collect();
            assert_eq!(i.set_real(&states, &x), OK);
            out.extend(i.get_real(&[f1, f2]).unwrap());
            assert_eq!(i.do_step(t, 0.01), OK);
            t = t0 + (k + 1) as f64 * 0.01;
        }
        out
    };
    let init = |name: &str, f_max: f64| {
        let i = fmu.instantiate(name);
        assert_eq!(i.enter_init(), OK);
        assert_eq!(i.set_real(&[vr(&m, "F_max")], &[f_max]), OK);
        assert_eq!(i.exit_init(), OK);
        i
    };
    let a = init(&format!("{mpc}-a"), 5.7);
    let first = run(&a, 0.0, 30);
    let b = init(&format!("{mpc}-b"), 3.0);
    let other = run(&b, 0.0, 30);
    assert_ne!(first, other);
    // Reset and again: the same commands.
    assert_eq!(a.reset(), OK);
    assert_eq!(a.enter_init(), OK);
    assert_eq!(a.exit_init(), OK);
    assert_eq!(run(&a, 0.0, 30), first);
    // State save and restore, and through serialization into another instance.
    let c = init(&format!("{mpc}-c"), 5.7);
    run(&c, 0.0, 10);
    let mut s = std::ptr::null_mut();
    assert_eq!(c.get_state(&mut s), OK);
    let bytes = c.serialize(s).unwrap();
    let cont = run(&c, 0.1, 20);
    assert_eq!(c.set_state(s), OK);
    assert_eq!(run(&c, 0.1, 20), cont);
    let d = fmu.instantiate(&format!("{mpc}-d"));
    let mut s2 = std::ptr::null_mut();
    assert_eq!(d.deserialize(&bytes, &mut s2), OK);
    assert_eq!(d.set_state(s2), OK);
    assert_eq!(run(&d, 0.1, 20), cont);
    assert_eq!(c.free_state(&mut s), OK);
    assert_eq!(d.free_state(&mut s2), OK);
    assert_eq!(
        first[..20],
        cont[..0]
            .iter()
            .chain(first[..20].iter())
            .copied()
            .collect::<Vec<_>>()[..]
    );
    // MPC diagnostics are there: a path that solved the QP (0 unconstrained, no iterations;
    // 1 to 4 iterative), no fallback.
    let path = c.get_integers(&[vr(&m, "qp_path")]).unwrap()[0];
    let iterations = c.get_integers(&[vr(&m, "qp_iterations")]).unwrap()[0];
    assert!((0..=4).contains(&path), "qp_path {path}");
    assert_eq!(
        iterations > 0,
        path > 0,
        "qp_path {path}, qp_iterations {iterations}"
    );
    assert_eq!(c.get_integers(&[vr(&m, "fallback_count")]).unwrap()[0], 0);
    let _ = ValueType::Real;
}
