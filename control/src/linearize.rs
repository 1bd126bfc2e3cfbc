//! Exact discretization of the linearized dynamics about a reference point, for any vehicle.
//!
//! What must hold: `(A_d, B_d)` and the force effect come from one exponential of the
//! continuous-time Jacobians (`Vehicle::jacobians`), so that the tracked-force columns are
//! consistent with the model's to rounding.

use nalgebra::{DMatrix, SMatrix, SVector};
use quadload_physics::taut::{InputJacobian, StateJacobian};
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
    let e = augmented_exponential(a, &[b.as_slice()], dt);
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

/// [`discretize_vehicle`] and, from the same exponential, `int_0^dt exp(A s) ds G` with `G`
/// the Jacobian of a force on the tracked point at `x` ([`Vehicle::tracked_force_jacobian`]):
/// the effect over `dt` of a constant force there. One Jacobian evaluation and one
/// exponential of `[[A, B, G], [0, 0, 0]] dt` serve both (the schedule needs both at every
/// sample); NaN when out of range, as [`discretize_linear`].
pub fn discretize_with_tracked_force<V: Vehicle<NX, NU>, const NX: usize, const NU: usize>(
    vehicle: &V,
    x: &SVector<f64, NX>,
    u: &SVector<f64, NU>,
    dt: f64,
) -> (
    SMatrix<f64, NX, NX>,
    SMatrix<f64, NX, NU>,
    SMatrix<f64, NX, 2>,
) {
    let (a, b) = vehicle.jacobians(x, u);
    let g = vehicle.tracked_force_jacobian(x);
    let e = augmented_exponential(&a, &[b.as_slice(), g.as_slice()], dt);
    (
        SMatrix::<f64, NX, NX>::from_fn(|i, j| e[(i, j)]),
        SMatrix::<f64, NX, NU>::from_fn(|i, j| e[(i, NX + j)]),
        SMatrix::<f64, NX, 2>::from_fn(|i, j| e[(i, NX + NU + j)]),
    )
}

/// `exp([[A, B_1, B_2, ..], [0, 0, ..]] dt)` with the `B_k` given column-major (`NX` rows
/// each), or a NaN matrix when the exponentiated matrix is out of range
/// ([`MAX_EXPONENT_NORM`]). Its size is dynamic: `NX` plus the input columns is no const
/// expression on stable Rust (this runs once per sample at set-up).
fn augmented_exponential<const NX: usize>(
    a: &SMatrix<f64, NX, NX>,
    inputs: &[&[f64]],
    dt: f64,
) -> DMatrix<f64> {
    let columns: usize = inputs.iter().map(|b| b.len() / NX).sum();
    let n = NX + columns;
    let mut m = DMatrix::<f64>::zeros(n, n);
    m.view_mut((0, 0), (NX, NX)).copy_from(&(a * dt));
    let mut column = NX;
    for b in inputs {
        for (k, v) in b.iter().enumerate() {
            m[(k % NX, column + k / NX)] = v * dt;
        }
        column += b.len() / NX;
    }
    if m.norm() <= MAX_EXPONENT_NORM {
        m.exp()
    } else {
        DMatrix::from_element(n, n, f64::NAN)
    }
}
