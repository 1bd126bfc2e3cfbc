//! The hybrid cable model: located switching times, the re-tautening jerk, free fall without
//! chatter, and agreement with a second, fixed-step integrator.

mod common;

use common::Rng;
use nalgebra::Vector2;
use quadload_physics::hybrid::{Mode, Snapshot};
use quadload_physics::integrator::Settings;
use quadload_physics::rk4;
use quadload_physics::slack::{self, fidx, FreeState};
use quadload_physics::taut::{self, idx};
use quadload_physics::{HybridPlant, Input, Link, Params, State};

fn tight() -> Settings {
    Settings {
        rtol: 1e-11,
        atol: 1e-11,
        ..Settings::default()
    }
}

#[test]
fn free_fall_stays_taut_with_zero_tension_and_no_chatter() {
    let p = Params::default();
    let mut plant = HybridPlant::new(p, State::zeros(), 0.0, Settings::default());
    let u = Input::zeros();
    for _ in 0..100 {
        plant.advance(&u, 0.01).unwrap();
        assert!(plant.last_switches().is_empty());
        assert_eq!(plant.tension(&u), 0.0);
    }
    let x = plant.state();
    assert!(
        (x[idx::Z_L] + 0.5 * p.g).abs() < 1e-9,
        "z_L(1) = {}",
        x[idx::Z_L]
    );
    assert_eq!(x[idx::PHI_L], 0.0);
    assert_eq!(x[idx::Y_L], 0.0);
}

#[test]
fn slack_to_taut_time_and_impulse_match_the_analytic_solution() {
    // With zero thrust both bodies fall with g, so their separation moves uniformly:
    // |r0 + v t| = l has a closed-form root.
    let p = Params::default();
    let r0 = Vector2::new(0.3, 0.4);
    let v = Vector2::new(0.8, 1.1);
    let mut free = FreeState::zeros();
    free[fidx::Y_Q] = r0[0];
    free[fidx::Z_Q] = r0[1];
    free[fidx::DY_Q] = v[0] + 0.2;
    free[fidx::DZ_Q] = v[1] - 0.5;
    free[fidx::DY_L] = 0.2;
    free[fidx::DZ_L] = -0.5;
    let mut plant = HybridPlant::new(p, State::zeros(), 0.0, tight());
    plant.restore(&Snapshot {
        mode: Mode::Slack,
        taut: State::zeros(),
        free,
        time: 0.0,
        taut_step: None,
        free_step: None,
    });
    let momentum_before = plant.momentum();
    plant.advance(&Input::zeros(), 2.0).unwrap();

    let (a, b, c) = (
        v.norm_squared(),
        2.0 * r0.dot(&v),
        r0.norm_squared() - p.l * p.l,
    );
    let t_hit = (-b + (b * b - 4.0 * a * c).sqrt()) / (2.0 * a);
    let switches = plant.last_switches();
    assert!(!switches.is_empty(), "the cable never became taut");
    assert_eq!(switches[0].to, Mode::Taut);
    assert!(
        (switches[0].time - t_hit).abs() < 1e-9,
        "located {} vs {}",
        switches[0].time,
        t_hit
    );
    let q = (r0 + v * t_hit) / p.l;
    let mu = p.m_q * p.m_l / p.total_mass();
    assert!((switches[0].impulse - mu * v.dot(&q)).abs() < 1e-9);
    // Gravity is the only external force: momentum changes by -(m_Q + m_L) g t.
    let expected = momentum_before + Vector2::new(0.0, -p.total_mass() * p.g * 2.0);
    assert!(
        (plant.momentum() - expected).amax() < 1e-9,
        "{} vs {}",
        plant.momentum(),
        expected
    );
}

#[test]
fn retautening_conserves_momentum_removes_radial_velocity_and_loses_energy() {
    let p = Params::default();
    let mut rng = Rng::new(23);
    for _ in 0..200 {
        let phi = rng.uniform(-3.0, 3.0);
        let mut s = FreeState::zeros();
        for i in 0..10 {
            s[i] = rng.uniform(-2.0, 2.0);
        }
        let q = taut::link_direction(phi);
        // The cable becomes taut only while the bodies separate.
        let closing =
            (s[fidx::DY_Q] - s[fidx::DY_L]) * q[0] + (s[fidx::DZ_Q] - s[fidx::DZ_L]) * q[1];
        if closing < 0.0 {
            s[fidx::DY_Q] -= 2.0 * closing * q[0];
            s[fidx::DZ_Q] -= 2.0 * closing * q[1];
        }
        s[fidx::Y_Q] = s[fidx::Y_L] + p.l * q[0];
        s[fidx::Z_Q] = s[fidx::Z_L] + p.l * q[1];
        let jerk = slack::retauten(&p, &s);
        let after = slack::from_taut(&p, &jerk.state);
        assert!((slack::momentum(&p, &after) - slack::momentum(&p, &s)).amax() < 1e-12);
        let radial = slack::relative_velocity(&after).dot(&q);
        assert!(radial.abs() < 1e-12);
        let kinetic = |s: &FreeState| {
            0.5 * p.m_q * (s[fidx::DY_Q].powi(2) + s[fidx::DZ_Q].powi(2))
                + 0.5 * p.m_l * (s[fidx::DY_L].powi(2) + s[fidx::DZ_L].powi(2))
        };
        assert!(kinetic(&after) <= kinetic(&s) + 1e-12);
        assert!(jerk.impulse >= 0.0);
        assert!(
            (after - s).rows(0, 5).amax() < 1e-12,
            "positions must not jump"
        );
    }
}

/// A flip: a strong moment pitches the quadrotor past 90 degrees from the cable, so its
/// thrust pushes it toward the load and the cable goes slack; later it is taut again.
fn flip_inputs(t: f64) -> Input {
    if t < 0.12 {
        Input::new(0.0, 4.0)
    } else if t < 0.24 {
        Input::new(4.0, 0.0)
    } else {
        Input::new(2.0, 2.0)
    }
}

#[test]
fn a_flip_slackens_the_cable_and_it_becomes_taut_again() {
    let p = Params::default();
    let mut plant = HybridPlant::new(p, State::zeros(), 0.0, tight());
    let h = 0.01;
    let (mut went_slack, mut retautened) = (false, false);
    for k in 0..150 {
        let t = k as f64 * h;
        let u = flip_inputs(t);
        let before = plant.free_state();
        let was_slack = plant.is_slack();
        plant.advance(&u, h).unwrap();
        for sw in plant.last_switches() {
            assert!(sw.time >= t - 1e-12 && sw.time <= t + h + 1e-12);
            went_slack |= sw.to == Mode::Slack;
            retautened |= sw.to == Mode::Taut;
        }
        let after = plant.free_state();
        assert!(slack::separation(&after).norm() <= p.l + 1e-9);
        if plant.is_slack() {
            assert_eq!(plant.tension(&u), 0.0);
        }
        if was_slack && plant.is_slack() {
            // Ballistic load.
            assert!((after[fidx::DY_L] - before[fidx::DY_L]).abs() < 1e-12);
            assert!((after[fidx::DZ_L] - before[fidx::DZ_L] + p.g * h).abs() < 1e-9);
        }
    }
    assert!(went_slack, "the flip never slackened the cable");
    assert!(retautened, "the cable never became taut again");
}

#[test]
fn a_rigid_rod_never_goes_slack_and_carries_compression() {
    let p = Params {
        link: Link::RigidRod,
        ..Params::default()
    };
    let mut plant = HybridPlant::new(p, State::zeros(), 0.0, tight());
    let mut min_tension = f64::INFINITY;
    for k in 0..150 {
        let u = flip_inputs(k as f64 * 0.01);
        plant.advance(&u, 0.01).unwrap();
        assert!(!plant.is_slack());
        min_tension = min_tension.min(plant.tension(&u));
    }
    assert!(
        min_tension < 0.0,
        "the rod was never in compression (min T {min_tension})"
    );
}

#[test]
fn taut_flight_matches_a_fixed_step_rk4() {
    let p = Params::default();
    let mut plant = HybridPlant::new(p, State::zeros(), 0.0, tight());
    let mut x_rk4 = State::zeros();
    let h = 0.02;
    for k in 0..150 {
        let t = k as f64 * h;
        let d = 0.02 * (3.0 * t).cos();
        let u = Input::new(2.9 - d, 2.9 + d);
        plant.advance(&u, h).unwrap();
        // Fixed-step RK4 as a second, independent integrator of the DP5(4) plant.
        x_rk4 = rk4::integrate(&p, &x_rk4, &u, h, 200);
        assert!(
            !plant.is_slack(),
            "slack at t={t}: {:?} T={}",
            plant.last_switches(),
            taut::tension(&p, &x_rk4, &u)
        );
    }
    let diff = (plant.state() - x_rk4).amax();
    assert!(diff < 1e-8, "DP5 vs RK4 after 3 s: {diff:e}");
    assert!(
        plant.state()[idx::PHI_L].abs() > 0.05,
        "the maneuver should swing the load"
    );
}

/// Random flips of the quadrotor (seeded): each phase of thrusts held for a random time, so
/// the cable goes slack and taut at times no test chose.
fn random_flip(rng: &mut Rng) -> Vec<(f64, Input)> {
    let mut t = 0.0;
    let mut phases = Vec::new();
    while t < 1.5 {
        let hold = rng.uniform(0.05, 0.2);
        let input = if phases.len() % 2 == 0 {
            // A strong moment one way or the other, as in `flip_inputs`.
            let (weak, strong) = (rng.uniform(0.0, 0.5), rng.uniform(3.5, 4.5));
            if rng.next_f64() < 0.5 {
                Input::new(weak, strong)
            } else {
                Input::new(strong, weak)
            }
        } else {
            Input::new(rng.uniform(1.5, 2.5), rng.uniform(1.5, 2.5))
        };
        phases.push((t, input));
        t += hold;
    }
    phases
}

fn input_at(phases: &[(f64, Input)], t: f64) -> Input {
    phases
        .iter()
        .rev()
        .find(|(start, _)| *start <= t + 1e-12)
        .map_or_else(Input::zeros, |(_, u)| *u)
}

/// A host stepping to the cable's events (FMI 3.0's early return) flies the flight a host
/// stepping over them flies: the same switching times, and the same state at every step's
/// end, since both restart the phase's integration at each switch.
#[test]
fn stopping_at_each_switch_flies_the_same_flight() {
    let p = Params::default();
    let h = 0.01;
    let mut switches_seen = 0;
    for seed in [11_u64, 2903, 777_001] {
        let mut rng = Rng::new(seed);
        let phases = random_flip(&mut rng);
        let mut whole = HybridPlant::new(p, State::zeros(), 0.0, tight());
        let mut early = HybridPlant::new(p, State::zeros(), 0.0, tight());
        for k in 0..150 {
            let t = k as f64 * h;
            let u = input_at(&phases, t);
            whole.advance(&u, h).unwrap();
            let expected: Vec<f64> = whole.last_switches().iter().map(|s| s.time).collect();
            let mut stops = Vec::new();
            let mut now = t;
            while early.advance_until_switch(&u, t + h - now).unwrap() {
                now = early.time();
                stops.push(now);
                assert!(
                    stops.len() <= expected.len(),
                    "seed {seed}: more stops than switches"
                );
            }
            switches_seen += expected.len();
            // Every switch strictly inside the step was a stop, at its time (a re-tautening
            // that bounces slack at once is two switches at one time, one stop).
            let mut inside: Vec<f64> = expected
                .iter()
                .copied()
                .filter(|&s| t + h - s > 1e-12)
                .collect();
            inside.dedup_by(|a, b| (*a - *b).abs() <= 1e-12);
            assert_eq!(stops.len(), inside.len(), "seed {seed}, step {k}");
            for (a, b) in stops.iter().zip(&inside) {
                assert!(
                    (a - b).abs() <= 1e-12,
                    "seed {seed}: stop {a} vs switch {b}"
                );
            }
            assert_eq!(whole.is_slack(), early.is_slack(), "seed {seed}, step {k}");
            let (a, b) = (whole.free_state(), early.free_state());
            let gap = (a - b).amax();
            assert!(
                gap <= 1e-9,
                "seed {seed}, step {k}: states differ by {gap:e}"
            );
        }
    }
    assert!(
        switches_seen >= 6,
        "the flips switched the cable only {switches_seen} times"
    );
}
