//! Cost of one 10 ms `fmi2DoStep` of QuadLoadPlant.fmu at rtol 1e-6 during a swinging
//! maneuver, through the real shared library (target: under 10 us).

use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion};
use quadload_model_description::parse;
use quadload_tests::raw::{RawFmu, OK};

/// Steps per segment: the open-loop maneuver is restarted from the saved initial state every
/// 2 s of simulated time, outside the timed region, so every timed step is mid-maneuver.
const SEGMENT: usize = 200;

fn bench(c: &mut Criterion) {
    let fmu = RawFmu::load(&quadload_tests::fmu_path("QuadLoadPlant"));
    let md = parse(&fmu.xml).unwrap();
    let vr = |n: &str| md.variable_by_name(n).unwrap().value_reference;
    let (f1, f2) = (vr("F1"), vr("F2"));
    let inst = fmu.instantiate("bench");
    assert_eq!(inst.setup(Some(1e-6), 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    let mut start = std::ptr::null_mut();
    assert_eq!(inst.get_state(&mut start), OK);

    let mut group = c.benchmark_group("plant_fmu");
    group.bench_function("doStep_10ms_rtol1e-6_maneuver", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            let mut done = 0u64;
            while done < iters {
                assert_eq!(inst.set_state(start), OK);
                let n = (iters - done).min(SEGMENT as u64);
                let t0 = Instant::now();
                for k in 0..n {
                    let t = k as f64 * 0.01;
                    let d = 0.05 * (2.0 * std::f64::consts::PI * t).cos();
                    inst.set_real(&[f1, f2], &[2.8449 - d, 2.8449 + d]);
                    inst.do_step(t, 0.01);
                }
                total += t0.elapsed();
                done += n;
            }
            total
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
