//! The LQR's guard (issue 27, item 4): the reference's LQR is a linear law about the
//! reference's linearization point, and far from it (a gust, a large initial error, a fall
//! out of the corridor) its gain commands a pitch the linearization never saw, the rotors
//! saturate, and the vehicle can tumble. Beyond the law's reach the guard falls back to a
//! stabilizing law, and hands back once the state is well within reach again.
//!
//! **Reach** ([`Reach`], checked every sample on the state the law is given):
//!
//! - the tracked point (the load; the plain quadrotor's centre) within `position` of the
//!   reference's (default 1 m);
//! - a state that is not finite is out of reach.
//!
//! Pitch and command excursions alone are not departures: an aggressive maneuver (a load
//! at 4 m/s with the cable swung 0.8 rad, the unsaturated command 11 N outside the rotor
//! range, `tests/tests/controller_forces_abi.rs`) reaches both and the saturated reference
//! LQR recovers it, where the hover-and-hold fallback, which does not follow a moving
//! reference, would lose it. (Tried and dropped: a pitch reach of 0.6 rad and a command
//! reach of one rotor range, which tripped on that flight and sent it 70 m off.)
//!
//! The guard goes back to the reference's LQR when every measure is within half its bound
//! (hysteresis, so a state on the edge does not chatter between the laws).
//!
//! **Fallback: hover and hold.** The hover linearization does not depend on where the
//! vehicle hovers, so one gain (the exact discretization about hover, the law's own weights,
//! [`crate::lqr::dare`]) serves everywhere. The fallback flies that hover LQR towards a point
//! on the way back: the tracked point's own position moved towards the reference's by at
//! most `hold_step` (default 0.5 m), so the position error the gain sees stays bounded, and
//! the angles (pitch, swing) wrapped to half a turn. (Tried and dropped, on the property
//! test's seeds: re-linearizing about the current state at every sample, which tumbled on 2
//! of 40 where the hover gain held all; scaling the non-pitch response down, and clamping
//! the rates, both of which broke the gain's balance between the load's and the swing's
//! terms and let the load whirl.)
//!
//! What must hold: inside its reach the guarded law is the reference's LQR bit for bit (the
//! guard only reads), so every flight that never leaves the reach is unchanged.

use nalgebra::{SMatrix, SVector};
use quadload_physics::Vehicle;

use crate::linearize::discretize_vehicle;
use crate::lqr::{dare, diag, gain, RiccatiError};
use crate::offset_free::Target;
use crate::schedule::{Schedule, TrackerSettings};

/// How far the reference's LQR is trusted (module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reach {
    /// Distance of the tracked point from the reference's (m).
    pub position: f64,
    /// The fallback's largest step of its hold point towards the reference (m).
    pub hold_step: f64,
}

impl Default for Reach {
    fn default() -> Self {
        Self {
            position: 1.0,
            hold_step: 0.5,
        }
    }
}

/// Why the state left the reach (for the log).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Departure {
    /// The tracked point this far from the reference's (m).
    Position(f64),
    NotFinite,
}

impl std::fmt::Display for Departure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Departure::Position(d) => {
                write!(f, "the tracked point is {d:.3} m from the reference's")
            }
            Departure::NotFinite => write!(f, "the state is not finite"),
        }
    }
}

/// The guarded LQR's state: the hover gain, and whether the fallback flies.
#[derive(Clone, Debug)]
pub struct Guard<const NX: usize, const NU: usize> {
    pub reach: Reach,
    hover_gain: SMatrix<f64, NU, NX>,
    /// The fallback flies now.
    pub active: bool,
    /// Episodes of fallback so far (entries into it).
    pub episodes: u32,
}

/// One guarded command: the input, and the reason when this sample began a fallback
/// episode (what the caller logs, once per episode).
#[derive(Clone, Copy, Debug)]
pub struct Guarded<const NU: usize> {
    pub u: SVector<f64, NU>,
    pub began: Option<Departure>,
}

impl<const NX: usize, const NU: usize> Guard<NX, NU> {
    /// The guard of a law with these settings (the hover gain from their weights and period).
    pub fn new<V: Vehicle<NX, NU>>(
        settings: &TrackerSettings<V, NX, NU>,
        reach: Reach,
    ) -> Result<Self, RiccatiError> {
        let p = &settings.params;
        let (a, b) = discretize_vehicle(p, &p.hover_state(0.0, 0.0), &p.hover_input(), settings.dt);
        let (q, r) = (diag(&settings.q), diag(&settings.r));
        let value = dare(&a, &b, &q, &r)?;
        Ok(Self {
            reach,
            hover_gain: gain(&a, &b, &value, &r)?,
            active: false,
            episodes: 0,
        })
    }

    /// How far outside the reach `x` is at sample `j` (`None`: within it), against bounds
    /// scaled by `scale` (1 to leave, 1/2 to come back).
    pub fn departure<V: Vehicle<NX, NU>>(
        &self,
        s: &Schedule<V, NX, NU>,
        j: usize,
        x: &SVector<f64, NX>,
        scale: f64,
    ) -> Option<Departure> {
        if !x.iter().all(|v| v.is_finite()) {
            return Some(Departure::NotFinite);
        }
        let jj = j.min(s.len() - 1);
        let p = &s.settings.params;
        let [y, z] = p.tracked_position(x);
        let [yr, zr] = s.tracked_reference(jj);
        let distance = (y - yr).hypot(z - zr);
        if distance > scale * self.reach.position {
            return Some(Departure::Position(distance));
        }
        None
    }

    /// The guarded LQR command at sample `j` (the reference shifted by `target`, as
    /// [`Schedule::lqr_to`]).
    pub fn command<V: Vehicle<NX, NU>>(
        &mut self,
        s: &Schedule<V, NX, NU>,
        j: usize,
        x: &SVector<f64, NX>,
        target: &Target<NX, NU>,
    ) -> Guarded<NU> {
        let mut began = None;
        if self.active {
            if self.departure(s, j, x, 0.5).is_none() {
                self.active = false;
            }
        } else if let Some(why) = self.departure(s, j, x, 1.0) {
            self.active = true;
            self.episodes += 1;
            began = Some(why);
        }
        let u = if self.active {
            self.hold(s, j, x, target)
        } else {
            s.lqr_to(j, x, target)
        };
        Guarded { u, began }
    }

    /// The fallback: hover LQR towards the hold point (module documentation), shifted by
    /// `target` as the reference's LQR is: a known steady force is held against in the
    /// fallback too, or the hold point, which moves with the vehicle, drifts with the force.
    fn hold<V: Vehicle<NX, NU>>(
        &self,
        s: &Schedule<V, NX, NU>,
        j: usize,
        x: &SVector<f64, NX>,
        target: &Target<NX, NU>,
    ) -> SVector<f64, NU> {
        let p = &s.settings.params;
        let hover = p.hover_input();
        if !x.iter().all(|v| v.is_finite()) {
            return s.settings.saturate(hover);
        }
        let [y, z] = p.tracked_position(x);
        let [yr, zr] = s.tracked_reference(j.min(s.len() - 1));
        let (dy, dz) = (yr - y, zr - z);
        let d = dy.hypot(dz);
        let step = if d > self.reach.hold_step {
            self.reach.hold_step / d
        } else {
            1.0
        };
        let hold = p.hover_state(y + step * dy, z + step * dz);
        let mut error = x - hold - target.dx;
        // Angles (every configuration that is not the tracked position) wrapped to a half
        // turn: a whirl is an error of less than half a turn, not of many turns.
        for &(q, _) in V::KINEMATIC {
            if !V::TRACKED.contains(&q) {
                error[q] = wrap_angle(error[q]);
            }
        }
        s.settings
            .saturate(hover + target.du - self.hover_gain * error)
    }
}

/// `a` wrapped to `(-pi, pi]`.
fn wrap_angle(a: f64) -> f64 {
    let turn = std::f64::consts::TAU;
    let w = a - turn * (a / turn).round();
    if w <= -std::f64::consts::PI {
        w + turn
    } else {
        w
    }
}
