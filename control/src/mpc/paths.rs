//! The fast exact paths of a sample's QP, each accepted only at the QP's optimum: the
//! unconstrained optimum by the Riccati recursion, a guess of the active input bounds, the
//! dual active-set method with the obstacle rows held, and the softened QP from a working set.

use nalgebra::SVector;
use quadload_physics::Vehicle;

use super::{Layout, Mpc, QpPath, Solved};
use crate::active_set::{ActiveSetError, FEASIBILITY};
use crate::obstacles::ROWS_PER_STEP;
use crate::riccati::Step;
use crate::schedule::Schedule;
use crate::soft::{self, Slacks};

/// Working-set updates of the softened QP from the bounds' optimum (`soft::solve`) before
/// the better but dearer guess of the dual method: on the window flight with tight limits
/// the updates that succeed take 1 to 15, and 8 more cost about 80 us.
const FIRST_SOFT_UPDATES: usize = 8;

impl<const NX: usize, const NU: usize> Mpc<NX, NU> {
    /// The unconstrained optimum by the Riccati recursion (`crate::riccati`), kept in
    /// `self.riccati` when it satisfies every row of the QP (then it is the QP's exact
    /// optimum, with every slack zero).
    pub(super) fn riccati_accepts<V: Vehicle<NX, NU>>(
        &mut self,
        s: &Schedule<V, NX, NU>,
        j: usize,
    ) -> bool {
        let n = self.n;
        let last = s.len() - 1;
        let at = |i: usize| (j + i).min(last);
        let mut riccati = std::mem::take(&mut self.riccati);
        let solved = riccati.solve(
            n,
            |i| Step {
                a: &s.a[at(i)],
                b: &s.b[at(i)],
                c: self.step_residual(s, j, i),
            },
            &s.q,
            &s.r,
            &s.p[at(n)],
            &self.e_free[0],
        );
        self.riccati = riccati;
        if solved.is_none() {
            return false;
        }
        let (du, e) = (&self.riccati.du, &self.riccati.e);
        let b = &self.b;
        let nu = NU * n;
        let holds = |value: f64, row: usize| value <= b[row] + FEASIBILITY;
        for (i, d) in du.iter().enumerate() {
            for c in 0..NU {
                if !(holds(d[c], i * NU + c) && holds(-d[c], nu + i * NU + c)) {
                    return false;
                }
            }
        }
        let layout = self.layout(s);
        if let Some(pitch) = layout.pitch {
            for (i, (e, free)) in e.iter().zip(&self.e_free).enumerate().skip(1) {
                let moved = e[V::PITCH] - free[V::PITCH];
                let row = pitch + 2 * (i - 1);
                if !(holds(moved, row) && holds(-moved, row + 1)) {
                    return false;
                }
            }
        }
        for (q, (&i, &m)) in self.constrained.iter().zip(&self.row_samples).enumerate() {
            let moved = e[i] - self.e_free[i];
            for (k, row) in s.obstacles[m].iter().take(ROWS_PER_STEP).enumerate() {
                if !holds(
                    row.gradient.dot(&moved),
                    layout.obstacle + ROWS_PER_STEP * q + k,
                ) {
                    return false;
                }
            }
        }
        true
    }

    /// The condensed QP's optimum by the dual active-set method (`crate::active_set`), with
    /// the obstacle rows held hard: that is the optimum of the softened QP too when each
    /// constrained step's multipliers sum to at most the slack's penalty (then a zero slack
    /// satisfies the slack's KKT condition). `None` otherwise, or when the method fails.
    pub(super) fn active_set_solution<V: Vehicle<NX, NU>>(
        &mut self,
        s: &Schedule<V, NX, NU>,
    ) -> Option<Solved<NU>> {
        let nv = NU * self.n;
        let layout = self.layout(s);
        // The Hessian, both triangles (`p_values` is the upper one, column by column).
        self.hessian.clear();
        self.hessian.resize(nv * nv, 0.0);
        let mut k = 0;
        for col in 0..nv {
            for row in 0..=col {
                self.hessian[col * nv + row] = self.p_values[k];
                self.hessian[row * nv + col] = self.p_values[k];
                k += 1;
            }
        }
        // The rows with input entries, CSR; the slacks' own rows (`-s <= 0`) drop out with
        // the slacks held at zero.
        if self.pattern.0.is_empty() {
            self.pattern = self.constraint_pattern(s);
        }
        let (colptr, rowval) = &self.pattern;
        let rows = &mut self.rows;
        rows.clear();
        let m = layout.slack;
        let count = &mut self.row_fill;
        count.clear();
        count.resize(m + 1, 0);
        for &r in &rowval[..colptr[nv]] {
            count[r + 1] += 1;
        }
        for r in 0..m {
            count[r + 1] += count[r];
        }
        rows.start.clone_from(count);
        rows.column.resize(colptr[nv], 0);
        rows.value.resize(colptr[nv], 0.0);
        for col in 0..nv {
            let entries = colptr[col]..colptr[col + 1];
            for (&r, &value) in rowval[entries.clone()].iter().zip(&self.a_values[entries]) {
                let at = count[r];
                rows.column[at] = col;
                rows.value[at] = value;
                count[r] += 1;
            }
        }
        rows.bound.extend_from_slice(&self.b[..m]);
        // The guess: the previous working set's bound rows one step later, and the bounds the
        // unconstrained optimum violates.
        self.guess.clear();
        self.guess
            .extend(self.hint.iter().copied().filter(|&r| r < 2 * nv));
        if self.riccati.du.len() == self.n {
            for (i, du) in self.riccati.du.iter().flat_map(|d| d.iter()).enumerate() {
                let taken = self.guess.contains(&i) || self.guess.contains(&(nv + i));
                if !taken && *du > self.b[i] + FEASIBILITY {
                    self.guess.push(i);
                } else if !taken && -du > self.b[nv + i] + FEASIBILITY {
                    self.guess.push(nv + i);
                }
            }
        }
        if self
            .bounded
            .solve(&self.hessian, &self.q[..nv], &self.rows, &self.guess)
        {
            self.hint.clear();
            self.guess.clear();
            self.bounded.active_rows(&mut self.guess);
            self.hint.extend(
                self.guess
                    .iter()
                    .filter_map(|&r| shift_row(r, nv, &layout, NU)),
            );
            self.solution.extend_from_slice(&self.bounded.x);
            return Some(Solved {
                du: SVector::from_fn(|i, _| self.bounded.x[i]),
                path: QpPath::GuessedBounds,
                iterations: self.bounded.guesses,
                obstacle_slack: 0.0,
            });
        }
        // The bounds' optimum violates only obstacle rows: the softened QP from the bounds'
        // working set with those rows held (slacks at zero to start).
        let steps = self.constrained.len();
        let obstacle_rows = layout.obstacle..layout.slack;
        if steps > 0
            && !self.bounded.violated.is_empty()
            && self
                .bounded
                .violated
                .iter()
                .all(|r| obstacle_rows.contains(r))
        {
            self.guess.clear();
            self.bounded.active_rows(&mut self.guess);
            // The most violated row only: the updates add the others where needed (all at
            // once can leave the working set without a solution).
            let rows = &self.rows;
            let x = &self.bounded.x;
            let excess = |r: usize| rows.dot(r, x) - rows.bound[r];
            if let Some(&worst) = self
                .bounded
                .violated
                .iter()
                .max_by(|&&a, &&b| excess(a).total_cmp(&excess(b)))
            {
                self.guess.push(worst);
            }
            let guess = std::mem::take(&mut self.guess);
            let no_free = vec![false; steps];
            let solved = self.soft_solution(
                &layout,
                nv,
                s.settings.obstacle_penalty,
                &guess,
                &no_free,
                FIRST_SOFT_UPDATES,
            );
            self.guess = guess;
            self.hint.clear();
            if solved.is_some() {
                return solved;
            }
            // The softened QP from the dual method's working set on it (the hard rows cannot
            // be the answer: the bounds' optimum already violates them).
            return self.softened_from_regularized(&layout, nv, s.settings.obstacle_penalty);
        }
        let solved = self
            .active_set
            .solve(&self.hessian, &self.q[..nv], &self.rows, &self.hint);
        // The next sample's hint: this working set one step later.
        self.hint.clear();
        let penalty = s.settings.obstacle_penalty;
        // The hard rows' optimum is the softened QP's when each constrained step's
        // multipliers sum to at most the penalty (a zero slack then meets its KKT condition).
        let exceeded = match solved {
            Ok(()) => (0..steps).any(|q| {
                let base = layout.obstacle + ROWS_PER_STEP * q;
                let pull: f64 = (base..base + ROWS_PER_STEP)
                    .map(|r| self.active_set.multiplier(r))
                    .sum();
                pull > penalty
            }),
            Err(ActiveSetError::Infeasible { .. }) if steps > 0 => true,
            Err(_) => return None,
        };
        if exceeded {
            return self.softened_from_regularized(&layout, nv, penalty);
        }
        self.hint.extend(
            self.active_set
                .working
                .iter()
                .filter_map(|&r| shift_row(r, nv, &layout, NU)),
        );
        self.solution.extend_from_slice(&self.active_set.x);
        Some(Solved {
            du: SVector::from_fn(|i, _| self.active_set.x[i]),
            path: QpPath::ActiveSet,
            iterations: self.active_set.iterations,
            obstacle_slack: 0.0,
        })
    }

    /// The softened QP from the working set of the dual method on it with a tiny slack
    /// curvature (`soft::guess`).
    pub(super) fn softened_from_regularized(
        &mut self,
        layout: &Layout,
        nv: usize,
        penalty: f64,
    ) -> Option<Solved<NU>> {
        let of_row = self.slack_of_row(layout);
        let slacks = Slacks {
            of_row: &of_row,
            count: self.constrained.len(),
            penalty,
        };
        let (held, free) = soft::guess(
            &self.hessian,
            &self.q[..nv],
            &self.rows,
            &slacks,
            &mut self.active_set,
        )?;
        self.soft_solution(layout, nv, penalty, &held, &free, soft::MAX_UPDATES)
    }

    /// For each row of the QP (CSR, without the slacks' own rows), the slack it has.
    pub(super) fn slack_of_row(&self, layout: &Layout) -> Vec<Option<usize>> {
        (0..self.rows.len())
            .map(|r| {
                (layout.obstacle..layout.slack)
                    .contains(&r)
                    .then(|| (r - layout.obstacle) / ROWS_PER_STEP)
            })
            .collect()
    }

    /// The softened QP (`crate::soft`) from the working set `held` with the slacks of `free`
    /// off their bounds.
    pub(super) fn soft_solution(
        &mut self,
        layout: &Layout,
        nv: usize,
        penalty: f64,
        held: &[usize],
        free: &[bool],
        max_updates: usize,
    ) -> Option<Solved<NU>> {
        let of_row = self.slack_of_row(layout);
        let slacks = Slacks {
            of_row: &of_row,
            count: free.len(),
            penalty,
        };
        let solution = soft::solve(
            &self.hessian,
            &self.q[..nv],
            &self.rows,
            &slacks,
            held,
            free,
            max_updates,
        )?;
        self.solution.extend_from_slice(&solution.x);
        self.slacks.extend_from_slice(&solution.s);
        Some(Solved {
            du: SVector::from_fn(|i, _| solution.x[i]),
            path: QpPath::Softened,
            iterations: solution.updates,
            obstacle_slack: solution.s.iter().copied().fold(0.0, f64::max),
        })
    }
}

/// Row `r` of a sample's QP one step later (the next sample's row for the same constraint),
/// `None` for the first step's rows and the obstacle rows (they hold at every second step).
fn shift_row(r: usize, nv: usize, layout: &Layout, nu: usize) -> Option<usize> {
    if r < 2 * nv {
        (r % nv >= nu).then(|| r - nu)
    } else {
        match layout.pitch {
            Some(pitch) if r < layout.obstacle && r >= pitch + 2 => Some(r - 2),
            _ => None,
        }
    }
}
