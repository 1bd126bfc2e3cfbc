//! The FMI 3.0 model description, derived from the hand-written FMI 2.0 one: the one source
//! stays the FMI 2.0 XML, and each FMU crate's build script writes the FMI 3.0 text beside its
//! generated tables ([`crate::codegen::generate_for_build`]; the generated module's `XML3`).
//!
//! What the derivation does, and why:
//!
//! - **value references**: FMI 3.0 wants them unique across all types (FMI 2.0 only within a
//!   type, and the trackers use 0 for a Real, a Boolean and a String), so each type keeps its
//!   FMI 2.0 reference shifted into its own range ([`value_reference`], decoded by
//!   [`decode`]): Float64 as it was, Int32 + 100 000, Boolean + 200 000, String + 300 000;
//!   the variables only FMI 3.0 has sit above: the event indicators (Model Exchange declares
//!   them as variables) at 400 000 + i, the independent variable `time` at 500 000;
//! - **types**: Real becomes Float64 (with its unit, min, max), Integer Int32, Boolean and
//!   String keep their names (a String's start is a `<Start value=""/>` element);
//! - **structure**: `ModelStructure` lists value references instead of indices
//!   (`Output`, `ContinuousStateDerivative`, `InitialUnknown`, `EventIndicator`), and a
//!   derivative's `derivative` attribute is its state's value reference;
//! - **capabilities**: `canGetAndSetFMUState`, `canSerializeFMUState` and
//!   `providesDirectionalDerivatives` as the FMI 2.0 interface declares them;
//!   `providesAdjointDerivatives` wherever directional ones are (the export layer computes
//!   `vᵀJ` from the same exact derivatives); the instantiation token is the GUID.
//!
//! What must hold: the derived text is a valid FMI 3.0 description (`fmpy validate`, tests in
//! `tests/python`), every FMI 2.0 variable appears once with its name, causality,
//! variability, initial, start, unit and range, and [`decode`] inverts [`value_reference`].

use std::fmt::Write;

use serde::Deserialize;
use thiserror::Error;

use crate::{Causality, Initial, ModelInfo, ParseError, Start, ValueType, Variability, Variable};

/// The first FMI 3.0 value reference of each type's range (an FMI 2.0 reference must be
/// below [`RANGE`]).
pub const INTEGER_BASE: u32 = 100_000;
pub const BOOLEAN_BASE: u32 = 200_000;
pub const STRING_BASE: u32 = 300_000;
/// Event indicator `i` (0-based) is the Float64 variable `EVENT_INDICATOR_BASE + i`.
pub const EVENT_INDICATOR_BASE: u32 = 400_000;
/// The independent variable `time`.
pub const TIME: u32 = 500_000;
/// The size of each range.
pub const RANGE: u32 = 100_000;

/// What an FMI 3.0 value reference names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reference {
    /// A variable of the FMI 2.0 description: its type and FMI 2.0 value reference.
    Variable(ValueType, u32),
    /// Model Exchange event indicator `i` (0-based).
    EventIndicator(usize),
    /// The independent variable.
    Time,
}

/// The FMI 3.0 value reference of the FMI 2.0 variable `(value_type, vr)` (`vr < RANGE`).
pub const fn value_reference(value_type: ValueType, vr: u32) -> u32 {
    match value_type {
        ValueType::Real => vr,
        ValueType::Integer => INTEGER_BASE + vr,
        ValueType::Boolean => BOOLEAN_BASE + vr,
        ValueType::String => STRING_BASE + vr,
    }
}

/// What the FMI 3.0 value reference `vr` names, by its range alone (whether a variable of
/// the description has it is the caller's to check).
pub const fn decode(vr: u32) -> Option<Reference> {
    Some(match vr / RANGE {
        0 => Reference::Variable(ValueType::Real, vr),
        1 => Reference::Variable(ValueType::Integer, vr - INTEGER_BASE),
        2 => Reference::Variable(ValueType::Boolean, vr - BOOLEAN_BASE),
        3 => Reference::Variable(ValueType::String, vr - STRING_BASE),
        4 => Reference::EventIndicator((vr - EVENT_INDICATOR_BASE) as usize),
        _ if vr == TIME => Reference::Time,
        _ => return None,
    })
}

/// Why no FMI 3.0 description could be derived.
#[derive(Debug, Error)]
pub enum Fmi3Error {
    #[error(transparent)]
    Parse(#[from] ParseError),
    #[error("not a readable FMI 2.0 model description: {0}")]
    Xml(String),
    #[error("variable \"{name}\": value reference {vr} is not below {RANGE}, the size of a type's FMI 3.0 range")]
    ValueReference { name: String, vr: u32 },
    #[error("ModelStructure: index {0} names no variable")]
    Index(usize),
    #[error("{0} event indicators: more than a range holds")]
    EventIndicators(usize),
}

// What the FMI 2.0 text holds beyond `ModelInfo` (parsed again here, so that `ModelInfo`
// stays what an FMU implementation needs).
#[derive(Deserialize)]
struct Extra {
    #[serde(rename = "@author", default)]
    author: String,
    #[serde(rename = "@generationTool", default)]
    generation_tool: String,
    #[serde(rename = "@variableNamingConvention", default)]
    variable_naming_convention: String,
    #[serde(rename = "UnitDefinitions")]
    unit_definitions: Option<Units>,
    #[serde(rename = "LogCategories")]
    log_categories: Option<Categories>,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: Option<Experiment>,
    #[serde(rename = "ModelStructure")]
    model_structure: Option<Structure>,
}

#[derive(Deserialize)]
struct Units {
    #[serde(rename = "Unit", default)]
    units: Vec<Unit>,
}

#[derive(Deserialize)]
struct Unit {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "BaseUnit")]
    base: Option<BaseUnit>,
}

/// The SI exponents, factor and offset of a `BaseUnit`, as written.
#[derive(Deserialize)]
struct BaseUnit {
    #[serde(rename = "@kg")]
    kg: Option<String>,
    #[serde(rename = "@m")]
    m: Option<String>,
    #[serde(rename = "@s")]
    s: Option<String>,
    #[serde(rename = "@A")]
    a: Option<String>,
    #[serde(rename = "@K")]
    k: Option<String>,
    #[serde(rename = "@mol")]
    mol: Option<String>,
    #[serde(rename = "@cd")]
    cd: Option<String>,
    #[serde(rename = "@rad")]
    rad: Option<String>,
    #[serde(rename = "@factor")]
    factor: Option<String>,
    #[serde(rename = "@offset")]
    offset: Option<String>,
}

#[derive(Deserialize)]
struct Categories {
    #[serde(rename = "Category", default)]
    categories: Vec<Category>,
}

#[derive(Deserialize)]
struct Category {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@description")]
    description: Option<String>,
}

#[derive(Deserialize)]
struct Experiment {
    #[serde(rename = "@startTime")]
    start_time: Option<f64>,
}

#[derive(Deserialize)]
struct Structure {
    #[serde(rename = "Outputs")]
    outputs: Option<Unknowns>,
    #[serde(rename = "InitialUnknowns")]
    initial_unknowns: Option<Unknowns>,
}

#[derive(Deserialize)]
struct Unknowns {
    #[serde(rename = "Unknown", default)]
    unknowns: Vec<IndexRef>,
}

#[derive(Deserialize)]
struct IndexRef {
    #[serde(rename = "@index")]
    index: usize,
}

/// `s` escaped for an XML attribute value.
fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\n' => out.push_str("&#10;"),
            c => out.push(c),
        }
    }
    out
}

/// ` name="value"` with the value escaped.
fn attr(name: &str, value: &str) -> String {
    format!(" {name}=\"{}\"", escape(value))
}

fn causality_name(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
        Causality::Independent => "independent",
    }
}

fn variability_name(v: Variability) -> &'static str {
    match v {
        Variability::Constant => "constant",
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

fn initial_name(i: Initial) -> Option<&'static str> {
    match i {
        Initial::Exact => Some("exact"),
        Initial::Approx => Some("approx"),
        Initial::Calculated => Some("calculated"),
        Initial::Unset => None,
    }
}

/// The FMI 3.0 reference of `md.variables[index]`.
fn reference_of(md: &ModelInfo, index: usize) -> u32 {
    let v = &md.variables[index];
    value_reference(v.value_type, v.value_reference)
}

/// One variable's element; `derivative_of` is the FMI 3.0 reference of the state a
/// derivative is of.
fn write_variable(w: &mut String, v: &Variable, derivative_of: Option<u32>) {
    let element = match v.value_type {
        ValueType::Real => "Float64",
        ValueType::Integer => "Int32",
        ValueType::Boolean => "Boolean",
        ValueType::String => "String",
    };
    let mut a = attr("name", &v.name);
    write!(
        a,
        " valueReference=\"{}\"",
        value_reference(v.value_type, v.value_reference)
    )
    .unwrap();
    if !v.description.is_empty() {
        a.push_str(&attr("description", &v.description));
    }
    a.push_str(&attr("causality", causality_name(v.causality)));
    a.push_str(&attr("variability", variability_name(v.variability)));
    if let Some(initial) = initial_name(v.initial) {
        a.push_str(&attr("initial", initial));
    }
    if let Some(unit) = &v.unit {
        a.push_str(&attr("unit", unit));
    }
    // An Int32's bounds are integers (parsed as f64 from integer text, so exact).
    let bound = |x: f64| match v.value_type {
        ValueType::Integer => format!("{}", x as i64),
        _ => format!("{x:?}"),
    };
    if let Some(min) = v.min {
        write!(a, " min=\"{}\"", bound(min)).unwrap();
    }
    if let Some(max) = v.max {
        write!(a, " max=\"{}\"", bound(max)).unwrap();
    }
    if let Some(state) = derivative_of {
        write!(a, " derivative=\"{state}\"").unwrap();
    }
    match &v.start {
        Start::None => writeln!(w, "    <{element}{a}/>"),
        Start::Real(x) => writeln!(w, "    <{element}{a} start=\"{x:?}\"/>"),
        Start::Integer(x) => writeln!(w, "    <{element}{a} start=\"{x}\"/>"),
        Start::Boolean(x) => writeln!(w, "    <{element}{a} start=\"{x}\"/>"),
        Start::String(s) => writeln!(
            w,
            "    <{element}{a}>\n      <Start{}/>\n    </{element}>",
            attr("value", s)
        ),
    }
    .unwrap();
}

/// The FMI 3.0 model description of the FMI 2.0 text `fmi2_xml`.
pub fn fmi3_xml(fmi2_xml: &str) -> Result<String, Fmi3Error> {
    let md = crate::parse(fmi2_xml)?;
    let extra: Extra =
        serde_xml_rs::from_str(fmi2_xml).map_err(|e| Fmi3Error::Xml(e.to_string()))?;
    if let Some(v) = md.variables.iter().find(|v| v.value_reference >= RANGE) {
        return Err(Fmi3Error::ValueReference {
            name: v.name.to_string(),
            vr: v.value_reference,
        });
    }
    let n_indicators = md.number_of_event_indicators;
    if n_indicators as u32 >= RANGE {
        return Err(Fmi3Error::EventIndicators(n_indicators));
    }
    let index_ref = |i: usize| -> Result<u32, Fmi3Error> {
        i.checked_sub(1)
            .filter(|&i| i < md.variables.len())
            .map(|i| reference_of(&md, i))
            .ok_or(Fmi3Error::Index(i))
    };
    let adjoint = |directional: bool| if directional { "true" } else { "false" };

    let mut w = String::new();
    writeln!(w, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>").unwrap();
    writeln!(
        w,
        "<!-- Derived from the FMI 2.0 model description {}.xml by quadload-model-description. -->",
        escape(&md.model_name)
    )
    .unwrap();
    write!(w, "<fmiModelDescription\n  fmiVersion=\"3.0\"\n ").unwrap();
    w.push_str(&attr("modelName", &md.model_name));
    w.push_str("\n ");
    w.push_str(&attr("instantiationToken", &md.guid));
    for (name, value) in [
        ("description", &*md.description),
        ("author", &extra.author),
        ("version", &md.version),
        ("generationTool", &extra.generation_tool),
        (
            "variableNamingConvention",
            &extra.variable_naming_convention,
        ),
    ] {
        if !value.is_empty() {
            w.push_str("\n ");
            w.push_str(&attr(name, value));
        }
    }
    writeln!(w, ">\n").unwrap();

    if let Some(me) = &md.model_exchange {
        writeln!(
            w,
            "  <ModelExchange{}\n    needsExecutionTool=\"false\"\n    canBeInstantiatedOnlyOncePerProcess=\"false\"\n    canGetAndSetFMUState=\"{}\"\n    canSerializeFMUState=\"{}\"\n    providesDirectionalDerivatives=\"{}\"\n    providesAdjointDerivatives=\"{}\"\n    needsCompletedIntegratorStep=\"false\"\n    providesEvaluateDiscreteStates=\"false\"/>\n",
            attr("modelIdentifier", &me.model_identifier),
            md.can_get_and_set_fmu_state,
            md.can_serialize_fmu_state,
            me.provides_directional_derivative,
            adjoint(me.provides_directional_derivative),
        )
        .unwrap();
    }
    if md.co_simulation {
        // Stops its step at its own events for a host that allows early return, and then asks
        // for event mode where the host uses it (`fmi_export::fmi3::do_step`).
        let own_events = md.co_simulation_has_events();
        writeln!(
            w,
            "  <CoSimulation{}\n    needsExecutionTool=\"false\"\n    canBeInstantiatedOnlyOncePerProcess=\"false\"\n    canGetAndSetFMUState=\"{}\"\n    canSerializeFMUState=\"{}\"\n    providesDirectionalDerivatives=\"{}\"\n    providesAdjointDerivatives=\"{}\"\n    canHandleVariableCommunicationStepSize=\"true\"\n    maxOutputDerivativeOrder=\"0\"\n    providesIntermediateUpdate=\"false\"\n    mightReturnEarlyFromDoStep=\"{}\"\n    canReturnEarlyAfterIntermediateUpdate=\"false\"\n    hasEventMode=\"{}\"\n    providesEvaluateDiscreteStates=\"false\"/>\n",
            attr("modelIdentifier", &md.model_identifier),
            md.can_get_and_set_fmu_state,
            md.can_serialize_fmu_state,
            md.provides_directional_derivative,
            adjoint(md.provides_directional_derivative),
            own_events,
            own_events,
        )
        .unwrap();
    }

    if let Some(units) = extra.unit_definitions.filter(|u| !u.units.is_empty()) {
        writeln!(w, "  <UnitDefinitions>").unwrap();
        for u in units.units {
            match u.base {
                Some(b) => {
                    let mut a = String::new();
                    for (name, value) in [
                        ("kg", b.kg),
                        ("m", b.m),
                        ("s", b.s),
                        ("A", b.a),
                        ("K", b.k),
                        ("mol", b.mol),
                        ("cd", b.cd),
                        ("rad", b.rad),
                        ("factor", b.factor),
                        ("offset", b.offset),
                    ] {
                        if let Some(value) = value {
                            a.push_str(&attr(name, &value));
                        }
                    }
                    writeln!(
                        w,
                        "    <Unit{}><BaseUnit{a}/></Unit>",
                        attr("name", &u.name)
                    )
                }
                None => writeln!(w, "    <Unit{}/>", attr("name", &u.name)),
            }
            .unwrap();
        }
        writeln!(w, "  </UnitDefinitions>\n").unwrap();
    }

    if let Some(categories) = extra.log_categories.filter(|c| !c.categories.is_empty()) {
        writeln!(w, "  <LogCategories>").unwrap();
        for c in categories.categories {
            let description = c
                .description
                .map(|d| attr("description", &d))
                .unwrap_or_default();
            writeln!(w, "    <Category{}{description}/>", attr("name", &c.name)).unwrap();
        }
        writeln!(w, "  </LogCategories>\n").unwrap();
    }

    let mut experiment = String::new();
    if let Some(t) = extra.default_experiment.and_then(|e| e.start_time) {
        write!(experiment, " startTime=\"{t:?}\"").unwrap();
    }
    if let Some(t) = md.default_stop_time {
        write!(experiment, " stopTime=\"{t:?}\"").unwrap();
    }
    if let Some(t) = md.default_tolerance {
        write!(experiment, " tolerance=\"{t:?}\"").unwrap();
    }
    if let Some(t) = md.default_step_size {
        write!(experiment, " stepSize=\"{t:?}\"").unwrap();
    }
    if !experiment.is_empty() {
        writeln!(w, "  <DefaultExperiment{experiment}/>\n").unwrap();
    }

    writeln!(w, "  <ModelVariables>").unwrap();
    // In seconds where the description defines the unit.
    let time_unit = if md.units.iter().any(|u| u == "s") {
        " unit=\"s\""
    } else {
        ""
    };
    writeln!(
        w,
        "    <Float64 name=\"time\" valueReference=\"{TIME}\" causality=\"independent\" variability=\"continuous\" description=\"Simulation time\"{time_unit}/>"
    )
    .unwrap();
    for (index, v) in md.variables.iter().enumerate() {
        let derivative_of = md
            .continuous_states
            .iter()
            .find(|s| s.derivative == index)
            .map(|s| reference_of(&md, s.state));
        write_variable(&mut w, v, derivative_of);
    }
    for i in 0..n_indicators {
        writeln!(
            w,
            "    <Float64 name=\"event_indicator_{}\" valueReference=\"{}\" causality=\"local\" variability=\"continuous\" initial=\"calculated\" description=\"Model Exchange event indicator {} (fmi3GetEventIndicators): an event where it crosses zero\"/>",
            i + 1,
            EVENT_INDICATOR_BASE + i as u32,
            i + 1
        )
        .unwrap();
    }
    writeln!(w, "  </ModelVariables>\n").unwrap();

    writeln!(w, "  <ModelStructure>").unwrap();
    let structure = extra.model_structure;
    let (outputs, initial_unknowns) = match structure {
        Some(s) => (
            s.outputs.map(|u| u.unknowns).unwrap_or_default(),
            s.initial_unknowns.map(|u| u.unknowns).unwrap_or_default(),
        ),
        None => (Vec::new(), Vec::new()),
    };
    for u in &outputs {
        writeln!(
            w,
            "    <Output valueReference=\"{}\"/>",
            index_ref(u.index)?
        )
        .unwrap();
    }
    for s in md.continuous_states.iter() {
        writeln!(
            w,
            "    <ContinuousStateDerivative valueReference=\"{}\"/>",
            reference_of(&md, s.derivative)
        )
        .unwrap();
    }
    for u in &initial_unknowns {
        writeln!(
            w,
            "    <InitialUnknown valueReference=\"{}\"/>",
            index_ref(u.index)?
        )
        .unwrap();
    }
    for i in 0..n_indicators {
        writeln!(
            w,
            "    <EventIndicator valueReference=\"{}\"/>",
            EVENT_INDICATOR_BASE + i as u32
        )
        .unwrap();
    }
    writeln!(w, "  </ModelStructure>\n\n</fmiModelDescription>").unwrap();
    Ok(w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decode_inverts_the_value_reference_of_every_type() {
        for value_type in [
            ValueType::Real,
            ValueType::Integer,
            ValueType::Boolean,
            ValueType::String,
        ] {
            for vr in [0, 1, 57, RANGE - 1] {
                assert_eq!(
                    decode(value_reference(value_type, vr)),
                    Some(Reference::Variable(value_type, vr))
                );
            }
        }
        assert_eq!(
            decode(EVENT_INDICATOR_BASE + 1),
            Some(Reference::EventIndicator(1))
        );
        assert_eq!(decode(TIME), Some(Reference::Time));
        assert_eq!(decode(TIME + 1), None);
        assert_eq!(decode(u32::MAX), None);
    }
}
