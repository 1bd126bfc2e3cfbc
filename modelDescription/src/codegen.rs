//! Rust source generated from a model description, for an FMU crate's build script.
//!
//! The generated module holds, for one model description:
//!
//! - `XML` (the text itself), `GUID`, `MODEL_IDENTIFIER`;
//! - `vr`: one constant per value reference, named after the variable in upper case
//!   (`phi_L` becomes `PHI_L`);
//! - `MODEL`: a `static` [`ModelInfo`](crate::ModelInfo) whose `variables` are the table of
//!   every variable's name, value reference, type, causality, variability, start and unit
//!   (what an SSP writer needs for its connectors);
//! - `RealVariable`, `IntegerVariable`, `BooleanVariable`, `StringVariable`: one enum per
//!   type, one variant per variable (named as its `vr` constant), with `ALL`,
//!   `value_reference()`, `name()`, `variable()` and `TryFrom<u32>` (an unknown reference is
//!   an [`UnknownValueReference`](crate::UnknownValueReference)). A type without variables
//!   gets an empty enum, so that matching on it is exhaustive too;
//! - `START`: a `StartValues` with one field per variable that declares a start, named as
//!   the variable and typed as its Rust value (`f64`, `i32`, `bool`, `&'static str`).
//!
//! What must hold: every variable name maps to a distinct Rust identifier, so each variable
//! is exactly one enum variant; an FMU that matches on the enums without a catch-all is
//! therefore checked by the compiler against its XML.

use std::fmt::Write;
use std::path::PathBuf;

use thiserror::Error;

use crate::{Causality, Initial, ModelInfo, ParseError, Start, ValueType, Variability, Variable};

/// Why no Rust could be generated from a model description.
#[derive(Debug, Error)]
pub enum CodegenError {
    #[error("variable \"{0}\" has no constant name")]
    NoConstantName(String),
    #[error("two variables map to the constant {0}")]
    DuplicateConstant(String),
    #[error("variable \"{0}\" has a name that cannot be a Rust field")]
    ReservedName(String),
    #[error("{}: {source}", path.display())]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: {source}", path.display())]
    Parse { path: PathBuf, source: ParseError },
    #[error("{}: no FMI 3.0 description: {source}", path.display())]
    Fmi3 {
        path: PathBuf,
        source: crate::fmi3::Fmi3Error,
    },
    #[error("OUT_DIR: {0}")]
    OutDir(std::env::VarError),
    #[error("{0}")]
    Write(std::io::Error),
}

/// The constant name for a variable name; `None` if it cannot be one.
pub fn constant_name(name: &str) -> Option<String> {
    let c: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_uppercase()
            } else {
                '_'
            }
        })
        .collect();
    (!c.is_empty() && !c.starts_with(|c: char| c.is_ascii_digit())).then_some(c)
}

/// Words that are Rust keywords in some edition; a field with such a name is written raw.
const KEYWORDS: &[&str] = &[
    "abstract", "as", "async", "await", "become", "box", "break", "const", "continue", "do", "dyn",
    "else", "enum", "extern", "false", "final", "fn", "for", "gen", "if", "impl", "in", "let",
    "loop", "macro", "match", "mod", "move", "mut", "override", "priv", "pub", "ref", "return",
    "static", "struct", "trait", "true", "try", "type", "typeof", "unsafe", "unsized", "use",
    "virtual", "where", "while", "yield",
];

/// The field name of `START` for a variable name, case kept (`m_Q` stays `m_Q`).
fn field_name(name: &str) -> Result<String, CodegenError> {
    let field: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if ["self", "Self", "super", "crate", "_"].contains(&field.as_str()) {
        return Err(CodegenError::ReservedName(name.to_string()));
    }
    Ok(if KEYWORDS.contains(&field.as_str()) {
        format!("r#{field}")
    } else {
        field
    })
}

fn opt_f64(v: Option<f64>) -> String {
    match v {
        Some(x) => format!("Some({x:?})"),
        None => "None".into(),
    }
}

fn cow_str(s: &str) -> String {
    format!("::std::borrow::Cow::Borrowed({s:?})")
}

fn type_name(value_type: ValueType) -> &'static str {
    match value_type {
        ValueType::Real => "Real",
        ValueType::Integer => "Integer",
        ValueType::Boolean => "Boolean",
        ValueType::String => "String",
    }
}

/// The enum of one type's variables; `variables` are (index in `MODEL.variables`, constant
/// name, variable).
fn write_variable_enum(
    w: &mut String,
    value_type: ValueType,
    variables: &[(usize, &str, &Variable)],
) {
    let krate = "::quadload_model_description";
    let ty = type_name(value_type);
    let enum_name = format!("{ty}Variable");
    writeln!(
        w,
        "/// The {ty} variables of the model description, one variant per variable.\n\
         #[allow(non_camel_case_types, clippy::upper_case_acronyms, dead_code)]\n\
         #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]\n\
         pub enum {enum_name} {{"
    )
    .unwrap();
    for (_, constant, v) in variables {
        writeln!(
            w,
            "    /// `{}`: {}",
            v.name,
            v.description.replace('\n', " ")
        )
        .unwrap();
        writeln!(w, "    {constant},").unwrap();
    }
    writeln!(w, "}}").unwrap();
    let arms = |value: &dyn Fn(usize, &Variable) -> String| -> String {
        if variables.is_empty() {
            return "match self {}".into();
        }
        let mut m = String::from("match self {\n");
        for (index, constant, v) in variables {
            writeln!(m, "            Self::{constant} => {},", value(*index, v)).unwrap();
        }
        m.push_str("        }");
        m
    };
    let all: Vec<String> = variables
        .iter()
        .map(|(_, c, _)| format!("Self::{c}"))
        .collect();
    writeln!(
        w,
        "#[allow(dead_code)]\nimpl {enum_name} {{\n\
         \x20   /// Every variant, in the order of the model description.\n\
         \x20   pub const ALL: [{enum_name}; {}] = [{}];\n\
         \x20   pub const fn value_reference(self) -> u32 {{\n        {}\n    }}\n\
         \x20   pub const fn name(self) -> &'static str {{\n        {}\n    }}\n\
         \x20   /// The variable's row in `MODEL.variables`.\n\
         \x20   pub fn variable(self) -> &'static {krate}::Variable {{\n        {}\n    }}\n}}",
        all.len(),
        all.join(", "),
        arms(&|_, v| v.value_reference.to_string()),
        arms(&|_, v| format!("{:?}", v.name)),
        arms(&|index, _| format!("&MODEL.variables[{index}]")),
    )
    .unwrap();
    let unknown = format!(
        "Err({krate}::UnknownValueReference {{ value_type: {krate}::ValueType::{ty}, value_reference }})"
    );
    let body = if variables.is_empty() {
        unknown
    } else {
        let mut m = String::from("match value_reference {\n");
        for (_, constant, v) in variables {
            writeln!(
                m,
                "            {} => Ok(Self::{constant}),",
                v.value_reference
            )
            .unwrap();
        }
        writeln!(m, "            _ => {unknown},\n        }}").unwrap();
        m
    };
    writeln!(
        w,
        "impl ::std::convert::TryFrom<u32> for {enum_name} {{\n\
         \x20   type Error = {krate}::UnknownValueReference;\n\
         \x20   fn try_from(value_reference: u32) -> ::std::result::Result<Self, Self::Error> {{\n\
         \x20       {body}\n    }}\n}}"
    )
    .unwrap();
}

/// `StartValues` and `START`: each declared start as its Rust type.
fn write_start_values(w: &mut String, md: &ModelInfo) -> Result<(), CodegenError> {
    let mut fields = Vec::new();
    for v in md.variables.iter() {
        let (rust_type, value) = match &v.start {
            Start::None => continue,
            Start::Real(x) => ("f64", format!("{x:?}")),
            Start::Integer(x) => ("i32", x.to_string()),
            Start::Boolean(x) => ("bool", x.to_string()),
            Start::String(s) => ("&'static str", format!("{s:?}")),
        };
        fields.push((field_name(&v.name)?, rust_type, value, v));
    }
    writeln!(
        w,
        "/// The start values the model description declares, each as its Rust type (a \
         variable without a start has no field).\n\
         #[allow(non_snake_case, dead_code)]\n\
         #[derive(Clone, Copy, Debug, PartialEq)]\n\
         pub struct StartValues {{"
    )
    .unwrap();
    for (field, rust_type, _, v) in &fields {
        writeln!(w, "    /// `{}`", v.name).unwrap();
        writeln!(w, "    pub {field}: {rust_type},").unwrap();
    }
    writeln!(
        w,
        "}}\n#[allow(dead_code)]\npub const START: StartValues = StartValues {{"
    )
    .unwrap();
    for (field, _, value, _) in &fields {
        writeln!(w, "    {field}: {value},").unwrap();
    }
    writeln!(w, "}};").unwrap();
    Ok(())
}

/// Rust source for the model description `md`, whose file is at `xml_path`.
pub fn rust_module(md: &ModelInfo, xml_path: &str) -> Result<String, CodegenError> {
    let krate = "::quadload_model_description";
    let mut out = String::new();
    let w = &mut out;
    writeln!(
        w,
        "// Generated from {xml_path} by quadload-model-description. Do not edit."
    )
    .unwrap();
    writeln!(
        w,
        "#[allow(dead_code)]\npub const XML: &str = include_str!({xml_path:?});"
    )
    .unwrap();
    writeln!(
        w,
        "#[allow(dead_code)]\npub const GUID: &str = {:?};",
        md.guid
    )
    .unwrap();
    writeln!(
        w,
        "#[allow(dead_code)]\npub const MODEL_IDENTIFIER: &str = {:?};",
        md.model_identifier
    )
    .unwrap();
    writeln!(
        w,
        "/// The number of continuous states (Model Exchange).\n#[allow(dead_code)]\npub const NUMBER_OF_CONTINUOUS_STATES: usize = {};",
        md.continuous_states.len()
    )
    .unwrap();
    writeln!(
        w,
        "/// `numberOfEventIndicators`.\n#[allow(dead_code)]\npub const NUMBER_OF_EVENT_INDICATORS: usize = {};",
        md.number_of_event_indicators
    )
    .unwrap();
    writeln!(
        w,
        "/// Value references, one per variable.\n#[allow(dead_code)]\npub mod vr {{"
    )
    .unwrap();
    let mut names: Vec<String> = Vec::new();
    for v in md.variables.iter() {
        let c = constant_name(&v.name)
            .ok_or_else(|| CodegenError::NoConstantName(v.name.to_string()))?;
        if names.contains(&c) {
            return Err(CodegenError::DuplicateConstant(c));
        }
        writeln!(w, "    pub const {c}: u32 = {};", v.value_reference).unwrap();
        names.push(c);
    }
    writeln!(w, "}}").unwrap();
    writeln!(
        w,
        "pub static MODEL: {krate}::ModelInfo = {krate}::ModelInfo {{"
    )
    .unwrap();
    writeln!(w, "    model_name: {},", cow_str(&md.model_name)).unwrap();
    writeln!(
        w,
        "    model_identifier: {},",
        cow_str(&md.model_identifier)
    )
    .unwrap();
    writeln!(w, "    co_simulation: {},", md.co_simulation).unwrap();
    writeln!(
        w,
        "    provides_directional_derivative: {},",
        md.provides_directional_derivative
    )
    .unwrap();
    match &md.model_exchange {
        Some(me) => writeln!(
            w,
            "    model_exchange: Some({krate}::ModelExchangeInfo {{ model_identifier: {}, provides_directional_derivative: {} }}),",
            cow_str(&me.model_identifier),
            me.provides_directional_derivative
        ),
        None => writeln!(w, "    model_exchange: None,"),
    }
    .unwrap();
    writeln!(
        w,
        "    number_of_event_indicators: {},",
        md.number_of_event_indicators
    )
    .unwrap();
    let states: Vec<String> = md
        .continuous_states
        .iter()
        .map(|s| {
            format!(
                "{krate}::ContinuousState {{ state: {}, derivative: {} }}",
                s.state, s.derivative
            )
        })
        .collect();
    writeln!(
        w,
        "    continuous_states: ::std::borrow::Cow::Borrowed(&[{}]),",
        states.join(", ")
    )
    .unwrap();
    writeln!(w, "    guid: {},", cow_str(&md.guid)).unwrap();
    writeln!(w, "    description: {},", cow_str(&md.description)).unwrap();
    writeln!(w, "    version: {},", cow_str(&md.version)).unwrap();
    writeln!(
        w,
        "    can_get_and_set_fmu_state: {},",
        md.can_get_and_set_fmu_state
    )
    .unwrap();
    writeln!(
        w,
        "    can_serialize_fmu_state: {},",
        md.can_serialize_fmu_state
    )
    .unwrap();
    writeln!(
        w,
        "    default_step_size: {},",
        opt_f64(md.default_step_size)
    )
    .unwrap();
    writeln!(
        w,
        "    default_stop_time: {},",
        opt_f64(md.default_stop_time)
    )
    .unwrap();
    writeln!(
        w,
        "    default_tolerance: {},",
        opt_f64(md.default_tolerance)
    )
    .unwrap();
    let list = |items: &[std::borrow::Cow<'static, str>]| {
        items
            .iter()
            .map(|s| cow_str(s))
            .collect::<Vec<_>>()
            .join(", ")
    };
    writeln!(
        w,
        "    log_categories: ::std::borrow::Cow::Borrowed(&[{}]),",
        list(&md.log_categories)
    )
    .unwrap();
    writeln!(
        w,
        "    units: ::std::borrow::Cow::Borrowed(&[{}]),",
        list(&md.units)
    )
    .unwrap();
    writeln!(w, "    variables: ::std::borrow::Cow::Borrowed(&[").unwrap();
    for v in md.variables.iter() {
        let value_type = type_name(v.value_type);
        let causality = match v.causality {
            Causality::Parameter => "Parameter",
            Causality::CalculatedParameter => "CalculatedParameter",
            Causality::Input => "Input",
            Causality::Output => "Output",
            Causality::Local => "Local",
            Causality::Independent => "Independent",
        };
        let variability = match v.variability {
            Variability::Constant => "Constant",
            Variability::Fixed => "Fixed",
            Variability::Tunable => "Tunable",
            Variability::Discrete => "Discrete",
            Variability::Continuous => "Continuous",
        };
        let initial = match v.initial {
            Initial::Exact => "Exact",
            Initial::Approx => "Approx",
            Initial::Calculated => "Calculated",
            Initial::Unset => "Unset",
        };
        let start = match &v.start {
            Start::None => format!("{krate}::Start::None"),
            Start::Real(x) => format!("{krate}::Start::Real({x:?})"),
            Start::Integer(x) => format!("{krate}::Start::Integer({x})"),
            Start::Boolean(x) => format!("{krate}::Start::Boolean({x})"),
            Start::String(s) => format!("{krate}::Start::String({})", cow_str(s)),
        };
        let unit = match &v.unit {
            Some(u) => format!("Some({})", cow_str(u)),
            None => "None".into(),
        };
        writeln!(
            w,
            "        {krate}::Variable {{ name: {}, value_reference: {}, value_type: {krate}::ValueType::{value_type}, \
             causality: {krate}::Causality::{causality}, variability: {krate}::Variability::{variability}, \
             initial: {krate}::Initial::{initial}, start: {start}, min: {}, max: {}, unit: {unit}, description: {} }},",
            cow_str(&v.name),
            v.value_reference,
            opt_f64(v.min),
            opt_f64(v.max),
            cow_str(&v.description),
        )
        .unwrap();
    }
    writeln!(w, "    ]),\n}};").unwrap();
    for value_type in [
        ValueType::Real,
        ValueType::Integer,
        ValueType::Boolean,
        ValueType::String,
    ] {
        let of_type: Vec<(usize, &str, &Variable)> = md
            .variables
            .iter()
            .zip(&names)
            .enumerate()
            .filter(|(_, (v, _))| v.value_type == value_type)
            .map(|(index, (v, constant))| (index, constant.as_str(), v))
            .collect();
        write_variable_enum(w, value_type, &of_type);
    }
    write_start_values(w, md)?;
    Ok(out)
}

/// For build scripts: parses `<XML_DIR>/<file>`, writes `<OUT_DIR>/<out_name>` and tells
/// cargo to rebuild when the XML changes.
pub fn generate_for_build(file: &str, out_name: &str) -> Result<(), CodegenError> {
    let path = std::path::Path::new(crate::XML_DIR).join(file);
    println!("cargo:rerun-if-changed={}", path.display());
    let xml = std::fs::read_to_string(&path).map_err(|source| CodegenError::Read {
        path: path.clone(),
        source,
    })?;
    let md = crate::parse(&xml).map_err(|source| CodegenError::Parse {
        path: path.clone(),
        source,
    })?;
    let mut code = rust_module(&md, &path.display().to_string())?;
    let out_dir = std::path::PathBuf::from(std::env::var("OUT_DIR").map_err(CodegenError::OutDir)?);
    // The FMI 3.0 description, derived from the same text (`crate::fmi3`).
    let xml3 = crate::fmi3::fmi3_xml(&xml).map_err(|source| CodegenError::Fmi3 {
        path: path.clone(),
        source,
    })?;
    let xml3_path = out_dir.join(format!("{out_name}.fmi3.xml"));
    std::fs::write(&xml3_path, xml3).map_err(CodegenError::Write)?;
    writeln!(
        code,
        "/// The FMI 3.0 model description derived from `XML` (`quadload_model_description::fmi3`).\n\
         #[allow(dead_code)]\npub const XML3: &str = include_str!({:?});",
        xml3_path.display().to_string()
    )
    .unwrap();
    std::fs::write(out_dir.join(out_name), code).map_err(CodegenError::Write)
}
