//! References for any vehicle without a planner: the nonlinear model flown by a hover-LQR
//! pilot chasing a smooth path, knot by knot. Tests and the quadrotor tracker FMUs' packaged
//! reference use them (the planner plans the load vehicle).
//!
//! What must hold: the table is exactly consistent with the model as `Reference::at` reads
//! it (each knot is `RK4_SUBSTEPS` RK4 steps of the held input from the one before), and it
//! ends at rest (after the path, three seconds of holding).

use quadload_physics::rk4::vehicle_step;
use quadload_physics::Vehicle;
use quadload_reference::{Reference, RK4_SUBSTEPS};

use crate::linearize::discretize_vehicle;
use crate::lqr::{dare, diag, gain, RiccatiError};

/// Knot spacing of the pilot's references (s).
pub const KNOT_STEP: f64 = 0.05;

/// `(1 - cos)`-shaped blend from 0 to 1 over `[0, 1]`, flat outside: smooth in velocity.
fn blend(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    0.5 * (1.0 - (std::f64::consts::PI * s).cos())
}

/// A reference of `vehicle` whose tracked point moves from `from` to `to` in `seconds`
/// (then holds for three seconds, coming to rest): knots every [`KNOT_STEP`] of the
/// nonlinear model flown by a hover-LQR pilot (state weights `q`, unit input weights)
/// chasing the blended path, each knot's input held over the interval and integrated as
/// `Reference::at` does, so the table is exactly consistent with the model; the inputs are
/// the pilot's commands, smooth in time. An error if the hover has no Riccati solution.
pub fn pilot_reference<V: Vehicle<NX, 2>, const NX: usize>(
    vehicle: &V,
    from: [f64; 2],
    to: [f64; 2],
    seconds: f64,
    q: [f64; NX],
) -> Result<Reference<NX, 2>, RiccatiError> {
    let u0 = vehicle.hover_input();
    let hover = vehicle.hover_state(to[0], to[1]);
    let (a, b) = discretize_vehicle(vehicle, &hover, &u0, KNOT_STEP);
    let r = diag(&[1.0, 1.0]);
    let p = dare(&a, &b, &diag(&q), &r)?;
    let k = gain(&a, &b, &p, &r)?;
    let knots = ((seconds + 3.0) / KNOT_STEP).round() as usize;
    let mut x = vehicle.hover_state(from[0], from[1]);
    let (mut states, mut inputs) = (vec![x], Vec::new());
    for i in 0..knots {
        let s = blend(i as f64 * KNOT_STEP / seconds);
        let target = vehicle.hover_state(
            from[0] + s * (to[0] - from[0]),
            from[1] + s * (to[1] - from[1]),
        );
        let u = u0 - k * (x - target);
        let h = KNOT_STEP / RK4_SUBSTEPS as f64;
        for _ in 0..RK4_SUBSTEPS {
            x = vehicle_step(vehicle, &x, &u, h);
        }
        states.push(x);
        inputs.push(u);
    }
    Ok(Reference::from_uniform_knots(KNOT_STEP, &states, &inputs))
}
