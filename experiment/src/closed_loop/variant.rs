//! The paper's tracking controllers or ours ([`Variant`]), as the parameter values
//! ([`Bound`]) that make a tracker FMU one or the other.

use quadload_fmu_controller::{lqr_description, mpc_description};

use super::rig::Controller;

/// A parameter value bound inline in an SSD.
#[derive(Clone, Debug, PartialEq)]
pub enum Bound {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

/// Which tracking controllers fly: the paper's, or ours.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Variant {
    /// The paper's: per-rotor clipping, no force estimate, the LQR's per-point gains, an
    /// obstacle-blind MPC.
    Paper,
    /// Ours: the moment first, offset-free tracking, the LQR's time-varying gains, the MPC's
    /// obstacle rows from the plan's corridor.
    Ours,
}

impl Variant {
    pub const ALL: [Variant; 2] = [Variant::Paper, Variant::Ours];

    /// The name in file names and the report (`paper`, `ours`).
    pub fn name(self) -> &'static str {
        match self {
            Variant::Paper => "paper",
            Variant::Ours => "ours",
        }
    }

    /// The controller parameters that make `controller` this variant.
    pub fn bindings(self, controller: Controller) -> Vec<(String, Bound)> {
        let ours = self == Variant::Ours;
        let (keep_moment, offset_free, lqr_mode) = match controller {
            Controller::Lqr => {
                use lqr_description::{BooleanVariable as B, IntegerVariable as I};
                (
                    B::KEEP_MOMENT.name(),
                    B::OFFSET_FREE.name(),
                    Some(I::LQR_MODE.name()),
                )
            }
            Controller::Mpc => {
                use mpc_description::BooleanVariable as B;
                (B::KEEP_MOMENT.name(), B::OFFSET_FREE.name(), None)
            }
        };
        let mut values = vec![
            (keep_moment.to_string(), Bound::Boolean(ours)),
            (offset_free.to_string(), Bound::Boolean(ours)),
        ];
        if controller == Controller::Mpc {
            // The paper's MPC is obstacle-blind; ours keeps the bodies inside the corridor.
            values.push((
                mpc_description::BooleanVariable::OBSTACLE_CONSTRAINTS
                    .name()
                    .to_string(),
                Bound::Boolean(ours),
            ));
        }
        if let Some(name) = lqr_mode {
            // 1: the paper's per-point gains; 2: the time-varying LQR along the reference.
            values.push((name.to_string(), Bound::Integer(if ours { 2 } else { 1 })));
        }
        values
    }
}

impl std::fmt::Display for Variant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
