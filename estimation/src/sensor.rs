//! The simulated sensor suite: what a real vehicle's sensors give of the plant's state at
//! each sample.
//!
//! At sample `k` (time `t0 + k sample_period`) every channel `c` of a measured kind reads
//! the true value plus a bias and white noise,
//!
//! `z_k[c] = x_k[c] + b_k[c] + sigma_kind n(seed, k, c)`,
//!
//! where the bias is a random walk from zero, `b_{k+1}[c] = b_k[c] + bias_kind sqrt(sample_period)
//! n'(seed, k, c)` (`bias_kind` in units per square-root second: the bias's deviation after
//! one second), and, with probability `outlier_rate`, the noise is `outlier_scale` times as
//! large (an outlier). The reading delivered at sample `k` is the measurement of sample
//! `k - latency` (nothing valid before the first); with probability `dropout_rate` a sample
//! is lost: the delivered values are held and the reading is flagged invalid. A kind that is
//! not measured reads 0 and is never used.
//!
//! What must hold (tests): every draw is a pure function of `(seed, sample, channel)`
//! (`quadload_noise`: the white noise of channel `c` is channel `c` of stream 0, the trackers'
//! noise of state `c`; the bias increments, outliers and dropouts come from streams of their
//! own), so a rerun, a reset and a restored state reproduce the readings to the bit; over
//! 10^5 samples the readings' mean is the truth, their deviation `sigma`, their
//! autocorrelation zero beyond lag 0 without a bias, the bias's increments have the random
//! walk's deviation, the delay is `latency` samples and the share of dropouts
//! `dropout_rate`; zero deviations and no latency read the truth to the bit.

use std::collections::VecDeque;

use quadload_noise::{channel, standard_normal, uniform};
use thiserror::Error;

use crate::channels::{Channel, Kind, PerKind};

/// The most samples of latency a sensor may have (its delay line holds as many readings).
pub const MAX_LATENCY: u32 = 1000;

/// The streams of [`quadload_noise`] channels the sensor draws from.
mod stream {
    pub const WHITE: u32 = 0;
    pub const BIAS: u32 = 1;
    pub const OUTLIER: u32 = 2;
    pub const OUTLIER_SIZE: u32 = 3;
    pub const DROPOUT: u32 = 4;
}

/// A sensor parameter out of its range.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum SensorError {
    #[error("{name} = {value}: expected a finite number >= 0")]
    Negative { name: String, value: f64 },
    #[error("{name} = {value}: expected a probability in [0, 1)")]
    Probability { name: &'static str, value: f64 },
    #[error("sample_period = {0}: expected a finite number > 0")]
    SamplePeriod(f64),
    #[error("latency = {0}: expected 0 to {MAX_LATENCY} samples")]
    Latency(i64),
    #[error("outlier_scale = {0}: expected a finite number >= 1")]
    OutlierScale(f64),
}

/// The sensor's parameters, named as the FMUs' variables.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorSettings {
    /// White noise's standard deviation per kind (`sigma_position`, ...).
    pub sigma: PerKind<f64>,
    /// The bias random walk's deviation after one second per kind (`bias_position`, ...).
    pub bias: PerKind<f64>,
    /// Which kinds are measured (`measure_position`, ...).
    pub measured: PerKind<bool>,
    /// Seconds between samples (`sample_period`).
    pub sample_period: f64,
    /// Samples between a measurement and its delivery (`latency`).
    pub latency: u32,
    /// Probability that a sample is lost (`dropout_rate`).
    pub dropout_rate: f64,
    /// Probability that a channel's noise is an outlier (`outlier_rate`).
    pub outlier_rate: f64,
    /// An outlier's deviation in multiples of `sigma` (`outlier_scale`).
    pub outlier_scale: f64,
    /// The seed of every draw (`noise_seed`, as the trackers').
    pub seed: i32,
}

impl Default for SensorSettings {
    /// A perfect sensor: every kind measured, no noise, no bias, 10 ms samples, no latency,
    /// no dropouts.
    fn default() -> Self {
        Self {
            sigma: PerKind([0.0; 4]),
            bias: PerKind([0.0; 4]),
            measured: PerKind([true; 4]),
            sample_period: 0.01,
            latency: 0,
            dropout_rate: 0.0,
            outlier_rate: 0.0,
            outlier_scale: 10.0,
            seed: 0,
        }
    }
}

impl SensorSettings {
    /// The noise levels: `level` times 1 cm, 0.01 rad, 0.05 m/s and 0.05 rad/s.
    pub fn noise_level(level: f64) -> Self {
        Self {
            sigma: PerKind([0.01 * level, 0.01 * level, 0.05 * level, 0.05 * level]),
            ..Self::default()
        }
    }

    /// Checks every parameter; the error names the first one out of range.
    pub fn validate(&self) -> Result<(), SensorError> {
        for kind in Kind::ALL {
            for (prefix, value) in [
                ("sigma", self.sigma.get(kind)),
                ("bias", self.bias.get(kind)),
            ] {
                if !(value.is_finite() && value >= 0.0) {
                    return Err(SensorError::Negative {
                        name: format!("{prefix}_{}", kind.word()),
                        value,
                    });
                }
            }
        }
        if !(self.sample_period.is_finite() && self.sample_period > 0.0) {
            return Err(SensorError::SamplePeriod(self.sample_period));
        }
        if self.latency > MAX_LATENCY {
            return Err(SensorError::Latency(self.latency.into()));
        }
        for (name, value) in [
            ("dropout_rate", self.dropout_rate),
            ("outlier_rate", self.outlier_rate),
        ] {
            if !(0.0..1.0).contains(&value) {
                return Err(SensorError::Probability { name, value });
            }
        }
        if !(self.outlier_scale.is_finite() && self.outlier_scale >= 1.0) {
            return Err(SensorError::OutlierScale(self.outlier_scale));
        }
        Ok(())
    }

    /// The variance of a measurement of `kind` as the sensor's model states it (the
    /// estimator's measurement noise; outliers are what its gate is for).
    pub fn variance(&self, kind: Kind) -> f64 {
        self.sigma.get(kind).powi(2)
    }
}

/// What the sensor delivers at one sample.
#[derive(Clone, Debug, PartialEq)]
pub struct Reading {
    /// One value per channel (0 for a kind not measured).
    pub values: Vec<f64>,
    /// False before the first measurement arrives and for a lost sample (the values are
    /// then the last ones delivered).
    pub valid: bool,
}

impl Reading {
    fn empty(channels: usize) -> Self {
        Self {
            values: vec![0.0; channels],
            valid: false,
        }
    }
}

/// The sensor's memory between samples: everything a reset clears and an FMU state keeps.
#[derive(Clone, Debug, PartialEq)]
pub struct SensorState {
    /// The number of the next sample to take.
    pub sample: u64,
    /// The bias of each channel at that sample.
    pub bias: Vec<f64>,
    /// Measurements taken and not yet delivered (at most `latency`), oldest first.
    pub pending: VecDeque<Reading>,
    /// The last reading delivered.
    pub output: Reading,
}

/// One sensor suite over `channels`.
#[derive(Clone, Debug, PartialEq)]
pub struct Sensor {
    pub settings: SensorSettings,
    pub channels: &'static [Channel],
    pub state: SensorState,
}

impl Sensor {
    /// A sensor at its first sample; the settings must be valid ([`SensorSettings::validate`]).
    pub fn new(settings: SensorSettings, channels: &'static [Channel]) -> Self {
        Self {
            settings,
            channels,
            state: Self::start(channels.len()),
        }
    }

    fn start(channels: usize) -> SensorState {
        SensorState {
            sample: 0,
            bias: vec![0.0; channels],
            pending: VecDeque::new(),
            output: Reading::empty(channels),
        }
    }

    /// Back to the first sample (a reset).
    pub fn restart(&mut self) {
        self.state = Self::start(self.channels.len());
    }

    /// The measurement of sample `k` of the true values `truth` with the biases `bias` (a
    /// pure function of the settings, `k`, the truth and the bias), and whether it is lost.
    pub fn measurement(&self, k: u64, truth: &[f64], bias: &[f64]) -> Reading {
        let s = &self.settings;
        let values = self
            .channels
            .iter()
            .enumerate()
            .map(|(c, ch)| {
                if !s.measured.get(ch.kind) {
                    return 0.0;
                }
                let sigma = s.sigma.get(ch.kind);
                let c = c as u32;
                let white = if sigma == 0.0 {
                    0.0
                } else {
                    let outlier = s.outlier_rate > 0.0
                        && uniform(s.seed, k, channel(stream::OUTLIER, c)) <= s.outlier_rate;
                    let scale = if outlier { s.outlier_scale } else { 1.0 };
                    let n = if outlier {
                        standard_normal(s.seed, k, channel(stream::OUTLIER_SIZE, c))
                    } else {
                        standard_normal(s.seed, k, channel(stream::WHITE, c))
                    };
                    scale * sigma * n
                };
                // Added only when non-zero, so a perfect sensor reads the truth to the bit.
                let mut z = truth[c as usize];
                if bias[c as usize] != 0.0 {
                    z += bias[c as usize];
                }
                if white != 0.0 {
                    z += white;
                }
                z
            })
            .collect();
        let lost = s.dropout_rate > 0.0
            && uniform(s.seed, k, channel(stream::DROPOUT, 0)) <= s.dropout_rate;
        Reading {
            values,
            valid: !lost,
        }
    }

    /// The bias increment of channel `c` from sample `k` to `k + 1`.
    fn bias_step(&self, k: u64, c: usize) -> f64 {
        let density = self.settings.bias.get(self.channels[c].kind);
        if density == 0.0 {
            return 0.0;
        }
        density
            * self.settings.sample_period.sqrt()
            * standard_normal(self.settings.seed, k, channel(stream::BIAS, c as u32))
    }

    /// Takes the sample of the true values `truth` (one per channel) and returns what is
    /// delivered at it.
    pub fn take(&mut self, truth: &[f64]) -> &Reading {
        let k = self.state.sample;
        let measured = self.measurement(k, truth, &self.state.bias);
        for c in 0..self.channels.len() {
            let step = self.bias_step(k, c);
            if step != 0.0 {
                self.state.bias[c] += step;
            }
        }
        self.state.pending.push_back(measured);
        if self.state.pending.len() > self.settings.latency as usize {
            if let Some(delivered) = self.state.pending.pop_front() {
                if delivered.valid {
                    self.state.output = delivered;
                } else {
                    self.state.output.valid = false;
                }
            }
        }
        self.state.sample = k + 1;
        &self.state.output
    }
}
