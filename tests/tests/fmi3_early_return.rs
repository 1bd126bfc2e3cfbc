//! The FMI 3.0 load plant under our master's Co-Simulation with early return and event mode
//! (`quadload_master::single::CoSimulationMode`), a second host beside fmpy's
//! (`tests/python/test_fmi3_units.py`): the plant stops its step at each switch of the cable,
//! the master handles the event and steps on from there, and at every communication point the
//! flight equals the flight of a host that steps over the switches; the unit without events
//! (the tracker) is refused event mode by name, since it does not declare it.

use quadload_master::input::InputTable;
use quadload_master::single::{simulate_with, CoSimulationMode, SimulateOptions};
use quadload_master::SimulationResult;
use quadload_tests::{flip_thrusts, fmu_dir};

const H: f64 = 0.01;
const STEPS: usize = 120;
const STATES: [&str; 8] = [
    "y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q",
];

/// The flip's thrusts held over each step: every switch given twice (a step change).
fn flip_table() -> InputTable {
    let (mut time, mut f1, mut f2) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..STEPS {
        let [a, b] = flip_thrusts(k);
        for t in [k as f64 * H, (k + 1) as f64 * H] {
            time.push(t);
            f1.push(a);
            f2.push(b);
        }
    }
    InputTable::new("flip", vec!["F1".into(), "F2".into()], time, vec![f1, f2]).unwrap()
}

fn fly(mode: CoSimulationMode) -> SimulationResult {
    let plant = fmu_dir().join("fmi3").join("QuadLoadPlant.fmu");
    assert!(
        plant.is_file(),
        "{} is missing: run `quadload fmu`",
        plant.display()
    );
    let mut outputs: Vec<String> = STATES.iter().map(|s| s.to_string()).collect();
    outputs.push("cable_slack".into());
    let options = SimulateOptions {
        stop_time: Some(STEPS as f64 * H),
        output_interval: Some(H),
        input: Some(flip_table()),
        output_variables: Some(outputs),
        ..SimulateOptions::default()
    };
    simulate_with(&plant, &options, mode, &mut |_, _| {}).unwrap()
}

fn on_grid(t: f64) -> bool {
    (t / H - (t / H).round()).abs() < 1e-7
}

#[test]
fn the_plant_stops_at_each_switch_of_the_cable_and_flies_the_same_flight() {
    let plain = fly(CoSimulationMode::default());
    let early = fly(CoSimulationMode {
        event_mode: true,
        early_return: true,
    });
    let (tp, te) = (plain.time(), early.time());
    assert!(tp.iter().all(|&t| on_grid(t)));
    let mut stops: Vec<f64> = te.iter().copied().filter(|&t| !on_grid(t)).collect();
    stops.dedup();
    // The flip slackens the cable and it becomes taut again: two switches at least.
    assert!(stops.len() >= 2, "the plant returned early at {stops:?}");
    let slack = early.column("cable_slack").unwrap();
    for &s in &stops {
        let at = te.iter().rposition(|&t| t == s).unwrap();
        let before = te.iter().rposition(|&t| t < s && on_grid(t)).unwrap();
        assert_ne!(
            slack[at], slack[before],
            "a stop at t = {s} without a switch"
        );
    }
    // The first row of each communication point, as the plain run records it.
    let mut rows = Vec::new();
    for (i, &t) in te.iter().enumerate() {
        if on_grid(t) && rows.last().is_none_or(|&(j, _): &(usize, f64)| te[j] != t) {
            rows.push((i, t));
        }
    }
    assert_eq!(rows.len(), tp.len());
    for name in STATES {
        let (a, b) = (plain.column(name).unwrap(), early.column(name).unwrap());
        for (k, &(i, t)) in rows.iter().enumerate() {
            assert!((t - tp[k]).abs() < 1e-9);
            let gap = (a[k] - b[i]).abs();
            assert!(gap <= 1e-9, "{name} at t = {t}: {} vs {}", a[k], b[i]);
        }
    }
}

#[test]
fn a_unit_without_events_is_refused_event_mode() {
    let tracker = fmu_dir().join("fmi3").join("LqrTracker.fmu");
    let mode = CoSimulationMode {
        event_mode: true,
        early_return: false,
    };
    let e = simulate_with(&tracker, &SimulateOptions::default(), mode, &mut |_, _| {}).unwrap_err();
    assert!(e.to_string().contains("hasEventMode"), "{e}");
}
