//! What the vehicle tests share: a dynamically consistent reference for any vehicle, and
//! closed-loop flights of the nonlinear model under the trackers of `quadload-control`.

#![allow(dead_code)]

use nalgebra::SVector;
use quadload_control::mpc::Mpc;
use quadload_control::offset_free::LoadForceObserver;
pub use quadload_control::pilot::{pilot_reference, KNOT_STEP};
use quadload_control::{Schedule, TrackerSettings};
use quadload_physics::rk4::vehicle_step;
use quadload_physics::Vehicle;
use quadload_reference::Reference;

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
