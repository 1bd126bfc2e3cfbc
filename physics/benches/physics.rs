//! Costs of the physics kernels the planner and the controllers call in their inner loops.

use criterion::{criterion_group, criterion_main, Criterion};
use quadload_physics::integrator::Settings;
use quadload_physics::{taut, HybridPlant, Input, Params, State};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let p = Params::default();
    let x = State::from([0.1, 0.2, 0.3, -0.2, 0.5, -0.4, 1.0, -0.5]);
    let u = Input::new(2.7, 3.1);
    c.bench_function("taut_derivative", |b| {
        b.iter(|| taut::derivative(&p, black_box(&x), black_box(&u)))
    });
    c.bench_function("taut_jacobians", |b| {
        b.iter(|| taut::jacobians(&p, black_box(&x), black_box(&u)))
    });
    c.bench_function("hybrid_advance_10ms_rtol1e-6", |b| {
        let mut plant = HybridPlant::new(p, State::zeros(), 0.0, Settings::default());
        let mut k = 0u32;
        b.iter(|| {
            if k.is_multiple_of(200) {
                plant.reset_state(State::zeros(), 0.0);
            }
            let d = 0.05 * (0.0314 * k as f64).cos();
            plant
                .advance(&Input::new(2.8449 - d, 2.8449 + d), 0.01)
                .unwrap();
            k += 1;
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
