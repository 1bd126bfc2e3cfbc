//! Exact discretization of the linearized dynamics about a reference point, for any vehicle.

use nalgebra::{DMatrix, SMatrix, SVector};
use quadload_physics::taut::{self, InputJacobian, StateJacobian};
use quadload_physics::{Input, Params, State, Vehicle};

/// `(A_d, B_d)` with `A_d = exp(A dt)`, `B_d = int_0^dt exp(A s) ds B`, for continuous-time
/// `(A, B)`: the exponential of the augmented matrix `[[A, B], [0, 0]] dt` (dynamic in size:
/// `NX + NU` is no const expression on stable Rust; this runs once per sample at set-up);
/// NaN matrices when that matrix is out of range ([`MAX_EXPONENT_NORM`]).
pub fn discretize_linear<const NX: usize, const NU: usize>(
    a: &SMatrix<f64, NX, NX>,
    b: &SMatrix<f64, NX, NU>,
    dt: f64,
) -> (SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>) {
    let mut m = DMatrix::<f64>::zeros(NX + NU, NX + NU);
    m.view_mut((0, 0), (NX, NX)).copy_from(&(a * dt));
    m.view_mut((0, NX), (NX, NU)).copy_from(&(b * dt));
    let e = if m.norm() <= MAX_EXPONENT_NORM {
        m.exp()
    } else {
        DMatrix::from_element(NX + NU, NX + NU, f64::NAN)
    };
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

/// The largest norm of the matrix a discretization exponentiates (`[[A, B], [0, 0]] dt`):
/// the exponential's squarings grow with its logarithm (and never end for an infinite one),
/// and beyond this its entries overflow anyway. A sane model and sample period give about 1.
pub const MAX_EXPONENT_NORM: f64 = 1e6;

/// `(A_d, B_d)` with `A_d = exp(A dt)`, `B_d = int_0^dt exp(A s) ds B`, from the exact
/// Jacobians at `(x, u)`: the exponential of the augmented matrix `[[A, B], [0, 0]] dt`;
/// NaN matrices when that matrix is out of range ([`MAX_EXPONENT_NORM`]).
pub fn discretize(p: &Params, x: &State, u: &Input, dt: f64) -> (StateJacobian, InputJacobian) {
    discretize_vehicle(p, x, u, dt)
}

/// [`discretize`] and, from the same exponential, `int_0^dt exp(A s) ds G` with `G` the
/// load-force Jacobian at `(x, u)` (`taut::load_force_jacobian`): the effect over `dt` of a
/// constant force on the load. One Jacobian evaluation and one exponential of
/// `[[A, B, G], [0, 0, 0]] dt` serve both (the schedule needs both at every sample); NaN
/// when out of range, as [`discretize`].
pub fn discretize_with_load_force(
    p: &Params,
    x: &State,
    u: &Input,
    dt: f64,
) -> (StateJacobian, InputJacobian, InputJacobian) {
    let (a, b) = taut::jacobians(p, x, u);
    let g = taut::load_force_jacobian(p, x);
    let inputs =
        SMatrix::<f64, 8, 4>::from_fn(|i, j| if j < 2 { b[(i, j)] } else { g[(i, j - 2)] });
    let (a_d, inputs_d) = discretize_linear(&a, &inputs, dt);
    (
        a_d,
        inputs_d.fixed_columns::<2>(0).into_owned(),
        inputs_d.fixed_columns::<2>(2).into_owned(),
    )
}
