//! The hybrid plant: taut and slack cable modes with located switching times.
//!
//! Taut to slack when the tension falls below zero; slack to taut when the load-quadrotor
//! distance reaches `l`, with an inelastic jerk, after which the tension decides at once
//! whether the cable stays taut: the cable's complementarity of [`crate::contact`], the same
//! rule and indicators as Model Exchange's. A rigid rod stays in the taut mode.
//!
//! What must hold (tests): switching times located on the dense output, momentum kept and
//! energy never gained by a jerk, free fall without a switch; every phase starts with its
//! indicator positive, so the mode settles at any input a physical cable can meet (an
//! input whose tension hovers at zero, once refused as Zeno behaviour, settles), and
//! [`IntegrateError::Zeno`] remains for a pathological input only (one that turns the
//! tension through zero more than [`MAX_SWITCHES_PER_ADVANCE`] times in one step).
//!
//! The external forces ([`Forces`], zero unless [`HybridPlant::set_forces`] says otherwise)
//! are held over each [`HybridPlant::advance`] as the thrusts are, and the tension that
//! decides the mode is the one under them.

use nalgebra::Vector2;

use crate::contact;
use crate::integrator::{Dopri5, Event, IntegrateError, Settings, Stop};
use crate::slack::{self, FreeState};
use crate::taut::{self, Forces, Input, State};
use crate::{Link, Params};

pub use crate::contact::Mode;

/// A mode switch located during [`HybridPlant::advance`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Switch {
    pub time: f64,
    pub to: Mode,
    /// Impulse of the re-tautening jerk (N s); zero for taut-to-slack.
    pub impulse: f64,
}

/// The complete dynamic condition of a [`HybridPlant`]. Only the coordinates of the current
/// mode are live (`taut` while taut, `free` while slack).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Snapshot {
    pub mode: Mode,
    pub taut: State,
    pub free: FreeState,
    pub time: f64,
    pub taut_step: Option<f64>,
    pub free_step: Option<f64>,
}

/// Most mode switches in one call of `advance` before the plant reports Zeno behaviour: every
/// phase has a positive length, so only an input that turns the tension through zero this
/// often within one step (a pitch spinning at thousands of revolutions per second) gets here.
pub const MAX_SWITCHES_PER_ADVANCE: usize = 1000;

/// The nonlinear plant, integrated with Dormand-Prince 5(4).
#[derive(Clone, Debug)]
pub struct HybridPlant {
    params: Params,
    time: f64,
    mode: Mode,
    taut: State,
    free: FreeState,
    taut_solver: Dopri5<8>,
    free_solver: Dopri5<10>,
    switches: Vec<Switch>,
    forces: Forces,
}

impl HybridPlant {
    /// A plant at `time` in the taut state `x0`. With a cable, call [`Self::settle_mode`]
    /// once the first input is known, or let [`Self::advance`] do it.
    pub fn new(params: Params, x0: State, time: f64, settings: Settings) -> Self {
        Self {
            params,
            time,
            mode: Mode::Taut,
            taut: x0,
            free: slack::from_taut(&params, &x0),
            taut_solver: Dopri5::new(settings),
            free_solver: Dopri5::new(settings),
            switches: Vec::new(),
            forces: Forces::zeros(),
        }
    }

    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The external forces held from now on (an input like the thrusts: not part of a
    /// [`Snapshot`]). Call [`Self::settle_mode`] after a change if the mode must follow at once.
    pub fn set_forces(&mut self, forces: Forces) {
        self.forces = forces;
    }

    pub fn forces(&self) -> &Forces {
        &self.forces
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    pub fn mode(&self) -> Mode {
        self.mode
    }

    pub fn is_slack(&self) -> bool {
        self.mode == Mode::Slack
    }

    /// Integrator settings (the same for both modes).
    pub fn settings(&self) -> Settings {
        self.taut_solver.settings
    }

    pub fn set_settings(&mut self, settings: Settings) {
        self.taut_solver.settings = settings;
        self.free_solver.settings = settings;
    }

    /// Accepted and rejected steps and evaluations so far, both modes together.
    pub fn integrator_stats(&self) -> crate::integrator::Stats {
        let (a, b) = (self.taut_solver.stats, self.free_solver.stats);
        crate::integrator::Stats {
            accepted: a.accepted + b.accepted,
            rejected: a.rejected + b.rejected,
            evaluations: a.evaluations + b.evaluations,
        }
    }

    /// Mode switches located during the last call of [`Self::advance`].
    pub fn last_switches(&self) -> &[Switch] {
        &self.switches
    }

    /// The state in taut coordinates. While slack, `phi_L` is the angle of the
    /// load-to-quadrotor line and `dphi_L` its rate.
    pub fn state(&self) -> State {
        match self.mode {
            Mode::Taut => self.taut,
            Mode::Slack => slack::as_taut_view(&self.free),
        }
    }

    /// Positions and velocities of both bodies.
    pub fn free_state(&self) -> FreeState {
        match self.mode {
            Mode::Taut => slack::from_taut(&self.params, &self.taut),
            Mode::Slack => self.free,
        }
    }

    pub fn quad_position(&self) -> Vector2<f64> {
        let s = self.free_state();
        Vector2::new(s[slack::fidx::Y_Q], s[slack::fidx::Z_Q])
    }

    pub fn quad_velocity(&self) -> Vector2<f64> {
        let s = self.free_state();
        Vector2::new(s[slack::fidx::DY_Q], s[slack::fidx::DZ_Q])
    }

    /// Link tension under input `u`; zero while the cable is slack.
    pub fn tension(&self, u: &Input) -> f64 {
        match self.mode {
            Mode::Taut => taut::forced_tension(&self.params, &self.taut, u, &self.forces),
            Mode::Slack => 0.0,
        }
    }

    /// Total linear momentum.
    pub fn momentum(&self) -> Vector2<f64> {
        slack::momentum(&self.params, &self.free_state())
    }

    /// Replaces the state (taut coordinates) and returns to the taut mode.
    pub fn reset_state(&mut self, x: State, time: f64) {
        self.taut = x;
        self.free = slack::from_taut(&self.params, &x);
        self.time = time;
        self.mode = Mode::Taut;
        self.taut_solver.restart();
        self.free_solver.restart();
        self.switches.clear();
    }

    /// Everything that determines how the plant continues, including the integrators'
    /// step-size memory, so that a restored plant continues bit for bit as the original.
    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            mode: self.mode,
            taut: self.taut,
            free: self.free,
            time: self.time,
            taut_step: self.taut_solver.next_step_size(),
            free_step: self.free_solver.next_step_size(),
        }
    }

    /// Restores a [`Snapshot`].
    pub fn restore(&mut self, s: &Snapshot) {
        self.mode = s.mode;
        self.taut = s.taut;
        self.free = s.free;
        self.time = s.time;
        self.taut_solver.set_next_step_size(s.taut_step);
        self.free_solver.set_next_step_size(s.free_step);
        self.switches.clear();
    }

    /// With a cable, goes slack at once if input `u` (and the forces held) would put the
    /// cable in compression ([`contact::holds_taut`]).
    pub fn settle_mode(&mut self, u: &Input) {
        if self.mode == Mode::Taut
            && !contact::holds_taut(&self.params, &self.taut, u, &self.forces)
        {
            self.go_slack();
        }
    }

    fn go_slack(&mut self) {
        self.free = slack::from_taut(&self.params, &self.taut);
        self.mode = Mode::Slack;
        self.free_solver.restart();
        self.switches.push(Switch {
            time: self.time,
            to: Mode::Slack,
            impulse: 0.0,
        });
    }

    /// Advances by `h` with the input `u` and the forces held constant, locating every mode
    /// switch.
    pub fn advance(&mut self, u: &Input, h: f64) -> Result<(), IntegrateError> {
        self.advance_to(u, h, false).map(|_| ())
    }

    /// Advances by at most `h` as [`Plant::advance`] does, but stops at the first mode switch
    /// (a host that steps to the cable's events: FMI 3.0's early return); returns whether it
    /// stopped there. Stepping on from the switch to the same end gives the state
    /// [`Plant::advance`] gives over the whole step, since both restart the phase's
    /// integration at the switch.
    pub fn advance_until_switch(&mut self, u: &Input, h: f64) -> Result<bool, IntegrateError> {
        self.advance_to(u, h, true)
    }

    fn advance_to(
        &mut self,
        u: &Input,
        h: f64,
        stop_at_switch: bool,
    ) -> Result<bool, IntegrateError> {
        self.switches.clear();
        let p = self.params;
        let w = self.forces;
        let t_start = self.time;
        let t_end = self.time + h;
        let end_tolerance = 1e-13 * t_end.abs().max(1.0);
        self.settle_mode(u);
        loop {
            if self.switches.len() > MAX_SWITCHES_PER_ADVANCE {
                return Err(IntegrateError::Zeno {
                    switches: MAX_SWITCHES_PER_ADVANCE,
                    t0: t_start,
                    t1: t_end,
                    tension: taut::forced_tension(&p, &self.state(), u, &w),
                });
            }
            if t_end - self.time <= end_tolerance {
                self.time = t_end;
                return Ok(false);
            }
            // Each phase's indicator starts positive (by its trigger) and the integration
            // stops where it falls through zero.
            match self.mode {
                Mode::Taut => {
                    let f = |_t: f64, x: &State| taut::forced_derivative(&p, x, u, &w);
                    let stop = if p.link == Link::Cable {
                        let mut g = |_t: f64, x: &State| {
                            contact::tension_indicator::<f64>(
                                &p,
                                &(*x).into(),
                                &(*u).into(),
                                &w.into(),
                            )
                        };
                        let event = Event {
                            g: &mut g,
                            trigger: 0.0,
                        };
                        self.taut_solver
                            .integrate(f, self.time, self.taut, t_end, Some(event))?
                    } else {
                        self.taut_solver
                            .integrate(f, self.time, self.taut, t_end, None)?
                    };
                    match stop {
                        Stop::Reached(x) => {
                            self.taut = x;
                            self.time = t_end;
                            return Ok(false);
                        }
                        Stop::Event { t, y } => {
                            self.taut = y;
                            self.time = t;
                            self.go_slack();
                            // A switch at the step's end is no early return.
                            if stop_at_switch && t_end - self.time > end_tolerance {
                                return Ok(true);
                            }
                        }
                    }
                }
                Mode::Slack => {
                    let f = |_t: f64, s: &FreeState| slack::derivative(&p, s, u, &w);
                    let mut g = |_t: f64, s: &FreeState| {
                        contact::slack_indicator(&p, slack::separation(s).norm())
                    };
                    let event = Event {
                        g: &mut g,
                        trigger: 0.0,
                    };
                    let stop =
                        self.free_solver
                            .integrate(f, self.time, self.free, t_end, Some(event))?;
                    match stop {
                        Stop::Reached(s) => {
                            self.free = s;
                            self.time = t_end;
                            return Ok(false);
                        }
                        Stop::Event { t, y } => {
                            let (mode, jerk) = contact::arrive(&p, &y, u, &w);
                            self.taut = jerk.state;
                            self.time = t;
                            self.mode = Mode::Taut;
                            self.taut_solver.restart();
                            self.switches.push(Switch {
                                time: t,
                                to: Mode::Taut,
                                impulse: jerk.impulse,
                            });
                            if mode == Mode::Slack {
                                self.go_slack();
                            }
                            // A switch at the step's end is no early return.
                            if stop_at_switch && t_end - self.time > end_tolerance {
                                return Ok(true);
                            }
                        }
                    }
                }
            }
        }
    }
}
