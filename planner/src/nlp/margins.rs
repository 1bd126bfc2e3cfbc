//! Where the NLP asks for more than the scenario's limits: per interval, per knot and per
//! (interval, body, obstacle), the back-offs the repair ([`crate::repair`]) sets where the
//! independent check found a limit missed between knots. Empty margins are the plain NLP.

use std::collections::BTreeMap;

use super::dynamics::TENSION_MARGIN;

/// Back-offs of the NLP's rows (see the module documentation).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Margins {
    /// Per interval: the tension rows keep `T >= factor * T_min` (missing:
    /// [`TENSION_MARGIN`]).
    pub tension: Vec<f64>,
    /// Per interval: the pitch rows keep this far inside `phi_Q_max` (rad).
    pub pitch: Vec<f64>,
    /// Per knot: the box corners keep this much farther inside the world box (m).
    pub world: Vec<f64>,
    /// `(interval, body, obstacle)`: extra clearance (m) at the collision sites of the
    /// interval, its two knots and the sites between them.
    pub clearance: BTreeMap<(usize, usize, usize), f64>,
}

impl Margins {
    /// The tension rows' factor of `T_min` in interval `k`.
    pub fn tension_factor(&self, k: usize) -> f64 {
        self.tension.get(k).copied().unwrap_or(TENSION_MARGIN)
    }

    /// How far inside `phi_Q_max` the pitch rows of interval `k` keep.
    pub fn pitch_cut(&self, k: usize) -> f64 {
        self.pitch.get(k).copied().unwrap_or(0.0)
    }

    /// The extra world-box margin at knot `k`.
    pub fn world_extra(&self, k: usize) -> f64 {
        self.world.get(k).copied().unwrap_or(0.0)
    }

    /// The extra clearance of `body` from `obstacle` at a site in `intervals` (a knot site
    /// belongs to the intervals on both sides).
    pub fn clearance_extra(&self, intervals: &[usize], body: usize, obstacle: usize) -> f64 {
        intervals
            .iter()
            .filter_map(|&k| self.clearance.get(&(k, body, obstacle)))
            .copied()
            .fold(0.0, f64::max)
    }

    /// Raises the tension factor of interval `k` to at least `factor` (`n` intervals).
    pub fn raise_tension(&mut self, n: usize, k: usize, factor: f64) {
        if self.tension.len() < n {
            self.tension.resize(n, TENSION_MARGIN);
        }
        if let Some(f) = self.tension.get_mut(k) {
            *f = f.max(factor);
        }
    }

    /// Raises the pitch cut of interval `k` to at least `cut` (`n` intervals).
    pub fn raise_pitch(&mut self, n: usize, k: usize, cut: f64) {
        if self.pitch.len() < n {
            self.pitch.resize(n, 0.0);
        }
        if let Some(c) = self.pitch.get_mut(k) {
            *c = c.max(cut);
        }
    }

    /// Raises the world margin of knot `k` to at least `extra` (`n + 1` knots).
    pub fn raise_world(&mut self, knots: usize, k: usize, extra: f64) {
        if self.world.len() < knots {
            self.world.resize(knots, 0.0);
        }
        if let Some(e) = self.world.get_mut(k) {
            *e = e.max(extra);
        }
    }

    /// Raises the extra clearance of `(interval, body, obstacle)` to at least `extra`.
    pub fn raise_clearance(&mut self, key: (usize, usize, usize), extra: f64) {
        let e = self.clearance.entry(key).or_insert(0.0);
        *e = e.max(extra);
    }

    /// No back-off at all?
    pub fn is_empty(&self) -> bool {
        self.tension.is_empty()
            && self.pitch.is_empty()
            && self.world.is_empty()
            && self.clearance.is_empty()
    }
}
