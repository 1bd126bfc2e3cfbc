//! The plain planar quadrotor, without a load: the paper's first vehicle.
//!
//! State `x = [y, z, phi, dy, dz, dphi]` (the centre of mass and the pitch angle), input
//! `u = [F1, F2]`; with `F = F1 + F2` along the body's `(-sin phi, cos phi)` and the moment
//! `M = l_Q (F2 - F1)`:
//!
//! `m ddy = -F sin phi`, `m ddz = F cos phi - m g`, `J ddphi = M`.
//!
//! The same conventions as the load vehicle's quadrotor (`crate::taut`): thrust direction,
//! arm, and the sign of the moment.

use nalgebra::{SMatrix, SVector};
use num_dual::DualNum;

use crate::bodies::BodyKind;
use crate::params::{ParamError, Params};
use crate::vehicle::{NamedParameters, Parameter, Vehicle};

/// The plain quadrotor's 6 states.
pub type QuadrotorState = SVector<f64, 6>;

/// Indices into [`QuadrotorState`].
pub mod idx {
    pub const Y: usize = 0;
    pub const Z: usize = 1;
    pub const PHI: usize = 2;
    pub const DY: usize = 3;
    pub const DZ: usize = 4;
    pub const DPHI: usize = 5;
}

/// Parameters of the plain quadrotor (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadrotorParams {
    /// Mass `m_Q` (kg).
    pub m_q: f64,
    /// Moment of inertia about the pitch axis `J_Q` (kg m^2).
    pub j_q: f64,
    /// Arm length `l_Q` (m).
    pub l_q: f64,
    /// Gravitational acceleration `g` (m/s^2).
    pub g: f64,
}

impl Default for QuadrotorParams {
    /// The load vehicle's quadrotor ([`Params::default`]) without its load.
    fn default() -> Self {
        Self::from(&Params::default())
    }
}

impl From<&Params> for QuadrotorParams {
    /// The quadrotor of a load vehicle, the load taken away.
    fn from(p: &Params) -> Self {
        Self {
            m_q: p.m_q,
            j_q: p.j_q,
            l_q: p.l_q,
            g: p.g,
        }
    }
}

impl QuadrotorParams {
    /// The collective thrust `F = F1 + F2` and the pitching moment `M = l_Q (F2 - F1)` of an
    /// input: what [`Vehicle::derivative`] applies, for callers that report them (the FMU's
    /// outputs `F` and `M`).
    pub fn thrust_and_moment<D: DualNum<Primitive = f64> + Copy>(&self, u: &[D; 2]) -> (D, D) {
        (u[0] + u[1], (u[1] - u[0]) * self.l_q)
    }

    /// Kinetic plus potential energy (J).
    pub fn energy(&self, x: &QuadrotorState) -> f64 {
        0.5 * self.m_q * (x[idx::DY].powi(2) + x[idx::DZ].powi(2))
            + 0.5 * self.j_q * x[idx::DPHI].powi(2)
            + self.m_q * self.g * x[idx::Z]
    }
}

fn positive(name: &'static str, value: f64) -> Result<(), ParamError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ParamError {
            name,
            value,
            expected: "a finite number > 0",
        })
    }
}

impl Vehicle<6, 2> for QuadrotorParams {
    const NAME: &'static str = "quadrotor";
    const STATE_NAMES: [&'static str; 6] = ["y", "z", "phi", "dy", "dz", "dphi"];
    const INPUT_NAMES: [&'static str; 2] = ["F1", "F2"];
    const BODIES: &'static [BodyKind] = &[BodyKind::Quadrotor];
    const PITCH: usize = idx::PHI;
    const TRACKED: [usize; 2] = [idx::Y, idx::Z];
    const KINEMATIC: &'static [(usize, usize)] =
        &[(idx::Y, idx::DY), (idx::Z, idx::DZ), (idx::PHI, idx::DPHI)];

    fn tracked_mass(&self) -> f64 {
        self.m_q
    }

    fn gravity(&self) -> f64 {
        self.g
    }

    fn derivative<D: DualNum<Primitive = f64> + Copy>(&self, x: &[D; 6], u: &[D; 2]) -> [D; 6] {
        let (f, m) = self.thrust_and_moment(u);
        let (sin, cos) = x[idx::PHI].sin_cos();
        [
            x[idx::DY],
            x[idx::DZ],
            x[idx::DPHI],
            -(sin * f) / self.m_q,
            (cos * f) / self.m_q - self.g,
            m / self.j_q,
        ]
    }

    /// The one body, the quadrotor's box (or point), centred at `(y, z)` and turned by `phi`.
    fn body_vertices<D: DualNum<Primitive = f64> + Copy>(
        &self,
        _kind: BodyKind,
        g: &[f64; 4],
        x: &[D; 6],
    ) -> [[D; 2]; 4] {
        let (sin, cos) = x[idx::PHI].sin_cos();
        crate::bodies::box_vertices([x[idx::Y], x[idx::Z]], sin, cos, g)
    }

    /// A force on the centre accelerates it by `w / m_Q` and does not turn it.
    fn tracked_force_jacobian(&self, _x: &QuadrotorState) -> SMatrix<f64, 6, 2> {
        let mut g = SMatrix::<f64, 6, 2>::zeros();
        g[(idx::DY, 0)] = 1.0 / self.m_q;
        g[(idx::DZ, 1)] = 1.0 / self.m_q;
        g
    }

    fn hover_input(&self) -> SVector<f64, 2> {
        let half = 0.5 * self.m_q * self.g;
        SVector::<f64, 2>::new(half, half)
    }

    fn hover_state(&self, y: f64, z: f64) -> SVector<f64, 6> {
        let mut x = SVector::<f64, 6>::zeros();
        x[idx::Y] = y;
        x[idx::Z] = z;
        x
    }

    fn tracked_position(&self, x: &SVector<f64, 6>) -> [f64; 2] {
        [x[idx::Y], x[idx::Z]]
    }

    fn validate(&self) -> Result<(), ParamError> {
        positive("m_Q", self.m_q)?;
        positive("J_Q", self.j_q)?;
        positive("l_Q", self.l_q)?;
        // As the load vehicle's: g = 0 is allowed (tests in free space).
        if self.g.is_finite() && self.g >= 0.0 {
            Ok(())
        } else {
            Err(ParamError {
                name: "g",
                value: self.g,
                expected: "a finite number >= 0",
            })
        }
    }
}

impl NamedParameters for QuadrotorParams {
    const PARAMETERS: &'static [Parameter] =
        &[Parameter::MQ, Parameter::JQ, Parameter::LQ, Parameter::G];

    fn parameter_mut(&mut self, which: Parameter) -> Option<&mut f64> {
        match which {
            Parameter::MQ => Some(&mut self.m_q),
            Parameter::JQ => Some(&mut self.j_q),
            Parameter::LQ => Some(&mut self.l_q),
            Parameter::G => Some(&mut self.g),
            Parameter::ML | Parameter::L => None,
        }
    }
}
