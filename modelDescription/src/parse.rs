//! Reading a `modelDescription.xml` (the subset of FMI 2.0 the project's FMUs use).

use std::borrow::Cow;

use serde::Deserialize;
use thiserror::Error;

use crate::{Causality, Initial, ModelInfo, Start, ValueType, Variability, Variable};

#[derive(Debug, Error)]
pub enum ParseError {
    #[error("not a readable FMI 2.0 model description: {0}")]
    Xml(String),
    #[error("fmiVersion is \"{0}\", expected \"2.0\"")]
    Version(String),
    #[error("the model description has no <CoSimulation> element")]
    NoCoSimulation,
    #[error("variable \"{name}\": {problem}")]
    Variable { name: String, problem: String },
}

#[derive(Deserialize)]
struct XmlDescription {
    #[serde(rename = "@fmiVersion")]
    fmi_version: String,
    #[serde(rename = "@modelName")]
    model_name: String,
    #[serde(rename = "@guid")]
    guid: String,
    #[serde(rename = "@description", default)]
    description: String,
    #[serde(rename = "@version", default)]
    version: String,
    #[serde(rename = "CoSimulation")]
    co_simulation: Option<XmlCoSimulation>,
    #[serde(rename = "UnitDefinitions")]
    unit_definitions: Option<XmlUnits>,
    #[serde(rename = "LogCategories")]
    log_categories: Option<XmlCategories>,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: Option<XmlExperiment>,
    #[serde(rename = "ModelVariables")]
    model_variables: XmlVariables,
}

#[derive(Deserialize)]
struct XmlCoSimulation {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: String,
    #[serde(rename = "@canGetAndSetFMUstate", default)]
    can_get_and_set_fmu_state: bool,
    #[serde(rename = "@canSerializeFMUstate", default)]
    can_serialize_fmu_state: bool,
}

#[derive(Deserialize)]
struct XmlUnits {
    #[serde(rename = "Unit", default)]
    units: Vec<XmlNamed>,
}

#[derive(Deserialize)]
struct XmlCategories {
    #[serde(rename = "Category", default)]
    categories: Vec<XmlNamed>,
}

#[derive(Deserialize)]
struct XmlNamed {
    #[serde(rename = "@name")]
    name: String,
}

#[derive(Deserialize)]
struct XmlExperiment {
    #[serde(rename = "@stopTime")]
    stop_time: Option<f64>,
    #[serde(rename = "@tolerance")]
    tolerance: Option<f64>,
    #[serde(rename = "@stepSize")]
    step_size: Option<f64>,
}

#[derive(Deserialize)]
struct XmlVariables {
    #[serde(rename = "ScalarVariable", default)]
    variables: Vec<XmlVariable>,
}

#[derive(Deserialize)]
struct XmlVariable {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@causality")]
    causality: Option<String>,
    #[serde(rename = "@variability")]
    variability: Option<String>,
    #[serde(rename = "@initial")]
    initial: Option<String>,
    #[serde(rename = "@description", default)]
    description: String,
    #[serde(rename = "Real")]
    real: Option<XmlTyped>,
    #[serde(rename = "Integer")]
    integer: Option<XmlTyped>,
    #[serde(rename = "Boolean")]
    boolean: Option<XmlTyped>,
    #[serde(rename = "String")]
    string: Option<XmlTyped>,
}

#[derive(Deserialize)]
struct XmlTyped {
    #[serde(rename = "@start")]
    start: Option<String>,
    #[serde(rename = "@min")]
    min: Option<f64>,
    #[serde(rename = "@max")]
    max: Option<f64>,
    #[serde(rename = "@unit")]
    unit: Option<String>,
}

fn variable_error(name: &str, problem: impl Into<String>) -> ParseError {
    ParseError::Variable {
        name: name.to_string(),
        problem: problem.into(),
    }
}

fn causality(name: &str, s: Option<&str>) -> Result<Causality, ParseError> {
    Ok(match s.unwrap_or("local") {
        "parameter" => Causality::Parameter,
        "calculatedParameter" => Causality::CalculatedParameter,
        "input" => Causality::Input,
        "output" => Causality::Output,
        "local" => Causality::Local,
        "independent" => Causality::Independent,
        other => {
            return Err(variable_error(
                name,
                format!("unknown causality \"{other}\""),
            ))
        }
    })
}

fn variability(name: &str, s: Option<&str>) -> Result<Variability, ParseError> {
    Ok(match s.unwrap_or("continuous") {
        "constant" => Variability::Constant,
        "fixed" => Variability::Fixed,
        "tunable" => Variability::Tunable,
        "discrete" => Variability::Discrete,
        "continuous" => Variability::Continuous,
        other => {
            return Err(variable_error(
                name,
                format!("unknown variability \"{other}\""),
            ))
        }
    })
}

/// `initial`, with the defaults of FMI 2.0 section 2.2.7 where it is absent.
fn initial(
    name: &str,
    s: Option<&str>,
    c: Causality,
    v: Variability,
) -> Result<Initial, ParseError> {
    match s {
        Some("exact") => Ok(Initial::Exact),
        Some("approx") => Ok(Initial::Approx),
        Some("calculated") => Ok(Initial::Calculated),
        Some(other) => Err(variable_error(name, format!("unknown initial \"{other}\""))),
        None => Ok(match (c, v) {
            (Causality::Input | Causality::Independent, _) => Initial::Unset,
            (_, Variability::Constant) | (Causality::Parameter, _) => Initial::Exact,
            (Causality::CalculatedParameter, _) => Initial::Calculated,
            _ => Initial::Calculated,
        }),
    }
}

/// Parses a model description.
pub fn parse(xml: &str) -> Result<ModelInfo, ParseError> {
    let d: XmlDescription =
        serde_xml_rs::from_str(xml).map_err(|e| ParseError::Xml(e.to_string()))?;
    if d.fmi_version != "2.0" {
        return Err(ParseError::Version(d.fmi_version));
    }
    let cs = d.co_simulation.ok_or(ParseError::NoCoSimulation)?;
    let mut variables = Vec::with_capacity(d.model_variables.variables.len());
    for v in d.model_variables.variables {
        let c = causality(&v.name, v.causality.as_deref())?;
        let var = variability(&v.name, v.variability.as_deref())?;
        let init = initial(&v.name, v.initial.as_deref(), c, var)?;
        let (value_type, typed) = match (v.real, v.integer, v.boolean, v.string) {
            (Some(t), None, None, None) => (ValueType::Real, t),
            (None, Some(t), None, None) => (ValueType::Integer, t),
            (None, None, Some(t), None) => (ValueType::Boolean, t),
            (None, None, None, Some(t)) => (ValueType::String, t),
            _ => {
                return Err(variable_error(
                    &v.name,
                    "needs exactly one of Real, Integer, Boolean, String",
                ))
            }
        };
        let start = match (&typed.start, value_type) {
            (None, _) => Start::None,
            (Some(s), ValueType::Real) => {
                Start::Real(s.trim().parse().map_err(|_| {
                    variable_error(&v.name, format!("start \"{s}\" is not a number"))
                })?)
            }
            (Some(s), ValueType::Integer) => Start::Integer(s.trim().parse().map_err(|_| {
                variable_error(&v.name, format!("start \"{s}\" is not an integer"))
            })?),
            (Some(s), ValueType::Boolean) => Start::Boolean(match s.trim() {
                "true" | "1" => true,
                "false" | "0" => false,
                _ => {
                    return Err(variable_error(
                        &v.name,
                        format!("start \"{s}\" is not a Boolean"),
                    ))
                }
            }),
            (Some(s), ValueType::String) => Start::String(Cow::Owned(s.clone())),
        };
        variables.push(Variable {
            name: Cow::Owned(v.name),
            value_reference: v.value_reference,
            value_type,
            causality: c,
            variability: var,
            initial: init,
            start,
            min: typed.min,
            max: typed.max,
            unit: typed.unit.map(Cow::Owned),
            description: Cow::Owned(v.description),
        });
    }
    for (i, a) in variables.iter().enumerate() {
        if variables[..i].iter().any(|b| b.name == a.name) {
            return Err(variable_error(&a.name, "declared twice"));
        }
        if variables[..i]
            .iter()
            .any(|b| b.value_type == a.value_type && b.value_reference == a.value_reference)
        {
            return Err(variable_error(
                &a.name,
                format!("value reference {} is used twice", a.value_reference),
            ));
        }
    }
    let experiment = d.default_experiment;
    Ok(ModelInfo {
        model_name: Cow::Owned(d.model_name),
        model_identifier: Cow::Owned(cs.model_identifier),
        guid: Cow::Owned(d.guid),
        description: Cow::Owned(d.description),
        version: Cow::Owned(d.version),
        can_get_and_set_fmu_state: cs.can_get_and_set_fmu_state,
        can_serialize_fmu_state: cs.can_serialize_fmu_state,
        default_step_size: experiment.as_ref().and_then(|e| e.step_size),
        default_stop_time: experiment.as_ref().and_then(|e| e.stop_time),
        default_tolerance: experiment.as_ref().and_then(|e| e.tolerance),
        log_categories: Cow::Owned(
            d.log_categories
                .map(|c| {
                    c.categories
                        .into_iter()
                        .map(|c| Cow::Owned(c.name))
                        .collect()
                })
                .unwrap_or_default(),
        ),
        units: Cow::Owned(
            d.unit_definitions
                .map(|u| u.units.into_iter().map(|u| Cow::Owned(u.name)).collect())
                .unwrap_or_default(),
        ),
        variables: Cow::Owned(variables),
    })
}
