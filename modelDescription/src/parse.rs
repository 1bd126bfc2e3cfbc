//! Reading a `modelDescription.xml` (the subset of FMI 2.0 the project's FMUs use).

use std::borrow::Cow;

use serde::Deserialize;
use thiserror::Error;

use crate::{
    Causality, ContinuousState, Initial, ModelExchangeInfo, ModelInfo, Start, ValueType,
    Variability, Variable,
};

#[derive(Debug, Error)]
pub enum ParseError {
    #[error("not a readable FMI 2.0 model description: {0}")]
    Xml(String),
    #[error("fmiVersion is \"{0}\", expected \"2.0\"")]
    Version(String),
    #[error("the model description has neither a <CoSimulation> nor a <ModelExchange> element")]
    NoInterface,
    #[error("ModelStructure/Derivatives: {0}")]
    Derivatives(String),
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
    #[serde(rename = "@numberOfEventIndicators", default)]
    number_of_event_indicators: usize,
    #[serde(rename = "ModelExchange")]
    model_exchange: Option<XmlCoSimulation>,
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
    #[serde(rename = "ModelStructure")]
    model_structure: Option<XmlStructure>,
}

#[derive(Deserialize)]
struct XmlStructure {
    #[serde(rename = "Derivatives")]
    derivatives: Option<XmlUnknowns>,
}

#[derive(Deserialize)]
struct XmlUnknowns {
    #[serde(rename = "Unknown", default)]
    unknowns: Vec<XmlUnknown>,
}

#[derive(Deserialize)]
struct XmlUnknown {
    #[serde(rename = "@index")]
    index: usize,
}

#[derive(Deserialize)]
struct XmlCoSimulation {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: String,
    #[serde(rename = "@canGetAndSetFMUstate", default)]
    can_get_and_set_fmu_state: bool,
    #[serde(rename = "@canSerializeFMUstate", default)]
    can_serialize_fmu_state: bool,
    #[serde(rename = "@providesDirectionalDerivative", default)]
    provides_directional_derivative: bool,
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
    #[serde(rename = "@derivative")]
    derivative: Option<usize>,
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
    let co_simulation = d.co_simulation.is_some();
    let interface = d
        .co_simulation
        .as_ref()
        .or(d.model_exchange.as_ref())
        .ok_or(ParseError::NoInterface)?;
    let (model_identifier, can_get_and_set_fmu_state, can_serialize_fmu_state) = (
        interface.model_identifier.clone(),
        interface.can_get_and_set_fmu_state,
        interface.can_serialize_fmu_state,
    );
    let provides_directional_derivative = d
        .co_simulation
        .as_ref()
        .is_some_and(|cs| cs.provides_directional_derivative);
    let model_exchange = d.model_exchange.map(|me| ModelExchangeInfo {
        model_identifier: Cow::Owned(me.model_identifier),
        provides_directional_derivative: me.provides_directional_derivative,
    });
    let mut derivative_of = Vec::with_capacity(d.model_variables.variables.len());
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
        derivative_of.push(typed.derivative);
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
    let continuous_states = continuous_states(
        &variables,
        &derivative_of,
        d.model_structure.and_then(|s| s.derivatives),
    )?;
    let experiment = d.default_experiment;
    Ok(ModelInfo {
        model_name: Cow::Owned(d.model_name),
        model_identifier: Cow::Owned(model_identifier),
        co_simulation,
        provides_directional_derivative,
        model_exchange,
        number_of_event_indicators: d.number_of_event_indicators,
        continuous_states: Cow::Owned(continuous_states),
        guid: Cow::Owned(d.guid),
        description: Cow::Owned(d.description),
        version: Cow::Owned(d.version),
        can_get_and_set_fmu_state,
        can_serialize_fmu_state,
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

/// The continuous states from `ModelStructure/Derivatives` (1-based `index`) and the
/// `derivative` attributes (1-based index of the state): each listed variable must be a Real
/// declaring the state it is the derivative of, that state a Real, and no state listed twice.
fn continuous_states(
    variables: &[Variable],
    derivative_of: &[Option<usize>],
    derivatives: Option<XmlUnknowns>,
) -> Result<Vec<ContinuousState>, ParseError> {
    let mut states = Vec::new();
    for unknown in derivatives.map(|d| d.unknowns).unwrap_or_default() {
        let err = |problem: String| ParseError::Derivatives(problem);
        let derivative = unknown
            .index
            .checked_sub(1)
            .filter(|&i| i < variables.len())
            .ok_or_else(|| {
                err(format!(
                    "index {} names no variable (1..={})",
                    unknown.index,
                    variables.len()
                ))
            })?;
        let name = &variables[derivative].name;
        let state = derivative_of[derivative]
            .and_then(|i| i.checked_sub(1))
            .filter(|&i| i < variables.len())
            .ok_or_else(|| {
                err(format!(
                    "variable \"{name}\" (index {}) declares no valid derivative=\"state index\"",
                    unknown.index
                ))
            })?;
        if variables[derivative].value_type != ValueType::Real
            || variables[state].value_type != ValueType::Real
        {
            return Err(err(format!(
                "\"{name}\" and its state \"{}\" must both be Real",
                variables[state].name
            )));
        }
        if states.iter().any(|s: &ContinuousState| s.state == state) {
            return Err(err(format!(
                "state \"{}\" has two derivatives",
                variables[state].name
            )));
        }
        states.push(ContinuousState { state, derivative });
    }
    Ok(states)
}
