//! Mapping between the FMI variables of `QuadLoadPlant.xml` and the hybrid plant.

use quadload_fmi_export::{Environment, Logger, Model, Reader, StepError};
use quadload_model_description::ModelInfo;
use quadload_physics::hybrid::{Mode, Snapshot};
use quadload_physics::integrator::Settings;
use quadload_physics::slack::{self, FreeState};
use quadload_physics::taut;
use quadload_physics::{HybridPlant, Input, Link, Params, State};

use crate::model_description::{vr, MODEL};

/// Value references of the eight states, in state order.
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

fn start_real(name: &str) -> f64 {
    match MODEL.variable_by_name(name).map(|v| &v.start) {
        Some(quadload_model_description::Start::Real(x)) => *x,
        _ => 0.0,
    }
}

/// One plant instance.
#[derive(Clone, Debug)]
pub struct PlantModel {
    params: Params,
    rtol_parameter: f64,
    experiment_tolerance: Option<f64>,
    start_time: f64,
    x0: State,
    u: Input,
    /// Exists from `fmi2ExitInitializationMode` on.
    plant: Option<HybridPlant>,
}

impl PlantModel {
    /// A plant with the start values of the model description.
    pub fn with_start_values() -> Self {
        let mut x0 = State::zeros();
        for (i, name) in taut::STATE_NAMES.iter().enumerate() {
            x0[i] = start_real(name);
        }
        Self {
            params: Params {
                m_q: start_real("m_Q"),
                m_l: start_real("m_L"),
                l: start_real("l"),
                j_q: start_real("J_Q"),
                l_q: start_real("l_Q"),
                g: start_real("g"),
                link: Link::Cable,
            },
            rtol_parameter: start_real("rtol"),
            experiment_tolerance: None,
            start_time: 0.0,
            x0,
            u: Input::new(start_real("F1"), start_real("F2")),
            plant: None,
        }
    }

    /// The integrator tolerance in force: the experiment's, else the `rtol` parameter.
    pub fn tolerance(&self) -> f64 {
        self.experiment_tolerance.unwrap_or(self.rtol_parameter)
    }

    pub fn plant(&self) -> Option<&HybridPlant> {
        self.plant.as_ref()
    }

    fn free_state(&self) -> FreeState {
        match &self.plant {
            Some(p) => p.free_state(),
            None => slack::from_taut(&self.params, &self.x0),
        }
    }

    fn state(&self) -> State {
        match &self.plant {
            Some(p) => p.state(),
            None => self.x0,
        }
    }

    fn tension(&self) -> f64 {
        match &self.plant {
            Some(p) => p.tension(&self.u),
            None => taut::tension(&self.params, &self.x0, &self.u),
        }
    }

    fn set_input(&mut self, index: usize, value: f64) {
        self.u[index] = value;
        // The mode follows the input at once, so that T and cable_slack are consistent
        // with what the master reads before the next step.
        if let Some(p) = &mut self.plant {
            p.settle_mode(&self.u);
        }
    }
}

fn put_f64s(out: &mut Vec<u8>, values: &[f64]) {
    for v in values {
        out.extend_from_slice(&v.to_le_bytes());
    }
}

fn put_opt(out: &mut Vec<u8>, v: Option<f64>) {
    out.extend_from_slice(&v.unwrap_or(f64::NAN).to_le_bytes());
}

fn get_opt(r: &mut Reader) -> Result<Option<f64>, String> {
    let v = r.f64()?;
    Ok((!v.is_nan()).then_some(v))
}

impl Model for PlantModel {
    fn info() -> &'static ModelInfo {
        &MODEL
    }

    fn instantiate(_env: &Environment, _log: &Logger) -> Result<Self, String> {
        Ok(Self::with_start_values())
    }

    fn get_real(&mut self, r: u32) -> Result<f64, String> {
        if let Some(i) = STATE_VRS.iter().position(|&s| s == r) {
            return Ok(self.state()[i]);
        }
        let s = self.free_state();
        Ok(match r {
            vr::Y_Q => s[slack::fidx::Y_Q],
            vr::Z_Q => s[slack::fidx::Z_Q],
            vr::DY_Q => s[slack::fidx::DY_Q],
            vr::DZ_Q => s[slack::fidx::DZ_Q],
            vr::T => self.tension(),
            vr::F1 => self.u[0],
            vr::F2 => self.u[1],
            vr::M_Q => self.params.m_q,
            vr::M_L => self.params.m_l,
            vr::L => self.params.l,
            vr::J_Q => self.params.j_q,
            vr::L_Q => self.params.l_q,
            vr::G => self.params.g,
            vr::RTOL => self.rtol_parameter,
            _ => return Err(format!("no Real variable with value reference {r}")),
        })
    }

    fn set_real(&mut self, r: u32, value: f64) -> Result<(), String> {
        if let Some(i) = STATE_VRS.iter().position(|&s| s == r) {
            self.x0[i] = value;
            return Ok(());
        }
        let positive = |name: &str| {
            if value > 0.0 {
                Ok(value)
            } else {
                Err(format!("{name} = {value} must be > 0"))
            }
        };
        match r {
            vr::F1 => self.set_input(0, value),
            vr::F2 => self.set_input(1, value),
            vr::M_Q => self.params.m_q = positive("m_Q")?,
            vr::M_L => self.params.m_l = positive("m_L")?,
            vr::L => self.params.l = positive("l")?,
            vr::J_Q => self.params.j_q = positive("J_Q")?,
            vr::L_Q => self.params.l_q = positive("l_Q")?,
            vr::G => self.params.g = value,
            vr::RTOL => self.rtol_parameter = value,
            _ => return Err(format!("variable with value reference {r} cannot be set")),
        }
        Ok(())
    }

    fn get_boolean(&mut self, r: u32) -> Result<bool, String> {
        match r {
            vr::CABLE_SLACK => Ok(self.plant.as_ref().is_some_and(|p| p.is_slack())),
            vr::RIGID_ROD => Ok(self.params.link == Link::RigidRod),
            _ => Err(format!("no Boolean variable with value reference {r}")),
        }
    }

    fn set_boolean(&mut self, r: u32, value: bool) -> Result<(), String> {
        match r {
            vr::RIGID_ROD => {
                self.params.link = if value { Link::RigidRod } else { Link::Cable };
                Ok(())
            }
            _ => Err(format!(
                "Boolean variable with value reference {r} cannot be set"
            )),
        }
    }

    fn setup_experiment(&mut self, tolerance: Option<f64>, start_time: f64) -> Result<(), String> {
        self.experiment_tolerance = tolerance;
        self.start_time = start_time;
        Ok(())
    }

    fn exit_initialization(&mut self, log: &Logger) -> Result<(), String> {
        self.params.validate().map_err(|e| e.to_string())?;
        let tol = self.tolerance();
        if !(tol.is_finite() && tol > 0.0 && tol < 1.0) {
            return Err(format!("integrator tolerance {tol} must be in (0, 1)"));
        }
        let settings = Settings {
            rtol: tol,
            atol: tol,
            ..Settings::default()
        };
        let mut plant = HybridPlant::new(self.params, self.x0, self.start_time, settings);
        plant.settle_mode(&self.u);
        if plant.is_slack() {
            log.event("the cable is slack from the start: the initial input pushes the quadrotor toward the load");
        }
        self.plant = Some(plant);
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, log: &Logger) -> Result<(), StepError> {
        let u = self.u;
        let plant = self
            .plant
            .as_mut()
            .ok_or_else(|| StepError::Error("the plant is not initialized".into()))?;
        plant
            .advance(&u, h)
            .map_err(|e| StepError::Error(format!("integration from t = {t} failed: {e}")))?;
        if log.events_enabled() {
            for s in plant.last_switches() {
                match s.to {
                    Mode::Slack => log.event(&format!("t = {:.9}: the cable goes slack", s.time)),
                    Mode::Taut => log.event(&format!(
                        "t = {:.9}: the cable becomes taut again, jerk impulse {:.6e} N s",
                        s.time, s.impulse
                    )),
                }
            }
        }
        Ok(())
    }

    fn serialize(&self, out: &mut Vec<u8>) {
        let p = &self.params;
        put_f64s(
            out,
            &[
                p.m_q,
                p.m_l,
                p.l,
                p.j_q,
                p.l_q,
                p.g,
                self.rtol_parameter,
                self.start_time,
            ],
        );
        out.push(u8::from(p.link == Link::RigidRod));
        put_opt(out, self.experiment_tolerance);
        put_f64s(out, self.x0.as_slice());
        put_f64s(out, self.u.as_slice());
        match &self.plant {
            None => out.push(0),
            Some(plant) => {
                let s = plant.snapshot();
                out.push(if s.mode == Mode::Taut { 1 } else { 2 });
                put_f64s(out, s.taut.as_slice());
                put_f64s(out, s.free.as_slice());
                put_f64s(out, &[s.time]);
                put_opt(out, s.taut_step);
                put_opt(out, s.free_step);
            }
        }
    }

    fn deserialize(&mut self, bytes: &[u8]) -> Result<(), String> {
        let mut r = Reader::new(bytes);
        let mut m = Self::with_start_values();
        let mut f = || r.f64();
        m.params.m_q = f()?;
        m.params.m_l = f()?;
        m.params.l = f()?;
        m.params.j_q = f()?;
        m.params.l_q = f()?;
        m.params.g = f()?;
        m.rtol_parameter = f()?;
        m.start_time = f()?;
        m.params.link = if r.u8()? == 1 {
            Link::RigidRod
        } else {
            Link::Cable
        };
        m.experiment_tolerance = get_opt(&mut r)?;
        for i in 0..8 {
            m.x0[i] = r.f64()?;
        }
        for i in 0..2 {
            m.u[i] = r.f64()?;
        }
        let mode = match r.u8()? {
            0 => None,
            1 => Some(Mode::Taut),
            2 => Some(Mode::Slack),
            other => return Err(format!("serialized plant has unknown mode {other}")),
        };
        if let Some(mode) = mode {
            let mut taut_x = State::zeros();
            for i in 0..8 {
                taut_x[i] = r.f64()?;
            }
            let mut free = FreeState::zeros();
            for i in 0..10 {
                free[i] = r.f64()?;
            }
            let time = r.f64()?;
            let taut_step = get_opt(&mut r)?;
            let free_step = get_opt(&mut r)?;
            let settings = Settings {
                rtol: m.tolerance(),
                atol: m.tolerance(),
                ..Settings::default()
            };
            let mut plant = HybridPlant::new(m.params, taut_x, time, settings);
            plant.restore(&Snapshot {
                mode,
                taut: taut_x,
                free,
                time,
                taut_step,
                free_step,
            });
            m.plant = Some(plant);
        }
        if !r.is_empty() {
            return Err("serialized plant state has trailing bytes".into());
        }
        *self = m;
        Ok(())
    }
}
