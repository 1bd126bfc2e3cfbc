//! One system mixing an FMI 3.0 unit (bounce3) and an FMI 2.0 unit (counter), written by
//! the master's SSD writer in SSP 2.0 and in SSP 1.0, read back and stepped; the rows equal a
//! Jacobi loop written out by hand over the FMI 3.0 unit alone (driven call by call through
//! `fmi3::Host`) and the counter's closed form (x += u h).

use std::path::Path;

use quadload_master::fmi3::Host;
use quadload_master::fmu::Fmu;
use quadload_master::ssd_write::{ComponentSpec, SspVersion, SystemSpec};
use quadload_master::system::{Stepping, System, SystemOptions};
use quadload_master::MasterError;
use quadload_tests::counter::counter_fmu;
use quadload_tests::fmi3::bounce3_fmu;

const H: f64 = 0.01;
const STOP: f64 = 1.5;

/// The mixed system in `dir` as `version`: bounce3's h32 drives the counter's u, the
/// counter's x drives bounce3's u; bounce3's e bound to 0.6.
fn write_system(dir: &Path, version: SspVersion, file: &str) -> std::path::PathBuf {
    let ball = bounce3_fmu(dir, true);
    let counter = counter_fmu(dir, true);
    let ball_fmu = Fmu::open(&ball).unwrap();
    let counter_fmu = Fmu::open(&counter).unwrap();
    let spec = SystemSpec {
        name: "mixed".into(),
        version,
        components: vec![
            ComponentSpec::from_fmu(
                "ball",
                "bounce3.fmu",
                &ball_fmu,
                &["u", "h32", "bounces"],
                &[("e", "0.6"), ("label", "two words")],
            )
            .unwrap(),
            ComponentSpec::from_fmu("counter", "counter.fmu", &counter_fmu, &["u", "x"], &[])
                .unwrap(),
        ],
        connections: vec![
            ("ball".into(), "h32".into(), "counter".into(), "u".into()),
            ("counter".into(), "x".into(), "ball".into(), "u".into()),
        ],
        start: 0.0,
        stop: STOP,
        step: Some(H),
    };
    let path = dir.join(file);
    std::fs::write(&path, spec.to_xml()).unwrap();
    path
}

/// The same loop by hand: Jacobi, every connector starting at 0 (as fmpy).
fn by_hand(dir: &Path) -> Vec<[f64; 6]> {
    let ball = Fmu::open(&bounce3_fmu(dir, true)).unwrap();
    let mut host = Host::new(&ball, "ball").unwrap();
    host.enter_initialization(&ball, 0.0, &[("e", "0.6"), ("label", "two words")])
        .unwrap();
    host.exit_initialization().unwrap();
    let h32 = |host: &mut Host| host.get_float64(&[1], 2).unwrap()[0] as f32 as f64;
    let (mut ball_u, mut counter_u) = (0.0, 0.0);
    let mut counter_x = 1.0;
    let mut ball_h32 = h32(&mut host);
    let mut rows = vec![[0.0, ball_u, ball_h32, 0.0, counter_u, counter_x]];
    let mut time = 0.0;
    while time < STOP {
        host.set_float64(&[5], &[ball_u]).unwrap();
        host.do_step(time, H).unwrap();
        ball_h32 = h32(&mut host);
        counter_x += counter_u * H;
        ball_u = counter_x;
        counter_u = ball_h32;
        time += H;
        rows.push([time, ball_u, ball_h32, f64::NAN, counter_u, counter_x]);
    }
    rows
}

#[test]
fn a_mixed_fmi2_fmi3_system_in_ssp2_and_ssp1_equals_the_loop_by_hand() {
    let dir = tempfile::tempdir().unwrap();
    let expected = by_hand(dir.path());
    for (version, file) in [
        (SspVersion::V2, "mixed2.ssd"),
        (SspVersion::V1, "mixed1.ssd"),
    ] {
        let path = write_system(dir.path(), version, file);
        let xml = std::fs::read_to_string(&path).unwrap();
        match version {
            SspVersion::V2 => {
                assert!(xml.contains("version=\"2.0\""));
                assert!(xml.contains("<ssd:Connector name=\"h32\" kind=\"output\"><ssc:Float32/>"));
                assert!(
                    xml.contains("<ssd:Connector name=\"bounces\" kind=\"output\"><ssc:Int32/>")
                );
                assert!(xml.contains("<ssv:Parameter name=\"e\"><ssv:Float64 value=\"0.6\"/>"));
            }
            SspVersion::V1 => {
                assert!(xml.contains("<ssd:Connector name=\"h32\" kind=\"output\"><ssc:Real/>"));
                assert!(xml.contains("<ssv:Parameter name=\"e\"><ssv:Real value=\"0.6\"/>"));
            }
        }
        let system = System::open(&path).unwrap();
        assert_eq!(
            system.column_names(),
            [
                "ball.u",
                "ball.h32",
                "ball.bounces",
                "counter.u",
                "counter.x"
            ]
        );
        let r = system
            .simulate(
                &SystemOptions {
                    stepping: Stepping::Jacobi,
                    ..Default::default()
                },
                &mut |_, _| {},
            )
            .unwrap();
        assert_eq!(r.len(), expected.len(), "{version:?}");
        for (k, want) in expected.iter().enumerate() {
            let row = r.row(k);
            for j in [0, 1, 2, 4, 5] {
                assert_eq!(row[j], want[j], "{version:?} row {k} column {j}");
            }
        }
        // The ball bounced (e = 0.6 bound by the SSD) and the counter's feedback lifted it.
        assert!(r.column("ball.bounces").unwrap().last().copied().unwrap() >= 1.0);
    }
}

#[test]
fn array_binary_and_clock_connectors_are_refused_naming_the_connector() {
    let dir = tempfile::tempdir().unwrap();
    bounce3_fmu(dir.path(), true);
    let ssd = |connector: &str| {
        format!(
            r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" version="2.0" name="s">
  <ssd:System name="s"><ssd:Elements>
    <ssd:Component name="ball" type="application/x-fmu-sharedlibrary" source="bounce3.fmu">
      <ssd:Connectors>{connector}</ssd:Connectors>
    </ssd:Component>
  </ssd:Elements></ssd:System>
</ssd:SystemStructureDescription>"#
        )
    };
    let cases = [
        (
            r#"<ssd:Connector name="x" kind="output"><ssc:Float64/></ssd:Connector>"#,
            "array connectors are not supported",
        ),
        (
            r#"<ssd:Connector name="x" kind="output"><ssc:Float64/><ssc:Dimension size="2"/></ssd:Connector>"#,
            "array (ssc:Dimension)",
        ),
        (
            r#"<ssd:Connector name="blob" kind="parameter"><ssc:Binary/></ssd:Connector>"#,
            "Binary",
        ),
        (
            r#"<ssd:Connector name="u" kind="input"><ssc:Clock/></ssd:Connector>"#,
            "Clock",
        ),
        (
            r#"<ssd:Connector name="h32" kind="output"><ssc:Boolean/></ssd:Connector>"#,
            "declared Boolean but variable \"h32\" of bounce3.fmu is Float32",
        ),
    ];
    for (k, (connector, expected)) in cases.iter().enumerate() {
        let path = dir.path().join(format!("s{k}.ssd"));
        std::fs::write(&path, ssd(connector)).unwrap();
        let e = match System::open(&path) {
            Err(e) => e,
            Ok(_) => panic!("case {k} opened"),
        };
        assert!(matches!(e, MasterError::Ssd { .. }), "case {k}: {e}");
        assert!(e.to_string().contains(expected), "case {k}: {e}");
        assert!(
            e.to_string().contains("component \"ball\""),
            "case {k}: {e}"
        );
    }
}
