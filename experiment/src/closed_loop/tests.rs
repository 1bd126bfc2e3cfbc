//! The closed loops as the rigs describe them: connections, connectors and bindings of
//! the SSD, the options refused, a loop with a part between plant and tracker, and the
//! loops of every rig with its sensor and estimator.

use super::*;
use quadload_model_description::ModelInfo;
use quadload_physics::quadrotor::QuadrotorParams;
use quadload_physics::taut::STATE_NAMES;
use quadload_physics::{Params, State, Vehicle};
use quadload_reference::Reference;

/// The load vehicle's loop on the truth (plant and tracker alone: the loop before the
/// sensor and the estimator, whose SSD these tests pin down).
fn loop_of(controller: Controller) -> ClosedLoop {
    ClosedLoop {
        estimation: Estimation::Truth,
        ..estimated_loop_of(controller)
    }
}

/// The load vehicle's loop as every command flies it: on the estimate.
fn estimated_loop_of(controller: Controller) -> ClosedLoop {
    let reference = Reference {
        times: vec![0.0, 3.0],
        states: vec![State::zeros(), State::zeros()],
        inputs: vec![Default::default(), Default::default()],
    };
    let table = ReferenceTable::from_reference(reference, &Params::default());
    ClosedLoop::new(controller, table)
}

#[test]
fn extras_are_opt_in() {
    let plain = loop_of(Controller::Mpc).system_structure().unwrap();
    assert!(!plain.contains("rigid_rod") && !plain.contains("qp_solve_time"));
    let mut mpc = loop_of(Controller::Mpc);
    mpc.link = Link::RigidRod;
    mpc.extra_outputs.push("qp_solve_time".into());
    let mpc = mpc.system_structure().unwrap();
    assert!(mpc.contains(
        "<ssv:Parameter name=\"rigid_rod\"><ssv:Boolean value=\"true\"/></ssv:Parameter>"
    ));
    assert!(mpc.contains("<ssd:Connector name=\"qp_solve_time\" kind=\"output\">"));
    let mut lqr = loop_of(Controller::Lqr);
    lqr.link = Link::RigidRod;
    let lqr = lqr.system_structure().unwrap();
    assert!(lqr.contains("rigid_rod") && !lqr.contains("qp_solve_time"));
}

#[test]
fn an_output_the_controller_lacks_is_refused_by_name() {
    let mut lqr = loop_of(Controller::Lqr);
    lqr.extra_outputs.push("qp_solve_time".into());
    let e = lqr.system_structure().unwrap_err().to_string();
    assert!(
        e.contains("LqrTracker") && e.contains("qp_solve_time"),
        "{e}"
    );
}

#[test]
fn every_measurement_and_command_is_connected_by_name() {
    let ssd = loop_of(Controller::Lqr).system_structure().unwrap();
    for state in quadload_physics::taut::STATE_NAMES {
        assert!(ssd.contains(&format!(
            "startElement=\"plant\" startConnector=\"{state}\" endElement=\"controller\" endConnector=\"{state}\""
        )));
    }
    let first_connection = ssd.find("<ssd:Connection ").unwrap();
    assert!(ssd[first_connection..]
        .starts_with("<ssd:Connection startElement=\"controller\" startConnector=\"F1\""));
    assert!(ssd.contains("<ssd:Connector name=\"cable_slack\" kind=\"output\"><ssc:Boolean/>"));
    assert!(ssd.contains("stopTime=\"5.0\""));
}

fn quadrotor_loop_of(controller: Controller) -> ClosedLoop<6, 2> {
    let vehicle = QuadrotorParams::default();
    let x = vehicle.hover_state(0.5, 1.0);
    let u = vehicle.hover_input();
    let reference = Reference {
        times: vec![0.0, 3.0],
        states: vec![x, x],
        inputs: vec![u, u],
    };
    ClosedLoop {
        estimation: Estimation::Truth,
        ..ClosedLoop::new(
            controller,
            ReferenceTable::from_reference(reference, &vehicle),
        )
    }
}

#[test]
fn the_plain_quadrotor_flies_its_own_plant_and_controllers_with_every_variant() {
    for controller in Controller::ALL {
        for variant in [None, Some(Variant::Paper), Some(Variant::Ours)] {
            let mut closed_loop = quadrotor_loop_of(controller);
            closed_loop.variant = variant;
            closed_loop.validate().unwrap();
            let ssd = closed_loop.system_structure().unwrap();
            let tracker = &closed_loop.controller_fmu().model.model_identifier;
            assert!(
                ssd.contains("source=\"resources/QuadrotorPlant.fmu\""),
                "{ssd}"
            );
            assert!(ssd.contains(&format!("source=\"resources/{tracker}.fmu\"")));
            for state in <QuadrotorParams as Vehicle<6, 2>>::STATE_NAMES {
                assert!(ssd.contains(&format!(
                    "startElement=\"plant\" startConnector=\"{state}\" endElement=\"controller\" endConnector=\"{state}\""
                )));
            }
            // The plant starts at the reference's first knot; it has no load to bind.
            assert!(
                ssd.contains("<ssv:Parameter name=\"y\"><ssv:Real value=\"0.5\"/></ssv:Parameter>")
            );
            assert!(!ssd.contains("m_L") && !ssd.contains("rigid_rod"));
            assert!(ssd.contains("<ssd:Connector name=\"y_ref\" kind=\"output\">"));
        }
    }
    assert_eq!(
        quadrotor_loop_of(Controller::Mpc).system_name(),
        "QuadrotorMpc"
    );
}

#[test]
fn a_load_mass_or_a_rod_for_the_plain_quadrotor_is_refused_naming_the_option() {
    let mut closed_loop = quadrotor_loop_of(Controller::Lqr);
    closed_loop.plant_m_l = Some(0.1);
    let e = closed_loop.validate().unwrap_err().to_string();
    assert!(
        e.contains("--plant-m-L") && e.contains("QuadrotorPlant"),
        "{e}"
    );
    let mut closed_loop = quadrotor_loop_of(Controller::Lqr);
    closed_loop.link = Link::RigidRod;
    let e = closed_loop.validate().unwrap_err().to_string();
    assert!(e.contains("--rigid-rod"), "{e}");
}

#[test]
fn every_rig_declares_its_limits_and_sample_period() {
    for rig in [&LOAD_RIG, &QUADROTOR_RIG] {
        for spec in &rig.controllers {
            for name in [LIMIT_NAMES.0, LIMIT_NAMES.1, "sample_period"] {
                real_start(spec.model, name).unwrap();
            }
            assert_eq!(spec.vehicle, rig.vehicle);
        }
        assert_eq!(rig.plant.vehicle, rig.vehicle);
    }
}

/// A part between plant and tracker for the tests alone: it takes the load vehicle's state
/// and passes it on as `NAME_relayed`, offered to the parts after it under the state's own
/// names (the shape of a sensor or an estimator), and records a count of its own.
fn relay() -> &'static Part {
    relay_of("")
}

/// The relay whose inputs are the state's names with `suffix`.
fn relay_of(suffix: &str) -> &'static Part {
    let mut variables = String::new();
    for (k, name) in STATE_NAMES.iter().enumerate() {
        variables.push_str(&format!(
            "<ScalarVariable name=\"{name}{suffix}\" valueReference=\"{k}\" causality=\"input\" \
             variability=\"continuous\"><Real start=\"0\"/></ScalarVariable>\n\
             <ScalarVariable name=\"{name}_relayed\" valueReference=\"{}\" causality=\"output\" \
             variability=\"continuous\"><Real/></ScalarVariable>\n",
            k + 100
        ));
    }
    let xml = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription fmiVersion=\"2.0\" \
         modelName=\"Relay\" guid=\"{{00000000-0000-0000-0000-000000000001}}\">\n\
         <CoSimulation modelIdentifier=\"Relay\"/>\n<ModelVariables>\n{variables}\
         <ScalarVariable name=\"relayed\" valueReference=\"200\" causality=\"output\" \
         variability=\"discrete\"><Integer/></ScalarVariable>\n\
         </ModelVariables>\n<ModelStructure/>\n</fmiModelDescription>\n"
    );
    let model: &'static ModelInfo =
        Box::leak(Box::new(quadload_model_description::parse(&xml).unwrap()));
    let fmu: &'static FmuSpec = Box::leak(Box::new(FmuSpec {
        xml: Box::leak(xml.into_boxed_str()),
        model,
        library: "librelay.so",
        takes_reference: false,
        takes_corridor: false,
        vehicle: LOAD_RIG.vehicle,
    }));
    let offers: Vec<(&'static str, &'static str)> = STATE_NAMES
        .iter()
        .map(|name| -> (&'static str, &'static str) {
            (Box::leak(format!("{name}_relayed").into_boxed_str()), name)
        })
        .collect();
    Box::leak(Box::new(Part {
        recorded: &["relayed"],
        offers: Box::leak(offers.into_boxed_slice()),
        ..Part::new(Role::Sensor, fmu)
    }))
}

/// The load vehicle's rig with `between` inserted: what the next part added to every loop
/// changes, and nothing else.
fn rig_with(between: &'static [Part]) -> &'static Rig {
    Box::leak(Box::new(Rig {
        between,
        controllers: LOAD_RIG.controllers,
        plant: LOAD_RIG.plant,
        ..LOAD_RIG
    }))
}

/// A connection as (source component, output, destination component, input).
fn named<'a>(
    spec: &LoopSpec,
    w: &'a wiring::Wire,
) -> (&'static str, &'a str, &'static str, &'a str) {
    (
        spec.parts[w.from.0].role.component(),
        w.from.1.as_str(),
        spec.parts[w.to.0].role.component(),
        w.to.1.as_str(),
    )
}

#[test]
fn a_part_between_plant_and_tracker_is_one_entry_of_the_rig() {
    let relay = relay();
    let mut closed_loop = estimated_loop_of(Controller::Mpc);
    closed_loop.reference.rig = rig_with(std::slice::from_ref(relay));
    closed_loop.free_inputs.push("F_Ly".into());
    closed_loop.extra_outputs.push(QP_SOLVE_TIME.into());
    closed_loop.validate().unwrap();
    let spec = closed_loop.loop_spec();
    let roles: Vec<Role> = spec.parts.iter().map(|p| p.role).collect();
    assert_eq!(roles, [Role::Plant, Role::Sensor, Role::Tracker]);
    let wiring = spec.wire().unwrap();
    let connections: Vec<_> = wiring.connections.iter().map(|w| named(&spec, w)).collect();
    // Stepping order: the relayed state into the tracker, the tracker's commands, the
    // plant's state into the relay (the relay steps first, on the plant's state of the
    // step's start); the tracker reads the relay, never the plant.
    let relayed: Vec<String> = STATE_NAMES.iter().map(|n| format!("{n}_relayed")).collect();
    let mut expected = Vec::new();
    for (name, out) in STATE_NAMES.iter().zip(&relayed) {
        expected.push(("sensor", out.as_str(), "controller", *name));
    }
    expected.push(("controller", "F1", "plant", "F1"));
    expected.push(("controller", "F2", "plant", "F2"));
    for name in STATE_NAMES {
        expected.push(("plant", name, "sensor", name));
    }
    assert_eq!(connections, expected);
    // The relay's connectors: its inputs, its outputs, what it records.
    let relay_connectors: Vec<(&str, &str)> = wiring.connectors[1]
        .iter()
        .map(|c| (c.name.as_str(), c.kind))
        .collect();
    let mut expected: Vec<(&str, &str)> = STATE_NAMES.iter().map(|n| (*n, "input")).collect();
    expected.extend(relayed.iter().map(|n| (n.as_str(), "output")));
    expected.push(("relayed", "output"));
    assert_eq!(relay_connectors, expected);
    // The plant and the tracker keep what they show in the plain loop.
    let plain = loop_of(Controller::Mpc);
    let mut plain_spec = plain.loop_spec();
    plain_spec.free_inputs.push((Role::Plant, "F_Ly".into()));
    plain_spec
        .extra_recorded
        .push((Role::Tracker, QP_SOLVE_TIME.into()));
    let plain_wiring = plain_spec.wire().unwrap();
    assert_eq!(wiring.connectors[0], plain_wiring.connectors[0]);
    assert_eq!(wiring.connectors[2], plain_wiring.connectors[1]);

    // The SSD: the relay's component between the two, no parameters of its own, and a
    // package the master's SSD reader takes (every connection naming declared connectors).
    let ssd = closed_loop.system_structure().unwrap();
    assert!(ssd.contains(
        "<ssd:Component name=\"sensor\" type=\"application/x-fmu-sharedlibrary\" source=\"resources/Relay.fmu\">"
    ));
    let plant_at = ssd.find("name=\"plant\"").unwrap();
    let sensor_at = ssd.find("name=\"sensor\"").unwrap();
    let controller_at = ssd.find("name=\"controller\"").unwrap();
    assert!(plant_at < sensor_at && sensor_at < controller_at);
    assert!(!ssd.contains("name=\"sensor\" version"), "{ssd}");
    let document = quadload_master::ssd::parse_ssd(&ssd).unwrap();
    assert_eq!(document.system.name, "closed_loop");
    assert_eq!(
        ssd.matches("<ssd:Connection ").count(),
        2 + 2 * STATE_NAMES.len()
    );
}

#[test]
fn an_input_no_part_feeds_is_refused_naming_it_and_the_order_is_the_loop_s() {
    // A relay that offers nothing under the state's names: the tracker reads the nearest
    // part upstream that outputs them, the plant.
    let deaf = Box::leak(Box::new(Part {
        offers: &[],
        ..*relay()
    }));
    let mut closed_loop = estimated_loop_of(Controller::Lqr);
    closed_loop.reference.rig = rig_with(std::slice::from_ref(deaf));
    let wiring = closed_loop.loop_spec().wire().unwrap();
    assert!(wiring
        .connections
        .iter()
        .any(|w| w.from == (0, "y_L".to_string()) && w.to == (2, "y_L".to_string())));
    // A relay whose inputs no part outputs is refused, naming the input and the part.
    let mut closed_loop = estimated_loop_of(Controller::Lqr);
    closed_loop.reference.rig = rig_with(std::slice::from_ref(relay_of("_raw")));
    let e = closed_loop.system_structure().unwrap_err().to_string();
    assert!(
        e.contains("Relay") && e.contains("input y_L_raw of the sensor is fed by no part"),
        "{e}"
    );
    // A free input the loop feeds, or one that is no input, is refused.
    for name in ["F1", "y_L"] {
        let mut closed_loop = loop_of(Controller::Lqr);
        closed_loop.free_inputs.push(name.into());
        let e = closed_loop.system_structure().unwrap_err().to_string();
        assert!(e.contains(&format!("{name} is not an input")), "{e}");
    }
    // Parts that do not run from the plant to the tracker are refused.
    let mut spec = loop_of(Controller::Lqr).loop_spec();
    spec.parts.swap(0, 1);
    let e = spec.wire().unwrap_err().to_string();
    assert!(e.contains("plant to the tracker"), "{e}");
}

#[test]
fn every_loop_flies_plant_sensor_estimator_tracker_wired_by_name() {
    let load: (&[&str], &[&str], &[&str]) = (&STATE_NAMES, &LOAD_ESTIMATES, &LOAD_READINGS);
    let plain_states = <QuadrotorParams as Vehicle<6, 2>>::STATE_NAMES;
    let plain: (&[&str], &[&str], &[&str]) =
        (&plain_states, &QUADROTOR_ESTIMATES, &QUADROTOR_READINGS);
    for controller in Controller::ALL {
        let loops = [
            (estimated_loop_of(controller).loop_spec(), load),
            (
                ClosedLoop {
                    estimation: Estimation::Estimate,
                    ..quadrotor_loop_of(controller)
                }
                .loop_spec(),
                plain,
            ),
        ];
        for (spec, (states, estimates, readings)) in loops {
            let roles: Vec<Role> = spec.parts.iter().map(|p| p.role).collect();
            assert_eq!(
                roles,
                [Role::Plant, Role::Sensor, Role::Estimator, Role::Tracker]
            );
            let wiring = spec.wire().unwrap();
            let connections: Vec<_> = wiring.connections.iter().map(|w| named(&spec, w)).collect();
            for ((state, estimate), reading) in states.iter().zip(estimates).zip(readings) {
                // The tracker reads the estimate, never the plant or the readings; the
                // estimator every reading; the sensor the plant.
                assert!(connections.contains(&("estimator", *estimate, "controller", *state)));
                assert!(connections.contains(&("sensor", *reading, "estimator", *reading)));
                assert!(connections.contains(&("plant", *state, "sensor", *state)));
                assert!(!connections
                    .iter()
                    .any(|c| c.2 == "controller" && c.0 != "estimator" && c.3 == *state));
            }
            for f in ["F1", "F2"] {
                assert!(connections.contains(&("controller", f, "plant", f)));
                assert!(connections.contains(&("controller", f, "estimator", f)));
            }
            assert!(connections.contains(&("sensor", "valid", "estimator", "valid")));
            // Stepping order (the order components first appear): sensor, estimator,
            // tracker, plant, so each reads the outputs of the same instant.
            let mut order: Vec<&str> = Vec::new();
            for c in &connections {
                for name in [c.0, c.2] {
                    if !order.contains(&name) {
                        order.push(name);
                    }
                }
            }
            assert_eq!(order, ["sensor", "estimator", "controller", "plant"]);
        }
    }
}

#[test]
fn the_sensor_and_estimator_sample_at_the_tracker_s_period_unless_set_and_share_the_link() {
    let mut closed_loop = estimated_loop_of(Controller::Lqr);
    let spec = closed_loop.loop_spec();
    let period = real_start(closed_loop.controller_fmu().model, SAMPLE_PERIOD).unwrap();
    let bindings = closed_loop.bindings(&spec).unwrap();
    for (part, values) in spec.parts.iter().zip(&bindings) {
        if matches!(part.role, Role::Sensor | Role::Estimator) {
            assert_eq!(
                values,
                &vec![(SAMPLE_PERIOD.to_string(), Bound::Real(period))]
            );
        }
    }
    closed_loop.sensor_period = Some(0.02);
    closed_loop.link = Link::RigidRod;
    let bindings = closed_loop.bindings(&spec).unwrap();
    assert_eq!(
        bindings[1],
        vec![(SAMPLE_PERIOD.to_string(), Bound::Real(0.02))]
    );
    assert_eq!(
        bindings[2],
        vec![
            (SAMPLE_PERIOD.to_string(), Bound::Real(0.02)),
            ("rigid_rod".to_string(), Bound::Boolean(true)),
        ]
    );
    closed_loop.validate().unwrap();
    closed_loop.sensor_period = Some(-1.0);
    let e = closed_loop.validate().unwrap_err().to_string();
    assert!(e.contains("--sensor-period"), "{e}");
    // Every estimate and reading the rigs name is an output of their FMUs.
    for (fmu, names) in [
        (&package::LOAD_ESTIMATOR, &LOAD_ESTIMATES[..]),
        (&package::LOAD_SENSOR, &LOAD_READINGS[..]),
        (&package::QUADROTOR_ESTIMATOR, &QUADROTOR_ESTIMATES[..]),
        (&package::QUADROTOR_SENSOR, &QUADROTOR_READINGS[..]),
    ] {
        for name in names {
            assert!(
                wiring::connector(fmu.model, name).is_ok_and(|c| c.kind == "output"),
                "{name}"
            );
        }
    }
}
