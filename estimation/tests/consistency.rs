//! The filter's consistency on the nonlinear hybrid plant: over 100 seeded runs whose truth
//! follows the filter's own model of what it does not know (external forces drawn as the
//! filter's Gauss-Markov processes, a load-mass error drawn from its prior, the sensor's
//! noise and bias random walks), the estimation errors are as large as the filter's
//! covariance says: the run-averaged NEES and NIS stay inside their 95 % chi-square bands.
//! Each run flies its own thrusts (hover plus seeded sinusoids): no world the project ships.

use nalgebra::{DMatrix, DVector};
use quadload_estimation::channels::PerKind;
use quadload_estimation::chi2::band;
use quadload_estimation::ekf::Layout;
use quadload_estimation::model::LOAD_CHANNELS;
use quadload_estimation::{Estimator, FilterSettings, Sensor, SensorSettings};
use quadload_noise::standard_normal;
use quadload_physics::integrator::Settings;
use quadload_physics::taut::{hover_input, Forces};
use quadload_physics::{HybridPlant, Input, Params, State};

const RUNS: i32 = 100;
const SAMPLES: usize = 300;
/// The first samples are left out: the filter starts from its broad prior.
const SETTLED: usize = 20;

struct Run {
    /// Per sample: NEES of the eight states, NEES of states, forces and mass error, NIS and
    /// its degrees of freedom.
    nees_state: Vec<f64>,
    nees_all: Vec<f64>,
    nis: Vec<(f64, u32)>,
    /// Per state: the sum over samples of e_i^2 / P_ii.
    normalized: Vec<f64>,
}

fn nees(error: &[f64], covariance: &DMatrix<f64>) -> f64 {
    let e = DVector::from_column_slice(error);
    let inverse = covariance.clone().try_inverse().expect("positive definite");
    (e.transpose() * inverse * &e)[0]
}

fn fly(seed: i32, settings: &FilterSettings) -> Run {
    let nominal = Params::default();
    let mass_error = settings.mass_error_sigma * standard_normal(seed, 0, 1000);
    let truth = Params {
        m_l: nominal.m_l + mass_error,
        ..nominal
    };
    let dt = settings.sensor.sample_period;
    let mut plant = HybridPlant::new(truth, State::zeros(), 0.0, Settings::with_tolerance(1e-10));
    let mut sensor = Sensor::new(
        SensorSettings {
            seed,
            ..settings.sensor
        },
        &LOAD_CHANNELS,
    );
    let mut estimator = Estimator::new(nominal, *settings).expect("valid settings");
    let decay = (-dt / settings.force_time_constant).exp();
    let mut forces =
        Forces::from_fn(|i, _| settings.force_sigma * standard_normal(seed, 0, 2000 + i as u64));
    let hover = hover_input(&truth);
    let layout = Layout::of(&nominal);
    let mut run = Run {
        nees_state: Vec::new(),
        nees_all: Vec::new(),
        nis: Vec::new(),
        normalized: vec![0.0; 13],
    };
    for k in 0..SAMPLES {
        plant.set_forces(forces);
        let x = plant.state();
        let (q, v) = (plant.quad_position(), plant.quad_velocity());
        let mut truth_channels: Vec<f64> = x.iter().copied().collect();
        truth_channels.extend([q[0], q[1], v[0], v[1]]);
        let reading = sensor.take(&truth_channels).clone();
        let estimate = estimator.sample(&reading).clone();
        let filter = estimator.filter.as_ref().expect("every reading is valid");
        if k >= SETTLED {
            let state_error: Vec<f64> = (0..8).map(|i| estimate.state[i] - x[i]).collect();
            run.nees_state.push(nees(
                &state_error,
                &filter.p.view((0, 0), (8, 8)).into_owned(),
            ));
            // States, forces and the mass error (r and dr are fixed while taut).
            let mut all_error = state_error.clone();
            all_error.extend((0..4).map(|i| estimate.forces[i] - forces[i]));
            all_error.push(estimate.mass_error - mass_error);
            let mut index: Vec<usize> = (0..8).collect();
            index.extend((0..4).map(|i| layout.force(i)));
            index.push(layout.mass_error());
            let p = DMatrix::from_fn(13, 13, |a, b| filter.p[(index[a], index[b])]);
            run.nees_all.push(nees(&all_error, &p));
            for i in 0..13 {
                run.normalized[i] += all_error[i].powi(2) / p[(i, i)];
            }
            run.nis.push((estimate.update.nis, estimate.update.taken));
        }
        let t = k as f64 * dt;
        let phase = 0.37 * seed as f64;
        // The collective up and down by 0.3 N, a pitching moment of 2 mN m.
        let (collective, moment) = (
            0.3 * (2.1 * t + phase).sin(),
            0.005 * (1.7 * t + 2.0 * phase).sin(),
        );
        let u = Input::new(
            hover[0] + collective - moment,
            hover[1] + collective + moment,
        );
        estimator.applied(u.as_slice());
        plant.advance(&u, dt).expect("the plant flies");
        // The forces' next sample, as the filter's Gauss-Markov model draws it.
        let spread = settings.force_sigma * (1.0 - decay * decay).sqrt();
        forces = Forces::from_fn(|i, _| {
            decay * forces[i] + spread * standard_normal(seed, k as u64 + 1, 2000 + i as u64)
        });
    }
    assert!(
        !plant.is_slack(),
        "seed {seed}: the hover kept the cable taut"
    );
    run
}

/// The share of samples whose run-averaged value lies in the 95 % band of `dof` degrees of
/// freedom per run, and the mean of the run averages over the samples.
fn inside(runs: &[Vec<f64>], dof: f64) -> (f64, f64) {
    let (low, high) = band(0.95, dof * runs.len() as f64, runs.len() as f64);
    let samples = runs[0].len();
    let averages: Vec<f64> = (0..samples)
        .map(|k| runs.iter().map(|r| r[k]).sum::<f64>() / runs.len() as f64)
        .collect();
    let share = averages
        .iter()
        .filter(|a| (low..=high).contains(*a))
        .count() as f64
        / samples as f64;
    (share, averages.iter().sum::<f64>() / samples as f64)
}

#[test]
fn nees_and_nis_stay_in_their_95_percent_bands_over_100_runs() {
    // The plant has no white accelerations (its pitch in particular follows the thrusts
    // exactly): the filter's margin for them is all but switched off, so that its model is
    // the truth's. With the default margin (0.01 rad/s^2 per square-root hertz) the pitch
    // rate's variance is about twice the error's and the NEES of the eight states 7.0.
    let settings = FilterSettings {
        sensor: SensorSettings {
            bias: PerKind([0.002, 0.001, 0.005, 0.005]),
            ..SensorSettings::noise_level(1.0)
        },
        process_acceleration: 1e-4,
        process_angular: 1e-4,
        ..FilterSettings::default()
    };
    let runs: Vec<Run> = (0..RUNS).map(|seed| fly(seed, &settings)).collect();
    let states: Vec<Vec<f64>> = runs.iter().map(|r| r.nees_state.clone()).collect();
    let all: Vec<Vec<f64>> = runs.iter().map(|r| r.nees_all.clone()).collect();
    let nis: Vec<Vec<f64>> = runs
        .iter()
        .map(|r| r.nis.iter().map(|n| n.0).collect())
        .collect();
    assert!(
        runs.iter().all(|r| r.nis.iter().all(|n| n.1 == 12)),
        "every channel taken"
    );
    let (state_share, state_mean) = inside(&states, 8.0);
    let (all_share, all_mean) = inside(&all, 13.0);
    let (nis_share, nis_mean) = inside(&nis, 12.0);
    eprintln!(
        "run-averaged NEES of the 8 states: mean {state_mean:.2}, {:.0} % of samples in the 95 % band; \
         with forces and mass error (13): mean {all_mean:.2}, {:.0} %; NIS (12 channels): mean {nis_mean:.2}, {:.0} %",
        100.0 * state_share,
        100.0 * all_share,
        100.0 * nis_share
    );
    let per: Vec<String> = (0..13)
        .map(|i| {
            format!(
                "{:.2}",
                runs.iter().map(|r| r.normalized[i]).sum::<f64>()
                    / (runs.len() * (SAMPLES - SETTLED)) as f64
            )
        })
        .collect();
    eprintln!("per state e^2/P: {}", per.join(" "));
    // The forces and the mass error change slowly (the mass error not at all), so the
    // run averages of successive samples share most of their errors and the share of
    // samples in the band is a noisy figure with few independent samples behind it (80 to
    // 94 % over the seeds 0-99, 100-199 and 1000-1099); its mean is the sharper check.
    for (what, share, least) in [
        ("NEES", state_share, 0.85),
        ("NEES with forces", all_share, 0.7),
        ("NIS", nis_share, 0.85),
    ] {
        assert!(share >= least, "{what}: {share}");
    }
    for (what, mean, dof) in [
        ("NEES", state_mean, 8.0),
        ("NEES with forces", all_mean, 13.0),
        ("NIS", nis_mean, 12.0),
    ] {
        assert!(
            (mean / dof - 1.0).abs() < 0.1,
            "{what}: mean {mean} for {dof} degrees of freedom"
        );
    }
}
