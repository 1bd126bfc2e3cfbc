//! Reading SSP 1.0 and SSP 2.0 system structure descriptions (`SystemStructure.ssd`) with
//! `serde-xml-rs`. SSP 2.0 keeps SSP 1.0's namespaces and adds the FMI 3.0 types to connectors
//! and parameter values (`Float64`, `Float32`, `Int8` .. `UInt64`), array connectors
//! (`<ssc:Dimension>`) and clock connectors; array and clock connectors are refused with a
//! message (see [`crate::system`]), the types are read.
//!
//! serde-xml-rs 0.8 reports element and attribute names with their namespace prefix as written
//! in the document (`ssd:System`, not the namespace URI), so the element fields below are named
//! with the conventional SSP prefixes (`ssd:`, `ssc:`, `ssv:`) and aliased to the bare names
//! (documents using a default namespace). Other prefixes are not recognized. Elements of one
//! name that are not contiguous (e.g. `Component`, `System`, `Component` inside `Elements`)
//! are read through an enum over the `#content` children, since 0.8 rejects a repeated field.
//!
//! What is read: the system's connectors and parameter bindings, its components (name,
//! source, connectors with their optional type, parameter bindings with inline
//! `ssd:ParameterValues/ssv:ParameterSet` or an `.ssv` file as `source`), connections,
//! `DefaultExperiment` and the `FixedStepMaster` step size. Nested systems, parameter
//! mappings and connection transformations are refused with a clear message (see
//! [`crate::system`]).

use serde::de::IgnoredAny;
use serde::Deserialize;

use crate::error::MasterError;
use crate::variable::VarType;

#[derive(Debug, Deserialize)]
pub struct SsdDocument {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@version")]
    pub version: String,
    #[serde(rename = "ssd:System", alias = "System")]
    pub system: SystemElement,
    #[serde(rename = "ssd:DefaultExperiment", alias = "DefaultExperiment", default)]
    pub default_experiment: Option<DefaultExperimentElement>,
}

#[derive(Debug, Deserialize)]
pub struct DefaultExperimentElement {
    #[serde(rename = "@startTime", default)]
    pub start_time: Option<f64>,
    #[serde(rename = "@stopTime", default)]
    pub stop_time: Option<f64>,
    #[serde(rename = "ssd:Annotations", alias = "Annotations", default)]
    pub annotations: Option<AnnotationsElement>,
}

/// The annotation type under which `quadload ssp` records the communication step: SSP 1.0's
/// schema, which fmpy validates against, has no `SimulationInformation`, so the step goes
/// into a `DefaultExperiment` annotation that any tool may ignore.
pub const EXPERIMENT_ANNOTATION: &str = "org.quadload.experiment";

impl DefaultExperimentElement {
    /// The `stepSize` of a `FixedStepMaster` in the [`EXPERIMENT_ANNOTATION`] annotation.
    pub fn annotated_step(&self) -> Option<f64> {
        self.annotations
            .as_ref()?
            .items
            .iter()
            .filter(|a| a.kind == EXPERIMENT_ANNOTATION)
            .find_map(|a| a.fixed_step_master.as_ref())
            .map(|f| f.step_size)
    }
}

#[derive(Debug, Deserialize)]
pub struct AnnotationsElement {
    #[serde(rename = "ssc:Annotation", alias = "Annotation", default)]
    pub items: Vec<AnnotationElement>,
}

#[derive(Debug, Deserialize)]
pub struct AnnotationElement {
    #[serde(rename = "@type")]
    pub kind: String,
    #[serde(
        rename = "quadload:FixedStepMaster",
        alias = "FixedStepMaster",
        default
    )]
    pub fixed_step_master: Option<FixedStepMasterElement>,
}

#[derive(Debug, Deserialize)]
pub struct SystemElement {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "ssd:Connectors", alias = "Connectors", default)]
    pub connectors: Option<ConnectorsElement>,
    #[serde(rename = "ssd:ParameterBindings", alias = "ParameterBindings", default)]
    pub parameter_bindings: Option<ParameterBindingsElement>,
    #[serde(rename = "ssd:Elements", alias = "Elements", default)]
    pub elements: Option<ElementsElement>,
    #[serde(rename = "ssd:Connections", alias = "Connections", default)]
    pub connections: Option<ConnectionsElement>,
    #[serde(
        rename = "ssd:SimulationInformation",
        alias = "SimulationInformation",
        default
    )]
    pub simulation_information: Option<SimulationInformationElement>,
}

#[derive(Debug, Deserialize)]
pub struct SimulationInformationElement {
    #[serde(rename = "ssd:FixedStepMaster", alias = "FixedStepMaster", default)]
    pub fixed_step_master: Option<FixedStepMasterElement>,
}

#[derive(Debug, Deserialize)]
pub struct FixedStepMasterElement {
    #[serde(rename = "@stepSize")]
    pub step_size: f64,
}

#[derive(Debug, Deserialize)]
pub struct ElementsElement {
    #[serde(rename = "#content", default)]
    pub items: Vec<ElementItem>,
}

#[derive(Debug, Deserialize)]
pub enum ElementItem {
    #[serde(rename = "ssd:Component", alias = "Component")]
    Component(ComponentElement),
    #[serde(rename = "ssd:System", alias = "System")]
    System(IgnoredAny),
    #[serde(
        rename = "ssd:SignalDictionaryReference",
        alias = "SignalDictionaryReference"
    )]
    SignalDictionaryReference(IgnoredAny),
    #[serde(other)]
    Other,
}

#[derive(Debug, Deserialize)]
pub struct ComponentElement {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@source")]
    pub source: String,
    #[serde(rename = "@type", default)]
    pub component_type: Option<String>,
    #[serde(rename = "ssd:Connectors", alias = "Connectors", default)]
    pub connectors: Option<ConnectorsElement>,
    #[serde(rename = "ssd:ParameterBindings", alias = "ParameterBindings", default)]
    pub parameter_bindings: Option<ParameterBindingsElement>,
}

#[derive(Debug, Deserialize)]
pub struct ConnectorsElement {
    #[serde(rename = "ssd:Connector", alias = "Connector", default)]
    pub connectors: Vec<ConnectorElement>,
}

#[derive(Debug, Deserialize)]
pub struct ConnectorElement {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@kind")]
    pub kind: String,
    #[serde(rename = "ssc:Real", alias = "Real", default)]
    pub real: Option<IgnoredAny>,
    #[serde(rename = "ssc:Integer", alias = "Integer", default)]
    pub integer: Option<IgnoredAny>,
    #[serde(rename = "ssc:Boolean", alias = "Boolean", default)]
    pub boolean: Option<IgnoredAny>,
    #[serde(rename = "ssc:String", alias = "String", default)]
    pub string: Option<IgnoredAny>,
    #[serde(rename = "ssc:Enumeration", alias = "Enumeration", default)]
    pub enumeration: Option<IgnoredAny>,
    #[serde(rename = "ssc:Binary", alias = "Binary", default)]
    pub binary: Option<IgnoredAny>,
    /// SSP 2.0: the FMI 3.0 types.
    #[serde(rename = "ssc:Float64", alias = "Float64", default)]
    pub float64: Option<IgnoredAny>,
    #[serde(rename = "ssc:Float32", alias = "Float32", default)]
    pub float32: Option<IgnoredAny>,
    #[serde(rename = "ssc:Int8", alias = "Int8", default)]
    pub int8: Option<IgnoredAny>,
    #[serde(rename = "ssc:UInt8", alias = "UInt8", default)]
    pub uint8: Option<IgnoredAny>,
    #[serde(rename = "ssc:Int16", alias = "Int16", default)]
    pub int16: Option<IgnoredAny>,
    #[serde(rename = "ssc:UInt16", alias = "UInt16", default)]
    pub uint16: Option<IgnoredAny>,
    #[serde(rename = "ssc:Int32", alias = "Int32", default)]
    pub int32: Option<IgnoredAny>,
    #[serde(rename = "ssc:UInt32", alias = "UInt32", default)]
    pub uint32: Option<IgnoredAny>,
    #[serde(rename = "ssc:Int64", alias = "Int64", default)]
    pub int64: Option<IgnoredAny>,
    #[serde(rename = "ssc:UInt64", alias = "UInt64", default)]
    pub uint64: Option<IgnoredAny>,
    /// SSP 2.0 clock connectors (as a type, or the connector's clock association).
    #[serde(rename = "ssc:Clock", alias = "Clock", default)]
    pub clock: Option<IgnoredAny>,
    /// SSP 2.0 array connectors.
    #[serde(rename = "ssc:Dimension", alias = "Dimension", default)]
    pub dimensions: Vec<IgnoredAny>,
}

impl ConnectorElement {
    /// The declared type, if any, as the kind of value the master exchanges (an SSP 2.0
    /// `Float32` is a Real, `Int8` an Integer); `Binary` and `Clock` are refused as
    /// unsupported types, as are array connectors.
    pub fn declared_type(&self) -> Result<Option<VarType>, MasterError> {
        let integer = [
            &self.integer,
            &self.int8,
            &self.uint8,
            &self.int16,
            &self.uint16,
            &self.int32,
            &self.uint32,
            &self.int64,
            &self.uint64,
        ];
        Ok(if self.binary.is_some() {
            return Err(MasterError::UnsupportedConnectorType {
                type_name: "Binary",
            });
        } else if self.clock.is_some() {
            return Err(MasterError::UnsupportedConnectorType { type_name: "Clock" });
        } else if !self.dimensions.is_empty() {
            return Err(MasterError::UnsupportedConnectorType {
                type_name: "array (ssc:Dimension)",
            });
        } else if self.real.is_some() || self.float64.is_some() || self.float32.is_some() {
            Some(VarType::Real)
        } else if integer.iter().any(|t| t.is_some()) {
            Some(VarType::Integer)
        } else if self.boolean.is_some() {
            Some(VarType::Boolean)
        } else if self.string.is_some() {
            Some(VarType::String)
        } else if self.enumeration.is_some() {
            Some(VarType::Enumeration)
        } else {
            None
        })
    }
}

#[derive(Debug, Deserialize)]
pub struct ConnectionsElement {
    #[serde(rename = "ssd:Connection", alias = "Connection", default)]
    pub connections: Vec<ConnectionElement>,
}

#[derive(Debug, Deserialize)]
pub struct ConnectionElement {
    #[serde(rename = "@startElement", default)]
    pub start_element: Option<String>,
    #[serde(rename = "@startConnector")]
    pub start_connector: String,
    #[serde(rename = "@endElement", default)]
    pub end_element: Option<String>,
    #[serde(rename = "@endConnector")]
    pub end_connector: String,
    #[serde(
        rename = "ssc:LinearTransformation",
        alias = "LinearTransformation",
        default
    )]
    pub linear_transformation: Option<IgnoredAny>,
    #[serde(
        rename = "ssc:BooleanMappingTransformation",
        alias = "BooleanMappingTransformation",
        default
    )]
    pub boolean_mapping: Option<IgnoredAny>,
    #[serde(
        rename = "ssc:IntegerMappingTransformation",
        alias = "IntegerMappingTransformation",
        default
    )]
    pub integer_mapping: Option<IgnoredAny>,
    #[serde(
        rename = "ssc:EnumerationMappingTransformation",
        alias = "EnumerationMappingTransformation",
        default
    )]
    pub enumeration_mapping: Option<IgnoredAny>,
}

impl ConnectionElement {
    pub fn has_transformation(&self) -> bool {
        self.linear_transformation.is_some()
            || self.boolean_mapping.is_some()
            || self.integer_mapping.is_some()
            || self.enumeration_mapping.is_some()
    }

    /// `start.connector -> end.connector` as written (a missing element is the system).
    pub fn describe(&self) -> String {
        let side = |e: &Option<String>, c: &str| match e {
            Some(e) => format!("{e}.{c}"),
            None => c.to_string(),
        };
        format!(
            "{} -> {}",
            side(&self.start_element, &self.start_connector),
            side(&self.end_element, &self.end_connector)
        )
    }
}

#[derive(Debug, Deserialize)]
pub struct ParameterBindingsElement {
    #[serde(rename = "ssd:ParameterBinding", alias = "ParameterBinding", default)]
    pub bindings: Vec<ParameterBindingElement>,
}

#[derive(Debug, Deserialize)]
pub struct ParameterBindingElement {
    #[serde(rename = "@source", default)]
    pub source: Option<String>,
    #[serde(rename = "@prefix", default)]
    pub prefix: Option<String>,
    #[serde(rename = "@type", default)]
    pub binding_type: Option<String>,
    #[serde(rename = "ssd:ParameterValues", alias = "ParameterValues", default)]
    pub values: Option<ParameterValuesElement>,
    #[serde(rename = "ssd:ParameterMapping", alias = "ParameterMapping", default)]
    pub mapping: Option<IgnoredAny>,
}

#[derive(Debug, Deserialize)]
pub struct ParameterValuesElement {
    #[serde(rename = "ssv:ParameterSet", alias = "ParameterSet", default)]
    pub parameter_set: Option<ParameterSetElement>,
}

#[derive(Debug, Deserialize)]
pub struct ParameterSetElement {
    #[serde(rename = "@name", default)]
    pub name: Option<String>,
    #[serde(rename = "ssv:Parameters", alias = "Parameters", default)]
    pub parameters: Option<ParametersElement>,
}

#[derive(Debug, Deserialize)]
pub struct ParametersElement {
    #[serde(rename = "ssv:Parameter", alias = "Parameter", default)]
    pub parameters: Vec<ParameterElement>,
}

#[derive(Debug, Deserialize)]
pub struct ParameterElement {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "ssv:Real", alias = "Real", default)]
    pub real: Option<ValueElement>,
    #[serde(rename = "ssv:Integer", alias = "Integer", default)]
    pub integer: Option<ValueElement>,
    #[serde(rename = "ssv:Boolean", alias = "Boolean", default)]
    pub boolean: Option<ValueElement>,
    #[serde(rename = "ssv:String", alias = "String", default)]
    pub string: Option<ValueElement>,
    #[serde(rename = "ssv:Enumeration", alias = "Enumeration", default)]
    pub enumeration: Option<ValueElement>,
    /// SSP 2.0: the FMI 3.0 types.
    #[serde(rename = "ssv:Float64", alias = "Float64", default)]
    pub float64: Option<ValueElement>,
    #[serde(rename = "ssv:Float32", alias = "Float32", default)]
    pub float32: Option<ValueElement>,
    #[serde(rename = "ssv:Int8", alias = "Int8", default)]
    pub int8: Option<ValueElement>,
    #[serde(rename = "ssv:UInt8", alias = "UInt8", default)]
    pub uint8: Option<ValueElement>,
    #[serde(rename = "ssv:Int16", alias = "Int16", default)]
    pub int16: Option<ValueElement>,
    #[serde(rename = "ssv:UInt16", alias = "UInt16", default)]
    pub uint16: Option<ValueElement>,
    #[serde(rename = "ssv:Int32", alias = "Int32", default)]
    pub int32: Option<ValueElement>,
    #[serde(rename = "ssv:UInt32", alias = "UInt32", default)]
    pub uint32: Option<ValueElement>,
    #[serde(rename = "ssv:Int64", alias = "Int64", default)]
    pub int64: Option<ValueElement>,
    #[serde(rename = "ssv:UInt64", alias = "UInt64", default)]
    pub uint64: Option<ValueElement>,
}

#[derive(Debug, Deserialize)]
pub struct ValueElement {
    #[serde(rename = "@value")]
    pub value: String,
}

/// One parameter value: its name as written, declared type and value text.
#[derive(Clone, Debug, PartialEq)]
pub struct ParameterValue {
    pub name: String,
    pub ty: VarType,
    pub value: String,
}

impl ParameterElement {
    pub fn value(&self) -> Option<ParameterValue> {
        let integer = [
            &self.int8,
            &self.uint8,
            &self.int16,
            &self.uint16,
            &self.int32,
            &self.uint32,
            &self.int64,
            &self.uint64,
        ];
        let (ty, v) = if let Some(v) = self.real.as_ref().or(self.float64.as_ref()) {
            (VarType::Real, v)
        } else if let Some(v) = &self.float32 {
            (VarType::Real, v)
        } else if let Some(v) = integer.iter().find_map(|t| t.as_ref()) {
            (VarType::Integer, v)
        } else if let Some(v) = &self.integer {
            (VarType::Integer, v)
        } else if let Some(v) = &self.boolean {
            (VarType::Boolean, v)
        } else if let Some(v) = &self.string {
            (VarType::String, v)
        } else if let Some(v) = &self.enumeration {
            (VarType::Enumeration, v)
        } else {
            return None;
        };
        Some(ParameterValue {
            name: self.name.clone(),
            ty,
            value: v.value.clone(),
        })
    }
}

impl ParameterSetElement {
    /// The values; the first parameter without a value element is an error naming it.
    pub fn values(&self) -> Result<Vec<ParameterValue>, MasterError> {
        let mut out = Vec::new();
        for p in self.parameters.iter().flat_map(|p| &p.parameters) {
            out.push(
                p.value()
                    .ok_or_else(|| MasterError::ParameterWithoutValue {
                        name: p.name.clone(),
                    })?,
            );
        }
        Ok(out)
    }
}

/// Parses the text of a `SystemStructure.ssd`.
pub fn parse_ssd(xml: &str) -> Result<SsdDocument, MasterError> {
    serde_xml_rs::from_str(xml).map_err(MasterError::Xml)
}

/// Parses the text of an `.ssv` parameter-values file (root `ssv:ParameterSet`).
pub fn parse_ssv(xml: &str) -> Result<ParameterSetElement, MasterError> {
    serde_xml_rs::from_str(xml).map_err(MasterError::Xml)
}
