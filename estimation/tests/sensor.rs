//! The sensor's statistics from 10^5 samples against what its model states (mean, deviation,
//! autocorrelation, the bias's random walk, latency, dropouts, outliers), its readings a pure
//! function of seed, sample and channel (reruns, restarts and copies to the bit), a perfect
//! sensor reading the truth to the bit, and its parameters checked by name.

use quadload_estimation::channels::{Kind, PerKind};
use quadload_estimation::model::{LOAD_CHANNELS, QUADROTOR_CHANNELS};
use quadload_estimation::sensor::MAX_LATENCY;
use quadload_estimation::{Reading, Sensor, SensorError, SensorSettings};

const SAMPLES: usize = 100_000;

fn truth_at(k: usize, c: usize) -> f64 {
    0.3 * (c as f64 + 1.0) + 0.2 * (0.001 * k as f64 + c as f64).sin()
}

fn run(settings: SensorSettings, samples: usize) -> Vec<Reading> {
    let mut sensor = Sensor::new(settings, &LOAD_CHANNELS);
    (0..samples)
        .map(|k| {
            let truth: Vec<f64> = (0..LOAD_CHANNELS.len()).map(|c| truth_at(k, c)).collect();
            sensor.take(&truth).clone()
        })
        .collect()
}

fn stats(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
    (mean, var.sqrt())
}

fn autocorrelation(v: &[f64], lag: usize) -> f64 {
    let (mean, std) = stats(v);
    let n = v.len() - lag;
    (0..n)
        .map(|k| (v[k] - mean) * (v[k + lag] - mean))
        .sum::<f64>()
        / (n as f64 * std * std)
}

fn level_one() -> SensorSettings {
    SensorSettings {
        seed: 11,
        ..SensorSettings::noise_level(1.0)
    }
}

#[test]
fn white_noise_has_the_stated_mean_deviation_and_no_memory() {
    let settings = level_one();
    let readings = run(settings, SAMPLES);
    let bound = 4.0 / (SAMPLES as f64).sqrt();
    for (c, channel) in LOAD_CHANNELS.iter().enumerate() {
        let sigma = settings.sigma.get(channel.kind);
        let errors: Vec<f64> = readings
            .iter()
            .enumerate()
            .map(|(k, r)| r.values[c] - truth_at(k, c))
            .collect();
        let (mean, std) = stats(&errors);
        assert!(mean.abs() < bound * sigma, "{}: mean {mean}", channel.name);
        // The deviation's standard error is sigma / sqrt(2 n): 0.22 %.
        assert!(
            (std / sigma - 1.0).abs() < 0.01,
            "{}: std {std}",
            channel.name
        );
        for lag in [1, 2, 10] {
            let rho = autocorrelation(&errors, lag);
            assert!(rho.abs() < bound, "{}: lag {lag}: {rho}", channel.name);
        }
        if c > 0 {
            let previous: Vec<f64> = readings
                .iter()
                .enumerate()
                .map(|(k, r)| r.values[c - 1] - truth_at(k, c - 1))
                .collect();
            let (pm, ps) = stats(&previous);
            let cross = errors
                .iter()
                .zip(&previous)
                .map(|(a, b)| (a - mean) * (b - pm))
                .sum::<f64>()
                / (SAMPLES as f64 * std * ps);
            assert!(
                cross.abs() < bound,
                "{} with its neighbour: {cross}",
                channel.name
            );
        }
        assert!(readings.iter().all(|r| r.valid));
    }
}

#[test]
fn the_bias_is_a_random_walk_of_the_stated_density() {
    let density = 0.02;
    let settings = SensorSettings {
        bias: PerKind([density, 0.0, 0.0, 0.0]),
        seed: 5,
        ..SensorSettings::default()
    };
    let dt = settings.sample_period;
    // 100 walks of 1000 samples: 10^5 increments.
    let walks: Vec<Vec<f64>> = (0..100)
        .map(|seed| {
            run(SensorSettings { seed, ..settings }, 1000)
                .iter()
                .enumerate()
                .map(|(k, r)| r.values[0] - truth_at(k, 0))
                .collect()
        })
        .collect();
    let increments: Vec<f64> = walks
        .iter()
        .flat_map(|w| w.windows(2).map(|p| p[1] - p[0]))
        .collect();
    let (mean, std) = stats(&increments);
    let expected = density * dt.sqrt();
    assert!(mean.abs() < 4.0 * expected / (increments.len() as f64).sqrt());
    assert!((std / expected - 1.0).abs() < 0.01, "{std} vs {expected}");
    assert!(autocorrelation(&increments[..999], 1).abs() < 0.15);
    // The walk starts at zero and its variance grows as density^2 t: at 999 samples (9.99 s),
    // over 100 walks (a 14 % standard error on the variance).
    assert!(walks.iter().all(|w| w[0] == 0.0));
    let last: Vec<f64> = walks.iter().map(|w| w[999]).collect();
    let ms = last.iter().map(|b| b * b).sum::<f64>() / last.len() as f64;
    let expected_ms = density * density * 999.0 * dt;
    assert!(
        (ms / expected_ms - 1.0).abs() < 0.45,
        "{ms} vs {expected_ms}"
    );
    // The other kinds have no bias: their readings are the truth to the bit.
    let r = run(
        SensorSettings {
            seed: 3,
            ..settings
        },
        50,
    );
    assert!(r
        .iter()
        .enumerate()
        .all(|(k, r)| r.values[2].to_bits() == truth_at(k, 2).to_bits()));
}

#[test]
fn a_latency_delays_every_reading_by_its_samples() {
    for latency in [0u32, 1, 3, 17] {
        // A perfect sensor: the reading at k is the truth at k - latency, to the bit.
        let perfect = SensorSettings {
            latency,
            ..SensorSettings::default()
        };
        let readings = run(perfect, 200);
        for (k, r) in readings.iter().enumerate() {
            if k < latency as usize {
                assert!(!r.valid, "nothing has arrived at sample {k}");
                continue;
            }
            assert!(r.valid);
            for c in 0..LOAD_CHANNELS.len() {
                assert_eq!(
                    r.values[c].to_bits(),
                    truth_at(k - latency as usize, c).to_bits()
                );
            }
        }
        // With noise, each reading is the same as without latency, later.
        let noisy = run(
            SensorSettings {
                latency,
                ..level_one()
            },
            500,
        );
        let prompt = run(level_one(), 500);
        for k in latency as usize..500 {
            assert_eq!(noisy[k], prompt[k - latency as usize]);
        }
    }
    // Of a truth that changes every sample, the cross-correlation with the readings peaks
    // at the latency (10^5 samples of a random truth).
    let latency = 4;
    let mut sensor = Sensor::new(
        SensorSettings {
            latency,
            ..level_one()
        },
        &LOAD_CHANNELS,
    );
    let truth: Vec<f64> = (0..SAMPLES)
        .map(|k| 0.05 * quadload_noise::standard_normal(99, k as u64, 0))
        .collect();
    let channels = LOAD_CHANNELS.len();
    let readings: Vec<f64> = truth
        .iter()
        .map(|t| sensor.take(&vec![*t; channels]).values[0])
        .collect();
    let correlation = |lag: usize| {
        (lag..SAMPLES)
            .map(|k| readings[k] * truth[k - lag])
            .sum::<f64>()
            / (SAMPLES - lag) as f64
    };
    let best = (0..10)
        .max_by(|a, b| correlation(*a).total_cmp(&correlation(*b)))
        .unwrap();
    assert_eq!(best, latency as usize);
}

#[test]
fn dropouts_lose_their_share_of_samples_and_hold_the_last_values() {
    let rate = 0.07;
    let settings = SensorSettings {
        dropout_rate: rate,
        ..level_one()
    };
    let readings = run(settings, SAMPLES);
    let lost = readings.iter().filter(|r| !r.valid).count() as f64 / SAMPLES as f64;
    let se = (rate * (1.0 - rate) / SAMPLES as f64).sqrt();
    assert!((lost - rate).abs() < 4.0 * se, "{lost}");
    for k in 1..SAMPLES {
        if !readings[k].valid {
            assert_eq!(readings[k].values, readings[k - 1].values);
        }
    }
    // Lost samples are independent: a loss after a loss is as likely as any.
    let pairs = (1..SAMPLES)
        .filter(|k| !readings[*k].valid && !readings[k - 1].valid)
        .count() as f64;
    let after = pairs / (lost * SAMPLES as f64);
    assert!((after - rate).abs() < 0.015, "{after}");
}

#[test]
fn outliers_come_at_their_rate_and_scale() {
    let settings = SensorSettings {
        outlier_rate: 0.01,
        outlier_scale: 20.0,
        ..level_one()
    };
    let readings = run(settings, SAMPLES);
    let sigma = settings.sigma.get(Kind::Position);
    // Beyond 6 sigma: no white noise (P = 2e-9), and an outlier with P(|N| > 0.3) = 0.764.
    let beyond = readings
        .iter()
        .enumerate()
        .filter(|(k, r)| (r.values[0] - truth_at(*k, 0)).abs() > 6.0 * sigma)
        .count() as f64
        / SAMPLES as f64;
    let expected = 0.01 * 0.7642;
    assert!(
        (beyond - expected).abs() < 4.0 * (expected / SAMPLES as f64).sqrt(),
        "{beyond}"
    );
}

#[test]
fn readings_are_a_function_of_seed_sample_and_channel_alone() {
    let settings = SensorSettings {
        bias: PerKind([0.01, 0.001, 0.01, 0.01]),
        latency: 2,
        dropout_rate: 0.05,
        outlier_rate: 0.01,
        ..level_one()
    };
    let a = run(settings, 3000);
    assert_eq!(a, run(settings, 3000), "a rerun");
    // A restarted sensor and a copy taken half-way continue as the original.
    let mut sensor = Sensor::new(settings, &LOAD_CHANNELS);
    let truth = |k: usize| (0..12).map(|c| truth_at(k, c)).collect::<Vec<_>>();
    for k in 0..700 {
        sensor.take(&truth(k));
    }
    sensor.restart();
    let mut copy = None;
    for (k, expected) in a.iter().enumerate() {
        if k == 1500 {
            copy = Some(sensor.clone());
        }
        assert_eq!(
            sensor.take(&truth(k)),
            expected,
            "after a restart, sample {k}"
        );
    }
    let mut copy = copy.unwrap();
    for (k, expected) in a.iter().enumerate().skip(1500) {
        assert_eq!(copy.take(&truth(k)), expected, "a copy, sample {k}");
    }
    let other = run(
        SensorSettings {
            seed: 12,
            ..settings
        },
        3000,
    );
    assert!(
        a.iter()
            .zip(&other)
            .filter(|(x, y)| x.values == y.values)
            .count()
            < 10
    );
    // The white noise of channel c is the trackers' noise of state c.
    let plain = run(level_one(), 10);
    for (k, r) in plain.iter().enumerate() {
        let expected = truth_at(k, 3) + 0.01 * quadload_noise::standard_normal(11, k as u64, 3);
        assert_eq!(r.values[3].to_bits(), expected.to_bits());
    }
}

#[test]
fn a_perfect_sensor_reads_the_truth_and_an_unmeasured_kind_reads_nothing() {
    let perfect = run(SensorSettings::default(), 100);
    for (k, r) in perfect.iter().enumerate() {
        for c in 0..LOAD_CHANNELS.len() {
            assert_eq!(r.values[c].to_bits(), truth_at(k, c).to_bits());
        }
    }
    let blind = SensorSettings {
        measured: PerKind([true, true, false, true]),
        ..level_one()
    };
    for r in run(blind, 100) {
        for (c, ch) in LOAD_CHANNELS.iter().enumerate() {
            if ch.kind == Kind::Velocity {
                assert_eq!(r.values[c], 0.0);
            }
        }
    }
    // The plain quadrotor's suite: its six states.
    let mut sensor = Sensor::new(level_one(), &QUADROTOR_CHANNELS);
    assert_eq!(sensor.take(&[0.0; 6]).values.len(), 6);
}

#[test]
fn parameters_out_of_range_are_named() {
    let cases: Vec<(SensorSettings, &str)> = vec![
        (
            SensorSettings {
                sigma: PerKind([0.0, -0.1, 0.0, 0.0]),
                ..SensorSettings::default()
            },
            "sigma_angle = -0.1",
        ),
        (
            SensorSettings {
                bias: PerKind([0.0, 0.0, 0.0, f64::NAN]),
                ..SensorSettings::default()
            },
            "bias_rate = NaN",
        ),
        (
            SensorSettings {
                sample_period: 0.0,
                ..SensorSettings::default()
            },
            "sample_period = 0",
        ),
        (
            SensorSettings {
                latency: MAX_LATENCY + 1,
                ..SensorSettings::default()
            },
            "latency = 1001",
        ),
        (
            SensorSettings {
                dropout_rate: 1.0,
                ..SensorSettings::default()
            },
            "dropout_rate = 1",
        ),
        (
            SensorSettings {
                outlier_scale: 0.5,
                ..SensorSettings::default()
            },
            "outlier_scale = 0.5",
        ),
    ];
    for (settings, message) in cases {
        let err: SensorError = settings.validate().unwrap_err();
        assert!(err.to_string().starts_with(message), "{err}");
    }
    assert!(level_one().validate().is_ok());
}
