//! The guarded LQR (issue 27, item 4) against the plain one on the hybrid plant (a cable
//! free to go slack, Dormand-Prince with event location), from seeded large initial errors
//! and gusts on the load: the plain LQR diverges on some of them (shown, so the property is
//! not vacuous), the guarded one stays bounded on every one, and inside the reach it is the
//! plain LQR bit for bit.

// Only its hover reference is used here.
#[allow(unused_imports)]
mod common;

use nalgebra::SVector;
use quadload_control::guard::{Guard, Reach};
use quadload_control::offset_free::Target;
use quadload_control::{Schedule, TrackerSettings};
use quadload_physics::hybrid::HybridPlant;
use quadload_physics::integrator::Settings;
use quadload_physics::{Forces, Params, Vehicle};

/// Bounds a flight keeps to count as bounded: every state finite, the load within
/// `POSITION_BOUND` of the hover point, the quadrotor's pitch within `PITCH_BOUND`, the
/// last second within `FINAL_BOUND` of it (the vehicle came back).
const POSITION_BOUND: f64 = 8.0;
const PITCH_BOUND: f64 = std::f64::consts::FRAC_PI_2;
const FINAL_BOUND: f64 = 0.5;
const SECONDS: f64 = 10.0;

struct Outcome {
    finite: bool,
    max_distance: f64,
    max_pitch: f64,
    final_distance: f64,
    episodes: u32,
}

impl Outcome {
    fn bounded(&self) -> bool {
        self.finite
            && self.max_distance <= POSITION_BOUND
            && self.max_pitch <= PITCH_BOUND
            && self.final_distance <= FINAL_BOUND
    }
}

/// A seeded draw in `[-1, 1]`.
fn draws(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
    move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        2.0 * ((state >> 11) as f64 / (1u64 << 53) as f64) - 1.0
    }
}

/// A large initial error and a gust on the load, from `seed`.
fn case(seed: u64) -> (SVector<f64, 8>, f64, f64) {
    let mut r = draws(seed);
    let p = Params::default();
    let mut x = p.hover_state(0.0, 0.0);
    x[0] += 4.0 * r(); // y_L
    x[1] += 2.0 * r(); // z_L
    x[2] += 0.5 * r(); // phi_L
    x[3] += 0.3 * r(); // phi_Q
    x[4] += 1.0 * r(); // dy_L
    x[5] += 1.0 * r();
    x[6] += 1.0 * r();
    x[7] += 1.0 * r();
    let gust = 0.5 * r(); // N on the load, along y, for 0.5 s
    let at = 1.0 + r().abs();
    (x, gust, at)
}

fn fly(schedule: &Schedule, x0: SVector<f64, 8>, gust: f64, at: f64, guarded: bool) -> Outcome {
    let p = schedule.settings.params;
    let dt = schedule.settings.dt;
    let mut guard = Guard::new(&schedule.settings, Reach::default()).unwrap();
    let mut plant = HybridPlant::new(p, x0, 0.0, Settings::default());
    let mut out = Outcome {
        finite: true,
        max_distance: 0.0,
        max_pitch: 0.0,
        final_distance: 0.0,
        episodes: 0,
    };
    let steps = (SECONDS / dt).round() as usize;
    for j in 0..steps {
        let t = j as f64 * dt;
        let x = plant.state();
        let finite = x.iter().all(|v| v.is_finite());
        let [y, z] = p.tracked_position(&x);
        let distance = y.hypot(z);
        if !finite || distance > 1e3 {
            out.finite = finite;
            out.max_distance = out
                .max_distance
                .max(if finite { distance } else { f64::INFINITY });
            out.final_distance = f64::INFINITY;
            return out;
        }
        out.max_distance = out.max_distance.max(distance);
        out.max_pitch = out.max_pitch.max(x[3].abs());
        if t >= SECONDS - 1.0 {
            out.final_distance = out.final_distance.max(distance);
        }
        let u = if guarded {
            guard.command(schedule, j, &x, &Target::default()).u
        } else {
            schedule.lqr(j, &x)
        };
        let force = if (at..at + 0.5).contains(&t) {
            gust
        } else {
            0.0
        };
        plant.set_forces(Forces::new(force, 0.0, 0.0, 0.0));
        if plant.advance(&u, dt).is_err() {
            out.finite = false;
            out.final_distance = f64::INFINITY;
            return out;
        }
    }
    out.episodes = guard.episodes;
    out
}

fn hover_schedule() -> Schedule {
    let p = Params::default();
    let reference = common::hover_reference(&p, 0.0, 0.0, SECONDS + 1.0);
    Schedule::new(&reference, TrackerSettings::default()).unwrap()
}

#[test]
fn from_large_errors_and_gusts_the_plain_lqr_diverges_and_the_guarded_one_stays_bounded() {
    let schedule = hover_schedule();
    // Seeds never used elsewhere in the project.
    let seeds = match std::env::var("GUARD_SEEDS") {
        // Another batch: GUARD_SEEDS=FIRST (40 seeds from there).
        Ok(s) => s
            .parse::<u64>()
            .map_or(27_000..27_040, |first| first..first + 40),
        Err(_) => 27_000..27_040u64,
    };
    let (mut plain_diverged, mut guarded_episodes) = (0, 0);
    for seed in seeds.clone() {
        let (x0, gust, at) = case(seed);
        let plain = fly(&schedule, x0, gust, at, false);
        let guarded = fly(&schedule, x0, gust, at, true);
        eprintln!(
            "seed {seed}: plain bounded {} (max {:.2} m, pitch {:.2}, final {:.2}); guarded bounded {} (max {:.2} m, pitch {:.2}, final {:.3}, {} episodes)",
            plain.bounded(), plain.max_distance, plain.max_pitch, plain.final_distance,
            guarded.bounded(), guarded.max_distance, guarded.max_pitch, guarded.final_distance, guarded.episodes
        );
        plain_diverged += usize::from(!plain.bounded());
        guarded_episodes += usize::from(guarded.episodes > 0);
        assert!(
            guarded.bounded(),
            "seed {seed}: the guarded LQR left its bounds"
        );
    }
    assert!(
        plain_diverged >= 4,
        "the plain LQR diverged on {plain_diverged} of 40 only"
    );
    assert!(guarded_episodes >= plain_diverged);
}

#[test]
fn within_its_reach_the_guarded_lqr_is_the_plain_one_bit_for_bit() {
    let schedule = hover_schedule();
    let mut guard = Guard::new(&schedule.settings, Reach::default()).unwrap();
    let mut r = draws(27_100);
    for j in 0..500 {
        let mut x = schedule.x[j];
        for v in x.iter_mut() {
            *v += 0.05 * r();
        }
        let out = guard.command(&schedule, j, &x, &Target::default());
        assert!(out.began.is_none());
        assert_eq!(out.u, schedule.lqr(j, &x));
    }
    assert_eq!(guard.episodes, 0);
}
