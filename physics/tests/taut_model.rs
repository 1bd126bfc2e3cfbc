//! The taut-link model against independent facts: equilibria, free fall, Newton's laws for
//! each body, momentum and energy balance, and finite-difference Jacobians.

mod common;

use common::Rng;
use nalgebra::Vector2;
use quadload_physics::taut::{self, idx};
use quadload_physics::{Input, Params, State};

#[test]
fn hover_is_an_equilibrium_with_tension_equal_to_load_weight() {
    let p = Params::default();
    let x = State::from([1.5, -2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let u = taut::hover_input(&p);
    let dx = taut::derivative(&p, &x, &u);
    assert!(dx.amax() < 1e-14, "hover derivative {dx}");
    assert!((taut::tension(&p, &x, &u) - p.m_l * p.g).abs() < 1e-14);
    assert!(
        (u.sum() - 5.6898).abs() < 1e-4,
        "hover thrust for 0.58 kg is 5.69 N"
    );
}

#[test]
fn zero_thrust_is_free_fall_with_zero_tension() {
    let p = Params::default();
    let mut rng = Rng::new(7);
    for _ in 0..100 {
        let mut x = rng.state();
        x[idx::DPHI_L] = 0.0;
        let u = Input::zeros();
        let dx = taut::derivative(&p, &x, &u);
        assert_eq!(dx[idx::DY_L], 0.0);
        assert_eq!(dx[idx::DZ_L], -p.g);
        assert_eq!(dx[idx::DPHI_L], 0.0);
        assert_eq!(taut::tension(&p, &x, &u), 0.0);
    }
}

/// Newton's second law for each body separately, with the tension `T` acting along the link:
/// load `m_L a_L = T q - m_L g e_z`, quadrotor `m_Q a_Q = F b - T q - m_Q g e_z`.
#[test]
fn each_body_obeys_newtons_law_with_the_link_tension() {
    let p = Params::default();
    let mut rng = Rng::new(11);
    for _ in 0..200 {
        let x = rng.state();
        let u = rng.input();
        let dx = taut::derivative(&p, &x, &u);
        let t = taut::tension(&p, &x, &u);
        let q = taut::link_direction(x[idx::PHI_L]);
        let g = Vector2::new(0.0, -p.g);
        let a_l = Vector2::new(dx[idx::DY_L], dx[idx::DZ_L]);
        assert!((p.m_l * a_l - (t * q + p.m_l * g)).amax() < 1e-12);
        // Quadrotor acceleration by differentiating its velocity along the flow.
        let eps = 1e-6;
        let a_q = (taut::quad_velocity(&p, &(x + dx * eps))
            - taut::quad_velocity(&p, &(x - dx * eps)))
            / (2.0 * eps);
        let (f, m) = taut::thrust_and_moment(&p, &u);
        let b = taut::thrust_direction(x[idx::PHI_Q]);
        let rhs = f * b - t * q + p.m_q * g;
        assert!(
            (p.m_q * a_q - rhs).amax() < 1e-6,
            "quadrotor: {} vs {}",
            p.m_q * a_q,
            rhs
        );
        assert!((p.j_q * dx[idx::DPHI_Q] - m).abs() < 1e-12);
        // The link keeps its length: the quadrotor position moves with the state as its
        // velocity says.
        let v_q_fd = (taut::quad_position(&p, &(x + dx * eps))
            - taut::quad_position(&p, &(x - dx * eps)))
            / (2.0 * eps);
        assert!((v_q_fd - taut::quad_velocity(&p, &x)).amax() < 1e-7);
    }
}

#[test]
fn momentum_changes_only_through_thrust_and_gravity() {
    let p = Params::default();
    let mut rng = Rng::new(13);
    for _ in 0..200 {
        let x = rng.state();
        let u = rng.input();
        let dx = taut::derivative(&p, &x, &u);
        let eps = 1e-6;
        let dp = (taut::momentum(&p, &(x + dx * eps)) - taut::momentum(&p, &(x - dx * eps)))
            / (2.0 * eps);
        let (f, _) = taut::thrust_and_moment(&p, &u);
        let expected =
            f * taut::thrust_direction(x[idx::PHI_Q]) - Vector2::new(0.0, p.total_mass() * p.g);
        assert!((dp - expected).amax() < 1e-6, "dp/dt {dp} vs {expected}");
    }
}

#[test]
fn energy_changes_only_through_the_work_of_the_thrust() {
    let p = Params::default();
    let mut rng = Rng::new(17);
    for _ in 0..200 {
        let x = rng.state();
        let u = rng.input();
        let dx = taut::derivative(&p, &x, &u);
        let eps = 1e-6;
        let de =
            (taut::energy(&p, &(x + dx * eps)) - taut::energy(&p, &(x - dx * eps))) / (2.0 * eps);
        let power = taut::thrust_power(&p, &x, &u);
        assert!(
            (de - power).abs() < 1e-6 * (1.0 + power.abs()),
            "dE/dt {de} vs power {power}"
        );
    }
}

#[test]
fn jacobians_match_central_finite_differences() {
    let p = Params {
        m_l: 0.087,
        ..Params::default()
    };
    let mut rng = Rng::new(19);
    for _ in 0..200 {
        let x = rng.state();
        let u = rng.input();
        let (jx, ju) = taut::jacobians(&p, &x, &u);
        let eps = 1e-6;
        for j in 0..8 {
            let mut e = State::zeros();
            e[j] = eps;
            let col = (taut::derivative(&p, &(x + e), &u) - taut::derivative(&p, &(x - e), &u))
                / (2.0 * eps);
            for i in 0..8 {
                let tol = 1e-6 * (1.0 + col[i].abs());
                assert!(
                    (jx[(i, j)] - col[i]).abs() < tol,
                    "df/dx[{i},{j}] {} vs {}",
                    jx[(i, j)],
                    col[i]
                );
            }
        }
        for j in 0..2 {
            let mut e = Input::zeros();
            e[j] = eps;
            let col = (taut::derivative(&p, &x, &(u + e)) - taut::derivative(&p, &x, &(u - e)))
                / (2.0 * eps);
            for i in 0..8 {
                let tol = 1e-6 * (1.0 + col[i].abs());
                assert!(
                    (ju[(i, j)] - col[i]).abs() < tol,
                    "df/du[{i},{j}] {} vs {}",
                    ju[(i, j)],
                    col[i]
                );
            }
        }
    }
}

#[test]
fn rotor_thrusts_invert_thrust_and_moment() {
    let p = Params::default();
    let u = Input::new(1.25, 3.5);
    let (f, m) = taut::thrust_and_moment(&p, &u);
    assert!((taut::rotor_thrusts(&p, f, m) - u).amax() < 1e-15);
}

#[test]
fn parameters_out_of_range_are_named() {
    let bad = Params {
        m_l: 0.0,
        ..Params::default()
    };
    let err = bad.validate().unwrap_err();
    assert_eq!(err.name, "m_L");
    let bad = Params {
        l: f64::NAN,
        ..Params::default()
    };
    assert_eq!(bad.validate().unwrap_err().name, "l");
    assert!(Params::default().validate().is_ok());
}

#[test]
fn a_force_on_the_load_changes_the_total_momentum_by_itself_and_pulls_the_quadrotor_along_the_link()
{
    let p = Params::default();
    let mut rng = Rng::new(31);
    for _ in 0..100 {
        let x = rng.state();
        let g = taut::load_force_jacobian(&p, &x);
        let (sin_l, cos_l) = x[idx::PHI_L].sin_cos();
        let q_perp = Vector2::new(-cos_l, -sin_l);
        for column in 0..2 {
            let force = Vector2::new((column == 0) as u8 as f64, (column == 1) as u8 as f64);
            let d_load = Vector2::new(g[(idx::DY_L, column)], g[(idx::DZ_L, column)]);
            // The quadrotor's position is y_L + l q: its acceleration changes by
            // d_load + l d(ddphi_L) q_perp (the dphi_L^2 term does not depend on the force).
            let d_quad = d_load + p.l * g[(idx::DPHI_L, column)] * q_perp;
            let d_momentum_rate = p.m_q * d_quad + p.m_l * d_load;
            assert!(
                (d_momentum_rate - force).amax() < 1e-12,
                "momentum rate {d_momentum_rate} for force {force}"
            );
            // Only the link's tension acts on the quadrotor, along q.
            assert!(d_quad.dot(&q_perp).abs() < 1e-12);
            for i in [idx::Y_L, idx::Z_L, idx::PHI_L, idx::PHI_Q, idx::DPHI_Q] {
                assert_eq!(g[(i, column)], 0.0);
            }
        }
    }
}

#[test]
fn a_heavier_load_is_the_nominal_model_with_the_extra_weight_and_inertia_as_a_load_force() {
    // The plant's load is heavier by dm; the same motion in the nominal model needs the force
    // F_e = -dm (a_L + g e_z) on the load (its extra weight and inertia), and the derivative
    // is affine in F_e.
    let p = Params::default();
    let heavy = Params {
        m_l: 1.1 * p.m_l,
        ..p
    };
    let mut rng = Rng::new(32);
    for _ in 0..100 {
        let x = rng.state();
        let u = rng.input();
        let f_heavy = taut::derivative(&heavy, &x, &u);
        let dm = heavy.m_l - p.m_l;
        let force = -dm * Vector2::new(f_heavy[idx::DY_L], f_heavy[idx::DZ_L] + p.g);
        let f_nominal = taut::derivative(&p, &x, &u) + taut::load_force_jacobian(&p, &x) * force;
        assert!(
            (f_nominal - f_heavy).amax() < 1e-10,
            "nominal + force {f_nominal} vs heavy {f_heavy}"
        );
    }
}
