//! The classic fourth-order Runge-Kutta step of the taut model with the input held: the
//! planner's discretization (its NLP constrains `x_{k+1} = Phi(x_k, u_k, h)`), hence also the
//! controllers' reference between knots and the tests' second integrator.
//!
//! Written once, generic over the number type, so that the planner's automatic
//! differentiation (dual numbers) and the `f64` callers evaluate the same arithmetic: a
//! reference interpolated by the controllers lands on the planner's next knot to the last bit
//! the planner's own step gives.

use nalgebra::SVector;
use num_dual::DualNum;

use crate::taut::{self, Input, State};
use crate::vehicle::Vehicle;
use crate::Params;

/// One RK4 step of length `h` from `x` of `dx/dt = f(x)`, over any number type.
pub fn step_of<D: DualNum<Primitive = f64> + Copy, const N: usize>(
    f: impl Fn(&[D; N]) -> [D; N],
    x: &[D; N],
    h: D,
) -> [D; N] {
    let add = |x: &[D; N], k: &[D; N], c: D| -> [D; N] { std::array::from_fn(|i| x[i] + k[i] * c) };
    let half = h * 0.5;
    let k1 = f(x);
    let k2 = f(&add(x, &k1, half));
    let k3 = f(&add(x, &k2, half));
    let k4 = f(&add(x, &k3, h));
    let sixth = h / 6.0;
    std::array::from_fn(|i| x[i] + (k1[i] + (k2[i] + k3[i]) * 2.0 + k4[i]) * sixth)
}

/// One RK4 step of length `h` from `x` with `u` held, over any number type.
pub fn step_generic<D: DualNum<Primitive = f64> + Copy>(
    p: &Params,
    x: &[D; 8],
    u: &[D; 2],
    h: D,
) -> [D; 8] {
    step_of(|x: &[D; 8]| taut::derivative_generic(p, x, u), x, h)
}

/// One RK4 step of length `h` of any vehicle from `x` with `u` held, over any number type.
pub fn vehicle_step_generic<V, D, const NX: usize, const NU: usize>(
    vehicle: &V,
    x: &[D; NX],
    u: &[D; NU],
    h: D,
) -> [D; NX]
where
    V: Vehicle<NX, NU>,
    D: DualNum<Primitive = f64> + Copy,
{
    step_of(|x: &[D; NX]| vehicle.derivative(x, u), x, h)
}

/// One RK4 step of length `h` of any vehicle from `x` with `u` held.
pub fn vehicle_step<V: Vehicle<NX, NU>, const NX: usize, const NU: usize>(
    vehicle: &V,
    x: &SVector<f64, NX>,
    u: &SVector<f64, NU>,
    h: f64,
) -> SVector<f64, NX> {
    SVector::from(vehicle_step_generic(vehicle, &(*x).into(), &(*u).into(), h))
}

/// One RK4 step of length `h` from `x` with `u` held.
#[inline]
pub fn step(p: &Params, x: &State, u: &Input, h: f64) -> State {
    State::from(step_generic(p, &(*x).into(), &(*u).into(), h))
}

/// `steps` equal RK4 steps covering `h`.
pub fn integrate(p: &Params, x: &State, u: &Input, h: f64, steps: usize) -> State {
    let dt = h / steps.max(1) as f64;
    (0..steps.max(1)).fold(*x, |x, _| step(p, &x, u, dt))
}
