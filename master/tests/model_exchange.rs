//! The master's Model Exchange runner against FMUs with known solutions (the independent C
//! models of `quadload_tests::exchange`: state events, an input, time events) and against
//! the project's plant flown through both of its interfaces.

use quadload_master::single::{simulate, SimulateOptions};
use quadload_master::{InputTable, Interface, MasterError, SimulationResult};
use quadload_tests::exchange::{ball_bounce_times, MeModel};

fn run(model: MeModel, options: SimulateOptions) -> Result<SimulationResult, MasterError> {
    let dir = tempfile::tempdir().unwrap();
    let fmu = model.fmu(dir.path());
    simulate(&fmu, &options)
}

fn tight() -> SimulateOptions {
    SimulateOptions {
        relative_tolerance: Some(1e-10),
        ..Default::default()
    }
}

/// Times that occur twice in a row: the rows before and after an event.
fn event_times(r: &SimulationResult) -> Vec<f64> {
    let t = r.time();
    t.windows(2)
        .filter(|w| w[0] == w[1])
        .map(|w| w[0])
        .collect()
}

#[test]
fn an_fmu_without_co_simulation_runs_as_model_exchange_and_bounces_where_physics_says() {
    let r = run(MeModel::Ball, tight()).unwrap();
    let expected = ball_bounce_times(2.0);
    assert_eq!(expected.len(), 4);
    let found = event_times(&r);
    assert_eq!(found.len(), expected.len(), "{found:?}");
    for (t, e) in found.iter().zip(&expected) {
        assert!((t - e).abs() < 1e-8, "bounce at {t}, expected {e}");
    }
    // Between bounces the ball falls freely: h(t) from the last bounce's speed.
    let (h, v, n) = (
        r.column("h").unwrap(),
        r.column("v").unwrap(),
        r.column("bounces").unwrap(),
    );
    let times = r.time();
    let (g, e) = (9.81f64, 0.7f64);
    let v1 = (2.0 * g).sqrt();
    for (k, &t) in times.iter().enumerate() {
        let bounces = expected.iter().filter(|&&b| b < t).count();
        if expected.iter().any(|b| (b - t).abs() < 1e-6) {
            continue;
        }
        let (t0, h0, v0) = if bounces == 0 {
            (0.0, 1.0, 0.0)
        } else {
            (expected[bounces - 1], 0.0, e.powi(bounces as i32) * v1)
        };
        let s = t - t0;
        assert!(
            (h[k] - (h0 + v0 * s - 0.5 * g * s * s)).abs() < 1e-7,
            "h at {t}"
        );
        assert!((v[k] - (v0 - g * s)).abs() < 1e-7, "v at {t}");
        assert_eq!(n[k] as usize, bounces, "bounces at {t}");
    }
    // The same FMU asked for Co-Simulation is refused, naming the file and the interface.
    let err = run(
        MeModel::Ball,
        SimulateOptions {
            interface: Some(Interface::CoSimulation),
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(matches!(err, MasterError::NoCoSimulation { .. }), "{err}");
    assert!(err.to_string().contains("ball.fmu"), "{err}");
}

#[test]
fn the_oscillator_follows_its_analytic_solution_with_a_held_input() {
    let r = run(MeModel::Oscillator, tight()).unwrap();
    assert!(event_times(&r).is_empty());
    let (x, v) = (r.column("x").unwrap(), r.column("v").unwrap());
    for (k, t) in r.time().into_iter().enumerate() {
        assert!((x[k] - (2.0 * t).cos()).abs() < 1e-8, "x at {t}: {}", x[k]);
        assert!((v[k] + 2.0 * (2.0 * t).sin()).abs() < 2e-8, "v at {t}");
    }
    // u = 1 from t = 1 (a step: an input event): x = 1/4 + (x1 - 1/4) cos(2 s) + v1/2 sin(2 s).
    let table = InputTable::parse_csv("time,u\n0,0\n1,0\n1,1\n3,1\n", "table").unwrap();
    let r = run(
        MeModel::Oscillator,
        SimulateOptions {
            input: Some(table),
            ..tight()
        },
    )
    .unwrap();
    assert_eq!(event_times(&r), vec![1.0]);
    let (x1, v1) = (2.0f64.cos(), -2.0 * 2.0f64.sin());
    let x = r.column("x").unwrap();
    for (k, t) in r.time().into_iter().enumerate() {
        let expected = if t <= 1.0 {
            (2.0 * t).cos()
        } else {
            let s = t - 1.0;
            0.25 + (x1 - 0.25) * (2.0 * s).cos() + v1 / 2.0 * (2.0 * s).sin()
        };
        assert!(
            (x[k] - expected).abs() < 1e-8,
            "x at {t}: {} vs {expected}",
            x[k]
        );
    }
}

#[test]
fn time_events_are_met_exactly_and_change_the_dynamics() {
    let r = run(MeModel::Ticker, tight()).unwrap();
    assert_eq!(event_times(&r), vec![0.25, 0.5, 0.75, 1.0]);
    let (s, n) = (r.column("s").unwrap(), r.column("ticks").unwrap());
    for (k, t) in r.time().into_iter().enumerate() {
        let expected: f64 = (1..=4).map(|j| (t - 0.25 * j as f64).max(0.0)).sum();
        assert!(
            (s[k] - expected).abs() < 1e-12,
            "s at {t}: {} vs {expected}",
            s[k]
        );
        assert!(n[k] >= ((t / 0.25 + 1e-9).floor() - 1.0).max(0.0));
    }
    // A parameter the model refuses: the error names the call, the rows so far are kept.
    let err = run(
        MeModel::Ticker,
        SimulateOptions {
            start_values: vec![("period".into(), "0".into())],
            ..tight()
        },
    )
    .unwrap_err();
    let text = err.to_string();
    assert!(text.contains("fmi2ExitInitializationMode"), "{text}");
    assert!(err.partial_result().is_some());
}

#[test]
fn a_co_simulation_fmu_asked_for_model_exchange_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = quadload_tests::counter::counter_fmu(dir.path(), true);
    let err = simulate(
        &fmu,
        &SimulateOptions {
            interface: Some(Interface::ModelExchange),
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(matches!(err, MasterError::NoModelExchange { .. }), "{err}");
    assert!(
        err.to_string().contains("does not support Model Exchange"),
        "{err}"
    );
}

/// The flip (`quadload_tests::flip_thrusts`) as an input table: slack, then taut again.
const FLIP: &str = "time,F1,F2\n0,0,4\n0.12,0,4\n0.12,4,0\n0.24,4,0\n0.24,2,2\n2,2,2\n";

#[test]
fn the_plant_flies_the_flip_alike_through_model_exchange_and_co_simulation() {
    let path = quadload_tests::fmu_path("QuadLoadPlant");
    let options = |interface| SimulateOptions {
        stop_time: Some(2.0),
        output_interval: Some(0.01),
        relative_tolerance: Some(1e-10),
        input: Some(InputTable::parse_csv(FLIP, "flip").unwrap()),
        interface: Some(interface),
        ..Default::default()
    };
    let me = simulate(&path, &options(Interface::ModelExchange)).unwrap();
    let cs = simulate(&path, &options(Interface::CoSimulation)).unwrap();
    let slack = me.column("cable_slack").unwrap();
    let first_slack = slack.iter().position(|&s| s > 0.5);
    let first_slack = first_slack.expect("the flip must slacken the cable");
    assert!(
        slack[first_slack..].iter().any(|&s| s < 0.5),
        "and the cable must be taut again"
    );
    // Compare at the output grid (the ME run has extra rows at its events).
    let grid = |r: &SimulationResult, name: &str| -> Vec<(f64, f64)> {
        let t = r.time();
        let c = r.column(name).unwrap();
        let mut out: Vec<(f64, f64)> = Vec::new();
        for (k, &tk) in t.iter().enumerate() {
            let on_grid = ((tk / 0.01).round() * 0.01 - tk).abs() < 1e-9;
            if on_grid && out.last().is_none_or(|(tl, _)| (tl - tk).abs() > 1e-9) {
                out.push((tk, c[k]));
            }
        }
        out
    };
    for name in [
        "y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q",
    ] {
        let (a, b) = (grid(&me, name), grid(&cs, name));
        assert_eq!(a.len(), b.len(), "{name}");
        for ((t, x), (_, y)) in a.iter().zip(&b) {
            assert!((x - y).abs() < 1e-6, "{name} at {t}: ME {x}, CS {y}");
        }
    }
    assert!(
        !event_times(&me).is_empty(),
        "the cable's switches are ME events"
    );
}
