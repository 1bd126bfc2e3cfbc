//! The tracker model shared by every tracker FMU: parameters, the measured state, sampling
//! and holding of commands, the reference table, and the FMU state; for any vehicle (the
//! law names it: [`Law::Vehicle`], with `NX` states and `NU` inputs).
//!
//! What must hold: every variable is reached through the law's roles ([`Law`]), never by a
//! value reference of any description, and nothing here names a vehicle's states or
//! parameters (the vehicle's parameters come from [`crate::TrackerVehicle`]); what the host
//! sets before initialization is one [`Configuration`], from which initialization builds the
//! schedule; the FMU state's fields are listed once (`crate::fmu_state`), for writing and
//! reading.
//!
//! At each sample the controller takes the measured state with its noise
//! ([`crate::noise`]: a function of the seed, the sample index and the state) and both the
//! observer and the control law see that; the `tracking_error` output is of the state as
//! given (the true one: sweeps read it as a metric), and a new measurement is recognized by
//! the state as given too, and by the estimator's force inputs. The disturbance a law
//! predicts with is its own observer's estimate plus, with `use_estimated_forces`, those
//! inputs; at 0 (unwired) they add nothing, to the bit.

use std::marker::PhantomData;
use std::path::PathBuf;
use std::sync::Arc;

use nalgebra::{SVector, Vector2};
use quadload_control::guard::{Guard, Reach};
use quadload_control::offset_free::{Disturbance, LoadForceObserver};
use quadload_control::schedule::{LqrMode, Saturation, Schedule, TrackerSettings};
use quadload_fmi_export::uri::file_uri_to_path;
use quadload_fmi_export::{Environment, Logger, Model, ModelError, StepError};
use quadload_model_description::{ModelInfo, ValueType};
use quadload_reference::corridor::Corridor;
use quadload_reference::Reference;

use crate::law::{BooleanRole, IntegerRole, Law, QpSolver, RealRole, StringRole};
use crate::noise::MeasurementNoise;
use crate::vehicle::TrackerVehicle;
use quadload_physics::vehicle::NamedParameters;
use quadload_physics::Vehicle;

fn not_settable(value_type: ValueType, value_reference: u32) -> ModelError {
    ModelError::NotSettable {
        value_type,
        value_reference,
    }
}

/// A role the law maps but the vehicle lacks (a law and vehicle that disagree; never for
/// the shipped ones, whose test covers every variable).
fn unknown(value_type: ValueType, value_reference: u32) -> ModelError {
    ModelError::UnknownVariable(quadload_model_description::UnknownValueReference {
        value_type,
        value_reference,
    })
}

/// The file a String parameter names: a `file:` URI or a path.
fn file_parameter(value: &str) -> Result<PathBuf, ModelError> {
    if value.starts_with("file:") {
        Ok(file_uri_to_path(value)?)
    } else {
        Ok(PathBuf::from(value))
    }
}

/// What the host sets before initialization, and all that initialization builds the
/// schedule from: the law's settings, the parameters the law puts into them, the tables'
/// names and the FMU's resource folder, and the measurement noise.
#[derive(Clone, Debug)]
pub(crate) struct Configuration<V, const NX: usize, const NU: usize> {
    pub settings: TrackerSettings<V, NX, NU>,
    pub lqr_mode: i32,
    pub horizon: i32,
    pub phi_q_max: f64,
    pub reference: String,
    /// The corridor table parameter (MPC only; empty: see `corridor_path`).
    pub corridor: String,
    pub resource_dir: Option<PathBuf>,
    pub noise: MeasurementNoise,
    /// Whether the estimator's force inputs are the disturbance the law predicts with.
    pub use_estimated_forces: bool,
}

/// One controller instance.
#[derive(Clone)]
pub struct TrackerModel<L: Law<NX, NU>, const NX: usize = 8, const NU: usize = 2> {
    law: PhantomData<L>,
    pub(crate) config: Configuration<L::Vehicle, NX, NU>,
    pub(crate) x: SVector<f64, NX>,
    /// The estimator's inputs: the force on the tracked point (`y`, `z`) and its mass error.
    pub(crate) estimated: [f64; 3],
    pub(crate) schedule: Option<Arc<Schedule<L::Vehicle, NX, NU>>>,
    /// The configuration the schedule was built from, as the FMU state writes it (empty
    /// before initialization): a restored state with the same one keeps the schedule.
    pub(crate) built_from: Arc<[u8]>,
    pub(crate) qp_solver: Option<QpSolver<NX, NU>>,
    pub(crate) time: f64,
    pub(crate) start_time: f64,
    pub(crate) command: SVector<f64, NU>,
    pub(crate) last_sample: Option<usize>,
    pub(crate) error: f64,
    pub(crate) reference_position: [f64; 2],
    pub(crate) qp_seconds: f64,
    pub(crate) qp_iterations: i32,
    /// `QpPath as i32` of the last sample (-1 before the first).
    pub(crate) qp_path: i32,
    pub(crate) obstacle_slack: f64,
    pub(crate) warned_multi_sample: bool,
    /// Inputs set since the last step (a new measurement at this instant).
    pub(crate) fresh_inputs: bool,
    /// The measurement the current command was computed from.
    pub(crate) computed_with: SVector<f64, NX>,
    /// The estimator's inputs the current command was computed from.
    pub(crate) computed_with_estimated: [f64; 3],
    /// The force estimate (offset-free tracking), and as it was before the current sample
    /// (a sample computed again from a new measurement starts from it).
    pub(crate) observer: LoadForceObserver<NX, NU>,
    pub(crate) observer_before: LoadForceObserver<NX, NU>,
    /// The LQR's guard (`quadload_control::guard`: beyond its linearization's reach it
    /// flies a hover-and-hold fallback); `None` for the MPC and before initialization.
    pub(crate) guard: Option<Guard<NX, NU>>,
    /// The guard's state, as the FMU state keeps it: the fallback flying, and the episodes
    /// so far (the guard itself is rebuilt from the configuration).
    pub(crate) guard_state: (bool, u32),
    /// A fallback episode the last sample began, not yet logged: each is logged once.
    pub(crate) guard_began: Option<String>,
}

impl<V: TrackerVehicle<NX, NU>, const NX: usize, const NU: usize> Configuration<V, NX, NU> {
    fn reference_path(&self) -> Result<PathBuf, ModelError> {
        if self.reference.is_empty() {
            return match &self.resource_dir {
                Some(d) => Ok(d.join("reference.csv")),
                None => Err(ModelError::Invalid("no reference: set the parameter \"reference\" (path or file: URI), or package the FMU with `quadload fmu --reference FILE`".into())),
            };
        }
        file_parameter(&self.reference)
    }

    /// The corridor to load, if any: the `corridor` parameter's path or file: URI; when it is
    /// empty, the FMU's `resources/corridor.csv` if the reference is the embedded one too (an
    /// embedded corridor belongs to the embedded reference) and the file exists; else none.
    fn corridor_path(&self) -> Result<Option<PathBuf>, ModelError> {
        if self.corridor.is_empty() {
            let embedded = self
                .resource_dir
                .as_ref()
                .filter(|_| self.reference.is_empty())
                .map(|d| d.join("corridor.csv"))
                .filter(|p| p.is_file());
            return Ok(embedded);
        }
        file_parameter(&self.corridor).map(Some)
    }

    /// Checks the parameters together and puts the law's into the settings: what
    /// `fmi2ExitInitializationMode` checks before it reads any file.
    pub(crate) fn configure<L: Law<NX, NU, Vehicle = V>>(&mut self) -> Result<(), ModelError> {
        self.settings.lqr_mode = match self.lqr_mode {
            1 => LqrMode::PerPoint,
            2 => LqrMode::TimeVarying,
            m => {
                return Err(ModelError::Invalid(format!(
                    "lqr_mode = {m}: expected 1 (per point) or 2 (time-varying)"
                )))
            }
        };
        L::configure(&mut self.settings, self.horizon, self.phi_q_max)?;
        self.noise
            .validate()
            .map_err(|e| ModelError::Invalid(e.to_string()))?;
        self.settings
            .validate()
            .map_err(|e| ModelError::Invalid(e.to_string()))
    }

    /// The schedule along the reference (and corridor) the configuration names, the files
    /// read and checked (after [`Configuration::configure`]).
    pub(crate) fn build_schedule(&self, log: &Logger) -> Result<Schedule<V, NX, NU>, ModelError> {
        let path = self.reference_path()?;
        let reference = Reference::<NX, NU>::load_for::<V>(&path)
            .map_err(|e| ModelError::Invalid(e.to_string()))?;
        let corridor = match self.corridor_path()? {
            Some(path) if self.settings.obstacle_constraints => {
                Some(Corridor::load(&path).map_err(|e| ModelError::Invalid(e.to_string()))?)
            }
            _ => None,
        };
        let schedule =
            Schedule::with_corridor(&reference, self.settings.clone(), corridor.as_ref())
                .map_err(|e| ModelError::Invalid(e.to_string()))?;
        if let Some(corridor) = &corridor {
            log.event(&format!(
                "corridor loaded: {} separating lines at {} knots; obstacle rows {}",
                corridor.line_count(),
                corridor.knots.len(),
                if schedule.has_obstacle_rows() {
                    "on"
                } else {
                    "off (no line near the reference)"
                }
            ));
        }
        log.event(&format!(
            "reference {} loaded: {} knots, {:.3} s to {:.3} s; {} samples of {} s",
            path.display(),
            reference.times.len(),
            reference.start_time(),
            reference.end_time(),
            schedule.len(),
            self.settings.dt
        ));
        Ok(schedule)
    }
}

impl<L: Law<NX, NU>, const NX: usize, const NU: usize> TrackerModel<L, NX, NU> {
    pub fn with_start_values(resource_dir: Option<PathBuf>) -> Self {
        let start = L::start();
        Self {
            law: PhantomData,
            config: Configuration {
                settings: start.settings,
                lqr_mode: start.lqr_mode,
                horizon: start.horizon,
                phi_q_max: start.phi_q_max,
                reference: start.reference.to_string(),
                corridor: start.corridor.to_string(),
                resource_dir,
                noise: start.noise,
                use_estimated_forces: start.use_estimated_forces,
            },
            x: SVector::zeros(),
            estimated: [0.0; 3],
            schedule: None,
            built_from: Arc::from(Vec::new()),
            qp_solver: None,
            time: 0.0,
            start_time: 0.0,
            command: SVector::zeros(),
            last_sample: None,
            error: 0.0,
            reference_position: [0.0, 0.0],
            qp_seconds: 0.0,
            qp_iterations: 0,
            qp_path: -1,
            obstacle_slack: 0.0,
            warned_multi_sample: false,
            fresh_inputs: false,
            computed_with: SVector::zeros(),
            computed_with_estimated: [0.0; 3],
            observer: LoadForceObserver::default(),
            observer_before: LoadForceObserver::default(),
            guard: None,
            guard_state: (false, 0),
            guard_began: None,
        }
    }

    /// The LQR law's guard for the configured settings (`None` for a law that solves a QP).
    pub(crate) fn build_guard(&mut self) -> Result<(), ModelError> {
        self.guard = match self.qp_solver {
            Some(_) => None,
            None => {
                let mut guard =
                    Guard::new(&self.config.settings, Reach::default()).map_err(|e| {
                        ModelError::Invalid(format!("the LQR's hover fallback has no gain: {e}"))
                    })?;
                (guard.active, guard.episodes) = self.guard_state;
                Some(guard)
            }
        };
        Ok(())
    }

    /// Logs the fallback episode the last sample began, if it did (once per episode).
    fn log_guard(&mut self, log: &Logger) {
        if let Some(message) = self.guard_began.take() {
            log.warning(&message);
        }
    }

    fn sample_time(&self, s: &Schedule<L::Vehicle, NX, NU>, j: usize) -> f64 {
        s.t0 + j as f64 * s.settings.dt
    }

    /// Computes the command of the sample at the current time, if it is a sample instant and
    /// the command has not yet been computed from the current measurement. A read of the
    /// outputs (`from_read`) computes only when inputs were set at this instant; otherwise it
    /// returns the held command.
    fn sample_if_due(&mut self, from_read: bool) {
        let Some(s) = self.schedule.clone() else {
            return;
        };
        let t = self.time;
        let j = s.index(t);
        let tol = 1e-9 * t.abs().max(1.0) + 1e-6 * s.settings.dt;
        let at_sample = (t - self.sample_time(&s, j)).abs() <= tol || t < s.t0;
        if !at_sample
            || (from_read && !self.fresh_inputs)
            || (self.last_sample == Some(j)
                && self.computed_with == self.x
                && self.computed_with_estimated == self.estimated)
        {
            return;
        }
        if self.last_sample == Some(j) {
            self.observer = self.observer_before;
        } else {
            self.observer_before = self.observer;
        }
        let measured = self.config.noise.measured::<L::Vehicle, NX, NU>(j, &self.x);
        let disturbance = self.disturbance(&s, j, &measured);
        self.command = match &mut self.qp_solver {
            Some(solver) => {
                let out = solver.mpc.command_to(&s, j, &measured, &disturbance);
                self.qp_seconds = out.solve_seconds;
                self.qp_iterations = out.iterations as i32;
                self.qp_path = out.path as i32;
                self.obstacle_slack = out.obstacle_slack;
                out.u
            }
            None => {
                let target = disturbance.moving_target(&s, j);
                match &mut self.guard {
                    Some(guard) => {
                        let out = guard.command(&s, j, &measured, &target);
                        self.guard_state = (guard.active, guard.episodes);
                        if let Some(why) = out.began {
                            self.guard_began = Some(format!(
                                "t = {t}: beyond the LQR's reach ({why}): the hover-and-hold \
                                 fallback flies until the state is well within reach again \
                                 (episode {})",
                                guard.episodes
                            ));
                        }
                        out.u
                    }
                    None => s.lqr_to(j, &measured, &target),
                }
            }
        };
        self.observer.applied(j, &measured, &self.command);
        self.error = s.error(j, &self.x);
        self.reference_position = s.tracked_reference(j);
        self.last_sample = Some(j);
        self.computed_with = self.x;
        self.computed_with_estimated = self.estimated;
    }

    /// The disturbance the law predicts with at sample `j`: the own observer's estimate
    /// (none unless `offset_free`) plus, with `use_estimated_forces`, the estimator's inputs,
    /// kept within the observer's limits. Unwired inputs are 0 and add nothing, to the bit.
    fn disturbance(
        &mut self,
        s: &Schedule<L::Vehicle, NX, NU>,
        j: usize,
        measured: &SVector<f64, NX>,
    ) -> Disturbance {
        let own = self.observer.disturbance(s, j, measured);
        if !self.config.use_estimated_forces || self.estimated == [0.0; 3] {
            return own;
        }
        let [f_y, f_z, mass_error] = self.estimated;
        let p = &s.settings.params;
        Disturbance {
            force: own.force + Vector2::new(f_y, f_z),
            mass_error: own.mass_error + mass_error,
        }
        .within_limits(p.tracked_mass(), p.gravity())
    }

    pub(crate) fn fallbacks(&self) -> i32 {
        self.qp_solver
            .as_ref()
            .map_or(0, |c| c.mpc.fallbacks as i32)
    }
}

impl<L: Law<NX, NU>, const NX: usize, const NU: usize> Model for TrackerModel<L, NX, NU> {
    fn info() -> &'static ModelInfo {
        L::info()
    }

    fn instantiate(env: &Environment, _log: &Logger) -> Result<Self, ModelError> {
        Ok(Self::with_start_values(env.resource_dir.clone()))
    }

    fn get_real(&mut self, vr: u32) -> Result<f64, ModelError> {
        let role = L::real_role(vr)?;
        if matches!(
            role,
            RealRole::Command(_)
                | RealRole::TrackingError
                | RealRole::ReferencePosition(_)
                | RealRole::Force(_)
                | RealRole::MassError
                | RealRole::ObstacleSlack
        ) {
            self.sample_if_due(true);
        }
        let settings = &mut self.config.settings;
        Ok(match role {
            RealRole::Measured(i) => self.x[i],
            RealRole::StateWeight(i) => settings.q[i],
            RealRole::InputWeight(i) => settings.r[i],
            RealRole::Command(i) => self.command[i],
            RealRole::TrackingError => self.error,
            RealRole::ReferencePosition(i) => self.reference_position[i],
            RealRole::QpSolveTime => self.qp_seconds,
            RealRole::FMin => settings.f_min,
            RealRole::FMax => settings.f_max,
            RealRole::SamplePeriod => settings.dt,
            RealRole::Model(parameter) => *settings
                .params
                .parameter_mut(parameter)
                .ok_or_else(|| unknown(ValueType::Real, vr))?,
            RealRole::PitchBound => self.config.phi_q_max,
            RealRole::ObserverForgetting => settings.observer_forgetting,
            RealRole::Force(i) => self.observer.estimate.force[i],
            RealRole::MassError => self.observer.estimate.mass_error,
            RealRole::ObstacleMargin => settings.obstacle_margin,
            RealRole::ObstaclePenalty => settings.obstacle_penalty,
            RealRole::ObstacleSlack => self.obstacle_slack,
            RealRole::NoiseSigma(kind) => self.config.noise.sigma(kind),
            RealRole::EstimatedForce(i) => self.estimated[i],
            RealRole::EstimatedMassError => self.estimated[2],
        })
    }

    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), ModelError> {
        let settings = &mut self.config.settings;
        match L::real_role(vr)? {
            RealRole::Measured(i) => {
                self.x[i] = value;
                self.fresh_inputs = true;
            }
            RealRole::EstimatedForce(i) => {
                self.estimated[i] = value;
                self.fresh_inputs = true;
            }
            RealRole::EstimatedMassError => {
                self.estimated[2] = value;
                self.fresh_inputs = true;
            }
            RealRole::StateWeight(i) => settings.q[i] = value,
            RealRole::InputWeight(i) => settings.r[i] = value,
            RealRole::FMin => settings.f_min = value,
            RealRole::FMax => settings.f_max = value,
            RealRole::SamplePeriod => settings.dt = value,
            RealRole::Model(parameter) => {
                *settings
                    .params
                    .parameter_mut(parameter)
                    .ok_or_else(|| unknown(ValueType::Real, vr))? = value
            }
            RealRole::PitchBound => self.config.phi_q_max = value,
            RealRole::ObserverForgetting => settings.observer_forgetting = value,
            RealRole::ObstacleMargin => settings.obstacle_margin = value,
            RealRole::ObstaclePenalty => settings.obstacle_penalty = value,
            RealRole::NoiseSigma(kind) => *self.config.noise.sigma_mut(kind) = value,
            RealRole::Command(_)
            | RealRole::TrackingError
            | RealRole::ReferencePosition(_)
            | RealRole::QpSolveTime
            | RealRole::Force(_)
            | RealRole::MassError
            | RealRole::ObstacleSlack => return Err(not_settable(ValueType::Real, vr)),
        }
        Ok(())
    }

    fn get_integer(&mut self, vr: u32) -> Result<i32, ModelError> {
        Ok(match L::integer_role(vr)? {
            IntegerRole::LqrMode => self.config.lqr_mode,
            IntegerRole::Horizon => self.config.horizon,
            IntegerRole::QpIterations => {
                self.sample_if_due(true);
                self.qp_iterations
            }
            IntegerRole::FallbackCount => {
                self.sample_if_due(true);
                self.fallbacks()
            }
            IntegerRole::QpPath => {
                self.sample_if_due(true);
                self.qp_path
            }
            IntegerRole::NoiseSeed => self.config.noise.seed,
        })
    }

    fn set_integer(&mut self, vr: u32, value: i32) -> Result<(), ModelError> {
        match L::integer_role(vr)? {
            IntegerRole::LqrMode => self.config.lqr_mode = value,
            IntegerRole::Horizon => self.config.horizon = value,
            IntegerRole::NoiseSeed => self.config.noise.seed = value,
            IntegerRole::QpIterations | IntegerRole::FallbackCount | IntegerRole::QpPath => {
                return Err(not_settable(ValueType::Integer, vr))
            }
        }
        Ok(())
    }

    fn get_boolean(&mut self, vr: u32) -> Result<bool, ModelError> {
        Ok(match L::boolean_role(vr)? {
            BooleanRole::KeepMoment => self.config.settings.saturation == Saturation::KeepMoment,
            BooleanRole::OffsetFree => self.config.settings.offset_free,
            BooleanRole::ObstacleConstraints => self.config.settings.obstacle_constraints,
            BooleanRole::UseEstimatedForces => self.config.use_estimated_forces,
        })
    }

    fn set_boolean(&mut self, vr: u32, value: bool) -> Result<(), ModelError> {
        match L::boolean_role(vr)? {
            BooleanRole::KeepMoment => {
                self.config.settings.saturation = if value {
                    Saturation::KeepMoment
                } else {
                    Saturation::PerRotor
                }
            }
            BooleanRole::OffsetFree => self.config.settings.offset_free = value,
            BooleanRole::ObstacleConstraints => self.config.settings.obstacle_constraints = value,
            BooleanRole::UseEstimatedForces => self.config.use_estimated_forces = value,
        }
        Ok(())
    }

    fn get_string(&mut self, vr: u32) -> Result<String, ModelError> {
        Ok(match L::string_role(vr)? {
            StringRole::Reference => self.config.reference.clone(),
            StringRole::Corridor => self.config.corridor.clone(),
        })
    }

    fn set_string(&mut self, vr: u32, value: &str) -> Result<(), ModelError> {
        match L::string_role(vr)? {
            StringRole::Reference => self.config.reference = value.to_string(),
            StringRole::Corridor => self.config.corridor = value.to_string(),
        }
        Ok(())
    }

    fn setup_experiment(
        &mut self,
        _tolerance: Option<f64>,
        start_time: f64,
    ) -> Result<(), ModelError> {
        self.start_time = start_time;
        self.time = start_time;
        Ok(())
    }

    fn exit_initialization(&mut self, log: &Logger) -> Result<(), ModelError> {
        self.config.configure::<L>()?;
        let schedule = self.config.build_schedule(log)?;
        self.schedule = Some(Arc::new(schedule));
        self.built_from = self.config.state_bytes();
        self.qp_solver = L::solver(&self.config.settings);
        self.guard_state = (false, 0);
        self.build_guard()?;
        self.time = self.start_time;
        self.last_sample = None;
        self.sample_if_due(false);
        self.log_guard(log);
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, log: &Logger) -> Result<(), StepError> {
        let Some(s) = self.schedule.clone() else {
            return Err(StepError::Error("the controller is not initialized".into()));
        };
        self.time = t;
        let dt = s.settings.dt;
        let tol = 1e-9 * t.abs().max(1.0) + 1e-6 * dt;
        if h < dt - tol {
            let j = s.index(t);
            let next = self.sample_time(&s, j + 1).max(s.t0);
            if t + h > next + tol && t >= s.t0 - tol {
                return Err(StepError::Error(format!(
                    "the step from t = {t} to {} crosses the sample instant {next}: use a communication step that divides sample_period = {dt}",
                    t + h
                )));
            }
        } else {
            let m = h / dt;
            if (m - m.round()).abs() > 1e-6 * m.max(1.0) {
                return Err(StepError::Error(format!(
                    "communication step {h} is not a whole number of sample periods ({dt} s): the command could not be held exactly"
                )));
            }
            if m.round() > 1.0 && !self.warned_multi_sample {
                log.warning(&format!(
                    "communication step {h} spans {} samples: the command is computed once per step from the inputs at its start",
                    m.round()
                ));
                self.warned_multi_sample = true;
            }
        }
        let fallbacks_before = self.fallbacks();
        self.sample_if_due(false);
        self.log_guard(log);
        self.time = t + h;
        self.fresh_inputs = false;
        if self.fallbacks() > fallbacks_before {
            log.event(&format!(
                "t = {t}: the QP failed; the saturated LQR input was applied"
            ));
        }
        Ok(())
    }

    fn serialize(&self, out: &mut Vec<u8>) {
        self.write_state(out);
    }

    fn deserialize(&mut self, bytes: &[u8]) -> Result<(), ModelError> {
        self.read_state(bytes)
    }
}
