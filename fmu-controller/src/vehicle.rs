//! What a tracker FMU needs of its controller's vehicle model: `quadload_physics::Vehicle`
//! and its parameters by name (`quadload_physics::vehicle::NamedParameters`: the plant FMUs
//! expose and keep them the same way).
//!
//! What must hold: a vehicle's parameters are the FMU variables `m_Q`, `m_L`, ... of its
//! [`ModelParameter`]s, each reached through `NamedParameters::parameter_mut`, and kept in
//! the FMU state in the order of `NamedParameters::PARAMETERS`; a third vehicle is one more
//! `impl Vehicle` and `impl NamedParameters` in the physics core, with its own laws and
//! descriptions.

use quadload_physics::vehicle::NamedParameters;
pub use quadload_physics::vehicle::Parameter as ModelParameter;
use quadload_physics::Vehicle;

/// A vehicle whose model a tracker FMU carries as parameters.
pub trait TrackerVehicle<const NX: usize, const NU: usize>:
    Vehicle<NX, NU> + NamedParameters
{
}

impl<V: Vehicle<NX, NU> + NamedParameters, const NX: usize, const NU: usize> TrackerVehicle<NX, NU>
    for V
{
}
