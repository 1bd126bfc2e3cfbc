//! The plain planar quadrotor against independent facts: hover, free fall and a pure moment
//! (closed forms), thrust work against the energy, a second integrator, and the load
//! vehicle's quadrotor as its load's mass goes to zero.

use nalgebra::SVector;
use quadload_physics::integrator::{Dopri5, Settings, Stop};
use quadload_physics::quadrotor::{idx, QuadrotorParams, QuadrotorState};
use quadload_physics::rk4::vehicle_step;
use quadload_physics::taut::{self, quad_position, quad_velocity};
use quadload_physics::{Params, Vehicle};

type Input = SVector<f64, 2>;

fn fly(p: &QuadrotorParams, x0: QuadrotorState, u: Input, t: f64, steps: usize) -> QuadrotorState {
    let h = t / steps as f64;
    (0..steps).fold(x0, |x, _| vehicle_step(p, &x, &u, h))
}

#[test]
fn hover_holds_exactly_and_the_parameters_are_checked() {
    let p = QuadrotorParams::default();
    let x = p.hover_state(1.5, -2.0);
    let u = p.hover_input();
    assert_eq!(p.derivative_f64(&x, &u), QuadrotorState::zeros());
    assert_eq!(fly(&p, x, u, 3.0, 300), x);
    assert_eq!(u[0] + u[1], p.m_q * p.g);
    assert_eq!(p.tracked_position(&x), [1.5, -2.0]);
    for bad in [
        QuadrotorParams { m_q: 0.0, ..p },
        QuadrotorParams { j_q: f64::NAN, ..p },
        QuadrotorParams { l_q: -1.0, ..p },
        QuadrotorParams { g: -9.81, ..p },
    ] {
        assert!(bad.validate().is_err(), "{bad:?}");
    }
    assert!(p.validate().is_ok());
}

#[test]
fn free_fall_and_a_pure_moment_follow_their_closed_forms() {
    let p = QuadrotorParams::default();
    // No thrust, tilted and spinning: a parabola and a constant rate (RK4 is exact on
    // polynomials of degree <= 4, so only rounding separates them).
    let mut x0 = p.hover_state(0.3, 2.0);
    x0[idx::PHI] = 0.4;
    x0[idx::DY] = 1.0;
    x0[idx::DZ] = 2.0;
    x0[idx::DPHI] = -3.0;
    let t = 1.7;
    let x = fly(&p, x0, Input::zeros(), t, 170);
    let want = [
        0.3 + 1.0 * t,
        2.0 + 2.0 * t - 0.5 * p.g * t * t,
        0.4 - 3.0 * t,
        1.0,
        2.0 - p.g * t,
        -3.0,
    ];
    for i in 0..6 {
        assert!(
            (x[i] - want[i]).abs() < 1e-12,
            "state {i}: {} vs {}",
            x[i],
            want[i]
        );
    }
    // Opposite thrusts' difference gives a constant angular acceleration M / J; without
    // gravity the centre then moves by F times the integral of the thrust direction, here by
    // Simpson's rule on 20000 intervals (an integration independent of the ODE solver).
    let p = QuadrotorParams { g: 0.0, ..p };
    let (f1, f2) = (1.0, 1.6);
    let alpha = p.l_q * (f2 - f1) / p.j_q;
    let (phi0, w0) = (0.2, -1.0);
    let mut x0 = p.hover_state(0.0, 0.0);
    x0[idx::PHI] = phi0;
    x0[idx::DPHI] = w0;
    let t = 1.2;
    let x = fly(&p, x0, Input::new(f1, f2), t, 4000);
    let phi = |s: f64| phi0 + w0 * s + 0.5 * alpha * s * s;
    assert!((x[idx::PHI] - phi(t)).abs() < 1e-11);
    assert!((x[idx::DPHI] - (w0 + alpha * t)).abs() < 1e-11);
    let simpson = |g: &dyn Fn(f64) -> f64| {
        let n = 20_000;
        let h = t / n as f64;
        (0..=n)
            .map(|k| {
                let w = if k == 0 || k == n {
                    1.0
                } else if k % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                w * g(k as f64 * h)
            })
            .sum::<f64>()
            * h
            / 3.0
    };
    let a = (f1 + f2) / p.m_q;
    let dy = -a * simpson(&|s| phi(s).sin());
    let dz = a * simpson(&|s| phi(s).cos());
    assert!((x[idx::DY] - dy).abs() < 1e-8, "{} vs {dy}", x[idx::DY]);
    assert!((x[idx::DZ] - dz).abs() < 1e-8, "{} vs {dz}", x[idx::DZ]);
}

#[test]
fn thrust_work_is_the_energy_gained() {
    let p = QuadrotorParams::default();
    let u = Input::new(2.2, 2.9);
    let mut x = p.hover_state(0.0, 1.0);
    x[idx::PHI] = 0.1;
    let (steps, h) = (20_000, 1e-4);
    let power = |x: &QuadrotorState| {
        let f = u[0] + u[1];
        let m = p.l_q * (u[1] - u[0]);
        f * (-x[idx::PHI].sin() * x[idx::DY] + x[idx::PHI].cos() * x[idx::DZ]) + m * x[idx::DPHI]
    };
    let e0 = p.energy(&x);
    let mut work = 0.0;
    for _ in 0..steps {
        let next = vehicle_step(&p, &x, &u, h);
        work += 0.5 * h * (power(&x) + power(&next));
        x = next;
    }
    let gained = p.energy(&x) - e0;
    assert!(
        gained.abs() > 1.0,
        "the test must move the vehicle: {gained}"
    );
    assert!(
        (gained - work).abs() < 1e-6 * gained.abs(),
        "{gained} vs {work}"
    );
}

#[test]
fn dormand_prince_agrees_with_rk4() {
    let p = QuadrotorParams::default();
    let u = Input::new(2.0, 3.1);
    let mut x0 = p.hover_state(0.0, 0.0);
    x0[idx::PHI] = -0.3;
    x0[idx::DY] = 0.5;
    let mut solver = Dopri5::<6>::new(Settings {
        rtol: 1e-11,
        atol: 1e-11,
        ..Settings::default()
    });
    let Stop::Reached(by_dp5) = solver
        .integrate(|_, x| p.derivative_f64(x, &u), 0.0, x0, 2.0, None)
        .unwrap()
    else {
        panic!("no event was asked for")
    };
    let by_rk4 = fly(&p, x0, u, 2.0, 20_000);
    assert!(
        (by_dp5 - by_rk4).amax() < 1e-8,
        "{:e}",
        (by_dp5 - by_rk4).amax()
    );
}

#[test]
fn the_load_vehicle_with_a_vanishing_load_flies_as_the_plain_quadrotor() {
    let load = Params {
        m_l: 1e-9,
        ..Params::default()
    };
    let plain = QuadrotorParams::from(&load);
    let u = Input::new(2.7, 2.72);
    // The quadrotor level at (0, 1), the load hanging 1 m below it, all at rest.
    let x_load = load.hover_state(0.0, 0.0);
    let mut x_plain = plain.hover_state(0.0, 1.0);
    let mut x = x_load;
    let h = 1e-3;
    for _ in 0..1000 {
        x = vehicle_step(&load, &x, &u, h);
        x_plain = vehicle_step(&plain, &x_plain, &u, h);
    }
    let (q, v) = (quad_position(&load, &x), quad_velocity(&load, &x));
    let gap = [
        q[0] - x_plain[idx::Y],
        q[1] - x_plain[idx::Z],
        x[taut::idx::PHI_Q] - x_plain[idx::PHI],
        v[0] - x_plain[idx::DY],
        v[1] - x_plain[idx::DZ],
        x[taut::idx::DPHI_Q] - x_plain[idx::DPHI],
    ];
    assert!(
        x_plain[idx::Z] - 1.0 > 0.05 && x_plain[idx::PHI].abs() > 0.1,
        "the test must move the vehicle"
    );
    for (i, g) in gap.iter().enumerate() {
        assert!(g.abs() < 1e-6, "state {i}: gap {g:e}");
    }
}

#[test]
fn the_load_vehicle_through_the_trait_is_the_taut_model_to_the_last_bit() {
    let p = Params::default();
    let mut x = p.hover_state(0.2, -0.4);
    x[taut::idx::PHI_L] = 0.3;
    x[taut::idx::DPHI_Q] = -0.7;
    let u = Input::new(3.0, 2.5);
    assert_eq!(p.derivative_f64(&x, &u), taut::derivative(&p, &x, &u));
    assert_eq!(
        vehicle_step(&p, &x, &u, 0.05),
        quadload_physics::rk4::step(&p, &x, &u, 0.05)
    );
}

#[test]
fn dual_number_jacobians_equal_the_hand_written_ones_and_finite_differences() {
    use quadload_physics::vehicle::ad_jacobians;
    let p = Params::default();
    let mut x = p.hover_state(0.1, 0.2);
    x[taut::idx::PHI_L] = 0.35;
    x[taut::idx::PHI_Q] = -0.2;
    x[taut::idx::DPHI_L] = 0.8;
    let u = Input::new(3.1, 2.4);
    let (ax, au) = ad_jacobians(&p, &x, &u);
    let (hx, hu) = taut::jacobians(&p, &x, &u);
    assert!((ax - hx).amax() < 1e-12 && (au - hu).amax() < 1e-12);
    // The plain quadrotor's against central differences.
    let q = QuadrotorParams::default();
    let mut x = q.hover_state(0.0, 0.0);
    x[idx::PHI] = 0.6;
    let (jx, ju) = q.jacobians(&x, &u);
    let h = 1e-6;
    for j in 0..6 {
        let mut e = QuadrotorState::zeros();
        e[j] = h;
        let fd = (q.derivative_f64(&(x + e), &u) - q.derivative_f64(&(x - e), &u)) / (2.0 * h);
        assert!(
            (fd - jx.column(j)).amax() < 1e-7 * jx.column(j).amax().max(1.0),
            "column {j}"
        );
    }
    for j in 0..2 {
        let mut e = Input::zeros();
        e[j] = h;
        let fd = (q.derivative_f64(&x, &(u + e)) - q.derivative_f64(&x, &(u - e))) / (2.0 * h);
        assert!(
            (fd - ju.column(j)).amax() < 1e-7 * ju.column(j).amax().max(1.0),
            "input column {j}: {fd} vs {}",
            ju.column(j)
        );
    }
}

/// The quadrotor's one body: a box centred at `(y, z)` turned by `phi` (a point for zero half
/// extents), its vertex Jacobian equal to central differences, and a force on the centre
/// changing the momentum's rate by exactly the force (the disturbance Jacobian).
#[test]
fn the_body_sits_on_the_centre_and_a_force_moves_only_it() {
    use quadload_physics::bodies::BodyKind;
    let p = QuadrotorParams::default();
    assert_eq!(QuadrotorParams::BODIES, &[BodyKind::Quadrotor]);
    let x = QuadrotorState::from_column_slice(&[0.3, -1.2, 0.4, 0.5, -0.2, 0.1]);
    let g = [0.3, 0.05, 0.25, 0.07];
    let (s, c) = x[idx::PHI].sin_cos();
    for (v, corner) in quadload_physics::vehicle::world_vertices(BodyKind::Quadrotor, &g, &p, &x)
        .iter()
        .zip(quadload_physics::bodies::corners(&g))
    {
        let expected = [
            x[idx::Y] + c * corner[0] - s * corner[1],
            x[idx::Z] + s * corner[0] + c * corner[1],
        ];
        assert!((v[0] - expected[0]).abs() < 1e-15 && (v[1] - expected[1]).abs() < 1e-15);
    }
    assert_eq!(
        quadload_physics::vehicle::world_vertices(BodyKind::Quadrotor, &[0.0; 4], &p, &x),
        [[x[idx::Y], x[idx::Z]]; 4],
        "a point body is its centre"
    );
    let (_, jacobian) =
        quadload_physics::vehicle::vertices_jacobian(BodyKind::Quadrotor, &g, &p, &x);
    for state in 0..6 {
        let h = 1e-6;
        let (mut plus, mut minus) = (x, x);
        plus[state] += h;
        minus[state] -= h;
        let (a, b) = (
            quadload_physics::vehicle::world_vertices(BodyKind::Quadrotor, &g, &p, &plus),
            quadload_physics::vehicle::world_vertices(BodyKind::Quadrotor, &g, &p, &minus),
        );
        for r in 0..8 {
            let fd = (a[r / 2][r % 2] - b[r / 2][r % 2]) / (2.0 * h);
            assert!(
                (jacobian[(r, state)] - fd).abs() < 1e-8,
                "row {r} state {state}"
            );
        }
    }
    let force = p.tracked_force_jacobian(&x);
    for column in 0..2 {
        let w = force.column(column);
        let momentum_rate = [p.m_q * w[idx::DY], p.m_q * w[idx::DZ]];
        let expected = if column == 0 { [1.0, 0.0] } else { [0.0, 1.0] };
        assert!((momentum_rate[0] - expected[0]).abs() < 1e-15);
        assert!((momentum_rate[1] - expected[1]).abs() < 1e-15);
        assert_eq!(w[idx::DPHI], 0.0, "a force on the centre does not turn it");
    }
}

/// `TRACKED` are the states `tracked_position` reads, `KINEMATIC` pairs a coordinate with
/// the state that is its derivative (its Jacobian row is that unit vector, no input
/// enters), and the mass and gravity the vehicle reports are its parameters'.
fn tracked_point_and_kinematics_agree_with_the_model<V: Vehicle<NX, 2>, const NX: usize>(
    vehicle: &V,
    mass: f64,
    g: f64,
) {
    let x = SVector::<f64, NX>::from_fn(|i, _| 0.1 + 0.37 * i as f64);
    let [y, z] = vehicle.tracked_position(&x);
    assert_eq!([x[V::TRACKED[0]], x[V::TRACKED[1]]], [y, z], "{}", V::NAME);
    let u = vehicle.hover_input() * 1.1;
    let (a, b) = vehicle.jacobians(&x, &u);
    for &(q, dq) in V::KINEMATIC {
        for j in 0..NX {
            assert_eq!(
                a[(q, j)],
                if j == dq { 1.0 } else { 0.0 },
                "{}: d{q}/d{j}",
                V::NAME
            );
        }
        assert_eq!(b.row(q).amax(), 0.0);
    }
    let rates = quadload_physics::vehicle::tracked_rates::<V, NX, 2>().expect("tracked rates");
    assert!(V::TRACKED.iter().zip(rates).all(|(p, r)| p != &r));
    assert_eq!((vehicle.tracked_mass(), vehicle.gravity()), (mass, g));
}

#[test]
fn both_vehicles_name_their_tracked_point_and_kinematics_correctly() {
    let plain = QuadrotorParams::default();
    tracked_point_and_kinematics_agree_with_the_model(&plain, plain.m_q, plain.g);
    let load = Params::default();
    tracked_point_and_kinematics_agree_with_the_model(&load, load.m_l, load.g);
}
