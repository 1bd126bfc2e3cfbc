//! The linearization and the LQR are written once over a vehicle (`Vehicle<NX, NU>`): the
//! same code stabilizes the plain quadrotor (6 states) and the quadrotor with a load (8),
//! judged by the nonlinear model's flown states.

use nalgebra::SVector;
use quadload_control::linearize::discretize_vehicle;
use quadload_control::lqr::{dare, diag, gain};
use quadload_physics::quadrotor::{idx, QuadrotorParams};
use quadload_physics::rk4::vehicle_step;
use quadload_physics::{Params, Vehicle};

/// Flies `vehicle` from `x0` for `seconds` under the hover LQR at `target` (10 ms samples,
/// each held over 10 RK4 steps of the nonlinear model); returns the states at each sample.
fn hover_lqr_flight<V: Vehicle<NX, 2>, const NX: usize>(
    vehicle: &V,
    target: SVector<f64, NX>,
    x0: SVector<f64, NX>,
    q: [f64; NX],
    seconds: f64,
) -> Vec<SVector<f64, NX>> {
    let dt = 0.01;
    let u0 = vehicle.hover_input();
    let (a, b) = discretize_vehicle(vehicle, &target, &u0, dt);
    let r = diag(&[0.1, 0.1]);
    let p = dare(&a, &b, &diag(&q), &r).expect("a stabilizing Riccati solution");
    let k = gain(&a, &b, &p, &r).unwrap();
    let mut x = x0;
    let mut flown = vec![x];
    for _ in 0..(seconds / dt).round() as usize {
        let u = u0 - k * (x - target);
        for _ in 0..10 {
            x = vehicle_step(vehicle, &x, &u, dt / 10.0);
        }
        flown.push(x);
    }
    flown
}

#[test]
fn one_lqr_code_path_brings_both_vehicles_back_to_hover() {
    let plain = QuadrotorParams::default();
    let target = plain.hover_state(1.0, 2.0);
    let mut x0 = plain.hover_state(0.2, 1.5);
    x0[idx::PHI] = 0.3;
    x0[idx::DY] = -0.5;
    let flown = hover_lqr_flight(&plain, target, x0, [10.0, 10.0, 1.0, 1.0, 1.0, 0.5], 6.0);
    let last = flown.last().unwrap();
    assert!((last - target).amax() < 1e-3, "plain quadrotor ends {last}");
    // It really had to recover: the start was off by a metre and 0.3 rad.
    assert!((flown[0] - target).amax() > 0.5);

    let load = Params::default();
    let target = load.hover_state(1.0, 2.0);
    let mut x0 = load.hover_state(0.6, 1.8);
    x0[quadload_physics::taut::idx::PHI_L] = 0.2;
    let flown = hover_lqr_flight(
        &load,
        target,
        x0,
        [10.0, 10.0, 2.0, 1.0, 1.0, 1.0, 0.5, 0.1],
        8.0,
    );
    let last = flown.last().unwrap();
    assert!((last - target).amax() < 1e-3, "load vehicle ends {last}");
}
