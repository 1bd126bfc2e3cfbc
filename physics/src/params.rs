//! Vehicle parameters and their validation.

use thiserror::Error;

/// What connects the load to the quadrotor.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Link {
    /// A cable: it carries tension only and goes slack when the tension would become negative.
    #[default]
    Cable,
    /// A massless rigid rod: always at length `l`, may be in compression (negative `T`).
    RigidRod,
}

/// Physical parameters of the quadrotor, the load and the link between them (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    /// Quadrotor mass `m_Q` (kg).
    pub m_q: f64,
    /// Load mass `m_L` (kg).
    pub m_l: f64,
    /// Link length `l` (m).
    pub l: f64,
    /// Quadrotor moment of inertia about the pitch axis `J_Q` (kg m^2).
    pub j_q: f64,
    /// Arm length `l_Q`: distance from the centre to each rotor (m).
    pub l_q: f64,
    /// Gravitational acceleration `g` (m/s^2).
    pub g: f64,
    /// Cable (hybrid) or rigid rod (always taut).
    pub link: Link,
}

impl Default for Params {
    /// The values used in published code for this model (see `shared/physics.md`),
    /// with an arm length of 0.2 m.
    fn default() -> Self {
        Self {
            m_q: 0.5,
            m_l: 0.08,
            l: 1.0,
            j_q: 2.32e-3,
            l_q: 0.2,
            g: 9.81,
            link: Link::Cable,
        }
    }
}

/// A parameter outside its physical range.
#[derive(Clone, Debug, PartialEq, Error)]
#[error("parameter {name} = {value} is invalid: expected {expected}")]
pub struct ParamError {
    pub name: &'static str,
    pub value: f64,
    pub expected: &'static str,
}

impl Params {
    /// Total mass `m_Q + m_L`.
    pub fn total_mass(&self) -> f64 {
        self.m_q + self.m_l
    }

    /// Total thrust that holds the vehicle in hover, `(m_Q + m_L) g`.
    pub fn hover_thrust(&self) -> f64 {
        self.total_mass() * self.g
    }

    /// Checks every parameter; the first one out of range is reported.
    pub fn validate(&self) -> Result<(), ParamError> {
        let positive = [
            ("m_Q", self.m_q),
            ("m_L", self.m_l),
            ("l", self.l),
            ("J_Q", self.j_q),
            ("l_Q", self.l_q),
        ];
        for (name, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(ParamError {
                    name,
                    value,
                    expected: "a finite number > 0",
                });
            }
        }
        if !(self.g.is_finite() && self.g >= 0.0) {
            return Err(ParamError {
                name: "g",
                value: self.g,
                expected: "a finite number >= 0",
            });
        }
        Ok(())
    }
}
