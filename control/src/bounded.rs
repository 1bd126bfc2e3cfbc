//! The MPC QP's optimum from a guess of which input bounds are active: a primal-dual active
//! set on the bound rows (Hintermueller, Ito and Kunisch, 2002), verified by the KKT
//! conditions of the whole QP.
//!
//! With the bound set `W` fixed, the inputs in `W` sit at their bounds and the free ones solve
//! `H_FF x_F = -(q_F + H_FB x_B)` (one Cholesky factorization of the free block); the bound
//! rows' multipliers follow from stationarity. A free input outside its bounds enters `W`, a
//! fixed one with a negative multiplier leaves it, until `W` repeats. The result is accepted
//! only when every row of the QP holds (the general rows, pitch and obstacles, then have zero
//! multipliers) and every multiplier is nonnegative: then it is the exact optimum. The guess
//! is the previous sample's active set shifted one step, with the bounds that the
//! unconstrained optimum violates: on a flight two samples rarely differ, so one or two
//! factorizations of a block smaller than `H` usually suffice, against the dual method's one
//! update per active row.
//!
//! What must hold (tests/fast_mpc.rs): wherever it is accepted, its solution is feasible, no
//! worse in cost than Clarabel's and equal in every input.

use crate::active_set::{Rows, FEASIBILITY};

/// Guesses (primal-dual steps) before the caller falls back to the dual active-set method.
pub const MAX_GUESSES: usize = 12;
/// A bound's multiplier counts as negative below this (the gradient's units: the cost per
/// newton), so that round-off at a degenerate bound does not cycle the guess.
const MULTIPLIER: f64 = 1e-10;

/// Work space for [`Bounded::solve`], kept between samples.
#[derive(Clone, Debug, Default)]
pub struct Bounded {
    /// Per input: 0 free, 1 at its upper bound, -1 at its lower bound.
    state: Vec<i8>,
    free: Vec<usize>,
    factor: Vec<f64>,
    rhs: Vec<f64>,
    /// The solution.
    pub x: Vec<f64>,
    /// The general rows (beyond the bounds) the last bound-optimal point violates, when it
    /// was refused for them.
    pub violated: Vec<usize>,
    /// Factorizations in the last solve.
    pub guesses: u32,
}

impl Bounded {
    /// The active bound rows of the last solution (row `i` upper, `n + i` lower), as the
    /// MPC's row indices.
    pub fn active_rows(&self, out: &mut Vec<usize>) {
        let n = self.state.len();
        out.extend((0..n).filter_map(|i| match self.state[i] {
            1 => Some(i),
            -1 => Some(n + i),
            _ => None,
        }));
    }

    /// Solves `min 0.5 x' h x + q' x` s.t. `rows` (whose first `n` rows are `x_i <= hi_i`
    /// and next `n` rows `-x_i <= -lo_i`), from the guess `rows_guess` (bound row indices).
    /// `false` when no guess of [`MAX_GUESSES`] met the KKT conditions (with
    /// [`Bounded::violated`] the general rows that the bounds' optimum violates, if it got
    /// that far).
    pub fn solve(&mut self, h: &[f64], q: &[f64], rows: &Rows, rows_guess: &[usize]) -> bool {
        let n = q.len();
        self.state.clear();
        self.state.resize(n, 0);
        for &r in rows_guess {
            if r < n {
                self.state[r] = 1;
            } else if r < 2 * n {
                self.state[r - n] = -1;
            }
        }
        let hi = |i: usize| rows.bound[i];
        let lo = |i: usize| -rows.bound[n + i];
        self.x.resize(n, 0.0);
        self.violated.clear();
        self.guesses = 0;
        for _ in 0..MAX_GUESSES {
            self.guesses += 1;
            if !self.solve_free(h, q, &hi, &lo) {
                return false;
            }
            // Update the guess: violated free inputs enter, negative multipliers leave.
            let mut changed = false;
            for i in 0..n {
                let gradient: f64 = h[i * n..(i + 1) * n]
                    .iter()
                    .zip(&self.x)
                    .map(|(a, b)| a * b)
                    .sum::<f64>()
                    + q[i];
                match self.state[i] {
                    0 if self.x[i] > hi(i) + FEASIBILITY => {
                        self.state[i] = 1;
                        changed = true;
                    }
                    0 if self.x[i] < lo(i) - FEASIBILITY => {
                        self.state[i] = -1;
                        changed = true;
                    }
                    // Upper: H x + q + u = 0, u >= 0.
                    1 if -gradient < -MULTIPLIER => {
                        self.state[i] = 0;
                        changed = true;
                    }
                    // Lower: H x + q - u = 0, u >= 0.
                    -1 if gradient < -MULTIPLIER => {
                        self.state[i] = 0;
                        changed = true;
                    }
                    _ => {}
                }
            }
            if !changed {
                // Every multiplier is nonnegative and every bound holds: the general rows
                // decide.
                self.violated.clear();
                self.violated.extend(
                    (2 * n..rows.len())
                        .filter(|&k| rows.dot(k, &self.x) > rows.bound[k] + FEASIBILITY),
                );
                return self.violated.is_empty();
            }
        }
        false
    }

    /// The free inputs' optimum with the others at their bounds; `false` when the free
    /// block is not positive definite.
    fn solve_free(
        &mut self,
        h: &[f64],
        q: &[f64],
        hi: &dyn Fn(usize) -> f64,
        lo: &dyn Fn(usize) -> f64,
    ) -> bool {
        let n = q.len();
        self.free.clear();
        for i in 0..n {
            match self.state[i] {
                1 => self.x[i] = hi(i),
                -1 => self.x[i] = lo(i),
                _ => self.free.push(i),
            }
        }
        let f = self.free.len();
        self.factor.resize(f * f, 0.0);
        self.rhs.resize(f, 0.0);
        for (a, &i) in self.free.iter().enumerate() {
            let col = &h[i * n..(i + 1) * n];
            for (b, &k) in self.free.iter().enumerate().skip(a) {
                self.factor[a * f + b] = col[k];
            }
            let fixed: f64 = (0..n)
                .filter(|&k| self.state[k] != 0)
                .map(|k| col[k] * self.x[k])
                .sum();
            self.rhs[a] = -(q[i] + fixed);
        }
        // Cholesky of the free block (lower triangle, column-major: column a, rows b >= a).
        let l = &mut self.factor;
        for c in 0..f {
            let mut diag = l[c * f + c];
            for k in 0..c {
                diag -= l[k * f + c] * l[k * f + c];
            }
            // Also refuses NaN.
            if diag.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                return false;
            }
            let diag = diag.sqrt();
            l[c * f + c] = diag;
            for row in c + 1..f {
                let mut v = l[c * f + row];
                for k in 0..c {
                    v -= l[k * f + row] * l[k * f + c];
                }
                l[c * f + row] = v / diag;
            }
        }
        // L y = rhs, L' x_F = y.
        for row in 0..f {
            let mut v = self.rhs[row];
            for k in 0..row {
                v -= l[k * f + row] * self.rhs[k];
            }
            self.rhs[row] = v / l[row * f + row];
        }
        for row in (0..f).rev() {
            let mut v = self.rhs[row];
            for k in row + 1..f {
                v -= l[row * f + k] * self.rhs[k];
            }
            self.rhs[row] = v / l[row * f + row];
        }
        for (a, &i) in self.free.iter().enumerate() {
            self.x[i] = self.rhs[a];
        }
        self.x.iter().all(|v| v.is_finite())
    }
}
