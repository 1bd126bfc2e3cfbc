//! External forces on the load and the quadrotor (`taut::Forces`), checked against what
//! does not come from the code under test: Newton's law for each body with the link's
//! tension, the link's length constraint, the total momentum, central differences, a
//! closed-form equilibrium, and the undisturbed equations as they were (zero forces change
//! nothing, to the bit).

mod common;

use common::Rng;
use nalgebra::Vector2;
use num_dual::Dual64;
use quadload_physics::hybrid::Mode;
use quadload_physics::integrator::Settings;
use quadload_physics::link_coordinates::{self as link, lidx};
use quadload_physics::slack::{self, fidx, FreeState};
use quadload_physics::taut::{self, idx, Forces};
use quadload_physics::{HybridPlant, Input, Link, Params, State};

fn forces(rng: &mut Rng) -> Forces {
    Forces::from_fn(|_, _| rng.uniform(-2.0, 2.0))
}

fn load_force(w: &Forces) -> Vector2<f64> {
    Vector2::new(w[0], w[1])
}

fn quad_force(w: &Forces) -> Vector2<f64> {
    Vector2::new(w[2], w[3])
}

/// The load's and the quadrotor's accelerations in a taut state from its derivative: the
/// quadrotor at `r_L + l q(phi_L)` accelerates by `a_L + l (ddphi_L q_perp - dphi_L^2 q)`.
fn accelerations(p: &Params, x: &State, dx: &State) -> (Vector2<f64>, Vector2<f64>) {
    let (sin_l, cos_l) = x[idx::PHI_L].sin_cos();
    let q = Vector2::new(-sin_l, cos_l);
    let q_perp = Vector2::new(-cos_l, -sin_l);
    let a_load = Vector2::new(dx[idx::DY_L], dx[idx::DZ_L]);
    let w = x[idx::DPHI_L];
    let a_quad = a_load + p.l * (dx[idx::DPHI_L] * q_perp - w * w * q);
    (a_load, a_quad)
}

#[test]
fn each_body_obeys_newton_with_the_disturbed_tension_and_the_link_keeps_its_length() {
    for link in [Link::Cable, Link::RigidRod] {
        let p = Params {
            link,
            ..Params::default()
        };
        let mut rng = Rng::new(41);
        for _ in 0..200 {
            let (x, u, w) = (rng.state(), rng.input(), forces(&mut rng));
            let dx = taut::forced_derivative(&p, &x, &u, &w);
            let tension = taut::forced_tension(&p, &x, &u, &w);
            let (f, _) = taut::thrust_and_moment(&p, &u);
            let q = taut::link_direction(x[idx::PHI_L]);
            let gravity = Vector2::new(0.0, -p.g);
            let (a_load, a_quad_kinematic) = accelerations(&p, &x, &dx);
            // The load: the tension along q, its force, its weight.
            let newton_load = (tension * q + load_force(&w)) / p.m_l + gravity;
            assert!(
                (a_load - newton_load).amax() < 1e-12,
                "{a_load} vs {newton_load}"
            );
            // The quadrotor: thrust, the tension against q, its force, its weight.
            let a_quad = (f * taut::thrust_direction(x[idx::PHI_Q]) - tension * q + quad_force(&w))
                / p.m_q
                + gravity;
            assert!(
                (a_quad - a_quad_kinematic).amax() < 1e-11,
                "Newton {a_quad} vs the link's kinematics {a_quad_kinematic}"
            );
            // The constraint |r_Q - r_L| = l, differentiated twice: the relative acceleration
            // along q is -l dphi_L^2 (Newton's accelerations, not the kinematic ones).
            let along = (a_quad - a_load).dot(&q);
            let expected = -p.l * x[idx::DPHI_L] * x[idx::DPHI_L];
            assert!((along - expected).abs() < 1e-11, "{along} vs {expected}");
            // The pitch does not feel a force at the centre of mass.
            assert_eq!(dx[idx::DPHI_Q], taut::derivative(&p, &x, &u)[idx::DPHI_Q]);
        }
    }
}

#[test]
fn the_total_momentum_rate_changes_by_exactly_the_two_forces_taut_and_slack() {
    let p = Params::default();
    let mut rng = Rng::new(42);
    for _ in 0..200 {
        let (x, u, w) = (rng.state(), rng.input(), forces(&mut rng));
        let total = load_force(&w) + quad_force(&w);
        let rate = |dx: &State| {
            let (a_load, a_quad) = accelerations(&p, &x, dx);
            p.m_q * a_quad + p.m_l * a_load
        };
        let change =
            rate(&taut::forced_derivative(&p, &x, &u, &w)) - rate(&taut::derivative(&p, &x, &u));
        assert!((change - total).amax() < 1e-12, "{change} vs {total}");

        let s = slack::from_taut(&p, &x);
        let slack_rate = |ds: &FreeState| {
            p.m_q * Vector2::new(ds[fidx::DY_Q], ds[fidx::DZ_Q])
                + p.m_l * Vector2::new(ds[fidx::DY_L], ds[fidx::DZ_L])
        };
        let change = slack_rate(&slack::derivative(&p, &s, &u, &w))
            - slack_rate(&slack::derivative(&p, &s, &u, &Forces::zeros()));
        assert!(
            (change - total).amax() < 1e-12,
            "slack: {change} vs {total}"
        );
    }
}

#[test]
fn the_force_jacobian_is_the_dual_derivative_and_central_differences() {
    let p = Params::default();
    let mut rng = Rng::new(43);
    for _ in 0..50 {
        let (x, u, w) = (rng.state(), rng.input(), forces(&mut rng));
        let g = taut::force_jacobian(&p, &x);
        assert_eq!(
            g.fixed_columns::<2>(0).into_owned(),
            taut::load_force_jacobian(&p, &x)
        );
        for j in 0..4 {
            let h = 1e-6;
            let mut e = Forces::zeros();
            e[j] = h;
            let fd = (taut::forced_derivative(&p, &x, &u, &(w + e))
                - taut::forced_derivative(&p, &x, &u, &(w - e)))
                / (2.0 * h);
            let xd: [Dual64; 8] = std::array::from_fn(|i| Dual64::from(x[i]));
            let ud: [Dual64; 2] = std::array::from_fn(|i| Dual64::from(u[i]));
            let wd: [Dual64; 4] =
                std::array::from_fn(|i| Dual64::new(w[i], if i == j { 1.0 } else { 0.0 }));
            let dual = taut::forced_derivative_generic(&p, &xd, &ud, &wd);
            let tension = taut::forced_tension_generic(&p, &xd, &ud, &wd);
            let fd_tension = (taut::forced_tension(&p, &x, &u, &(w + e))
                - taut::forced_tension(&p, &x, &u, &(w - e)))
                / (2.0 * h);
            assert!((tension.eps - fd_tension).abs() < 1e-8);
            for i in 0..8 {
                assert!(
                    (g[(i, j)] - fd[i]).abs() < 1e-7,
                    "d f_{i} / d w_{j}: {} vs {}",
                    g[(i, j)],
                    fd[i]
                );
                assert!((g[(i, j)] - dual[i].eps).abs() < 1e-14);
            }
        }
    }
}

/// A steady horizontal force `F` on the load: at rest the cable leans by
/// `tan phi_L = F / (m_L g)`, and the quadrotor, pitched by `tan phi_Q = F / ((m_Q + m_L) g)`
/// with thrust `sqrt(F^2 + ((m_Q + m_L) g)^2)`, holds both bodies still.
fn leaning_equilibrium(p: &Params, force: f64) -> (State, Input, Forces) {
    let mut x = State::zeros();
    x[idx::PHI_L] = (force / (p.m_l * p.g)).atan();
    x[idx::PHI_Q] = (force / (p.total_mass() * p.g)).atan();
    let thrust = force.hypot(p.total_mass() * p.g);
    (
        x,
        Input::new(0.5 * thrust, 0.5 * thrust),
        Forces::new(force, 0.0, 0.0, 0.0),
    )
}

#[test]
fn a_steady_horizontal_force_on_the_hanging_load_leans_the_cable_by_the_analytic_angle() {
    let p = Params::default();
    for force in [0.05, 0.3, -0.5, 2.0] {
        let (x, u, w) = leaning_equilibrium(&p, force);
        let dx = taut::forced_derivative(&p, &x, &u, &w);
        assert!(dx.amax() < 1e-12, "F = {force}: {dx}");
        let tension = taut::forced_tension(&p, &x, &u, &w);
        assert!((tension - force.hypot(p.m_l * p.g)).abs() < 1e-12);
        // The hybrid plant stays there (the cable taut) for two seconds.
        let mut plant = HybridPlant::new(p, x, 0.0, Settings::with_tolerance(1e-10));
        plant.set_forces(w);
        for _ in 0..200 {
            plant.advance(&u, 0.01).unwrap();
        }
        assert_eq!(plant.mode(), Mode::Taut);
        assert!((plant.state() - x).amax() < 1e-9, "{}", plant.state() - x);
    }
    // Hanging straight, the same force first accelerates the load alone, by F / m_L, and
    // swings the cable by F / (m_L l); the quadrotor does not move at first.
    let force = 0.4;
    let mut x = State::zeros();
    x[idx::Z_L] = 1.0;
    let u = taut::hover_input(&p);
    let w = Forces::new(force, 0.0, 0.0, 0.0);
    let dx = taut::forced_derivative(&p, &x, &u, &w);
    assert!((dx[idx::DY_L] - force / p.m_l).abs() < 1e-12);
    assert!(dx[idx::DZ_L].abs() < 1e-12);
    assert!((dx[idx::DPHI_L] - force / (p.m_l * p.l)).abs() < 1e-12);
    let (_, a_quad) = accelerations(&p, &x, &dx);
    assert!(a_quad.amax() < 1e-12, "{a_quad}");
}

#[test]
fn lifting_the_load_by_more_than_its_share_slackens_the_cable_and_both_fly_alone() {
    // Hover, then an upward force of twice its weight on the load (and a small push down on
    // the quadrotor): the disturbed tension m_L g + (m_L F_Qz - m_Q 2 m_L g) / (m_Q + m_L) is
    // negative, the cable goes slack at once.
    let p = Params::default();
    let u = taut::hover_input(&p);
    let mut x = State::zeros();
    x[idx::Z_L] = 2.0;
    let w = Forces::new(0.0, 2.0 * p.m_l * p.g, 0.1, -0.2);
    let expected = p.m_l * p.g + (p.m_l * -0.2 - p.m_q * 2.0 * p.m_l * p.g) / p.total_mass();
    assert!(expected < 0.0);
    assert!((taut::forced_tension(&p, &x, &u, &w) - expected).abs() < 1e-12);
    let mut plant = HybridPlant::new(p, x, 0.0, Settings::with_tolerance(1e-10));
    plant.set_forces(w);
    plant.settle_mode(&u);
    assert!(plant.is_slack());
    let h = 0.05;
    plant.advance(&u, h).unwrap();
    assert!(plant.is_slack());
    // Each body on its own: the load rises at (2 m_L g - m_L g) / m_L = g, the quadrotor
    // (thrust (m_Q + m_L) g, level) at (m_L g + F_Qz) / m_Q, sideways F_Qy / m_Q.
    let s = plant.free_state();
    let half_h2 = 0.5 * h * h;
    assert!((s[fidx::Z_L] - (2.0 + p.g * half_h2)).abs() < 1e-9);
    assert!(s[fidx::Y_L].abs() < 1e-12);
    let a_quad = Vector2::new(0.1, p.m_l * p.g - 0.2) / p.m_q;
    assert!((s[fidx::Y_Q] - a_quad[0] * half_h2).abs() < 1e-9);
    assert!((s[fidx::Z_Q] - (3.0 + a_quad[1] * half_h2)).abs() < 1e-9);
}

/// The undisturbed slack flight as it was written before the forces.
fn slack_derivative_before_forces(p: &Params, s: &FreeState, u: &Input) -> FreeState {
    let (f, m) = taut::thrust_and_moment(p, u);
    let (sin_q, cos_q) = s[fidx::PHI_Q].sin_cos();
    FreeState::from([
        s[fidx::DY_L],
        s[fidx::DZ_L],
        s[fidx::DY_Q],
        s[fidx::DZ_Q],
        s[fidx::DPHI_Q],
        0.0,
        -p.g,
        -sin_q * f / p.m_q,
        cos_q * f / p.m_q - p.g,
        m / p.j_q,
    ])
}

fn bits<const N: usize>(v: &nalgebra::SVector<f64, N>) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn zero_forces_change_nothing_to_the_bit() {
    let zero = Forces::zeros();
    let mut rng = Rng::new(44);
    let mut states: Vec<State> = (0..300).map(|_| rng.state()).collect();
    // Exact zeros of either sign, where a careless `+ 0.0` would show.
    let mut signed = State::zeros();
    signed[idx::PHI_L] = -0.0;
    signed[idx::DY_L] = -0.0;
    states.extend([State::zeros(), signed]);
    for g in [9.81, 0.0] {
        let p = Params {
            g,
            ..Params::default()
        };
        for x in &states {
            for u in [rng.input(), Input::zeros(), taut::hover_input(&p)] {
                assert_eq!(
                    bits(&taut::forced_derivative(&p, x, &u, &zero)),
                    bits(&taut::derivative(&p, x, &u))
                );
                assert_eq!(
                    taut::forced_tension(&p, x, &u, &zero).to_bits(),
                    taut::tension(&p, x, &u).to_bits()
                );
                let s = slack::from_taut(&p, x);
                assert_eq!(
                    bits(&slack::derivative(&p, &s, &u, &zero)),
                    bits(&slack_derivative_before_forces(&p, &s, &u))
                );
                let w = link::from_taut(&p, x);
                let taut_w = link::derivative(&p, Mode::Taut, &w, &u, &zero);
                assert_eq!(
                    bits(&link::taut_part(&taut_w)),
                    bits(&taut::derivative(&p, x, &u))
                );
                let mut slack_w = w;
                slack_w[lidx::R] = 0.7;
                slack_w[lidx::DR] = 0.3;
                let dw = link::derivative(&p, Mode::Slack, &slack_w, &u, &zero);
                // The slack link derivative as it was: the thrust's push alone.
                let (f, _) = taut::thrust_and_moment(&p, &u);
                let (sin_s, cos_s) = (x[idx::PHI_Q] - x[idx::PHI_L]).sin_cos();
                let push = f / p.m_q;
                let dphi = x[idx::DPHI_L];
                assert_eq!(
                    dw[idx::DPHI_L].to_bits(),
                    ((push * sin_s - 0.3 * dphi * 2.0) / 0.7).to_bits()
                );
                assert_eq!(
                    dw[lidx::DR].to_bits(),
                    (push * cos_s + 0.7 * dphi * dphi).to_bits()
                );
                assert_eq!(dw[idx::DY_L].to_bits(), 0.0f64.to_bits());
                assert_eq!(dw[idx::DZ_L].to_bits(), (0.0 - p.g).to_bits());
            }
        }
    }
}
