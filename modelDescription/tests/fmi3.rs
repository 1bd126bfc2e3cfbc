//! The FMI 3.0 descriptions derived from every shipped FMI 2.0 one: each variable once, under
//! its type's value reference, with its attributes; the references unique; the structure by
//! reference. (Schema validity and fmpy's checks: `tests/python/test_fmi3_units.py`.)

use quadload_model_description::fmi3::{self, decode, fmi3_xml, Reference};
use quadload_model_description::{files, parse, Causality, ValueType};

const ALL: [(&str, &str); 10] = [
    ("QuadLoadPlant", files::PLANT),
    ("QuadrotorPlant", files::QUADROTOR),
    ("LqrTracker", files::LQR),
    ("MpcTracker", files::MPC),
    ("QuadrotorLqr", files::QUADROTOR_LQR),
    ("QuadrotorMpc", files::QUADROTOR_MPC),
    ("QuadLoadSensor", files::LOAD_SENSOR),
    ("QuadrotorSensor", files::QUADROTOR_SENSOR),
    ("QuadLoadEstimator", files::LOAD_ESTIMATOR),
    ("QuadrotorEstimator", files::QUADROTOR_ESTIMATOR),
];

/// Every `valueReference="N"` in the text between `<ModelVariables>` and its end tag.
fn declared_references(xml: &str) -> Vec<u32> {
    let start = xml.find("<ModelVariables>").expect("ModelVariables");
    let end = xml
        .find("</ModelVariables>")
        .expect("end of ModelVariables");
    xml[start..end]
        .split("valueReference=\"")
        .skip(1)
        .map(|s| s[..s.find('"').unwrap()].parse().unwrap())
        .collect()
}

#[test]
fn every_variable_is_declared_once_under_its_types_reference() {
    for (name, xml2) in ALL {
        let md = parse(xml2).unwrap();
        let xml3 = fmi3_xml(xml2).unwrap();
        assert!(xml3.contains("fmiVersion=\"3.0\""), "{name}");
        assert!(
            xml3.contains(&format!("instantiationToken=\"{}\"", md.guid)),
            "{name}"
        );
        let refs = declared_references(&xml3);
        let expected = md.variables.len() + 1 + md.number_of_event_indicators;
        assert_eq!(
            refs.len(),
            expected,
            "{name}: every variable, time, the indicators"
        );
        let mut unique = refs.clone();
        unique.sort_unstable();
        unique.dedup();
        assert_eq!(
            unique.len(),
            refs.len(),
            "{name}: references unique across types"
        );
        for v in md.variables.iter() {
            let vr3 = fmi3::value_reference(v.value_type, v.value_reference);
            assert_eq!(
                decode(vr3),
                Some(Reference::Variable(v.value_type, v.value_reference))
            );
            let element = match v.value_type {
                ValueType::Real => "Float64",
                ValueType::Integer => "Int32",
                ValueType::Boolean => "Boolean",
                ValueType::String => "String",
            };
            let head = format!("<{element} name=\"{}\" valueReference=\"{vr3}\"", v.name);
            let line = xml3
                .lines()
                .find(|l| l.trim_start().starts_with(&head))
                .unwrap_or_else(|| panic!("{name}: {} not declared as {head}", v.name));
            if let Some(unit) = &v.unit {
                assert!(line.contains(&format!("unit=\"{unit}\"")), "{name}: {line}");
            }
            if v.causality == Causality::Output {
                assert!(
                    xml3.contains(&format!("<Output valueReference=\"{vr3}\"/>")),
                    "{name}: output {} in ModelStructure",
                    v.name
                );
            }
        }
        assert_eq!(
            xml3.matches("<ContinuousStateDerivative ").count(),
            md.continuous_states.len(),
            "{name}"
        );
        assert_eq!(
            xml3.matches("<EventIndicator ").count(),
            md.number_of_event_indicators,
            "{name}"
        );
    }
}

#[test]
fn a_derivative_names_its_states_fmi3_reference() {
    let md = parse(files::PLANT).unwrap();
    let xml3 = fmi3_xml(files::PLANT).unwrap();
    for s in md.continuous_states.iter() {
        let (state, derivative) = (&md.variables[s.state], &md.variables[s.derivative]);
        let line = xml3
            .lines()
            .find(|l| l.contains(&format!("name=\"{}\"", derivative.name)))
            .unwrap();
        assert!(
            line.contains(&format!("derivative=\"{}\"", state.value_reference)),
            "{line}"
        );
    }
    assert!(xml3.contains("providesAdjointDerivatives=\"true\""));
}

#[test]
fn a_reference_outside_a_types_range_is_refused_naming_the_variable() {
    let xml = files::LQR.replace("valueReference=\"57\"", "valueReference=\"100057\"");
    let err = fmi3_xml(&xml).unwrap_err().to_string();
    assert!(
        err.contains("observer_forgetting") && err.contains("100057"),
        "{err}"
    );
}
