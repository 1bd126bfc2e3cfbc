//! The controllers' linear models: exact discretization along the reference and the discrete
//! Riccati equation.

use quadload_control::linearize::discretize;
use quadload_control::lqr;
use quadload_physics::rk4::step as rk4;
use quadload_physics::{taut, Input, Params, State};

#[test]
fn the_discretized_model_predicts_small_deviations() {
    let p = Params::default();
    let x = State::from([0.3, -0.2, 0.4, -0.3, 0.5, 0.2, 1.0, -0.5]);
    let u = Input::new(2.5, 3.3);
    let dt = 0.02;
    let (a, b) = discretize(&p, &x, &u, dt);
    let flow = |x: &State, u: &Input| {
        let mut y = *x;
        for _ in 0..200 {
            y = rk4(&p, &y, u, dt / 200.0);
        }
        y
    };
    let dx = State::from([1e-5, -2e-5, 3e-5, 1e-5, -1e-5, 2e-5, -3e-5, 1e-5]);
    let du = Input::new(2e-5, -1e-5);
    let predicted = a * dx + b * du;
    // Exact discretization: the frozen-Jacobian linear ODE integrated finely.
    let (ac, bc) = taut::jacobians(&p, &x, &u);
    let mut e = dx;
    let n = 2000;
    let sub = dt / n as f64;
    for _ in 0..n {
        let f = |e: &State| ac * e + bc * du;
        let k1 = f(&e);
        let k2 = f(&(e + k1 * (sub / 2.0)));
        let k3 = f(&(e + k2 * (sub / 2.0)));
        let k4 = f(&(e + k3 * sub));
        e += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (sub / 6.0);
    }
    assert!(
        (predicted - e).amax() < 1e-14,
        "exact discretization off by {}",
        (predicted - e).amax()
    );
    // The nonlinear flow: a first-order prediction, off by O(dt) relative terms.
    let actual = flow(&(x + dx), &(u + du)) - flow(&x, &u);
    let rel = (predicted - actual).amax() / actual.amax();
    assert!(rel < 0.02, "relative prediction error {rel}");
}

#[test]
fn the_riccati_solution_satisfies_its_equation_and_stabilizes_hover() {
    let p = Params::default();
    let (a, b) = discretize(&p, &State::zeros(), &taut::hover_input(&p), 0.01);
    let q = lqr::diag8(&[10.0, 10.0, 2.0, 1.0, 1.0, 1.0, 0.5, 0.1]);
    let r = lqr::diag2(&[0.1, 0.1]);
    let pm = lqr::dare(&a, &b, &q, &r).unwrap();
    let k = lqr::gain(&a, &b, &pm, &r).unwrap();
    let residual = q + a.transpose() * pm * (a - b * k) - pm;
    assert!(
        residual.amax() < 1e-8 * pm.amax(),
        "DARE residual {}",
        residual.amax()
    );
    let closed = a - b * k;
    let radius = closed
        .complex_eigenvalues()
        .iter()
        .map(|e| e.norm())
        .fold(0.0, f64::max);
    assert!(radius < 1.0, "closed-loop spectral radius {radius}");
    // The doubling solution equals plain Riccati iteration.
    let mut pi = q;
    for _ in 0..20000 {
        let ki = lqr::gain(&a, &b, &pi, &r).unwrap();
        pi = q + a.transpose() * pi * (a - b * ki);
    }
    assert!((pi - pm).amax() < 1e-6 * pm.amax());
}
