//! The shape of a scenario file, as serde reads it: one struct per TOML table, every key
//! optional and kept as the raw TOML value.
//!
//! Every struct denies unknown fields, so a misspelt key is refused here, before any value is
//! looked at; the field order of each struct is the order in which the error message lists
//! the expected keys. Values stay raw because the validation pass (`validate`) reports a value
//! of the wrong type together with the range it expects, quoting the value as written.

use serde::Deserialize;
use toml::Value;

/// The whole file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ScenarioFile {
    pub name: Option<Value>,
    pub description: Option<Value>,
    pub vehicle: Option<VehicleFile>,
    pub bodies: Option<BodiesFile>,
    pub obstacles: Option<Vec<ObstacleFile>>,
    /// `[start]`, `[goal]`: state components by the vehicle's state names (checked by the
    /// validation, which knows the vehicle).
    pub start: Option<toml::Table>,
    pub goal: Option<toml::Table>,
    pub bounds: Option<BoundsFile>,
    pub problem: Option<ProblemFile>,
    pub warm_start: Option<WarmStartFile>,
    pub solver: Option<SolverFile>,
    pub margins: Option<MarginsFile>,
    pub envelope: Option<EnvelopeFile>,
}

/// `[vehicle]`: which vehicle and its physical parameters.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct VehicleFile {
    pub kind: Option<Value>,
    #[serde(rename = "m_Q")]
    pub m_q: Option<Value>,
    #[serde(rename = "m_L")]
    pub m_l: Option<Value>,
    pub l: Option<Value>,
    #[serde(rename = "J_Q")]
    pub j_q: Option<Value>,
    #[serde(rename = "l_Q")]
    pub l_q: Option<Value>,
    pub g: Option<Value>,
    pub link: Option<Value>,
}

impl VehicleFile {
    /// The numeric keys with their values, in file-format order.
    pub fn numbers(&self) -> [(&'static str, Option<&Value>); 6] {
        [
            ("m_Q", self.m_q.as_ref()),
            ("m_L", self.m_l.as_ref()),
            ("l", self.l.as_ref()),
            ("J_Q", self.j_q.as_ref()),
            ("l_Q", self.l_q.as_ref()),
            ("g", self.g.as_ref()),
        ]
    }
}

/// `[bodies]`: the two boxes and the link.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct BodiesFile {
    pub quadrotor: Option<BoxFile>,
    pub load: Option<BoxFile>,
    pub link: Option<LinkFile>,
}

/// `[bodies.link]` (optional): the link's thickness.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct LinkFile {
    pub diameter: Option<Value>,
}

/// `[bodies.quadrotor]`, `[bodies.load]`: a box (`width`, `height`) or `shape = "point"`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct BoxFile {
    pub shape: Option<Value>,
    pub width: Option<Value>,
    pub height: Option<Value>,
}

/// One `[[obstacles]]` entry.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ObstacleFile {
    pub name: Option<Value>,
    pub vertices: Option<Value>,
}

/// `[bounds]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct BoundsFile {
    #[serde(rename = "F_min")]
    pub f_min: Option<Value>,
    #[serde(rename = "F_max")]
    pub f_max: Option<Value>,
    #[serde(rename = "phi_Q_max")]
    pub phi_q_max: Option<Value>,
    #[serde(rename = "dphi_Q_max")]
    pub dphi_q_max: Option<Value>,
    #[serde(rename = "phi_L_max")]
    pub phi_l_max: Option<Value>,
    #[serde(rename = "T_min")]
    pub t_min: Option<Value>,
    pub world: Option<WorldBoxFile>,
}

/// `bounds.world`: the world box.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct WorldBoxFile {
    pub y: Option<Value>,
    pub z: Option<Value>,
}

/// `[problem]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ProblemFile {
    #[serde(rename = "N")]
    pub n: Option<Value>,
    pub q1: Option<Value>,
    pub q2: Option<Value>,
    #[serde(rename = "R")]
    pub r: Option<Value>,
    pub d_min: Option<Value>,
    pub h_min: Option<Value>,
    pub h_max: Option<Value>,
}

/// `[warm_start]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct WarmStartFile {
    pub waypoints: Option<Value>,
}

/// `[solver]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SolverFile {
    pub max_iter: Option<Value>,
    pub tol: Option<Value>,
    pub print_level: Option<Value>,
}

/// `[margins]`: beyond `d_min` and `T_min` (`crate::robust::PlanMargins`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct MarginsFile {
    pub clearance: Option<Value>,
    pub quadrotor: Option<Value>,
    pub load: Option<Value>,
    pub link: Option<Value>,
    pub tension: Option<Value>,
}

/// `[envelope]`: the disturbances the margins are picked for (`crate::robust::Envelope`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct EnvelopeFile {
    pub gust: Option<Value>,
    pub noise: Option<Value>,
    pub duration: Option<Value>,
    pub sigma_position: Option<Value>,
}
