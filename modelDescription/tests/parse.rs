use quadload_model_description::{parse, Causality, Initial, Start, ValueType};

fn plant_xml() -> String {
    std::fs::read_to_string(format!(
        "{}/QuadLoadPlant.xml",
        quadload_model_description::XML_DIR
    ))
    .unwrap()
}

#[test]
fn the_plant_description_parses_with_every_variable() {
    let md = parse(&plant_xml()).unwrap();
    assert_eq!(md.model_identifier, "QuadLoadPlant");
    // 28 of the Co-Simulation plant (among them the four external forces), r and dr, and the
    // ten state derivatives.
    assert_eq!(md.variables.len(), 40);
    for name in ["F_Ly", "F_Lz", "F_Qy", "F_Qz"] {
        let force = md.variable_by_name(name).unwrap();
        assert_eq!(force.causality, Causality::Input, "{name}");
        assert_eq!(force.start, Start::Real(0.0), "{name}");
    }
    let phi_l = md.variable_by_name("phi_L").unwrap();
    assert_eq!(phi_l.causality, Causality::Output);
    assert_eq!(phi_l.initial, Initial::Exact);
    assert_eq!(phi_l.unit.as_deref(), Some("rad"));
    let f1 = md.variable_by_name("F1").unwrap();
    assert_eq!(f1.initial, Initial::Unset);
    assert_eq!(
        md.variable(ValueType::Boolean, 14).unwrap().name,
        "rigid_rod"
    );
    assert_eq!(md.variable_by_name("m_Q").unwrap().start, Start::Real(0.5));
    assert!(md.units.iter().any(|u| u == "N"));
    assert_eq!(md.default_step_size, Some(0.01));
}

#[test]
fn broken_descriptions_are_refused_with_the_reason() {
    let xml = plant_xml();
    let dup = xml.replace(
        "name=\"z_L\" valueReference=\"1\"",
        "name=\"z_L\" valueReference=\"0\"",
    );
    let err = parse(&dup).unwrap_err().to_string();
    assert!(err.contains("value reference 0 is used twice"), "{err}");
    let v1 = xml.replace("fmiVersion=\"2.0\"", "fmiVersion=\"1.0\"");
    assert!(parse(&v1)
        .unwrap_err()
        .to_string()
        .contains("expected \"2.0\""));
    let bad_start = xml.replace("start=\"0.5\"", "start=\"half\"");
    assert!(parse(&bad_start).unwrap_err().to_string().contains("m_Q"));
    assert!(parse("<notxml").is_err());
}

#[test]
fn generated_code_names_every_value_reference() {
    let md = parse(&plant_xml()).unwrap();
    let code =
        quadload_model_description::codegen::rust_module(&md, "/x/QuadLoadPlant.xml").unwrap();
    assert!(code.contains("pub const PHI_L: u32 = 2;"));
    assert!(code.contains("pub const RIGID_ROD: u32 = 14;"));
}

#[test]
fn generated_code_has_typed_enums_and_start_values() {
    let md = parse(&plant_xml()).unwrap();
    let code =
        quadload_model_description::codegen::rust_module(&md, "/x/QuadLoadPlant.xml").unwrap();
    assert!(code.contains("pub enum RealVariable {"));
    assert!(code.contains("Self::M_Q => 30,"));
    assert!(code.contains("30 => Ok(Self::M_Q),"));
    assert!(code.contains("pub enum BooleanVariable {"));
    // No Integer variable: an empty enum, still matchable exhaustively.
    assert!(code.contains("pub enum IntegerVariable {\n}"));
    assert!(code.contains("pub m_Q: f64,"));
    assert!(code.contains("rigid_rod: false,"));
}

/// A Model Exchange description (a bouncing ball): the interface, the event indicators and
/// the continuous states in the order of `ModelStructure/Derivatives`.
const BALL: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Ball" guid="{ball}" numberOfEventIndicators="1">
  <ModelExchange modelIdentifier="Ball" providesDirectionalDerivative="true"/>
  <ModelVariables>
    <ScalarVariable name="h" valueReference="0" causality="output" variability="continuous" initial="exact"><Real start="1"/></ScalarVariable>
    <ScalarVariable name="der(h)" valueReference="1" causality="local" variability="continuous" initial="calculated"><Real derivative="1"/></ScalarVariable>
    <ScalarVariable name="v" valueReference="2" causality="output" variability="continuous" initial="exact"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="der(v)" valueReference="3" causality="local" variability="continuous" initial="calculated"><Real derivative="3"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1"/><Unknown index="3"/></Outputs>
    <Derivatives><Unknown index="4"/><Unknown index="2"/></Derivatives>
  </ModelStructure>
</fmiModelDescription>"#;

#[test]
fn a_model_exchange_description_gives_its_states_in_derivative_order() {
    use quadload_model_description::ContinuousState;
    let md = parse(BALL).unwrap();
    assert!(!md.co_simulation);
    assert_eq!(md.model_identifier, "Ball");
    let me = md.model_exchange.as_ref().unwrap();
    assert!(me.provides_directional_derivative);
    assert_eq!(md.number_of_event_indicators, 1);
    assert_eq!(
        &*md.continuous_states,
        &[
            ContinuousState {
                state: 2,
                derivative: 3
            },
            ContinuousState {
                state: 0,
                derivative: 1
            }
        ]
    );
    // The plant serves both interfaces; its ten states are the link coordinates in the
    // physics core's order, each with its der().
    let plant = parse(&plant_xml()).unwrap();
    let exchange = plant.model_exchange.as_ref().unwrap();
    assert!(plant.co_simulation && exchange.provides_directional_derivative);
    let names: Vec<(&str, &str)> = plant
        .continuous_states
        .iter()
        .map(|c| {
            (
                &*plant.variables[c.state].name,
                &*plant.variables[c.derivative].name,
            )
        })
        .collect();
    let expected = [
        "y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q", "r", "dr",
    ];
    assert_eq!(names.len(), expected.len());
    for ((state, derivative), name) in names.iter().zip(expected) {
        assert_eq!(*state, name);
        assert_eq!(*derivative, format!("der({name})"));
    }

    for (from, to, message) in [
        (
            "<Unknown index=\"4\"/>",
            "<Unknown index=\"9\"/>",
            "index 9 names no variable",
        ),
        (
            "<Unknown index=\"4\"/>",
            "<Unknown index=\"3\"/>",
            "\"v\" (index 3) declares no valid derivative",
        ),
        (
            "<Unknown index=\"4\"/>",
            "<Unknown index=\"2\"/>",
            "state \"h\" has two derivatives",
        ),
        (
            "derivative=\"3\"",
            "derivative=\"0\"",
            "declares no valid derivative",
        ),
        (
            "<ModelExchange modelIdentifier=\"Ball\" providesDirectionalDerivative=\"true\"/>",
            "",
            "neither a <CoSimulation> nor a <ModelExchange>",
        ),
    ] {
        let err = parse(&BALL.replacen(from, to, 1)).unwrap_err().to_string();
        assert!(err.contains(message), "{from} -> {to}: {err}");
    }
}

#[test]
fn the_sensor_and_estimator_descriptions_parse_and_name_what_they_connect() {
    use quadload_model_description::files;
    let load_channels = [
        "y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q", "y_Q", "z_Q", "dy_Q",
        "dz_Q",
    ];
    let plain_channels = ["y", "z", "phi", "dy", "dz", "dphi"];
    for (sensor, estimator, channels) in [
        (
            files::LOAD_SENSOR,
            files::LOAD_ESTIMATOR,
            &load_channels[..],
        ),
        (
            files::QUADROTOR_SENSOR,
            files::QUADROTOR_ESTIMATOR,
            &plain_channels[..],
        ),
    ] {
        let (s, e) = (parse(sensor).unwrap(), parse(estimator).unwrap());
        for c in channels {
            // The sensor reads the plant's output of the channel's name and its reading is the
            // estimator's input of the same name.
            assert_eq!(
                s.variable_by_name(c).unwrap().causality,
                Causality::Input,
                "{c}"
            );
            let measured = format!("{c}_meas");
            assert_eq!(
                s.variable_by_name(&measured).unwrap().causality,
                Causality::Output
            );
            assert_eq!(
                e.variable_by_name(&measured).unwrap().causality,
                Causality::Input
            );
        }
        assert_eq!(
            s.variable_by_name("valid").unwrap().causality,
            Causality::Output
        );
        assert_eq!(
            e.variable_by_name("valid").unwrap().causality,
            Causality::Input
        );
        // The sensor's model parameters are the estimator's, by name, with the same start.
        for name in [
            "sample_period",
            "sigma_position",
            "sigma_angle",
            "sigma_velocity",
            "sigma_rate",
            "bias_position",
            "bias_angle",
            "bias_velocity",
            "bias_rate",
            "latency",
            "measure_position",
            "measure_angle",
            "measure_velocity",
            "measure_rate",
        ] {
            let (a, b) = (
                s.variable_by_name(name).unwrap(),
                e.variable_by_name(name).unwrap(),
            );
            assert_eq!(a.causality, Causality::Parameter, "{name}");
            assert_eq!(b.causality, Causality::Parameter, "{name}");
            assert_eq!(a.start, b.start, "{name}");
            assert_eq!(a.value_type, b.value_type, "{name}");
        }
        for name in [
            "noise_seed",
            "dropout_rate",
            "outlier_rate",
            "outlier_scale",
        ] {
            assert!(s.variable_by_name(name).is_some(), "{name}");
        }
        for name in ["F1", "F2"] {
            assert_eq!(
                e.variable_by_name(name).unwrap().causality,
                Causality::Input
            );
        }
        for name in [
            "nis",
            "nis_channels",
            "gated_channels",
            "initialized",
            "mass_error_est",
        ] {
            assert_eq!(
                e.variable_by_name(name).unwrap().causality,
                Causality::Output,
                "{name}"
            );
        }
        // Every output is calculated, every parameter has a start value.
        for v in s.variables.iter().chain(e.variables.iter()) {
            match v.causality {
                Causality::Output => assert_eq!(v.initial, Initial::Calculated, "{}", v.name),
                Causality::Parameter => assert_ne!(v.start, Start::None, "{}", v.name),
                _ => {}
            }
        }
    }
    let load = parse(files::LOAD_ESTIMATOR).unwrap();
    for name in [
        "F_Ly_est",
        "F_Lz_est",
        "F_Qy_est",
        "F_Qz_est",
        "cable_slack_est",
        "rigid_rod",
    ] {
        assert!(load.variable_by_name(name).is_some(), "{name}");
    }
    let plain = parse(files::QUADROTOR_ESTIMATOR).unwrap();
    assert!(plain.variable_by_name("m_L").is_none() && plain.variable_by_name("F_y_est").is_some());
}
