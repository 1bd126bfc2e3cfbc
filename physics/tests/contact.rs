//! The cable's complementarity (`quadload_physics::contact`): a cable that pulls and never
//! pushes settles wherever its tension hovers at zero, a jerk keeps the momentum and never
//! gains energy whichever mode follows it, the Co-Simulation plant and the link coordinates
//! of Model Exchange take the same decision, and only a pathological input is refused as
//! Zeno behaviour, saying so.

mod common;

use common::Rng;
use nalgebra::Vector2;
use quadload_physics::contact;
use quadload_physics::hybrid::{Mode, Snapshot, MAX_SWITCHES_PER_ADVANCE};
use quadload_physics::integrator::{IntegrateError, Settings};
use quadload_physics::link_coordinates::{self as link, lidx};
use quadload_physics::slack::{self, fidx, FreeState};
use quadload_physics::taut::{self, idx, Forces};
use quadload_physics::{HybridPlant, Input, Params, State};

/// Kinetic (translation of both bodies, the quadrotor's rotation) plus potential energy.
fn free_energy(p: &Params, s: &FreeState) -> f64 {
    0.5 * p.m_q * (s[fidx::DY_Q].powi(2) + s[fidx::DZ_Q].powi(2))
        + 0.5 * p.m_l * (s[fidx::DY_L].powi(2) + s[fidx::DZ_L].powi(2))
        + 0.5 * p.j_q * s[fidx::DPHI_Q].powi(2)
        + p.g * (p.m_q * s[fidx::Z_Q] + p.m_l * s[fidx::Z_L])
}

/// A slack free state with the bodies `l + extra` apart along `q(phi)`, separating (the cable
/// about to be taut), random velocities otherwise.
fn arriving(rng: &mut Rng, p: &Params, extra: f64) -> FreeState {
    let phi = rng.uniform(-3.0, 3.0);
    let q = taut::link_direction(phi);
    let mut s = FreeState::zeros();
    for i in 0..10 {
        s[i] = rng.uniform(-2.0, 2.0);
    }
    s[fidx::PHI_Q] = rng.uniform(-3.0, 3.0);
    let closing = (s[fidx::DY_Q] - s[fidx::DY_L]) * q[0] + (s[fidx::DZ_Q] - s[fidx::DZ_L]) * q[1];
    if closing < 0.0 {
        s[fidx::DY_Q] -= 2.0 * closing * q[0];
        s[fidx::DZ_Q] -= 2.0 * closing * q[1];
    }
    s[fidx::Y_Q] = s[fidx::Y_L] + (p.l + extra) * q[0];
    s[fidx::Z_Q] = s[fidx::Z_L] + (p.l + extra) * q[1];
    s
}

#[test]
fn a_jerk_keeps_the_momentum_and_never_gains_energy_whichever_mode_follows() {
    let p = Params::default();
    let mut rng = Rng::new(97);
    let (mut taut_after, mut slack_after) = (0, 0);
    for _ in 0..400 {
        let extra = contact::distance_trigger(&p) * rng.uniform(0.0, 2.0);
        let s = arriving(&mut rng, &p, extra);
        let u = Input::new(rng.uniform(0.0, 6.0), rng.uniform(0.0, 6.0));
        let w = Forces::from_fn(|_, _| rng.uniform(-1.0, 1.0));
        let (mode, jerk) = contact::arrive(&p, &s, &u, &w);
        let after = slack::from_taut(&p, &jerk.state);
        assert!((slack::momentum(&p, &after) - slack::momentum(&p, &s)).amax() < 1e-12);
        // The positions move by at most the trigger (the bodies are put at distance l).
        assert!((after - s).rows(0, 5).amax() < 1e-11);
        assert!(free_energy(&p, &after) <= free_energy(&p, &s) + 1e-10);
        assert!(jerk.impulse >= 0.0);
        let q = slack::separation(&after) / p.l;
        assert!(slack::relative_velocity(&after).dot(&q).abs() < 1e-12);
        // The tension after the jerk decides, as a taut cable's does.
        let tension = taut::forced_tension(&p, &jerk.state, &u, &w);
        assert_eq!(
            mode == Mode::Taut,
            tension > -contact::tension_trigger(&p),
            "T = {tension}"
        );
        if mode == Mode::Taut {
            taut_after += 1;
        } else {
            slack_after += 1;
        }
    }
    assert!(
        taut_after > 50 && slack_after > 50,
        "{taut_after} {slack_after}"
    );
}

#[test]
fn an_input_once_refused_as_zeno_behaviour_settles() {
    // A closed loop that was refused: the window plan under the LQR with noise of ten times
    // tests/tests/controller_noise_abi.rs's (1 cm, 0.01 rad, 0.05 m/s, 0.05 rad/s; seed 4 of
    // quadload_noise), sample 304. The quadrotor spins at 57 rad/s more than 90 degrees from
    // the cable, so the cable is in compression under the new thrusts: it went slack at
    // t0 and, its slack phase ended at its first instant, was taut again with zero impulse,
    // in compression, slack, ... more than 1000 times at t0.
    let p = Params::default();
    let x = State::from([
        6.130117116272119,
        -3.8658974356908375,
        -1.3375439704266734,
        2.3068383908627963,
        5.028126541060335,
        -0.6236910908484538,
        -3.8351164898400607,
        57.449105900866975,
    ]);
    let t0 = 3.039999999999979;
    let u = Input::new(2.958742897175047, 5.7);
    let mut plant = HybridPlant::new(p, x, t0, Settings::with_tolerance(1e-8));
    plant.restore(&Snapshot {
        mode: Mode::Taut,
        taut: x,
        free: slack::from_taut(&p, &x),
        time: t0,
        taut_step: Some(0.009515730713408235),
        free_step: Some(0.04524526584035353),
    });
    assert!(
        taut::tension(&p, &x, &u) < -0.01,
        "the input compresses the cable"
    );
    plant.advance(&u, 0.01).expect("the step settles");
    let switches = plant.last_switches().to_vec();
    assert!(switches.len() <= 4, "{switches:?}");
    assert_eq!(switches[0].to, Mode::Slack);
    assert_eq!(switches[0].time, t0);
    // The slack phase lasts (the bodies first come closer), and a jerk then makes it taut.
    assert_eq!(switches[1].to, Mode::Taut);
    assert!(switches[1].time > t0 + 1e-4, "{switches:?}");
    assert!(switches.iter().all(|s| s.impulse >= 0.0));
    assert!(slack::separation(&plant.free_state()).norm() <= p.l + 1e-9);
}

/// A taut state and an input whose tension is `tension` (N), the quadrotor pitched more
/// than 90 degrees from the cable (where a positive thrust can pull the tension to zero)
/// and spinning.
fn hovering_at_zero_tension(rng: &mut Rng, p: &Params, tension: f64) -> (State, Input) {
    loop {
        let mut x = State::zeros();
        x[idx::Y_L] = rng.uniform(-2.0, 2.0);
        x[idx::Z_L] = rng.uniform(-2.0, 2.0);
        x[idx::PHI_L] = rng.uniform(-1.5, 1.5);
        x[idx::PHI_Q] = x[idx::PHI_L] + rng.uniform(1.7, 4.5);
        x[idx::DY_L] = rng.uniform(-3.0, 3.0);
        x[idx::DZ_L] = rng.uniform(-3.0, 3.0);
        x[idx::DPHI_L] = rng.uniform(-4.0, 4.0);
        x[idx::DPHI_Q] = rng.uniform(-60.0, 60.0);
        let cos = (x[idx::PHI_Q] - x[idx::PHI_L]).cos();
        let w = x[idx::DPHI_L];
        // T = m_L / (m_Q + m_L) (F cos + m_Q l w^2).
        let thrust = (tension * p.total_mass() / p.m_l - p.m_q * p.l * w * w) / cos;
        let moment = rng.uniform(-1.0, 1.0);
        let u = taut::rotor_thrusts(p, thrust, moment);
        if u.iter().all(|f| (0.0..=8.0).contains(f)) {
            return (x, u);
        }
    }
}

#[test]
fn a_tension_hovering_at_zero_settles_at_every_tolerance() {
    let p = Params::default();
    let mut rng = Rng::new(2026);
    let mut slack_phases = 0;
    for case in 0..300 {
        let magnitude = 10f64.powf(rng.uniform(-14.0, -2.0));
        let tension = if case % 2 == 0 { magnitude } else { -magnitude };
        let (x, u) = hovering_at_zero_tension(&mut rng, &p, tension);
        for tolerance in [1e-5, 1e-8, 1e-11] {
            let mut plant = HybridPlant::new(p, x, 0.0, Settings::with_tolerance(tolerance));
            for step in 0..5 {
                plant.advance(&u, 0.01).unwrap_or_else(|e| {
                    panic!(
                        "case {case}, T = {tension:e}, tolerance {tolerance:e}, step {step}: {e}"
                    )
                });
                let switches = plant.last_switches();
                assert!(switches.len() <= 12, "case {case}: {switches:?}");
                assert!(switches.iter().all(|s| s.impulse >= 0.0));
                slack_phases += switches.iter().filter(|s| s.to == Mode::Slack).count();
                assert!(slack::separation(&plant.free_state()).norm() <= p.l + 1e-9);
            }
        }
    }
    assert!(slack_phases > 100, "{slack_phases}");
}

#[test]
fn through_jerks_the_momentum_follows_gravity_alone_and_energy_is_never_gained() {
    // No thrust, no force: between the jerks both bodies fall freely, so the momentum changes
    // by -(m_Q + m_L) g t exactly, and the energy is kept in flight and lost at each jerk.
    let p = Params::default();
    let mut rng = Rng::new(5);
    let mut jerks = 0;
    for _ in 0..100 {
        let short = rng.uniform(0.0, 0.3);
        let s = arriving(&mut rng, &p, -short);
        let mut plant = HybridPlant::new(p, State::zeros(), 0.0, Settings::with_tolerance(1e-11));
        plant.restore(&Snapshot {
            mode: Mode::Slack,
            taut: slack::as_taut_view(&s),
            free: s,
            time: 0.0,
            taut_step: None,
            free_step: None,
        });
        let (momentum, mut energy) = (plant.momentum(), free_energy(&p, &s));
        for k in 1..=50 {
            plant.advance(&Input::zeros(), 0.01).unwrap();
            let expected = momentum + Vector2::new(0.0, -p.total_mass() * p.g * 0.01 * k as f64);
            assert!((plant.momentum() - expected).amax() < 1e-9);
            let now = free_energy(&p, &plant.free_state());
            assert!(now <= energy + 1e-9, "energy gained: {energy} to {now}");
            if plant.last_switches().iter().any(|s| s.impulse > 1e-6) {
                jerks += 1;
                assert!(now < energy, "a jerk with an impulse loses energy");
            }
            energy = now;
        }
    }
    assert!(jerks > 50, "{jerks}");
}

#[test]
fn model_exchange_settles_an_arrival_in_one_switch_as_the_plant_does() {
    let p = Params::default();
    let mut rng = Rng::new(71);
    for _ in 0..300 {
        let s = arriving(&mut rng, &p, 2.0 * contact::distance_trigger(&p));
        let u = Input::new(rng.uniform(0.0, 6.0), rng.uniform(0.0, 6.0));
        let w = Forces::from_fn(|_, _| rng.uniform(-1.0, 1.0));
        let lw = link::from_free(&s);
        let (mode, after, impulse) =
            link::switch(&p, Mode::Slack, &lw, &u, &w).expect("an arrival is an event");
        let (plant_mode, jerk) = contact::arrive(&p, &s, &u, &w);
        // The same decision (link coordinates round the positions through r and phi_L).
        assert_eq!(mode, plant_mode);
        assert!((impulse - jerk.impulse).abs() < 1e-12);
        assert_eq!(after[lidx::R], p.l);
        assert_eq!(after[lidx::DR], 0.0);
        // Settled: no indicator at or below zero, nothing more happens.
        assert!(link::event_indicators(&p, mode, &after, &u, &w)
            .iter()
            .all(|z| *z > 0.0));
        assert!(link::switch(&p, mode, &after, &u, &w).is_none());
    }
}

#[test]
fn only_a_pathological_input_is_refused_and_the_refusal_says_so() {
    // A pitch inertia of 1e-8 kg m^2 under the full thrust difference spins the quadrotor to
    // hundreds of thousands of radians per second within a step, while the swinging load
    // keeps the cable taut on average: the thrust turns toward and away from the load
    // thousands of times, and the cable's tension with it.
    let p = Params {
        j_q: 1e-8,
        ..Params::default()
    };
    let mut x = State::zeros();
    x[idx::DPHI_L] = 2.0;
    let mut plant = HybridPlant::new(p, x, 0.0, Settings::with_tolerance(1e-6));
    let refusal = (0..10)
        .find_map(|_| plant.advance(&Input::new(0.0, 5.7), 0.01).err())
        .expect("refused within 0.1 s");
    let IntegrateError::Zeno { switches, .. } = refusal else {
        panic!("{refusal}");
    };
    assert_eq!(switches, MAX_SWITCHES_PER_ADVANCE);
    let message = refusal.to_string();
    assert!(message.contains("pathological"), "{message}");
    assert!(message.contains("Zeno"), "{message}");
}

#[test]
fn the_jerk_in_link_coordinates_has_exact_derivatives_and_is_the_plants_jerk() {
    use num_dual::Dual64;
    let p = Params::default();
    let mut rng = Rng::new(13);
    for _ in 0..100 {
        let s = arriving(&mut rng, &p, 0.0);
        let w = link::from_free(&s);
        let ws: [f64; 10] = w.into();
        let (after, impulse) = link::retauten_generic(&p, &ws);
        let jerk = slack::retauten(&p, &link::to_free(&w));
        assert_eq!(impulse, jerk.impulse);
        assert_eq!(&after[..8], jerk.state.as_slice());
        assert_eq!((after[lidx::R], after[lidx::DR]), (p.l, 0.0));
        for j in 0..10 {
            let seeded: [Dual64; 10] =
                std::array::from_fn(|i| Dual64::new(ws[i], if i == j { 1.0 } else { 0.0 }));
            let (dual, dual_impulse) = link::retauten_generic(&p, &seeded);
            let h = 1e-6;
            let shifted = |d: f64| {
                let mut v = ws;
                v[j] += d;
                link::retauten_generic(&p, &v)
            };
            let ((plus, ip), (minus, im)) = (shifted(h), shifted(-h));
            for i in 0..10 {
                let fd = (plus[i] - minus[i]) / (2.0 * h);
                assert!(
                    (dual[i].eps - fd).abs() < 1e-6 * (1.0 + fd.abs()),
                    "d after[{i}] / d w[{j}]: {} vs {fd}",
                    dual[i].eps
                );
            }
            let fd = (ip - im) / (2.0 * h);
            assert!((dual_impulse.eps - fd).abs() < 1e-6 * (1.0 + fd.abs()));
        }
    }
}
