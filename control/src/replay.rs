//! A closed-loop MPC flight of the load vehicle on the hybrid plant (`quadload_physics`),
//! recording what the QP path benchmarks and tests replay: every sample's QP and solution,
//! its path, and the build and solve times measured in flight.
//!
//! The plant integrates with DP5(4) at tolerances 1e-8 and holds each command over one
//! controller sample, as the co-simulation does. With `offset_free` in the schedule's
//! settings the MPC tracks the reference shifted by the force estimate, as the MPC FMU does
//! (`LoadForceObserver`); the plant's parameters may differ from the controller's (model
//! error, a heavier load).

use clarabel::solver::DefaultSettings;
use nalgebra::SVector;
use quadload_physics::integrator::{IntegrateError, Settings};
use quadload_physics::taut::idx;
use quadload_physics::{HybridPlant, Params};
use quadload_reference::Reference;

use crate::mpc::{Mpc, MpcOutcome, Qp, QpMethod};
use crate::offset_free::{Disturbance, LoadForceObserver};
use crate::schedule::{Saturation, Schedule, TrackerSettings};

/// What one flight recorded, one entry per sample.
pub struct Flight {
    /// Every sample's QP (only with `record`).
    pub qps: Vec<Qp>,
    /// Every sample's full solution (`du_0 .. du_{N-1}`; empty where the sample fell back).
    pub solutions: Vec<Vec<f64>>,
    /// Every sample's obstacle slacks (empty without obstacle rows).
    pub slacks: Vec<Vec<f64>>,
    pub outcomes: Vec<MpcOutcome>,
    /// The plant's flown state at each sample, and after the last.
    pub states: Vec<SVector<f64, 8>>,
    /// QP build and solve time of each sample (s; the first sample's solve includes set-up).
    pub build_seconds: Vec<f64>,
    pub solve_seconds: Vec<f64>,
    pub fallbacks: u64,
}

/// Flies `steps` samples from `x0` with `method` (and Clarabel's `clarabel` settings, the
/// MPC's own when `None`), recording QPs when `record` is set; the plant has the schedule's
/// parameters.
pub fn fly(
    schedule: &Schedule,
    x0: SVector<f64, 8>,
    steps: usize,
    method: QpMethod,
    clarabel: Option<DefaultSettings<f64>>,
    record: bool,
) -> Result<Flight, IntegrateError> {
    fly_plant(
        schedule,
        schedule.settings.params,
        x0,
        steps,
        method,
        clarabel,
        record,
    )
}

/// [`fly`] with the plant's own parameters `plant_params`.
pub fn fly_plant(
    schedule: &Schedule,
    plant_params: Params,
    x0: SVector<f64, 8>,
    steps: usize,
    method: QpMethod,
    clarabel: Option<DefaultSettings<f64>>,
    record: bool,
) -> Result<Flight, IntegrateError> {
    let settings = &schedule.settings;
    let mut plant = HybridPlant::new(
        plant_params,
        x0,
        schedule.t0,
        Settings {
            rtol: 1e-8,
            atol: 1e-8,
            ..Settings::default()
        },
    );
    let mut mpc = Mpc::new(settings.horizon);
    mpc.method = method;
    if let Some(settings) = clarabel {
        mpc.clarabel = settings;
    }
    mpc.record = record;
    let mut flight = Flight {
        qps: Vec::new(),
        solutions: Vec::with_capacity(steps),
        slacks: Vec::with_capacity(steps),
        outcomes: Vec::with_capacity(steps),
        states: Vec::with_capacity(steps + 1),
        build_seconds: Vec::with_capacity(steps),
        solve_seconds: Vec::with_capacity(steps),
        fallbacks: 0,
    };
    let mut observer = LoadForceObserver::default();
    for j in 0..steps {
        let x = plant.state();
        flight.states.push(x);
        let disturbance = if settings.offset_free {
            observer.disturbance(schedule, j, &x)
        } else {
            Disturbance::none()
        };
        let outcome = mpc.command_to(schedule, j, &x, &disturbance);
        if settings.offset_free {
            observer.applied(j, &x, &outcome.u);
        }
        flight.outcomes.push(outcome);
        flight.solutions.push(mpc.solution.clone());
        flight.slacks.push(mpc.slacks.clone());
        flight.build_seconds.push(mpc.last_build_seconds);
        flight.solve_seconds.push(mpc.last_solve_seconds);
        plant.advance(&outcome.u, settings.dt)?;
    }
    flight.states.push(plant.state());
    flight.qps = std::mem::take(&mut mpc.recorded);
    flight.fallbacks = mpc.fallbacks;
    Ok(flight)
}

/// The paper's MPC as the replayed flights fly it: per-rotor clipping, no force estimate,
/// the corridor's rows when `obstacles` is set.
pub fn paper_settings(
    params: Params,
    f_min: f64,
    f_max: f64,
    horizon: usize,
    obstacles: bool,
) -> TrackerSettings {
    TrackerSettings {
        params,
        f_min,
        f_max,
        horizon,
        saturation: Saturation::PerRotor,
        offset_free: false,
        obstacle_constraints: obstacles,
        ..TrackerSettings::default()
    }
}

/// The replayed flights' start: the reference's first state with the load 0.15 m aside, 0.1 m
/// lower and its link 0.1 rad off.
pub fn perturbed_start(reference: &Reference) -> SVector<f64, 8> {
    let mut x0 = reference.states[0];
    x0[idx::Y_L] += 0.15;
    x0[idx::Z_L] -= 0.1;
    x0[idx::PHI_L] += 0.1;
    x0
}

/// Samples of period `dt` over the reference's span and `after` seconds more.
pub fn samples(reference: &Reference, dt: f64, after: f64) -> usize {
    ((reference.end_time() - reference.start_time() + after) / dt).round() as usize
}
