//! The plant FMU's model, once for every vehicle: [`PlantModel<V, NX, NU>`] maps the FMI calls
//! onto the roles of the vehicle's variables ([`PlantVehicle`]) and onto its [`Flight`].
//!
//! What must hold:
//!
//! - nothing here names a vehicle's variables, states or parameters: every value reference
//!   goes through the vehicle's roles;
//! - the parameters are valid at all times: every write is checked by `Vehicle::validate`
//!   before it is kept, so a refusal names the parameter and its range and leaves the instance
//!   as it was;
//! - the FMU state's fields are listed once, in [`PlantModel::state_fields`], for writing and
//!   reading, and a restored state is refused unless every field is one the `fmi2Set*` calls,
//!   initialization and steps could have produced (valid parameters and tolerance, a finite
//!   start time, initial state and inputs, and what the flight checks of itself).

use nalgebra::SVector;
use quadload_fmi_export::{
    first_non_finite, Environment, Interface, Logger, Model, ModelError, Reader, StateError,
    StateFields, StateWriter, StepError,
};
use quadload_model_description::{ModelInfo, ValueType};
use quadload_physics::vehicle::Parameter;

use crate::vehicle::{Flight, PlantVehicle, Point, RealRole, Setup};

pub(crate) fn not_settable(value_type: ValueType, value_reference: u32) -> ModelError {
    ModelError::NotSettable {
        value_type,
        value_reference,
    }
}

/// What an FMU state keeps of a running plant.
type Saved<V, const NX: usize, const NU: usize> =
    <<V as PlantVehicle<NX, NU>>::Flight as Flight<V, NX, NU>>::Saved;

/// One plant instance.
#[derive(Clone, Debug)]
pub struct PlantModel<V: PlantVehicle<NX, NU>, const NX: usize, const NU: usize> {
    pub(crate) setup: Setup<V>,
    /// The initial state (the outputs with initial="exact").
    pub(crate) initial_state: SVector<f64, NX>,
    pub(crate) inputs: V::Inputs,
    interface: Interface,
    /// Exists from `fmi2ExitInitializationMode` on.
    pub(crate) flight: Option<V::Flight>,
    cache: V::Cache,
}

impl<V: PlantVehicle<NX, NU>, const NX: usize, const NU: usize> PlantModel<V, NX, NU> {
    /// A plant with the start values of the model description, for Co-Simulation.
    pub fn with_start_values() -> Self {
        Self::for_interface(Interface::CoSimulation)
    }

    /// A plant with the start values of the model description.
    pub fn for_interface(interface: Interface) -> Self {
        let (setup, initial_state, inputs) = V::start();
        Self {
            setup,
            initial_state,
            inputs,
            interface,
            flight: None,
            cache: V::Cache::default(),
        }
    }

    pub fn params(&self) -> &V {
        &self.setup.params
    }

    /// The inputs held now (the vehicle's own, then its disturbances).
    pub fn inputs(&self) -> &V::Inputs {
        &self.inputs
    }

    /// The integrator tolerance in force: the experiment's, else the `rtol` parameter.
    pub fn tolerance(&self) -> f64 {
        self.setup.tolerance.in_force()
    }

    /// The current state: the flight's once initialized, else the initial state.
    pub fn state(&self) -> SVector<f64, NX> {
        self.flight
            .as_ref()
            .map_or(self.initial_state, |f| f.state())
    }

    pub fn flight(&self) -> Option<&V::Flight> {
        self.flight.as_ref()
    }

    pub(crate) fn point(&self) -> Point<'_, V, NX, NU> {
        Point {
            setup: &self.setup,
            initial_state: &self.initial_state,
            inputs: &self.inputs,
            flight: self.flight.as_ref(),
        }
    }

    /// Keeps the parameter only if the parameters stay valid: the current ones always are,
    /// so an error names the parameter just written.
    fn set_parameter(&mut self, which: Parameter, value: f64) -> Result<(), ModelError> {
        let mut params = self.setup.params;
        let field = params.parameter_mut(which).ok_or_else(|| {
            ModelError::Invalid(format!("the {} has no parameter {}", V::NOUN, which.name()))
        })?;
        *field = value;
        params
            .validate()
            .map_err(|e| ModelError::Invalid(e.to_string()))?;
        self.setup.params = params;
        Ok(())
    }

    /// The FMU state's layout, listed once for writing and reading: the vehicle's parameters
    /// in its order, `rtol`, what else the vehicle keeps of its setup, the experiment's
    /// tolerance, the initial state and the inputs, then the flight's fields.
    fn state_fields(
        setup: &mut Setup<V>,
        (initial_state, inputs): (&mut SVector<f64, NX>, &mut V::Inputs),
        saved: &mut Option<Saved<V, NX, NU>>,
        fields: &mut impl StateFields,
    ) -> Result<(), StateError> {
        for &which in V::PARAMETERS {
            if let Some(value) = setup.params.parameter_mut(which) {
                fields.f64(value)?;
            }
        }
        fields.f64(&mut setup.tolerance.parameter)?;
        V::setup_extra_fields(setup, fields)?;
        fields.optional_f64(&mut setup.tolerance.experiment)?;
        fields.f64s(initial_state.as_mut_slice())?;
        fields.f64s(inputs.as_mut())?;
        V::Flight::saved_fields(saved, fields)
    }

    /// Why a restored model is not one that `fmi2Set*`, initialization and steps could have
    /// made, naming the field; `None` when it is.
    fn restored_field_error(&self, saved: Option<&Saved<V, NX, NU>>) -> Option<String> {
        if let Err(e) = self.setup.params.validate() {
            return Some(e.to_string());
        }
        if let Some(e) = self.setup.tolerance.restored_error() {
            return Some(e);
        }
        if !self.setup.start_time.is_finite() {
            return Some(format!("the start time is {}", self.setup.start_time));
        }
        if let Some((name, v)) = first_non_finite(&V::STATE_NAMES, self.initial_state.as_slice()) {
            return Some(format!("the initial state {name} is {v}"));
        }
        if let Some((name, v)) = first_non_finite(V::INPUTS, self.inputs.as_ref()) {
            return Some(format!("the input {name} is {v}"));
        }
        V::Flight::restored_error(saved?, self.interface)
    }

    /// One Co-Simulation step, or with `stop_at_event` one up to the vehicle's first event
    /// inside it (its time returned).
    fn step(
        &mut self,
        t: f64,
        h: f64,
        log: &Logger,
        stop_at_event: bool,
    ) -> Result<Option<f64>, StepError> {
        let flight = self
            .flight
            .as_mut()
            .ok_or_else(|| StepError::Error(format!("the {} is not initialized", V::NOUN)))?;
        let (params, inputs) = (&self.setup.params, &self.inputs);
        if stop_at_event {
            flight.advance_until_event(params, t, h, inputs, log)
        } else {
            flight.advance(params, t, h, inputs, log).map(|()| None)
        }
    }
}

impl<V: PlantVehicle<NX, NU>, const NX: usize, const NU: usize> Model for PlantModel<V, NX, NU> {
    fn info() -> &'static ModelInfo {
        V::info()
    }

    fn instantiate(env: &Environment, _log: &Logger) -> Result<Self, ModelError> {
        Ok(Self::for_interface(env.interface))
    }

    fn get_real(&mut self, vr: u32) -> Result<f64, ModelError> {
        Ok(match V::real_role(vr)? {
            RealRole::State(i) => self.state()[i],
            RealRole::Input(i) => self.inputs.as_ref()[i],
            RealRole::Parameter(which) => {
                *self.setup.params.parameter_mut(which).ok_or_else(|| {
                    ModelError::Invalid(format!("the {} has no {}", V::NOUN, which.name()))
                })?
            }
            RealRole::Tolerance => self.setup.tolerance.parameter,
            RealRole::Output(which) => V::output(which, &self.point()),
        })
    }

    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), ModelError> {
        match V::real_role(vr)? {
            RealRole::State(i) => self.initial_state[i] = value,
            RealRole::Input(i) => {
                self.inputs.as_mut()[i] = value;
                if let Some(flight) = &mut self.flight {
                    flight.inputs_changed(&self.inputs);
                }
            }
            RealRole::Parameter(which) => self.set_parameter(which, value)?,
            // The export layer has checked the declared range [1e-14, 0.1].
            RealRole::Tolerance => self.setup.tolerance.parameter = value,
            RealRole::Output(_) => return Err(not_settable(ValueType::Real, vr)),
        }
        Ok(())
    }

    fn get_integer(&mut self, vr: u32) -> Result<i32, ModelError> {
        match V::integer_role(vr)? {}
    }

    fn set_integer(&mut self, vr: u32, _value: i32) -> Result<(), ModelError> {
        match V::integer_role(vr)? {}
    }

    fn get_boolean(&mut self, vr: u32) -> Result<bool, ModelError> {
        V::get_boolean(vr, &self.point())
    }

    fn set_boolean(&mut self, vr: u32, value: bool) -> Result<(), ModelError> {
        V::set_boolean(vr, value, &mut self.setup)
    }

    fn get_string(&mut self, vr: u32) -> Result<String, ModelError> {
        match V::string_role(vr)? {}
    }

    fn set_string(&mut self, vr: u32, _value: &str) -> Result<(), ModelError> {
        match V::string_role(vr)? {}
    }

    fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
    ) -> Result<(), ModelError> {
        self.setup.tolerance.set_experiment(tolerance)?;
        self.setup.start_time = start_time;
        Ok(())
    }

    fn exit_initialization(&mut self, log: &Logger) -> Result<(), ModelError> {
        // They hold by construction (every write is checked); checked again because a
        // flight must never start from anything else.
        self.setup
            .params
            .validate()
            .map_err(|e| ModelError::Invalid(e.to_string()))?;
        self.flight = Some(V::Flight::start(
            &self.setup,
            &self.initial_state,
            &self.inputs,
            self.interface,
            log,
        )?);
        Ok(())
    }

    fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Result<(), ModelError> {
        let mut cache = std::mem::take(&mut self.cache);
        let result = V::directional_derivative(
            &self.point(),
            &mut cache,
            unknowns,
            knowns,
            seed,
            sensitivity,
        );
        self.cache = cache;
        result
    }

    fn do_step(&mut self, t: f64, h: f64, log: &Logger) -> Result<(), StepError> {
        self.step(t, h, log, false).map(|_| ())
    }

    fn do_step_until_event(
        &mut self,
        t: f64,
        h: f64,
        log: &Logger,
    ) -> Result<Option<f64>, StepError> {
        self.step(t, h, log, true)
    }

    fn serialize(&self, out: &mut Vec<u8>) {
        let mut saved = self.flight.as_ref().map(Flight::save);
        // Writing never fails; the copies only lend their fields to the one field list.
        let (mut setup, mut initial_state, mut inputs) =
            (self.setup, self.initial_state, self.inputs);
        let _ = Self::state_fields(
            &mut setup,
            (&mut initial_state, &mut inputs),
            &mut saved,
            &mut StateWriter::new(out),
        );
    }

    fn deserialize(&mut self, bytes: &[u8]) -> Result<(), ModelError> {
        let mut reader = Reader::new(bytes);
        let mut m = Self::for_interface(self.interface);
        let mut saved = None;
        Self::state_fields(
            &mut m.setup,
            (&mut m.initial_state, &mut m.inputs),
            &mut saved,
            &mut reader,
        )?;
        if !reader.is_empty() {
            return Err(StateError::TrailingBytes(V::NOUN).into());
        }
        if let Some(field) = m.restored_field_error(saved.as_ref()) {
            return Err(ModelError::Invalid(format!(
                "serialized {} state: {field}",
                V::NOUN
            )));
        }
        m.flight = saved.map(|s| V::Flight::restore(s, &m.setup, &m.inputs));
        *self = m;
        Ok(())
    }
}
