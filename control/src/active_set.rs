//! A dense dual active-set solver (Goldfarb and Idnani, 1983) for the MPC's strictly convex
//! QP `min 0.5 x' H x + q' x` subject to `A x <= b`, exact up to round-off: it ends at a
//! point that satisfies the KKT conditions with a working set of linearly independent rows,
//! or says why not.
//!
//! It starts from the unconstrained optimum and adds one violated row at a time, keeping the
//! working set's multipliers nonnegative (a full step makes the new row hold with equality, a
//! partial step drops a row whose multiplier reaches zero), so every iterate is the optimum
//! of the QP restricted to its working set. The factors are `J = L^-T Q` and the upper
//! triangular `R` with `J' N = [R; 0]` (`H = L L'`, `N` the working rows' normals), updated
//! by Givens rotations when a row enters or leaves (`O(n^2)` each).
//!
//! The previous sample's working set, shifted one step, is a hint: violated rows in it are
//! added first (they are likely active again), which saves the partial steps that drop rows
//! added in a worse order. The hint never changes the optimum, only the path to it.
//!
//! Rows come in CSR form, so a bound row (one entry) costs `O(n)` per entry and the slack of
//! every row is one sparse product. What must hold (tests/fast_mpc.rs): on every QP of the
//! replayed flights the solution satisfies the KKT conditions to 1e-9 and equals Clarabel's
//! at tight tolerances; an infeasible QP is reported as such.

use std::fmt;

/// The rows of `A x <= b` in CSR form.
#[derive(Clone, Debug, Default)]
pub struct Rows {
    /// `start[k] .. start[k + 1]` index row `k`'s entries (`start.len()` = rows + 1).
    pub start: Vec<usize>,
    pub column: Vec<usize>,
    pub value: Vec<f64>,
    pub bound: Vec<f64>,
}

impl Rows {
    pub fn len(&self) -> usize {
        self.bound.len()
    }

    pub fn is_empty(&self) -> bool {
        self.bound.is_empty()
    }

    pub fn clear(&mut self) {
        self.start.clear();
        self.start.push(0);
        self.column.clear();
        self.value.clear();
        self.bound.clear();
    }

    /// `a_k . x`.
    pub fn dot(&self, k: usize, x: &[f64]) -> f64 {
        let range = self.start[k]..self.start[k + 1];
        self.column[range.clone()]
            .iter()
            .zip(&self.value[range])
            .map(|(&c, v)| v * x[c])
            .sum()
    }
}

/// Why the active-set solve stopped without an optimum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ActiveSetError {
    /// The Hessian is not positive definite.
    NotConvex,
    /// A violated row cannot be satisfied with the working set (the QP is infeasible).
    Infeasible { row: usize },
    /// More iterations than the bound (cycling through degenerate rows).
    IterationLimit,
    /// The data or the result is not finite.
    NotFinite,
}

impl fmt::Display for ActiveSetError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotConvex => write!(f, "the Hessian is not positive definite"),
            Self::Infeasible { row } => write!(f, "row {row} cannot hold: the QP is infeasible"),
            Self::IterationLimit => write!(f, "iteration limit reached"),
            Self::NotFinite => write!(f, "not finite"),
        }
    }
}

impl std::error::Error for ActiveSetError {}

/// A row is violated when its slack is below `-FEASIBILITY` (in the rows' own units: newtons
/// and radians for the MPC, so 1e-10 is far below what the flights resolve).
pub const FEASIBILITY: f64 = 1e-10;
/// Directions and multiplier rates below this are zero (relative to the data's scale).
const TINY: f64 = 1e-14;

/// The solver's work space: kept between samples so that a solve allocates nothing once the
/// sizes are known.
#[derive(Clone, Debug, Default)]
pub struct ActiveSet {
    n: usize,
    /// `J` (column-major, `n x n`).
    j: Vec<f64>,
    /// `R` (column-major, `n x n`, upper triangle of the working set's size used).
    r: Vec<f64>,
    d: Vec<f64>,
    z: Vec<f64>,
    step: Vec<f64>,
    slack: Vec<f64>,
    /// The working set (row indices) and its multipliers, in the order of `R`'s columns.
    pub working: Vec<usize>,
    /// Per row: in the working set.
    held: Vec<bool>,
    multipliers: Vec<f64>,
    /// The solution.
    pub x: Vec<f64>,
    /// Rows added and dropped in the last solve.
    pub iterations: u32,
}

impl ActiveSet {
    /// The multiplier of row `k` at the last solution.
    pub fn multiplier(&self, k: usize) -> f64 {
        self.working
            .iter()
            .position(|&w| w == k)
            .map_or(0.0, |p| self.multipliers[p])
    }

    /// Solves `min 0.5 x' h x + q' x` s.t. `rows`, `h` dense column-major `n x n` (both
    /// triangles), preferring the rows of `hint` when several are violated.
    pub fn solve(
        &mut self,
        h: &[f64],
        q: &[f64],
        rows: &Rows,
        hint: &[usize],
    ) -> Result<(), ActiveSetError> {
        let n = q.len();
        self.start(h, q)?;
        let m = rows.len();
        self.slack.resize(m, 0.0);
        self.held.clear();
        self.held.resize(m, false);
        self.iterations = 0;
        let limit = 5 * (n + m) as u32 + 10;
        loop {
            for k in 0..m {
                self.slack[k] = rows.bound[k] - rows.dot(k, &self.x);
            }
            let Some(p) = self.most_violated(hint) else {
                break;
            };
            // The new row's multiplier grows from zero while the working set's adapt.
            let mut added = 0.0;
            loop {
                self.iterations += 1;
                if self.iterations > limit {
                    return Err(ActiveSetError::IterationLimit);
                }
                self.directions(rows, p);
                let qa = self.working.len();
                // Partial step: the first working multiplier to reach zero.
                let mut partial = (f64::INFINITY, usize::MAX);
                for i in 0..qa {
                    if self.step[i] > TINY {
                        let t = self.multipliers[i] / self.step[i];
                        if t < partial.0 {
                            partial = (t, i);
                        }
                    }
                }
                // Full step: the row holds with equality.
                let violation = rows.dot(p, &self.x) - rows.bound[p];
                let curvature = row_dot(rows, p, &self.z);
                let full = if curvature > TINY * (1.0 + violation.abs()) {
                    violation / curvature
                } else {
                    f64::INFINITY
                };
                if !full.is_finite() && !partial.0.is_finite() {
                    return Err(ActiveSetError::Infeasible { row: p });
                }
                let t = full.min(partial.0);
                if full.is_finite() {
                    for (x, z) in self.x.iter_mut().zip(&self.z) {
                        *x -= t * z;
                    }
                }
                for i in 0..qa {
                    self.multipliers[i] -= t * self.step[i];
                }
                added += t;
                if full <= partial.0 {
                    self.add(p, added);
                    break;
                }
                self.drop(partial.1);
            }
        }
        if self.x.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(ActiveSetError::NotFinite)
        }
    }

    /// Factorizes `h`, sets `J = L^-T` and `x` to the unconstrained optimum.
    fn start(&mut self, h: &[f64], q: &[f64]) -> Result<(), ActiveSetError> {
        let n = q.len();
        self.n = n;
        self.working.clear();
        self.multipliers.clear();
        // Cholesky, lower triangle in `r` (used as scratch until the first row enters).
        self.r.clear();
        self.r.extend_from_slice(&h[..n * n]);
        let l = &mut self.r;
        for c in 0..n {
            let mut diag = l[c * n + c];
            for k in 0..c {
                diag -= l[k * n + c] * l[k * n + c];
            }
            // Also refuses NaN.
            if diag.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                return Err(ActiveSetError::NotConvex);
            }
            let diag = diag.sqrt();
            l[c * n + c] = diag;
            for row in c + 1..n {
                let mut v = l[c * n + row];
                for k in 0..c {
                    v -= l[k * n + row] * l[k * n + c];
                }
                l[c * n + row] = v / diag;
            }
        }
        // J = L^-T is upper triangular: column k solves L' J_k = e_k.
        self.j.clear();
        self.j.resize(n * n, 0.0);
        for k in 0..n {
            let col = &mut self.j[k * n..(k + 1) * n];
            col[k] = 1.0 / l[k * n + k];
            for row in (0..k).rev() {
                let mut v = 0.0;
                for i in row + 1..=k {
                    v += l[row * n + i] * col[i];
                }
                col[row] = -v / l[row * n + row];
            }
        }
        // x = -J J' q.
        self.d.resize(n, 0.0);
        for k in 0..n {
            self.d[k] = (0..=k).map(|i| self.j[k * n + i] * q[i]).sum();
        }
        self.x.clear();
        self.x.resize(n, 0.0);
        for k in 0..n {
            let dk = self.d[k];
            for i in 0..=k {
                self.x[i] -= self.j[k * n + i] * dk;
            }
        }
        self.r.clear();
        self.r.resize(n * n, 0.0);
        self.z.resize(n, 0.0);
        self.step.resize(n, 0.0);
        if self.x.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(ActiveSetError::NotFinite)
        }
    }

    /// The most violated row, among the hint's first when any of them is violated.
    fn most_violated(&self, hint: &[usize]) -> Option<usize> {
        let worst = |candidates: &mut dyn Iterator<Item = usize>| {
            candidates
                .filter(|&k| self.slack[k] < -FEASIBILITY && !self.held[k])
                .min_by(|&a, &b| self.slack[a].total_cmp(&self.slack[b]))
        };
        worst(&mut hint.iter().copied().filter(|&k| k < self.slack.len()))
            .or_else(|| worst(&mut (0..self.slack.len())))
    }

    /// `d = J' a_p`, the primal direction `z = J_2 d_2` and the multipliers' rate
    /// `step = R^-1 d_1`.
    fn directions(&mut self, rows: &Rows, p: usize) {
        let n = self.n;
        let qa = self.working.len();
        for k in 0..n {
            let col = &self.j[k * n..(k + 1) * n];
            self.d[k] = row_dot(rows, p, col);
        }
        self.z.iter_mut().for_each(|v| *v = 0.0);
        for k in qa..n {
            let dk = self.d[k];
            if dk != 0.0 {
                for (z, j) in self.z.iter_mut().zip(&self.j[k * n..(k + 1) * n]) {
                    *z += j * dk;
                }
            }
        }
        for i in (0..qa).rev() {
            let mut v = self.d[i];
            for k in i + 1..qa {
                v -= self.r[k * n + i] * self.step[k];
            }
            self.step[i] = v / self.r[i * n + i];
        }
    }

    /// Adds row `p` (with multiplier `u`) to the working set: rotates `d_2` onto its first
    /// entry, which with `d_1` becomes `R`'s new column.
    fn add(&mut self, p: usize, u: f64) {
        let n = self.n;
        let qa = self.working.len();
        for k in (qa + 1..n).rev() {
            let (a, b) = (self.d[k - 1], self.d[k]);
            if b == 0.0 {
                continue;
            }
            let h = a.hypot(b);
            let (c, s) = (a / h, b / h);
            self.d[k - 1] = h;
            self.d[k] = 0.0;
            rotate_columns(&mut self.j, n, k - 1, c, s);
        }
        for i in 0..=qa {
            self.r[qa * n + i] = self.d[i];
        }
        self.working.push(p);
        self.multipliers.push(u);
        self.held[p] = true;
    }

    /// Drops the working set's row at position `l`: removes `R`'s column and restores its
    /// triangle by rotations of rows, applied to `J`'s columns too.
    fn drop(&mut self, l: usize) {
        let n = self.n;
        let qa = self.working.len();
        for c in l..qa - 1 {
            for i in 0..=c + 1 {
                self.r[c * n + i] = self.r[(c + 1) * n + i];
            }
        }
        for i in 0..n {
            self.r[(qa - 1) * n + i] = 0.0;
        }
        for c in l..qa - 1 {
            let (a, b) = (self.r[c * n + c], self.r[c * n + c + 1]);
            if b == 0.0 {
                continue;
            }
            let h = a.hypot(b);
            let (cs, sn) = (a / h, b / h);
            for k in c..qa - 1 {
                let (x, y) = (self.r[k * n + c], self.r[k * n + c + 1]);
                self.r[k * n + c] = cs * x + sn * y;
                self.r[k * n + c + 1] = -sn * x + cs * y;
            }
            rotate_columns(&mut self.j, n, c, cs, sn);
        }
        let row = self.working.remove(l);
        self.held[row] = false;
        self.multipliers.remove(l);
    }
}

/// `(J_k, J_{k+1}) <- (c J_k + s J_{k+1}, -s J_k + c J_{k+1})`.
fn rotate_columns(j: &mut [f64], n: usize, k: usize, c: f64, s: f64) {
    let (left, right) = j[k * n..(k + 2) * n].split_at_mut(n);
    for (x, y) in left.iter_mut().zip(right.iter_mut()) {
        let (a, b) = (*x, *y);
        *x = c * a + s * b;
        *y = -s * a + c * b;
    }
}

/// `a_p . v` for a dense `v`.
fn row_dot(rows: &Rows, p: usize, v: &[f64]) -> f64 {
    rows.dot(p, v)
}
