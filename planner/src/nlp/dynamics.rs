//! The per-interval building block of the NLP: [`SUBSTEPS`] RK4 steps of the taut model over
//! the packed interval variables `w = (x_k, u_k, h)`, and the path rows that the substep
//! states give (the tension at every substep state, the pitch's Bernstein bounds), generic
//! over the dual-number type so that the same code gives values, Jacobians and Hessians.
//!
//! The pitch obeys `ddphi_Q = M / J_Q` with `M` held over the interval, so `phi_Q(t)` is a
//! quadratic that RK4 integrates exactly; on each substep `[t_j, t_j + dt]` it is the
//! quadratic Bezier curve with control points `phi_Q(t_j)`, `phi_Q(t_j) + dphi_Q(t_j) dt / 2`
//! and `phi_Q(t_j + dt)`, and lies between the smallest and the largest of them. Bounding the
//! middle control points and the substep states therefore bounds the pitch everywhere
//! between knots (the knots are variable bounds). The pitch rate is linear in `t`, so its
//! bounds at the knots hold in between.

use num_dual::DualNum;
use quadload_physics::taut::{self, idx};
use quadload_physics::{rk4, Params};

use super::spec::{NU, NX, SUBSTEPS};

/// Local variables of one interval: `x_k`, `u_k`, `h`.
pub(super) const NW: usize = NX + NU + 1;
/// Interval variables (indices into `(x_k, u_k, h)`) on which the steps and the path rows
/// depend nonlinearly: `phi_L, phi_Q, dphi_L, dphi_Q, F1, F2, h`. (Positions enter `Phi`
/// linearly, the velocities `dy_L, dz_L` only through `h dy_L`, `h dz_L`; the path rows
/// depend on the angles and the inputs only.)
pub(super) const NONLINEAR: [usize; 7] = [
    idx::PHI_L,
    idx::PHI_Q,
    idx::DPHI_L,
    idx::DPHI_Q,
    NX,
    NX + 1,
    NW - 1,
];
pub(super) const NR: usize = NONLINEAR.len();
/// Tension rows per interval: at the substep states `t_k + j h / SUBSTEPS`, `j = 0..=SUBSTEPS`.
pub(super) const N_TENSION: usize = SUBSTEPS + 1;
/// The tension rows bound `T >= TENSION_MARGIN * T_min` at the substep states, so that the
/// tension between them (which the rows do not see) stays above `T_min`: on the shipped
/// scenarios it dips below its substep values by less than 0.4% of `T_min` (triangles: 0.39%).
pub const TENSION_MARGIN: f64 = 1.01;
/// Pitch rows per interval: the middle Bezier control point of every substep and the
/// interior substep states.
pub(super) const N_PITCH: usize = 2 * SUBSTEPS - 1;
/// Path rows per interval (tension first, then pitch).
pub(super) const N_PATH: usize = N_TENSION + N_PITCH;

/// `Phi(w)` with `w = (x, u, h)` packed as one vector, and the path rows: tension at every
/// substep state (`[0, N_TENSION)`), then the pitch rows.
pub(super) fn interval_packed<D: DualNum<Primitive = f64> + Copy>(
    params: &Params,
    w: &[D; NW],
) -> ([D; NX], [D; N_PATH]) {
    let mut x: [D; NX] = std::array::from_fn(|i| w[i]);
    let u = [w[NX], w[NX + 1]];
    let dt = w[NW - 1] * (1.0 / SUBSTEPS as f64);
    let mut path = [D::from(0.0); N_PATH];
    path[0] = taut::tension_generic(params, &x, &u);
    for j in 0..SUBSTEPS {
        // Middle Bezier control point of the pitch on this substep.
        path[N_TENSION + 2 * j] = x[idx::PHI_Q] + x[idx::DPHI_Q] * dt * 0.5;
        x = rk4::step_generic(params, &x, &u, dt);
        path[1 + j] = taut::tension_generic(params, &x, &u);
        if j + 1 < SUBSTEPS {
            path[N_TENSION + 2 * j + 1] = x[idx::PHI_Q];
        }
    }
    (x, path)
}
