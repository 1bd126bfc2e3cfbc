//! The load vehicle's flight: for Co-Simulation the hybrid plant of `quadload_physics::hybrid`
//! (each step integrated with the mode switches located), for Model Exchange the mode and the
//! link coordinates the host's solver integrates (`crate::load::exchange`).
//!
//! What must hold: the FMU state keeps, after a mode byte (0 none; 1 taut, 2 slack: the
//! Co-Simulation integrator's snapshot; 3 taut, 4 slack: the Model Exchange flight's time and
//! continuous states), everything that decides how the flight continues, so a restored one
//! continues bit for bit; a restored flight is refused unless it was saved by an instance of
//! the same interface and its time and states are finite.

use quadload_fmi_export::{
    first_non_finite, Interface, Logger, ModelError, StateError, StateFields, StepError,
};
use quadload_physics::hybrid::{Mode, Snapshot};
use quadload_physics::integrator::Settings;
use quadload_physics::link_coordinates::{self as link, LinkState};
use quadload_physics::slack::FreeState;
use quadload_physics::{Forces, HybridPlant, Input, Link, Params, State};

use super::split;
use crate::vehicle::{Flight, Setup};

/// A Model Exchange flight: the host's time, the cable's mode and the continuous states.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkFlight {
    pub time: f64,
    pub mode: Mode,
    pub w: LinkState,
}

impl LinkFlight {
    /// The flight that starts at rest in the taut state of `w`'s first 8 entries, slack at
    /// once if the inputs (thrusts `u`, forces `f`) would compress the cable (as the
    /// Co-Simulation plant starts).
    pub fn start(p: &Params, w: LinkState, time: f64, (u, f): (&Input, &Forces)) -> Self {
        let mut flight = Self {
            time,
            mode: Mode::Taut,
            w,
        };
        if p.link == Link::Cable {
            if let Some((mode, w, _)) = link::switch(p, flight.mode, &flight.w, u, f) {
                (flight.mode, flight.w) = (mode, w);
            }
        }
        flight
    }
}

/// The load vehicle in flight, in the interface the host instantiated.
// One per instance: boxing the larger variant would save 320 bytes there and cost an
// allocation at every FMU-state copy.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
pub enum LoadFlight {
    CoSimulation(HybridPlant),
    ModelExchange(LinkFlight),
}

/// What an FMU state keeps of a [`LoadFlight`]: the Co-Simulation integrator's snapshot, or
/// the Model Exchange flight.
pub enum Running {
    CoSimulation(Snapshot),
    ModelExchange(LinkFlight),
}

impl LoadFlight {
    pub fn is_slack(&self) -> bool {
        match self {
            Self::CoSimulation(plant) => plant.is_slack(),
            Self::ModelExchange(f) => f.mode == Mode::Slack,
        }
    }
}

impl Flight<Params, 8, 2> for LoadFlight {
    type Saved = Running;

    fn start(
        setup: &Setup<Params>,
        initial_state: &State,
        inputs: &[f64; 6],
        interface: Interface,
        log: &Logger,
    ) -> Result<Self, ModelError> {
        let p = &setup.params;
        let (u, f) = split(inputs);
        let flight = match interface {
            Interface::CoSimulation => {
                let settings = Settings::with_tolerance(setup.tolerance.checked()?);
                let mut plant = HybridPlant::new(*p, *initial_state, setup.start_time, settings);
                plant.set_forces(f);
                plant.settle_mode(&u);
                Self::CoSimulation(plant)
            }
            // The host's solver integrates; the tolerance is its own.
            Interface::ModelExchange => {
                let w = link::from_taut(p, initial_state);
                Self::ModelExchange(LinkFlight::start(p, w, setup.start_time, (&u, &f)))
            }
        };
        if flight.is_slack() {
            log.event("the cable is slack from the start: the initial inputs push the quadrotor toward the load");
        }
        Ok(flight)
    }

    fn advance(
        &mut self,
        params: &Params,
        t: f64,
        h: f64,
        inputs: &[f64; 6],
        log: &Logger,
    ) -> Result<(), StepError> {
        self.advance_to(params, t, h, inputs, log, false)
            .map(|_| ())
    }

    fn advance_until_event(
        &mut self,
        params: &Params,
        t: f64,
        h: f64,
        inputs: &[f64; 6],
        log: &Logger,
    ) -> Result<Option<f64>, StepError> {
        self.advance_to(params, t, h, inputs, log, true)
    }

    /// The mode follows the inputs at once, so that `T` and `cable_slack` are consistent
    /// with what the master reads before the next step.
    fn inputs_changed(&mut self, inputs: &[f64; 6]) {
        if let Self::CoSimulation(plant) = self {
            let (u, f) = split(inputs);
            plant.set_forces(f);
            plant.settle_mode(&u);
        }
    }

    fn state(&self) -> State {
        match self {
            Self::CoSimulation(plant) => plant.state(),
            Self::ModelExchange(f) => link::taut_part(&f.w),
        }
    }

    fn save(&self) -> Running {
        match self {
            Self::CoSimulation(plant) => Running::CoSimulation(plant.snapshot()),
            Self::ModelExchange(f) => Running::ModelExchange(*f),
        }
    }

    fn saved_fields<F: StateFields>(
        running: &mut Option<Running>,
        fields: &mut F,
    ) -> Result<(), StateError> {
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

    fn restored_error(running: &Running, interface: Interface) -> Option<String> {
        let not_finite = |values: &[f64]| values.iter().copied().find(|v| !v.is_finite());
        let (time, saved_by) = match running {
            Running::CoSimulation(s) => (s.time, Interface::CoSimulation),
            Running::ModelExchange(f) => (f.time, Interface::ModelExchange),
        };
        if saved_by != interface {
            return Some(format!(
                "it was saved by a {} instance; this instance was instantiated for {}",
                saved_by.name(),
                interface.name()
            ));
        }
        if !time.is_finite() {
            return Some(format!("the time is {time}"));
        }
        match running {
            Running::CoSimulation(s) => {
                if let Some(v) = not_finite(s.taut.as_slice()) {
                    return Some(format!("a taut-mode state is {v}"));
                }
                if let Some(v) = not_finite(s.free.as_slice()) {
                    return Some(format!("a slack-mode state is {v}"));
                }
                None
            }
            Running::ModelExchange(f) => first_non_finite(&link::STATE_NAMES, f.w.as_slice())
                .map(|(name, v)| format!("the continuous state {name} is {v}")),
        }
    }

    fn restore(running: Running, setup: &Setup<Params>, inputs: &[f64; 6]) -> Self {
        match running {
            Running::CoSimulation(snapshot) => {
                let settings = Settings::with_tolerance(setup.tolerance.in_force());
                let mut plant =
                    HybridPlant::new(setup.params, snapshot.taut, snapshot.time, settings);
                plant.restore(&snapshot);
                plant.set_forces(split(inputs).1);
                Self::CoSimulation(plant)
            }
            Running::ModelExchange(flight) => Self::ModelExchange(flight),
        }
    }
}

impl LoadFlight {
    /// One step, or with `stop_at_switch` up to the cable's first switch inside it (its time).
    fn advance_to(
        &mut self,
        _params: &Params,
        t: f64,
        h: f64,
        inputs: &[f64; 6],
        log: &Logger,
        stop_at_switch: bool,
    ) -> Result<Option<f64>, StepError> {
        let Self::CoSimulation(plant) = self else {
            return Err(StepError::Error("the plant is not initialized".into()));
        };
        let (u, _) = split(inputs);
        let stopped = if stop_at_switch {
            plant.advance_until_switch(&u, h)
        } else {
            plant.advance(&u, h).map(|()| false)
        }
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
        Ok(stopped.then(|| plant.time()))
    }
}
