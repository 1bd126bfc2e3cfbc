//! The quadrotor with a cable-suspended load ([`Params`], 8 states) in the planner.

use quadload_physics::bodies::BodyKind;
use quadload_physics::integrator::Settings;
use quadload_physics::taut::idx;
use quadload_physics::{HybridPlant, Input, Link, Params, State};

use super::{LocalPose, PlannedVehicle, Plant};
use crate::geometry::{BoxBody, Point};

const NX: usize = 8;

impl PlannedVehicle<8, 2, 7> for Params {
    const KIND: &'static str = "load";
    // Positions enter Phi linearly, the velocities dy_L, dz_L only through h dy_L, h dz_L;
    // the path rows depend on the angles and the inputs only.
    const NONLINEAR: [usize; 7] = [
        idx::PHI_L,
        idx::PHI_Q,
        idx::DPHI_L,
        idx::DPHI_Q,
        NX,
        NX + 1,
        NX + 2,
    ];
    const POSITION: [usize; 2] = [idx::Y_L, idx::Z_L];
    const VELOCITY: [usize; 2] = [idx::DY_L, idx::DZ_L];
    const PITCH_RATE: usize = idx::DPHI_Q;
    const SWING: Option<(usize, usize)> = Some((idx::PHI_L, idx::DPHI_L));
    const CONFIGURATION: &'static [usize] = &[idx::Y_L, idx::Z_L, idx::PHI_L, idx::PHI_Q];

    /// Centre `(y_L - a sin phi_L, z_L + a cos phi_L)` with `a` the body's place along the
    /// link ([`BodyKind::placement`]), turned by `phi_Q` (quadrotor) or `phi_L`.
    fn local_pose(&self, kind: BodyKind, s: &[f64; 4]) -> LocalPose {
        let (along, turns_with_quad) = kind.placement();
        let a = along * self.l;
        let (sl, cl) = s[2].sin_cos();
        let mut dd_centre = [[[0.0; 2]; 4]; 4];
        dd_centre[2][2] = [a * sl, -a * cl];
        LocalPose {
            centre: [s[0] - a * sl, s[1] + a * cl],
            d_centre: [[1.0, 0.0], [0.0, 1.0], [-a * cl, -a * sl], [0.0, 0.0]],
            dd_centre,
            angle: if turns_with_quad { 3 } else { 2 },
        }
    }

    fn body_pose(&self, kind: BodyKind, x: &State) -> ([f64; 2], f64) {
        quadload_physics::taut::body_pose(kind, self, x)
    }

    fn t_min(&self, t_min: f64) -> Option<f64> {
        (self.link == Link::Cable).then_some(t_min)
    }

    fn swing_arm(&self) -> f64 {
        self.l
    }

    /// Both boxes and the link between them.
    fn search_disc(&self, q: [f64; 3], bodies: &[(BodyKind, BoxBody)]) -> ([f64; 2], f64) {
        let l = self.l;
        let centre = [q[0] - 0.5 * l * q[2].sin(), q[1] + 0.5 * l * q[2].cos()];
        let half = |kind| {
            bodies
                .iter()
                .find(|(k, _)| *k == kind)
                .map_or(0.0, |(_, b)| b.half_diagonal())
        };
        let radius = 0.5 * l + half(BodyKind::Quadrotor).max(half(BodyKind::Load));
        (centre, radius)
    }

    /// The load (`L`) and the quadrotor (`Q`).
    fn route_points(&self, q: [f64; 3]) -> Vec<(char, [f64; 2])> {
        let l = self.l;
        vec![
            ('L', [q[0], q[1]]),
            ('Q', [q[0] - l * q[2].sin(), q[1] + l * q[2].cos()]),
        ]
    }

    fn link_segment(&self, x: &State) -> Option<(Point, Point)> {
        let quad = quadload_physics::taut::quad_position(self, x);
        Some(([x[idx::Y_L], x[idx::Z_L]], [quad[0], quad[1]]))
    }

    /// The hybrid plant (taut and slack), so that a cable going slack is seen.
    fn plant(&self, x0: State, t0: f64, settings: Settings) -> Box<dyn Plant<8, 2> + '_> {
        Box::new(LoadPlant {
            plant: HybridPlant::new(*self, x0, t0, settings),
            cable: self.link == Link::Cable,
        })
    }
}

struct LoadPlant {
    plant: HybridPlant,
    cable: bool,
}

impl Plant<8, 2> for LoadPlant {
    fn advance(&mut self, u: &Input, dt: f64) -> Result<(), String> {
        self.plant.advance(u, dt).map_err(|e| e.to_string())
    }
    fn state(&self) -> State {
        self.plant.state()
    }
    /// A rod cannot go slack.
    fn is_slack(&self) -> bool {
        self.cable && self.plant.is_slack()
    }
    fn tension(&self, u: &Input) -> f64 {
        self.plant.tension(u)
    }
}
