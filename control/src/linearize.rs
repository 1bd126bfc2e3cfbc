//! Exact discretization of the linearized dynamics about a reference point.

use nalgebra::SMatrix;
use quadload_physics::taut::{self, InputJacobian, StateJacobian};
use quadload_physics::{Input, Params, State};

/// `(A_d, B_d)` with `A_d = exp(A dt)`, `B_d = int_0^dt exp(A s) ds B`, from the exact
/// Jacobians at `(x, u)`: the exponential of the augmented matrix `[[A, B], [0, 0]] dt`.
pub fn discretize(p: &Params, x: &State, u: &Input, dt: f64) -> (StateJacobian, InputJacobian) {
    let (a, b) = taut::jacobians(p, x, u);
    let mut m = SMatrix::<f64, 10, 10>::zeros();
    m.fixed_view_mut::<8, 8>(0, 0).copy_from(&(a * dt));
    m.fixed_view_mut::<8, 2>(0, 8).copy_from(&(b * dt));
    let e = m.exp();
    (
        e.fixed_view::<8, 8>(0, 0).into_owned(),
        e.fixed_view::<8, 2>(0, 8).into_owned(),
    )
}

/// `int_0^dt exp(A s) ds G` with `G` the load-force Jacobian at `(x, u)`
/// (`taut::load_force_jacobian`): the effect over `dt` of a constant force on the load.
pub fn discretize_load_force(p: &Params, x: &State, u: &Input, dt: f64) -> InputJacobian {
    let (a, _) = taut::jacobians(p, x, u);
    let g = taut::load_force_jacobian(p, x);
    let mut m = SMatrix::<f64, 10, 10>::zeros();
    m.fixed_view_mut::<8, 8>(0, 0).copy_from(&(a * dt));
    m.fixed_view_mut::<8, 2>(0, 8).copy_from(&(g * dt));
    m.exp().fixed_view::<8, 2>(0, 8).into_owned()
}
