//! The dynamics rows' building block: one RK4 step of the taut model over the packed
//! interval variables `w = (x_k, u_k, h)`, generic over the dual-number type so that the same
//! code gives values, Jacobians and Hessians; and where the tension is bounded.

use num_dual::DualNum;
use quadload_physics::taut::idx;
use quadload_physics::{rk4, Params};

use super::spec::{NU, NX};

/// Local variables of one interval: `x_k`, `u_k`, `h`.
pub(super) const NW: usize = NX + NU + 1;
/// Interval variables (indices into `(x_k, u_k, h)`) on which the RK4 step depends
/// nonlinearly: `phi_L, phi_Q, dphi_L, dphi_Q, F1, F2, h`.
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
/// Where in each interval the tension is bounded: the start, the mean of the two knot states
/// (the tension can dip between knots), and the end; as weights of `(x_k, x_{k+1})`.
pub const TENSION_POINTS: [(f64, f64); 3] = [(1.0, 0.0), (0.5, 0.5), (0.0, 1.0)];

/// `Phi(w)` with `w = (x, u, h)` packed as one vector.
pub(super) fn rk4_packed<D: DualNum<Primitive = f64> + Copy>(
    params: &Params,
    w: &[D; NW],
) -> [D; NX] {
    let x: [D; NX] = std::array::from_fn(|i| w[i]);
    let u = [w[NX], w[NX + 1]];
    rk4::step_generic(params, &x, &u, w[NW - 1])
}
