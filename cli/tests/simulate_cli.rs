//! `quadload simulate` on FMUs this project did not produce (the C "counter", see
//! tests/common): bad input gives a clear error naming the file or variable before any FMU is
//! instantiated (checked with debug logging on: the counter then logs "instantiated" as soon
//! as fmi2Instantiate runs), nothing is written; a failing FMU still gets its rows so far
//! written and its own messages forwarded.

mod common;

use std::path::Path;

fn cli_fails(fmu: &Path, args: &[&str], expected: &str) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r.csv");
    let run = common::quadload_simulate()
        .arg(fmu)
        .arg("--debug-logging")
        .args(args)
        .arg("--output")
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success(), "{args:?} succeeded");
    assert!(
        stderr.contains(expected),
        "expected {expected:?} in:\n{stderr}"
    );
    assert!(
        !stderr.contains("instantiated"),
        "instantiated first:\n{stderr}"
    );
    assert!(!out.exists());
}

#[test]
fn missing_corrupt_and_unsupported_fmus() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let missing = d.join("nope.fmu");
    cli_fails(&missing, &[], "nope.fmu does not exist");

    let corrupt = d.join("corrupt.fmu");
    std::fs::write(&corrupt, b"this is not a zip archive").unwrap();
    cli_fails(
        &corrupt,
        &[],
        "corrupt.fmu is not a valid FMU: it is not a readable zip",
    );

    let empty = d.join("empty.fmu");
    common::write_zip(&empty, &[("readme.txt", b"hi".to_vec())]);
    cli_fails(&empty, &[], "has no modelDescription.xml");

    // FMI 3.0 runs (master/tests/fmi3.rs); an FMI 2.0 description labelled 4.0 does not.
    let fmi4 =
        common::counter_description(true).replace(r#"fmiVersion="2.0""#, r#"fmiVersion="4.0""#);
    let fmi4 = common::counter_fmu_with(d, "fmi4.fmu", &fmi4);
    cli_fails(
        &fmi4,
        &[],
        "fmi4.fmu is an FMI 4.0 FMU; only FMI 2.0 and FMI 3.0 are supported",
    );

    let me = common::counter_description(true).replace("<CoSimulation ", "<ModelExchange ");
    let me = common::counter_fmu_with(d, "me.fmu", &me);
    cli_fails(
        &me,
        &["--interface", "cs"],
        "me.fmu does not support Co-Simulation",
    );
    let counter = common::counter_fmu(d, true);
    cli_fails(
        &counter,
        &["--interface", "me"],
        "counter.fmu does not support Model Exchange",
    );

    let broken =
        common::counter_description(true).replace("<ModelVariables>", "<ModelVariables><Bogus/>");
    let broken = common::counter_fmu_with(d, "broken.fmu", &broken);
    cli_fails(
        &broken,
        &[],
        "modelDescription.xml cannot be parsed as FMI 2.0",
    );

    let no_binary = d.join("nobinary.fmu");
    common::write_zip(
        &no_binary,
        &[(
            "modelDescription.xml",
            common::counter_description(true).into_bytes(),
        )],
    );
    cli_fails(&no_binary, &[], "has no binary for this platform");
}

#[test]
fn bad_start_and_output_variables() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = common::counter_fmu(dir.path(), true);
    cli_fails(
        &fmu,
        &["--start", "speed=3"],
        "counter: unknown start value variable \"speed\"",
    );
    cli_fails(
        &fmu,
        &["--start", "n=3"],
        "a start value cannot be set for \"n\"",
    );
    cli_fails(
        &fmu,
        &["--start", "enable=maybe"],
        "bad value \"maybe\" for Boolean variable \"enable\"",
    );
    cli_fails(
        &fmu,
        &["--start", "gain=1.5"],
        "for Integer variable \"gain\"",
    );
    cli_fails(&fmu, &["--start", "x"], "expected NAME=VALUE");
    cli_fails(
        &fmu,
        &["--output-variables", "x,y"],
        "unknown output variable \"y\"",
    );
    cli_fails(
        &fmu,
        &["--stop-time", "-1"],
        "stop time -1 is before start time 0",
    );
}

#[test]
fn bad_input_tables() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = common::counter_fmu(dir.path(), true);
    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let unknown = write("unknown.csv", "time,u,speed,accel\n0,1,2,3\n");
    cli_fails(
        &fmu,
        &["--input", unknown.to_str().unwrap()],
        "unknown.csv: unknown columns \"speed\", \"accel\"",
    );
    let unsorted = write("unsorted.csv", "time,u\n0,1\n0.5,2\n0.4,3\n");
    cli_fails(
        &fmu,
        &["--input", unsorted.to_str().unwrap()],
        "unsorted.csv: time is not sorted: 0.4 (row 3) comes after 0.5 (row 2)",
    );
    let output = write("output.csv", "time,x\n0,1\n");
    cli_fails(
        &fmu,
        &["--input", output.to_str().unwrap()],
        "column \"x\": the variable is not an input",
    );
    cli_fails(
        &fmu,
        &["--input", "/nonexistent/in.csv"],
        "/nonexistent/in.csv: cannot read it",
    );
}

#[test]
fn simulate_writes_partial_results_and_forwards_fmu_messages() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = common::counter_fmu(dir.path(), true);
    let out = dir.path().join("out/result.csv");
    let run = common::quadload_simulate()
        .arg(&fmu)
        .args([
            "--stop-time",
            "1",
            "--step",
            "0.1",
            "--start",
            "error_at=0.35",
        ])
        .arg("--output")
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success());
    assert!(
        stderr.contains("counter: fmi2DoStep returned fmi2Error at t = 0.3"),
        "{stderr}"
    );
    // the FMU's own message, prefixed with the instance name
    assert!(
        stderr.contains("[counter] error: step to t = 0.4 goes past error_at"),
        "{stderr}"
    );
    let (header, rows) = common::read_csv(&out);
    assert_eq!(header, ["time", "x", "n", "label_len"]);
    assert_eq!(rows.len(), 4);

    // a clean run with debug logging and chosen outputs; not a terminal: no progress bar
    let run = common::quadload_simulate()
        .arg(&fmu)
        .args(["--debug-logging", "--output-variables", "n,x"])
        .arg("--output")
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    assert!(stderr.contains("[counter] info: instantiated"), "{stderr}");
    assert!(
        stderr.contains("[counter] info: doStep t=0.9 h=0.1"),
        "{stderr}"
    );
    assert!(!stderr.contains('\r'), "progress bar on a pipe: {stderr}");
    let (header, rows) = common::read_csv(&out);
    assert_eq!(header, ["time", "x", "n"]);
    assert_eq!(rows.len(), 11);
    assert_eq!(rows[10][2], 10.0);
}

/// The largest resident set (kB) the process `pid` has had, from /proc.
fn peak_rss_kb(pid: u32) -> u64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmHWM in /proc/PID/status")
}

#[test]
fn a_run_of_1e12_seconds_streams_its_rows_with_flat_memory() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = common::counter_fmu(dir.path(), true);
    let out = dir.path().join("long.csv");
    /// Kills the endless run however the test ends.
    struct Killed(std::process::Child);
    impl Drop for Killed {
        fn drop(&mut self) {
            let _ = self.0.kill();
            let _ = self.0.wait();
        }
    }
    let child = Killed(
        common::quadload_simulate()
            .arg(&fmu)
            .args(["--stop-time", "1e12", "--step", "0.001"])
            // 10^15 steps: far past the default limit, which this run raises.
            .args(["--max-steps", "1000000000000000"])
            .arg("--output")
            .arg(&out)
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap(),
    );
    // Rows reach the file while the run goes on, and memory stays flat: sample the peak
    // resident set at two file sizes far apart (an in-memory result would grow with them).
    let wait_for = |bytes: u64| {
        for _ in 0..600 {
            if std::fs::metadata(&out).map(|m| m.len()).unwrap_or(0) >= bytes {
                return true;
            }
            std::thread::sleep(std::time::Duration::from_millis(100));
        }
        false
    };
    assert!(wait_for(1 << 20), "no MB of rows within a minute");
    let early = peak_rss_kb(child.0.id());
    assert!(wait_for(40 << 20), "no 40 MB of rows within a minute");
    let late = peak_rss_kb(child.0.id());
    drop(child);
    assert!(
        late < 100 * 1024 && late < early + 8 * 1024,
        "peak resident set {early} kB at 1 MB of rows, {late} kB at 40 MB"
    );
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("time,x,n,label_len"));
    assert!(
        lines.next().unwrap().starts_with("0.0,"),
        "the initial row first"
    );
}

#[test]
fn archives_that_unpack_too_far_are_refused_before_anything_runs() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let description = common::counter_description(true);
    let library = common::counter_library();
    let fmu_with = |name: &str, extra: (&str, Vec<u8>)| {
        let path = d.join(name);
        common::write_zip(
            &path,
            &[
                ("modelDescription.xml", description.clone().into_bytes()),
                ("binaries/linux64/counter.so", library.clone()),
                extra,
            ],
        );
        path
    };
    // A zip bomb: 64 MiB of zeros in a ~64 kB entry.
    let bomb = fmu_with("bomb.fmu", ("resources/zeros.bin", vec![0u8; 64 << 20]));
    assert!(std::fs::metadata(&bomb).unwrap().len() < 1 << 20);
    cli_fails(&bomb, &[], "bomb.fmu is not a valid FMU");
    let run = common::quadload_simulate().arg(&bomb).output().unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        stderr.contains("resources/zeros.bin\" inflates more than 1000 times"),
        "{stderr}"
    );
    // Past the total limit (lowered here; 2 GiB by default).
    let big = fmu_with(
        "big.fmu",
        ("resources/table.txt", b"0123456789\n".repeat(200_000)),
    );
    let run = common::quadload_simulate()
        .arg(&big)
        .env("QUADLOAD_MAX_UNPACKED_BYTES", "1000000")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success());
    assert!(
        stderr.contains("unpacks to more than 1000000 bytes") && stderr.contains("big.fmu"),
        "{stderr}"
    );
    // An entry climbing out of the folder.
    let escape = fmu_with("escape.fmu", ("../../escaped.txt", b"x".to_vec()));
    cli_fails(&escape, &[], "has a path outside the archive");
}

#[test]
fn a_model_exchange_fmu_runs_from_the_command_line() {
    use quadload_tests::exchange::{ball_bounce_times, MeModel};
    let dir = tempfile::tempdir().unwrap();
    let fmu = MeModel::Ball.fmu(dir.path());
    let out = dir.path().join("ball.csv");
    let run = common::quadload_simulate()
        .arg(&fmu)
        .args(["--relative-tolerance", "1e-10", "--quiet", "--output"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let (header, rows) = common::read_csv(&out);
    assert_eq!(header, ["time", "h", "v", "bounces"]);
    let repeated: Vec<f64> = rows
        .windows(2)
        .filter(|w| w[0][0] == w[1][0])
        .map(|w| w[0][0])
        .collect();
    let expected = ball_bounce_times(2.0);
    assert_eq!(repeated.len(), expected.len());
    for (t, e) in repeated.iter().zip(&expected) {
        assert!((t - e).abs() < 1e-8, "bounce at {t}, expected {e}");
    }
    // --interface is refused for systems, as the other run options are.
    let ssp = dir.path().join("x.ssp");
    std::fs::write(&ssp, b"not a zip").unwrap();
    let run = common::quadload_simulate()
        .arg(&ssp)
        .args(["--interface", "me"])
        .output()
        .unwrap();
    assert!(!run.status.success());
    assert!(String::from_utf8_lossy(&run.stderr).contains("--interface"));
}
