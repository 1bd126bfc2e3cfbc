//! `quadload-fuzz`: runs the fuzz targets for a budget, replays inputs, writes the state seeds.
//!
//! ```text
//! quadload-fuzz list
//! quadload-fuzz TARGET|all [--seconds N] [--runs N] [--seed S] [--time-limit S] [--max-len BYTES]
//! quadload-fuzz replay TARGET FILE... [--crash-dir DIR] [--time-limit SECONDS]
//! quadload-fuzz write-state-seeds
//! ```
//!
//! The working directory becomes this crate's folder (the state seeds name their fixture
//! files relative to it); paths given on the command line stay relative to where it ran. Exit status: 0 without crashes, 1 with crashes, 2 for a usage
//! error; a process ended by a guard exits with its own status (abort, or
//! `guard::EXIT_TIMEOUT`).

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use quadload_fuzz::targets::{target, SELF_TESTS, TARGETS};
use quadload_fuzz::{fuzz, replay, FuzzOptions, Outcome, Target};

const USAGE: &str = "usage: quadload-fuzz list
       quadload-fuzz TARGET|all [--seconds N] [--runs N] [--seed S] [--time-limit SECONDS] [--max-len BYTES] [--crash-dir DIR]
       quadload-fuzz replay TARGET FILE... [--crash-dir DIR] [--time-limit SECONDS]
       quadload-fuzz write-state-seeds";

fn main() -> ExitCode {
    // Paths on the command line are relative to where the command was run.
    let invoked_from = std::env::current_dir().unwrap_or_default();
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let Err(error) = std::env::set_current_dir(quadload_fuzz::CRATE_DIR) {
        eprintln!(
            "quadload-fuzz: cannot enter {}: {error}",
            quadload_fuzz::CRATE_DIR
        );
        return ExitCode::from(2);
    }
    match args.first().map(String::as_str) {
        None | Some("-h" | "--help") => {
            println!("{USAGE}");
            ExitCode::SUCCESS
        }
        Some("list") => {
            for t in TARGETS {
                println!("{:<18} {}", t.name, t.about);
            }
            ExitCode::SUCCESS
        }
        Some("replay") => replay_files(&args[1..], &invoked_from),
        Some("write-state-seeds") => write_state_seeds(),
        Some(name) => match run(name, &args[1..], &invoked_from) {
            Ok(code) => code,
            Err(message) => {
                eprintln!("quadload-fuzz: {message}\n{USAGE}");
                ExitCode::from(2)
            }
        },
    }
}

/// A path given on the command line, relative to where the command was run.
fn from_invocation(base: &Path, arg: &str) -> PathBuf {
    base.join(arg)
}

fn run(name: &str, args: &[String], invoked_from: &Path) -> Result<ExitCode, String> {
    let targets: Vec<&'static Target> = if name == "all" {
        TARGETS.iter().collect()
    } else {
        vec![target(name).ok_or_else(|| {
            format!(
                "unknown target \"{name}\"; expected all or one of: {}",
                TARGETS
                    .iter()
                    .chain(SELF_TESTS)
                    .map(|t| t.name)
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        })?]
    };
    let mut seconds = None;
    let mut runs = None;
    let mut seed = 1u64;
    let mut time_limit: Option<f64> = None;
    let mut max_len = 1usize << 20;
    let mut crash_dir: Option<PathBuf> = None;
    let mut i = 0;
    while i < args.len() {
        let value = args
            .get(i + 1)
            .ok_or_else(|| format!("{} needs a value", args[i]))?;
        let number = |what: &str| -> Result<f64, String> {
            value
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite() && *v >= 0.0)
                .ok_or_else(|| format!("{what} = \"{value}\": expected a number >= 0"))
        };
        match args[i].as_str() {
            "--seconds" => seconds = Some(number("--seconds")?),
            "--runs" => runs = Some(number("--runs")? as u64),
            "--seed" => {
                seed = value
                    .parse()
                    .map_err(|_| format!("--seed = \"{value}\": expected a whole number"))?
            }
            "--time-limit" => time_limit = Some(number("--time-limit")?),
            "--max-len" => max_len = number("--max-len")? as usize,
            "--crash-dir" => crash_dir = Some(from_invocation(invoked_from, value)),
            other => return Err(format!("unknown option {other}")),
        }
        i += 2;
    }
    if seconds.is_none() && runs.is_none() {
        seconds = Some(60.0);
    }

    let mut total_crashes = 0;
    let mut summary = Vec::new();
    for t in targets {
        let options = FuzzOptions {
            seed,
            runs,
            duration: seconds.map(Duration::from_secs_f64),
            time_limit: Duration::from_secs_f64(
                time_limit.unwrap_or(t.time_limit_seconds as f64).max(0.001),
            ),
            max_len,
            crash_dir: Some(
                crash_dir
                    .clone()
                    .unwrap_or_else(|| quadload_fuzz::regressions_dir(t.name)),
            ),
            progress_every: Some(Duration::from_secs(30)),
            run_seeds: true,
        };
        eprintln!(
            "quadload-fuzz: {}: fuzzing ({}, seed {seed})",
            t.name,
            match (runs, seconds) {
                (Some(r), Some(s)) => format!("{r} runs or {s} s"),
                (Some(r), None) => format!("{r} runs"),
                (None, Some(s)) => format!("{s} s"),
                (None, None) => unreachable!("a default budget is set above"),
            }
        );
        let report = fuzz(t, &options);
        total_crashes += report.crashes.len();
        let line = format!(
            "{:<18} {:>10} executions in {:>6.1} s ({:>8.0}/s), {:>3} seeds, corpus {:>5}, {:>4} classes, {:>9} accepted, {} crashes",
            report.target,
            report.executions,
            report.elapsed.as_secs_f64(),
            report.executions_per_second(),
            report.seeds,
            report.corpus,
            report.classes,
            report.accepted,
            report.crashes.len()
        );
        println!("{line}");
        for crash in &report.crashes {
            println!(
                "    crash: {}{}",
                crash.message,
                crash
                    .file
                    .as_ref()
                    .map(|f| format!(" -> {}", f.display()))
                    .unwrap_or_default()
            );
        }
        summary.push(line);
    }
    if summary.len() > 1 {
        println!("\nsummary:");
        for line in &summary {
            println!("{line}");
        }
    }
    Ok(if total_crashes == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn replay_files(args: &[String], invoked_from: &Path) -> ExitCode {
    let Some(t) = args.first().and_then(|name| target(name)) else {
        eprintln!("quadload-fuzz: replay needs a target name\n{USAGE}");
        return ExitCode::from(2);
    };
    let mut files = Vec::new();
    let mut crash_dir = None;
    let mut time_limit = None;
    let mut rest = args[1..].iter();
    while let Some(arg) = rest.next() {
        match arg.as_str() {
            "--crash-dir" => crash_dir = rest.next().map(|d| from_invocation(invoked_from, d)),
            "--time-limit" => match rest.next().and_then(|v| v.parse::<f64>().ok()) {
                Some(seconds) if seconds > 0.0 && seconds.is_finite() => {
                    time_limit = Some(Duration::from_secs_f64(seconds))
                }
                _ => {
                    eprintln!("quadload-fuzz: --time-limit needs a number of seconds > 0");
                    return ExitCode::from(2);
                }
            },
            _ => files.push(from_invocation(invoked_from, arg)),
        }
    }
    let mut crashed = false;
    for path in &files {
        let file = path.display();
        let input = match std::fs::read(path) {
            Ok(input) => input,
            Err(error) => {
                eprintln!("quadload-fuzz: cannot read {file}: {error}");
                return ExitCode::from(2);
            }
        };
        match replay(t, &input, crash_dir.as_deref(), time_limit) {
            Ok(Outcome::Accepted) => println!("{file}: accepted"),
            Ok(Outcome::Refused(message)) => println!("{file}: refused: {message}"),
            Err(message) => {
                crashed = true;
                println!("{file}: CRASH {message}");
            }
        }
    }
    if crashed {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

fn write_state_seeds() -> ExitCode {
    match quadload_fuzz::seeds::state_seeds() {
        Ok(seeds) => {
            for seed in seeds {
                let dir = quadload_fuzz::corpus_dir(seed.target);
                let path = dir.join(format!("{}.bin", seed.name));
                if let Err(error) =
                    std::fs::create_dir_all(&dir).and_then(|()| std::fs::write(&path, &seed.bytes))
                {
                    eprintln!("quadload-fuzz: cannot write {}: {error}", path.display());
                    return ExitCode::from(2);
                }
                println!("{} ({} bytes)", path.display(), seed.bytes.len());
            }
            ExitCode::SUCCESS
        }
        Err(message) => {
            eprintln!("quadload-fuzz: the state seeds cannot be made: {message}");
            ExitCode::from(1)
        }
    }
}
