//! Mapping between the FMI variables of `QuadLoadPlant.xml` and the hybrid plant (for
//! Co-Simulation) or the link-coordinate flight (for Model Exchange, `crate::exchange`).
//!
//! What must hold: every `fmi2Get*`/`fmi2Set*` goes through the generated variable enums
//! (`RealVariable`, `BooleanVariable`, ...) with an exhaustive `match` and no catch-all, so a
//! variable added to the XML and not handled here is a compile error; start values come from
//! the generated `START`; the FMU state's fields are listed once, in
//! [`PlantModel::state_fields`], for writing and reading.

use quadload_fmi_export::{
    first_non_finite, Environment, Interface, Logger, Model, ModelError, Reader, StateError,
    StateFields, StateWriter, StepError, Tolerance,
};
use quadload_model_description::{ModelInfo, ValueType};
use quadload_physics::hybrid::{Mode, Snapshot};
use quadload_physics::integrator::Settings;
use quadload_physics::link_coordinates::{self as link, LinkState};
use quadload_physics::slack::{self, FreeState};
use quadload_physics::taut::{self, idx};
use quadload_physics::{Forces, HybridPlant, Input, Link, Params, State};

use crate::model_description::{
    BooleanVariable, IntegerVariable, RealVariable, StringVariable, MODEL, START,
};
use crate::values::{self, JacobianCache, LinkFlight};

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
    /// The external forces `F_Ly, F_Lz, F_Qy, F_Qz`: inputs, held as the thrusts are.
    forces: Forces,
    interface: Interface,
    /// Exists from `fmi2ExitInitializationMode` on, for Co-Simulation.
    plant: Option<HybridPlant>,
    /// Exists from `fmi2ExitInitializationMode` on, for Model Exchange.
    flight: Option<LinkFlight>,
    /// The Jacobian at the last point a directional derivative was asked for.
    jacobian: JacobianCache,
}

impl PlantModel {
    /// A plant with the start values of the model description, for Co-Simulation.
    pub fn with_start_values() -> Self {
        Self::for_interface(Interface::CoSimulation)
    }

    /// A plant with the start values of the model description.
    pub fn for_interface(interface: Interface) -> Self {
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
            forces: Forces::new(START.F_Ly, START.F_Lz, START.F_Qy, START.F_Qz),
            interface,
            plant: None,
            flight: None,
            jacobian: JacobianCache::default(),
        }
    }

    pub fn params(&self) -> &Params {
        &self.params
    }

    pub fn input(&self) -> Input {
        self.u
    }

    /// The external forces held now.
    pub fn forces(&self) -> Forces {
        self.forces
    }

    pub(crate) fn link_flight_mut(&mut self) -> Option<&mut LinkFlight> {
        self.flight.as_mut()
    }

    /// The current point in link coordinates: mode, states, inputs (thrusts and forces).
    /// Before initialization the initial state, taut.
    pub fn link_point(&self) -> (Mode, LinkState, Input, Forces) {
        let (mode, w) = match (&self.flight, &self.plant) {
            (Some(f), _) => (f.mode, f.w),
            (None, Some(p)) if p.is_slack() => (Mode::Slack, link::from_free(&p.free_state())),
            (None, Some(p)) => (Mode::Taut, link::from_taut(&self.params, &p.state())),
            (None, None) => (Mode::Taut, link::from_taut(&self.params, &self.x0)),
        };
        (mode, w, self.u, self.forces)
    }

    /// The integrator tolerance in force: the experiment's, else the `rtol` parameter.
    pub fn tolerance(&self) -> f64 {
        self.tolerance.in_force()
    }

    pub fn plant(&self) -> Option<&HybridPlant> {
        self.plant.as_ref()
    }

    fn free_state(&self) -> FreeState {
        match (&self.flight, &self.plant) {
            (Some(f), _) => link::to_free(&f.w),
            (None, Some(p)) => p.free_state(),
            (None, None) => slack::from_taut(&self.params, &self.x0),
        }
    }

    fn state(&self) -> State {
        match (&self.flight, &self.plant) {
            (Some(f), _) => link::taut_part(&f.w),
            (None, Some(p)) => p.state(),
            (None, None) => self.x0,
        }
    }

    fn tension(&self) -> f64 {
        match (&self.flight, &self.plant) {
            (Some(f), _) if f.mode == Mode::Slack => 0.0,
            (Some(f), _) => {
                taut::forced_tension(&self.params, &link::taut_part(&f.w), &self.u, &self.forces)
            }
            (None, Some(p)) => p.tension(&self.u),
            (None, None) => taut::forced_tension(&self.params, &self.x0, &self.u, &self.forces),
        }
    }

    fn is_slack(&self) -> bool {
        match (&self.flight, &self.plant) {
            (Some(f), _) => f.mode == Mode::Slack,
            (None, Some(p)) => p.is_slack(),
            (None, None) => false,
        }
    }

    /// A link-coordinate quantity (`r`, `dr`, a derivative) at the current point.
    fn link_real(&self, v: RealVariable) -> f64 {
        let (mode, w, u, f) = self.link_point();
        values::real_generic::<f64>(&self.params, v, mode, &w.into(), &u.into(), &f.into())
            .unwrap_or(f64::NAN)
    }

    fn set_input(&mut self, index: usize, value: f64) {
        self.u[index] = value;
        self.settle_mode();
    }

    fn set_force(&mut self, index: usize, value: f64) {
        self.forces[index] = value;
        if let Some(p) = &mut self.plant {
            p.set_forces(self.forces);
        }
        self.settle_mode();
    }

    /// The mode follows the inputs at once, so that T and cable_slack are consistent with
    /// what the master reads before the next step.
    fn settle_mode(&mut self) {
        if let Some(p) = &mut self.plant {
            p.settle_mode(&self.u);
        }
    }
}

impl PlantModel {
    /// The FMU state's layout, listed once for writing and reading: the parameters, the
    /// experiment, the initial state and inputs (thrusts, then forces), then what runs when the plant is initialized
    /// (after a mode byte: 0 none; 1 taut, 2 slack: the Co-Simulation integrator's snapshot;
    /// 3 taut, 4 slack: the Model Exchange flight's time and continuous states).
    fn state_fields(
        &mut self,
        running: &mut Option<Running>,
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
        fields.f64s(self.forces.as_mut_slice())?;
        let mut mode_byte = match running {
            None => 0,
            Some(Running::CoSimulation(s)) if s.mode == Mode::Taut => 1,
            Some(Running::CoSimulation(_)) => 2,
            Some(Running::ModelExchange(f)) if f.mode == Mode::Taut => 3,
            Some(Running::ModelExchange(_)) => 4,
        };
        fields.u8(&mut mode_byte)?;
        let mode = match mode_byte {
            0 => {
                *running = None;
                return Ok(());
            }
            1 | 3 => Mode::Taut,
            2 | 4 => Mode::Slack,
            other => {
                return Err(StateError::Invalid(format!(
                    "serialized plant has unknown mode {other}"
                )))
            }
        };
        if mode_byte >= 3 {
            if !matches!(running, Some(Running::ModelExchange(_))) {
                *running = Some(Running::ModelExchange(LinkFlight {
                    time: 0.0,
                    mode,
                    w: LinkState::zeros(),
                }));
            }
            let Some(Running::ModelExchange(f)) = running else {
                unreachable!("set just above")
            };
            f.mode = mode;
            fields.f64(&mut f.time)?;
            return fields.f64s(f.w.as_mut_slice());
        }
        if !matches!(running, Some(Running::CoSimulation(_))) {
            *running = Some(Running::CoSimulation(Snapshot {
                mode,
                taut: State::zeros(),
                free: FreeState::zeros(),
                time: 0.0,
                taut_step: None,
                free_step: None,
            }));
        }
        let Some(Running::CoSimulation(s)) = running else {
            unreachable!("set just above")
        };
        s.mode = mode;
        fields.f64s(s.taut.as_mut_slice())?;
        fields.f64s(s.free.as_mut_slice())?;
        fields.f64(&mut s.time)?;
        fields.optional_f64(&mut s.taut_step)?;
        fields.optional_f64(&mut s.free_step)
    }

    /// What a restored running plant holds that initialization could not have made, named;
    /// `None` when it holds nothing such.
    fn restored_field_error(&self, running: &Running) -> Option<String> {
        if let Err(e) = self.params.validate() {
            return Some(e.to_string());
        }
        let not_finite = |values: &[f64]| values.iter().copied().find(|v| !v.is_finite());
        let (time, interface) = match running {
            Running::CoSimulation(s) => (s.time, Interface::CoSimulation),
            Running::ModelExchange(f) => (f.time, Interface::ModelExchange),
        };
        if interface != self.interface {
            return Some(format!(
                "it was saved by a {} instance; this instance was instantiated for {}",
                interface.name(),
                self.interface.name()
            ));
        }
        if !time.is_finite() {
            return Some(format!("the time is {time}"));
        }
        if let Some(v) = not_finite(self.u.as_slice()) {
            return Some(format!("an input is {v}"));
        }
        if let Some((name, v)) = first_non_finite(&taut::FORCE_NAMES, self.forces.as_slice()) {
            return Some(format!("the input {name} is {v}"));
        }
        match running {
            Running::CoSimulation(s) => {
                if let Some(v) = not_finite(s.taut.as_slice()) {
                    return Some(format!("a taut-mode state is {v}"));
                }
                if let Some(v) = not_finite(s.free.as_slice()) {
                    return Some(format!("a slack-mode state is {v}"));
                }
            }
            Running::ModelExchange(f) => {
                if let Some((name, v)) = first_non_finite(&link::STATE_NAMES, f.w.as_slice()) {
                    return Some(format!("the continuous state {name} is {v}"));
                }
            }
        }
        self.tolerance.restored_error()
    }
}

/// What an FMU state keeps of a running plant: the Co-Simulation integrator's snapshot, or
/// the Model Exchange flight.
enum Running {
    CoSimulation(Snapshot),
    ModelExchange(LinkFlight),
}

impl Model for PlantModel {
    fn info() -> &'static ModelInfo {
        &MODEL
    }

    fn instantiate(env: &Environment, _log: &Logger) -> Result<Self, ModelError> {
        Ok(Self::for_interface(env.interface))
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
            v @ (V::R
            | V::DR
            | V::DER_Y_L_
            | V::DER_Z_L_
            | V::DER_PHI_L_
            | V::DER_PHI_Q_
            | V::DER_DY_L_
            | V::DER_DZ_L_
            | V::DER_DPHI_L_
            | V::DER_DPHI_Q_
            | V::DER_R_
            | V::DER_DR_) => self.link_real(v),
            V::F1 => self.u[0],
            V::F2 => self.u[1],
            V::F_LY => self.forces[0],
            V::F_LZ => self.forces[1],
            V::F_QY => self.forces[2],
            V::F_QZ => self.forces[3],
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
            V::F_LY => self.set_force(0, value),
            V::F_LZ => self.set_force(1, value),
            V::F_QY => self.set_force(2, value),
            V::F_QZ => self.set_force(3, value),
            V::M_Q => self.params.m_q = positive()?,
            V::M_L => self.params.m_l = positive()?,
            V::L => self.params.l = positive()?,
            V::J_Q => self.params.j_q = positive()?,
            V::L_Q => self.params.l_q = positive()?,
            V::G => self.params.g = value,
            V::RTOL => self.tolerance.parameter = value,
            V::Y_Q
            | V::Z_Q
            | V::DY_Q
            | V::DZ_Q
            | V::T
            | V::R
            | V::DR
            | V::DER_Y_L_
            | V::DER_Z_L_
            | V::DER_PHI_L_
            | V::DER_PHI_Q_
            | V::DER_DY_L_
            | V::DER_DZ_L_
            | V::DER_DPHI_L_
            | V::DER_DPHI_Q_
            | V::DER_R_
            | V::DER_DR_ => return Err(not_settable(ValueType::Real, vr)),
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
            BooleanVariable::CABLE_SLACK => self.is_slack(),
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
        match self.interface {
            Interface::CoSimulation => {
                let settings = Settings::with_tolerance(self.tolerance.checked()?);
                let mut plant = HybridPlant::new(self.params, self.x0, self.start_time, settings);
                plant.set_forces(self.forces);
                plant.settle_mode(&self.u);
                self.plant = Some(plant);
            }
            // The host's solver integrates; the tolerance is its own.
            Interface::ModelExchange => {
                let w = link::from_taut(&self.params, &self.x0);
                self.flight = Some(LinkFlight::start(
                    &self.params,
                    w,
                    self.start_time,
                    (&self.u, &self.forces),
                ));
            }
        }
        if self.is_slack() {
            log.event("the cable is slack from the start: the initial inputs push the quadrotor toward the load");
        }
        Ok(())
    }

    fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Result<(), ModelError> {
        let (mode, w, u, f) = self.link_point();
        values::directional_derivative(
            &self.params,
            (mode, &w, &u, &f),
            &mut self.jacobian,
            unknowns,
            knowns,
            seed,
            sensitivity,
        )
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
        let mut running = match (&self.plant, &self.flight) {
            (Some(plant), _) => Some(Running::CoSimulation(plant.snapshot())),
            (None, Some(flight)) => Some(Running::ModelExchange(*flight)),
            (None, None) => None,
        };
        // Writing never fails; the copy only lends its fields to the one field list.
        let _ = self
            .clone()
            .state_fields(&mut running, &mut StateWriter::new(out));
    }

    fn deserialize(&mut self, bytes: &[u8]) -> Result<(), ModelError> {
        let mut reader = Reader::new(bytes);
        let mut m = Self::for_interface(self.interface);
        let mut running = None;
        m.state_fields(&mut running, &mut reader)?;
        if let Some(running) = &running {
            // A restored running plant must be one that initialization would have accepted,
            // and its time and states numbers: no later step may be the first to find out.
            if let Some(field) = m.restored_field_error(running) {
                return Err(ModelError::Invalid(format!(
                    "serialized plant state: {field}"
                )));
            }
        }
        match running {
            Some(Running::CoSimulation(snapshot)) => {
                let settings = Settings::with_tolerance(m.tolerance());
                let mut plant = HybridPlant::new(m.params, snapshot.taut, snapshot.time, settings);
                plant.restore(&snapshot);
                plant.set_forces(m.forces);
                m.plant = Some(plant);
            }
            Some(Running::ModelExchange(flight)) => m.flight = Some(flight),
            None => {}
        }
        if !reader.is_empty() {
            return Err(StateError::TrailingBytes("plant").into());
        }
        *self = m;
        Ok(())
    }
}
