//! What a tracker FMU needs of its controller's vehicle model beyond
//! `quadload_physics::Vehicle`: its parameters as FMU variables.
//!
//! What must hold: [`TrackerVehicle::PARAMETERS`] lists every parameter the vehicle's
//! descriptions expose, each once, in the FMU state's order, and
//! [`TrackerVehicle::parameter`] reaches each of them (and nothing else); a third vehicle is
//! one more impl here, with its own laws and descriptions.

use quadload_physics::quadrotor::QuadrotorParams;
use quadload_physics::{Params, Vehicle};

/// A parameter of a controller's own model (named as the description's variables).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelParameter {
    MQ,
    ML,
    L,
    JQ,
    LQ,
    G,
}

/// A vehicle whose model a tracker FMU carries as parameters.
pub trait TrackerVehicle<const NX: usize, const NU: usize>: Vehicle<NX, NU> {
    /// The parameters, in the FMU state's order.
    const PARAMETERS: &'static [ModelParameter];
    /// The value of `which`; `None` for a parameter the vehicle does not have.
    fn parameter(&mut self, which: ModelParameter) -> Option<&mut f64>;
}

impl TrackerVehicle<8, 2> for Params {
    const PARAMETERS: &'static [ModelParameter] = &[
        ModelParameter::MQ,
        ModelParameter::ML,
        ModelParameter::L,
        ModelParameter::JQ,
        ModelParameter::LQ,
        ModelParameter::G,
    ];

    fn parameter(&mut self, which: ModelParameter) -> Option<&mut f64> {
        Some(match which {
            ModelParameter::MQ => &mut self.m_q,
            ModelParameter::ML => &mut self.m_l,
            ModelParameter::L => &mut self.l,
            ModelParameter::JQ => &mut self.j_q,
            ModelParameter::LQ => &mut self.l_q,
            ModelParameter::G => &mut self.g,
        })
    }
}

impl TrackerVehicle<6, 2> for QuadrotorParams {
    const PARAMETERS: &'static [ModelParameter] = &[
        ModelParameter::MQ,
        ModelParameter::JQ,
        ModelParameter::LQ,
        ModelParameter::G,
    ];

    fn parameter(&mut self, which: ModelParameter) -> Option<&mut f64> {
        match which {
            ModelParameter::MQ => Some(&mut self.m_q),
            ModelParameter::JQ => Some(&mut self.j_q),
            ModelParameter::LQ => Some(&mut self.l_q),
            ModelParameter::G => Some(&mut self.g),
            ModelParameter::ML | ModelParameter::L => None,
        }
    }
}
