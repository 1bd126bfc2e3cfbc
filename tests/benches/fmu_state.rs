//! What saving and restoring an FMU state costs, against one communication step, through
//! the real shared libraries: for the load plant and for each tracker of the load vehicle,
//! in a closed loop stopped after 1 s of the embedded window plan (10 ms steps), the
//! tracker measuring the plant.
//!
//! Per FMU: `doStep` (one 10 ms step with its inputs set and outputs read, as a master
//! makes it; every timed step starts from the saved state, restored outside the timed
//! region), `getFMUstate` (into an existing state), `setFMUstate`, `serializeFMUstate`
//! (size and bytes) and `deSerializeFMUstate` (into an existing state, the bytes of the
//! saved state, the instance initialized as the one that saved it), and deserializing into
//! an instance that was only instantiated. A host that rolls back every step pays one get or
//! set per step: the ratio to `doStep` is what this measures.
//!
//! `QUADLOAD_BASELINE_FMU_DIR=DIR` measures the FMUs packaged in `DIR` too (labels
//! `baseline/...`), in the same run: another build's figures to compare with, under the same
//! load of the machine.

use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, BenchmarkGroup, Criterion};
use quadload_model_description::parse;
use quadload_tests::raw::{FmuState, Instance, RawFmu, OK};

const STATES: [&str; 8] = [
    "y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q",
];
/// The closed loop's step (s) and how many steps it flies before the state is saved.
const H: f64 = 0.01;
const STEPS_BEFORE: usize = 100;

/// A plant and a tracker, each with the value references the loop uses.
struct Loop<'a> {
    plant: Instance<'a>,
    tracker: Instance<'a>,
    plant_states: Vec<u32>,
    tracker_states: Vec<u32>,
    plant_thrusts: [u32; 2],
    tracker_thrusts: [u32; 2],
}

impl Loop<'_> {
    /// One step from `t`: the tracker measures the plant, the plant gets its command.
    fn step(&self, t: f64) {
        let x = self.plant.get_real(&self.plant_states).unwrap();
        assert_eq!(self.tracker.set_real(&self.tracker_states, &x), OK);
        let u = self.tracker.get_real(&self.tracker_thrusts).unwrap();
        assert_eq!(self.plant.set_real(&self.plant_thrusts, &u), OK);
        assert_eq!(self.tracker.do_step(t, H), OK);
        assert_eq!(self.plant.do_step(t, H), OK);
    }
}

fn closed_loop<'a>(plant: &'a RawFmu, tracker: &'a RawFmu, name: &str) -> Loop<'a> {
    let (pm, cm) = (parse(&plant.xml).unwrap(), parse(&tracker.xml).unwrap());
    let vrs = |md: &quadload_model_description::ModelInfo, names: &[&str]| -> Vec<u32> {
        names
            .iter()
            .map(|n| md.variable_by_name(n).unwrap().value_reference)
            .collect()
    };
    let l = Loop {
        plant: plant.instantiate(&format!("{name}-plant")),
        tracker: tracker.instantiate(name),
        plant_states: vrs(&pm, &STATES),
        tracker_states: vrs(&cm, &STATES),
        plant_thrusts: [vrs(&pm, &["F1"])[0], vrs(&pm, &["F2"])[0]],
        tracker_thrusts: [vrs(&cm, &["F1"])[0], vrs(&cm, &["F2"])[0]],
    };
    for i in [&l.plant, &l.tracker] {
        assert_eq!(i.setup(None, 0.0, None), OK);
        assert_eq!(i.enter_init(), OK);
    }
    assert_eq!(l.plant.exit_init(), OK);
    let x = l.plant.get_real(&l.plant_states).unwrap();
    assert_eq!(l.tracker.set_real(&l.tracker_states, &x), OK);
    assert_eq!(l.tracker.exit_init(), OK);
    for k in 0..STEPS_BEFORE {
        l.step(k as f64 * H);
    }
    l
}

/// The state functions of `unit` (saved at `t_saved`), and its step.
fn state_benches(
    group: &mut BenchmarkGroup<'_, criterion::measurement::WallTime>,
    label: &str,
    l: &Loop<'_>,
    unit: &Instance<'_>,
) {
    let t_saved = STEPS_BEFORE as f64 * H;
    let (mut plant_saved, mut saved): (FmuState, FmuState) =
        (std::ptr::null_mut(), std::ptr::null_mut());
    assert_eq!(l.plant.get_state(&mut plant_saved), OK);
    assert_eq!(l.tracker.get_state(&mut saved), OK);
    let unit_saved = if std::ptr::eq(unit, &l.plant) {
        plant_saved
    } else {
        saved
    };
    let restore = || {
        assert_eq!(l.plant.set_state(plant_saved), OK);
        assert_eq!(l.tracker.set_state(saved), OK);
    };
    group.bench_function(format!("{label}/doStep_10ms_closed_loop"), |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                restore();
                let started = Instant::now();
                l.step(t_saved);
                total += started.elapsed();
            }
            total
        })
    });
    restore();
    let mut other: FmuState = std::ptr::null_mut();
    assert_eq!(unit.get_state(&mut other), OK);
    group.bench_function(format!("{label}/getFMUstate"), |b| {
        b.iter(|| assert_eq!(unit.get_state(&mut other), OK))
    });
    group.bench_function(format!("{label}/setFMUstate"), |b| {
        b.iter(|| assert_eq!(unit.set_state(unit_saved), OK))
    });
    group.bench_function(format!("{label}/serializeFMUstate"), |b| {
        b.iter(|| unit.serialize(unit_saved).unwrap())
    });
    let bytes = unit.serialize(unit_saved).unwrap();
    eprintln!("{label}: a serialized state of {} bytes", bytes.len());
    group.bench_function(format!("{label}/deSerializeFMUstate"), |b| {
        b.iter(|| assert_eq!(unit.deserialize(&bytes, &mut other), OK))
    });
    // Into an instance that was only instantiated: it has built nothing it could keep.
    let fresh = unit.fmu.instantiate(&format!("{label}-fresh"));
    let mut into_fresh: FmuState = std::ptr::null_mut();
    assert_eq!(fresh.deserialize(&bytes, &mut into_fresh), OK);
    group.bench_function(format!("{label}/deSerializeFMUstate_fresh_instance"), |b| {
        b.iter(|| assert_eq!(fresh.deserialize(&bytes, &mut into_fresh), OK))
    });
    assert_eq!(fresh.free_state(&mut into_fresh), OK);
    for (i, mut s) in [(&l.plant, plant_saved), (&l.tracker, saved), (unit, other)] {
        assert_eq!(i.free_state(&mut s), OK);
    }
}

fn bench(c: &mut Criterion) {
    let mut builds = vec![(String::new(), quadload_tests::fmu_dir())];
    if let Some(dir) = std::env::var_os("QUADLOAD_BASELINE_FMU_DIR") {
        builds.push(("baseline/".into(), dir.into()));
    }
    let mut group = c.benchmark_group("fmu_state");
    group
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    // Each FMU of both builds back to back, so that both see the machine alike.
    for tracker_name in ["LqrTracker", "MpcTracker"] {
        for (prefix, dir) in &builds {
            let load = |name: &str| RawFmu::load(&dir.join(format!("{name}.fmu")));
            let (plant, tracker) = (load("QuadLoadPlant"), load(tracker_name));
            let name = format!("{prefix}{tracker_name}");
            let l = closed_loop(&plant, &tracker, &format!("bench-{name}"));
            state_benches(&mut group, &name, &l, &l.tracker);
            if tracker_name == "LqrTracker" {
                state_benches(&mut group, &format!("{prefix}QuadLoadPlant"), &l, &l.plant);
            }
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
