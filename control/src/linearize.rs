//! Exact discretization of the linearized dynamics about a reference point, for any vehicle.

use nalgebra::{DMatrix, SMatrix, SVector};
use quadload_physics::taut::{self, InputJacobian, StateJacobian};
use quadload_physics::{Input, Params, State, Vehicle};

/// `(A_d, B_d)` with `A_d = exp(A dt)`, `B_d = int_0^dt exp(A s) ds B`, for continuous-time
/// `(A, B)`: the exponential of the augmented matrix `[[A, B], [0, 0]] dt` (dynamic in size:
/// `NX + NU` is no const expression on stable Rust; this runs once per sample at set-up).
pub fn discretize_linear<const NX: usize, const NU: usize>(
    a: &SMatrix<f64, NX, NX>,
    b: &SMatrix<f64, NX, NU>,
    dt: f64,
) -> (SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>) {
    let mut m = DMatrix::<f64>::zeros(NX + NU, NX + NU);
    m.view_mut((0, 0), (NX, NX)).copy_from(&(a * dt));
    m.view_mut((0, NX), (NX, NU)).copy_from(&(b * dt));
    let e = m.exp();
    (
        SMatrix::<f64, NX, NX>::from_fn(|i, j| e[(i, j)]),
        SMatrix::<f64, NX, NU>::from_fn(|i, j| e[(i, NX + j)]),
    )
}

/// The exact discretization of any vehicle's linearization at `(x, u)` (its exact
/// Jacobians, [`Vehicle::jacobians`]).
pub fn discretize_vehicle<V: Vehicle<NX, NU>, const NX: usize, const NU: usize>(
    vehicle: &V,
    x: &SVector<f64, NX>,
    u: &SVector<f64, NU>,
    dt: f64,
) -> (SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>) {
    let (a, b) = vehicle.jacobians(x, u);
    discretize_linear(&a, &b, dt)
}

/// `(A_d, B_d)` with `A_d = exp(A dt)`, `B_d = int_0^dt exp(A s) ds B`, from the exact
/// Jacobians at `(x, u)`: the exponential of the augmented matrix `[[A, B], [0, 0]] dt`.
pub fn discretize(p: &Params, x: &State, u: &Input, dt: f64) -> (StateJacobian, InputJacobian) {
    discretize_vehicle(p, x, u, dt)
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
