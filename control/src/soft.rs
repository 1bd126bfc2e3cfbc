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

/// Working-set updates before the caller falls back to Clarabel.
pub const MAX_UPDATES: usize = 12;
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
/// `free_slacks` (slacks not held at zero); `None` when no working set of
/// [`MAX_UPDATES`] met the KKT conditions or a KKT system was singular.
pub fn solve(
    h: &[f64],
    q: &[f64],
    rows: &Rows,
    slacks: &Slacks<'_>,
    rows_guess: &[usize],
    free_slacks: &[bool],
) -> Option<SoftSolution> {
    let n = q.len();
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
    for update in 0..MAX_UPDATES {
        out.updates = update as u32 + 1;
        let active: Vec<usize> = (0..m + ns).filter(|&k| working[k]).collect();
        let size = n + ns + active.len();
        let mut kkt = DMatrix::<f64>::zeros(size, size);
        let mut rhs = DVector::<f64>::zeros(size);
        for col in 0..n {
            for row in 0..n {
                kkt[(row, col)] = h[col * n + row];
            }
            rhs[col] = -q[col];
        }
        for i in 0..ns {
            rhs[n + i] = -slacks.penalty;
        }
        for (w, &k) in active.iter().enumerate() {
            let at = n + ns + w;
            if k < m {
                for e in rows.start[k]..rows.start[k + 1] {
                    let c = rows.column[e];
                    kkt[(at, c)] = rows.value[e];
                    kkt[(c, at)] = rows.value[e];
                }
                if let Some(i) = slacks.of_row[k] {
                    kkt[(at, n + i)] = -1.0;
                    kkt[(n + i, at)] = -1.0;
                }
                rhs[at] = rows.bound[k];
            } else {
                let i = k - m;
                kkt[(at, n + i)] = -1.0;
                kkt[(n + i, at)] = -1.0;
            }
        }
        let z = kkt.clone().lu().solve(&rhs)?;
        // A nearly singular system solves inaccurately: stationarity must hold to round-off.
        let residual = (&kkt * &z - &rhs).amax();
        if !(residual <= 1e-9 * (1.0 + rhs.amax())) {
            return None;
        }
        out.x = z.as_slice()[..n].to_vec();
        out.s = z.as_slice()[n..n + ns].to_vec();
        let multipliers = &z.as_slice()[n + ns..];
        // One change per update (the most negative multiplier leaves, else the most
        // violated row enters): several at once can leave the system without a solution.
        let mut changed = false;
        let leaving = (0..active.len())
            .filter(|&w| multipliers[w] < -MULTIPLIER)
            .min_by(|&a, &b| multipliers[a].total_cmp(&multipliers[b]));
        if let Some(w) = leaving {
            working[active[w]] = false;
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
