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

mod common;

use common::{fly, hover_reference, pilot_reference, Law};
use quadload_control::error::ScheduleError;
use quadload_control::{Schedule, TrackerSettings};
use quadload_reference::corridor::Corridor;

/// The plain quadrotor's state weights in these tests.
const PLAIN_Q: [f64; 6] = [10.0, 10.0, 1.0, 1.0, 1.0, 0.5];

fn plain_settings(params: QuadrotorParams) -> TrackerSettings<QuadrotorParams, 6, 2> {
    TrackerSettings {
        f_max: 2.0 * params.m_q * params.g,
        ..TrackerSettings::new(params, PLAIN_Q)
    }
}

/// The plain quadrotor's maneuver: 1.5 m across and 1 m up in 3 s.
fn plain_maneuver(p: &QuadrotorParams) -> quadload_reference::Reference<6, 2> {
    pilot_reference(p, [0.0, 1.0], [1.5, 2.0], 3.0, PLAIN_Q).unwrap()
}

#[test]
fn the_plain_quadrotor_follows_its_maneuver_under_lqr_and_mpc_of_the_one_code_path() {
    let p = QuadrotorParams::default();
    let reference = plain_maneuver(&p);
    // The reference really maneuvers: it pitches and travels.
    let pitch = reference
        .states
        .iter()
        .map(|x| x[idx::PHI].abs())
        .fold(0.0, f64::max);
    assert!(pitch > 0.05, "the maneuver pitches by {pitch} rad only");
    let settings = plain_settings(p);
    let schedule = Schedule::new(&reference, settings.clone()).unwrap();
    let mut x0 = reference.states[0];
    x0[idx::Y] += 0.1;
    x0[idx::Z] -= 0.1;
    x0[idx::PHI] += 0.1;
    for law in [Law::Lqr, Law::Mpc] {
        // From the reference's own start the flight stays on it.
        let on = fly(&schedule, &p, reference.states[0], law, 2.0);
        assert!(
            on.rms_position < 1e-3,
            "{law:?}: RMS {} m from the reference's start",
            on.rms_position
        );
        let flight = fly(&schedule, &p, x0, law, 2.0);
        assert_eq!(flight.fallbacks, 0, "{law:?}: every QP solves");
        assert!(
            flight.rms_position < 0.03,
            "{law:?}: RMS position error {} m",
            flight.rms_position
        );
        assert!(
            flight.final_position < 1e-3,
            "{law:?}: ends {} m off",
            flight.final_position
        );
        let last = flight.states.last().unwrap();
        assert!(
            (last - reference.states.last().unwrap()).amax() < 1e-3,
            "{law:?}: ends at {last}"
        );
        assert!(
            flight.u_min >= settings.f_min && flight.u_max <= settings.f_max,
            "{law:?}: commands {} to {}",
            flight.u_min,
            flight.u_max
        );
    }
}

#[test]
fn a_heavier_plain_quadrotor_keeps_a_small_share_of_the_papers_offset_with_the_force_estimate() {
    let model = QuadrotorParams::default();
    let plant = QuadrotorParams {
        m_q: 1.05 * model.m_q,
        ..model
    };
    let reference = hover_reference(&model, 0.5, 1.5, 4.0);
    let x0 = model.hover_state(0.5, 1.5);
    for law in [Law::Lqr, Law::Mpc] {
        let paper = TrackerSettings {
            offset_free: false,
            ..plain_settings(model)
        };
        let sagging = fly(
            &Schedule::new(&reference, paper).unwrap(),
            &plant,
            x0,
            law,
            2.0,
        );
        let ours = fly(
            &Schedule::new(&reference, plain_settings(model)).unwrap(),
            &plant,
            x0,
            law,
            2.0,
        );
        assert!(
            sagging.final_position > 5e-3,
            "{law:?}: the paper's controller keeps an offset ({} m)",
            sagging.final_position
        );
        // Not all of it: the mass error's regressor takes the model's acceleration, which
        // misses the disturbance's own share; where the tracked mass carries the thrust that
        // leaves about `dm / m` of the offset (a twentieth here; the load vehicle's load is a
        // small share of the thrusting mass, and keeps far less).
        assert!(
            ours.final_position < 0.1 * sagging.final_position,
            "{law:?}: offset-free ends {} m off, the paper's {} m",
            ours.final_position,
            sagging.final_position
        );
    }
}

#[test]
fn the_mpc_keeps_the_plain_quadrotors_pitch_within_its_bound_where_the_lqr_does_not() {
    let p = QuadrotorParams::default();
    let reference = hover_reference(&p, 1.0, 2.0, 3.0);
    // A metre to the side: the LQR pitches hard to get there.
    let x0 = p.hover_state(0.0, 2.0);
    let bound = 0.15;
    let lqr = fly(
        &Schedule::new(&reference, plain_settings(p)).unwrap(),
        &p,
        x0,
        Law::Lqr,
        1.0,
    );
    let bounded = TrackerSettings {
        phi_q_max: Some(bound),
        ..plain_settings(p)
    };
    let mpc = fly(
        &Schedule::new(&reference, bounded).unwrap(),
        &p,
        x0,
        Law::Mpc,
        1.0,
    );
    assert!(lqr.max_pitch > 2.0 * bound, "LQR pitch {}", lqr.max_pitch);
    assert!(
        mpc.max_pitch < bound + 0.01,
        "MPC pitch {} against the bound {bound}",
        mpc.max_pitch
    );
    assert!(
        mpc.final_position < 1e-2,
        "MPC ends {} m off",
        mpc.final_position
    );
}

/// A corridor for the plain quadrotor (a 0.3 m by 0.1 m box) under a ceiling at
/// `z = ceiling`, at every knot of `reference`.
fn ceiling_corridor(reference: &quadload_reference::Reference<6, 2>, ceiling: f64) -> String {
    let mut text =
        String::from("body,g_y_pos,g_z_pos,g_y_neg,g_z_neg\nquadrotor,0.15,0.05,0.15,0.05\n");
    text.push_str("knot,time\n");
    for (k, t) in reference.times.iter().enumerate() {
        text.push_str(&format!("{k},{t:.17e}\n"));
    }
    text.push_str("time,knot,body,obstacle,n_y,n_z,offset,distance\n");
    for (k, (t, x)) in reference.times.iter().zip(&reference.states).enumerate() {
        let distance = ceiling - (x[idx::Z] + 0.05);
        text.push_str(&format!(
            "{t:.17e},{k},quadrotor,0,0,1,{ceiling:.17e},{distance:.17e}\n"
        ));
    }
    text
}

#[test]
fn the_obstacle_aware_mpc_keeps_the_plain_quadrotor_under_a_ceiling_it_would_hit() {
    let p = QuadrotorParams::default();
    let reference = hover_reference(&p, 0.0, 2.0, 3.0);
    let ceiling = 2.08;
    let corridor = Corridor::parse(&ceiling_corridor(&reference, ceiling), "ceiling.csv").unwrap();
    // Rising fast from below: an obstacle-blind tracker overshoots into the ceiling.
    let mut x0 = p.hover_state(0.0, 1.7);
    x0[idx::DZ] = 2.5;
    let top = |flight: &common::Flight<6>| {
        flight
            .states
            .iter()
            .map(|x| x[idx::Z] + 0.05 + 0.15 * x[idx::PHI].sin().abs())
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let blind = TrackerSettings {
        obstacle_constraints: false,
        ..plain_settings(p)
    };
    let blind = fly(
        &Schedule::with_corridor(&reference, blind, Some(&corridor)).unwrap(),
        &p,
        x0,
        Law::Mpc,
        1.0,
    );
    let schedule = Schedule::with_corridor(&reference, plain_settings(p), Some(&corridor)).unwrap();
    assert!(schedule.has_obstacle_rows());
    let aware = fly(&schedule, &p, x0, Law::Mpc, 1.0);
    assert!(
        top(&blind) > ceiling,
        "the blind MPC reaches {} only",
        top(&blind)
    );
    assert!(
        top(&aware) < ceiling,
        "the obstacle-aware MPC reaches {} (ceiling {ceiling})",
        top(&aware)
    );
    assert!(aware.final_position < 1e-2);
}

#[test]
fn a_corridor_with_a_body_the_vehicle_lacks_is_refused() {
    let p = QuadrotorParams::default();
    let reference = hover_reference(&p, 0.0, 2.0, 1.0);
    let text = ceiling_corridor(&reference, 3.0).replace(
        "quadrotor,0.15,0.05,0.15,0.05\n",
        "quadrotor,0.15,0.05,0.15,0.05\nload,0.05,0.05,0.05,0.05\n",
    );
    let corridor = Corridor::parse(&text, "with-load.csv").unwrap();
    match Schedule::with_corridor(&reference, plain_settings(p), Some(&corridor)) {
        Err(ScheduleError::CorridorBody { body, .. }) => assert_eq!(body, "load"),
        other => panic!("expected a refusal, got {:?}", other.err()),
    }
}

/// At hover the model is time-invariant and the MPC's terminal weight is the Riccati
/// solution, so with no constraint binding its first move is the LQR's: for both vehicles,
/// with and without an estimated disturbance (the shifted targets of both laws agree there).
fn mpc_equals_lqr_at_hover<V: Vehicle<NX, 2>, const NX: usize>(
    vehicle: &V,
    q: [f64; NX],
    perturb: usize,
) {
    let reference = hover_reference(vehicle, 0.3, 1.7, 2.0);
    let settings = TrackerSettings {
        f_max: 100.0,
        ..TrackerSettings::new(vehicle.clone(), q)
    };
    let schedule = Schedule::new(&reference, settings).unwrap();
    let mut mpc = quadload_control::mpc::Mpc::<NX, 2>::new(schedule.settings.horizon);
    let disturbances = [
        quadload_control::Disturbance::none(),
        quadload_control::Disturbance {
            force: nalgebra::Vector2::new(0.02, -0.03),
            mass_error: 0.01,
        },
    ];
    for disturbance in disturbances {
        for j in [0, 17, 60] {
            let mut x = schedule.x[j];
            x[perturb] += 0.05;
            let lqr = schedule.lqr_to(j, &x, &disturbance.moving_target(&schedule, j));
            let out = mpc.command_to(&schedule, j, &x, &disturbance);
            assert!(!out.fallback);
            assert!(
                (out.u - lqr).amax() < 1e-6,
                "{}: MPC {} against LQR {} at sample {j}",
                V::NAME,
                out.u,
                lqr
            );
            // The commands do move: the check is not between two hover inputs.
            assert!((lqr - vehicle.hover_input()).amax() > 1e-3);
        }
    }
}

#[test]
fn unconstrained_at_hover_the_mpc_of_either_vehicle_is_its_lqr() {
    mpc_equals_lqr_at_hover(&QuadrotorParams::default(), PLAIN_Q, idx::Y);
    mpc_equals_lqr_at_hover(
        &Params::default(),
        [10.0, 10.0, 2.0, 1.0, 1.0, 1.0, 0.5, 0.1],
        quadload_physics::taut::idx::Y_L,
    );
}
