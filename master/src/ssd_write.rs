//! Writing system structure descriptions (`SystemStructure.ssd`) in SSP 1.0 or SSP 2.0 from
//! components described by their opened FMUs: connectors typed from the FMU's variables (SSP
//! 1.0: Real, Integer, Boolean, String, Enumeration; SSP 2.0: the exact FMI 3.0 types, Float64
//! for an FMI 2.0 Real, Int32 for an Integer, and `<ssc:Dimension size=.../>` for arrays),
//! inline parameter values, connections, the DefaultExperiment with the communication step
//! in the `org.quadload.experiment` annotation that [`crate::ssd`] reads.
//!
//! What must hold: what is written validates against the version's schema (SSP 1.0 as fmpy
//! ships it, SSP 2.0 as `pyssp-standard` ships it: `tests/python/test_fmi3_master.py`), and
//! [`crate::ssd::parse_ssd`] reads it back to the same system; names and values are escaped.

use std::fmt::Write as _;

use crate::error::MasterError;
use crate::fmu::Fmu;
use crate::ssd::EXPERIMENT_ANNOTATION;
use crate::system::ConnectorKind;
use crate::value::{Fmi3Value, Value};
use crate::variable::{Fmi3Type, VarType, Variable};

/// The SSP version written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SspVersion {
    V1,
    V2,
}

impl SspVersion {
    /// The `version` attribute's text: `1.0`, `2.0`.
    pub fn text(self) -> &'static str {
        match self {
            SspVersion::V1 => "1.0",
            SspVersion::V2 => "2.0",
        }
    }
}

/// One connector: a variable of the component's FMU.
#[derive(Clone, Debug)]
pub struct ConnectorSpec {
    pub name: String,
    pub kind: ConnectorKind,
    pub variable: Variable,
}

/// One component with its connectors and inline parameter values.
#[derive(Clone, Debug)]
pub struct ComponentSpec {
    pub name: String,
    /// Relative to the SSD (e.g. `resources/plant.fmu`).
    pub source: String,
    pub connectors: Vec<ConnectorSpec>,
    /// (variable, value) bound inline.
    pub parameters: Vec<(Variable, Value)>,
}

impl ComponentSpec {
    /// A component of `fmu` with a connector for each of `names` (kind from the variable's
    /// causality) and the parameter values `(name, text)`, converted as the master converts
    /// them; an unknown name or a bad value is an error naming it.
    pub fn from_fmu(
        name: &str,
        source: &str,
        fmu: &Fmu,
        names: &[&str],
        parameters: &[(&str, &str)],
    ) -> Result<ComponentSpec, MasterError> {
        let find = |n: &str, role| {
            fmu.variable(n)
                .cloned()
                .ok_or_else(|| MasterError::UnknownVariable {
                    model: fmu.model_name.clone(),
                    role,
                    name: n.to_string(),
                })
        };
        let mut connectors = Vec::new();
        for n in names {
            let variable = find(n, "connector")?;
            let kind = match variable.causality.to_string().as_str() {
                "input" => ConnectorKind::Input,
                "output" => ConnectorKind::Output,
                "parameter" => ConnectorKind::Parameter,
                "calculatedParameter" => ConnectorKind::CalculatedParameter,
                other => {
                    return Err(MasterError::NotSettable {
                        model: fmu.model_name.clone(),
                        name: n.to_string(),
                        reason: format!("causality \"{other}\" cannot be a connector"),
                    })
                }
            };
            connectors.push(ConnectorSpec {
                name: n.to_string(),
                kind,
                variable,
            });
        }
        let mut values = Vec::new();
        for (n, text) in parameters {
            let variable = find(n, "parameter")?;
            let value = crate::value::convert_value(&variable, text)?;
            values.push((variable, value));
        }
        Ok(ComponentSpec {
            name: name.to_string(),
            source: source.to_string(),
            connectors,
            parameters: values,
        })
    }
}

/// A system to write.
#[derive(Clone, Debug)]
pub struct SystemSpec {
    pub name: String,
    pub version: SspVersion,
    pub components: Vec<ComponentSpec>,
    /// (start component, start connector, end component, end connector).
    pub connections: Vec<(String, String, String, String)>,
    pub start: f64,
    pub stop: f64,
    /// The communication step (annotated on the DefaultExperiment).
    pub step: Option<f64>,
}

/// XML text escaped for an attribute value.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&apos;")
}

/// The connector type element of `v` in `version`.
fn type_element(v: &Variable, version: SspVersion) -> String {
    match (version, &v.fmi3) {
        (SspVersion::V1, _) => match v.ty {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
            // SSP 1.0 requires the enumeration's name; the master declares it as Integer.
            VarType::Enumeration => "Integer",
        }
        .to_string(),
        (SspVersion::V2, Some(d)) => match d.ty {
            // SSP 2.0 names the enumeration type; an Int64 is what passes.
            Fmi3Type::Enumeration => "Int64".to_string(),
            ty => ty.name().to_string(),
        },
        (SspVersion::V2, None) => match v.ty {
            VarType::Real => "Float64",
            VarType::Integer | VarType::Enumeration => "Int32",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
        }
        .to_string(),
    }
}

/// The SSV type element and value text of a parameter value in `version`.
fn value_element(variable: &Variable, value: &Value, version: SspVersion) -> (String, String) {
    let ty = type_element(variable, version);
    let text = match value {
        Value::Fmi3(Fmi3Value::Floats(v)) if v.len() == 1 => format!("{:?}", v[0]),
        other => other.to_text(),
    };
    (ty, text)
}

impl SystemSpec {
    /// The SSD text (see the module documentation).
    pub fn to_xml(&self) -> String {
        let v = self.version;
        let mut s = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
        let _ = writeln!(
            s,
            "<ssd:SystemStructureDescription xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\" \
             xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\" \
             xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" \
             version=\"{}\" name=\"{}\" generationTool=\"quadload-master\">",
            v.text(),
            escape(&self.name)
        );
        let _ = writeln!(
            s,
            "  <ssd:System name=\"{}\">\n    <ssd:Elements>",
            escape(&self.name)
        );
        for c in &self.components {
            let _ = writeln!(
                s,
                "      <ssd:Component name=\"{}\" type=\"application/x-fmu-sharedlibrary\" source=\"{}\">",
                escape(&c.name),
                escape(&c.source)
            );
            if !c.connectors.is_empty() {
                s.push_str("        <ssd:Connectors>\n");
                for k in &c.connectors {
                    let mut dims = String::new();
                    if let (SspVersion::V2, Some(d)) = (v, &k.variable.fmi3) {
                        for n in &d.shape {
                            let _ = write!(dims, "<ssc:Dimension size=\"{n}\"/>");
                        }
                    }
                    let _ = writeln!(
                        s,
                        "          <ssd:Connector name=\"{}\" kind=\"{}\"><ssc:{}/>{dims}</ssd:Connector>",
                        escape(&k.name),
                        k.kind.name(),
                        type_element(&k.variable, v)
                    );
                }
                s.push_str("        </ssd:Connectors>\n");
            }
            if !c.parameters.is_empty() {
                let _ = writeln!(
                    s,
                    "        <ssd:ParameterBindings>\n          <ssd:ParameterBinding>\n            \
                     <ssd:ParameterValues>\n              <ssv:ParameterSet version=\"{}\" name=\"{}\">\n                \
                     <ssv:Parameters>",
                    v.text(),
                    escape(&c.name)
                );
                for (variable, value) in &c.parameters {
                    let (ty, text) = value_element(variable, value, v);
                    let _ = writeln!(
                        s,
                        "                  <ssv:Parameter name=\"{}\"><ssv:{ty} value=\"{}\"/></ssv:Parameter>",
                        escape(&variable.name),
                        escape(&text)
                    );
                }
                s.push_str(
                    "                </ssv:Parameters>\n              </ssv:ParameterSet>\n            \
                     </ssd:ParameterValues>\n          </ssd:ParameterBinding>\n        </ssd:ParameterBindings>\n",
                );
            }
            s.push_str("      </ssd:Component>\n");
        }
        s.push_str("    </ssd:Elements>\n");
        if !self.connections.is_empty() {
            s.push_str("    <ssd:Connections>\n");
            for (a, x, b, y) in &self.connections {
                let _ = writeln!(
                    s,
                    "      <ssd:Connection startElement=\"{}\" startConnector=\"{}\" endElement=\"{}\" endConnector=\"{}\"/>",
                    escape(a),
                    escape(x),
                    escape(b),
                    escape(y)
                );
            }
            s.push_str("    </ssd:Connections>\n");
        }
        s.push_str("  </ssd:System>\n");
        let _ = write!(
            s,
            "  <ssd:DefaultExperiment startTime=\"{:?}\" stopTime=\"{:?}\"",
            self.start, self.stop
        );
        match self.step {
            Some(step) => {
                let _ = writeln!(
                    s,
                    ">\n    <ssd:Annotations>\n      <ssc:Annotation type=\"{EXPERIMENT_ANNOTATION}\">\n        \
                     <quadload:FixedStepMaster xmlns:quadload=\"urn:quadload:ssp\" stepSize=\"{step:?}\"/>\n      \
                     </ssc:Annotation>\n    </ssd:Annotations>\n  </ssd:DefaultExperiment>"
                );
            }
            None => s.push_str("/>\n"),
        }
        s.push_str("</ssd:SystemStructureDescription>\n");
        s
    }
}
