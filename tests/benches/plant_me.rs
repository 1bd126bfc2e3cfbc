//! QuadLoadPlant.fmu's Model Exchange calls through the real shared library, the function
//! pointers looked up once (as a host holds them): `fmi2SetContinuousStates` +
//! `fmi2GetDerivatives` (an integrator's evaluation; target: under 100 ns), and one full
//! directional-derivative Jacobian of the 10 derivatives by the 10 states and 2 inputs
//! (one `fmi2GetDirectionalDerivative` call per seed column, 12 calls; target: under 1 us),
//! each with the cable taut and slack.

use criterion::{criterion_group, criterion_main, Criterion};
use libloading::Symbol;
use quadload_model_description::parse;
use quadload_tests::raw::{Component, RawFmu, OK};

type Vector = unsafe extern "C" fn(Component, *mut f64, usize) -> i32;
type SetVector = unsafe extern "C" fn(Component, *const f64, usize) -> i32;
type Directional = unsafe extern "C" fn(
    Component,
    *const u32,
    usize,
    *const u32,
    usize,
    *const f64,
    *mut f64,
) -> i32;

fn bench(c: &mut Criterion) {
    let fmu = RawFmu::load(&quadload_tests::fmu_path("QuadLoadPlant"));
    let md = parse(&fmu.xml).unwrap();
    let vr = |n: &str| md.variable_by_name(n).unwrap().value_reference;
    let states: Vec<u32> = md
        .continuous_states
        .iter()
        .map(|s| md.variables[s.state].value_reference)
        .collect();
    let derivatives: Vec<u32> = md
        .continuous_states
        .iter()
        .map(|s| md.variables[s.derivative].value_reference)
        .collect();
    let inputs = [vr("F1"), vr("F2")];
    let nx = states.len();
    // SAFETY: the symbols have the FMI 2.0 signatures; the library outlives the benchmark.
    let (set_states, get_derivatives, directional) = unsafe {
        let s: Symbol<SetVector> = fmu.lib.get(b"fmi2SetContinuousStates\0").unwrap();
        let d: Symbol<Vector> = fmu.lib.get(b"fmi2GetDerivatives\0").unwrap();
        let j: Symbol<Directional> = fmu.lib.get(b"fmi2GetDirectionalDerivative\0").unwrap();
        (*s, *d, *j)
    };
    let mut group = c.benchmark_group("plant_me");
    for mode in ["taut", "slack"] {
        let thrust = [2.9, 2.8];
        let inst = fmu.instantiate_me(&format!("bench-{mode}"));
        assert_eq!(inst.set_real(&inputs, &thrust), OK);
        assert_eq!(inst.setup(None, 0.0, None), OK);
        assert_eq!(inst.enter_init(), OK);
        assert_eq!(inst.exit_init(), OK);
        assert_eq!(
            inst.new_discrete_states()
                .unwrap()
                .new_discrete_states_needed,
            0
        );
        assert_eq!(inst.enter_continuous_time_mode(), OK);
        let mut x = inst.get_continuous_states(nx).unwrap();
        x[2] += 0.3;
        x[6] += 0.5;
        if mode == "slack" {
            // Upside down against the cable the thrust pushes the quadrotor toward the load:
            // the tension indicator is negative and the event switches the cable to slack.
            x[3] = std::f64::consts::PI;
            assert_eq!(inst.set_continuous_states(&x), OK);
            assert_eq!(inst.enter_event_mode(), OK);
            inst.new_discrete_states().unwrap();
            assert_eq!(inst.enter_continuous_time_mode(), OK);
            x = inst.get_continuous_states(nx).unwrap();
            x[nx - 2] = 0.9;
            let slack = md.variable_by_name("cable_slack").unwrap().value_reference;
            assert_eq!(
                inst.get_boolean(&[slack]).unwrap(),
                vec![true],
                "the cable is slack"
            );
        }
        let mut dx = vec![0.0; nx];
        // SAFETY: valid instance and buffers of the declared sizes.
        unsafe {
            assert_eq!(set_states(inst.c, x.as_ptr(), nx), OK);
            assert_eq!(get_derivatives(inst.c, dx.as_mut_ptr(), nx), OK);
        }
        group.bench_function(format!("set_states+get_derivatives_{mode}"), |b| {
            b.iter(|| unsafe {
                set_states(inst.c, x.as_ptr(), nx);
                get_derivatives(inst.c, dx.as_mut_ptr(), nx);
                std::hint::black_box(&dx);
            })
        });
        group.bench_function(format!("get_derivatives_{mode}"), |b| {
            b.iter(|| unsafe {
                get_derivatives(inst.c, dx.as_mut_ptr(), nx);
                std::hint::black_box(&dx);
            })
        });
        let knowns: Vec<u32> = states.iter().chain(&inputs).copied().collect();
        let mut column = vec![0.0; nx];
        group.bench_function(format!("jacobian_10x12_{mode}"), |b| {
            b.iter(|| {
                for known in &knowns {
                    // SAFETY: one known, nx unknowns, buffers of those sizes.
                    let s = unsafe {
                        directional(
                            inst.c,
                            derivatives.as_ptr(),
                            nx,
                            known,
                            1,
                            &1.0,
                            column.as_mut_ptr(),
                        )
                    };
                    debug_assert_eq!(s, OK);
                    std::hint::black_box(&column);
                }
            })
        });
        // The same Jacobian in one call per row block is not FMI 2.0: the seed is a vector.
        let seeds = vec![1.0; knowns.len()];
        group.bench_function(format!("jacobian_times_ones_one_call_{mode}"), |b| {
            b.iter(|| unsafe {
                directional(
                    inst.c,
                    derivatives.as_ptr(),
                    nx,
                    knowns.as_ptr(),
                    knowns.len(),
                    seeds.as_ptr(),
                    column.as_mut_ptr(),
                );
                std::hint::black_box(&column);
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
