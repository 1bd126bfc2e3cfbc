//! Exact discretization of the linearized dynamics about a reference point.

use nalgebra::SMatrix;
use quadload_physics::taut::{self, InputJacobian, StateJacobian};
use quadload_physics::{Input, Params, State};

/// The largest norm of the matrix a discretization exponentiates (`[[A, B], [0, 0]] dt`):
/// the exponential's squarings grow with its logarithm (and never end for an infinite one),
/// and beyond this its entries overflow anyway. A sane model and sample period give about 1.
pub const MAX_EXPONENT_NORM: f64 = 1e6;

/// `exp(m)`, or NaN in every entry when `m`'s norm is not at most [`MAX_EXPONENT_NORM`]
/// (NaN entries included): the caller's finiteness check then refuses the linearization,
/// where nalgebra's `exp` would square an infinite norm's matrix without end.
fn exp_in_range(m: &SMatrix<f64, 10, 10>) -> SMatrix<f64, 10, 10> {
    if m.norm() <= MAX_EXPONENT_NORM {
        m.exp()
    } else {
        SMatrix::from_element(f64::NAN)
    }
}

/// `(A_d, B_d)` with `A_d = exp(A dt)`, `B_d = int_0^dt exp(A s) ds B`, from the exact
/// Jacobians at `(x, u)`: the exponential of the augmented matrix `[[A, B], [0, 0]] dt`;
/// NaN matrices when that matrix is out of range ([`MAX_EXPONENT_NORM`]).
pub fn discretize(p: &Params, x: &State, u: &Input, dt: f64) -> (StateJacobian, InputJacobian) {
    let (a, b) = taut::jacobians(p, x, u);
    let mut m = SMatrix::<f64, 10, 10>::zeros();
    m.fixed_view_mut::<8, 8>(0, 0).copy_from(&(a * dt));
    m.fixed_view_mut::<8, 2>(0, 8).copy_from(&(b * dt));
    let e = exp_in_range(&m);
    (
        e.fixed_view::<8, 8>(0, 0).into_owned(),
        e.fixed_view::<8, 2>(0, 8).into_owned(),
    )
}

/// `int_0^dt exp(A s) ds G` with `G` the load-force Jacobian at `(x, u)`
/// (`taut::load_force_jacobian`): the effect over `dt` of a constant force on the load; NaN
/// when out of range, as [`discretize`].
pub fn discretize_load_force(p: &Params, x: &State, u: &Input, dt: f64) -> InputJacobian {
    let (a, _) = taut::jacobians(p, x, u);
    let g = taut::load_force_jacobian(p, x);
    let mut m = SMatrix::<f64, 10, 10>::zeros();
    m.fixed_view_mut::<8, 8>(0, 0).copy_from(&(a * dt));
    m.fixed_view_mut::<8, 2>(0, 8).copy_from(&(g * dt));
    exp_in_range(&m).fixed_view::<8, 2>(0, 8).into_owned()
}
