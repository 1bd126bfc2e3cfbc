//! The FMU-state fields of the estimation crate's types, listed once for writing and
//! reading ([`StateFields`]); sizes that depend on what is read (the delay line, the command
//! history) are read as counts checked against what the parameters allow before anything is
//! allocated, and every number is checked as initialization would have made it.

use std::collections::VecDeque;

use nalgebra::{DMatrix, DVector};
use quadload_estimation::channels::{Kind, PerKind};
use quadload_estimation::ekf::{Ekf, Layout};
use quadload_estimation::estimator::Estimate;
use quadload_estimation::sensor::{Reading, SensorState, MAX_LATENCY};
use quadload_estimation::{Estimator, FilterSettings, ProcessModel, SensorSettings, Update};
use quadload_fmi_export::{ModelError, StateError, StateFields};
use quadload_physics::hybrid::Mode;

fn invalid(what: &str) -> StateError {
    StateError::Invalid(format!("serialized state: {what}"))
}

/// A count read from a state, at most `max`.
fn count(
    value: &mut usize,
    max: usize,
    what: &str,
    f: &mut impl StateFields,
) -> Result<(), StateError> {
    let mut n = u32::try_from(*value).unwrap_or(u32::MAX);
    f.u32(&mut n)?;
    if n as usize > max {
        return Err(invalid(&format!("{n} {what}: at most {max}")));
    }
    *value = n as usize;
    Ok(())
}

/// A sample number (below 2^53, exact in an `f64`).
pub fn sample_number(k: &mut u64, f: &mut impl StateFields) -> Result<(), StateError> {
    let mut x = *k as f64;
    f.f64(&mut x)?;
    if !(x >= 0.0 && x.fract() == 0.0 && x < 9.0e15) {
        return Err(invalid(&format!("sample number {x}")));
    }
    *k = x as u64;
    Ok(())
}

fn per_kind_f64(v: &mut PerKind<f64>, f: &mut impl StateFields) -> Result<(), StateError> {
    f.f64s(&mut v.0)
}

fn per_kind_bool(v: &mut PerKind<bool>, f: &mut impl StateFields) -> Result<(), StateError> {
    for kind in Kind::ALL {
        f.bool(v.get_mut(kind))?;
    }
    Ok(())
}

/// The sensor's parameters (the latency as the `u32` initialization made of it).
pub fn sensor_settings(s: &mut SensorSettings, f: &mut impl StateFields) -> Result<(), StateError> {
    per_kind_f64(&mut s.sigma, f)?;
    per_kind_f64(&mut s.bias, f)?;
    per_kind_bool(&mut s.measured, f)?;
    f.f64(&mut s.sample_period)?;
    f.u32(&mut s.latency)?;
    f.f64(&mut s.dropout_rate)?;
    f.f64(&mut s.outlier_rate)?;
    f.f64(&mut s.outlier_scale)?;
    f.i32(&mut s.seed)
}

/// The filter's parameters.
pub fn filter_settings(s: &mut FilterSettings, f: &mut impl StateFields) -> Result<(), StateError> {
    sensor_settings(&mut s.sensor, f)?;
    for v in [
        &mut s.process_acceleration,
        &mut s.process_angular,
        &mut s.force_sigma,
        &mut s.force_time_constant,
        &mut s.mass_error_sigma,
        &mut s.gate,
        &mut s.max_substep,
    ] {
        f.f64(v)?;
    }
    f.u32(&mut s.gate_recovery)?;
    per_kind_f64(&mut s.prior_sigma, f)
}

fn reading(r: &mut Reading, channels: usize, f: &mut impl StateFields) -> Result<(), StateError> {
    r.values.resize(channels, 0.0);
    f.f64s(&mut r.values)?;
    f.bool(&mut r.valid)
}

/// A sensor's memory: the next sample, the biases, the delay line, the last reading.
pub fn sensor_state(
    s: &mut SensorState,
    channels: usize,
    latency: u32,
    f: &mut impl StateFields,
) -> Result<(), StateError> {
    sample_number(&mut s.sample, f)?;
    s.bias.resize(channels, 0.0);
    f.f64s(&mut s.bias)?;
    let mut pending = s.pending.len();
    let most = latency.min(MAX_LATENCY) as usize;
    count(&mut pending, most, "readings in the delay line", f)?;
    s.pending.resize(
        pending,
        Reading {
            values: vec![0.0; channels],
            valid: false,
        },
    );
    for r in s.pending.iter_mut() {
        reading(r, channels, f)?;
    }
    reading(&mut s.output, channels, f)
}

fn mode(m: &mut Mode, f: &mut impl StateFields) -> Result<(), StateError> {
    let mut byte = match m {
        Mode::Taut => 0u8,
        Mode::Slack => 1,
    };
    f.u8(&mut byte)?;
    *m = match byte {
        0 => Mode::Taut,
        1 => Mode::Slack,
        b => return Err(invalid(&format!("cable mode {b}"))),
    };
    Ok(())
}

fn update(u: &mut Update, f: &mut impl StateFields) -> Result<(), StateError> {
    f.f64(&mut u.nis)?;
    f.u32(&mut u.taken)?;
    f.u32(&mut u.gated)
}

fn vector(v: &mut Vec<f64>, n: usize, f: &mut impl StateFields) -> Result<(), StateError> {
    v.resize(n, 0.0);
    f.f64s(v)
}

fn estimate(e: &mut Estimate, layout: &Layout, f: &mut impl StateFields) -> Result<(), StateError> {
    f.bool(&mut e.initialized)?;
    vector(&mut e.state, layout.dynamic, f)?;
    mode(&mut e.mode, f)?;
    vector(&mut e.forces, layout.forces, f)?;
    f.f64(&mut e.mass_error)?;
    vector(&mut e.variances, layout.len(), f)?;
    update(&mut e.update, f)
}

fn filter<M: ProcessModel>(e: &mut Ekf<M>, f: &mut impl StateFields) -> Result<(), StateError> {
    let n = e.layout.len();
    mode(&mut e.mode, f)?;
    let mut x: Vec<f64> = e.x.iter().copied().collect();
    vector(&mut x, n, f)?;
    e.x = DVector::from_vec(x);
    let mut p: Vec<f64> = e.p.iter().copied().collect();
    vector(&mut p, n * n, f)?;
    e.p = DMatrix::from_vec(n, n, p);
    e.gated_in_a_row.resize(e.layout.channels, 0);
    for g in e.gated_in_a_row.iter_mut() {
        f.u32(g)?;
    }
    Ok(())
}

/// An estimator's memory beyond its settings and model (which the caller lists): the
/// filter, the sample number, the commands of the delay, the last estimate.
pub fn estimator<M: ProcessModel>(
    e: &mut Estimator<M>,
    f: &mut impl StateFields,
) -> Result<(), StateError> {
    let layout = Layout::of(&e.model);
    let mut started = e.filter.is_some();
    f.bool(&mut started)?;
    if started {
        let blank = quadload_estimation::Reading {
            values: vec![0.0; layout.channels],
            valid: false,
        };
        let ekf = e
            .filter
            .get_or_insert_with(|| Ekf::prior(e.model.clone(), e.settings, &blank));
        ekf.model = e.model.clone();
        ekf.settings = e.settings;
        filter(ekf, f)?;
    } else {
        e.filter = None;
    }
    sample_number(&mut e.sample, f)?;
    let mut commands = e.commands.len();
    let most = e.settings.sensor.latency.min(MAX_LATENCY) as usize + 1;
    count(&mut commands, most, "commands in the history", f)?;
    let inputs = e.model.inputs();
    let mut history: Vec<Vec<f64>> = e.commands.iter().cloned().collect();
    history.resize(commands, vec![0.0; inputs]);
    for c in history.iter_mut() {
        vector(c, inputs, f)?;
    }
    e.commands = VecDeque::from(history);
    f.u32(&mut e.restarts)?;
    estimate(&mut e.output, &layout, f)
}

/// The numbers an estimator's restored memory must have: finite, variances and the
/// covariance's diagonal not negative.
pub fn check_estimator<M: ProcessModel>(e: &Estimator<M>) -> Result<(), ModelError> {
    let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    let o = &e.output;
    let mut ok = finite(&o.state)
        && finite(&o.forces)
        && o.mass_error.is_finite()
        && finite(&o.variances)
        && o.variances.iter().all(|v| *v >= 0.0)
        && o.update.nis.is_finite()
        && o.update.nis >= 0.0
        && e.commands.iter().all(|c| finite(c));
    if let Some(ekf) = &e.filter {
        ok &= finite(ekf.x.as_slice())
            && finite(ekf.p.as_slice())
            && ekf.p.diagonal().iter().all(|v| *v >= 0.0);
    }
    if ok {
        Ok(())
    } else {
        Err(ModelError::Invalid(
            "serialized estimator state: a number of the estimate is not finite, or a variance negative".into(),
        ))
    }
}

/// Refuses non-finite values (of a restored state).
pub fn all_finite(values: &[f64], what: &str) -> Result<(), ModelError> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(ModelError::Invalid(format!(
            "serialized state: {what} must be finite"
        )))
    }
}
