//! Rust source generated from a model description, for an FMU crate's build script.
//!
//! The generated module holds `MODEL` (a `static` [`ModelInfo`](crate::ModelInfo)), the XML
//! text itself as `XML`, and one constant per variable in `vr` (value references), named
//! after the variable in upper case (`phi_L` becomes `PHI_L`).

use std::fmt::Write;

use crate::{Causality, Initial, ModelInfo, Start, ValueType, Variability};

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

fn opt_f64(v: Option<f64>) -> String {
    match v {
        Some(x) => format!("Some({x:?})"),
        None => "None".into(),
    }
}

fn cow_str(s: &str) -> String {
    format!("::std::borrow::Cow::Borrowed({s:?})")
}

/// Rust source for the model description `md`, whose file is at `xml_path`.
pub fn rust_module(md: &ModelInfo, xml_path: &str) -> Result<String, String> {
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
        "/// Value references, one per variable.\n#[allow(dead_code)]\npub mod vr {{"
    )
    .unwrap();
    let mut names: Vec<String> = Vec::new();
    for v in md.variables.iter() {
        let c = constant_name(&v.name)
            .ok_or_else(|| format!("variable \"{}\" has no constant name", v.name))?;
        if names.contains(&c) {
            return Err(format!("two variables map to the constant {c}"));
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
        let value_type = match v.value_type {
            ValueType::Real => "Real",
            ValueType::Integer => "Integer",
            ValueType::Boolean => "Boolean",
            ValueType::String => "String",
        };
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
    Ok(out)
}

/// For build scripts: parses `<XML_DIR>/<file>`, writes `<OUT_DIR>/<out_name>` and tells
/// cargo to rebuild when the XML changes.
pub fn generate_for_build(file: &str, out_name: &str) -> Result<(), String> {
    let path = std::path::Path::new(crate::XML_DIR).join(file);
    println!("cargo:rerun-if-changed={}", path.display());
    let xml = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let md = crate::parse(&xml).map_err(|e| format!("{}: {e}", path.display()))?;
    let code = rust_module(&md, &path.display().to_string())?;
    let out_dir = std::env::var("OUT_DIR").map_err(|e| format!("OUT_DIR: {e}"))?;
    std::fs::write(std::path::Path::new(&out_dir).join(out_name), code).map_err(|e| e.to_string())
}
