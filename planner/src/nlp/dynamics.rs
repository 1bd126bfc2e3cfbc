//! The per-interval building block of the NLP: [`SUBSTEPS`] RK4 steps of the vehicle over
//! the interval variables `(x_k, u_k, h)`, and the path rows that the substep states give
//! (the cable tension at every substep state, for a vehicle with a cable; the pitch's
//! Bernstein bounds), generic over the dual-number type so that the same code gives values,
//! Jacobians and Hessians.
//!
//! The pitch obeys `ddphi = M / J` with `M` held over the interval, so the pitch is a
//! quadratic in time that RK4 integrates exactly; on each substep `[t_j, t_j + dt]` it is
//! the quadratic Bezier curve with control points `phi(t_j)`, `phi(t_j) + dphi(t_j) dt / 2`
//! and `phi(t_j + dt)`, and lies between the smallest and the largest of them. Bounding the
//! middle control points and the substep states therefore bounds the pitch everywhere
//! between knots (the knots are variable bounds). The pitch rate is linear in `t`, so its
//! bounds at the knots hold in between. (Both vehicles' pitch obeys this: the moment
//! `l_Q (F2 - F1)` about the quadrotor's centre, whatever hangs below it.)

use num_dual::DualNum;
use quadload_physics::rk4;

use super::spec::SUBSTEPS;
use crate::vehicle::PlannedVehicle;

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

/// The interval variables with the [`PlannedVehicle::NONLINEAR`] ones taken from `v` (in
/// that order) and the others constant.
pub(super) fn with_nonlinear<V, D, const NX: usize, const NU: usize, const NR: usize>(
    x: &[f64; NX],
    u: &[f64; NU],
    h: f64,
    v: &[D; NR],
) -> ([D; NX], [D; NU], D)
where
    V: PlannedVehicle<NX, NU, NR>,
    D: DualNum<Primitive = f64> + Copy,
{
    let mut xd: [D; NX] = std::array::from_fn(|i| D::from(x[i]));
    let mut ud: [D; NU] = std::array::from_fn(|i| D::from(u[i]));
    let mut hd = D::from(h);
    for (r, &i) in V::NONLINEAR.iter().enumerate() {
        if i < NX {
            xd[i] = v[r];
        } else if i < NX + NU {
            ud[i - NX] = v[r];
        } else {
            hd = v[r];
        }
    }
    (xd, ud, hd)
}

/// `Phi(x, u, h)` and the path rows: the tension at every substep state (`[0, N_TENSION)`,
/// zero without a cable), then the pitch rows.
pub(super) fn interval<V, D, const NX: usize, const NU: usize, const NR: usize>(
    vehicle: &V,
    (x, u, h): ([D; NX], [D; NU], D),
) -> ([D; NX], [D; N_PATH])
where
    V: PlannedVehicle<NX, NU, NR>,
    D: DualNum<Primitive = f64> + Copy,
{
    let mut x = x;
    let dt = h * (1.0 / SUBSTEPS as f64);
    let mut path = [D::from(0.0); N_PATH];
    let tension = |x: &[D; NX]| vehicle.cable_tension(x, &u).unwrap_or(D::from(0.0));
    path[0] = tension(&x);
    for j in 0..SUBSTEPS {
        // Middle Bezier control point of the pitch on this substep.
        path[N_TENSION + 2 * j] = x[V::PITCH] + x[V::PITCH_RATE] * dt * 0.5;
        x = rk4::vehicle_step_generic(vehicle, &x, &u, dt);
        path[1 + j] = tension(&x);
        if j + 1 < SUBSTEPS {
            path[N_TENSION + 2 * j + 1] = x[V::PITCH];
        }
    }
    (x, path)
}
