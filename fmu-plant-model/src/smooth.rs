//! The flight of a vehicle without switching events (the plain quadrotor): its equations
//! ([`Vehicle::derivative`]) integrated over each communication step by the physics core's
//! adaptive Dormand-Prince 5(4) ([`Dopri5`]) with `rtol = atol =` the tolerance in force, the
//! vehicle's own inputs held.
//!
//! What must hold: the FMU state keeps the state and the step size the integrator will try
//! first (the rest of the integrator follows from the tolerance), so a restored flight
//! continues bit for bit; a restored flight is refused unless its state is finite and the
//! remembered step size a positive finite number (or none).

use nalgebra::SVector;
use quadload_fmi_export::{
    first_non_finite, Interface, Logger, ModelError, StateError, StateFields, StepError,
};
use quadload_physics::integrator::{Dopri5, Settings, Stop};

use crate::vehicle::{Flight, PlantVehicle, Setup};

/// A flight in progress.
#[derive(Clone, Debug)]
pub struct SmoothFlight<const NX: usize> {
    state: SVector<f64, NX>,
    solver: Dopri5<NX>,
}

/// What an FMU state keeps of a [`SmoothFlight`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmoothSaved<const NX: usize> {
    pub state: SVector<f64, NX>,
    pub next_step: Option<f64>,
}

impl<const NX: usize> SmoothFlight<NX> {
    /// The integrator's memory of its next step size (tests edit it).
    #[cfg(test)]
    pub(crate) fn solver_mut(&mut self) -> &mut Dopri5<NX> {
        &mut self.solver
    }

    #[cfg(test)]
    pub(crate) fn state_mut(&mut self) -> &mut SVector<f64, NX> {
        &mut self.state
    }
}

/// The vehicle's own inputs, the first `NU` of the plant's.
fn own_inputs<V: PlantVehicle<NX, NU>, const NX: usize, const NU: usize>(
    inputs: &V::Inputs,
) -> SVector<f64, NU> {
    SVector::from_fn(|i, _| inputs.as_ref()[i])
}

impl<V, const NX: usize, const NU: usize> Flight<V, NX, NU> for SmoothFlight<NX>
where
    V: PlantVehicle<NX, NU, Flight = Self>,
{
    type Saved = SmoothSaved<NX>;

    fn start(
        setup: &Setup<V>,
        initial_state: &SVector<f64, NX>,
        _inputs: &V::Inputs,
        _interface: Interface,
        log: &Logger,
    ) -> Result<Self, ModelError> {
        let tolerance = setup.tolerance.checked()?;
        if log.events_enabled() {
            log.event(&format!(
                "initialized: Dormand-Prince 5(4) with rtol = atol = {tolerance:e} (from {})",
                setup.tolerance.source()
            ));
        }
        Ok(Self {
            state: *initial_state,
            solver: Dopri5::new(Settings::with_tolerance(tolerance)),
        })
    }

    fn advance(
        &mut self,
        params: &V,
        t: f64,
        h: f64,
        inputs: &V::Inputs,
        log: &Logger,
    ) -> Result<(), StepError> {
        let u = own_inputs::<V, NX, NU>(inputs);
        let before = self.solver.stats;
        // The equations are autonomous: the host's communication point only names the step.
        let stop = self
            .solver
            .integrate(
                |_, x| params.derivative_f64(x, &u),
                t,
                self.state,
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
        if let Some((name, v)) = first_non_finite(&V::STATE_NAMES, state.as_slice()) {
            return Err(StepError::Error(format!(
                "integration from t = {t} failed: the state {name} became {v}"
            )));
        }
        self.state = state;
        if log.events_enabled() {
            let after = self.solver.stats;
            log.event(&format!(
                "t = {:.9}: {} accepted and {} rejected Dormand-Prince steps",
                t + h,
                after.accepted - before.accepted,
                after.rejected - before.rejected
            ));
        }
        Ok(())
    }

    fn state(&self) -> SVector<f64, NX> {
        self.state
    }

    fn save(&self) -> SmoothSaved<NX> {
        SmoothSaved {
            state: self.state,
            next_step: self.solver.next_step_size(),
        }
    }

    /// A byte (0: not initialized, 1: flying) and, when flying, the state and the next step
    /// size.
    fn saved_fields<F: StateFields>(
        saved: &mut Option<SmoothSaved<NX>>,
        fields: &mut F,
    ) -> Result<(), StateError> {
        // A byte checked for both values rather than `StateFields::bool`, which reads any
        // byte but 1 as false.
        let mut flying = u8::from(saved.is_some());
        fields.u8(&mut flying)?;
        match flying {
            0 => {
                *saved = None;
                Ok(())
            }
            1 => {
                let s = saved.get_or_insert(SmoothSaved {
                    state: SVector::zeros(),
                    next_step: None,
                });
                fields.f64s(s.state.as_mut_slice())?;
                fields.optional_f64(&mut s.next_step)
            }
            other => Err(StateError::Invalid(format!(
                "serialized {} state has flight byte {other}, expected 0 or 1",
                V::NOUN
            ))),
        }
    }

    fn restored_error(saved: &SmoothSaved<NX>, _interface: Interface) -> Option<String> {
        if let Some((name, v)) = first_non_finite(&V::STATE_NAMES, saved.state.as_slice()) {
            return Some(format!("the state {name} is {v}"));
        }
        match saved.next_step {
            Some(h) if !(h.is_finite() && h > 0.0) => Some(format!(
                "the integrator's next step size is {h}, expected a finite number > 0"
            )),
            _ => None,
        }
    }

    fn restore(saved: SmoothSaved<NX>, setup: &Setup<V>, _inputs: &V::Inputs) -> Self {
        let mut solver = Dopri5::new(Settings::with_tolerance(setup.tolerance.in_force()));
        solver.set_next_step_size(saved.next_step);
        Self {
            state: saved.state,
            solver,
        }
    }
}
