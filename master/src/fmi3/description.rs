//! Reading an FMI 3.0 `modelDescription.xml` with `serde-xml-rs` (as the SSP readers do) into
//! the master's [`Variable`]s: Float64, Float32, Int8 .. UInt64, Boolean, String, Binary and
//! Enumeration variables, arrays (`<Dimension start=.../>` or `valueReference=...`), units
//! (direct or through a declared type), the interfaces' capabilities, the model structure's
//! outputs, continuous-state derivatives and event indicators.
//!
//! What must hold: a description this master cannot run is refused here with a message
//! naming the variable and what is not supported (Clock variables, a dimension naming no
//! integer structural parameter or constant, an array larger than [`MAX_ELEMENTS`]); every
//! other detail it does not use is ignored. Derivatives are given as FMI 2.0 gives them (the
//! 1-based index of the state variable), so the rest of the master reads both versions alike.

use fmi::fmi2::schema::{Causality, Initial, Variability};
use serde::de::IgnoredAny;
use serde::Deserialize;

use crate::variable::{default_initial, Dimension, Fmi3Detail, Fmi3Type, Variable};

/// The most elements one array variable may have (a hostile description could declare
/// 2^64; the master allocates buffers of this size).
pub const MAX_ELEMENTS: usize = 1 << 20;

#[derive(Debug, Deserialize)]
struct Root {
    #[serde(rename = "@modelName")]
    model_name: String,
    #[serde(rename = "@instantiationToken")]
    instantiation_token: String,
    #[serde(rename = "CoSimulation", default)]
    co_simulation: Option<InterfaceElement>,
    #[serde(rename = "ModelExchange", default)]
    model_exchange: Option<InterfaceElement>,
    #[serde(rename = "ScheduledExecution", default)]
    scheduled_execution: Option<IgnoredAny>,
    #[serde(rename = "TypeDefinitions", default)]
    type_definitions: Option<TypeDefinitions>,
    #[serde(rename = "DefaultExperiment", default)]
    default_experiment: Option<DefaultExperiment>,
    #[serde(rename = "ModelVariables", default)]
    model_variables: Option<ModelVariables>,
    #[serde(rename = "ModelStructure", default)]
    model_structure: Option<ModelStructure>,
}

#[derive(Debug, Default, Deserialize)]
struct InterfaceElement {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: String,
    #[serde(rename = "@canHandleVariableCommunicationStepSize", default)]
    can_handle_variable_communication_step_size: Option<bool>,
    #[serde(rename = "@canGetAndSetFMUState", default)]
    can_get_and_set_fmu_state: Option<bool>,
    #[serde(rename = "@needsCompletedIntegratorStep", default)]
    needs_completed_integrator_step: Option<bool>,
    #[serde(rename = "@hasEventMode", default)]
    has_event_mode: Option<bool>,
    #[serde(rename = "@mightReturnEarlyFromDoStep", default)]
    might_return_early_from_do_step: Option<bool>,
    #[serde(rename = "@fixedInternalStepSize", default)]
    fixed_internal_step_size: Option<f64>,
}

#[derive(Debug, Deserialize)]
struct DefaultExperiment {
    #[serde(rename = "@startTime", default)]
    start_time: Option<f64>,
    #[serde(rename = "@stopTime", default)]
    stop_time: Option<f64>,
    #[serde(rename = "@tolerance", default)]
    tolerance: Option<f64>,
    #[serde(rename = "@stepSize", default)]
    step_size: Option<f64>,
}

#[derive(Debug, Deserialize)]
struct TypeDefinitions {
    #[serde(rename = "#content", default)]
    items: Vec<TypeDefinition>,
}

#[derive(Debug, Deserialize)]
struct TypeDefinition {
    #[serde(rename = "@name", default)]
    name: String,
    #[serde(rename = "@unit", default)]
    unit: Option<String>,
}

#[derive(Debug, Deserialize)]
struct ModelVariables {
    #[serde(rename = "#content", default)]
    items: Vec<VariableItem>,
}

#[derive(Debug, Deserialize)]
enum VariableItem {
    Float64(VariableElement),
    Float32(VariableElement),
    Int8(VariableElement),
    UInt8(VariableElement),
    Int16(VariableElement),
    UInt16(VariableElement),
    Int32(VariableElement),
    UInt32(VariableElement),
    Int64(VariableElement),
    UInt64(VariableElement),
    Boolean(VariableElement),
    String(VariableElement),
    Binary(VariableElement),
    Enumeration(VariableElement),
    Clock(VariableElement),
    #[serde(other)]
    Other,
}

#[derive(Debug, Deserialize)]
struct VariableElement {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@causality", default)]
    causality: Option<String>,
    #[serde(rename = "@variability", default)]
    variability: Option<String>,
    #[serde(rename = "@initial", default)]
    initial: Option<String>,
    #[serde(rename = "@start", default)]
    start: Option<String>,
    #[serde(rename = "@declaredType", default)]
    declared_type: Option<String>,
    #[serde(rename = "@unit", default)]
    unit: Option<String>,
    #[serde(rename = "@derivative", default)]
    derivative: Option<u32>,
    #[serde(rename = "Dimension", default)]
    dimensions: Vec<DimensionElement>,
    /// String and Binary start values.
    #[serde(rename = "Start", default)]
    starts: Vec<StartElement>,
    /// Other names of the same variable (FMI 3.0 aliases).
    #[serde(rename = "Alias", default)]
    aliases: Vec<AliasElement>,
}

#[derive(Debug, Deserialize)]
struct AliasElement {
    #[serde(rename = "@name")]
    name: String,
}

#[derive(Debug, Deserialize)]
struct DimensionElement {
    #[serde(rename = "@start", default)]
    start: Option<u64>,
    #[serde(rename = "@valueReference", default)]
    value_reference: Option<u32>,
}

#[derive(Debug, Deserialize)]
struct StartElement {
    #[serde(rename = "@value")]
    value: String,
}

#[derive(Debug, Deserialize)]
struct ModelStructure {
    #[serde(rename = "#content", default)]
    items: Vec<StructureItem>,
}

#[derive(Debug, Deserialize)]
enum StructureItem {
    Output(Unknown),
    ContinuousStateDerivative(Unknown),
    EventIndicator(Unknown),
    #[serde(other)]
    Other,
}

#[derive(Debug, Deserialize)]
struct Unknown {
    #[serde(rename = "@valueReference")]
    value_reference: u32,
}

/// What one interface declares.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct InterfaceInfo {
    pub model_identifier: String,
    pub can_handle_variable_step: bool,
    pub can_get_and_set_fmu_state: bool,
    pub needs_completed_integrator_step: bool,
    pub has_event_mode: bool,
    pub might_return_early: bool,
    /// Co-Simulation: `fixedInternalStepSize` (fmpy's default communication step).
    pub fixed_internal_step: Option<f64>,
}

/// An FMI 3.0 model description as the master uses it.
#[derive(Clone, Debug)]
pub struct Description {
    pub model_name: String,
    pub instantiation_token: String,
    pub co_simulation: Option<InterfaceInfo>,
    pub model_exchange: Option<InterfaceInfo>,
    pub variables: Vec<Variable>,
    /// The variables' start values as written (array elements separated by spaces), by index.
    pub starts: Vec<Option<String>>,
    /// 1-based indices (into `variables`) of the continuous-state derivatives.
    pub derivatives: Vec<u32>,
    /// Elements of all derivatives (arrays count their elements).
    pub number_of_states: usize,
    /// Elements of all event indicators.
    pub number_of_event_indicators: usize,
    pub default_start: Option<f64>,
    pub default_stop: Option<f64>,
    pub default_tolerance: Option<f64>,
    pub default_step: Option<f64>,
}

fn interface(e: &InterfaceElement, model_exchange: bool) -> InterfaceInfo {
    InterfaceInfo {
        model_identifier: e.model_identifier.clone(),
        // The host chooses its own steps in Model Exchange.
        can_handle_variable_step: model_exchange
            || e.can_handle_variable_communication_step_size == Some(true),
        can_get_and_set_fmu_state: e.can_get_and_set_fmu_state == Some(true),
        needs_completed_integrator_step: e.needs_completed_integrator_step == Some(true),
        has_event_mode: e.has_event_mode == Some(true),
        might_return_early: e.might_return_early_from_do_step == Some(true),
        fixed_internal_step: e.fixed_internal_step_size,
    }
}

/// Parses `xml`; the error is a message for [`crate::MasterError::BadModelDescription`].
pub fn parse(xml: &str) -> Result<Description, String> {
    let root: Root = serde_xml_rs::from_str(xml)
        .map_err(|e| format!("modelDescription.xml cannot be read as FMI 3.0 ({e})"))?;
    if root.scheduled_execution.is_some()
        && root.co_simulation.is_none()
        && root.model_exchange.is_none()
    {
        return Err("it supports only Scheduled Execution, which the master does not run".into());
    }
    let units: Vec<(String, Option<String>)> = root
        .type_definitions
        .iter()
        .flat_map(|t| &t.items)
        .map(|t| (t.name.clone(), t.unit.clone()))
        .collect();
    let items: Vec<(Fmi3Type, VariableElement)> = root
        .model_variables
        .map(|m| m.items)
        .unwrap_or_default()
        .into_iter()
        .filter_map(|item| {
            use Fmi3Type as T;
            Some(match item {
                VariableItem::Float64(v) => Ok((T::Float64, v)),
                VariableItem::Float32(v) => Ok((T::Float32, v)),
                VariableItem::Int8(v) => Ok((T::Int8, v)),
                VariableItem::UInt8(v) => Ok((T::UInt8, v)),
                VariableItem::Int16(v) => Ok((T::Int16, v)),
                VariableItem::UInt16(v) => Ok((T::UInt16, v)),
                VariableItem::Int32(v) => Ok((T::Int32, v)),
                VariableItem::UInt32(v) => Ok((T::UInt32, v)),
                VariableItem::Int64(v) => Ok((T::Int64, v)),
                VariableItem::UInt64(v) => Ok((T::UInt64, v)),
                VariableItem::Boolean(v) => Ok((T::Boolean, v)),
                VariableItem::String(v) => Ok((T::String, v)),
                VariableItem::Binary(v) => Ok((T::Binary, v)),
                VariableItem::Enumeration(v) => Ok((T::Enumeration, v)),
                VariableItem::Clock(v) => Err(v.name),
                VariableItem::Other => return None,
            })
        })
        .collect::<Result<_, String>>()
        .map_err(|name| {
            format!(
                "variable \"{name}\" is a Clock: clocked FMUs (clocks, Scheduled Execution) are \
                 not supported by the master"
            )
        })?;

    let mut variables = Vec::with_capacity(items.len());
    let mut starts = Vec::with_capacity(items.len());
    for (ty, v) in &items {
        let causality_text = v.causality.clone().filter(|t| !t.is_empty());
        let structural = causality_text.as_deref() == Some("structuralParameter");
        let causality = match causality_text.as_deref() {
            None => Causality::Local,
            Some("structuralParameter") => Causality::Parameter,
            Some(c) => c
                .parse()
                .map_err(|_| format!("variable \"{}\" has an unknown causality \"{c}\"", v.name))?,
        };
        let variability = match v.variability.as_deref() {
            Some(s) => s.parse().map_err(|_| {
                format!("variable \"{}\" has an unknown variability \"{s}\"", v.name)
            })?,
            // FMI 3.0: continuous for floats, discrete for the others.
            None if matches!(ty, Fmi3Type::Float64 | Fmi3Type::Float32) => Variability::Continuous,
            None => Variability::Discrete,
        };
        let initial: Option<Initial> = match v.initial.as_deref() {
            Some(s) => {
                Some(s.parse().map_err(|_| {
                    format!("variable \"{}\" has an unknown initial \"{s}\"", v.name)
                })?)
            }
            None => default_initial(&v.name, &causality, variability).map_err(|e| e.to_string())?,
        };
        let unit = v.unit.clone().or_else(|| {
            let declared = v.declared_type.as_deref()?;
            units
                .iter()
                .find(|(n, _)| n == declared)
                .and_then(|(_, u)| u.clone())
        });
        let dimensions = v
            .dimensions
            .iter()
            .map(|d| match (d.start, d.value_reference) {
                (Some(n), None) => Ok(Dimension::Fixed(n)),
                (None, Some(vr)) => Ok(Dimension::Variable(vr)),
                _ => Err(format!(
                    "variable \"{}\": a <Dimension> must have either start or valueReference",
                    v.name
                )),
            })
            .collect::<Result<Vec<_>, _>>()?;
        let start = match ty {
            Fmi3Type::String | Fmi3Type::Binary if !v.starts.is_empty() => Some(
                v.starts
                    .iter()
                    .map(|s| s.value.clone())
                    .collect::<Vec<_>>()
                    .join(" "),
            ),
            _ => v.start.clone(),
        };
        starts.push(start);
        variables.push(Variable {
            name: v.name.clone(),
            vr: v.value_reference,
            ty: ty.var_type(),
            causality,
            variability,
            initial,
            derivative_of: None,
            fmi3: Some(Box::new(Fmi3Detail {
                ty: *ty,
                dimensions,
                shape: Vec::new(),
                unit,
                structural,
            })),
        });
    }
    resolve_shapes(&mut variables, &starts)?;
    // derivative="vr" -> the 1-based index of that state, as FMI 2.0 writes it.
    for (k, (_, v)) in items.iter().enumerate() {
        if let Some(vr) = v.derivative {
            let state = variables.iter().position(|s| s.vr == vr).ok_or_else(|| {
                format!(
                    "variable \"{}\" is the derivative of value reference {vr}, which no \
                         variable has",
                    v.name
                )
            })?;
            variables[k].derivative_of = Some(state as u32 + 1);
        }
    }
    // An alias is one more variable of the same value reference, right after its original
    // (as fmpy lists it); derivatives keep pointing at the originals.
    if items.iter().any(|(_, v)| !v.aliases.is_empty()) {
        let mut with_aliases = Vec::with_capacity(variables.len());
        let mut starts_with = Vec::with_capacity(variables.len());
        let mut new_index = vec![0u32; variables.len()];
        for (k, v) in variables.iter().enumerate() {
            new_index[k] = with_aliases.len() as u32 + 1;
            with_aliases.push(v.clone());
            starts_with.push(starts[k].clone());
            for a in &items[k].1.aliases {
                let mut alias = v.clone();
                alias.name = a.name.clone();
                alias.derivative_of = None;
                with_aliases.push(alias);
                starts_with.push(starts[k].clone());
            }
        }
        for v in &mut with_aliases {
            if let Some(state) = v.derivative_of {
                v.derivative_of = Some(new_index[state as usize - 1]);
            }
        }
        variables = with_aliases;
        starts = starts_with;
    }
    let index_of = |vr: u32, role: &str| {
        variables
            .iter()
            .position(|v| v.vr == vr)
            .ok_or_else(|| format!("ModelStructure: {role} value reference {vr} names no variable"))
    };
    let mut derivatives = Vec::new();
    let (mut number_of_states, mut number_of_event_indicators) = (0, 0);
    for item in root.model_structure.iter().flat_map(|m| &m.items) {
        match item {
            StructureItem::ContinuousStateDerivative(u) => {
                let k = index_of(u.value_reference, "ContinuousStateDerivative")?;
                derivatives.push(k as u32 + 1);
                number_of_states += variables[k].count();
            }
            StructureItem::EventIndicator(u) => {
                let k = index_of(u.value_reference, "EventIndicator")?;
                number_of_event_indicators += variables[k].count();
            }
            StructureItem::Output(u) => {
                index_of(u.value_reference, "Output")?;
            }
            StructureItem::Other => {}
        }
    }
    let de = root.default_experiment.as_ref();
    Ok(Description {
        model_name: root.model_name,
        instantiation_token: root.instantiation_token,
        co_simulation: root.co_simulation.as_ref().map(|e| interface(e, false)),
        model_exchange: root.model_exchange.as_ref().map(|e| interface(e, true)),
        variables,
        starts,
        derivatives,
        number_of_states,
        number_of_event_indicators,
        default_start: de.and_then(|d| d.start_time),
        default_stop: de.and_then(|d| d.stop_time),
        default_tolerance: de.and_then(|d| d.tolerance),
        default_step: de.and_then(|d| d.step_size),
    })
}

/// Each array's shape from its dimensions: fixed sizes, or the start value of the integer
/// variable a dimension names (a structural parameter or constant).
fn resolve_shapes(variables: &mut [Variable], starts: &[Option<String>]) -> Result<(), String> {
    let mut shapes = Vec::with_capacity(variables.len());
    for v in variables.iter() {
        let Some(detail) = &v.fmi3 else {
            shapes.push(Vec::new());
            continue;
        };
        let mut shape = Vec::with_capacity(detail.dimensions.len());
        for d in &detail.dimensions {
            let size = match *d {
                Dimension::Fixed(n) => n,
                Dimension::Variable(vr) => {
                    let k = variables.iter().position(|s| s.vr == vr).ok_or_else(|| {
                        format!(
                            "variable \"{}\": its dimension names value reference {vr}, which \
                             no variable has",
                            v.name
                        )
                    })?;
                    let size_var = &variables[k];
                    let integer = size_var
                        .fmi3
                        .as_ref()
                        .is_some_and(|s| s.ty.integer_range().is_some() && s.dimensions.is_empty());
                    let fixed = size_var.fmi3.as_ref().is_some_and(|s| s.structural)
                        || size_var.variability == Variability::Constant;
                    if !integer || !fixed {
                        return Err(format!(
                            "variable \"{}\": its dimension names \"{}\", which is not a scalar \
                             integer structural parameter or constant",
                            v.name, size_var.name
                        ));
                    }
                    starts[k]
                        .as_deref()
                        .and_then(|s| s.trim().parse::<u64>().ok())
                        .ok_or_else(|| {
                            format!(
                                "variable \"{}\": its dimension \"{}\" has no non-negative \
                                 start value",
                                v.name, size_var.name
                            )
                        })?
                }
            };
            shape.push(size as usize);
        }
        let count = shape
            .iter()
            .try_fold(1usize, |acc, &n| acc.checked_mul(n))
            .filter(|&n| n <= MAX_ELEMENTS)
            .ok_or_else(|| {
                format!(
                    "variable \"{}\" has more than {MAX_ELEMENTS} elements ({shape:?})",
                    v.name
                )
            })?;
        let _ = count;
        shapes.push(shape);
    }
    for (v, shape) in variables.iter_mut().zip(shapes) {
        if let Some(d) = &mut v.fmi3 {
            d.shape = shape;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="S" instantiationToken="{x}">
  <ModelExchange modelIdentifier="S" canGetAndSetFMUState="true"/>
  <CoSimulation modelIdentifier="S" canHandleVariableCommunicationStepSize="true" hasEventMode="true"/>
  <UnitDefinitions><Unit name="m"><BaseUnit m="1"/></Unit></UnitDefinitions>
  <TypeDefinitions><Float64Type name="Position" unit="m"/></TypeDefinitions>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.5"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <UInt64 name="n" valueReference="2" causality="structuralParameter" variability="fixed" start="2"/>
    <Float64 name="x" valueReference="11" causality="output" declaredType="Position">
      <Dimension valueReference="2"/>
    </Float64>
    <Float64 name="der(x)" valueReference="12" derivative="11"><Dimension valueReference="2"/></Float64>
    <Int8 name="k" valueReference="3" causality="input" start="-3"/>
    <Binary name="b" valueReference="4" causality="parameter" variability="fixed"><Start value="0a0b"/></Binary>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="11"/>
    <ContinuousStateDerivative valueReference="12"/>
    <InitialUnknown valueReference="11"/>
    <EventIndicator valueReference="11"/>
  </ModelStructure>
</fmiModelDescription>"#;

    #[test]
    fn variables_arrays_units_and_structure_are_read() {
        let d = parse(XML).unwrap();
        assert_eq!(d.model_name, "S");
        assert_eq!(d.variables.len(), 6);
        let x = &d.variables[2];
        assert_eq!(x.count(), 2);
        assert_eq!(x.fmi3.as_ref().unwrap().unit.as_deref(), Some("m"));
        assert_eq!(d.variables[3].derivative_of, Some(3));
        assert_eq!(d.derivatives, [4]);
        assert_eq!((d.number_of_states, d.number_of_event_indicators), (2, 2));
        assert!(d.variables[1].fmi3.as_ref().unwrap().structural);
        assert_eq!(d.variables[1].causality, Causality::Parameter);
        assert_eq!(d.variables[4].variability, Variability::Discrete);
        assert_eq!(d.starts[5].as_deref(), Some("0a0b"));
        assert!(d.co_simulation.as_ref().unwrap().has_event_mode);
        assert_eq!(d.default_step, Some(0.5));
    }

    #[test]
    fn clocks_bad_dimensions_and_huge_arrays_are_refused() {
        let clock = XML.replace(
            r#"<Int8 name="k""#,
            r#"<Clock name="c" valueReference="9" causality="input"/><Int8 name="k""#,
        );
        assert!(parse(&clock).unwrap_err().contains("Clock"));
        let unknown = XML.replace(
            r#"<Dimension valueReference="2"/>"#,
            r#"<Dimension valueReference="99"/>"#,
        );
        assert!(parse(&unknown).unwrap_err().contains("99"));
        let huge = XML.replace(r#"start="2"/>"#, r#"start="18446744073709551615"/>"#);
        assert!(parse(&huge).unwrap_err().contains("elements"));
        assert!(parse("<fmiModelDescription").is_err());
    }
}
