//! The planner's RK4 step against a tight Dormand-Prince solution: its order, and the
//! generic (dual-number) and `f64` entry points giving the same numbers.

use num_dual::Dual64;
use quadload_physics::integrator::{Dopri5, Settings, Stop};
use quadload_physics::{rk4, taut, Input, Params, State};

#[test]
fn the_rk4_step_is_fourth_order_against_a_tight_reference() {
    let p = Params::default();
    let x0 = State::from([0.0, 0.0, 0.3, -0.2, 0.5, 0.1, 1.0, -0.8]);
    let u = Input::new(2.6, 3.2);
    let exact = |h: f64| {
        let mut s = Dopri5::<8>::new(Settings {
            rtol: 1e-13,
            atol: 1e-13,
            ..Settings::default()
        });
        match s
            .integrate(|_t, x| taut::derivative(&p, x, &u), 0.0, x0, h, None)
            .unwrap()
        {
            Stop::Reached(x) => x,
            Stop::Event { .. } => unreachable!(),
        }
    };
    let rk4 = |h: f64| rk4::step(&p, &x0, &u, h);
    let e1 = (rk4(0.1) - exact(0.1)).norm();
    let e2 = (rk4(0.05) - exact(0.05)).norm();
    let order = (e1 / e2).log2();
    assert!(
        (4.6..5.4).contains(&order),
        "local error order {order} (expected 5 for a 4th-order scheme)"
    );
}

#[test]
fn the_dual_number_step_carries_the_f64_step_and_its_derivative() {
    let p = Params::default();
    let x0 = State::from([0.1, -0.2, 0.3, -0.2, 0.5, 0.1, 1.0, -0.8]);
    let u = Input::new(2.6, 3.2);
    let h = 0.07;
    // Derivative with respect to h: the dual part of one seeded step against a central
    // difference of the f64 step.
    let xd: [Dual64; 8] = std::array::from_fn(|i| Dual64::from_re(x0[i]));
    let ud: [Dual64; 2] = std::array::from_fn(|i| Dual64::from_re(u[i]));
    let stepped = rk4::step_generic(&p, &xd, &ud, Dual64::new(h, 1.0));
    let plain = rk4::step(&p, &x0, &u, h);
    let eps = 1e-6;
    let fd = (rk4::step(&p, &x0, &u, h + eps) - rk4::step(&p, &x0, &u, h - eps)) / (2.0 * eps);
    for i in 0..8 {
        assert_eq!(stepped[i].re, plain[i]);
        assert!(
            (stepped[i].eps - fd[i]).abs() < 1e-7 * (1.0 + fd[i].abs()),
            "component {i}: {} vs {}",
            stepped[i].eps,
            fd[i]
        );
    }
    // integrate() is repeated steps.
    let two = rk4::integrate(&p, &x0, &u, h, 2);
    let by_hand = rk4::step(&p, &rk4::step(&p, &x0, &u, h / 2.0), &u, h / 2.0);
    assert_eq!(two, by_hand);
}
