//! Signals of time driving input connectors that no connection drives ([`Drive`]): a
//! sweep's gusts and winds on the plant's force inputs.
//!
//! What must hold (tests/ssp.rs): the master writes the signal's value at a step's start
//! into the connector and holds it over the step, as a connected value is held; the row at
//! time `t` shows the value at `t`; a connected input, an output or an unknown name cannot
//! be driven.

use crate::error::MasterError;
use crate::system::structure::{ConnectorKind, System};
use crate::variable::VarType;

/// A signal of time the master writes into an input connector before every communication
/// step (held over the step, as a connected value is) and into the first row: an input
/// that no connection drives, such as a disturbance force. Made by [`System::drive`].
pub struct Drive<'f> {
    /// The connector's index into the run's values (the recorded columns after `time`).
    pub(crate) connector: usize,
    pub(crate) signal: &'f (dyn Fn(f64) -> f64 + Sync),
}

impl System {
    /// The drive of input connector `connector` of component `component` by `signal`; a
    /// name that is not there, a connector that is not a Real input, or one a connection
    /// already drives is an error naming it.
    pub fn drive<'f>(
        &self,
        component: &str,
        connector: &str,
        signal: &'f (dyn Fn(f64) -> f64 + Sync),
    ) -> Result<Drive<'f>, MasterError> {
        let unknown = |role, name: &str| MasterError::UnknownVariable {
            model: "system".to_string(),
            role,
            name: name.to_string(),
        };
        let ci = self
            .components
            .iter()
            .position(|c| c.name == component)
            .ok_or_else(|| unknown("component", component))?;
        let comp = &self.components[ci];
        let ki = comp
            .connectors
            .iter()
            .position(|k| k.name == connector)
            .ok_or_else(|| unknown("input connector", &format!("{component}.{connector}")))?;
        let k = &comp.connectors[ki];
        let reason = if k.kind != ConnectorKind::Input || k.ty != VarType::Real {
            Some("it is not a Real input connector".to_string())
        } else if self.connections.iter().any(|c| c.to == (ci, ki)) {
            Some("a connection drives it".to_string())
        } else {
            None
        };
        if let Some(reason) = reason {
            return Err(MasterError::NotSettable {
                model: comp.fmu.model_name.clone(),
                name: format!("{component}.{connector}"),
                reason,
            });
        }
        let before: usize = self.components[..ci]
            .iter()
            .map(|c| c.connectors.len())
            .sum();
        Ok(Drive {
            connector: self.system_connectors.len() + before + ki,
            signal,
        })
    }
}
