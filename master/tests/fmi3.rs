//! The master runs FMI 3.0 FMUs it did not produce: "bounce3" (tests/data/bounce3.c, built
//! against the standard's headers), a ball with an array state whose solution is known in
//! closed form, through both interfaces, with every FMI 3.0 type, FMU states, directional
//! derivatives, faults on demand and calls out of order.

use quadload_master::fmi3::Host;
use quadload_master::fmu::Fmu;
use quadload_master::single::{simulate, simulate_with, CoSimulationMode, SimulateOptions};
use quadload_master::{InputTable, Interface, MasterError, SimulationResult, StopReason};
use quadload_tests::fmi3::{bounce3_description, bounce3_fmu, bounce3_fmu_with, bounce_times};

const G: f64 = 9.81;
const E: f64 = 0.7;
const V_MIN: f64 = 0.1;

/// The ball's height at `t` from h(0) = 1, v(0) = 0 (no input), in closed form.
fn height(t: f64) -> f64 {
    let times = bounce_times(1.0, G, E, V_MIN, f64::INFINITY);
    if t < times[0] {
        return 1.0 - 0.5 * G * t * t;
    }
    let mut v = (2.0 * G).sqrt();
    for (k, &tk) in times.iter().enumerate() {
        v *= E;
        if v < V_MIN {
            return 0.0;
        }
        let next = times.get(k + 1).copied().unwrap_or(f64::INFINITY);
        if t < next {
            let s = t - tk;
            return v * s - 0.5 * G * s * s;
        }
    }
    0.0
}

/// Times that occur twice in a row: the rows before and after an event.
fn event_times(t: &[f64]) -> Vec<f64> {
    t.windows(2)
        .filter(|w| w[0] == w[1])
        .map(|w| w[0])
        .collect()
}

fn opts() -> SimulateOptions {
    SimulateOptions::default()
}

fn run(interface: Interface, o: SimulateOptions) -> Result<SimulationResult, MasterError> {
    let dir = tempfile::tempdir().unwrap();
    let fmu = bounce3_fmu(dir.path(), true);
    simulate(
        &fmu,
        &SimulateOptions {
            interface: Some(interface),
            ..o
        },
    )
}

#[test]
fn co_simulation_follows_the_closed_form_and_records_every_type_as_fmpy_orders_them() {
    let o = SimulateOptions {
        stop_time: Some(3.0),
        ..opts()
    };
    let r = run(Interface::CoSimulation, o).unwrap();
    // fmpy's Recorder order: Float32, Float64, Int8, UInt8, Int16, UInt16, Int32, UInt32,
    // Int64, UInt64, Boolean.
    assert_eq!(
        r.names,
        [
            "h32",
            "x[1]",
            "x[2]",
            "blob_sum",
            "ticks",
            "bounces",
            "label_len",
            "resting"
        ]
    );
    let t = r.time();
    assert_eq!(t.len(), 301, "0..3 at the DefaultExperiment's 0.01");
    let h = r.column("x[1]").unwrap();
    let h32 = r.column("h32").unwrap();
    for (k, &tk) in t.iter().enumerate() {
        assert!(
            (h[k] - height(tk)).abs() < 1e-9,
            "t = {tk}: {} vs {}",
            h[k],
            height(tk)
        );
        assert_eq!(h32[k], h[k] as f32 as f64);
    }
    let bounces = r.column("bounces").unwrap();
    let expected = bounce_times(1.0, G, E, V_MIN, 3.0);
    for (k, &tk) in t.iter().enumerate() {
        let n = expected.iter().filter(|&&b| b <= tk + 1e-12).count();
        assert_eq!(bounces[k] as usize, n, "t = {tk}");
    }
    let ticks = r.column("ticks").unwrap();
    assert!(t
        .iter()
        .zip(&ticks)
        .all(|(t, n)| *n == (t / 0.25 + 1e-9).floor()));
    assert_eq!(r.column("label_len").unwrap()[0], 3.0);
    assert_eq!(
        r.column("blob_sum").unwrap()[0],
        f64::from((1u32 + 2 + 255) & 0xff)
    );
    // At rest from the last bounce on (the 11th, at 2.50 s: 0.7^11 sqrt(2 g) < v_min).
    let resting = r.column("resting").unwrap();
    let rest_from = *expected.last().unwrap();
    assert!(rest_from > 2.4 && rest_from < 2.6, "{rest_from}");
    for (k, &tk) in t.iter().enumerate() {
        assert_eq!(resting[k], f64::from(u8::from(tk >= rest_from)), "t = {tk}");
    }
}

#[test]
fn model_exchange_locates_state_and_time_events_where_the_closed_form_puts_them() {
    let o = SimulateOptions {
        relative_tolerance: Some(1e-10),
        ..opts()
    };
    let r = run(Interface::ModelExchange, o).unwrap();
    let t = r.time();
    let events = event_times(&t);
    let ticks: Vec<f64> = (1..=8).map(|k| k as f64 * 0.25).collect();
    let bounces = bounce_times(1.0, G, E, V_MIN, 2.0);
    let mut expected: Vec<f64> = ticks.iter().chain(&bounces).copied().collect();
    expected.sort_by(f64::total_cmp);
    assert_eq!(events.len(), expected.len(), "{events:?}");
    for (found, want) in events.iter().zip(&expected) {
        let tol = if ticks.contains(want) { 0.0 } else { 1e-8 };
        assert!(
            (found - want).abs() <= tol,
            "event at {found}, expected {want}"
        );
    }
    let h = r.column("x[1]").unwrap();
    for (k, &tk) in t.iter().enumerate() {
        assert!(
            (h[k] - height(tk)).abs() < 1e-6,
            "t = {tk}: {} vs {}",
            h[k],
            height(tk)
        );
    }
    let n = r.column("bounces").unwrap();
    assert_eq!(*n.last().unwrap() as usize, bounces.len());
}

#[test]
fn start_values_of_every_type_and_input_tables_reach_the_fmu() {
    // gain * u = g while enabled: the ball floats; disabled at 0.5 s it falls from 1 m.
    let table = InputTable::parse_csv(
        "time,u,gain,enable\n0,4.905,2,1\n0.5,4.905,2,1\n0.5,4.905,2,0\n2,4.905,2,0\n",
        "table.csv",
    )
    .unwrap();
    for interface in [Interface::CoSimulation, Interface::ModelExchange] {
        let o = SimulateOptions {
            start_values: vec![
                ("label".into(), "hello".into()),
                ("blob".into(), "0a0b0c".into()),
                ("e".into(), "0.5".into()),
            ],
            input: Some(table.clone()),
            stop_time: Some(0.9),
            relative_tolerance: Some(1e-10),
            ..opts()
        };
        let r = run(interface, o).unwrap();
        assert_eq!(r.column("label_len").unwrap()[0], 5.0);
        assert_eq!(r.column("blob_sum").unwrap()[0], 33.0);
        let t = r.time();
        let h = r.column("x[1]").unwrap();
        for (k, &tk) in t.iter().enumerate() {
            let want = if tk <= 0.5 {
                1.0
            } else {
                1.0 - 0.5 * G * (tk - 0.5).powi(2)
            };
            // At 0.5 the row before the input event still floats.
            assert!(
                (h[k] - want).abs() < 1e-7,
                "{interface:?} t = {tk}: {}",
                h[k]
            );
        }
    }
}

#[test]
fn bad_start_values_are_refused_before_instantiation() {
    for (name, value, expected) in [
        ("gain", "300", "-128..=127"),
        ("blob", "0g", "hexadecimal"),
        ("x", "1", "expected 2 values"),
        ("enable", "maybe", "true, false"),
    ] {
        let e = run(
            Interface::CoSimulation,
            SimulateOptions {
                start_values: vec![(name.into(), value.into())],
                ..opts()
            },
        )
        .unwrap_err();
        assert!(matches!(e, MasterError::BadValue { .. }), "{name}: {e}");
        assert!(e.to_string().contains(expected), "{name}: {e}");
    }
}

#[test]
fn early_return_and_event_mode_stop_at_each_bounce() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = bounce3_fmu(dir.path(), true);
    let mode = CoSimulationMode {
        event_mode: true,
        early_return: true,
    };
    let r = simulate_with(&fmu, &opts(), mode, &mut |_, _| {}).unwrap();
    let t = r.time();
    let events = event_times(&t);
    let bounces = bounce_times(1.0, G, E, V_MIN, 2.0);
    assert_eq!(events.len(), bounces.len(), "{events:?}");
    for (found, want) in events.iter().zip(&bounces) {
        assert!((found - want).abs() < 1e-12, "{found} vs {want}");
    }
    // Before the event the ball arrives downward; after it, it leaves upward.
    let v = r.column("x[2]").unwrap();
    let k = t.iter().position(|&x| x == events[0]).unwrap();
    assert!(v[k] < 0.0 && v[k + 1] > 0.0, "{} {}", v[k], v[k + 1]);
    // Asked of an FMI 2.0 FMU, or an FMU without event mode, it is refused.
    let counter = quadload_tests::counter::counter_fmu(dir.path(), true);
    let e = simulate_with(&counter, &opts(), mode, &mut |_, _| {}).unwrap_err();
    assert!(e.to_string().contains("FMI 3.0 Co-Simulation"), "{e}");
    let no_events = bounce3_fmu_with(
        dir.path(),
        "plain.fmu",
        &bounce3_description(true).replace("hasEventMode=\"true\"", "hasEventMode=\"false\""),
    );
    let e = simulate_with(&no_events, &opts(), mode, &mut |_, _| {}).unwrap_err();
    assert!(e.to_string().contains("hasEventMode"), "{e}");
}

#[test]
fn fmu_errors_discards_fatal_errors_and_bad_statuses_are_reported_naming_the_call() {
    let with = |name: &str, value: &str| SimulateOptions {
        start_values: vec![(name.into(), value.into())],
        ..opts()
    };
    let e = run(Interface::CoSimulation, with("error_at", "0.5")).unwrap_err();
    match &e {
        MasterError::Fmi {
            component,
            call,
            status,
            time,
            logged,
            partial,
        } => {
            assert_eq!(
                (component.as_str(), *call, status.as_str()),
                ("bounce3", "fmi3DoStep", "fmi3Error")
            );
            assert!((time - 0.5).abs() < 1e-9, "{time}");
            assert!(logged.as_deref().unwrap_or("").contains("error_at"), "{e}");
            assert_eq!(partial.as_ref().unwrap().len(), 51);
        }
        other => panic!("{other}"),
    }
    let r = run(Interface::CoSimulation, with("discard_at", "0.3")).unwrap();
    match r.stop_reason {
        StopReason::Discarded {
            last_successful_time,
        } => assert!((last_successful_time - 0.3).abs() < 1e-9),
        other => panic!("{other:?}"),
    }
    let e = run(Interface::CoSimulation, with("fatal_at", "0.2")).unwrap_err();
    assert!(e.to_string().contains("fmi3Fatal"), "{e}");
    let e = run(Interface::CoSimulation, with("misbehave", "1")).unwrap_err();
    assert!(
        e.to_string().contains("fmi3DoStep returned fmi3Error"),
        "a status code outside the standard is an error: {e}"
    );
    // terminateSimulation written as the byte 2 reads as true: the run ends there.
    let r = run(Interface::CoSimulation, with("misbehave", "2")).unwrap();
    assert_eq!(r.len(), 2);
}

#[test]
fn fmu_states_restore_and_serialize_to_the_same_trajectory() {
    let dir = tempfile::tempdir().unwrap();
    let path = bounce3_fmu(dir.path(), true);
    let fmu = Fmu::open(&path).unwrap();
    let mut host = Host::new(&fmu, "b").unwrap();
    host.enter_initialization(&fmu, 0.0, &[("e", "0.8")])
        .unwrap();
    host.exit_initialization().unwrap();
    let h = 0.01;
    for k in 0..50 {
        host.do_step(k as f64 * h, h).unwrap();
    }
    let saved = host.save_state().unwrap();
    let bytes = host.serialize_state(saved).unwrap();
    let fly = |host: &mut Host| -> Vec<f64> {
        let mut out = Vec::new();
        for k in 50..120 {
            host.do_step(k as f64 * h, h).unwrap();
            out.extend(host.get_float64(&[1], 2).unwrap());
        }
        out
    };
    let first = fly(&mut host);
    host.restore_state(saved).unwrap();
    assert_eq!(fly(&mut host), first, "restored in memory");
    let back = host.deserialize_state(&bytes).unwrap();
    host.restore_state(back).unwrap();
    assert_eq!(fly(&mut host), first, "restored from its bytes");
    // Directional derivatives of der(x) by x (seed e_v) and by u.
    let d = host
        .directional_derivative(&[2], &[1], &[0.0, 1.0], 2)
        .unwrap();
    assert_eq!(d, [1.0, 0.0]);
    let d = host.directional_derivative(&[2], &[5], &[1.0], 2).unwrap();
    assert_eq!(d, [0.0, 1.0]);
    // A corrupted state, a freed handle and another host's handle are refused.
    let mut bad = bytes.clone();
    bad[0] ^= 1;
    let e = host.deserialize_state(&bad).unwrap_err();
    assert!(e.to_string().contains("fmi3DeserializeFMUState"), "{e}");
    assert!(e.to_string().contains("not a bounce3 state"), "{e}");
    let e = host.deserialize_state(&bytes[..10]).unwrap_err();
    assert!(e.to_string().contains("fmi3Error"), "{e}");
    host.free_state(saved).unwrap();
    let e = host.restore_state(saved).unwrap_err();
    assert!(e.to_string().contains("not a state of this host"), "{e}");
    let mut other = Host::new(&fmu, "other").unwrap();
    let e = other.restore_state(back).unwrap_err();
    assert!(e.to_string().contains("other: fmi3SetFMUState"), "{e}");
}

#[test]
fn calls_out_of_order_and_unknown_references_are_errors_naming_the_instance_and_call() {
    let dir = tempfile::tempdir().unwrap();
    let path = bounce3_fmu(dir.path(), true);
    let fmu = Fmu::open(&path).unwrap();
    let mut host = Host::new(&fmu, "ball").unwrap();
    let e = host.do_step(0.0, 0.1).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("ball: fmi3DoStep returned fmi3Error"),
        "{e}"
    );
    assert!(
        e.to_string().contains("not allowed in the current state"),
        "{e}"
    );
    let e = host.get_float64(&[99], 1).unwrap_err();
    assert!(e.to_string().contains("unknown value reference 99"), "{e}");
    let e = host.get_float64(&[1], 1).unwrap_err();
    assert!(e.to_string().contains("1 values for 2 elements"), "{e}");
    let e = host.set_float64(&[5], &[f64::NAN]).unwrap_err();
    assert!(e.to_string().contains("not finite"), "{e}");
    let e = host
        .enter_initialization(&fmu, 0.0, &[("g", "-1")])
        .and_then(|()| host.exit_initialization())
        .unwrap_err();
    assert!(e.to_string().contains("g must be positive"), "{e}");
    host.reset().unwrap();
    host.enter_initialization(&fmu, 0.0, &[]).unwrap();
    host.exit_initialization().unwrap();
    let e = host.do_step(0.5, 0.1).unwrap_err();
    assert!(e.to_string().contains("communication point 0.5"), "{e}");
    host.terminate().unwrap();
    let e = host.do_step(0.0, 0.1).unwrap_err();
    assert!(e.to_string().contains("fmi3DoStep"), "{e}");
}

#[test]
fn descriptions_the_master_cannot_run_are_refused_before_loading_anything() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            bounce3_description(true).replace(
                "<Float64 name=\"z\"",
                "<Clock name=\"tick\" valueReference=\"99\" causality=\"input\"/><Float64 name=\"z\"",
            ),
            "Clock",
        ),
        (
            bounce3_description(true).replace("modelIdentifier=\"bounce3\"", "modelIdentifier=\"other\""),
            "no binary for this platform",
        ),
        (
            bounce3_description(true).replace("<Dimension start=\"2\"/>", "<Dimension valueReference=\"4\"/>"),
            "not a scalar integer structural parameter",
        ),
        (
            bounce3_description(true).replace("fmiVersion=\"3.0\"", "fmiVersion=\"4.0\""),
            "only FMI 2.0 and FMI 3.0",
        ),
    ];
    for (k, (xml, expected)) in cases.iter().enumerate() {
        let path = bounce3_fmu_with(dir.path(), &format!("bad{k}.fmu"), xml);
        let e = match Fmu::open(&path) {
            Err(e) => e,
            Ok(_) => panic!("case {k} opened"),
        };
        assert!(e.to_string().contains(expected), "case {k}: {e}");
    }
}
