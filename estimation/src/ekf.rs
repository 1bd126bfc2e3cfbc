//! The extended Kalman filter over a [`ProcessModel`]: the dynamic state in its current mode,
//! augmented with the external forces, the tracked point's mass error and one bias per
//! sensor channel.
//!
//! - **Prediction** over one sample with the inputs held: classic RK4 in substeps of at most
//!   [`FilterSettings::max_substep`] of the model's equations with the forces and the mass
//!   error held, the mode switched at the first substep end where its indicator is at or
//!   below zero (the jump by the model's switch map); the transition's Jacobian by forward
//!   dual numbers through the very same substeps and switches (one pass per dynamic state,
//!   force and the mass error), so it is exact for the discrete map the mean follows. The
//!   forces are first-order Gauss-Markov processes (stationary deviation
//!   [`FilterSettings::force_sigma`], time constant [`FilterSettings::force_time_constant`]),
//!   the mass error a constant, the biases random walks of the sensor's densities; white
//!   accelerations of densities [`FilterSettings::process_acceleration`] and
//!   [`FilterSettings::process_angular`] drive the model's rate states (`Q = q^2 dt`).
//! - **Update** with a valid reading: the channels of the measured kinds, each with the
//!   sensor's variance `sigma^2` (at least [`MIN_VARIANCE`]), linearized at the prediction and
//!   processed one at a time, which equals the batch update for the sensor's independent
//!   channels; a channel whose normalized innovation exceeds [`FilterSettings::gate`]
//!   standard deviations is an outlier and skipped, unless it was skipped
//!   [`FilterSettings::gate_recovery`] samples in a row (then the filter, not the sensor, is
//!   off, and the channel is taken). The normalized innovation squared of the channels
//!   taken (NIS) is reported with their number. The covariance is updated in Joseph's form,
//!   and a channel whose update would leave it indefinite (round-off, never a consistent
//!   reading) is not taken.
//!
//! What must hold (tests): on a linear model the filter is the textbook linear Kalman
//! filter to round-off; on the nonlinear plant with the sensor's noise its estimation
//! errors are consistent with its covariance (NEES and NIS in their chi-square bands over
//! seeded runs); a gated outlier leaves the estimate as the prediction.

use nalgebra::{Const, DMatrix, DVector, U1};
use num_dual::{Dual64, DualSVec64};
use quadload_physics::hybrid::Mode;
use thiserror::Error;

use crate::channels::{Kind, PerKind};
use crate::model::ProcessModel;
use crate::sensor::{Reading, SensorError, SensorSettings};

/// The directions of the dual vectors of the prediction's Jacobian: at least the load
/// vehicle's 15 (10 link coordinates, 4 forces, the mass error).
const WIDE: usize = 16;
type Wide = DualSVec64<WIDE>;

/// The smallest measurement variance the filter assumes: a noiseless channel is taken as one
/// of a micrometre's (microradian's) deviation, far below any sensor's and far above the
/// round-off of covariances of order one, so every innovation's variance stays positive.
pub const MIN_VARIANCE: f64 = 1e-12;

/// A filter parameter out of its range.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum FilterError {
    #[error(transparent)]
    Sensor(#[from] SensorError),
    #[error("{name} = {value}: expected {expected}")]
    Parameter {
        name: &'static str,
        value: f64,
        expected: &'static str,
    },
}

/// The filter's parameters, named as the estimator FMUs' variables.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilterSettings {
    /// The sensor's model: its deviations, bias densities, measured kinds, sample period and
    /// latency, as the sensor's parameters of the same names.
    pub sensor: SensorSettings,
    /// White translational acceleration on the rate states (m/s^2 per square-root hertz).
    pub process_acceleration: f64,
    /// White angular acceleration on the angular rates (rad/s^2 per square-root hertz).
    pub process_angular: f64,
    /// Each external force's stationary deviation (N).
    pub force_sigma: f64,
    /// The forces' correlation time (s).
    pub force_time_constant: f64,
    /// The mass error's prior deviation (kg).
    pub mass_error_sigma: f64,
    /// The innovation gate (standard deviations per channel; 0: no gate).
    pub gate: f64,
    /// Samples in a row a channel may be gated before it is taken anyway.
    pub gate_recovery: u32,
    /// The longest RK4 substep of the prediction (s).
    pub max_substep: f64,
    /// The prior deviation per kind of a state before its first measurement.
    pub prior_sigma: PerKind<f64>,
}

impl Default for FilterSettings {
    /// The model is the plant's (the physics core's equations), so the white accelerations
    /// are small, for what a model leaves out; what moves the vehicle unmodelled is the
    /// external forces, gusts of tenths of a newton over fractions of a second (0.1 N
    /// stationary, 1 s correlation: a 0.3 N gust of 0.5 s on the load is followed, the flight
    /// without one barely disturbed); a tenth of the load vehicle's payload as the mass error's
    /// prior; outliers beyond 5 standard deviations gated.
    fn default() -> Self {
        Self {
            sensor: SensorSettings::default(),
            process_acceleration: 0.01,
            process_angular: 0.01,
            force_sigma: 0.1,
            force_time_constant: 1.0,
            mass_error_sigma: 0.01,
            gate: 5.0,
            gate_recovery: 5,
            max_substep: 0.005,
            prior_sigma: PerKind([1.0, 0.5, 1.0, 2.0]),
        }
    }
}

impl FilterSettings {
    /// Checks every parameter; the error names the first one out of range.
    pub fn validate(&self) -> Result<(), FilterError> {
        self.sensor.validate()?;
        let non_negative = "a finite number >= 0";
        let positive = "a finite number > 0";
        let checks = [
            ("process_acceleration", self.process_acceleration, false),
            ("process_angular", self.process_angular, false),
            ("force_sigma", self.force_sigma, false),
            ("force_time_constant", self.force_time_constant, true),
            ("mass_error_sigma", self.mass_error_sigma, false),
            ("gate", self.gate, false),
            ("max_substep", self.max_substep, true),
        ];
        for (name, value, strictly) in checks {
            let ok = value.is_finite() && if strictly { value > 0.0 } else { value >= 0.0 };
            if !ok {
                return Err(FilterError::Parameter {
                    name,
                    value,
                    expected: if strictly { positive } else { non_negative },
                });
            }
        }
        for kind in Kind::ALL {
            let value = self.prior_sigma.get(kind);
            if !(value.is_finite() && value > 0.0) {
                return Err(FilterError::Parameter {
                    name: "prior_sigma",
                    value,
                    expected: positive,
                });
            }
        }
        Ok(())
    }

    fn process_density(&self, kind: Kind) -> f64 {
        match kind {
            Kind::Rate | Kind::Angle => self.process_angular,
            Kind::Position | Kind::Velocity => self.process_acceleration,
        }
    }
}

/// Where each part of the filter's state sits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    pub dynamic: usize,
    pub forces: usize,
    pub channels: usize,
}

impl Layout {
    pub fn of<M: ProcessModel>(model: &M) -> Self {
        Self {
            dynamic: model.states().len(),
            forces: model.forces().len(),
            channels: model.channels().len(),
        }
    }

    pub fn force(&self, i: usize) -> usize {
        self.dynamic + i
    }

    pub fn mass_error(&self) -> usize {
        self.dynamic + self.forces
    }

    pub fn bias(&self, c: usize) -> usize {
        self.dynamic + self.forces + 1 + c
    }

    /// The state's length.
    pub fn len(&self) -> usize {
        self.dynamic + self.forces + 1 + self.channels
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The parameters of the dynamics: the dynamic state, the forces and the mass error.
    fn propagated(&self) -> usize {
        self.dynamic + self.forces + 1
    }
}

/// What one update did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Update {
    /// The normalized innovation squared of the channels taken.
    pub nis: f64,
    /// The channels taken (the NIS's degrees of freedom).
    pub taken: u32,
    /// The channels gated as outliers.
    pub gated: u32,
}

/// The filter.
#[derive(Clone, Debug, PartialEq)]
pub struct Ekf<M: ProcessModel> {
    pub model: M,
    pub settings: FilterSettings,
    pub layout: Layout,
    pub mode: Mode,
    /// The estimate ([`Layout`]'s order).
    pub x: DVector<f64>,
    /// Its covariance.
    pub p: DMatrix<f64>,
    /// Samples in a row each channel was gated.
    pub gated_in_a_row: Vec<u32>,
}

/// At each substep's end, the mode the model switched from there, if it did.
type Plan = Vec<Option<Mode>>;

impl<M: ProcessModel> Ekf<M> {
    /// The prior before any measurement, around the model's guess from `reading` (its
    /// channels of measured kinds): each dynamic state with its kind's prior deviation (a
    /// state fixed in the starting mode with none), forces and biases at zero with their
    /// stationary and initial deviations, the mass error at zero with its prior. Follow
    /// with [`Ekf::update`] of the same reading.
    pub fn prior(model: M, settings: FilterSettings, reading: &Reading) -> Self {
        let layout = Layout::of(&model);
        let usable = usable_channels(&model, &settings.sensor);
        let guess = model.guess(&reading.values, &usable);
        let mut x = DVector::zeros(layout.len());
        x.rows_mut(0, layout.dynamic)
            .copy_from_slice(&guess[..layout.dynamic]);
        let mut p = DMatrix::zeros(layout.len(), layout.len());
        for i in 0..layout.dynamic {
            if let Some(kind) = model.state_kind(i) {
                p[(i, i)] = settings.prior_sigma.get(kind).powi(2);
            }
        }
        for i in 0..layout.forces {
            p[(layout.force(i), layout.force(i))] = settings.force_sigma.powi(2);
        }
        let m = layout.mass_error();
        p[(m, m)] = settings.mass_error_sigma.powi(2);
        Self {
            model,
            settings,
            layout,
            mode: Mode::Taut,
            x,
            p,
            gated_in_a_row: vec![0; layout.channels],
        }
    }

    /// The dynamic state.
    pub fn dynamic(&self) -> &[f64] {
        &self.x.as_slice()[..self.layout.dynamic]
    }

    /// The forces' estimate.
    pub fn forces(&self) -> &[f64] {
        &self.x.as_slice()[self.layout.dynamic..self.layout.mass_error()]
    }

    pub fn mass_error(&self) -> f64 {
        self.x[self.layout.mass_error()]
    }

    /// One RK4 substep of the model in `mode`, over any number type.
    fn rk4<D: num_dual::DualNum<Primitive = f64> + Copy>(
        &self,
        mode: Mode,
        s: &[D],
        (u, forces, mass_error): (&[f64], &[D], D),
        h: f64,
    ) -> Vec<D> {
        let n = s.len();
        let zero = D::from(0.0);
        let mut k = [vec![zero; n], vec![zero; n], vec![zero; n], vec![zero; n]];
        let mut stage = s.to_vec();
        for i in 0..4 {
            let (done, rest) = k.split_at_mut(i);
            if i > 0 {
                let c = if i == 3 { h } else { 0.5 * h };
                for j in 0..n {
                    stage[j] = s[j] + done[i - 1][j] * c;
                }
            }
            self.model
                .derivative(mode, &stage, u, forces, mass_error, &mut rest[0]);
        }
        (0..n)
            .map(|j| s[j] + (k[0][j] + (k[1][j] + k[2][j]) * 2.0 + k[3][j]) * (h / 6.0))
            .collect()
    }

    /// The substeps of one sample (one per entry of `plan`) from `s` in `mode` over any number
    /// type, switching where `plan` says; with `decide`, the `f64` values decide where (the mode's indicator at or
    /// below zero at a substep's end) and the decisions are written into `plan`, for the dual
    /// passes to take the same branches.
    fn propagate<D: num_dual::DualNum<Primitive = f64> + Copy>(
        &self,
        mut mode: Mode,
        s: &[D],
        (u, forces, mass_error): (&[f64], &[D], D),
        h: f64,
        plan: &mut Plan,
        decide: bool,
    ) -> (Vec<D>, Mode) {
        let f64_forces: Vec<f64> = forces.iter().map(|f| f.re()).collect();
        let mut s = s.to_vec();
        for switch in plan.iter_mut() {
            s = self.rk4(mode, &s, (u, forces, mass_error), h);
            if decide {
                let values: Vec<f64> = s.iter().map(|v| v.re()).collect();
                *switch =
                    (self.model.indicator(mode, &values, u, &f64_forces) <= 0.0).then_some(mode);
            }
            if switch.is_some() {
                let mut jumped = s.clone();
                mode = self.model.switch(mode, &s, u, &f64_forces, &mut jumped);
                s = jumped;
            }
        }
        (s, mode)
    }

    /// Predicts over one sample of `dt` seconds with the inputs `u` held.
    pub fn predict(&mut self, u: &[f64], dt: f64) {
        let l = self.layout;
        let substeps = (dt / self.settings.max_substep).ceil().max(1.0) as usize;
        let h = dt / substeps as f64;
        let s0 = self
            .x
            .rows(0, l.dynamic)
            .iter()
            .copied()
            .collect::<Vec<_>>();
        let f0 = self.forces().to_vec();
        let m0 = self.mass_error();
        // The mean and the Jacobian of the dynamics: one pass of dual vectors (all directions
        // at once, the trigonometry evaluated once; their real parts are the f64 pass's to the
        // bit), deciding where to switch; or, for a model with more parameters than a dual
        // vector holds, the f64 pass deciding and one dual pass per parameter after it, the
        // switches at the same substeps.
        let n = l.len();
        let mut phi = DMatrix::<f64>::identity(n, n);
        let mut plan: Plan = vec![None; substeps];
        let (s1, mode1) = if l.propagated() <= WIDE {
            let seed = |j: usize, v: f64| Wide::from_re(v).derivative(j);
            let s: Vec<Wide> = s0.iter().enumerate().map(|(i, v)| seed(i, *v)).collect();
            let f: Vec<Wide> = f0
                .iter()
                .enumerate()
                .map(|(i, v)| seed(l.force(i), *v))
                .collect();
            let m = seed(l.mass_error(), m0);
            let (end, mode) = self.propagate(self.mode, &s, (u, &f, m), h, &mut plan, true);
            for (i, d) in end.iter().enumerate() {
                let eps = d.eps.unwrap_generic(Const::<WIDE>, U1);
                for j in 0..l.propagated() {
                    phi[(i, j)] = eps[j];
                }
            }
            (end.iter().map(|d| d.re).collect::<Vec<f64>>(), mode)
        } else {
            let mean = self.propagate(self.mode, &s0, (u, &f0, m0), h, &mut plan, true);
            for j in 0..l.propagated() {
                let seed = |i: usize, v: f64| Dual64::new(v, if i == j { 1.0 } else { 0.0 });
                let s: Vec<Dual64> = s0.iter().enumerate().map(|(i, v)| seed(i, *v)).collect();
                let f: Vec<Dual64> = f0
                    .iter()
                    .enumerate()
                    .map(|(i, v)| seed(l.force(i), *v))
                    .collect();
                let m = seed(l.mass_error(), m0);
                let (column, _) = self.propagate(self.mode, &s, (u, &f, m), h, &mut plan, false);
                for (i, d) in column.iter().enumerate() {
                    phi[(i, j)] = d.eps;
                }
            }
            mean
        };
        let decay = (-dt / self.settings.force_time_constant).exp();
        for i in 0..l.forces {
            let k = l.force(i);
            phi[(k, k)] = decay;
        }
        // The mean.
        self.x.rows_mut(0, l.dynamic).copy_from_slice(&s1);
        for (i, f) in f0.iter().enumerate() {
            self.x[l.force(i)] = decay * f;
        }
        self.mode = mode1;
        // The covariance.
        let mut q = DMatrix::<f64>::zeros(n, n);
        for &(i, kind) in self.model.driven(mode1) {
            q[(i, i)] = self.settings.process_density(kind).powi(2) * dt;
        }
        for i in 0..l.forces {
            let k = l.force(i);
            q[(k, k)] = self.settings.force_sigma.powi(2) * (1.0 - decay * decay);
        }
        let sensor = &self.settings.sensor;
        for (c, channel) in self.model.channels().iter().enumerate() {
            if sensor.measured.get(channel.kind) {
                let k = l.bias(c);
                q[(k, k)] = sensor.bias.get(channel.kind).powi(2) * dt;
            }
        }
        // Phi P Phi' + Q by blocks: Phi is the identity but for the dynamic rows (dense over
        // the propagated parameters) and the forces' decay, a fifth of the full products'
        // work for the load vehicle.
        let (nd, np) = (l.dynamic, l.propagated());
        let block = phi.view((0, 0), (nd, np)).into_owned();
        let mut left = self.p.clone();
        left.rows_mut(0, nd)
            .copy_from(&(&block * self.p.rows(0, np)));
        for i in 0..l.forces {
            left.row_mut(l.force(i)).scale_mut(decay);
        }
        let mut p = left.clone();
        p.columns_mut(0, nd)
            .copy_from(&(left.columns(0, np) * block.transpose()));
        for i in 0..l.forces {
            p.column_mut(l.force(i)).scale_mut(decay);
        }
        self.p = symmetric(p + q);
    }

    /// The channels' predicted values (true value plus bias) at the estimate and their
    /// Jacobian by the filter's state.
    pub fn measurement(&self) -> (DVector<f64>, DMatrix<f64>) {
        let l = self.layout;
        let s = self.dynamic();
        let mut h0 = vec![0.0; l.channels];
        self.model.measure(s, &mut h0);
        let mut jac = DMatrix::<f64>::zeros(l.channels, l.len());
        let mut out = vec![Dual64::from(0.0); l.channels];
        for j in 0..l.dynamic {
            let seeded: Vec<Dual64> = s
                .iter()
                .enumerate()
                .map(|(i, v)| Dual64::new(*v, if i == j { 1.0 } else { 0.0 }))
                .collect();
            self.model.measure(&seeded, &mut out);
            for (c, d) in out.iter().enumerate() {
                jac[(c, j)] = d.eps;
            }
        }
        for c in 0..l.channels {
            h0[c] += self.x[l.bias(c)];
            jac[(c, l.bias(c))] = 1.0;
        }
        (DVector::from_vec(h0), jac)
    }

    /// Updates with `reading` (nothing for an invalid one).
    pub fn update(&mut self, reading: &Reading) -> Update {
        let mut report = Update::default();
        if !reading.valid {
            return report;
        }
        let usable = usable_channels(&self.model, &self.settings.sensor);
        let (h0, jac) = self.measurement();
        let prior = self.x.clone();
        for (c, channel) in self.model.channels().iter().enumerate() {
            if !usable[c] {
                continue;
            }
            let row = jac.row(c);
            let predicted = h0[c] + (row * (&self.x - &prior))[0];
            let innovation = reading.values[c] - predicted;
            let r = self
                .settings
                .sensor
                .variance(channel.kind)
                .max(MIN_VARIANCE);
            let ph = &self.p * row.transpose();
            let s = (row * &ph)[0] + r;
            let normalized = innovation * innovation / s;
            let gate = self.settings.gate;
            if gate > 0.0
                && normalized > gate * gate
                && self.gated_in_a_row[c] < self.settings.gate_recovery
            {
                self.gated_in_a_row[c] += 1;
                report.gated += 1;
                continue;
            }
            if !(s > 0.0 && normalized.is_finite()) {
                // A covariance that lost its definiteness to round-off: the channel is not
                // taken rather than the estimate corrupted.
                report.gated += 1;
                continue;
            }
            let gain = &ph / s;
            // Joseph's form, (I - k h) P (I - k h)' + r k k', evaluated as rank-one
            // corrections in place: it keeps the covariance positive semi-definite where the
            // short form P - k h P loses it to cancellation (a near-perfect sensor, readings
            // the model cannot reconcile). P is symmetric, so h P is (P h')'.
            let mut p = self.p.clone();
            p.ger(-1.0, &gain, &ph, 1.0);
            let ph_after = &p * row.transpose();
            p.ger(-1.0, &ph_after, &gain, 1.0);
            p.ger(r, &gain, &gain, 1.0);
            if p.diagonal().iter().any(|v| !(v.is_finite() && *v >= 0.0)) {
                report.gated += 1;
                continue;
            }
            self.gated_in_a_row[c] = 0;
            self.x += &gain * innovation;
            self.p = p;
            report.nis += normalized;
            report.taken += 1;
        }
        self.p = symmetric(std::mem::take(&mut self.p));
        report
    }

    /// Whether every number of the estimate and its covariance is finite and no variance
    /// negative: what a filter that has not diverged keeps.
    pub fn is_sound(&self) -> bool {
        self.x.iter().all(|v| v.is_finite())
            && self.p.iter().all(|v| v.is_finite())
            && self.p.diagonal().iter().all(|v| *v >= 0.0)
    }

    /// The variances of the filter's state (the covariance's diagonal).
    pub fn variances(&self) -> Vec<f64> {
        self.p.diagonal().iter().copied().collect()
    }
}

/// Which channels a reading's values may be used for: those of the measured kinds.
pub fn usable_channels<M: ProcessModel>(model: &M, sensor: &SensorSettings) -> Vec<bool> {
    model
        .channels()
        .iter()
        .map(|c| sensor.measured.get(c.kind))
        .collect()
}

fn symmetric(p: DMatrix<f64>) -> DMatrix<f64> {
    (&p + p.transpose()) * 0.5
}
