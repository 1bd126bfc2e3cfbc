//! A tracker's FMU state: its fields listed once, for writing and reading, and restoring.
//!
//! What must hold:
//!
//! - the layout: the [`Configuration`] (the vehicle's parameters in its order, the law's
//!   settings, the noise, `lqr_mode`, `N`, the tables' names and the resource folder), the
//!   measurement, what the samples so far left (time, command, held outputs, the sample index,
//!   the force estimate before and after the current sample, the LQR guard's fallback flag
//!   and episode count), and the MPC's warm start (the
//!   rows its next QP starts from: empty for the LQR);
//! - a restored tracker continues bit for bit as the one that saved the state: everything a
//!   sample leaves for the next is in the state (the MPC's Clarabel solver, rebuilt, gives
//!   the same iterates: `crate::law::QpSolver`);
//! - restoring costs what the state's size implies when the instance's own schedule was built
//!   from the state's configuration (a host rolling back, or one restoring into instances set
//!   up alike): the schedule is a function of the configuration and of the tables it names,
//!   so the instance keeps it; any other configuration is checked and built again as
//!   initialization builds it (reading the tables then);
//! - every field read is checked as `fmi2Set*` and initialization would check it, and sizes
//!   before anything is allocated: a state never restores what the calls could not have made.

use std::sync::Arc;

use quadload_control::mpc::Mpc;
use quadload_control::offset_free::LoadForceObserver;
use quadload_control::schedule::{Saturation, MAX_HORIZON};
use quadload_fmi_export::{Logger, ModelError, Reader, StateError, StateFields, StateWriter};

use crate::law::Law;
use crate::tracker::{Configuration, TrackerModel};
use crate::vehicle::TrackerVehicle;

impl<V: TrackerVehicle<NX, NU>, const NX: usize, const NU: usize> Configuration<V, NX, NU> {
    /// The configuration's fields, the FMU state's first.
    fn fields(&mut self, fields: &mut impl StateFields) -> Result<(), StateError> {
        let settings = &mut self.settings;
        for &which in V::PARAMETERS {
            if let Some(value) = settings.params.parameter_mut(which) {
                fields.f64(value)?;
            }
        }
        for value in [&mut settings.dt, &mut settings.f_min, &mut settings.f_max] {
            fields.f64(value)?;
        }
        fields.f64s(&mut settings.r)?;
        fields.f64(&mut self.phi_q_max)?;
        fields.f64(&mut settings.observer_forgetting)?;
        fields.f64(&mut settings.obstacle_margin)?;
        fields.f64(&mut settings.obstacle_penalty)?;
        fields.bool(&mut settings.obstacle_constraints)?;
        fields.f64s(&mut settings.q)?;
        let mut keep_moment = settings.saturation == Saturation::KeepMoment;
        fields.bool(&mut keep_moment)?;
        settings.saturation = if keep_moment {
            Saturation::KeepMoment
        } else {
            Saturation::PerRotor
        };
        fields.bool(&mut settings.offset_free)?;
        fields.bool(&mut self.use_estimated_forces)?;
        fields.f64s(&mut self.noise.sigma)?;
        fields.i32(&mut self.noise.seed)?;
        fields.i32(&mut self.lqr_mode)?;
        fields.i32(&mut self.horizon)?;
        fields.string(&mut self.reference)?;
        fields.string(&mut self.corridor)?;
        let mut resource_dir = self
            .resource_dir
            .as_ref()
            .map(|d| d.display().to_string())
            .unwrap_or_default();
        fields.string(&mut resource_dir)?;
        self.resource_dir = (!resource_dir.is_empty()).then(|| resource_dir.into());
        Ok(())
    }

    /// The configuration as the FMU state writes it: two configurations with the same bytes
    /// build the same schedule from the same tables.
    pub(crate) fn state_bytes(&self) -> Arc<[u8]> {
        let mut out = Vec::new();
        // Writing never fails; the copy only lends its fields to the one field list.
        let _ = self.clone().fields(&mut StateWriter::new(&mut out));
        out.into()
    }
}

/// What an FMU state keeps of a tracker beyond its fields: whether it was initialized, and
/// its MPC's fallback count and warm start.
#[derive(Default)]
struct Solver {
    initialized: bool,
    fallbacks: u32,
    warm_start: Vec<usize>,
}

/// The rows a warm start may name: at most every row of the largest QP (the rotor bounds,
/// the pitch bounds and, per predicted step, the obstacle rows and the slack's own).
fn rows_of_the_largest_qp(nu: usize, horizon: usize) -> usize {
    (2 * nu + 2 + quadload_control::obstacles::ROWS_PER_STEP + 1) * horizon
}

impl<L: Law<NX, NU>, const NX: usize, const NU: usize> TrackerModel<L, NX, NU> {
    /// The FMU state's layout, listed once for writing and reading.
    fn state_fields(
        &mut self,
        solver: &mut Solver,
        fields: &mut impl StateFields,
    ) -> Result<(), StateError> {
        self.config.fields(fields)?;
        fields.f64s(self.x.as_mut_slice())?;
        fields.f64s(&mut self.estimated)?;
        fields.f64(&mut self.time)?;
        fields.f64(&mut self.start_time)?;
        fields.f64s(self.command.as_mut_slice())?;
        let [y_ref, z_ref] = &mut self.reference_position;
        for value in [
            &mut self.error,
            y_ref,
            z_ref,
            &mut self.qp_seconds,
            &mut self.obstacle_slack,
        ] {
            fields.f64(value)?;
        }
        fields.i32(&mut self.qp_iterations)?;
        fields.i32(&mut self.qp_path)?;
        fields.u32(&mut solver.fallbacks)?;
        fields.bool(&mut solver.initialized)?;
        // u32::MAX: no sample yet.
        let mut last_sample = self.last_sample.map_or(u32::MAX, |j| j as u32);
        fields.u32(&mut last_sample)?;
        self.last_sample = (last_sample != u32::MAX).then_some(last_sample as usize);
        fields.bool(&mut self.warned_multi_sample)?;
        fields.bool(&mut self.fresh_inputs)?;
        fields.f64s(self.computed_with.as_mut_slice())?;
        fields.f64s(&mut self.computed_with_estimated)?;
        // The LQR guard's fallback flying and its episodes (the guard is rebuilt).
        fields.bool(&mut self.guard_state.0)?;
        fields.u32(&mut self.guard_state.1)?;
        for observer in [&mut self.observer, &mut self.observer_before] {
            let mut values = observer.to_array();
            fields.f64s(&mut values)?;
            *observer = LoadForceObserver::from_array(&values).ok_or_else(|| {
                StateError::Invalid(
                    "serialized controller state: the force estimate is not finite".into(),
                )
            })?;
        }
        let mut count = solver.warm_start.len() as u32;
        fields.u32(&mut count)?;
        let most = rows_of_the_largest_qp(NU, MAX_HORIZON);
        if count as usize > most {
            return Err(StateError::Invalid(format!(
                "serialized controller state: a warm start of {count} QP rows (at most {most})"
            )));
        }
        solver.warm_start.resize(count as usize, 0);
        for row in &mut solver.warm_start {
            let mut value = *row as u32;
            fields.u32(&mut value)?;
            *row = value as usize;
        }
        Ok(())
    }

    pub(crate) fn write_state(&self, out: &mut Vec<u8>) {
        let mut solver = Solver {
            initialized: self.schedule.is_some(),
            fallbacks: self.fallbacks() as u32,
            warm_start: self
                .qp_solver
                .as_ref()
                .map(|s| s.mpc.warm_start().to_vec())
                .unwrap_or_default(),
        };
        // Writing never fails; the copy only lends its fields to the one field list.
        let _ = self
            .clone()
            .state_fields(&mut solver, &mut StateWriter::new(out));
    }

    /// Restores what [`TrackerModel::write_state`] wrote; `self` is the instance's model,
    /// whose schedule is kept if the state's configuration is the one it was built from.
    pub(crate) fn read_state(&mut self, bytes: &[u8]) -> Result<(), ModelError> {
        let mut reader = Reader::new(bytes);
        let mut m = Self::with_start_values(None);
        let mut solver = Solver::default();
        m.state_fields(&mut solver, &mut reader)?;
        if !reader.is_empty() {
            return Err(StateError::TrailingBytes("controller").into());
        }
        // Checked here for both laws: the LQR keeps an unused horizon that no setter reaches.
        let horizon = m.config.horizon;
        if !(1..=MAX_HORIZON as i32).contains(&horizon) {
            return Err(ModelError::Invalid(format!(
                "serialized controller state: N = {horizon}: expected a horizon of 1 to {MAX_HORIZON} samples"
            )));
        }
        if !(m.time.is_finite() && m.start_time.is_finite()) {
            return Err(ModelError::Invalid(format!(
                "serialized controller state: time {} and start time {} must be finite",
                m.time, m.start_time
            )));
        }
        if solver.initialized {
            m.config.configure::<L>()?;
            let built_from = m.config.state_bytes();
            let schedule = match &self.schedule {
                Some(schedule) if *self.built_from == *built_from => schedule.clone(),
                _ => Arc::new(m.config.build_schedule(&Logger::silent())?),
            };
            m.schedule = Some(schedule);
            m.built_from = built_from;
            m.qp_solver = L::solver(&m.config.settings);
            m.build_guard()?;
        }
        match &mut m.qp_solver {
            Some(qp) => {
                check_warm_start(&qp.mpc, &solver.warm_start)?;
                qp.mpc.fallbacks = u64::from(solver.fallbacks);
                qp.mpc.set_warm_start(&solver.warm_start);
            }
            None if !solver.warm_start.is_empty() => {
                return Err(ModelError::Invalid(
                    "serialized controller state: a QP warm start, but no QP is solved".into(),
                ))
            }
            None => {}
        }
        *self = m;
        Ok(())
    }
}

/// A warm start restores only rows the MPC's QP has, each once (as its working sets are).
fn check_warm_start<const NX: usize, const NU: usize>(
    mpc: &Mpc<NX, NU>,
    rows: &[usize],
) -> Result<(), ModelError> {
    let most = rows_of_the_largest_qp(NU, mpc.horizon());
    if let Some(row) = rows.iter().find(|&&row| row >= most) {
        return Err(ModelError::Invalid(format!(
            "serialized controller state: the QP warm start names row {row}; the QP has at most {most} rows"
        )));
    }
    let mut sorted = rows.to_vec();
    sorted.sort_unstable();
    if let Some(pair) = sorted.windows(2).find(|pair| pair[0] == pair[1]) {
        return Err(ModelError::Invalid(format!(
            "serialized controller state: the QP warm start names row {} twice",
            pair[0]
        )));
    }
    Ok(())
}
