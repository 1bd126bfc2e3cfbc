//! The obstacle-aware MPC's QP with its slacks, exactly, when some slack is active: the
//! samples where holding every obstacle row hard would cost more than the rows' penalty.
//!
//! Variables `x` (input deviations) and `s` (one slack per constrained step, cost `rho s`):
//!
//! ```text
//! min 0.5 x' H x + q' x + rho sum s   s.t.   a_k x - s_(k) <= b_k  (rows with a slack),
//!                                            a_k x <= b_k          (the others),   s >= 0
//! ```
//!
//! The Hessian is singular in `s`, so neither the dual active-set method nor a Cholesky
//! factorization applies; a working set `W` (rows and slack bounds held with equality) that
//! pins every slack gives a nonsingular KKT system
//!
//! ```text
//! [ H    0    Ax' ] [x]   [ -q   ]
//! [ 0    0    As' ] [s] = [ -rho ]
//! [ Ax   As   0   ] [l]   [ b_W  ]
//! ```
//!
//! solved by a dense LU. The guess is the working set of the dual active-set method on the
//! QP with a tiny curvature on the slacks (which makes it strictly convex; its active set is
//! the exact one unless the problem is degenerate); from there the most negative multiplier
//! leaves or the most violated row enters until nothing changes. The result is accepted only
//! when every row holds and every multiplier is nonnegative (the KKT conditions of the whole
//! QP: then it is the exact optimum).
//!
//! What must hold (tests/fast_mpc.rs): on the samples of the obstacle-aware flight with tight
//! limits that need it, the solution is feasible, no worse in cost than Clarabel's and
//! equal in every input.

use nalgebra::{DMatrix, DVector};

use crate::active_set::{ActiveSet, Rows, FEASIBILITY};

/// Working-set updates from the dual method's guess (`guess`) before the caller falls back
/// to Clarabel; from a rougher guess the caller gives fewer (it has a better one to try).
pub const MAX_UPDATES: usize = 30;
/// A multiplier counts as negative below this.
const MULTIPLIER: f64 = 1e-10;
/// The slacks' curvature for the guess, relative to the Hessian's largest diagonal entry.
const GUESS_CURVATURE: f64 = 1e-8;

/// The softened QP's data beyond the hard rows.
pub struct Slacks<'a> {
    /// For each row, the slack it has (`None`: a hard row).
    pub of_row: &'a [Option<usize>],
    pub count: usize,
    /// The cost per unit of each slack.
    pub penalty: f64,
}

/// The solution: inputs, slacks, and the updates it took.
#[derive(Clone, Debug, Default)]
pub struct SoftSolution {
    pub x: Vec<f64>,
    pub s: Vec<f64>,
    pub updates: u32,
}

/// The guess for [`solve`]: the working set of the dual active-set method on the QP with
/// the curvature [`GUESS_CURVATURE`] on the slacks (rows held, and which slacks are off
/// their bound). `None` when that method fails.
pub fn guess(
    h: &[f64],
    q: &[f64],
    rows: &Rows,
    slacks: &Slacks<'_>,
    work: &mut ActiveSet,
) -> Option<(Vec<usize>, Vec<bool>)> {
    let n = q.len();
    let m = rows.len();
    let ns = slacks.count;
    let size = n + ns;
    let largest = (0..n).map(|i| h[i * n + i]).fold(0.0, f64::max);
    let mut h_ext = vec![0.0; size * size];
    for col in 0..n {
        h_ext[col * size..col * size + n].copy_from_slice(&h[col * n..(col + 1) * n]);
    }
    for i in 0..ns {
        h_ext[(n + i) * size + n + i] = GUESS_CURVATURE * largest.max(1.0);
    }
    let mut q_ext = q.to_vec();
    q_ext.extend(std::iter::repeat_n(slacks.penalty, ns));
    let mut ext = Rows::default();
    ext.clear();
    for k in 0..m {
        for e in rows.start[k]..rows.start[k + 1] {
            ext.column.push(rows.column[e]);
            ext.value.push(rows.value[e]);
        }
        if let Some(i) = slacks.of_row[k] {
            ext.column.push(n + i);
            ext.value.push(-1.0);
        }
        ext.start.push(ext.column.len());
        ext.bound.push(rows.bound[k]);
    }
    for i in 0..ns {
        ext.column.push(n + i);
        ext.value.push(-1.0);
        ext.start.push(ext.column.len());
        ext.bound.push(0.0);
    }
    work.solve(&h_ext, &q_ext, &ext, &[]).ok()?;
    let held: Vec<usize> = work.working.iter().copied().filter(|&k| k < m).collect();
    let free = (0..ns).map(|i| !work.working.contains(&(m + i))).collect();
    Some((held, free))
}

/// Solves the softened QP from the guess `rows_guess` (rows held with equality) and
/// `free_slacks` (slacks not held at zero); `None` when no working set of `max_updates`
/// met the KKT conditions or a KKT system was singular.
pub fn solve(
    h: &[f64],
    q: &[f64],
    rows: &Rows,
    slacks: &Slacks<'_>,
    rows_guess: &[usize],
    free_slacks: &[bool],
    max_updates: usize,
) -> Option<SoftSolution> {
    let m = rows.len();
    let ns = slacks.count;
    // Working set: rows `0..m`, slack bounds `m..m + ns`.
    let mut working: Vec<bool> = vec![false; m + ns];
    for &k in rows_guess.iter().filter(|&&k| k < m) {
        working[k] = true;
    }
    for i in 0..ns {
        working[m + i] = !free_slacks.get(i).copied().unwrap_or(false);
    }
    let mut out = SoftSolution::default();
    // The last row that entered (at first the guess's last row with a slack).
    let mut entered = rows_guess
        .iter()
        .rev()
        .find(|&&k| k < m && slacks.of_row[k].is_some())
        .copied();
    for update in 0..max_updates {
        out.updates = update as u32 + 1;
        let active: Vec<usize> = (0..m + ns).filter(|&k| working[k]).collect();
        let Some((x, slack, multipliers)) = solve_working_set(h, q, rows, slacks, &active) else {
            // The row that entered depends on the working set (its inputs are all held by
            // bounds, say): with its slack off the bound the slack meets it.
            match entered.and_then(|k| slacks.of_row[k]) {
                Some(i) if working[m + i] => {
                    working[m + i] = false;
                    entered = None;
                    continue;
                }
                _ => return None,
            }
        };
        out.x = x;
        out.s = slack;
        // One change per update (the most negative multiplier leaves, else the most
        // violated row enters): several at once can leave the system without a solution.
        let mut changed = false;
        let multipliers = &multipliers;
        let leaving = (0..active.len())
            .filter(|&w| multipliers[w] < -MULTIPLIER)
            .min_by(|&a, &b| multipliers[a].total_cmp(&multipliers[b]));
        if let Some(w) = leaving {
            working[active[w]] = false;
            entered = None;
            changed = true;
        } else {
            let violation = |k: usize| -> f64 {
                if k < m {
                    let slack = slacks.of_row[k].map_or(0.0, |i| out.s[i]);
                    rows.dot(k, &out.x) - slack - rows.bound[k]
                } else {
                    -out.s[k - m]
                }
            };
            let entering = (0..m + ns)
                .filter(|&k| !working[k] && violation(k) > FEASIBILITY)
                .max_by(|&a, &b| violation(a).total_cmp(&violation(b)));
            if let Some(k) = entering {
                working[k] = true;
                entered = Some(k);
                changed = true;
            }
        }
        // A slack that no working row pins any more goes back to its bound.
        for i in 0..ns {
            let pinned = (0..m).any(|k| working[k] && slacks.of_row[k] == Some(i));
            if !working[m + i] && !pinned {
                working[m + i] = true;
                changed = true;
            }
        }
        if !changed {
            return Some(out);
        }
    }
    None
}

/// The KKT system of the working set `active` (rows `0..m`, slack bounds `m..`): the inputs
/// that a bound row holds are fixed and eliminated (on the tight flights most of the set are
/// bounds, so the system left is small), the rest solved by a dense LU. Returns the inputs,
/// the slacks and the multipliers in the order of `active`; `None` when the system is
/// singular or solves inaccurately.
fn solve_working_set(
    h: &[f64],
    q: &[f64],
    rows: &Rows,
    slacks: &Slacks<'_>,
    active: &[usize],
) -> Option<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let n = q.len();
    let m = rows.len();
    let ns = slacks.count;
    // A bound row: one entry and no slack, on an input no other row fixes.
    let mut fixed: Vec<Option<(usize, f64)>> = vec![None; n];
    let mut general = Vec::new();
    for (w, &k) in active.iter().enumerate() {
        if k < m && slacks.of_row[k].is_none() && rows.start[k + 1] - rows.start[k] == 1 {
            let e = rows.start[k];
            let (c, v) = (rows.column[e], rows.value[e]);
            if v != 0.0 && fixed[c].is_none() {
                fixed[c] = Some((w, v));
                continue;
            }
        }
        general.push(w);
    }
    let mut x = vec![0.0; n];
    for c in 0..n {
        if let Some((w, v)) = fixed[c] {
            x[c] = rows.bound[active[w]] / v;
        }
    }
    let free: Vec<usize> = (0..n).filter(|&c| fixed[c].is_none()).collect();
    let mut position = vec![None; n];
    for (a, &c) in free.iter().enumerate() {
        position[c] = Some(a);
    }
    let nf = free.len();
    let size = nf + ns + general.len();
    let mut kkt = DMatrix::<f64>::zeros(size, size);
    let mut rhs = DVector::<f64>::zeros(size);
    for (a, &i) in free.iter().enumerate() {
        let col = &h[i * n..(i + 1) * n];
        for (b, &j) in free.iter().enumerate() {
            kkt[(a, b)] = col[j];
        }
        let fixed_part: f64 = (0..n)
            .filter(|&c| fixed[c].is_some())
            .map(|c| col[c] * x[c])
            .sum();
        rhs[a] = -(q[i] + fixed_part);
    }
    for i in 0..ns {
        rhs[nf + i] = -slacks.penalty;
    }
    for (g, &w) in general.iter().enumerate() {
        let (k, at) = (active[w], nf + ns + g);
        let slack = if k < m {
            rhs[at] = rows.bound[k];
            for e in rows.start[k]..rows.start[k + 1] {
                let (c, v) = (rows.column[e], rows.value[e]);
                match position[c] {
                    Some(a) => {
                        kkt[(at, a)] = v;
                        kkt[(a, at)] = v;
                    }
                    None => rhs[at] -= v * x[c],
                }
            }
            slacks.of_row[k]
        } else {
            Some(k - m)
        };
        if let Some(i) = slack {
            kkt[(at, nf + i)] = -1.0;
            kkt[(nf + i, at)] = -1.0;
        }
    }
    let z = kkt.clone().lu().solve(&rhs)?;
    // A nearly singular system solves inaccurately: stationarity must hold to round-off.
    let residual = (&kkt * &z - &rhs).amax();
    if residual.is_nan() || residual > 1e-9 * (1.0 + rhs.amax()) {
        return None;
    }
    for (a, &c) in free.iter().enumerate() {
        x[c] = z[a];
    }
    let slack_values = z.as_slice()[nf..nf + ns].to_vec();
    let mut multipliers = vec![0.0; active.len()];
    for (g, &w) in general.iter().enumerate() {
        multipliers[w] = z[nf + ns + g];
    }
    // A bound row's multiplier from its input's stationarity:
    // (H x + q)_c + sum_g a_gc l_g + v l = 0.
    let mut gradient: Vec<f64> = (0..n)
        .map(|c| {
            h[c * n..(c + 1) * n]
                .iter()
                .zip(&x)
                .map(|(a, b)| a * b)
                .sum::<f64>()
                + q[c]
        })
        .collect();
    for &w in &general {
        let k = active[w];
        if k < m {
            for e in rows.start[k]..rows.start[k + 1] {
                gradient[rows.column[e]] += rows.value[e] * multipliers[w];
            }
        }
    }
    for c in 0..n {
        if let Some((w, v)) = fixed[c] {
            multipliers[w] = -gradient[c] / v;
        }
    }
    Some((x, slack_values, multipliers))
}
