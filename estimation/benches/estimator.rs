//! What one sample of the estimator costs (a prediction of one 10 ms period in RK4 substeps
//! with its dual-number Jacobian, and the update with every channel), for the load vehicle
//! (23 filter states: 10 link coordinates, 4 forces, the mass error, 12 biases) and the
//! plain quadrotor (15), without and with a latency of 2 samples (two more predictions of
//! the estimate per sample); and what the sensor's sample costs.

use criterion::{criterion_group, criterion_main, Criterion};
use quadload_estimation::model::LOAD_CHANNELS;
use quadload_estimation::{
    Estimator, FilterSettings, ProcessModel, Reading, Sensor, SensorSettings,
};
use quadload_physics::quadrotor::QuadrotorParams;
use quadload_physics::Params;
use std::hint::black_box;

fn readings(channels: usize, hover_z: &[(usize, f64)]) -> Vec<Reading> {
    (0..200u64)
        .map(|k| {
            let mut values: Vec<f64> = (0..channels)
                .map(|c| 0.01 * quadload_noise::standard_normal(1, k, c as u64))
                .collect();
            for &(c, z) in hover_z {
                values[c] += z;
            }
            Reading {
                values,
                valid: true,
            }
        })
        .collect()
}

fn flying<M: ProcessModel>(
    model: M,
    latency: u32,
    hover: f64,
    readings: Vec<Reading>,
) -> impl FnMut() {
    let settings = FilterSettings {
        sensor: SensorSettings {
            latency,
            ..SensorSettings::noise_level(1.0)
        },
        ..FilterSettings::default()
    };
    let fresh = Estimator::new(model, settings).expect("valid settings");
    let mut estimator = fresh.clone();
    let mut k = 0usize;
    move || {
        if k == readings.len() {
            estimator = fresh.clone();
            k = 0;
        }
        black_box(estimator.sample(&readings[k]));
        estimator.applied(&[hover, hover]);
        k += 1;
    }
}

fn bench(c: &mut Criterion) {
    let p = Params::default();
    let hover = 0.5 * p.total_mass() * p.g;
    for latency in [0, 2] {
        let mut step = flying(p, latency, hover, readings(12, &[(9, 1.0)]));
        c.bench_function(&format!("load_estimator_sample_latency{latency}"), |b| {
            b.iter(&mut step)
        });
    }
    let q = QuadrotorParams::default();
    let mut step = flying(q, 0, 0.5 * q.m_q * q.g, readings(6, &[]));
    c.bench_function("quadrotor_estimator_sample", |b| b.iter(&mut step));
    let mut sensor = Sensor::new(SensorSettings::noise_level(1.0), &LOAD_CHANNELS);
    let truth = vec![0.1; 12];
    c.bench_function("load_sensor_sample", |b| {
        b.iter(|| black_box(sensor.take(black_box(&truth))).valid)
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
