//! The plain planar quadrotor ([`QuadrotorParams`], 6 states) in the planner: one body (a
//! box or a point) centred at `(y, z)` and turned by `phi`.

use nalgebra::SVector;
use quadload_physics::bodies::BodyKind;
use quadload_physics::integrator::{Dopri5, Settings, Stop};
use quadload_physics::quadrotor::{idx, QuadrotorParams};
use quadload_physics::vehicle::Vehicle;

use super::{LocalPose, PlannedVehicle, Plant};
use crate::geometry::BoxBody;

const NX: usize = 6;

impl PlannedVehicle<6, 2, 5> for QuadrotorParams {
    const KIND: &'static str = "quadrotor";
    // The accelerations depend on phi and the inputs only.
    const NONLINEAR: [usize; 5] = [idx::PHI, idx::DPHI, NX, NX + 1, NX + 2];
    const POSITION: [usize; 2] = [idx::Y, idx::Z];
    const VELOCITY: [usize; 2] = [idx::DY, idx::DZ];
    const PITCH_RATE: usize = idx::DPHI;
    const SWING: Option<(usize, usize)> = None;
    const CONFIGURATION: &'static [usize] = &[idx::Y, idx::Z, idx::PHI];

    fn local_pose(&self, _kind: BodyKind, s: &[f64; 4]) -> LocalPose {
        LocalPose {
            centre: [s[0], s[1]],
            d_centre: [[1.0, 0.0], [0.0, 1.0], [0.0, 0.0], [0.0, 0.0]],
            dd_centre: [[[0.0; 2]; 4]; 4],
            angle: 2,
        }
    }

    fn body_pose(&self, _kind: BodyKind, x: &SVector<f64, 6>) -> ([f64; 2], f64) {
        ([x[idx::Y], x[idx::Z]], x[idx::PHI])
    }

    fn search_disc(&self, q: [f64; 3], bodies: &[(BodyKind, BoxBody)]) -> ([f64; 2], f64) {
        let radius = bodies
            .iter()
            .map(|(_, b)| b.half_diagonal())
            .fold(0.0, f64::max);
        ([q[0], q[1]], radius)
    }

    fn route_points(&self, q: [f64; 3]) -> Vec<(char, [f64; 2])> {
        vec![('Q', [q[0], q[1]])]
    }

    fn plant(&self, x0: SVector<f64, 6>, t0: f64, settings: Settings) -> Box<dyn Plant<6, 2> + '_> {
        Box::new(QuadrotorPlant {
            vehicle: self,
            solver: Dopri5::new(settings),
            x: x0,
            t: t0,
        })
    }
}

/// Dormand-Prince over [`Vehicle::derivative`].
struct QuadrotorPlant<'a> {
    vehicle: &'a QuadrotorParams,
    solver: Dopri5<6>,
    x: SVector<f64, 6>,
    t: f64,
}

impl Plant<6, 2> for QuadrotorPlant<'_> {
    fn advance(&mut self, u: &SVector<f64, 2>, dt: f64) -> Result<(), String> {
        let vehicle = self.vehicle;
        let stop = self
            .solver
            .integrate(
                |_, x| vehicle.derivative_f64(x, u),
                self.t,
                self.x,
                self.t + dt,
                None,
            )
            .map_err(|e| e.to_string())?;
        match stop {
            Stop::Reached(x) | Stop::Event { y: x, .. } => self.x = x,
        }
        self.t += dt;
        Ok(())
    }
    fn state(&self) -> SVector<f64, 6> {
        self.x
    }
    fn is_slack(&self) -> bool {
        false
    }
    fn tension(&self, _u: &SVector<f64, 2>) -> f64 {
        f64::INFINITY
    }
}
