//! Step time of the trackers on the window scenario's plan: one LQR command, one MPC command
//! (QP build plus solve) for N = 20 and N = 40, the paper's MPC (`mpc_step`) and ours
//! (`mpc_obstacles_step`: the corridor's obstacle rows and offset-free tracking). Targets:
//! MPC N = 20 median under 500 us, with obstacle rows under 1 ms; LQR under 5 us.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use quadload_control::mpc::Mpc;
use quadload_control::offset_free::Disturbance;
use quadload_control::schedule::{Schedule, TrackerSettings};
use quadload_planner::plan::{plan, PlanOptions};
use quadload_planner::scenario::Scenario;
use quadload_reference::corridor::Corridor;
use quadload_reference::Reference;
use std::hint::black_box;

fn window() -> (Reference, Scenario, Corridor) {
    let path = format!("{}/../scenarios/window.toml", env!("CARGO_MANIFEST_DIR"));
    let sc = Scenario::load(&path).unwrap();
    let p = plan(&sc, &PlanOptions::default()).unwrap();
    let corridor = quadload_planner::corridor::corridor(&sc, &p.trajectory).unwrap();
    (p.reference(), sc, corridor)
}

fn bench(c: &mut Criterion) {
    let (reference, sc, corridor) = window();
    let settings = |n| TrackerSettings {
        params: sc.params,
        f_max: sc.bounds.f_max,
        horizon: n,
        ..TrackerSettings::default()
    };
    let schedule = Schedule::new(&reference, settings(20)).unwrap();
    // Measured states near the reference, cycling through the flight.
    let samples: Vec<(usize, quadload_physics::State)> = (0..300)
        .map(|j| {
            let mut x = schedule.x[j];
            x[0] += 0.02 * (j as f64 * 0.37).sin();
            x[2] += 0.03 * (j as f64 * 0.11).cos();
            (j, x)
        })
        .collect();
    let mut k = 0;
    c.bench_function("lqr_step", |b| {
        b.iter(|| {
            let (j, x) = &samples[k % samples.len()];
            k += 1;
            black_box(schedule.lqr(*j, x))
        })
    });
    let mut group = c.benchmark_group("mpc_step");
    for n in [20usize, 40] {
        let schedule = Schedule::new(&reference, settings(n)).unwrap();
        let mut mpc = Mpc::new(n);
        let mut k = 0;
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| {
                let (j, x) = &samples[k % samples.len()];
                k += 1;
                black_box(mpc.command(&schedule, *j, x))
            })
        });
        assert_eq!(mpc.fallbacks, 0, "the benchmark's QPs must all solve");
    }
    group.finish();
    let mut group = c.benchmark_group("mpc_obstacles_step");
    for n in [20usize, 40] {
        let schedule = Schedule::with_corridor(&reference, settings(n), Some(&corridor)).unwrap();
        assert!(schedule.has_obstacle_rows());
        let mut mpc = Mpc::new(n);
        let disturbance = Disturbance {
            mass_error: 0.008,
            ..Disturbance::none()
        };
        let mut k = 0;
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| {
                let (j, x) = &samples[k % samples.len()];
                k += 1;
                black_box(mpc.command_to(&schedule, *j, x, &disturbance))
            })
        });
        assert_eq!(mpc.fallbacks, 0, "the benchmark's QPs must all solve");
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
