//! What the vehicle tests share: a dynamically consistent reference for any vehicle, and
//! closed-loop flights of the nonlinear model under the trackers of `quadload-control`.

#![allow(dead_code)]

use nalgebra::SVector;
use quadload_control::lqr::{dare, diag, gain};
use quadload_control::mpc::Mpc;
use quadload_control::offset_free::LoadForceObserver;
use quadload_control::{Schedule, TrackerSettings};
use quadload_physics::rk4::vehicle_step;
use quadload_physics::Vehicle;
use quadload_reference::{Reference, RK4_SUBSTEPS};

/// Knot spacing of the test references (s).
pub const KNOT_STEP: f64 = 0.05;

/// `(1 - cos)`-shaped blend from 0 to 1 over `[0, 1]`, flat outside: smooth in velocity.
fn blend(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    0.5 * (1.0 - (std::f64::consts::PI * s).cos())
}

/// A reference of `vehicle` whose tracked point moves from `from` to `to` in `seconds`
/// (then holds for three seconds, coming to rest): knots every [`KNOT_STEP`] of the nonlinear model flown by a
/// hover-LQR pilot chasing the blended path, each knot's input held over the interval and
/// integrated as `Reference::at` does (RK4_SUBSTEPS RK4 steps), so the table is exactly
/// consistent with the model; the inputs are the pilot's commands, smooth in time.
pub fn pilot_reference<V: Vehicle<NX, 2>, const NX: usize>(
    vehicle: &V,
    from: [f64; 2],
    to: [f64; 2],
    seconds: f64,
    q: [f64; NX],
) -> Reference<NX, 2> {
    let u0 = vehicle.hover_input();
    let hover = vehicle.hover_state(to[0], to[1]);
    let (a, b) = quadload_control::linearize::discretize_vehicle(vehicle, &hover, &u0, KNOT_STEP);
    let r = diag(&[1.0, 1.0]);
    let p = dare(&a, &b, &diag(&q), &r).expect("a hover Riccati solution");
    let k = gain(&a, &b, &p, &r).expect("a hover gain");
    let knots = ((seconds + 3.0) / KNOT_STEP).round() as usize;
    let mut x = vehicle.hover_state(from[0], from[1]);
    let (mut states, mut inputs) = (vec![x], Vec::new());
    for i in 0..knots {
        let s = blend(i as f64 * KNOT_STEP / seconds);
        let target = vehicle.hover_state(
            from[0] + s * (to[0] - from[0]),
            from[1] + s * (to[1] - from[1]),
        );
        let u = u0 - k * (x - target);
        let h = KNOT_STEP / RK4_SUBSTEPS as f64;
        for _ in 0..RK4_SUBSTEPS {
            x = vehicle_step(vehicle, &x, &u, h);
        }
        states.push(x);
        inputs.push(u);
    }
    Reference::from_uniform_knots(KNOT_STEP, &states, &inputs)
}

/// A reference holding `vehicle` at rest at `(y, z)` for `seconds`.
pub fn hover_reference<V: Vehicle<NX, 2>, const NX: usize>(
    vehicle: &V,
    y: f64,
    z: f64,
    seconds: f64,
) -> Reference<NX, 2> {
    let knots = (seconds / KNOT_STEP).round() as usize;
    let x = vehicle.hover_state(y, z);
    Reference::from_uniform_knots(
        KNOT_STEP,
        &vec![x; knots + 1],
        &vec![vehicle.hover_input(); knots],
    )
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Law {
    Lqr,
    Mpc,
}

/// What a closed-loop flight did, from the flown states.
#[derive(Debug)]
pub struct Flight<const NX: usize> {
    /// The flown states at each sample (the last after the final sample).
    pub states: Vec<SVector<f64, NX>>,
    /// RMS distance of the flown tracked point from the reference's (m).
    pub rms_position: f64,
    /// Distance of the tracked point from the reference's at the end (m).
    pub final_position: f64,
    /// Largest |pitch| flown (rad).
    pub max_pitch: f64,
    pub u_min: f64,
    pub u_max: f64,
    pub fallbacks: u64,
}

/// Flies `plant` (the nonlinear model, 10 RK4 steps per sample) from `x0` for the reference's
/// span plus `extra` seconds under `law` with the controller's settings (its own model), the
/// command held over each sample, offset-free as the settings say.
pub fn fly<V: Vehicle<NX, 2>, const NX: usize>(
    schedule: &Schedule<V, NX, 2>,
    plant: &V,
    x0: SVector<f64, NX>,
    law: Law,
    extra: f64,
) -> Flight<NX> {
    let settings: &TrackerSettings<V, NX, 2> = &schedule.settings;
    let dt = settings.dt;
    let span = schedule.len() as f64 * dt - (settings.horizon + 3) as f64 * dt;
    let steps = ((span + extra) / dt).round() as usize;
    let mut mpc = Mpc::<NX, 2>::new(settings.horizon);
    let mut observer = LoadForceObserver::<NX, 2>::default();
    let mut x = x0;
    let mut flight = Flight {
        states: vec![x],
        rms_position: 0.0,
        final_position: 0.0,
        max_pitch: 0.0,
        u_min: f64::INFINITY,
        u_max: f64::NEG_INFINITY,
        fallbacks: 0,
    };
    let distance = |j: usize, x: &SVector<f64, NX>| {
        let [y, z] = plant.tracked_position(x);
        let [yr, zr] = schedule.tracked_reference(j);
        (y - yr).hypot(z - zr)
    };
    let mut sq = 0.0;
    for j in 0..steps {
        let disturbance = observer.disturbance(schedule, j, &x);
        let u = match law {
            Law::Lqr => schedule.lqr_to(j, &x, &disturbance.moving_target(schedule, j)),
            Law::Mpc => mpc.command_to(schedule, j, &x, &disturbance).u,
        };
        observer.applied(j, &x, &u);
        flight.u_min = flight.u_min.min(u.min());
        flight.u_max = flight.u_max.max(u.max());
        sq += distance(j, &x).powi(2);
        for _ in 0..10 {
            x = vehicle_step(plant, &x, &u, dt / 10.0);
        }
        flight.max_pitch = flight.max_pitch.max(x[V::PITCH].abs());
        flight.states.push(x);
    }
    flight.rms_position = (sq / steps as f64).sqrt();
    flight.final_position = distance(steps, &x);
    flight.fallbacks = mpc.fallbacks;
    flight
}
