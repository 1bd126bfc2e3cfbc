//! The fuzz targets inside the test suite: every seed of `corpus/` is accepted and every
//! kept input of `regressions/` runs without a crash; a short deterministic fuzz run per
//! target finds no crash; the state seeds are what the models write now; and the guards
//! catch what they are for (a panic, a refused allocation, a hang, a stack overflow), each
//! saving the input under its hash.
//!
//! The working directory is this crate's folder (cargo runs integration tests there), which
//! the state seeds' fixture paths are relative to. The targets share the guards' global
//! state, so the tests that run inputs in this process take [`LOCK`].

use std::path::Path;
use std::process::Command;
use std::sync::Mutex;
use std::time::Duration;

use quadload_fmi_export::Model;
use quadload_fuzz::targets::{target, TARGETS};
use quadload_fuzz::{corpus_dir, files_in, fuzz, regressions_dir, replay, FuzzOptions, Outcome};

static LOCK: Mutex<()> = Mutex::new(());

/// The watchdog's limit inside the tests: generous, since it is wall-clock time and a debug
/// build on a busy machine is slow (a hang is still caught); the fuzzer's own limits are
/// the targets'.
const TEST_TIME_LIMIT: Duration = Duration::from_secs(300);

/// Mutated inputs of the short run per target: about a second each in a debug build (a
/// tracker state that initializes costs a few tenths of a second there), ten times as many
/// in a release build (`scripts/test.sh` runs the suites in release).
fn short_runs(name: &str) -> u64 {
    let debug = match name {
        "lqr-state" | "mpc-state" => 10,
        "ssd" => 30,
        "corridor" | "reference" | "model-description" | "fmu-description" => 100,
        "scenario" => 500,
        // A restored plant's step may take the integrator's 100 000 steps (slow unoptimized).
        "plant-state" => 100,
        _ => 2000,
    };
    if cfg!(debug_assertions) {
        debug
    } else {
        10 * debug
    }
}

#[test]
fn every_seed_is_accepted_and_no_kept_input_crashes() {
    let _lock = LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let mut failures = Vec::new();
    for t in TARGETS {
        let seeds = files_in(&corpus_dir(t.name));
        assert!(
            !seeds.is_empty(),
            "{}: no seeds in {}",
            t.name,
            corpus_dir(t.name).display()
        );
        for file in seeds {
            let input = std::fs::read(&file).unwrap();
            match replay(t, &input, None, Some(TEST_TIME_LIMIT)) {
                Ok(Outcome::Accepted) => {}
                other => failures.push(format!(
                    "{}: seed {} gives {other:?}",
                    t.name,
                    file.display()
                )),
            }
        }
        for file in files_in(&regressions_dir(t.name)) {
            let input = std::fs::read(&file).unwrap();
            if let Err(message) = replay(t, &input, None, Some(TEST_TIME_LIMIT)) {
                failures.push(format!(
                    "{}: regression {} crashes: {message}",
                    t.name,
                    file.display()
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn a_short_deterministic_run_of_every_target_finds_no_crash() {
    let _lock = LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let mut failures = Vec::new();
    for t in TARGETS {
        let runs = short_runs(t.name);
        // The seeds run in the replay test; here only mutated inputs.
        let options = FuzzOptions {
            run_seeds: false,
            time_limit: TEST_TIME_LIMIT,
            ..FuzzOptions::runs(t, 20_260_418, runs)
        };
        let report = fuzz(t, &options);
        eprintln!(
            "{}: {} executions in {:.2} s, {} accepted, {} classes",
            t.name,
            report.executions,
            report.elapsed.as_secs_f64(),
            report.accepted,
            report.classes
        );
        assert_eq!(report.executions, runs, "{}: executions", t.name);
        assert!(report.accepted > 0, "{}: no input accepted", t.name);
        for crash in &report.crashes {
            failures.push(format!(
                "{}: {} (saved as {:?})",
                t.name, crash.message, crash.file
            ));
        }
    }
    assert!(failures.is_empty(), "crashes:\n{}", failures.join("\n"));
}

#[test]
fn the_same_seed_gives_the_same_run() {
    let _lock = LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let t = target("input-table").unwrap();
    let run = |seed| {
        let r = fuzz(t, &FuzzOptions::runs(t, seed, 400));
        (r.accepted, r.classes, r.corpus)
    };
    assert_eq!(run(5), run(5));
    assert_ne!(run(5), run(6));
}

#[test]
fn the_state_seeds_are_what_the_models_write_and_read_back_exactly() {
    let _lock = LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let seeds = quadload_fuzz::seeds::state_seeds().expect("the seeds are made");
    for seed in &seeds {
        let path = corpus_dir(seed.target).join(format!("{}.bin", seed.name));
        assert!(
            path.is_file(),
            "{} is not checked in (quadload-fuzz write-state-seeds)",
            path.display()
        );
        let checked_in = std::fs::read(&path).unwrap();
        assert_eq!(
            checked_in.len(),
            seed.bytes.len(),
            "{}: the model's payload changed size; write the seeds again",
            path.display()
        );
        // Every plant seed, and one initialized state of each tracker variant (the replay of
        // the corpus reads every seed through its target).
        let again = match seed.target {
            "plant-state" => round_trip::<quadload_plant::PlantModel>(&seed.bytes),
            _ if !seed.name.ends_with("-initialized") => continue,
            "lqr-state" => round_trip::<
                quadload_fmu_controller::TrackerModel<quadload_fmu_controller::Lqr>,
            >(&seed.bytes),
            "mpc-state" => round_trip::<
                quadload_fmu_controller::TrackerModel<quadload_fmu_controller::MpcLaw>,
            >(&seed.bytes),
            other => panic!("no model for {other}"),
        };
        assert!(
            again == seed.bytes,
            "{}: serialize(deserialize(seed)) differs",
            path.display()
        );
    }
    // The flight reaches both cable modes: the slack seed restores a slack plant.
    let slack = seeds
        .iter()
        .find(|s| s.name == "cable-thrust-cut")
        .expect("the thrust-cut seed");
    let mut plant = plant_from(&slack.bytes);
    assert_eq!(
        plant.get_boolean(quadload_plant::model_description::vr::CABLE_SLACK),
        Ok(true),
        "after the thrust cut the cable is slack"
    );
    let climbing = seeds.iter().find(|s| s.name == "cable-climbing").unwrap();
    let mut plant = plant_from(&climbing.bytes);
    assert_eq!(
        plant.get_boolean(quadload_plant::model_description::vr::CABLE_SLACK),
        Ok(false)
    );
}

fn plant_from(bytes: &[u8]) -> quadload_plant::PlantModel {
    let mut plant = quadload_plant::PlantModel::with_start_values();
    plant.deserialize(bytes).expect("the seed reads back");
    plant
}

fn round_trip<M: Model>(bytes: &[u8]) -> Vec<u8> {
    let env = quadload_fmi_export::Environment {
        instance_name: "test".into(),
        resource_dir: None,
        interface: quadload_fmi_export::Interface::CoSimulation,
    };
    let log = quadload_fmi_export::Logger::silent();
    let mut model = M::instantiate(&env, &log).unwrap();
    model.deserialize(bytes).expect("a seed reads back");
    let mut out = Vec::new();
    model.serialize(&mut out);
    out
}

#[test]
fn a_panic_is_caught_and_its_input_saved_under_its_hash() {
    let _lock = LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let t = target("self-test-panic").unwrap();
    let mut options = FuzzOptions::runs(t, 1, 300);
    options.crash_dir = Some(dir.path().to_path_buf());
    let report = fuzz(t, &options);
    assert_eq!(
        report.crashes.len(),
        1,
        "one distinct crash: {:?}",
        report.crashes
    );
    let crash = &report.crashes[0];
    assert!(
        crash.message.contains("the self-test input says boom"),
        "{}",
        crash.message
    );
    assert!(crash.input.starts_with(b"boom"));
    let file = crash.file.as_ref().expect("saved");
    assert_eq!(
        file.file_name().unwrap().to_str().unwrap(),
        format!("crash-{:016x}", quadload_fuzz::fnv1a64(&crash.input))
    );
    assert_eq!(std::fs::read(file).unwrap(), crash.input);
    // Inputs that do not say boom run on.
    assert!(report.executions == 301 && report.accepted > 0);
}

/// Runs the binary's replay of `input` through a self-test target; its status, stderr and
/// the files saved in the crash folder.
fn replay_in_child(
    name: &str,
    input: &[u8],
) -> (std::process::ExitStatus, String, Vec<std::path::PathBuf>) {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("input");
    std::fs::write(&file, input).unwrap();
    let crashes = dir.path().join("crashes");
    let out = Command::new(env!("CARGO_BIN_EXE_quadload-fuzz"))
        .args(["replay", name])
        .arg(&file)
        .arg("--crash-dir")
        .arg(&crashes)
        .args(["--time-limit", "1"])
        .output()
        .unwrap();
    let saved = files_in(&crashes);
    // Keep the files past the folder's removal for the assertions.
    let saved = saved
        .into_iter()
        .map(|p| {
            let kept = std::env::temp_dir().join(format!(
                "quadload-fuzz-test-{}-{}",
                std::process::id(),
                p.file_name().unwrap().to_str().unwrap()
            ));
            std::fs::copy(&p, &kept).unwrap();
            kept
        })
        .collect();
    (
        out.status,
        String::from_utf8_lossy(&out.stderr).into_owned(),
        saved,
    )
}

fn saved_as(saved: &[std::path::PathBuf], prefix: &str, input: &[u8]) {
    let expected = format!("{prefix}{:016x}", quadload_fuzz::fnv1a64(input));
    let file = saved
        .iter()
        .find(|p| p.to_str().unwrap().ends_with(&expected))
        .unwrap_or_else(|| panic!("no {expected} among {saved:?}"));
    assert_eq!(std::fs::read(file).unwrap(), input);
    let _ = std::fs::remove_file(file);
}

#[test]
fn an_allocation_over_the_limit_aborts_and_saves_the_input() {
    let input = b"big input".as_slice();
    let (status, stderr, saved) = replay_in_child("self-test-allocation", input);
    assert!(!status.success());
    assert!(
        stderr.contains("one allocation of 1073741824 bytes refused (limit 268435456 bytes)"),
        "{stderr}"
    );
    saved_as(&saved, "oom-", input);
}

#[test]
fn a_hang_is_ended_by_the_watchdog_and_saves_the_input() {
    let input = b"hang here".as_slice();
    let (status, stderr, saved) = replay_in_child("self-test-hang", input);
    assert_eq!(
        status.code(),
        Some(quadload_fuzz::guard::EXIT_TIMEOUT),
        "{stderr}"
    );
    assert!(
        stderr.contains("one input has run for more than 1000 ms"),
        "{stderr}"
    );
    saved_as(&saved, "timeout-", input);
}

#[test]
fn a_stack_overflow_aborts_and_saves_the_input() {
    let input = b"deep down".as_slice();
    let (status, stderr, saved) = replay_in_child("self-test-stack", input);
    assert!(!status.success());
    assert!(stderr.contains("overflowed its stack"), "{stderr}");
    saved_as(&saved, "abort-", input);
}

#[test]
fn the_fixtures_are_where_the_seeds_say() {
    for fixture in [
        quadload_fuzz::seeds::FIXTURE_REFERENCE,
        quadload_fuzz::seeds::FIXTURE_CORRIDOR,
    ] {
        assert!(
            Path::new(fixture).is_file(),
            "{fixture} from {:?}",
            std::env::current_dir()
        );
    }
}
