//! The sensor FMU model, for any sensor description: the true values as inputs, the readings
//! and the validity flag as outputs, sampled every `sample_period` and held.
//!
//! What must hold: a sample's reading is computed from the inputs present at its instant,
//! when the host first reads an output there after setting inputs, or at the latest when it
//! steps from it; inputs set again at the same instant compute it again from the state
//! before it (so the reading is a function of the sample's inputs, not of how often they
//! were set); a step of several periods takes each of its samples with the inputs held; the
//! FMU state holds every parameter and the sensor's whole memory, so a restored state (and
//! a reset followed by the same calls) continues bit for bit.

use std::marker::PhantomData;

use quadload_estimation::sensor::{SensorState, MAX_LATENCY};
use quadload_estimation::{Sensor, SensorSettings};
use quadload_fmi_export::{
    Environment, FieldListed, Logger, Model, ModelError, StateError, StateFields, StepError,
};
use quadload_model_description::{ModelInfo, ValueType};

use crate::clock::Clock;
use crate::fields;
use crate::roles::{not_settable, SensorBoolean, SensorDescription, SensorInteger, SensorReal};

/// What initialization makes and an FMU state carries beyond the parameters.
#[derive(Clone, Debug, PartialEq)]
struct Running {
    sensor: Sensor,
    time: f64,
    /// The last sample computed, and the sensor's memory before it.
    last: Option<(u64, SensorState)>,
    /// The true values the last sample was computed from.
    computed_with: Vec<f64>,
}

/// One sensor instance.
#[derive(Clone, Debug)]
pub struct SensorModel<D: SensorDescription> {
    description: PhantomData<D>,
    settings: SensorSettings,
    /// `latency` and `noise_seed` as set (checked at initialization).
    latency: i32,
    start_time: f64,
    truth: Vec<f64>,
    /// Inputs set since the last step (a new measurement at this instant).
    fresh_inputs: bool,
    running: Option<Running>,
}

impl<D: SensorDescription> SensorModel<D> {
    pub fn with_start_values() -> Self {
        let settings = D::start();
        let start = D::info();
        let truth = D::channels()
            .iter()
            .map(|c| match start.variable_by_name(c.name).map(|v| &v.start) {
                Some(quadload_model_description::Start::Real(x)) => *x,
                _ => 0.0,
            })
            .collect();
        Self {
            description: PhantomData,
            latency: settings.latency as i32,
            settings,
            start_time: 0.0,
            truth,
            fresh_inputs: false,
            running: None,
        }
    }

    fn clock(&self) -> Clock {
        Clock {
            t0: self.start_time,
            period: self.settings.sample_period,
        }
    }

    /// Computes the sample at the current time if it is a sample instant and its reading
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
            Some((last, _)) if *last == k && r.computed_with == self.truth => return,
            Some((last, before)) if *last == k => r.sensor.state = before.clone(),
            _ => {}
        }
        r.last = Some((k, r.sensor.state.clone()));
        // Samples are taken in order; one missed (never, under the step rules) is taken
        // with the inputs present.
        while r.sensor.state.sample < k {
            r.sensor.take(&self.truth);
        }
        r.sensor.take(&self.truth);
        r.computed_with.clone_from(&self.truth);
    }

    fn output(&mut self) -> Option<&quadload_estimation::Reading> {
        self.sample_if_due(true);
        self.running.as_ref().map(|r| &r.sensor.state.output)
    }

    fn check_settings(&self) -> Result<(), ModelError> {
        if !(0..=MAX_LATENCY as i32).contains(&self.latency) {
            return Err(ModelError::Invalid(format!(
                "latency = {}: expected 0 to {MAX_LATENCY} samples",
                self.latency
            )));
        }
        let mut s = self.settings;
        s.latency = self.latency as u32;
        s.validate().map_err(|e| ModelError::Invalid(e.to_string()))
    }
}

impl<D: SensorDescription> Model for SensorModel<D> {
    fn info() -> &'static ModelInfo {
        D::info()
    }

    fn instantiate(_env: &Environment, _log: &Logger) -> Result<Self, ModelError> {
        Ok(Self::with_start_values())
    }

    fn get_real(&mut self, vr: u32) -> Result<f64, ModelError> {
        Ok(match D::real(vr)? {
            SensorReal::Truth(c) => self.truth[c],
            SensorReal::Reading(c) => self.output().map_or(0.0, |r| r.values[c]),
            SensorReal::Parameter(p) => *p.of(&mut self.settings),
            SensorReal::DropoutRate => self.settings.dropout_rate,
            SensorReal::OutlierRate => self.settings.outlier_rate,
            SensorReal::OutlierScale => self.settings.outlier_scale,
        })
    }

    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), ModelError> {
        match D::real(vr)? {
            SensorReal::Truth(c) => {
                self.truth[c] = value;
                self.fresh_inputs = true;
            }
            SensorReal::Reading(_) => return Err(not_settable(ValueType::Real, vr)),
            SensorReal::Parameter(p) => *p.of(&mut self.settings) = value,
            SensorReal::DropoutRate => self.settings.dropout_rate = value,
            SensorReal::OutlierRate => self.settings.outlier_rate = value,
            SensorReal::OutlierScale => self.settings.outlier_scale = value,
        }
        Ok(())
    }

    fn get_integer(&mut self, vr: u32) -> Result<i32, ModelError> {
        Ok(match D::integer(vr)? {
            SensorInteger::Latency => self.latency,
            SensorInteger::Seed => self.settings.seed,
        })
    }

    fn set_integer(&mut self, vr: u32, value: i32) -> Result<(), ModelError> {
        match D::integer(vr)? {
            SensorInteger::Latency => self.latency = value,
            SensorInteger::Seed => self.settings.seed = value,
        }
        Ok(())
    }

    fn get_boolean(&mut self, vr: u32) -> Result<bool, ModelError> {
        Ok(match D::boolean(vr)? {
            SensorBoolean::Valid => self.output().is_some_and(|r| r.valid),
            SensorBoolean::Measure(kind) => self.settings.measured.get(kind),
        })
    }

    fn set_boolean(&mut self, vr: u32, value: bool) -> Result<(), ModelError> {
        match D::boolean(vr)? {
            SensorBoolean::Valid => return Err(not_settable(ValueType::Boolean, vr)),
            SensorBoolean::Measure(kind) => *self.settings.measured.get_mut(kind) = value,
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
        self.check_settings()?;
        self.settings.latency = self.latency as u32;
        let channels = D::channels();
        self.running = Some(Running {
            sensor: Sensor::new(self.settings, channels),
            time: self.start_time,
            last: None,
            computed_with: vec![0.0; channels.len()],
        });
        log.event(&format!(
            "{} channels sampled every {} s from t = {}, latency {} samples, seed {}",
            channels.len(),
            self.settings.sample_period,
            self.start_time,
            self.settings.latency,
            self.settings.seed
        ));
        self.sample_if_due(false);
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, log: &Logger) -> Result<(), StepError> {
        let clock = self.clock();
        let inside = clock.samples_inside(t, h).map_err(StepError::Error)?;
        let Some(r) = &mut self.running else {
            return Err(StepError::Error("the sensor is not initialized".into()));
        };
        r.time = t;
        self.sample_if_due(false);
        let r = self.running.as_mut().expect("initialized");
        for _ in 0..inside {
            r.sensor.take(&self.truth);
        }
        if inside > 0 {
            // The samples inside the step are final: none is computed again.
            r.last = None;
        }
        if log.events_enabled() && !r.sensor.state.output.valid && r.sensor.state.sample > 0 {
            log.event(&format!("t = {t}: no reading (lost sample or latency)"));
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

impl<D: SensorDescription> FieldListed for SensorModel<D> {
    const NOUN: &'static str = "sensor";

    fn fresh() -> Self {
        Self::with_start_values()
    }

    /// The FMU state's layout, listed once for writing and reading: the parameters, the
    /// start time and inputs, then what runs.
    fn state_fields(&mut self, fields: &mut impl StateFields) -> Result<(), StateError> {
        fields::sensor_settings(&mut self.settings, fields)?;
        fields.i32(&mut self.latency)?;
        fields.f64(&mut self.start_time)?;
        fields.f64s(&mut self.truth)?;
        fields.bool(&mut self.fresh_inputs)?;
        let mut running = self.running.is_some();
        fields.bool(&mut running)?;
        if !running {
            self.running = None;
            return Ok(());
        }
        let channels = D::channels();
        let r = self.running.get_or_insert_with(|| Running {
            sensor: Sensor::new(self.settings, channels),
            time: 0.0,
            last: None,
            computed_with: vec![0.0; channels.len()],
        });
        r.sensor.settings = self.settings;
        fields.f64(&mut r.time)?;
        fields::sensor_state(
            &mut r.sensor.state,
            channels.len(),
            self.settings.latency,
            fields,
        )?;
        let mut has_last = r.last.is_some();
        fields.bool(&mut has_last)?;
        if has_last {
            let (k, before) = r
                .last
                .get_or_insert_with(|| (0, Sensor::new(self.settings, channels).state));
            fields::sample_number(k, fields)?;
            fields::sensor_state(before, channels.len(), self.settings.latency, fields)?;
        } else {
            r.last = None;
        }
        fields.f64s(&mut r.computed_with)?;
        Ok(())
    }

    fn check_restored(&self) -> Result<(), ModelError> {
        // A restored sensor must be one that initialization would have accepted.
        self.check_settings()
            .map_err(|e| ModelError::Invalid(format!("serialized sensor state: {e}")))?;
        if let Some(r) = &self.running {
            if self.settings.latency as i32 != self.latency || !r.time.is_finite() {
                return Err(ModelError::Invalid(
                    "serialized sensor state: the latency or the time does not hold".into(),
                ));
            }
        }
        fields::all_finite(&self.truth, "the true values")
    }
}
