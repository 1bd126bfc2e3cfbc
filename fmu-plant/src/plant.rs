//! Mapping between the FMI variables of `QuadLoadPlant.xml` and the hybrid plant.
//!
//! What must hold: every `fmi2Get*`/`fmi2Set*` goes through the generated variable enums
//! (`RealVariable`, `BooleanVariable`, ...) with an exhaustive `match` and no catch-all, so a
//! variable added to the XML and not handled here is a compile error; start values come from
//! the generated `START`; the FMU state's fields are listed once, in
//! [`PlantModel::state_fields`], for writing and reading.

use quadload_fmi_export::{
    Environment, Logger, Model, ModelError, Reader, StateError, StateFields, StateWriter,
    StepError, Tolerance,
};
use quadload_model_description::{ModelInfo, ValueType};
use quadload_physics::hybrid::{Mode, Snapshot};
use quadload_physics::integrator::Settings;
use quadload_physics::slack::{self, FreeState};
use quadload_physics::taut::{self, idx};
use quadload_physics::{HybridPlant, Input, Link, Params, State};

use crate::model_description::{
    BooleanVariable, IntegerVariable, RealVariable, StringVariable, MODEL, START,
};

fn not_settable(value_type: ValueType, value_reference: u32) -> ModelError {
    ModelError::NotSettable {
        value_type,
        value_reference,
    }
}

/// One plant instance.
#[derive(Clone, Debug)]
pub struct PlantModel {
    params: Params,
    tolerance: Tolerance,
    start_time: f64,
    x0: State,
    u: Input,
    /// Exists from `fmi2ExitInitializationMode` on.
    plant: Option<HybridPlant>,
}

impl PlantModel {
    /// A plant with the start values of the model description.
    pub fn with_start_values() -> Self {
        Self {
            params: Params {
                m_q: START.m_Q,
                m_l: START.m_L,
                l: START.l,
                j_q: START.J_Q,
                l_q: START.l_Q,
                g: START.g,
                link: if START.rigid_rod {
                    Link::RigidRod
                } else {
                    Link::Cable
                },
            },
            tolerance: Tolerance::new(START.rtol),
            start_time: 0.0,
            x0: State::from([
                START.y_L,
                START.z_L,
                START.phi_L,
                START.phi_Q,
                START.dy_L,
                START.dz_L,
                START.dphi_L,
                START.dphi_Q,
            ]),
            u: Input::new(START.F1, START.F2),
            plant: None,
        }
    }

    /// The integrator tolerance in force: the experiment's, else the `rtol` parameter.
    pub fn tolerance(&self) -> f64 {
        self.tolerance.in_force()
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

impl PlantModel {
    /// The FMU state's layout, listed once for writing and reading: the parameters, the
    /// experiment, the initial state and inputs, then the integrator's `snapshot` when the
    /// plant is initialized (after a mode byte: 0 none, 1 taut, 2 slack).
    fn state_fields(
        &mut self,
        snapshot: &mut Option<Snapshot>,
        fields: &mut impl StateFields,
    ) -> Result<(), StateError> {
        let p = &mut self.params;
        for value in [
            &mut p.m_q,
            &mut p.m_l,
            &mut p.l,
            &mut p.j_q,
            &mut p.l_q,
            &mut p.g,
            &mut self.tolerance.parameter,
            &mut self.start_time,
        ] {
            fields.f64(value)?;
        }
        let mut rigid_rod = p.link == Link::RigidRod;
        fields.bool(&mut rigid_rod)?;
        p.link = if rigid_rod {
            Link::RigidRod
        } else {
            Link::Cable
        };
        fields.optional_f64(&mut self.tolerance.experiment)?;
        fields.f64s(self.x0.as_mut_slice())?;
        fields.f64s(self.u.as_mut_slice())?;
        let mut mode_byte = match snapshot {
            None => 0,
            Some(s) if s.mode == Mode::Taut => 1,
            Some(_) => 2,
        };
        fields.u8(&mut mode_byte)?;
        let mode = match mode_byte {
            0 => None,
            1 => Some(Mode::Taut),
            2 => Some(Mode::Slack),
            other => {
                return Err(StateError::Invalid(format!(
                    "serialized plant has unknown mode {other}"
                )))
            }
        };
        let Some(mode) = mode else {
            *snapshot = None;
            return Ok(());
        };
        let s = snapshot.get_or_insert(Snapshot {
            mode,
            taut: State::zeros(),
            free: FreeState::zeros(),
            time: 0.0,
            taut_step: None,
            free_step: None,
        });
        s.mode = mode;
        fields.f64s(s.taut.as_mut_slice())?;
        fields.f64s(s.free.as_mut_slice())?;
        fields.f64(&mut s.time)?;
        fields.optional_f64(&mut s.taut_step)?;
        fields.optional_f64(&mut s.free_step)
    }
}

impl Model for PlantModel {
    fn info() -> &'static ModelInfo {
        &MODEL
    }

    fn instantiate(_env: &Environment, _log: &Logger) -> Result<Self, ModelError> {
        Ok(Self::with_start_values())
    }

    fn get_real(&mut self, vr: u32) -> Result<f64, ModelError> {
        use RealVariable as V;
        Ok(match V::try_from(vr)? {
            V::Y_L => self.state()[idx::Y_L],
            V::Z_L => self.state()[idx::Z_L],
            V::PHI_L => self.state()[idx::PHI_L],
            V::PHI_Q => self.state()[idx::PHI_Q],
            V::DY_L => self.state()[idx::DY_L],
            V::DZ_L => self.state()[idx::DZ_L],
            V::DPHI_L => self.state()[idx::DPHI_L],
            V::DPHI_Q => self.state()[idx::DPHI_Q],
            V::Y_Q => self.free_state()[slack::fidx::Y_Q],
            V::Z_Q => self.free_state()[slack::fidx::Z_Q],
            V::DY_Q => self.free_state()[slack::fidx::DY_Q],
            V::DZ_Q => self.free_state()[slack::fidx::DZ_Q],
            V::T => self.tension(),
            V::F1 => self.u[0],
            V::F2 => self.u[1],
            V::M_Q => self.params.m_q,
            V::M_L => self.params.m_l,
            V::L => self.params.l,
            V::J_Q => self.params.j_q,
            V::L_Q => self.params.l_q,
            V::G => self.params.g,
            V::RTOL => self.tolerance.parameter,
        })
    }

    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), ModelError> {
        use RealVariable as V;
        let variable = V::try_from(vr)?;
        let positive = || {
            if value > 0.0 {
                Ok(value)
            } else {
                Err(ModelError::Invalid(format!(
                    "{} = {value} must be > 0",
                    variable.name()
                )))
            }
        };
        match variable {
            // The initial state: outputs with initial="exact".
            V::Y_L => self.x0[idx::Y_L] = value,
            V::Z_L => self.x0[idx::Z_L] = value,
            V::PHI_L => self.x0[idx::PHI_L] = value,
            V::PHI_Q => self.x0[idx::PHI_Q] = value,
            V::DY_L => self.x0[idx::DY_L] = value,
            V::DZ_L => self.x0[idx::DZ_L] = value,
            V::DPHI_L => self.x0[idx::DPHI_L] = value,
            V::DPHI_Q => self.x0[idx::DPHI_Q] = value,
            V::F1 => self.set_input(0, value),
            V::F2 => self.set_input(1, value),
            V::M_Q => self.params.m_q = positive()?,
            V::M_L => self.params.m_l = positive()?,
            V::L => self.params.l = positive()?,
            V::J_Q => self.params.j_q = positive()?,
            V::L_Q => self.params.l_q = positive()?,
            V::G => self.params.g = value,
            V::RTOL => self.tolerance.parameter = value,
            V::Y_Q | V::Z_Q | V::DY_Q | V::DZ_Q | V::T => {
                return Err(not_settable(ValueType::Real, vr))
            }
        }
        Ok(())
    }

    fn get_integer(&mut self, vr: u32) -> Result<i32, ModelError> {
        match IntegerVariable::try_from(vr)? {}
    }

    fn set_integer(&mut self, vr: u32, _value: i32) -> Result<(), ModelError> {
        match IntegerVariable::try_from(vr)? {}
    }

    fn get_boolean(&mut self, vr: u32) -> Result<bool, ModelError> {
        Ok(match BooleanVariable::try_from(vr)? {
            BooleanVariable::CABLE_SLACK => self.plant.as_ref().is_some_and(|p| p.is_slack()),
            BooleanVariable::RIGID_ROD => self.params.link == Link::RigidRod,
        })
    }

    fn set_boolean(&mut self, vr: u32, value: bool) -> Result<(), ModelError> {
        match BooleanVariable::try_from(vr)? {
            BooleanVariable::RIGID_ROD => {
                self.params.link = if value { Link::RigidRod } else { Link::Cable };
                Ok(())
            }
            BooleanVariable::CABLE_SLACK => Err(not_settable(ValueType::Boolean, vr)),
        }
    }

    fn get_string(&mut self, vr: u32) -> Result<String, ModelError> {
        match StringVariable::try_from(vr)? {}
    }

    fn set_string(&mut self, vr: u32, _value: &str) -> Result<(), ModelError> {
        match StringVariable::try_from(vr)? {}
    }

    fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
    ) -> Result<(), ModelError> {
        self.tolerance.set_experiment(tolerance)?;
        self.start_time = start_time;
        Ok(())
    }

    fn exit_initialization(&mut self, log: &Logger) -> Result<(), ModelError> {
        self.params
            .validate()
            .map_err(|e| ModelError::Invalid(e.to_string()))?;
        let settings = Settings::with_tolerance(self.tolerance.checked()?);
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
        let mut snapshot = self.plant.as_ref().map(HybridPlant::snapshot);
        // Writing never fails; the copy only lends its fields to the one field list.
        let _ = self
            .clone()
            .state_fields(&mut snapshot, &mut StateWriter::new(out));
    }

    fn deserialize(&mut self, bytes: &[u8]) -> Result<(), ModelError> {
        let mut reader = Reader::new(bytes);
        let mut m = Self::with_start_values();
        let mut snapshot = None;
        m.state_fields(&mut snapshot, &mut reader)?;
        if let Some(snapshot) = &snapshot {
            // A restored running plant must be one that initialization would have accepted,
            // and its time and states numbers: no later step may be the first to find out.
            m.params
                .validate()
                .map_err(|e| ModelError::Invalid(format!("serialized plant state: {e}")))?;
            let not_finite = |values: &[f64]| values.iter().copied().find(|v| !v.is_finite());
            let field = if !snapshot.time.is_finite() {
                Some(format!("the time is {}", snapshot.time))
            } else if let Some(v) = not_finite(snapshot.taut.as_slice()) {
                Some(format!("a taut-mode state is {v}"))
            } else if let Some(v) = not_finite(snapshot.free.as_slice()) {
                Some(format!("a slack-mode state is {v}"))
            } else if let Some(v) = not_finite(m.u.as_slice()) {
                Some(format!("an input is {v}"))
            } else {
                m.tolerance.restored_error()
            };
            if let Some(field) = field {
                return Err(ModelError::Invalid(format!(
                    "serialized plant state: {field}"
                )));
            }
        }
        if let Some(snapshot) = snapshot {
            let settings = Settings::with_tolerance(m.tolerance());
            let mut plant = HybridPlant::new(m.params, snapshot.taut, snapshot.time, settings);
            plant.restore(&snapshot);
            m.plant = Some(plant);
        }
        if !reader.is_empty() {
            return Err(StateError::TrailingBytes("plant").into());
        }
        *self = m;
        Ok(())
    }
}
