//! The cable's complementarity: when the cable is taut and when it is slack, written once for
//! the Co-Simulation plant ([`crate::hybrid`]) and the link coordinates of Model Exchange
//! ([`crate::link_coordinates`]), so both switch on the same conditions.
//!
//! A cable pulls and never pushes: its tension `T >= 0`, the room `l - r >= 0` between the
//! load-quadrotor distance `r` and its length, and `T (l - r) = 0`. On the velocity level, an
//! arrival at `r = l` with the bodies separating is an inelastic jerk that removes their
//! relative velocity along the cable ([`slack::retauten`]: momentum kept, energy lost); on the
//! force level, a cable at `r = l` with `dr = 0` is taut exactly when the taut-mode tension
//! under the inputs and forces is non-negative. Hence:
//! - a taut cable stays taut while the taut-mode tension is at least `-`[`tension_trigger`]
//!   (a hair below zero, so round-off about an exact zero, as in free fall, never switches);
//! - a slack cable becomes taut where `r` passes `l +` [`distance_trigger`], and at that
//!   instant the tension decides ([`arrive`]): the cable stays taut unless the taut-mode
//!   tension after the jerk is below `-`[`tension_trigger`]; a re-tautening with negligible
//!   approach speed where the tension is about zero therefore stays taut instead of
//!   chattering, and one where the tension is truly negative goes slack in the same instant
//!   with `r = l`, `dr = 0`, from where the bodies first come closer (the slack phase that
//!   follows has a positive length: its indicator starts at `+`[`distance_trigger`]);
//! - the event indicators ([`tension_indicator`], [`slack_indicator`]) fall through zero
//!   exactly at these conditions and start every phase positive (by the trigger), so no
//!   phase ends at the instant it began: the cause of the plant's old "more than 1000 cable
//!   switches" refusals, where a slack phase that began on the boundary was ended at its
//!   first instant, re-tautened with zero impulse, found in compression, slackened, and so on
//!   at one instant.
//!
//! A rigid rod never switches.

use num_dual::DualNum;

use crate::slack::{self, FreeState, Jerk};
use crate::taut::{self, Forces, Input, State};
use crate::{Link, Params};

/// Which equations hold: the cable's mode (a rigid rod is always taut).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    Taut,
    Slack,
}

/// The tension below which a taut cable goes slack (its negative): a hair below zero, so a
/// switch exactly at zero tension does not trigger again at once.
pub fn tension_trigger(p: &Params) -> f64 {
    1e-12 * p.m_l * p.g.max(1.0)
}

/// How far beyond `l` the distance goes before a slack cable is taut again.
pub fn distance_trigger(p: &Params) -> f64 {
    1e-12 * p.l
}

/// The taut mode's indicator, over any number type: the tension under the forces `w` plus
/// [`tension_trigger`]; the cable goes slack where it falls through zero.
pub fn tension_indicator<D: DualNum<Primitive = f64> + Copy>(
    p: &Params,
    x: &[D; 8],
    u: &[D; 2],
    w: &[D; 4],
) -> D {
    taut::forced_tension_generic(p, x, u, w) + tension_trigger(p)
}

/// The slack mode's indicator at load-quadrotor distance `r`, over any number type:
/// `l +` [`distance_trigger`] `- r`; the cable becomes taut where it falls through zero.
pub fn slack_indicator<D: DualNum<Primitive = f64> + Copy>(p: &Params, r: D) -> D {
    -r + p.l + distance_trigger(p)
}

/// Whether a cable at length `l` with no relative velocity along it is taut at the taut
/// state `x` under the thrusts `u` and forces `w` (a rigid rod always is).
pub fn holds_taut(p: &Params, x: &State, u: &Input, w: &Forces) -> bool {
    p.link == Link::RigidRod
        || tension_indicator::<f64>(p, &(*x).into(), &(*u).into(), &(*w).into()) > 0.0
}

/// A slack cable arriving at its length at the free state `s`: the jerk, then the mode the
/// tension decides at once (see the module documentation). `Mode::Slack` comes with the
/// jerk's state too: the bodies at distance `l` without relative velocity along the cable,
/// from where the slack flight goes on.
pub fn arrive(p: &Params, s: &FreeState, u: &Input, w: &Forces) -> (Mode, Jerk) {
    let jerk = slack::retauten(p, s);
    let mode = if holds_taut(p, &jerk.state, u, w) {
        Mode::Taut
    } else {
        Mode::Slack
    };
    (mode, jerk)
}
