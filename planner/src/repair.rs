//! Between-knot validity enforced by the solve: what the independent check found missed
//! ([`shortfalls`]), and how the NLP is backed off where it was ([`back_off`]).
//!
//! The NLP keeps its limits at sampled points (the tension at the RK4 substep states, the
//! clearances at the knots and at 1/3 and 2/3 of each interval, the box corners at the
//! knots), the independent check ([`crate::verify`]) along the trajectory integrated between
//! them. Where the check finds a limit missed, the rows of the intervals around it are
//! backed off by the measured shortfall plus a relief ([`relief`]) and the start is solved
//! again from its last solution ([`crate::solve`]), at most [`REPAIR_ROUNDS`] times:
//!
//! - tension under `T_min` in interval `k`: the tension rows of intervals `k - 1 ..= k + 1`
//!   keep `T >= (f + s / T_min + relief) T_min`, `f` their factor so far, `s` the shortfall;
//! - a body closer to an obstacle than `d_min / 2` between knots (or than `d_min` at a knot):
//!   that body's collision rows against that obstacle, at the sites of the interval (its two
//!   knots and the two sites between them), keep the shortfall plus the relief more;
//! - a box corner out of the world box: the corner rows of the two knots keep that much
//!   farther inside; the pitch beyond `phi_Q_max`: the interval's pitch rows that much
//!   inside.
//!
//! What must hold: [`shortfalls`] is empty exactly when the check passes the limits the plan
//! is judged by ([`crate::plan::PlanSummary::rejection`], the same [`Acceptance`] and
//! tolerance), so a repaired plan that ends the loop is accepted, and a plan the loop gives
//! up on is refused with the first shortfall's words ([`Shortfall::describe`]). Nothing here
//! loosens a limit: the margins only grow.

use crate::nlp::Margins;
use crate::verify::{Acceptance, DenseCheck};
use crate::world::Body;

/// Re-solves of one start at most for the repair.
pub const REPAIR_ROUNDS: usize = 4;

/// Which limit was missed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Limit {
    /// The cable tension under `T_min`.
    Tension,
    /// Body `body` (index in the vehicle's bodies) too close to `obstacle`; `at_knot`: at the
    /// interval's first knot (limit `d_min`), else between knots (`d_min / 2`).
    Clearance {
        body: usize,
        obstacle: usize,
        at_knot: bool,
    },
    /// A corner of body `body` outside the world box.
    World { body: usize, at_knot: bool },
    /// `|phi_Q|` beyond `phi_Q_max` between knots.
    Pitch,
    /// `|dphi_Q|` beyond `dphi_Q_max` between knots (no back-off: the pitch rate is linear
    /// over an interval, its knot bounds hold in between).
    PitchRate,
    /// The goal missed (no back-off: start and goal are fixed).
    Goal,
}

/// A limit missed by the plan: where, when and by how much.
#[derive(Clone, Debug, PartialEq)]
pub struct Shortfall {
    pub limit: Limit,
    /// The interval (or the knot, for a limit at a knot).
    pub interval: usize,
    pub time: f64,
    /// The value the check found (N, m, rad, rad/s).
    pub value: f64,
    /// The limit it missed.
    pub bound: f64,
}

impl Shortfall {
    /// How far past the limit (positive).
    pub fn by(&self) -> f64 {
        match self.limit {
            Limit::Tension | Limit::Clearance { .. } => self.bound - self.value,
            _ => self.value - self.bound,
        }
    }

    /// The shortfall in the world's words: the constraint, the body, the obstacle, the time.
    pub fn describe(&self, bodies: &[Body], obstacle_name: impl Fn(usize) -> String) -> String {
        let body = |b: usize| bodies.get(b).map_or("body", |b| b.name());
        match self.limit {
            Limit::Tension => format!(
                "the cable tension falls to {:.4e} N at t = {:.3} s (interval {}), below T_min = {:.4e} N",
                self.value, self.time, self.interval, self.bound
            ),
            Limit::Clearance {
                body: b,
                obstacle,
                at_knot,
            } => format!(
                "{} the {} is {:.4} m from \"{}\" (t = {:.3} s), less than {} = {} m",
                if at_knot { "at a knot" } else { "between knots" },
                body(b),
                self.value,
                obstacle_name(obstacle),
                self.time,
                if at_knot { "d_min" } else { "d_min / 2" },
                self.bound
            ),
            Limit::World { body: b, at_knot } => format!(
                "the {} sticks {:.4} m out of the world box (bounds.world) {} t = {:.3} s",
                body(b),
                self.value,
                if at_knot { "at the knot" } else { "between knots, near" },
                self.time
            ),
            Limit::Pitch => format!(
                "the pitch reaches {:.4} rad between knots (t = {:.3} s), beyond phi_Q_max = {} rad",
                self.value, self.time, self.bound
            ),
            Limit::PitchRate => format!(
                "the pitch rate reaches {:.4} rad/s between knots (t = {:.3} s), beyond dphi_Q_max = {} rad/s",
                self.value, self.time, self.bound
            ),
            Limit::Goal => format!("the goal is missed by {:.3e}", self.value),
        }
    }
}

/// Every limit of `limits` the check missed, knot by knot and interval by interval, in the
/// order [`crate::plan::PlanSummary::rejection`] tests them (clearance at knots, between
/// knots, world box, pitch, pitch rate, tension, goal).
pub fn shortfalls(check: &DenseCheck, limits: &Acceptance) -> Vec<Shortfall> {
    let tol = limits.tolerance;
    let mut found = Vec::new();
    for (k, knot) in check.knots.iter().enumerate() {
        for (body, near) in knot.clearance.iter().enumerate() {
            if let Some(near) = near {
                let bound = limits.min_clearance_at_knots + limits.margin(body);
                if near.distance < bound - tol {
                    found.push(Shortfall {
                        limit: Limit::Clearance {
                            body,
                            obstacle: near.obstacle,
                            at_knot: true,
                        },
                        interval: k,
                        time: knot.time,
                        value: near.distance,
                        bound,
                    });
                }
            }
        }
    }
    for (k, interval) in check.intervals.iter().enumerate() {
        for (body, near) in interval.clearance.iter().enumerate() {
            if let Some(near) = near {
                let bound = limits.min_clearance_between_knots + limits.margin(body);
                if near.distance < bound - tol {
                    found.push(Shortfall {
                        limit: Limit::Clearance {
                            body,
                            obstacle: near.obstacle,
                            at_knot: false,
                        },
                        interval: k,
                        time: near.time,
                        value: near.distance,
                        bound,
                    });
                }
            }
        }
    }
    for (k, knot) in check.knots.iter().enumerate() {
        for (body, &excess) in knot.world_excess.iter().enumerate() {
            if excess > tol {
                found.push(Shortfall {
                    limit: Limit::World {
                        body,
                        at_knot: true,
                    },
                    interval: k,
                    time: knot.time,
                    value: excess,
                    bound: 0.0,
                });
            }
        }
    }
    for (k, interval) in check.intervals.iter().enumerate() {
        for (body, &(excess, time)) in interval.world_excess.iter().enumerate() {
            if excess > tol {
                found.push(Shortfall {
                    limit: Limit::World {
                        body,
                        at_knot: false,
                    },
                    interval: k,
                    time,
                    value: excess,
                    bound: 0.0,
                });
            }
        }
    }
    for (k, interval) in check.intervals.iter().enumerate() {
        if interval.max_pitch.0 > limits.phi_q_max * (1.0 + tol) {
            found.push(Shortfall {
                limit: Limit::Pitch,
                interval: k,
                time: interval.max_pitch.1,
                value: interval.max_pitch.0,
                bound: limits.phi_q_max,
            });
        }
    }
    for (k, interval) in check.intervals.iter().enumerate() {
        if interval.max_pitch_rate.0 > limits.dphi_q_max * (1.0 + tol) {
            found.push(Shortfall {
                limit: Limit::PitchRate,
                interval: k,
                time: interval.max_pitch_rate.1,
                value: interval.max_pitch_rate.0,
                bound: limits.dphi_q_max,
            });
        }
    }
    if let Some(t_min) = limits.t_min {
        for (k, interval) in check.intervals.iter().enumerate() {
            let at_knot = check.knot_tension.get(k).copied().unwrap_or(f64::INFINITY);
            let (value, time) = if at_knot < interval.min_tension.0 {
                (at_knot, check.knots[k].time)
            } else {
                interval.min_tension
            };
            // A slack cable is a tension of zero or less for the limit (the plant integrates
            // the slack flight, whose "tension" is not a cable force).
            let value = if interval.slack {
                value.min(0.0)
            } else {
                value
            };
            if value < t_min * (1.0 - tol) || interval.slack {
                found.push(Shortfall {
                    limit: Limit::Tension,
                    interval: k,
                    time,
                    value,
                    bound: t_min,
                });
            }
        }
    }
    if check.goal_error > 1e-6 {
        found.push(Shortfall {
            limit: Limit::Goal,
            interval: check.intervals.len(),
            time: check.knots.last().map_or(0.0, |k| k.time),
            value: check.goal_error,
            bound: 1e-6,
        });
    }
    found
}

/// The relief beyond a measured shortfall `by`: a quarter of it and `floor` (so that a
/// shortfall that moves a little when the plan changes is still covered next time).
pub fn relief(by: f64, floor: f64) -> f64 {
    0.25 * by + floor
}

/// Relief floors: of the tension factor (fraction of `T_min`), of a clearance (m), of the
/// world margin (m), of the pitch (rad).
const TENSION_FLOOR: f64 = 0.003;
const CLEARANCE_FLOOR: f64 = 0.001;
const WORLD_FLOOR: f64 = 0.001;
const PITCH_FLOOR: f64 = 0.002;

/// Backs `margins` off by every shortfall it can act on (`n` intervals); returns whether
/// any margin grew (a shortfall of the pitch rate or the goal has no back-off).
pub fn back_off(margins: &mut Margins, found: &[Shortfall], n: usize) -> bool {
    let mut changed = false;
    for shortfall in found {
        let k = shortfall.interval;
        let by = shortfall.by();
        match shortfall.limit {
            Limit::Tension => {
                let raise = by / shortfall.bound + relief(by / shortfall.bound, TENSION_FLOOR);
                let factor = margins.tension_factor(k.min(n - 1)) + raise;
                for j in k.saturating_sub(1)..=(k + 1).min(n - 1) {
                    margins.raise_tension(n, j, factor);
                }
                changed = true;
            }
            Limit::Clearance {
                body,
                obstacle,
                at_knot,
            } => {
                // A knot belongs to the intervals on both sides.
                let intervals: &[usize] = if at_knot {
                    &[k.saturating_sub(1), k.min(n - 1)]
                } else {
                    &[k]
                };
                let extra = margins.clearance_extra(intervals, body, obstacle)
                    + by
                    + relief(by, CLEARANCE_FLOOR);
                for &j in intervals {
                    margins.raise_clearance((j, body, obstacle), extra);
                }
                changed = true;
            }
            Limit::World { at_knot, .. } => {
                let knots: &[usize] = if at_knot { &[k, k] } else { &[k, k + 1] };
                for &j in knots {
                    let extra = margins.world_extra(j) + by + relief(by, WORLD_FLOOR);
                    margins.raise_world(n + 1, j, extra);
                }
                changed = true;
            }
            Limit::Pitch => {
                let cut = margins.pitch_cut(k) + by + relief(by, PITCH_FLOOR);
                margins.raise_pitch(n, k, cut);
                changed = true;
            }
            Limit::PitchRate | Limit::Goal => {}
        }
    }
    changed
}
