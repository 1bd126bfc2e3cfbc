//! A checked system as the run sees it: components (an opened FMU each) with their
//! connectors bound to FMU variables and their parameter values converted, and connections as
//! (component, connector) indices. Built by [`crate::system::System::open`]; every index in it
//! is valid.

use std::path::PathBuf;

use fmi::fmi2::schema::Causality;

use crate::fmu::Fmu;
use crate::value::Value;
use crate::variable::VarType;

/// The kind of a component connector.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConnectorKind {
    Input,
    Output,
    Parameter,
    CalculatedParameter,
}

impl ConnectorKind {
    /// The SSD `kind` attribute; `None` for kinds an FMU connector cannot have.
    pub(crate) fn parse(kind: &str) -> Option<ConnectorKind> {
        Some(match kind {
            "input" => ConnectorKind::Input,
            "output" => ConnectorKind::Output,
            "parameter" => ConnectorKind::Parameter,
            "calculatedParameter" => ConnectorKind::CalculatedParameter,
            _ => return None,
        })
    }

    /// The causality the connector's FMU variable must have.
    pub(crate) fn causality(self) -> Causality {
        match self {
            ConnectorKind::Input => Causality::Input,
            ConnectorKind::Output => Causality::Output,
            ConnectorKind::Parameter => Causality::Parameter,
            ConnectorKind::CalculatedParameter => Causality::CalculatedParameter,
        }
    }

    pub(crate) fn name(self) -> &'static str {
        match self {
            ConnectorKind::Input => "input",
            ConnectorKind::Output => "output",
            ConnectorKind::Parameter => "parameter",
            ConnectorKind::CalculatedParameter => "calculatedParameter",
        }
    }
}

/// A connector of a component, bound to its FMU variable.
#[derive(Clone, Debug)]
pub struct Connector {
    pub name: String,
    pub kind: ConnectorKind,
    /// Index into the component FMU's `variables`.
    pub variable: usize,
    pub ty: VarType,
}

/// A component: an FMU with its connectors and parameter values.
pub struct Component {
    pub name: String,
    /// The `source` attribute as written.
    pub source: String,
    pub fmu: Fmu,
    pub connectors: Vec<Connector>,
    /// (variable index, value), in the order of the bindings.
    pub parameters: Vec<(usize, Value)>,
}

/// A checked connection: (component, connector) indices.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Connection {
    pub from: (usize, usize),
    pub to: (usize, usize),
}

/// An opened and checked system; nothing is instantiated yet.
pub struct System {
    pub path: PathBuf,
    pub name: String,
    /// The system's own connectors (recorded, always 0.0: connections to them are refused).
    pub system_connectors: Vec<String>,
    pub components: Vec<Component>,
    /// In SSD order.
    pub connections: Vec<Connection>,
    pub default_start: Option<f64>,
    pub default_stop: Option<f64>,
    pub default_step: Option<f64>,
    /// Notes for the user (unconnected inputs).
    pub warnings: Vec<String>,
    /// The extracted `.ssp` archive the components' FMUs were opened from (removed on drop).
    pub(crate) extracted: Option<tempfile::TempDir>,
}

impl System {
    /// The recorded column names (after `time`): the system's connectors, then
    /// `component.connector` for every component connector, in SSD order.
    pub fn column_names(&self) -> Vec<String> {
        let mut names = self.system_connectors.clone();
        for c in &self.components {
            for k in &c.connectors {
                names.push(format!("{}.{}", c.name, k.name));
            }
        }
        names
    }
}
