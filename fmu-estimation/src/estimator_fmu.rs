//! The estimator FMU model, for any estimator description: the sensor's readings and
//! validity flag and the rotor thrusts as inputs, the estimate, the forces, the mass error,
//! the covariance's diagonal and the NIS as outputs, sampled every `sample_period`.
//!
//! Timing: at the sample instant `t_k` the thrusts present are those the plant was given
//! over the last period (`[t_{k-1}, t_k]`: the tracker's outputs before it computes its next
//! command, so a Gauss-Seidel host steps the sensor, the estimator, then the tracker, then
//! the plant); the estimate at `t_k` is computed from them and the reading present, when
//! the host first reads an output there after setting inputs or at the latest when it
//! steps from it, and inputs set again at the same instant compute it again from the state
//! before the sample. A step of several periods predicts over the samples inside it
//! without readings (the thrusts held).
//!
//! What must hold: the estimator's noise model is the sensor's parameters of the same
//! names; the FMU state holds every parameter and the estimator's whole memory (its filter,
//! the commands of the delay, the last estimate), so a restored state continues bit for
//! bit; bad parameters are refused at initialization naming the parameter.

use std::marker::PhantomData;

use quadload_estimation::channels::Kind;
use quadload_estimation::ekf::Layout;
use quadload_estimation::sensor::MAX_LATENCY;
use quadload_estimation::{Estimator, FilterSettings, ProcessModel, Reading};
use quadload_fmi_export::{
    Environment, FieldListed, Logger, Model, ModelError, StateError, StateFields, StepError,
};
use quadload_model_description::{ModelInfo, ValueType};
use quadload_physics::hybrid::Mode;

use crate::clock::Clock;
use crate::fields;
use crate::roles::{
    not_settable, unknown, EstimatorBoolean, EstimatorDescription, EstimatorInteger, EstimatorReal,
    ModelledVehicle,
};

/// The inputs of one sample.
#[derive(Clone, Debug, PartialEq)]
struct Inputs {
    reading: Reading,
    commands: Vec<f64>,
}

/// What initialization makes and an FMU state carries beyond the parameters.
#[derive(Clone, Debug, PartialEq)]
struct Running<V: ProcessModel> {
    estimator: Estimator<V>,
    time: f64,
    /// The last sample computed, and the estimator as it was before it.
    last: Option<(u64, Estimator<V>)>,
    computed_with: Inputs,
}

/// One estimator instance.
#[derive(Clone, Debug)]
pub struct EstimatorModel<D: EstimatorDescription> {
    description: PhantomData<D>,
    settings: FilterSettings,
    vehicle: D::Vehicle,
    /// `latency` and `gate_recovery` as set (checked at initialization).
    latency: i32,
    gate_recovery: i32,
    start_time: f64,
    inputs: Inputs,
    fresh_inputs: bool,
    running: Option<Running<D::Vehicle>>,
}

impl<D: EstimatorDescription> EstimatorModel<D> {
    pub fn with_start_values() -> Self {
        let (settings, vehicle) = D::start();
        let channels = vehicle.channels().len();
        let inputs = vehicle.inputs();
        Self {
            description: PhantomData,
            latency: settings.sensor.latency as i32,
            gate_recovery: settings.gate_recovery as i32,
            settings,
            vehicle,
            start_time: 0.0,
            inputs: Inputs {
                reading: Reading {
                    values: vec![0.0; channels],
                    valid: true,
                },
                commands: vec![0.0; inputs],
            },
            fresh_inputs: false,
            running: None,
        }
    }

    fn clock(&self) -> Clock {
        Clock {
            t0: self.start_time,
            period: self.settings.sensor.sample_period,
        }
    }

    /// One sample of the estimator with the commands applied since the last one.
    fn take(estimator: &mut Estimator<D::Vehicle>, inputs: &Inputs) {
        if estimator.sample > 0 {
            estimator.applied(&inputs.commands);
        }
        estimator.sample(&inputs.reading);
    }

    /// Computes the sample at the current time if it is a sample instant and its estimate
    /// was not yet computed from the inputs present (a read computes only after inputs were
    /// set at this instant).
    fn sample_if_due(&mut self, from_read: bool) {
        let clock = self.clock();
        let fresh = self.fresh_inputs;
        let Some(r) = &mut self.running else {
            return;
        };
        if !clock.at_sample(r.time) || (from_read && !fresh) {
            return;
        }
        let k = clock.index(r.time);
        match &r.last {
            Some((last, _)) if *last == k && r.computed_with == self.inputs => return,
            Some((last, before)) if *last == k => r.estimator = before.clone(),
            _ => {}
        }
        r.last = Some((k, r.estimator.clone()));
        // Samples are taken in order; one missed (never, under the step rules) is predicted
        // over without a reading.
        let mut blind = self.inputs.clone();
        blind.reading.valid = false;
        while r.estimator.sample < k {
            Self::take(&mut r.estimator, &blind);
        }
        Self::take(&mut r.estimator, &self.inputs);
        r.computed_with = self.inputs.clone();
    }

    fn output(&mut self) -> Option<&quadload_estimation::Estimate> {
        self.sample_if_due(true);
        self.running.as_ref().map(|r| &r.estimator.output)
    }

    /// The parameters as initialization checks them.
    fn checked(&self) -> Result<FilterSettings, ModelError> {
        let mut s = self.settings;
        if !(0..=MAX_LATENCY as i32).contains(&self.latency) {
            return Err(ModelError::Invalid(format!(
                "latency = {}: expected 0 to {MAX_LATENCY} samples",
                self.latency
            )));
        }
        let recovery = u32::try_from(self.gate_recovery).map_err(|_| {
            ModelError::Invalid(format!(
                "gate_recovery = {}: expected a number of samples >= 0",
                self.gate_recovery
            ))
        })?;
        s.sensor.latency = self.latency as u32;
        s.gate_recovery = recovery;
        s.validate()
            .map_err(|e| ModelError::Invalid(e.to_string()))?;
        self.vehicle
            .check()
            .map_err(|e| ModelError::Invalid(e.to_string()))?;
        Ok(s)
    }
}

/// The blank estimate of a vehicle (only if the default settings were invalid, which they
/// are not: a test holds them valid).
fn unreachable_output<V: ProcessModel>(vehicle: &V) -> quadload_estimation::Estimate {
    let n = Layout::of(vehicle).len();
    quadload_estimation::Estimate {
        initialized: false,
        state: vec![0.0; vehicle.states().len()],
        mode: Mode::Taut,
        forces: vec![0.0; vehicle.forces().len()],
        mass_error: 0.0,
        variances: vec![0.0; n],
        update: Default::default(),
    }
}

fn inputs(i: &mut Inputs, f: &mut impl StateFields) -> Result<(), StateError> {
    f.f64s(&mut i.reading.values)?;
    f.bool(&mut i.reading.valid)?;
    f.f64s(&mut i.commands)
}

impl<D: EstimatorDescription> Model for EstimatorModel<D> {
    fn info() -> &'static ModelInfo {
        D::info()
    }

    fn instantiate(_env: &Environment, _log: &Logger) -> Result<Self, ModelError> {
        Ok(Self::with_start_values())
    }

    fn get_real(&mut self, vr: u32) -> Result<f64, ModelError> {
        let role = D::real(vr)?;
        let layout = Layout::of(&self.vehicle);
        let estimate = |m: &mut Self, pick: &dyn Fn(&quadload_estimation::Estimate) -> f64| {
            m.output().map_or(0.0, pick)
        };
        Ok(match role {
            EstimatorReal::Reading(c) => self.inputs.reading.values[c],
            EstimatorReal::Command(i) => self.inputs.commands[i],
            EstimatorReal::Estimate(i) => estimate(self, &|e| e.state[i]),
            EstimatorReal::Force(i) => estimate(self, &|e| e.forces[i]),
            EstimatorReal::MassError => estimate(self, &|e| e.mass_error),
            EstimatorReal::StateVariance(i) => estimate(self, &|e| e.variances[i]),
            EstimatorReal::ForceVariance(i) => estimate(self, &|e| e.variances[layout.force(i)]),
            EstimatorReal::MassErrorVariance => {
                estimate(self, &|e| e.variances[layout.mass_error()])
            }
            EstimatorReal::Nis => estimate(self, &|e| e.update.nis),
            EstimatorReal::Sensor(p) => *p.of(&mut self.settings.sensor),
            EstimatorReal::Filter(p) => *p.of(&mut self.settings),
            EstimatorReal::Model(p) => *self
                .vehicle
                .parameter(p)
                .ok_or_else(|| unknown(ValueType::Real, vr))?,
        })
    }

    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), ModelError> {
        match D::real(vr)? {
            EstimatorReal::Reading(c) => {
                self.inputs.reading.values[c] = value;
                self.fresh_inputs = true;
            }
            EstimatorReal::Command(i) => {
                self.inputs.commands[i] = value;
                self.fresh_inputs = true;
            }
            EstimatorReal::Sensor(p) => *p.of(&mut self.settings.sensor) = value,
            EstimatorReal::Filter(p) => *p.of(&mut self.settings) = value,
            EstimatorReal::Model(p) => {
                *self
                    .vehicle
                    .parameter(p)
                    .ok_or_else(|| unknown(ValueType::Real, vr))? = value
            }
            EstimatorReal::Estimate(_)
            | EstimatorReal::Force(_)
            | EstimatorReal::MassError
            | EstimatorReal::StateVariance(_)
            | EstimatorReal::ForceVariance(_)
            | EstimatorReal::MassErrorVariance
            | EstimatorReal::Nis => return Err(not_settable(ValueType::Real, vr)),
        }
        Ok(())
    }

    fn get_integer(&mut self, vr: u32) -> Result<i32, ModelError> {
        Ok(match D::integer(vr)? {
            EstimatorInteger::Latency => self.latency,
            EstimatorInteger::GateRecovery => self.gate_recovery,
            EstimatorInteger::NisChannels => self.output().map_or(0, |e| e.update.taken as i32),
            EstimatorInteger::GatedChannels => self.output().map_or(0, |e| e.update.gated as i32),
        })
    }

    fn set_integer(&mut self, vr: u32, value: i32) -> Result<(), ModelError> {
        match D::integer(vr)? {
            EstimatorInteger::Latency => self.latency = value,
            EstimatorInteger::GateRecovery => self.gate_recovery = value,
            EstimatorInteger::NisChannels | EstimatorInteger::GatedChannels => {
                return Err(not_settable(ValueType::Integer, vr))
            }
        }
        Ok(())
    }

    fn get_boolean(&mut self, vr: u32) -> Result<bool, ModelError> {
        Ok(match D::boolean(vr)? {
            EstimatorBoolean::Valid => self.inputs.reading.valid,
            EstimatorBoolean::Measure(kind) => self.settings.sensor.measured.get(kind),
            EstimatorBoolean::Initialized => self.output().is_some_and(|e| e.initialized),
            EstimatorBoolean::CableSlack => self.output().is_some_and(|e| e.mode == Mode::Slack),
            EstimatorBoolean::RigidRod => self
                .vehicle
                .rigid_rod()
                .ok_or_else(|| unknown(ValueType::Boolean, vr))?,
        })
    }

    fn set_boolean(&mut self, vr: u32, value: bool) -> Result<(), ModelError> {
        match D::boolean(vr)? {
            EstimatorBoolean::Valid => {
                self.inputs.reading.valid = value;
                self.fresh_inputs = true;
            }
            EstimatorBoolean::Measure(kind) => *self.settings.sensor.measured.get_mut(kind) = value,
            EstimatorBoolean::RigidRod => self.vehicle.set_rigid_rod(value),
            EstimatorBoolean::Initialized | EstimatorBoolean::CableSlack => {
                return Err(not_settable(ValueType::Boolean, vr))
            }
        }
        Ok(())
    }

    fn setup_experiment(
        &mut self,
        _tolerance: Option<f64>,
        start_time: f64,
    ) -> Result<(), ModelError> {
        self.start_time = start_time;
        Ok(())
    }

    fn exit_initialization(&mut self, log: &Logger) -> Result<(), ModelError> {
        self.settings = self.checked()?;
        let estimator = Estimator::new(self.vehicle.clone(), self.settings)
            .map_err(|e| ModelError::Invalid(e.to_string()))?;
        let s = &self.settings.sensor;
        log.event(&format!(
            "sampled every {} s from t = {}; sensor deviations {} m, {} rad, {} m/s, {} rad/s; latency {} samples; {} filter states",
            s.sample_period,
            self.start_time,
            s.sigma.get(Kind::Position),
            s.sigma.get(Kind::Angle),
            s.sigma.get(Kind::Velocity),
            s.sigma.get(Kind::Rate),
            s.latency,
            Layout::of(&self.vehicle).len()
        ));
        self.running = Some(Running {
            estimator,
            time: self.start_time,
            last: None,
            computed_with: self.inputs.clone(),
        });
        self.sample_if_due(false);
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, log: &Logger) -> Result<(), StepError> {
        let inside = self
            .clock()
            .samples_inside(t, h)
            .map_err(StepError::Error)?;
        let Some(r) = &mut self.running else {
            return Err(StepError::Error("the estimator is not initialized".into()));
        };
        r.time = t;
        let (mode_before, restarts_before) = (r.estimator.output.mode, r.estimator.restarts);
        self.sample_if_due(false);
        let r = self.running.as_mut().expect("initialized");
        if inside > 0 {
            let mut blind = self.inputs.clone();
            blind.reading.valid = false;
            for _ in 0..inside {
                Self::take(&mut r.estimator, &blind);
            }
            r.last = None;
        }
        if r.estimator.restarts > restarts_before {
            log.warning(&format!(
                "t = {t}: the filter diverged (readings its model cannot reconcile) and starts again from the next valid reading"
            ));
        }
        let e = &r.estimator.output;
        if log.events_enabled() {
            if e.mode != mode_before {
                log.event(&format!("t = {t}: the estimate's cable is {:?}", e.mode));
            }
            if e.update.gated > 0 {
                log.event(&format!(
                    "t = {t}: {} channels gated as outliers",
                    e.update.gated
                ));
            }
        }
        r.time = t + h;
        self.fresh_inputs = false;
        Ok(())
    }

    fn serialize(&self, out: &mut Vec<u8>) {
        self.write_state(out);
    }

    fn deserialize(&mut self, bytes: &[u8]) -> Result<(), ModelError> {
        self.read_state(bytes)
    }
}

impl<D: EstimatorDescription> FieldListed for EstimatorModel<D> {
    const NOUN: &'static str = "estimator";

    fn fresh() -> Self {
        Self::with_start_values()
    }

    /// The FMU state's layout, listed once for writing and reading: the parameters, the
    /// start time and inputs, then what runs.
    fn state_fields(&mut self, f: &mut impl StateFields) -> Result<(), StateError> {
        fields::filter_settings(&mut self.settings, f)?;
        for &which in <D::Vehicle as ModelledVehicle>::PARAMETERS {
            if let Some(value) = self.vehicle.parameter(which) {
                f.f64(value)?;
            }
        }
        if let Some(mut rod) = self.vehicle.rigid_rod() {
            f.bool(&mut rod)?;
            self.vehicle.set_rigid_rod(rod);
        }
        f.i32(&mut self.latency)?;
        f.i32(&mut self.gate_recovery)?;
        f.f64(&mut self.start_time)?;
        inputs(&mut self.inputs, f)?;
        f.bool(&mut self.fresh_inputs)?;
        let mut running = self.running.is_some();
        f.bool(&mut running)?;
        if !running {
            self.running = None;
            return Ok(());
        }
        let (vehicle, settings) = (self.vehicle.clone(), self.settings);
        let fresh = || Estimator {
            model: vehicle.clone(),
            settings,
            filter: None,
            sample: 0,
            commands: Default::default(),
            restarts: 0,
            output: Estimator::new(vehicle.clone(), FilterSettings::default())
                .map(|e| e.output)
                .unwrap_or_else(|_| unreachable_output(&vehicle)),
        };
        let inputs_now = self.inputs.clone();
        let r = self.running.get_or_insert_with(|| Running {
            estimator: fresh(),
            time: 0.0,
            last: None,
            computed_with: inputs_now,
        });
        r.estimator.model = self.vehicle.clone();
        r.estimator.settings = self.settings;
        f.f64(&mut r.time)?;
        fields::estimator(&mut r.estimator, f)?;
        let mut has_last = r.last.is_some();
        f.bool(&mut has_last)?;
        if has_last {
            let (k, before) = r.last.get_or_insert_with(|| (0, fresh()));
            before.model = self.vehicle.clone();
            before.settings = self.settings;
            fields::sample_number(k, f)?;
            fields::estimator(before, f)?;
        } else {
            r.last = None;
        }
        inputs(&mut r.computed_with, f)
    }

    fn check_restored(&self) -> Result<(), ModelError> {
        fields::all_finite(&self.inputs.reading.values, "the readings")?;
        fields::all_finite(&self.inputs.commands, "the thrusts")?;
        if let Some(r) = &self.running {
            // A restored running estimator must be one that initialization would have made.
            let checked = self
                .checked()
                .map_err(|e| ModelError::Invalid(format!("serialized estimator state: {e}")))?;
            if checked != self.settings || !r.time.is_finite() {
                return Err(ModelError::Invalid(
                    "serialized estimator state: the parameters or the time do not hold".into(),
                ));
            }
            fields::check_estimator(&r.estimator)?;
            if let Some((_, before)) = &r.last {
                fields::check_estimator(before)?;
            }
        }
        Ok(())
    }
}
