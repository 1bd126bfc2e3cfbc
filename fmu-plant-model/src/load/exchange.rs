//! The plant's Model Exchange interface.
//!
//! Continuous states: the 10 link coordinates of `quadload_physics::link_coordinates`
//! (`y_L .. dphi_Q`, the distance `r` and its rate `dr`), the same vector in both cable
//! modes; while taut `r = l` and `dr = 0` hold exactly (their derivatives are zero). The
//! host's solver integrates them; the cable's mode is the discrete state, switched in event
//! mode where an event indicator falls through zero: `z_0` is the tension (taut to slack),
//! `z_1` the room `l - r` (slack to taut, with the re-tautening jerk, which changes the
//! continuous states: `valuesOfContinuousStatesChanged`). Values and derivatives come from
//! `super::values`.

use quadload_fmi_export::{EventUpdate, Logger, ModelError, ModelExchange};
use quadload_physics::hybrid::Mode;
use quadload_physics::link_coordinates::{self as link, lidx, LinkState};
use quadload_physics::Params;

use super::{link_point, split, LinkFlight, LoadFlight};
use crate::plant::PlantModel;

/// `QuadLoadPlant.fmu`'s model.
type LoadPlant = PlantModel<Params, 8, 2>;

/// Event iterations in one `fmi2NewDiscreteStates` before the plant reports chattering: a
/// jerk may leave the cable in compression under the input, which slackens it again at once.
const MAX_SWITCHES_PER_EVENT: usize = 8;

impl LoadPlant {
    fn flight_mut(&mut self) -> Result<&mut LinkFlight, ModelError> {
        match &mut self.flight {
            Some(LoadFlight::ModelExchange(f)) => Ok(f),
            _ => Err(ModelError::Invalid(
                "the plant is not initialized for Model Exchange".into(),
            )),
        }
    }
}

impl ModelExchange for LoadPlant {
    fn set_time(&mut self, time: f64) -> Result<(), ModelError> {
        self.flight_mut()?.time = time;
        Ok(())
    }

    fn continuous_states(&mut self, states: &mut [f64]) -> Result<(), ModelError> {
        let (_, w, _, _) = link_point(&self.point());
        states.copy_from_slice(w.as_slice());
        Ok(())
    }

    fn set_continuous_states(&mut self, states: &[f64]) -> Result<(), ModelError> {
        let mode = self.flight_mut()?.mode;
        let w = LinkState::from_column_slice(states);
        if mode == Mode::Slack && (w[lidx::R].is_nan() || w[lidx::R] <= 0.0) {
            return Err(ModelError::Invalid(format!(
                "r = {}: the slack cable's bodies must be apart (r > 0)",
                w[lidx::R]
            )));
        }
        self.flight_mut()?.w = w;
        Ok(())
    }

    fn derivatives(&mut self, derivatives: &mut [f64]) -> Result<(), ModelError> {
        let (mode, w, u, f) = link_point(&self.point());
        derivatives.copy_from_slice(link::derivative(self.params(), mode, &w, &u, &f).as_slice());
        Ok(())
    }

    fn event_indicators(&mut self, indicators: &mut [f64]) -> Result<(), ModelError> {
        let (mode, w, u, f) = link_point(&self.point());
        indicators.copy_from_slice(&link::event_indicators(self.params(), mode, &w, &u, &f));
        Ok(())
    }

    fn update_discrete_states(&mut self, log: &Logger) -> Result<EventUpdate, ModelError> {
        let p = *self.params();
        let (u, f) = split(self.inputs());
        let flight = self.flight_mut()?;
        let mut update = EventUpdate::default();
        for _ in 0..MAX_SWITCHES_PER_EVENT {
            let Some((mode, w, impulse)) = link::switch(&p, flight.mode, &flight.w, &u, &f) else {
                return Ok(update);
            };
            if log.events_enabled() {
                log.event(&match mode {
                    Mode::Slack => format!("t = {:.9}: the cable goes slack", flight.time),
                    Mode::Taut => format!(
                        "t = {:.9}: the cable becomes taut again, jerk impulse {impulse:.6e} N s",
                        flight.time
                    ),
                });
            }
            update.values_of_continuous_states_changed |= w != flight.w || mode != flight.mode;
            (flight.mode, flight.w) = (mode, w);
        }
        Err(ModelError::Invalid(format!(
            "the cable switched {MAX_SWITCHES_PER_EVENT} times at t = {} without settling",
            flight.time
        )))
    }
}
