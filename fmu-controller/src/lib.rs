//! # quadload-fmu-controller
//!
//! The FMI model behind `LqrTracker.fmu` and `MpcTracker.fmu`: parameters, the measured
//! state, sampling and holding of commands, and the reference table, mapped onto
//! `quadload-control`. The two cdylib crates in `lqr/` and `mpc/` export it with
//! `quadload_fmi_export::export_fmi2_cs!`.

use std::marker::PhantomData;
use std::path::PathBuf;
use std::sync::Arc;

use quadload_control::mpc::Mpc;
use quadload_control::schedule::{LqrMode, Schedule, TrackerSettings};
use quadload_fmi_export::uri::file_uri_to_path;
use quadload_fmi_export::{Environment, Logger, Model, Reader, StepError};
use quadload_model_description::{ModelInfo, Start};
use quadload_physics::{Input, Params, State};
use quadload_reference::Reference;

pub mod lqr_description {
    include!(concat!(env!("OUT_DIR"), "/lqr_description.rs"));
}
pub mod mpc_description {
    include!(concat!(env!("OUT_DIR"), "/mpc_description.rs"));
}

// Variables common to both FMUs have the same value references in both descriptions (a test
// checks it), so the LQR table names them for both.
use lqr_description::vr;

/// The control law of an FMU.
pub trait Law: Clone + 'static {
    fn info() -> &'static ModelInfo;
    fn is_mpc() -> bool;
}

#[derive(Clone, Copy, Debug)]
pub struct Lqr;
#[derive(Clone, Copy, Debug)]
pub struct MpcLaw;

impl Law for Lqr {
    fn info() -> &'static ModelInfo {
        &lqr_description::MODEL
    }
    fn is_mpc() -> bool {
        false
    }
}

impl Law for MpcLaw {
    fn info() -> &'static ModelInfo {
        &mpc_description::MODEL
    }
    fn is_mpc() -> bool {
        true
    }
}

const STATE_VRS: [u32; 8] = [
    vr::Y_L,
    vr::Z_L,
    vr::PHI_L,
    vr::PHI_Q,
    vr::DY_L,
    vr::DZ_L,
    vr::DPHI_L,
    vr::DPHI_Q,
];
const Q_VRS: [u32; 8] = [
    vr::Q_Y_L,
    vr::Q_Z_L,
    vr::Q_PHI_L,
    vr::Q_PHI_Q,
    vr::Q_DY_L,
    vr::Q_DZ_L,
    vr::Q_DPHI_L,
    vr::Q_DPHI_Q,
];

/// An MPC whose clone starts with a fresh solver (Clarabel's solver is not `Clone`); with
/// equilibration off, a fresh solver and an updated one give the same iterates.
struct MpcCell(Mpc, usize);

impl Clone for MpcCell {
    fn clone(&self) -> Self {
        let mut m = Mpc::new(self.1);
        m.fallbacks = self.0.fallbacks;
        MpcCell(m, self.1)
    }
}

/// One controller instance.
#[derive(Clone)]
pub struct TrackerModel<L: Law> {
    law: PhantomData<L>,
    settings: TrackerSettings,
    lqr_mode: i32,
    horizon: i32,
    phi_q_max: f64,
    reference: String,
    resource_dir: Option<PathBuf>,
    x: State,
    schedule: Option<Arc<Schedule>>,
    mpc: Option<MpcCell>,
    time: f64,
    start_time: f64,
    command: Input,
    last_sample: Option<usize>,
    error: f64,
    reference_position: [f64; 2],
    qp_seconds: f64,
    qp_iterations: i32,
    warned_multi_sample: bool,
    /// Inputs set since the last step (a new measurement at this instant).
    fresh_inputs: bool,
    /// The measurement the current command was computed from.
    computed_with: State,
}

fn start_real(info: &ModelInfo, name: &str) -> f64 {
    match info.variable_by_name(name).map(|v| &v.start) {
        Some(Start::Real(x)) => *x,
        _ => 0.0,
    }
}

fn start_integer(info: &ModelInfo, name: &str, default: i32) -> i32 {
    match info.variable_by_name(name).map(|v| &v.start) {
        Some(Start::Integer(x)) => *x,
        _ => default,
    }
}

impl<L: Law> TrackerModel<L> {
    pub fn with_start_values(resource_dir: Option<PathBuf>) -> Self {
        let info = L::info();
        let s = |n: &str| start_real(info, n);
        let q: [f64; 8] =
            std::array::from_fn(|i| s(&format!("Q_{}", quadload_physics::taut::STATE_NAMES[i])));
        let settings = TrackerSettings {
            params: Params {
                m_q: s("m_Q"),
                m_l: s("m_L"),
                l: s("l"),
                j_q: s("J_Q"),
                l_q: s("l_Q"),
                g: s("g"),
                ..Params::default()
            },
            dt: s("sample_period"),
            q,
            r: [s("R_F1"), s("R_F2")],
            f_min: s("F_min"),
            f_max: s("F_max"),
            horizon: 20,
            lqr_mode: LqrMode::PerPoint,
            phi_q_max: None,
        };
        Self {
            law: PhantomData,
            settings,
            lqr_mode: start_integer(info, "lqr_mode", 1),
            horizon: start_integer(info, "N", 20),
            phi_q_max: s("phi_Q_max"),
            reference: String::new(),
            resource_dir,
            x: State::zeros(),
            schedule: None,
            mpc: None,
            time: 0.0,
            start_time: 0.0,
            command: Input::zeros(),
            last_sample: None,
            error: 0.0,
            reference_position: [0.0, 0.0],
            qp_seconds: 0.0,
            qp_iterations: 0,
            warned_multi_sample: false,
            fresh_inputs: false,
            computed_with: State::zeros(),
        }
    }

    fn reference_path(&self) -> Result<PathBuf, String> {
        if self.reference.is_empty() {
            return match &self.resource_dir {
                Some(d) => Ok(d.join("reference.csv")),
                None => Err("no reference: set the parameter \"reference\" (path or file: URI), or package the FMU with `quadload fmu --reference FILE`".into()),
            };
        }
        if self.reference.starts_with("file:") {
            file_uri_to_path(&self.reference)
        } else {
            Ok(PathBuf::from(&self.reference))
        }
    }

    fn sample_time(&self, s: &Schedule, j: usize) -> f64 {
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
            || (self.last_sample == Some(j) && self.computed_with == self.x)
        {
            return;
        }
        self.command = match &mut self.mpc {
            Some(cell) => {
                let out = cell.0.command(&s, j, &self.x);
                self.qp_seconds = out.solve_seconds;
                self.qp_iterations = out.iterations as i32;
                out.u
            }
            None => s.lqr(j, &self.x),
        };
        self.error = s.error(j, &self.x);
        let xr = s.x[j.min(s.len() - 1)];
        self.reference_position = [xr[0], xr[1]];
        self.last_sample = Some(j);
        self.computed_with = self.x;
    }

    fn fallbacks(&self) -> i32 {
        self.mpc.as_ref().map_or(0, |c| c.0.fallbacks as i32)
    }
}

fn put(out: &mut Vec<u8>, values: &[f64]) {
    for v in values {
        out.extend_from_slice(&v.to_le_bytes());
    }
}

fn put_str(out: &mut Vec<u8>, s: &str) {
    out.extend_from_slice(&(s.len() as u32).to_le_bytes());
    out.extend_from_slice(s.as_bytes());
}

fn get_str(r: &mut Reader) -> Result<String, String> {
    let n = r.u32()? as usize;
    String::from_utf8(r.take(n)?.to_vec()).map_err(|_| "serialized string is not UTF-8".to_string())
}

impl<L: Law> Model for TrackerModel<L> {
    fn info() -> &'static ModelInfo {
        L::info()
    }

    fn instantiate(env: &Environment, _log: &Logger) -> Result<Self, String> {
        Ok(Self::with_start_values(env.resource_dir.clone()))
    }

    fn get_real(&mut self, r: u32) -> Result<f64, String> {
        if let Some(i) = STATE_VRS.iter().position(|&v| v == r) {
            return Ok(self.x[i]);
        }
        if let Some(i) = Q_VRS.iter().position(|&v| v == r) {
            return Ok(self.settings.q[i]);
        }
        if matches!(
            r,
            vr::F1 | vr::F2 | vr::TRACKING_ERROR | vr::Y_L_REF | vr::Z_L_REF
        ) {
            self.sample_if_due(true);
        }
        let p = &self.settings.params;
        Ok(match r {
            vr::F1 => self.command[0],
            vr::F2 => self.command[1],
            vr::TRACKING_ERROR => self.error,
            vr::Y_L_REF => self.reference_position[0],
            vr::Z_L_REF => self.reference_position[1],
            mpc_description::vr::QP_SOLVE_TIME if L::is_mpc() => self.qp_seconds,
            vr::F_MIN => self.settings.f_min,
            vr::F_MAX => self.settings.f_max,
            vr::SAMPLE_PERIOD => self.settings.dt,
            vr::R_F1 => self.settings.r[0],
            vr::R_F2 => self.settings.r[1],
            vr::M_Q => p.m_q,
            vr::M_L => p.m_l,
            vr::L => p.l,
            vr::J_Q => p.j_q,
            vr::L_Q => p.l_q,
            vr::G => p.g,
            mpc_description::vr::PHI_Q_MAX if L::is_mpc() => self.phi_q_max,
            _ => return Err(format!("no Real variable with value reference {r}")),
        })
    }

    fn set_real(&mut self, r: u32, value: f64) -> Result<(), String> {
        if let Some(i) = STATE_VRS.iter().position(|&v| v == r) {
            self.x[i] = value;
            self.fresh_inputs = true;
            return Ok(());
        }
        if let Some(i) = Q_VRS.iter().position(|&v| v == r) {
            self.settings.q[i] = value;
            return Ok(());
        }
        let p = &mut self.settings.params;
        match r {
            vr::F_MIN => self.settings.f_min = value,
            vr::F_MAX => self.settings.f_max = value,
            vr::SAMPLE_PERIOD => self.settings.dt = value,
            vr::R_F1 => self.settings.r[0] = value,
            vr::R_F2 => self.settings.r[1] = value,
            vr::M_Q => p.m_q = value,
            vr::M_L => p.m_l = value,
            vr::L => p.l = value,
            vr::J_Q => p.j_q = value,
            vr::L_Q => p.l_q = value,
            vr::G => p.g = value,
            mpc_description::vr::PHI_Q_MAX if L::is_mpc() => self.phi_q_max = value,
            _ => return Err(format!("variable with value reference {r} cannot be set")),
        }
        Ok(())
    }

    fn get_integer(&mut self, r: u32) -> Result<i32, String> {
        if L::is_mpc() {
            match r {
                mpc_description::vr::QP_ITERATIONS => {
                    self.sample_if_due(true);
                    Ok(self.qp_iterations)
                }
                mpc_description::vr::FALLBACK_COUNT => {
                    self.sample_if_due(true);
                    Ok(self.fallbacks())
                }
                mpc_description::vr::N => Ok(self.horizon),
                _ => Err(format!("no Integer variable with value reference {r}")),
            }
        } else if r == vr::LQR_MODE {
            Ok(self.lqr_mode)
        } else {
            Err(format!("no Integer variable with value reference {r}"))
        }
    }

    fn set_integer(&mut self, r: u32, value: i32) -> Result<(), String> {
        if L::is_mpc() && r == mpc_description::vr::N {
            self.horizon = value;
        } else if !L::is_mpc() && r == vr::LQR_MODE {
            self.lqr_mode = value;
        } else {
            return Err(format!(
                "Integer variable with value reference {r} cannot be set"
            ));
        }
        Ok(())
    }

    fn get_string(&mut self, r: u32) -> Result<String, String> {
        if r == vr::REFERENCE {
            Ok(self.reference.clone())
        } else {
            Err(format!("no String variable with value reference {r}"))
        }
    }

    fn set_string(&mut self, r: u32, value: &str) -> Result<(), String> {
        if r == vr::REFERENCE {
            self.reference = value.to_string();
            Ok(())
        } else {
            Err(format!(
                "String variable with value reference {r} cannot be set"
            ))
        }
    }

    fn setup_experiment(&mut self, _tolerance: Option<f64>, start_time: f64) -> Result<(), String> {
        self.start_time = start_time;
        self.time = start_time;
        Ok(())
    }

    fn exit_initialization(&mut self, log: &Logger) -> Result<(), String> {
        self.settings.lqr_mode = match self.lqr_mode {
            1 => LqrMode::PerPoint,
            2 => LqrMode::TimeVarying,
            m => {
                return Err(format!(
                    "lqr_mode = {m}: expected 1 (per point) or 2 (time-varying)"
                ))
            }
        };
        if L::is_mpc() {
            if self.horizon < 1 {
                return Err(format!(
                    "N = {}: expected a horizon of at least 1 sample",
                    self.horizon
                ));
            }
            self.settings.horizon = self.horizon as usize;
        }
        self.settings.phi_q_max = (L::is_mpc() && self.phi_q_max > 0.0).then_some(self.phi_q_max);
        self.settings.validate().map_err(|e| e.to_string())?;
        let path = self.reference_path()?;
        let reference = Reference::load(&path).map_err(|e| e.to_string())?;
        let schedule =
            Schedule::new(&reference, self.settings.clone()).map_err(|e| e.to_string())?;
        log.event(&format!(
            "reference {} loaded: {} knots, {:.3} s to {:.3} s; {} samples of {} s",
            path.display(),
            reference.times.len(),
            reference.start_time(),
            reference.end_time(),
            schedule.len(),
            self.settings.dt
        ));
        self.schedule = Some(Arc::new(schedule));
        self.mpc =
            L::is_mpc().then(|| MpcCell(Mpc::new(self.settings.horizon), self.settings.horizon));
        self.time = self.start_time;
        self.last_sample = None;
        self.sample_if_due(false);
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
        self.time = t + h;
        self.fresh_inputs = false;
        if self.fallbacks() > fallbacks_before {
            log.event(&format!(
                "t = {t}: the QP failed; the clipped LQR input was applied"
            ));
        }
        Ok(())
    }

    fn serialize(&self, out: &mut Vec<u8>) {
        let st = &self.settings;
        let p = &st.params;
        put(
            out,
            &[
                p.m_q,
                p.m_l,
                p.l,
                p.j_q,
                p.l_q,
                p.g,
                st.dt,
                st.f_min,
                st.f_max,
                st.r[0],
                st.r[1],
                self.phi_q_max,
            ],
        );
        put(out, &st.q);
        out.extend_from_slice(&self.lqr_mode.to_le_bytes());
        out.extend_from_slice(&self.horizon.to_le_bytes());
        put_str(out, &self.reference);
        put_str(
            out,
            &self
                .resource_dir
                .as_ref()
                .map(|d| d.display().to_string())
                .unwrap_or_default(),
        );
        put(out, self.x.as_slice());
        put(
            out,
            &[
                self.time,
                self.start_time,
                self.command[0],
                self.command[1],
                self.error,
                self.reference_position[0],
                self.reference_position[1],
                self.qp_seconds,
            ],
        );
        out.extend_from_slice(&self.qp_iterations.to_le_bytes());
        out.extend_from_slice(&(self.fallbacks() as u32).to_le_bytes());
        out.push(u8::from(self.schedule.is_some()));
        out.extend_from_slice(&(self.last_sample.map_or(u32::MAX, |j| j as u32)).to_le_bytes());
        out.push(u8::from(self.warned_multi_sample));
        out.push(u8::from(self.fresh_inputs));
        put(out, self.computed_with.as_slice());
    }

    fn deserialize(&mut self, bytes: &[u8]) -> Result<(), String> {
        let mut r = Reader::new(bytes);
        let mut m = Self::with_start_values(None);
        let mut f = [0.0; 12];
        for v in f.iter_mut() {
            *v = r.f64()?;
        }
        m.settings.params = Params {
            m_q: f[0],
            m_l: f[1],
            l: f[2],
            j_q: f[3],
            l_q: f[4],
            g: f[5],
            ..Params::default()
        };
        m.settings.dt = f[6];
        m.settings.f_min = f[7];
        m.settings.f_max = f[8];
        m.settings.r = [f[9], f[10]];
        m.phi_q_max = f[11];
        for i in 0..8 {
            m.settings.q[i] = r.f64()?;
        }
        m.lqr_mode = r.u32()? as i32;
        m.horizon = r.u32()? as i32;
        m.reference = get_str(&mut r)?;
        let dir = get_str(&mut r)?;
        m.resource_dir = (!dir.is_empty()).then(|| PathBuf::from(dir));
        for i in 0..8 {
            m.x[i] = r.f64()?;
        }
        let mut g = [0.0; 8];
        for v in g.iter_mut() {
            *v = r.f64()?;
        }
        let qp_iterations = r.u32()? as i32;
        let fallbacks = r.u32()? as u64;
        let initialized = r.u8()? == 1;
        let last = r.u32()?;
        m.warned_multi_sample = r.u8()? == 1;
        let fresh = r.u8()? == 1;
        let mut computed_with = State::zeros();
        for i in 0..8 {
            computed_with[i] = r.f64()?;
        }
        if !r.is_empty() {
            return Err("serialized controller state has trailing bytes".into());
        }
        if initialized {
            m.exit_initialization(&Logger::silent())?;
            if let Some(cell) = &mut m.mpc {
                cell.0.fallbacks = fallbacks;
            }
        }
        m.time = g[0];
        m.start_time = g[1];
        m.command = Input::new(g[2], g[3]);
        m.error = g[4];
        m.reference_position = [g[5], g[6]];
        m.qp_seconds = g[7];
        // After exit_initialization, which solved a QP of its own.
        m.qp_iterations = qp_iterations;
        m.last_sample = (last != u32::MAX).then_some(last as usize);
        m.fresh_inputs = fresh;
        m.computed_with = computed_with;
        *self = m;
        Ok(())
    }
}
