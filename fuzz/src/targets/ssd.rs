//! `ssd`: the master's SSP readers, `parse_ssd` (`SystemStructure.ssd`) and `parse_ssv` (an
//! `.ssv` parameter set), then what `System::open` does with a description before it opens
//! any FMU (the version, the components, the connections, the sources), the declared
//! connector types, and every parameter value converted to its declared type.
//!
//! What must hold: refusals are errors with a message; a parameter value that converts reads
//! back to the same value from its text (`Value::to_text`).

use std::cell::RefCell;

use fmi::fmi2::schema::{Causality, Variability};
use quadload_master::ssd::{parse_ssd, parse_ssv, ParameterSetElement, SsdDocument};
use quadload_master::value::{convert_value, Value};
use quadload_master::variable::Variable;
use quadload_master::System;

use super::{text, Format, Outcome, Target, TIME_LIMIT_SECONDS};

pub const TARGET: Target = Target {
    name: "ssd",
    about: "the master's SystemStructure.ssd and .ssv readers, then System::open's checks before any FMU is opened, connector types, parameter values and their text round trip",
    format: Format::Text,
    dictionary: &[
        "<ssd:SystemStructureDescription", "</ssd:SystemStructureDescription>", "<ssd:System",
        "</ssd:System>", "<ssd:Elements>", "</ssd:Elements>", "<ssd:Component",
        "</ssd:Component>", "<ssd:Connectors>", "</ssd:Connectors>", "<ssd:Connector",
        "</ssd:Connector>", "<ssd:Connections>", "</ssd:Connections>", "<ssd:Connection",
        "<ssd:ParameterBindings>", "</ssd:ParameterBindings>", "<ssd:ParameterBinding",
        "</ssd:ParameterBinding>", "<ssd:ParameterValues>", "</ssd:ParameterValues>",
        "<ssv:ParameterSet", "</ssv:ParameterSet>", "<ssv:Parameters>", "</ssv:Parameters>",
        "<ssv:Parameter", "</ssv:Parameter>", "<ssv:Real", "<ssv:Integer", "<ssv:Boolean",
        "<ssv:String", "<ssv:Enumeration", "<ssc:Real/>", "<ssc:Integer/>", "<ssc:Boolean/>",
        "<ssc:String/>", "<ssc:Enumeration/>", "<ssc:Binary/>", "<ssd:DefaultExperiment",
        "<ssd:SimulationInformation>", "<ssd:FixedStepMaster", "<ssd:SignalDictionaryReference",
        "<ssc:LinearTransformation", "<ssd:ParameterMapping", "<System", "<Component",
        "<Connector", " name=", " version=\"1.0\"", " version=", " source=", " type=", " kind=",
        " startElement=", " startConnector=", " endElement=", " endConnector=", " value=",
        " prefix=", " stepSize=", " startTime=", " stopTime=", "\"input\"", "\"output\"",
        "\"parameter\"", "\"calculatedParameter\"", "\"application/x-fmu-sharedlibrary\"",
        "\"resources/QuadLoadPlant.fmu\"", "\"../../etc/passwd\"", "\"/etc/passwd\"", "\"true\"",
        "\"1\"", "xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\"", "<",
        ">", "</", "/>", "=\"", "\"", "<!--", "-->", "<![CDATA[", "]]>", "&amp;", "&#x41;",
    ],
    time_limit_seconds: TIME_LIMIT_SECONDS,
    run,
};

thread_local! {
    /// One folder per thread for the `.ssd` files this target writes.
    static WORK_DIR: RefCell<Option<tempfile::TempDir>> = const { RefCell::new(None) };
}

fn run(bytes: &[u8]) -> Outcome {
    let text = text(bytes);
    match parse_ssd(&text) {
        Ok(document) => {
            exercise_document(&document);
            open_as_file(bytes);
            Outcome::Accepted
        }
        Err(ssd_error) => match parse_ssv(&text) {
            Ok(set) => {
                exercise_parameter_set(&set);
                Outcome::Accepted
            }
            Err(_) => Outcome::refused(ssd_error.to_string()),
        },
    }
}

fn exercise_document(document: &SsdDocument) {
    let system = &document.system;
    let components = system
        .elements
        .iter()
        .flat_map(|e| &e.items)
        .filter_map(|item| match item {
            quadload_master::ssd::ElementItem::Component(c) => Some(c),
            _ => None,
        });
    let connectors = system.connectors.iter().flat_map(|c| &c.connectors).chain(
        components
            .clone()
            .flat_map(|c| c.connectors.iter().flat_map(|c| &c.connectors)),
    );
    for connector in connectors {
        let _ = connector.declared_type();
    }
    for connection in system.connections.iter().flat_map(|c| &c.connections) {
        assert!(!connection.describe().is_empty());
        let _ = connection.has_transformation();
    }
    let bindings = system
        .parameter_bindings
        .iter()
        .chain(components.flat_map(|c| c.parameter_bindings.iter()))
        .flat_map(|b| &b.bindings);
    for binding in bindings {
        if let Some(set) = binding
            .values
            .as_ref()
            .and_then(|v| v.parameter_set.as_ref())
        {
            exercise_parameter_set(set);
        }
    }
}

fn exercise_parameter_set(set: &ParameterSetElement) {
    let Ok(values) = set.values() else {
        return;
    };
    for parameter in values {
        let variable = Variable {
            name: parameter.name.clone(),
            vr: 0,
            ty: parameter.ty,
            causality: Causality::Parameter,
            variability: Variability::Tunable,
            initial: None,
            derivative_of: None,
            fmi3: None,
        };
        if let Ok(value) = convert_value(&variable, &parameter.value) {
            let back = convert_value(&variable, &value.to_text())
                .expect("a converted value's text converts again");
            assert!(
                same_value(&back, &value),
                "{:?} reads back as {:?} from {:?}",
                value,
                back,
                value.to_text()
            );
        }
    }
}

fn same_value(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::Real(x), Value::Real(y)) => {
            x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan())
        }
        _ => a == b,
    }
}

/// `System::open` on the description as an extracted `.ssd` file (its component sources
/// are resolved against the file's folder, where no FMU is: the checks before them run).
fn open_as_file(bytes: &[u8]) {
    WORK_DIR.with(|dir| {
        let mut dir = dir.borrow_mut();
        let dir = dir.get_or_insert_with(|| {
            tempfile::Builder::new()
                .prefix("quadload-fuzz-ssd")
                .tempdir()
                .expect("a temporary folder")
        });
        let path = dir.path().join("SystemStructure.ssd");
        std::fs::write(&path, bytes).expect("the description is written");
        if let Err(error) = System::open(&path) {
            assert!(!error.to_string().trim().is_empty(), "an empty error");
        }
    });
}
