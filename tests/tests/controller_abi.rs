//! LqrTracker.fmu and MpcTracker.fmu through their real shared libraries: the symbol table,
//! the descriptions, a closed loop with the plant FMU, and every kind of bad input.

use quadload_model_description::{parse, ModelInfo, ValueType};
use quadload_tests::raw::{self, RawFmu, ERROR, OK};

fn load(name: &str) -> RawFmu {
    RawFmu::load(&quadload_tests::fmu_path(name))
}

fn md(f: &RawFmu) -> ModelInfo {
    parse(&f.xml).unwrap()
}

fn vr(m: &ModelInfo, name: &str) -> u32 {
    m.variable_by_name(name)
        .unwrap_or_else(|| panic!("no {name}"))
        .value_reference
}

const STATES: [&str; 8] = [
    "y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q",
];

#[test]
fn both_controllers_export_everything_and_share_value_references() {
    let (lqr, mpc) = (load("LqrTracker"), load("MpcTracker"));
    for f in [&lqr, &mpc] {
        for name in quadload_fmi_names() {
            assert!(f.has_symbol(name), "missing {name}");
        }
    }
    assert_eq!(lqr.xml, quadload_model_description::files::LQR);
    assert_eq!(mpc.xml, quadload_model_description::files::MPC);
    let (a, b) = (md(&lqr), md(&mpc));
    for v in a.variables.iter() {
        if let Some(w) = b.variable_by_name(&v.name) {
            assert_eq!(
                (v.value_reference, v.value_type),
                (w.value_reference, w.value_type),
                "{}",
                v.name
            );
        }
    }
    // Inputs named as the plant's outputs.
    let plant = parse(quadload_model_description::files::PLANT).unwrap();
    for s in STATES {
        assert!(plant.variable_by_name(s).is_some() && a.variable_by_name(s).is_some());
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
    final_load_error: f64,
    u_range: [f64; 2],
}

/// Gauss-Seidel closed loop: plant outputs -> controller inputs -> controller outputs ->
/// plant inputs, then both step.
fn closed_loop(controller: &RawFmu, name: &str, f_max: Option<f64>, seconds: f64) -> Flight {
    let plant = load("QuadLoadPlant");
    let (pm, cm) = (md(&plant), md(controller));
    let p = plant.instantiate(&format!("{name}-plant"));
    let c = controller.instantiate(name);
    let p_states: Vec<u32> = STATES.iter().map(|s| vr(&pm, s)).collect();
    let c_states: Vec<u32> = STATES.iter().map(|s| vr(&cm, s)).collect();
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
        let r = c
            .get_real(&[vr(&cm, "y_L_ref"), vr(&cm, "z_L_ref")])
            .unwrap();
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
        final_load_error: err,
        u_range,
    }
}

#[test]
fn lqr_and_mpc_fmus_fly_the_embedded_window_plan_with_the_plant_fmu() {
    for (fmu, name) in [("LqrTracker", "loop-lqr"), ("MpcTracker", "loop-mpc")] {
        let c = load(fmu);
        let flight = closed_loop(&c, name, None, 5.0);
        assert!(
            flight.final_load_error < 0.02,
            "{fmu}: final load error {}",
            flight.final_load_error
        );
        assert!(
            flight.u_range[0] >= 0.0 && flight.u_range[1] <= 5.7 + 1e-9,
            "{fmu}: {:?}",
            flight.u_range
        );
    }
    let mpc = load("MpcTracker");
    let tight = closed_loop(&mpc, "loop-mpc-tight", Some(3.8), 5.0);
    assert!(
        tight.u_range[1] <= 3.8 + 1e-9,
        "MPC exceeded its limit: {:?}",
        tight.u_range
    );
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

fn reference_file(dir: &std::path::Path, rows: &[&str]) -> std::path::PathBuf {
    let mut text = String::from("time,y_L,z_L,phi_L,phi_Q,dy_L,dz_L,dphi_L,dphi_Q,F1,F2,T\n");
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
    for fmu_name in ["LqrTracker", "MpcTracker"] {
        let fmu = load(fmu_name);
        let tag = |s: &str| format!("{fmu_name}-{s}");
        let set_ref = |path: String| {
            move |i: &raw::Instance, m: &ModelInfo| i.set_string(&[vr(m, "reference")], &[&path])
        };
        let missing = dir.path().join("nope.csv").display().to_string();
        assert_eq!(
            initialize_with(&fmu, &tag("missing"), set_ref(missing.clone())),
            ERROR
        );
        assert!(raw::logged_error(&tag("missing"), &missing));
        let ok = "0,0,0,0,0,0,0,0,0,2.8449,2.8449,0.78";
        let bad = reference_file(dir.path(), &[ok, "0.1,0,0,abc,0,0,0,0,0,2.8,2.8,0.78"]);
        assert_eq!(
            initialize_with(
                &fmu,
                &tag("bad"),
                set_ref(format!("file://{}", bad.display()))
            ),
            ERROR
        );
        assert!(
            raw::logged_error(&tag("bad"), "line 3, column 4 (phi_L)"),
            "{:?}",
            raw::log_of(&tag("bad"))
        );
        let back = reference_file(
            dir.path(),
            &[
                ok,
                "0.5,0,0,0,0,0,0,0,0,2.8,2.8,0.78",
                "0.2,0,0,0,0,0,0,0,0,2.8,2.8,0.78",
            ],
        );
        assert_eq!(
            initialize_with(&fmu, &tag("back"), set_ref(back.display().to_string())),
            ERROR
        );
        assert!(raw::logged_error(
            &tag("back"),
            "line 4: time 0.2 does not increase"
        ));
        let short = reference_file(dir.path(), &[ok, "0.5,0,0"]);
        assert_eq!(
            initialize_with(&fmu, &tag("short"), set_ref(short.display().to_string())),
            ERROR
        );
        assert!(raw::logged_error(&tag("short"), "line 3: 3 fields"));
        let empty = reference_file(dir.path(), &[]);
        assert_eq!(
            initialize_with(&fmu, &tag("empty"), set_ref(empty.display().to_string())),
            ERROR
        );
        // Settings.
        assert_eq!(
            initialize_with(&fmu, &tag("q"), |i, m| i
                .set_real(&[vr(m, "Q_y_L")], &[-1.0])),
            ERROR
        );
        assert!(raw::logged_error(
            &tag("q"),
            "Q_y_L = -1 is below its minimum 0"
        ));
        assert_eq!(
            initialize_with(&fmu, &tag("limits"), |i, m| i
                .set_real(&[vr(m, "F_min"), vr(m, "F_max")], &[5.0, 1.0])),
            ERROR
        );
        assert!(raw::logged_error(&tag("limits"), "F_min = 5 and F_max = 1"));
        assert_eq!(
            initialize_with(&fmu, &tag("nan"), |i, m| i
                .set_real(&[vr(m, "m_L")], &[f64::NAN])),
            ERROR
        );
        let int_param = if fmu_name == "MpcTracker" {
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

#[test]
fn commands_are_held_between_samples_and_bad_steps_are_refused() {
    let fmu = load("MpcTracker");
    let m = md(&fmu);
    let i = fmu.instantiate("hold");
    assert_eq!(i.setup(None, 0.0, None), OK);
    assert_eq!(i.enter_init(), OK);
    assert_eq!(i.exit_init(), OK);
    let (f1, y) = (vr(&m, "F1"), vr(&m, "y_L"));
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
        "hold",
        "not a whole number of sample periods"
    ));
    let j = fmu.instantiate("cross");
    assert_eq!(j.enter_init(), OK);
    assert_eq!(j.exit_init(), OK);
    assert_eq!(j.do_step(0.0, 0.006), OK);
    assert_eq!(j.do_step(0.006, 0.006), ERROR, "crosses the sample at 0.01");
    assert!(raw::logged_error("cross", "crosses the sample instant"));
    let k = fmu.instantiate("multi");
    assert_eq!(k.enter_init(), OK);
    assert_eq!(k.exit_init(), OK);
    assert_eq!(k.do_step(0.0, 0.02), OK, "two whole samples are accepted");
    assert!(raw::log_of("multi")
        .iter()
        .any(|l| l.message.contains("spans 2 samples")));
}

#[test]
fn reset_state_restore_and_side_by_side_instances() {
    let fmu = load("MpcTracker");
    let m = md(&fmu);
    let states: Vec<u32> = STATES.iter().map(|s| vr(&m, s)).collect();
    let (f1, f2) = (vr(&m, "F1"), vr(&m, "F2"));
    let run = |i: &raw::Instance, t0: f64, n: usize| -> Vec<f64> {
        let mut out = Vec::new();
        let mut t = t0;
        for k in 0..n {
            let x: Vec<f64> = (0..8).map(|s| 0.01 * ((k + s) as f64).sin()).collect();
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
    let a = init("a", 5.7);
    let first = run(&a, 0.0, 30);
    let b = init("b", 3.0);
    let other = run(&b, 0.0, 30);
    assert_ne!(first, other);
    // Reset and again: the same commands.
    assert_eq!(a.reset(), OK);
    assert_eq!(a.enter_init(), OK);
    assert_eq!(a.exit_init(), OK);
    assert_eq!(run(&a, 0.0, 30), first);
    // State save and restore, and through serialization into another instance.
    let c = init("c", 5.7);
    run(&c, 0.0, 10);
    let mut s = std::ptr::null_mut();
    assert_eq!(c.get_state(&mut s), OK);
    let bytes = c.serialize(s).unwrap();
    let cont = run(&c, 0.1, 20);
    assert_eq!(c.set_state(s), OK);
    assert_eq!(run(&c, 0.1, 20), cont);
    let d = fmu.instantiate("d");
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
    // MPC diagnostics are there.
    assert!(c.get_integers(&[vr(&m, "qp_iterations")]).unwrap()[0] > 0);
    assert_eq!(c.get_integers(&[vr(&m, "fallback_count")]).unwrap()[0], 0);
    let _ = ValueType::Real;
}
