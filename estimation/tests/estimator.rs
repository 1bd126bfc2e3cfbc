//! The estimator on the nonlinear plants: outliers gated, the sensor's latency undone (the
//! filter at the measured sample, the estimate predicted on), copies continuing to the bit,
//! a flip through slack and taut phases, the plain quadrotor, a perfect sensor followed, a
//! closed loop flying on the estimate along a reference the project does not ship, and
//! bad parameters named.

use nalgebra::SVector;
use quadload_control::pilot::pilot_reference;
use quadload_control::{Schedule, TrackerSettings};
use quadload_estimation::channels::PerKind;
use quadload_estimation::model::{LOAD_CHANNELS, QUADROTOR_CHANNELS};
use quadload_estimation::{
    Estimate, Estimator, FilterError, FilterSettings, Reading, Sensor, SensorSettings,
};
use quadload_physics::integrator::Settings;
use quadload_physics::quadrotor::QuadrotorParams;
use quadload_physics::rk4::vehicle_step;
use quadload_physics::taut::hover_input;
use quadload_physics::{HybridPlant, Input, Params, State, Vehicle};

fn channels_of(plant: &HybridPlant) -> Vec<f64> {
    let x = plant.state();
    let (q, v) = (plant.quad_position(), plant.quad_velocity());
    let mut c: Vec<f64> = x.iter().copied().collect();
    c.extend([q[0], q[1], v[0], v[1]]);
    c
}

/// Open-loop thrusts about hover: the collective and a small moment, seeded.
fn wobble(seed: i32, k: usize) -> Input {
    let hover = hover_input(&Params::default());
    let t = k as f64 * 0.01;
    let phase = 0.61 * seed as f64;
    let (collective, moment) = (
        0.3 * (2.3 * t + phase).sin(),
        0.004 * (1.3 * t + phase).sin(),
    );
    Input::new(
        hover[0] + collective - moment,
        hover[1] + collective + moment,
    )
}

struct Flown {
    truths: Vec<State>,
    estimates: Vec<Estimate>,
    readings: Vec<Reading>,
}

/// A flight of `samples` under `inputs`, its sensor and estimator set by `settings`.
fn fly(
    settings: &FilterSettings,
    samples: usize,
    inputs: impl Fn(usize) -> Input,
) -> (Flown, Estimator<Params>) {
    let p = Params::default();
    let mut plant = HybridPlant::new(p, State::zeros(), 0.0, Settings::with_tolerance(1e-9));
    let mut sensor = Sensor::new(settings.sensor, &LOAD_CHANNELS);
    let mut estimator = Estimator::new(p, *settings).unwrap();
    let mut flown = Flown {
        truths: Vec::new(),
        estimates: Vec::new(),
        readings: Vec::new(),
    };
    for k in 0..samples {
        flown.truths.push(plant.state());
        let reading = sensor.take(&channels_of(&plant)).clone();
        flown.estimates.push(estimator.sample(&reading).clone());
        flown.readings.push(reading);
        let u = inputs(k);
        estimator.applied(u.as_slice());
        plant.advance(&u, 0.01).unwrap();
    }
    (flown, estimator)
}

fn rms_position(flown: &Flown, from: usize) -> f64 {
    let n = flown.truths.len() - from;
    let sum: f64 = (from..flown.truths.len())
        .map(|k| {
            let (x, e) = (&flown.truths[k], &flown.estimates[k].state);
            (e[0] - x[0]).powi(2) + (e[1] - x[1]).powi(2)
        })
        .sum();
    (sum / n as f64).sqrt()
}

fn level(level: f64, seed: i32) -> FilterSettings {
    FilterSettings {
        sensor: SensorSettings {
            seed,
            ..SensorSettings::noise_level(level)
        },
        ..FilterSettings::default()
    }
}

#[test]
fn at_noise_level_one_the_estimate_is_three_times_better_than_the_sensor() {
    for seed in [3, 41, 77] {
        let (flown, _) = fly(&level(1.0, seed), 400, |k| wobble(seed, k));
        let rms = rms_position(&flown, 50);
        // The sensor's position error: 1 cm per coordinate, sqrt(2) cm in the plane.
        assert!(rms < 0.01 * 2f64.sqrt() / 3.0, "seed {seed}: {rms}");
    }
}

#[test]
fn outliers_are_gated_and_leave_the_estimate_as_good_as_without_them() {
    let clean = level(1.0, 8);
    let mut outliers = clean;
    outliers.sensor.outlier_rate = 0.02;
    outliers.sensor.outlier_scale = 30.0;
    let mut ungated = outliers;
    ungated.gate = 0.0;
    let (a, _) = fly(&clean, 400, |k| wobble(8, k));
    let (b, _) = fly(&outliers, 400, |k| wobble(8, k));
    let (c, _) = fly(&ungated, 400, |k| wobble(8, k));
    let (rms_clean, rms_gated, rms_ungated) = (
        rms_position(&a, 50),
        rms_position(&b, 50),
        rms_position(&c, 50),
    );
    assert!(rms_gated < 1.3 * rms_clean, "{rms_gated} vs {rms_clean}");
    assert!(
        rms_ungated > 2.0 * rms_gated,
        "{rms_ungated} vs {rms_gated}"
    );
    // About 2 % of the 12 channels of 400 samples are outliers, nearly all beyond the gate.
    let gated: u32 = b.estimates.iter().map(|e| e.update.gated).sum();
    assert!((60..=120).contains(&gated), "{gated} gated");
    assert_eq!(a.estimates.iter().map(|e| e.update.gated).sum::<u32>(), 0);
}

#[test]
fn dropped_samples_are_predicted_over_and_the_estimate_keeps_its_accuracy() {
    let mut lossy = level(1.0, 21);
    lossy.sensor.dropout_rate = 0.3;
    let (flown, _) = fly(&lossy, 400, |k| wobble(21, k));
    let lost = flown.readings.iter().filter(|r| !r.valid).count();
    assert!(lost > 80, "{lost}");
    for (r, e) in flown.readings.iter().zip(&flown.estimates).skip(1) {
        if !r.valid {
            assert_eq!(e.update.taken, 0);
        }
    }
    assert!(rms_position(&flown, 50) < 0.01 * 2f64.sqrt() / 3.0);
}

#[test]
fn a_latency_is_undone_the_filter_sits_at_the_measured_sample() {
    let latency = 3usize;
    let prompt = level(1.0, 5);
    let mut late = prompt;
    late.sensor.latency = latency as u32;
    let (fast, fast_estimator) = fly(&prompt, 300, |k| wobble(5, k));
    let (slow, slow_estimator) = fly(&late, 300, |k| wobble(5, k));
    // The late filter, after the reading of sample 299 - latency, is the prompt one then:
    // the same readings, the same commands, in the same order (compared through the last
    // estimate: the late one predicted on by `latency` commands).
    let filter = slow_estimator.filter.as_ref().unwrap();
    let mut replay = Estimator::new(Params::default(), prompt).unwrap();
    for k in 0..300 - latency {
        replay.sample(&fast.readings[k]);
        replay.applied(wobble(5, k).as_slice());
    }
    let replayed = replay.filter.as_ref().unwrap();
    assert_eq!(
        filter.x, replayed.x,
        "the late filter is at the measured sample"
    );
    assert_eq!(filter.p, replayed.p);
    let _ = fast_estimator;
    // Nothing valid before the first reading arrives; after it, the prediction over the
    // delay costs a little accuracy and no bias.
    assert!(slow.estimates[..latency].iter().all(|e| !e.initialized));
    let (rms_fast, rms_slow) = (rms_position(&fast, 50), rms_position(&slow, 50));
    assert!(rms_slow < 1.5 * rms_fast, "{rms_slow} vs {rms_fast}");
    let mean_error: f64 = (50..300)
        .map(|k| slow.estimates[k].state[0] - slow.truths[k][0])
        .sum::<f64>()
        / 250.0;
    assert!(mean_error.abs() < 0.002, "{mean_error}");
}

#[test]
fn a_copy_continues_as_the_original_to_the_bit() {
    let mut settings = level(1.0, 9);
    settings.sensor.latency = 2;
    settings.sensor.dropout_rate = 0.1;
    let p = Params::default();
    let mut plant = HybridPlant::new(p, State::zeros(), 0.0, Settings::with_tolerance(1e-9));
    let mut sensor = Sensor::new(settings.sensor, &LOAD_CHANNELS);
    let mut estimator = Estimator::new(p, settings).unwrap();
    let mut readings = Vec::new();
    let mut copy = None;
    let mut original = Vec::new();
    for k in 0..200 {
        if k == 100 {
            copy = Some(estimator.clone());
        }
        let reading = sensor.take(&channels_of(&plant)).clone();
        original.push(estimator.sample(&reading).clone());
        readings.push(reading);
        estimator.applied(wobble(9, k).as_slice());
        plant.advance(&wobble(9, k), 0.01).unwrap();
    }
    let mut copy = copy.unwrap();
    for k in 100..200 {
        assert_eq!(copy.sample(&readings[k]), &original[k], "sample {k}");
        copy.applied(wobble(9, k).as_slice());
    }
    // A restart is a new estimator.
    estimator.restart();
    let fresh = Estimator::new(p, settings).unwrap();
    assert_eq!(estimator, fresh);
}

/// The flip of the hybrid tests: slack at about 0.1 s, taut again later.
fn flip(k: usize) -> Input {
    let t = k as f64 * 0.01;
    if t < 0.12 {
        Input::new(0.0, 4.0)
    } else if t < 0.24 {
        Input::new(4.0, 0.0)
    } else {
        Input::new(2.0, 2.0)
    }
}

#[test]
fn through_a_flip_the_estimate_follows_the_slack_and_taut_phases() {
    let settings = level(1.0, 17);
    let p = Params::default();
    let mut plant = HybridPlant::new(p, State::zeros(), 0.0, Settings::with_tolerance(1e-9));
    let mut sensor = Sensor::new(settings.sensor, &LOAD_CHANNELS);
    let mut estimator = Estimator::new(p, settings).unwrap();
    let (mut slack, mut agree, mut worst) = (0, 0, 0.0f64);
    let samples = 150;
    for k in 0..samples {
        let reading = sensor.take(&channels_of(&plant)).clone();
        let estimate = estimator.sample(&reading).clone();
        let x = plant.state();
        slack += usize::from(plant.is_slack());
        agree += usize::from(plant.mode() == estimate.mode);
        if k > 20 {
            let q = plant.quad_position();
            let quad = quadload_physics::link_coordinates::quadrotor(
                &quadload_physics::link_coordinates::LinkState::from_column_slice(&estimate.state),
            )
            .0;
            worst = worst
                .max((estimate.state[0] - x[0]).hypot(estimate.state[1] - x[1]))
                .max((quad - q).norm());
        }
        estimator.applied(flip(k).as_slice());
        plant.advance(&flip(k), 0.01).unwrap();
    }
    assert!(
        slack > 20,
        "the flip slackens the cable for {slack} samples"
    );
    assert!(
        agree as f64 > 0.9 * samples as f64,
        "the mode agrees {agree} times"
    );
    assert!(worst < 0.03, "largest position error {worst}");
}

#[test]
fn the_plain_quadrotor_is_estimated_too() {
    let q = QuadrotorParams::default();
    let settings = FilterSettings {
        mass_error_sigma: 0.05,
        ..level(1.0, 4)
    };
    let mut sensor = Sensor::new(settings.sensor, &QUADROTOR_CHANNELS);
    let mut estimator = Estimator::new(q, settings).unwrap();
    let mut x = SVector::<f64, 6>::zeros();
    let hover = q.hover_input();
    let mut sum = 0.0;
    for k in 0..400 {
        let reading = sensor.take(x.as_slice()).clone();
        let e = estimator.sample(&reading).clone();
        if k >= 50 {
            sum += (e.state[0] - x[0]).powi(2) + (e.state[1] - x[1]).powi(2);
        }
        let t = k as f64 * 0.01;
        let u = hover
            + SVector::<f64, 2>::new(
                0.2 * t.sin() - 0.002 * t.cos(),
                0.2 * t.sin() + 0.002 * t.cos(),
            );
        estimator.applied(u.as_slice());
        for _ in 0..10 {
            x = vehicle_step(&q, &x, &u, 0.001);
        }
    }
    let rms = (sum / 350.0).sqrt();
    assert!(rms < 0.01 * 2f64.sqrt() / 3.0, "{rms}");
}

#[test]
fn a_perfect_sensor_is_followed() {
    let settings = FilterSettings::default();
    let (flown, _) = fly(&settings, 200, |k| wobble(2, k));
    for (x, e) in flown.truths.iter().zip(&flown.estimates) {
        for i in 0..8 {
            assert!(
                (e.state[i] - x[i]).abs() < 1e-6,
                "{i}: {} vs {}",
                e.state[i],
                x[i]
            );
        }
    }
}

#[test]
fn a_closed_loop_on_the_estimate_reaches_a_goal_of_its_own() {
    // A reference the project does not ship: the pilot's flight 2.5 m across and 0.8 m up
    // in 3 s, flown by the LQR (without its own force observer: the estimator's is the one
    // home of the forces) on the estimate at noise level 1.
    let p = Params::default();
    let reference = pilot_reference(
        &p,
        [0.0, 0.0],
        [2.5, 0.8],
        3.0,
        [10.0, 10.0, 2.0, 1.0, 1.0, 1.0, 0.5, 0.1],
    )
    .unwrap();
    let settings = TrackerSettings {
        offset_free: false,
        ..TrackerSettings::default()
    };
    let schedule = Schedule::new(&reference, settings).unwrap();
    for seed in [1, 2] {
        let filter = level(1.0, seed);
        let mut plant = HybridPlant::new(
            p,
            schedule.x[0],
            schedule.t0,
            Settings::with_tolerance(1e-9),
        );
        let mut sensor = Sensor::new(filter.sensor, &LOAD_CHANNELS);
        let mut estimator = Estimator::new(p, filter).unwrap();
        let steps = schedule.len() - 30;
        for j in 0..steps {
            let reading = sensor.take(&channels_of(&plant)).clone();
            let e = estimator.sample(&reading);
            let x_hat = SVector::<f64, 8>::from_fn(|i, _| e.state[i]);
            let u = schedule.lqr(j, &x_hat);
            estimator.applied(u.as_slice());
            plant.advance(&u, 0.01).unwrap();
        }
        let x = plant.state();
        let goal = (x[0] - 2.5).hypot(x[1] - 0.8);
        assert!(goal < 0.02, "seed {seed}: {goal} m from the goal");
    }
}

#[test]
fn filter_parameters_out_of_range_are_named() {
    let cases = [
        (
            FilterSettings {
                force_time_constant: 0.0,
                ..FilterSettings::default()
            },
            "force_time_constant = 0",
        ),
        (
            FilterSettings {
                gate: -1.0,
                ..FilterSettings::default()
            },
            "gate = -1",
        ),
        (
            FilterSettings {
                process_angular: f64::INFINITY,
                ..FilterSettings::default()
            },
            "process_angular = inf",
        ),
        (
            FilterSettings {
                prior_sigma: PerKind([1.0, 0.0, 1.0, 1.0]),
                ..FilterSettings::default()
            },
            "prior_sigma = 0",
        ),
        (
            FilterSettings {
                sensor: SensorSettings {
                    sample_period: -0.01,
                    ..SensorSettings::default()
                },
                ..FilterSettings::default()
            },
            "sample_period = -0.01",
        ),
    ];
    for (settings, message) in cases {
        let err: FilterError = Estimator::new(Params::default(), settings).unwrap_err();
        assert!(err.to_string().starts_with(message), "{err}");
    }
}

#[test]
fn readings_the_model_cannot_reconcile_leave_every_output_finite() {
    // A perfect sensor's model (sigma 0) fed readings of no flight: the quadrotor's position
    // channels a metre from where the load's put it. The filter cannot reconcile them; it
    // gates, restarts when it diverges, and never gives a number that is not finite.
    let mut e = Estimator::new(Params::default(), FilterSettings::default()).unwrap();
    for k in 0..300 {
        let values: Vec<f64> = (0..12)
            .map(|s| 0.01 * (0.3 * k as f64 + 1.7 * s as f64).sin() + 0.002 * s as f64)
            .collect();
        if k > 0 {
            let t = k as f64;
            e.applied(&[
                2.8449 + 0.2 * (0.05 * t).sin(),
                2.8449 + 0.2 * (0.05 * t + 0.5).sin(),
            ]);
        }
        let out = e.sample(&Reading {
            values,
            valid: k % 7 != 6,
        });
        assert!(
            out.state
                .iter()
                .chain(&out.forces)
                .chain(&out.variances)
                .all(|v| v.is_finite()),
            "sample {k}"
        );
        assert!(out.variances.iter().all(|v| *v >= 0.0) && out.update.nis >= 0.0);
        if let Some(f) = &e.filter {
            assert!(f.is_sound());
        }
    }
}
