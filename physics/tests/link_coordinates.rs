//! Link coordinates (the plant's Model Exchange states) against the Cartesian models: the
//! maps round-trip, the slack derivative is the Cartesian free flight through the chain rule
//! and through integration, the taut derivative is the taut model's with a fixed length,
//! the dual-number derivatives equal central differences, and a flight through both modes
//! with event location in these coordinates lands where the hybrid plant lands; all of it
//! under external forces too (the forces are inputs of both models).

mod common;

use common::Rng;
use num_dual::Dual64;
use quadload_physics::hybrid::Mode;
use quadload_physics::integrator::{Dopri5, Event, Settings, Stop};
use quadload_physics::link_coordinates::{self as link, lidx, LinkState};
use quadload_physics::slack::{self, FreeState};
use quadload_physics::taut::{self, idx};
use quadload_physics::{Forces, HybridPlant, Input, Params, State};

/// Random external forces of up to about a tenth of the weights.
fn forces(rng: &mut Rng) -> Forces {
    Forces::from_fn(|_, _| rng.uniform(-0.3, 0.3))
}

fn tight() -> Settings {
    Settings::with_tolerance(1e-11)
}

/// A slack state: the quadrotor 0.3 m nearer than `l`, everything moving.
fn slack_state(rng: &mut Rng, p: &Params) -> LinkState {
    let mut w = link::from_taut(p, &State::from_fn(|_, _| rng.uniform(-0.5, 0.5)));
    w[lidx::R] = p.l - 0.3 + rng.uniform(-0.1, 0.1);
    w[lidx::DR] = rng.uniform(-1.0, 1.0);
    w
}

#[test]
fn the_maps_round_trip_and_a_taut_state_places_the_quadrotor_as_the_taut_model() {
    let p = Params::default();
    let mut rng = Rng::new(7);
    for _ in 0..50 {
        let w = slack_state(&mut rng, &p);
        let back = link::from_free(&link::to_free(&w));
        // The angle comes back modulo a full turn.
        let phi_difference = (back[idx::PHI_L] - w[idx::PHI_L]).sin().abs();
        assert!(phi_difference < 1e-12);
        for i in (0..10).filter(|&i| i != idx::PHI_L) {
            assert!(
                (back[i] - w[i]).abs() < 1e-12,
                "state {i}: {} vs {}",
                back[i],
                w[i]
            );
        }
        let x = State::from_fn(|_, _| rng.uniform(-1.0, 1.0));
        let free = link::to_free(&link::from_taut(&p, &x));
        assert!((free - slack::from_taut(&p, &x)).amax() < 1e-14);
    }
}

#[test]
fn the_slack_derivative_is_the_cartesian_free_flight_through_the_chain_rule() {
    let p = Params::default();
    let mut rng = Rng::new(11);
    for _ in 0..50 {
        let w = slack_state(&mut rng, &p);
        let u = Input::new(rng.uniform(0.0, 5.0), rng.uniform(0.0, 5.0));
        let f = forces(&mut rng);
        let dw = link::derivative(&p, Mode::Slack, &w, &u, &f);
        let eps = 1e-6;
        let chain = (link::to_free(&(w + dw * eps)) - link::to_free(&(w - dw * eps))) / (2.0 * eps);
        let cartesian = slack::derivative(&p, &link::to_free(&w), &u, &f);
        // Positions: first order of the map; velocities need the second-order terms too, which
        // the map's velocity part carries (it is the exact time derivative of the positions).
        assert!(
            (chain - cartesian).amax() < 1e-7,
            "chain rule {chain} vs Cartesian {cartesian}"
        );
    }
}

#[test]
fn the_taut_derivative_is_the_taut_model_with_a_fixed_length() {
    let p = Params::default();
    let mut rng = Rng::new(3);
    for _ in 0..20 {
        let x = State::from_fn(|_, _| rng.uniform(-1.0, 1.0));
        let u = Input::new(rng.uniform(0.0, 5.0), rng.uniform(0.0, 5.0));
        let f = forces(&mut rng);
        let dw = link::derivative(&p, Mode::Taut, &link::from_taut(&p, &x), &u, &f);
        assert_eq!(
            link::taut_part(&dw),
            taut::forced_derivative(&p, &x, &u, &f)
        );
        assert_eq!((dw[lidx::R], dw[lidx::DR]), (0.0, 0.0));
    }
}

#[test]
fn dual_number_derivatives_equal_central_differences_in_both_modes() {
    let p = Params::default();
    let mut rng = Rng::new(5);
    for mode in [Mode::Taut, Mode::Slack] {
        let w = slack_state(&mut rng, &p);
        let u = Input::new(2.0, 3.1);
        let f = forces(&mut rng);
        // The 10 states, the 2 thrusts and the 4 external forces.
        for j in 0..16 {
            let seeded = |v: f64, i: usize| Dual64::new(v, if i == j { 1.0 } else { 0.0 });
            let wd: [Dual64; 10] = std::array::from_fn(|i| seeded(w[i], i));
            let ud: [Dual64; 2] = std::array::from_fn(|i| seeded(u[i], 10 + i));
            let fdual: [Dual64; 4] = std::array::from_fn(|i| seeded(f[i], 12 + i));
            let exact = link::derivative_generic(&p, mode, &wd, &ud, &fdual);
            let zd = link::event_indicators_generic(&p, mode, &wd, &ud, &fdual);
            let h = 1e-6;
            let (mut wp, mut wm, mut up, mut um, mut fp, mut fm) = (w, w, u, u, f, f);
            if j < 10 {
                wp[j] += h;
                wm[j] -= h;
            } else if j < 12 {
                up[j - 10] += h;
                um[j - 10] -= h;
            } else {
                fp[j - 12] += h;
                fm[j - 12] -= h;
            }
            let fd = (link::derivative(&p, mode, &wp, &up, &fp)
                - link::derivative(&p, mode, &wm, &um, &fm))
                / (2.0 * h);
            for i in 0..10 {
                assert!(
                    (exact[i].eps - fd[i]).abs() < 1e-6 * (1.0 + fd[i].abs()),
                    "{mode:?} d f_{i} / d v_{j}: {} vs {}",
                    exact[i].eps,
                    fd[i]
                );
            }
            let (zp, zm) = (
                link::event_indicators(&p, mode, &wp, &up, &fp),
                link::event_indicators(&p, mode, &wm, &um, &fm),
            );
            for i in 0..2 {
                let fd = (zp[i] - zm[i]) / (2.0 * h);
                assert!((zd[i].eps - fd).abs() < 1e-6 * (1.0 + fd.abs()));
            }
        }
    }
}

#[test]
fn slack_flight_integrates_to_the_cartesian_flight() {
    let p = Params::default();
    let mut rng = Rng::new(13);
    let w0 = slack_state(&mut rng, &p);
    let u = Input::new(2.5, 2.7);
    let f = forces(&mut rng);
    let t1 = 0.2;
    let polar = match Dopri5::<10>::new(tight())
        .integrate(
            |_, w| link::derivative(&p, Mode::Slack, w, &u, &f),
            0.0,
            w0,
            t1,
            None,
        )
        .unwrap()
    {
        Stop::Reached(w) => w,
        Stop::Event { .. } => unreachable!("no event function"),
    };
    let cartesian = match Dopri5::<10>::new(tight())
        .integrate(
            |_, s| slack::derivative(&p, s, &u, &f),
            0.0,
            link::to_free(&w0),
            t1,
            None,
        )
        .unwrap()
    {
        Stop::Reached(s) => s,
        Stop::Event { .. } => unreachable!("no event function"),
    };
    let difference: FreeState = link::to_free(&polar) - cartesian;
    assert!(difference.amax() < 1e-9, "{difference}");
}

/// The hybrid tests' flip: slack at about 0.1 s, taut again before 1.5 s.
fn flip_inputs(t: f64) -> Input {
    if t < 0.12 {
        Input::new(0.0, 4.0)
    } else if t < 0.24 {
        Input::new(4.0, 0.0)
    } else {
        Input::new(2.0, 2.0)
    }
}

/// A Model Exchange host's loop over link coordinates: integrate, stop where an indicator
/// falls through zero, apply the switch, go on; returns the final state and switch times.
fn fly_in_link_coordinates(
    p: &Params,
    f: &Forces,
    t_end: f64,
    h: f64,
) -> (LinkState, Mode, Vec<(f64, Mode)>) {
    let mut w = link::from_taut(p, &State::zeros());
    let mut mode = Mode::Taut;
    let mut switches = Vec::new();
    let steps = (t_end / h).round() as usize;
    for k in 0..steps {
        let (mut t, t_next) = (k as f64 * h, (k + 1) as f64 * h);
        let u = flip_inputs(t);
        if let Some((to, next, _)) = link::switch(p, mode, &w, &u, f) {
            (mode, w) = (to, next);
            switches.push((t, to));
        }
        while t < t_next - 1e-13 {
            let m = mode;
            let index = if m == Mode::Taut { 0 } else { 1 };
            let mut g = |_: f64, w: &LinkState| link::event_indicators(p, m, w, &u, f)[index];
            let stop = Dopri5::<10>::new(tight())
                .integrate(
                    |_, w| link::derivative(p, m, w, &u, f),
                    t,
                    w,
                    t_next,
                    Some(Event {
                        g: &mut g,
                        trigger: 0.0,
                    }),
                )
                .unwrap();
            match stop {
                Stop::Reached(end) => {
                    (w, t) = (end, t_next);
                }
                Stop::Event { t: at, y } => {
                    let (to, next, _) =
                        link::switch(p, m, &y, &u, f).expect("an indicator at zero");
                    (mode, w, t) = (to, next, at);
                    switches.push((at, to));
                }
            }
        }
    }
    (w, mode, switches)
}

#[test]
fn a_flight_through_both_modes_lands_where_the_hybrid_plant_lands() {
    let p = Params::default();
    let (h, t_end) = (0.01, 1.5);
    // Undisturbed, and with a gust on both bodies (the load pushed up a little, which the
    // disturbed tension must see when the cable goes slack).
    for f in [Forces::zeros(), Forces::new(0.2, 0.15, -0.3, 0.1)] {
        let (w, mode, switches) = fly_in_link_coordinates(&p, &f, t_end, h);
        let mut plant = HybridPlant::new(p, State::zeros(), 0.0, tight());
        plant.set_forces(f);
        let mut plant_switches = Vec::new();
        for k in 0..(t_end / h).round() as usize {
            plant.advance(&flip_inputs(k as f64 * h), h).unwrap();
            plant_switches.extend(plant.last_switches().iter().map(|s| (s.time, s.to)));
        }
        assert!(
            switches.iter().any(|s| s.1 == Mode::Slack)
                && switches.iter().any(|s| s.1 == Mode::Taut),
            "{switches:?}"
        );
        assert_eq!(
            switches.len(),
            plant_switches.len(),
            "{switches:?} vs {plant_switches:?}"
        );
        for (a, b) in switches.iter().zip(&plant_switches) {
            assert_eq!(a.1, b.1);
            assert!((a.0 - b.0).abs() < 1e-8, "switch at {} vs {}", a.0, b.0);
        }
        assert_eq!(mode, plant.mode());
        let difference = link::to_free(&w) - plant.free_state();
        assert!(difference.amax() < 1e-7, "{difference}");
    }
}
