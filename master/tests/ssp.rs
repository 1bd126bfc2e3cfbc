//! SSP systems: SSD parsing (prefixed and default-namespace documents, parameter values,
//! default experiment), the checks before instantiation (components, connectors, causality,
//! types, parameters) with their messages, and Jacobi / Gauss-Seidel stepping, Discard and
//! Error on systems of the independent C FMU "counter" (tests/data/counter.c).

mod common;

use std::path::{Path, PathBuf};

use quadload_master::ssd::parse_ssd;
use quadload_master::system::{Stepping, System, SystemOptions};
use quadload_master::{MasterError, StopReason};

const HEAD: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="pair">"#;

fn counter_component(name: &str, params: &str) -> String {
    format!(
        r#"<ssd:Component name="{name}" type="application/x-fmu-sharedlibrary" source="resources/counter.fmu">
  <ssd:Connectors>
    <ssd:Connector name="x" kind="output"><ssc:Real/></ssd:Connector>
    <ssd:Connector name="n" kind="output"><ssc:Integer/></ssd:Connector>
    <ssd:Connector name="u" kind="input"><ssc:Real/></ssd:Connector>
  </ssd:Connectors>
  {params}
</ssd:Component>"#
    )
}

fn binding(values: &str) -> String {
    format!(
        r#"<ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues><ssv:ParameterSet version="1.0" name="p"><ssv:Parameters>{values}</ssv:Parameters></ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>"#
    )
}

fn connection(a: &str, ac: &str, b: &str, bc: &str) -> String {
    format!(
        r#"<ssd:Connection startElement="{a}" startConnector="{ac}" endElement="{b}" endConnector="{bc}"/>"#
    )
}

/// Two counters `a` and `b`, a.x -> b.u and b.x -> a.u; `b` starts at x = 2.
fn pair_ssd(extra_a: &str, connections: &[String]) -> String {
    format!(
        "{HEAD}<ssd:System name=\"root\"><ssd:Elements>{}{}</ssd:Elements><ssd:Connections>{}</ssd:Connections></ssd:System>\
         <ssd:DefaultExperiment startTime=\"0\" stopTime=\"0.3\"/></ssd:SystemStructureDescription>",
        counter_component("a", extra_a),
        counter_component("b", &binding(r#"<ssv:Parameter name="x"><ssv:Real value="2"/></ssv:Parameter>"#)),
        connections.concat()
    )
}

fn default_connections() -> Vec<String> {
    vec![
        connection("a", "x", "b", "u"),
        connection("b", "x", "a", "u"),
    ]
}

/// `SystemStructure.ssd` with resources/counter.fmu in a fresh folder.
fn extracted(ssd: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("resources")).unwrap();
    common::counter_fmu(&dir.path().join("resources"), false);
    let path = dir.path().join("SystemStructure.ssd");
    std::fs::write(&path, ssd).unwrap();
    (dir, path)
}

fn open_err(ssd: &str) -> String {
    let (_dir, path) = extracted(ssd);
    match System::open(&path) {
        Ok(_) => panic!("the system opened"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn parses_prefixed_and_default_namespace_documents() {
    let doc = parse_ssd(&pair_ssd("", &default_connections())).unwrap();
    assert_eq!(doc.name, "pair");
    assert_eq!(doc.version, "1.0");
    let comps: Vec<_> = doc
        .system
        .elements
        .as_ref()
        .unwrap()
        .items
        .iter()
        .filter_map(|i| match i {
            quadload_master::ssd::ElementItem::Component(c) => Some(c),
            _ => None,
        })
        .collect();
    assert_eq!(comps.len(), 2);
    assert_eq!(comps[0].source, "resources/counter.fmu");
    let kinds: Vec<_> = comps[0]
        .connectors
        .as_ref()
        .unwrap()
        .connectors
        .iter()
        .map(|c| (c.name.as_str(), c.kind.as_str(), c.declared_type().unwrap()))
        .collect();
    use quadload_master::variable::VarType;
    assert_eq!(
        kinds,
        [
            ("x", "output", Some(VarType::Real)),
            ("n", "output", Some(VarType::Integer)),
            ("u", "input", Some(VarType::Real))
        ]
    );
    let set = comps[1].parameter_bindings.as_ref().unwrap().bindings[0]
        .values
        .as_ref()
        .unwrap()
        .parameter_set
        .as_ref()
        .unwrap();
    let values = set.values().unwrap();
    assert_eq!(values.len(), 1);
    assert_eq!(
        (
            values[0].name.as_str(),
            values[0].ty,
            values[0].value.as_str()
        ),
        ("x", VarType::Real, "2")
    );
    let conns = &doc.system.connections.as_ref().unwrap().connections;
    assert_eq!(conns[1].describe(), "b.x -> a.u");
    let de = doc.default_experiment.as_ref().unwrap();
    assert_eq!((de.start_time, de.stop_time), (Some(0.0), Some(0.3)));

    // A default namespace (no prefixes), and components not contiguous with another element
    // between them.
    let plain = r#"<SystemStructureDescription xmlns="http://ssp-standard.org/SSP1/SystemStructureDescription" version="1.0" name="n">
      <System name="s"><Elements><Component name="a" source="a.fmu"/><SignalDictionaryReference name="d" dictionary="x"/><Component name="b" source="b.fmu"/></Elements></System></SystemStructureDescription>"#;
    let doc = parse_ssd(plain).unwrap();
    assert_eq!(doc.system.elements.as_ref().unwrap().items.len(), 3);
    assert!(doc.default_experiment.is_none());

    assert!(parse_ssd("<ssd:SystemStructureDescription").is_err());
}

#[test]
fn opens_a_checked_system() {
    let (_dir, path) = extracted(&pair_ssd("", &default_connections()));
    let sys = System::open(&path).unwrap();
    assert_eq!(sys.components.len(), 2);
    assert_eq!(sys.connections.len(), 2);
    assert_eq!(
        sys.column_names(),
        ["a.x", "a.n", "a.u", "b.x", "b.n", "b.u"]
    );
    assert_eq!(sys.default_stop, Some(0.3));
    assert!(sys.warnings.is_empty());
    let table = quadload_master::system::parameter_table(&sys);
    assert_eq!(table.get("b.x").map(String::as_str), Some("2.0"));
}

#[test]
fn connection_errors_name_the_element_the_connector_and_what_was_expected() {
    let cases: Vec<(Vec<String>, &[&str])> = vec![
        (
            vec![connection("c", "x", "b", "u")],
            &[
                "connection c.x -> b.u",
                "startElement \"c\" is not a component",
                "a, b",
            ],
        ),
        (
            vec![connection("a", "x", "zz", "u")],
            &["endElement \"zz\" is not a component"],
        ),
        (
            vec![connection("a", "y", "b", "u")],
            &[
                "startConnector \"y\" is not a connector of component \"a\"",
                "no variable \"y\"",
            ],
        ),
        (
            vec![connection("a", "enable", "b", "u")],
            &[
                "not a connector of component \"a\"",
                "has a variable \"enable\"",
                "<Connectors>",
            ],
        ),
        (
            vec![connection("a", "u", "b", "u")],
            &[
                "connection a.u -> b.u",
                "startConnector a.u is an input",
                "expected an output",
            ],
        ),
        (
            vec![connection("a", "x", "b", "x")],
            &["endConnector b.x is an output", "expected an input"],
        ),
        (
            vec![connection("a", "n", "b", "u")],
            &["a.n is Integer but b.u is Real", "expected the same type"],
        ),
        (
            vec![
                connection("a", "x", "b", "u"),
                connection("b", "x", "b", "u"),
            ],
            &["connection b.x -> b.u", "already connected to a.x"],
        ),
    ];
    for (conns, wanted) in cases {
        let msg = open_err(&pair_ssd("", &conns));
        for w in wanted {
            assert!(msg.contains(w), "{w:?} not in {msg:?}");
        }
    }
    // Connections to the system's own connectors are refused.
    let msg = open_err(&pair_ssd(
        "",
        &[r#"<ssd:Connection startConnector="in" endElement="b" endConnector="u"/>"#.to_string()],
    ));
    assert!(msg.contains("no startElement"), "{msg}");
}

#[test]
fn connector_and_parameter_errors() {
    let bad_connector = pair_ssd("", &[]).replace(
        r#"<ssd:Connector name="n" kind="output"><ssc:Integer/></ssd:Connector>"#,
        r#"<ssd:Connector name="nn" kind="output"><ssc:Integer/></ssd:Connector>"#,
    );
    let msg = open_err(&bad_connector);
    assert!(
        msg.contains("component \"a\", connector \"nn\"") && msg.contains("no variable \"nn\""),
        "{msg}"
    );
    let wrong_kind = pair_ssd("", &[]).replacen(
        r#"<ssd:Connector name="u" kind="input">"#,
        r#"<ssd:Connector name="u" kind="output">"#,
        1,
    );
    let msg = open_err(&wrong_kind);
    assert!(
        msg.contains("kind \"output\"") && msg.contains("causality \"input\""),
        "{msg}"
    );
    let wrong_type = pair_ssd("", &[]).replacen(
        r#"<ssd:Connector name="x" kind="output"><ssc:Real/>"#,
        r#"<ssd:Connector name="x" kind="output"><ssc:Boolean/>"#,
        1,
    );
    let msg = open_err(&wrong_type);
    assert!(
        msg.contains("declared Boolean") && msg.contains("is Real"),
        "{msg}"
    );

    let unknown_param = pair_ssd(
        &binding(r#"<ssv:Parameter name="nope"><ssv:Real value="1"/></ssv:Parameter>"#),
        &default_connections(),
    );
    let msg = open_err(&unknown_param);
    assert!(
        msg.contains("component \"a\"") && msg.contains("\"nope\""),
        "{msg}"
    );
    let bad_value = pair_ssd(
        &binding(r#"<ssv:Parameter name="error_at"><ssv:Real value="soon"/></ssv:Parameter>"#),
        &default_connections(),
    );
    let msg = open_err(&bad_value);
    assert!(
        msg.contains("\"soon\"") && msg.contains("error_at"),
        "{msg}"
    );
    let wrong_param_type = pair_ssd(
        &binding(r#"<ssv:Parameter name="error_at"><ssv:Integer value="1"/></ssv:Parameter>"#),
        &default_connections(),
    );
    let msg = open_err(&wrong_param_type);
    assert!(
        msg.contains("given as Integer but the variable is Real"),
        "{msg}"
    );

    let missing_fmu = pair_ssd("", &[]).replacen("resources/counter.fmu", "resources/gone.fmu", 1);
    let msg = open_err(&missing_fmu);
    assert!(
        msg.contains("component \"a\": source \"resources/gone.fmu\" does not exist"),
        "{msg}"
    );

    let nested = pair_ssd("", &[]).replace(
        "</ssd:Elements>",
        "<ssd:System name=\"inner\"/></ssd:Elements>",
    );
    assert!(open_err(&nested).contains("nested systems are not supported"));
}

/// The pair of counters stepped by hand: x += u h, where u is the other's x as the mode sees it.
/// The first row is the initial state; each row is labelled with the time of its state.
fn expected(steps: usize, h: f64, gauss_seidel: bool) -> Vec<[f64; 7]> {
    let (mut xa, mut xb) = (1.0f64, 2.0f64);
    // Jacobi starts from zero inputs, as fmpy; Gauss-Seidel from the initial outputs.
    let (mut ua, mut ub) = if gauss_seidel { (xb, xa) } else { (0.0, 0.0) };
    let mut t = 0.0f64;
    let mut rows = vec![[t, xa, 0.0, ua, xb, 0.0, ub]];
    for k in 0..steps {
        if gauss_seidel {
            xa += ua * h;
            ub = xa;
            xb += ub * h;
            ua = xb;
        } else {
            xa += ua * h;
            xb += ub * h;
            ub = xa;
            ua = xb;
        }
        let n = (k + 1) as f64;
        t += h;
        rows.push([t, xa, n, ua, xb, n, ub]);
    }
    rows
}

#[test]
fn jacobi_and_gauss_seidel_stepping() {
    let (_dir, path) = extracted(&pair_ssd("", &default_connections()));
    let sys = System::open(&path).unwrap();
    for (stepping, gs) in [(Stepping::Jacobi, false), (Stepping::GaussSeidel, true)] {
        let r = sys
            .simulate(
                &SystemOptions {
                    step: Some(0.1),
                    stepping,
                    ..Default::default()
                },
                &mut |_, _| {},
            )
            .unwrap();
        assert_eq!(r.stop_reason, StopReason::Completed);
        // fmpy's loop: while time < 0.3 with time accumulated: 0, 0.1, 0.2 and
        // 0.30000000000000004 is not < 0.3.
        let want = expected(3, 0.1, gs);
        assert_eq!(r.len(), want.len(), "{stepping:?}");
        for (i, w) in want.iter().enumerate() {
            assert_eq!(r.row(i), &w[..], "{stepping:?} row {i}");
        }
    }
    // The CSV header names component.connector.
    let r = sys
        .simulate(&SystemOptions::default(), &mut |_, _| {})
        .unwrap();
    let mut csv = Vec::new();
    r.write_csv_to(&mut csv).unwrap();
    let text = String::from_utf8(csv).unwrap();
    assert!(
        text.starts_with(
            "time,a.x,a.n,a.u,b.x,b.n,b.u\n0.0,1.0,0,0.0,2.0,0,0.0\n0.003,1.0,1,2.0,2.0,1,1.0\n"
        ),
        "{text}"
    );
    // Default step: stop / 100 (fmpy's default), 100 steps to 0.3, after the initial row.
    assert_eq!(r.len(), 101);
}

#[test]
fn an_ssp_archive_runs_like_its_extracted_folder() {
    let (dir, ssd_path) = extracted(&pair_ssd("", &default_connections()));
    let ssp = dir.path().join("pair.ssp");
    common::write_zip(
        &ssp,
        &[
            ("SystemStructure.ssd", std::fs::read(&ssd_path).unwrap()),
            (
                "resources/counter.fmu",
                std::fs::read(dir.path().join("resources/counter.fmu")).unwrap(),
            ),
        ],
    );
    let opts = SystemOptions {
        step: Some(0.05),
        ..Default::default()
    };
    let a = System::open(&ssp)
        .unwrap()
        .simulate(&opts, &mut |_, _| {})
        .unwrap();
    let b = System::open(&ssd_path)
        .unwrap()
        .simulate(&opts, &mut |_, _| {})
        .unwrap();
    assert_eq!(a.data, b.data);
    assert_eq!(a.len(), 7);

    // A component whose source climbs out of the package is refused, even where a real FMU
    // lies at the place it points to (the archive is extracted into a temporary folder).
    for source in [
        "../../../../../../../../tmp/counter.fmu",
        "/tmp/counter.fmu",
    ] {
        std::fs::copy(dir.path().join("resources/counter.fmu"), "/tmp/counter.fmu").unwrap();
        let outside = dir.path().join("outside.ssp");
        let ssd = std::fs::read_to_string(&ssd_path)
            .unwrap()
            .replace("resources/counter.fmu", source);
        common::write_zip(&outside, &[("SystemStructure.ssd", ssd.into_bytes())]);
        let e = System::open(&outside).err().unwrap().to_string();
        assert!(
            e.contains("lies outside the package") && e.contains(source),
            "{e}"
        );
    }

    // One budget for the package and every FMU it names: two components of the same FMU
    // unpack it twice, and a budget for one copy is not enough.
    let fmu_bytes = {
        let mut a = zip::ZipArchive::new(
            std::fs::File::open(dir.path().join("resources/counter.fmu")).unwrap(),
        )
        .unwrap();
        (0..a.len())
            .map(|i| a.by_index(i).unwrap().size())
            .sum::<u64>()
    };
    let ssp_bytes = std::fs::read(&ssd_path).unwrap().len() as u64
        + std::fs::metadata(dir.path().join("resources/counter.fmu"))
            .unwrap()
            .len();
    let limits = |total_bytes| quadload_master::archive::Limits {
        total_bytes,
        ..Default::default()
    };
    assert!(System::open_within(&ssp, limits(ssp_bytes + 2 * fmu_bytes)).is_ok());
    let e = System::open_within(&ssp, limits(ssp_bytes + fmu_bytes + fmu_bytes / 2))
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("unpacks to more than"), "{e}");

    std::fs::write(dir.path().join("broken.ssp"), b"not a zip").unwrap();
    let e = System::open(&dir.path().join("broken.ssp")).err().unwrap();
    assert!(e.to_string().contains("not a readable zip archive"), "{e}");
    let e = System::open(Path::new("/nonexistent/x.ssp")).err().unwrap();
    assert!(e.to_string().contains("does not exist"), "{e}");
}

#[test]
fn discard_ends_the_run_and_error_keeps_the_rows() {
    let discard = pair_ssd(
        &binding(r#"<ssv:Parameter name="discard_at"><ssv:Real value="0.25"/></ssv:Parameter>"#),
        &default_connections(),
    );
    let (_dir, path) = extracted(&discard);
    let r = System::open(&path)
        .unwrap()
        .simulate(
            &SystemOptions {
                step: Some(0.1),
                ..Default::default()
            },
            &mut |_, _| {},
        )
        .unwrap();
    assert_eq!(r.len(), 3, "the initial row, 0.1 and 0.2");
    match r.stop_reason {
        StopReason::Discarded {
            last_successful_time,
        } => assert!((last_successful_time - 0.2).abs() < 1e-12),
        other => panic!("{other:?}"),
    }

    let error = pair_ssd(
        &binding(r#"<ssv:Parameter name="error_at"><ssv:Real value="0.15"/></ssv:Parameter>"#),
        &default_connections(),
    );
    let (_dir, path) = extracted(&error);
    let e = System::open(&path)
        .unwrap()
        .simulate(
            &SystemOptions {
                step: Some(0.1),
                stepping: Stepping::GaussSeidel,
                ..Default::default()
            },
            &mut |_, _| {},
        )
        .err()
        .unwrap();
    let msg = e.to_string();
    assert!(
        msg.contains("a: fmi2DoStep returned fmi2Error at t = 0.1"),
        "{msg}"
    );
    assert!(matches!(e, MasterError::Fmi { .. }));
    assert_eq!(
        e.partial_result().unwrap().len(),
        2,
        "the initial row and 0.1"
    );
}

/// A session (instantiated once, reset between runs) gives each run exactly what a fresh
/// system gives with the same parameter values, whatever ran before it: another value, a run
/// that failed with fmi2Error.
#[test]
fn a_session_runs_like_fresh_systems_whatever_ran_before() {
    let options = SystemOptions {
        step: Some(0.1),
        stepping: Stepping::GaussSeidel,
        ..Default::default()
    };
    let fresh = |extra_a: &str| {
        let (_dir, path) = extracted(&pair_ssd(extra_a, &default_connections()));
        let r = System::open(&path)
            .unwrap()
            .simulate(&options, &mut |_, _| {});
        r.map(|r| r.data).map_err(|e| e.to_string())
    };
    let x5 = binding(r#"<ssv:Parameter name="x"><ssv:Real value="5"/></ssv:Parameter>"#);
    let failing =
        binding(r#"<ssv:Parameter name="error_at"><ssv:Real value="0.15"/></ssv:Parameter>"#);
    let (plain, five, fails) = (fresh(""), fresh(&x5), fresh(&failing));
    assert!(plain.is_ok() && five.is_ok() && fails.is_err());
    assert_ne!(plain, five);

    let (_dir, path) = extracted(&pair_ssd("", &default_connections()));
    let system = System::open(&path).unwrap();
    let mut session = system.session(false).unwrap();
    let x = system.parameter_override("a", "x", "5").unwrap();
    let error_at = system.parameter_override("a", "error_at", "0.15").unwrap();
    let mut run = |overrides: &[quadload_master::system::Override]| {
        session
            .simulate(&options, overrides)
            .map(|r| r.data)
            .map_err(|e| e.to_string())
    };
    for (overrides, want) in [
        (vec![], &plain),
        (vec![x.clone()], &five),
        (vec![error_at.clone()], &fails),
        (vec![], &plain),
        (vec![x.clone(), error_at], &fails),
        (vec![x], &five),
    ] {
        assert_eq!(&run(&overrides), want, "overrides {overrides:?}");
    }
    assert_eq!((session.runs, session.reinstantiated), (6, 0));
}

#[test]
fn parameter_overrides_name_what_is_wrong() {
    let (_dir, path) = extracted(&pair_ssd("", &default_connections()));
    let system = System::open(&path).unwrap();
    let err = |c: &str, v: &str, t: &str| {
        system
            .parameter_override(c, v, t)
            .err()
            .unwrap()
            .to_string()
    };
    let e = err("c", "x", "1");
    assert!(e.contains("component") && e.contains("\"c\""), "{e}");
    let e = err("a", "nope", "1");
    assert!(e.contains("nope"), "{e}");
    let e = err("a", "x", "one");
    assert!(e.contains("one") && e.contains("x"), "{e}");
    // An output cannot be set.
    let e = err("a", "n", "1");
    assert!(e.contains("n") && e.contains("causality"), "{e}");
}

/// A driven input: the session writes the signal's value at each step's start into the
/// connector, held over the step (the counter integrates it exactly: x += u h); a connected
/// input, an output or an unknown name cannot be driven.
#[test]
fn a_driven_input_follows_its_signal_and_only_free_inputs_are_driven() {
    let (_dir, path) = extracted(&pair_ssd("", &[connection("a", "x", "b", "u")]));
    let system = System::open(&path).unwrap();
    let ramp = |t: f64| 1.0 + t;
    let drive = system.drive("a", "u", &ramp).unwrap();
    let options = SystemOptions {
        step: Some(0.1),
        stepping: Stepping::GaussSeidel,
        ..Default::default()
    };
    let mut session = system.session(false).unwrap();
    let r = session.simulate_driven(&options, &[], &[drive]).unwrap();
    let x = r.column("a.x").unwrap();
    let u = r.column("a.u").unwrap();
    let mut want = 1.0;
    for k in 0..3 {
        assert!((u[k] - ramp(0.1 * k as f64)).abs() < 1e-12, "{u:?}");
        assert!((r.time()[k] - 0.1 * k as f64).abs() < 1e-12);
        want += ramp(0.1 * k as f64) * 0.1;
        assert!((x[k + 1] - want).abs() < 1e-12, "{x:?}");
    }
    // The same session without the drive: the free input is 0 again.
    let plain = session.simulate(&options, &[]).unwrap();
    assert!(plain.column("a.x").unwrap().iter().all(|&v| v == 1.0));

    let err = |c: &str, k: &str| system.drive(c, k, &ramp).err().unwrap().to_string();
    assert!(err("b", "u").contains("a connection drives it"));
    assert!(err("a", "x").contains("not a Real input"));
    assert!(err("c", "u").contains("\"c\""));
    assert!(err("a", "v").contains("a.v"));
}
