//! Mapping between the FMI variables of `QuadrotorPlant.xml` and the plain planar quadrotor
//! of `quadload_physics::quadrotor`.
//!
//! What must hold:
//!
//! - every `fmi2Get*`/`fmi2Set*` goes through the generated variable enums (`RealVariable`,
//!   ...) with an exhaustive `match` and no catch-all, so a variable added to the XML and not
//!   handled here is a compile error; start values come from the generated `START`;
//! - the equations are the physics core's ([`Vehicle::derivative`] of [`QuadrotorParams`]),
//!   integrated over each communication step by its adaptive Dormand-Prince 5(4)
//!   ([`Dopri5`]) with `rtol = atol =` the tolerance in force, the inputs held;
//! - the parameters are valid at all times: every write is checked by
//!   [`QuadrotorParams::validate`] before it is kept, so a refusal names the parameter and
//!   its range and leaves the instance as it was;
//! - the FMU state's fields are listed once, in [`QuadrotorModel::state_fields`], for
//!   writing and reading, and a restored state is refused unless every field is one the
//!   `fmi2Set*` calls and initialization could have produced (valid parameters, a tolerance
//!   in (0, 1), finite states and inputs, a positive finite remembered step size).

use nalgebra::Vector2;
use quadload_fmi_export::{
    first_non_finite, Environment, Logger, Model, ModelError, Reader, StateError, StateFields,
    StateWriter, StepError, Tolerance,
};
use quadload_model_description::{ModelInfo, ValueType};
use quadload_physics::integrator::{Dopri5, Settings, Stop};
use quadload_physics::quadrotor::{idx, QuadrotorParams, QuadrotorState};
use quadload_physics::Vehicle;

use crate::model_description::{
    BooleanVariable, IntegerVariable, RealVariable, StringVariable, MODEL, START,
};

/// The rotor thrusts `[F1, F2]` (N).
type Thrusts = Vector2<f64>;

fn not_settable(value_type: ValueType, value_reference: u32) -> ModelError {
    ModelError::NotSettable {
        value_type,
        value_reference,
    }
}

/// A flight in progress, from `fmi2ExitInitializationMode` on.
#[derive(Clone, Debug)]
struct Flight {
    state: QuadrotorState,
    solver: Dopri5<6>,
}

/// What an FMU state keeps of a [`Flight`]: its state and the step size the integrator will
/// try first (the rest of the integrator follows from the tolerance).
#[derive(Clone, Copy, Debug, PartialEq)]
struct FlightFields {
    state: QuadrotorState,
    next_step: Option<f64>,
}

impl Flight {
    fn fields(&self) -> FlightFields {
        FlightFields {
            state: self.state,
            next_step: self.solver.next_step_size(),
        }
    }
}

/// One quadrotor instance.
#[derive(Clone, Debug)]
pub struct QuadrotorModel {
    params: QuadrotorParams,
    tolerance: Tolerance,
    /// The initial state (the outputs with initial="exact").
    initial_state: QuadrotorState,
    thrusts: Thrusts,
    /// Exists from `fmi2ExitInitializationMode` on.
    flight: Option<Flight>,
}

impl QuadrotorModel {
    /// A quadrotor with the start values of the model description.
    pub fn with_start_values() -> Self {
        Self {
            params: QuadrotorParams {
                m_q: START.m_Q,
                j_q: START.J_Q,
                l_q: START.l_Q,
                g: START.g,
            },
            tolerance: Tolerance::new(START.rtol),
            initial_state: QuadrotorState::from([
                START.y, START.z, START.phi, START.dy, START.dz, START.dphi,
            ]),
            thrusts: Thrusts::new(START.F1, START.F2),
            flight: None,
        }
    }

    pub fn params(&self) -> &QuadrotorParams {
        &self.params
    }

    /// The integrator tolerance in force: the experiment's, else the `rtol` parameter.
    pub fn tolerance(&self) -> f64 {
        self.tolerance.in_force()
    }

    /// The current state: the flight's once initialized, else the initial state.
    pub fn state(&self) -> QuadrotorState {
        match &self.flight {
            Some(f) => f.state,
            None => self.initial_state,
        }
    }

    /// The collective thrust `F` and the pitching moment `M` of the current inputs.
    pub fn thrust_and_moment(&self) -> (f64, f64) {
        self.params
            .thrust_and_moment(&[self.thrusts[0], self.thrusts[1]])
    }

    /// Keeps the parameters `edit` makes only if they are valid: the current ones always
    /// are, so an error names the parameter just written.
    fn set_parameter(&mut self, edit: impl FnOnce(&mut QuadrotorParams)) -> Result<(), ModelError> {
        let mut params = self.params;
        edit(&mut params);
        params
            .validate()
            .map_err(|e| ModelError::Invalid(e.to_string()))?;
        self.params = params;
        Ok(())
    }

    /// The FMU state's layout, listed once for writing and reading: the parameters, the
    /// experiment's tolerance, the initial state and the inputs, then a byte (0: not
    /// initialized, 1: flying) and, when flying, the flight's `state` and next step size.
    fn state_fields(
        &mut self,
        flight: &mut Option<FlightFields>,
        fields: &mut impl StateFields,
    ) -> Result<(), StateError> {
        let p = &mut self.params;
        for value in [
            &mut p.m_q,
            &mut p.j_q,
            &mut p.l_q,
            &mut p.g,
            &mut self.tolerance.parameter,
        ] {
            fields.f64(value)?;
        }
        fields.optional_f64(&mut self.tolerance.experiment)?;
        fields.f64s(self.initial_state.as_mut_slice())?;
        fields.f64s(self.thrusts.as_mut_slice())?;
        // A byte checked for both values rather than `StateFields::bool`, which reads any
        // byte but 1 as false.
        let mut flying = u8::from(flight.is_some());
        fields.u8(&mut flying)?;
        match flying {
            0 => {
                *flight = None;
                Ok(())
            }
            1 => {
                let f = flight.get_or_insert(FlightFields {
                    state: QuadrotorState::zeros(),
                    next_step: None,
                });
                fields.f64s(f.state.as_mut_slice())?;
                fields.optional_f64(&mut f.next_step)
            }
            other => Err(StateError::Invalid(format!(
                "serialized quadrotor state has flight byte {other}, expected 0 or 1"
            ))),
        }
    }

    /// Why a restored model is not one that `fmi2Set*` and initialization could have made,
    /// naming the field; `None` when it is.
    fn restored_field_error(&self, flight: Option<&FlightFields>) -> Option<String> {
        if let Err(e) = self.params.validate() {
            return Some(e.to_string());
        }
        if let Some(e) = self.tolerance.restored_error() {
            return Some(e);
        }
        let states = QuadrotorParams::STATE_NAMES;
        if let Some((name, v)) = first_non_finite(&states, self.initial_state.as_slice()) {
            return Some(format!("the initial state {name} is {v}"));
        }
        if let Some((name, v)) =
            first_non_finite(&QuadrotorParams::INPUT_NAMES, self.thrusts.as_slice())
        {
            return Some(format!("the input {name} is {v}"));
        }
        let f = flight?;
        if let Some((name, v)) = first_non_finite(&states, f.state.as_slice()) {
            return Some(format!("the state {name} is {v}"));
        }
        match f.next_step {
            Some(h) if !(h.is_finite() && h > 0.0) => Some(format!(
                "the integrator's next step size is {h}, expected a finite number > 0"
            )),
            _ => None,
        }
    }
}

impl Model for QuadrotorModel {
    fn info() -> &'static ModelInfo {
        &MODEL
    }

    fn instantiate(_env: &Environment, _log: &Logger) -> Result<Self, ModelError> {
        Ok(Self::with_start_values())
    }

    fn get_real(&mut self, vr: u32) -> Result<f64, ModelError> {
        use RealVariable as V;
        Ok(match V::try_from(vr)? {
            V::Y => self.state()[idx::Y],
            V::Z => self.state()[idx::Z],
            V::PHI => self.state()[idx::PHI],
            V::DY => self.state()[idx::DY],
            V::DZ => self.state()[idx::DZ],
            V::DPHI => self.state()[idx::DPHI],
            V::F => self.thrust_and_moment().0,
            V::M => self.thrust_and_moment().1,
            V::F1 => self.thrusts[0],
            V::F2 => self.thrusts[1],
            V::M_Q => self.params.m_q,
            V::J_Q => self.params.j_q,
            V::L_Q => self.params.l_q,
            V::G => self.params.g,
            V::RTOL => self.tolerance.parameter,
        })
    }

    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), ModelError> {
        use RealVariable as V;
        match V::try_from(vr)? {
            // The initial state: outputs with initial="exact".
            V::Y => self.initial_state[idx::Y] = value,
            V::Z => self.initial_state[idx::Z] = value,
            V::PHI => self.initial_state[idx::PHI] = value,
            V::DY => self.initial_state[idx::DY] = value,
            V::DZ => self.initial_state[idx::DZ] = value,
            V::DPHI => self.initial_state[idx::DPHI] = value,
            V::F1 => self.thrusts[0] = value,
            V::F2 => self.thrusts[1] = value,
            V::M_Q => self.set_parameter(|p| p.m_q = value)?,
            V::J_Q => self.set_parameter(|p| p.j_q = value)?,
            V::L_Q => self.set_parameter(|p| p.l_q = value)?,
            V::G => self.set_parameter(|p| p.g = value)?,
            // The export layer has checked the declared range [1e-14, 0.1].
            V::RTOL => self.tolerance.parameter = value,
            V::F | V::M => return Err(not_settable(ValueType::Real, vr)),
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
        match BooleanVariable::try_from(vr)? {}
    }

    fn set_boolean(&mut self, vr: u32, _value: bool) -> Result<(), ModelError> {
        match BooleanVariable::try_from(vr)? {}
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
        _start_time: f64,
    ) -> Result<(), ModelError> {
        self.tolerance.set_experiment(tolerance)
    }

    fn exit_initialization(&mut self, log: &Logger) -> Result<(), ModelError> {
        // Both hold by construction (every write is checked); checked again because a
        // flight must never start from anything else.
        self.params
            .validate()
            .map_err(|e| ModelError::Invalid(e.to_string()))?;
        let tolerance = self.tolerance.checked()?;
        if log.events_enabled() {
            log.event(&format!(
                "initialized: Dormand-Prince 5(4) with rtol = atol = {tolerance:e} (from {})",
                self.tolerance.source()
            ));
        }
        self.flight = Some(Flight {
            state: self.initial_state,
            solver: Dopri5::new(Settings::with_tolerance(tolerance)),
        });
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, log: &Logger) -> Result<(), StepError> {
        let (params, thrusts) = (self.params, self.thrusts);
        let flight = self
            .flight
            .as_mut()
            .ok_or_else(|| StepError::Error("the quadrotor is not initialized".into()))?;
        let before = flight.solver.stats;
        // The equations are autonomous: the host's communication point only names the step.
        let stop = flight
            .solver
            .integrate(
                |_, x| params.derivative_f64(x, &thrusts),
                t,
                flight.state,
                t + h,
                None,
            )
            .map_err(|e| StepError::Error(format!("integration from t = {t} failed: {e}")))?;
        let state = match stop {
            Stop::Reached(state) => state,
            // No event function was given, so the integrator cannot stop at one.
            Stop::Event { t: at, .. } => {
                return Err(StepError::Error(format!(
                    "the integrator stopped at t = {at} without an event function"
                )))
            }
        };
        if let Some((name, v)) = first_non_finite(&QuadrotorParams::STATE_NAMES, state.as_slice()) {
            return Err(StepError::Error(format!(
                "integration from t = {t} failed: the state {name} became {v}"
            )));
        }
        flight.state = state;
        if log.events_enabled() {
            let after = flight.solver.stats;
            log.event(&format!(
                "t = {:.9}: {} accepted and {} rejected Dormand-Prince steps",
                t + h,
                after.accepted - before.accepted,
                after.rejected - before.rejected
            ));
        }
        Ok(())
    }

    fn serialize(&self, out: &mut Vec<u8>) {
        let mut flight = self.flight.as_ref().map(Flight::fields);
        // Writing never fails; the copy only lends its fields to the one field list.
        let _ = self
            .clone()
            .state_fields(&mut flight, &mut StateWriter::new(out));
    }

    fn deserialize(&mut self, bytes: &[u8]) -> Result<(), ModelError> {
        let mut reader = Reader::new(bytes);
        let mut m = Self::with_start_values();
        let mut flight = None;
        m.state_fields(&mut flight, &mut reader)?;
        if !reader.is_empty() {
            return Err(StateError::TrailingBytes("quadrotor").into());
        }
        if let Some(field) = m.restored_field_error(flight.as_ref()) {
            return Err(ModelError::Invalid(format!(
                "serialized quadrotor state: {field}"
            )));
        }
        m.flight = flight.map(|f| {
            let mut solver = Dopri5::new(Settings::with_tolerance(m.tolerance()));
            solver.set_next_step_size(f.next_step);
            Flight {
                state: f.state,
                solver,
            }
        });
        *self = m;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flying(edit: impl FnOnce(&mut QuadrotorModel)) -> QuadrotorModel {
        let mut m = QuadrotorModel::with_start_values();
        edit(&mut m);
        m.exit_initialization(&Logger::silent()).unwrap();
        m.do_step(0.0, 0.01, &Logger::silent()).unwrap();
        m
    }

    fn bytes_of(m: &QuadrotorModel) -> Vec<u8> {
        let mut out = Vec::new();
        m.serialize(&mut out);
        out
    }

    /// The message of restoring `m`'s bytes into a fresh instance.
    fn refusal(m: &QuadrotorModel) -> String {
        let mut reader = QuadrotorModel::with_start_values();
        reader
            .deserialize(&bytes_of(m))
            .expect_err("the edited state was accepted")
            .to_string()
    }

    #[test]
    fn a_state_restores_to_the_same_continuation_bit_for_bit() {
        let mut m = flying(|m| {
            m.thrusts = Thrusts::new(2.0, 2.6);
            m.initial_state[idx::DY] = 0.3;
        });
        let mut restored = QuadrotorModel::with_start_values();
        restored.deserialize(&bytes_of(&m)).unwrap();
        assert_eq!(bytes_of(&restored), bytes_of(&m));
        for k in 1..20 {
            let t = k as f64 * 0.01;
            m.do_step(t, 0.01, &Logger::silent()).unwrap();
            restored.do_step(t, 0.01, &Logger::silent()).unwrap();
        }
        assert_eq!(restored.state(), m.state());
        // Before initialization too.
        let fresh = QuadrotorModel::with_start_values();
        let mut again = flying(|_| {});
        again.deserialize(&bytes_of(&fresh)).unwrap();
        assert!(again.flight.is_none());
        assert_eq!(bytes_of(&again), bytes_of(&fresh));
    }

    #[test]
    fn every_restored_field_is_checked_and_named() {
        let cases: Vec<(QuadrotorModel, &str)> = vec![
            (flying(|_| {}), ""),
            (
                {
                    let mut m = flying(|_| {});
                    m.params.m_q = 0.0;
                    m
                },
                "parameter m_Q = 0 is invalid",
            ),
            (
                {
                    let mut m = flying(|_| {});
                    m.params.j_q = f64::INFINITY;
                    m
                },
                "J_Q = inf",
            ),
            (
                {
                    let mut m = flying(|_| {});
                    m.params.l_q = -0.2;
                    m
                },
                "l_Q = -0.2",
            ),
            (
                {
                    let mut m = flying(|_| {});
                    m.params.g = f64::NAN;
                    m
                },
                "g = NaN",
            ),
            (
                {
                    let mut m = flying(|_| {});
                    m.tolerance.experiment = Some(2.0);
                    m
                },
                "the experiment's integrator tolerance 2",
            ),
            (
                {
                    let mut m = flying(|_| {});
                    m.tolerance.parameter = 0.0;
                    m
                },
                "rtol: integrator tolerance 0",
            ),
            (
                {
                    let mut m = flying(|_| {});
                    m.initial_state[idx::DZ] = f64::NAN;
                    m
                },
                "the initial state dz is NaN",
            ),
            (
                {
                    let mut m = flying(|_| {});
                    m.thrusts[1] = f64::NEG_INFINITY;
                    m
                },
                "the input F2 is -inf",
            ),
            (
                {
                    let mut m = flying(|_| {});
                    m.flight.as_mut().unwrap().state[idx::PHI] = f64::INFINITY;
                    m
                },
                "the state phi is inf",
            ),
            (
                {
                    let mut m = flying(|_| {});
                    // An integrator that remembers no step size yet is a valid flight.
                    m.flight.as_mut().unwrap().solver.set_next_step_size(None);
                    m
                },
                "",
            ),
        ];
        for (m, message) in cases {
            if message.is_empty() {
                let mut reader = QuadrotorModel::with_start_values();
                assert!(reader.deserialize(&bytes_of(&m)).is_ok());
            } else {
                let err = refusal(&m);
                assert!(
                    err.starts_with("serialized quadrotor state: ") && err.contains(message),
                    "{err:?} lacks {message:?}"
                );
            }
        }
    }

    #[test]
    fn a_bad_flight_byte_a_bad_step_size_and_trailing_bytes_are_refused() {
        let m = flying(|_| {});
        let bytes = bytes_of(&m);
        // The flight byte follows 5 parameters, the optional tolerance, 6 + 2 values.
        let at = 8 * (5 + 1 + 6 + 2);
        assert_eq!(bytes[at], 1);
        let mut reader = QuadrotorModel::with_start_values();
        let mut changed = bytes.clone();
        changed[at] = 2;
        let err = reader.deserialize(&changed).unwrap_err().to_string();
        assert!(err.contains("flight byte 2"), "{err}");
        // The next step size is the last field.
        let step_at = bytes.len() - 8;
        for bad in [-0.01, 0.0, f64::INFINITY] {
            let mut changed = bytes.clone();
            changed[step_at..].copy_from_slice(&f64::to_le_bytes(bad));
            let err = reader.deserialize(&changed).unwrap_err().to_string();
            assert!(err.contains("next step size"), "{bad}: {err}");
        }
        let mut longer = bytes.clone();
        longer.push(0);
        let err = reader.deserialize(&longer).unwrap_err().to_string();
        assert!(err.contains("trailing bytes"), "{err}");
        let err = reader
            .deserialize(&bytes[..bytes.len() - 1])
            .unwrap_err()
            .to_string();
        assert!(err.contains("truncated"), "{err}");
        // None of the refusals changed the reader.
        assert!(reader.flight.is_none());
    }

    #[test]
    fn a_refused_parameter_names_itself_and_changes_nothing() {
        let mut m = QuadrotorModel::with_start_values();
        for (vr, name) in [
            (RealVariable::M_Q, "m_Q"),
            (RealVariable::J_Q, "J_Q"),
            (RealVariable::L_Q, "l_Q"),
        ] {
            let err = m
                .set_real(vr.value_reference(), 0.0)
                .unwrap_err()
                .to_string();
            assert_eq!(
                err,
                format!("parameter {name} = 0 is invalid: expected a finite number > 0")
            );
        }
        assert_eq!(*m.params(), QuadrotorParams::default());
        let err = m.setup_experiment(Some(1.5), 0.0).unwrap_err().to_string();
        assert_eq!(err, "integrator tolerance 1.5 must be a number in (0, 1)");
        assert_eq!(m.tolerance.experiment, None);
        assert!(m.set_real(RealVariable::F.value_reference(), 1.0).is_err());
        assert!(m.do_step(0.0, 0.01, &Logger::silent()).is_err());
    }
}
