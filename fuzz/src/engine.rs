//! The fuzz loop and the replay of one input.
//!
//! [`fuzz`] starts from the target's seed corpus (`corpus/TARGET/`, and its kept
//! regressions), mutates a random entry ([`crate::mutate`]), runs the target under the
//! guards ([`crate::guard`]) and a panic catcher, and keeps in its in-memory corpus every
//! input whose outcome is of a class no earlier input had ([`Outcome::class`]: a refusal
//! message with its numbers and quoted text left out): without coverage instrumentation,
//! a new message is the sign that an input reached a new check. A crash (panic) is saved as
//! `crash-<FNV-1a 64 of the input>` in the crash folder, once per panic message and place; an
//! input that aborts the process, allocates too much or hangs is saved by the guards before
//! the process ends.
//!
//! What must hold: with a number of runs instead of a duration, a run is deterministic (the
//! same seed gives the same inputs and the same report); every input runs on a thread with
//! [`EXEC_STACK`] bytes of stack, so a recursion depth that overflows does so the same way in
//! the binary and in the tests.

use std::cell::RefCell;
use std::collections::HashSet;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::sync::Once;
use std::time::{Duration, Instant};

use crate::guard;
use crate::mutate::Mutator;
use crate::targets::{Format, Outcome, Target};

/// Stack of the thread that runs the inputs (the size of a main thread's on Linux).
pub const EXEC_STACK: usize = 8 << 20;
/// The in-memory corpus grows to this many entries at most.
pub const MAX_CORPUS: usize = 4096;

/// How long and from where a fuzz run goes.
#[derive(Clone, Debug)]
pub struct FuzzOptions {
    pub seed: u64,
    /// Stop after this many mutated inputs, past the seeds (deterministic)...
    pub runs: Option<u64>,
    /// ...or after this long, whichever comes first; neither: one hour.
    pub duration: Option<Duration>,
    /// One input running longer ends the process (the watchdog); the target's own limit
    /// unless told otherwise.
    pub time_limit: Duration,
    /// No mutated input is longer (bytes).
    pub max_len: usize,
    /// Where crashing inputs are saved; `None`: not saved.
    pub crash_dir: Option<PathBuf>,
    /// A progress line on stderr this often; `None`: quiet.
    pub progress_every: Option<Duration>,
    /// Run the seeds first (their classes are then known, a crashing seed is reported);
    /// false where they run elsewhere (the tests replay them on their own).
    pub run_seeds: bool,
}

impl FuzzOptions {
    /// `runs` mutated inputs from `seed`, crashes saved to the target's regressions folder.
    pub fn runs(target: &Target, seed: u64, runs: u64) -> Self {
        Self {
            seed,
            runs: Some(runs),
            duration: None,
            time_limit: Duration::from_secs(target.time_limit_seconds),
            max_len: 1 << 20,
            crash_dir: Some(crate::regressions_dir(target.name)),
            progress_every: None,
            run_seeds: true,
        }
    }
}

/// A crashing input.
#[derive(Clone, Debug)]
pub struct Crash {
    /// The panic's message and place.
    pub message: String,
    pub input: Vec<u8>,
    /// Where it was saved.
    pub file: Option<PathBuf>,
}

/// What a fuzz run did.
#[derive(Clone, Debug)]
pub struct FuzzReport {
    pub target: &'static str,
    pub executions: u64,
    pub elapsed: Duration,
    /// Seeds read from the corpus folders.
    pub seeds: usize,
    /// Entries of the in-memory corpus at the end (seeds and kept inputs).
    pub corpus: usize,
    /// Distinct outcome classes seen.
    pub classes: usize,
    pub accepted: u64,
    /// Distinct crashes (one per panic message and place).
    pub crashes: Vec<Crash>,
}

impl FuzzReport {
    pub fn executions_per_second(&self) -> f64 {
        self.executions as f64 / self.elapsed.as_secs_f64().max(1e-9)
    }
}

thread_local! {
    /// Set while an input runs on this thread: its panics are caught and recorded here
    /// instead of printed.
    static PANIC: RefCell<Option<Option<String>>> = const { RefCell::new(None) };
}

fn install_panic_hook() {
    static INSTALLED: Once = Once::new();
    INSTALLED.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let caught = PANIC.with(|slot| {
                let mut slot = slot.borrow_mut();
                match slot.as_mut() {
                    Some(message) => {
                        let text = match info.payload().downcast_ref::<&str>() {
                            Some(s) => s.to_string(),
                            None => info
                                .payload()
                                .downcast_ref::<String>()
                                .cloned()
                                .unwrap_or_else(|| "a panic without a message".into()),
                        };
                        let place = info
                            .location()
                            .map(|l| format!("{}:{}", l.file(), l.line()))
                            .unwrap_or_else(|| "?".into());
                        // With RUST_BACKTRACE set (replaying a crash), where it came from.
                        let backtrace = std::backtrace::Backtrace::capture();
                        let trace = match backtrace.status() {
                            std::backtrace::BacktraceStatus::Captured => format!("\n{backtrace}"),
                            _ => String::new(),
                        };
                        *message = Some(format!("panicked at {place}: {text}{trace}"));
                        true
                    }
                    None => false,
                }
            });
            if !caught {
                previous(info);
            }
        }));
    });
}

/// Runs one input through `target` under the guards on this thread: the outcome, or the
/// panic's message and place.
fn execute(target: &Target, input: &[u8]) -> Result<Outcome, String> {
    PANIC.with(|slot| *slot.borrow_mut() = Some(None));
    guard::begin(input);
    let result = catch_unwind(AssertUnwindSafe(|| (target.run)(input)));
    guard::end();
    let message = PANIC.with(|slot| slot.borrow_mut().take().flatten());
    result.map_err(|_| message.unwrap_or_else(|| "panicked".into()))
}

/// Runs `f` on a thread with [`EXEC_STACK`] bytes of stack.
fn on_exec_thread<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    install_panic_hook();
    std::thread::scope(|scope| {
        std::thread::Builder::new()
            .name("quadload-fuzz-exec".into())
            .stack_size(EXEC_STACK)
            .spawn_scoped(scope, || {
                let _signal_stack = guard::SignalStack::install();
                f()
            })
            .expect("the execution thread starts")
            .join()
            .expect("the execution thread catches its panics")
    })
}

/// Runs one input through `target` (guards on, crash files to `crash_dir`, the temporary
/// folder without one, when the process dies; the target's time limit unless `time_limit`
/// says otherwise): its outcome, or the panic's message.
pub fn replay(
    target: &'static Target,
    input: &[u8],
    crash_dir: Option<&std::path::Path>,
    time_limit: Option<Duration>,
) -> Result<Outcome, String> {
    let dir = crash_dir.map_or_else(std::env::temp_dir, std::path::Path::to_path_buf);
    let _ = std::fs::create_dir_all(&dir);
    guard::set_target(target.name, &dir);
    guard::set_time_limit(time_limit.unwrap_or(Duration::from_secs(target.time_limit_seconds)));
    on_exec_thread(|| execute(target, input))
}

/// The seed inputs of `target`: its corpus folder, then its regressions.
pub fn seed_inputs(target: &Target) -> Vec<Vec<u8>> {
    let mut files = crate::files_in(&crate::corpus_dir(target.name));
    files.extend(crate::files_in(&crate::regressions_dir(target.name)));
    files
        .iter()
        .filter_map(|path| std::fs::read(path).ok())
        .collect()
}

/// Fuzzes `target` (see the module documentation).
pub fn fuzz(target: &'static Target, options: &FuzzOptions) -> FuzzReport {
    let crash_dir = options
        .crash_dir
        .clone()
        .unwrap_or_else(|| std::env::temp_dir().join("quadload-fuzz-unsaved"));
    let _ = std::fs::create_dir_all(&crash_dir);
    guard::set_target(target.name, &crash_dir);
    guard::set_time_limit(options.time_limit);
    let seeds = seed_inputs(target);
    on_exec_thread(|| fuzz_loop(target, options, seeds))
}

fn fuzz_loop(target: &'static Target, options: &FuzzOptions, seeds: Vec<Vec<u8>>) -> FuzzReport {
    let started = Instant::now();
    let seed_count = seeds.len();
    let mut corpus = if seeds.is_empty() {
        vec![Vec::new()]
    } else {
        seeds
    };
    let mut classes = HashSet::new();
    let mut crashes: Vec<Crash> = Vec::new();
    let mut crash_kinds = HashSet::new();
    let mut accepted = 0;
    let mut executions = 0;

    let mut record_crash = |input: &[u8], message: String, crashes: &mut Vec<Crash>| {
        // One file per distinct panic (its first line: message and place).
        let kind = message.lines().next().unwrap_or_default().to_string();
        if !crash_kinds.insert(kind) {
            return;
        }
        let file = options.crash_dir.as_ref().and_then(|dir| {
            let path = dir.join(guard::crash_file_name(input));
            std::fs::create_dir_all(dir).ok()?;
            std::fs::write(&path, input).ok()?;
            Some(path)
        });
        eprintln!(
            "quadload-fuzz: {}: CRASH {message}{}",
            target.name,
            file.as_ref()
                .map(|f| format!(" (input saved as {})", f.display()))
                .unwrap_or_default()
        );
        crashes.push(Crash {
            message,
            input: input.to_vec(),
            file,
        });
    };

    // The seeds first: their classes are known, and a seed that crashes is reported.
    let seed_runs = if options.run_seeds {
        corpus.clone()
    } else {
        Vec::new()
    };
    for input in seed_runs {
        executions += 1;
        match execute(target, &input) {
            Ok(outcome) => {
                if outcome == Outcome::Accepted {
                    accepted += 1;
                }
                classes.insert(outcome.class());
            }
            Err(message) => record_crash(&input, message, &mut crashes),
        }
    }

    let mut mutator = Mutator::new(
        options.seed,
        target.dictionary,
        target.format == Format::Binary,
        options.max_len,
    );
    let duration = options.duration.unwrap_or(if options.runs.is_some() {
        Duration::MAX
    } else {
        Duration::from_secs(3600)
    });
    let mut last_progress = Instant::now();
    loop {
        let mutated = executions
            - if options.run_seeds {
                seed_count.max(1) as u64
            } else {
                0
            };
        if options.runs.is_some_and(|runs| mutated >= runs) || started.elapsed() >= duration {
            break;
        }
        // Half of the inputs grow from a seed, so that mutations stay near real files.
        let index = if seed_count > 0 && mutator.rng.one_in(2) {
            mutator.rng.below(seed_count)
        } else {
            mutator.rng.below(corpus.len())
        };
        let input = mutator.mutate(&corpus, index);
        executions += 1;
        match execute(target, &input) {
            Ok(outcome) => {
                let is_accepted = outcome == Outcome::Accepted;
                if is_accepted {
                    accepted += 1;
                }
                // A new class, or now and then an accepted input (inputs the parser takes
                // are the ones that reach what comes after it).
                let new_class = classes.insert(outcome.class());
                if (new_class || (is_accepted && mutator.rng.one_in(64)))
                    && corpus.len() < MAX_CORPUS
                {
                    corpus.push(input);
                }
            }
            Err(message) => record_crash(&input, message, &mut crashes),
        }
        if let Some(every) = options.progress_every {
            if last_progress.elapsed() >= every {
                last_progress = Instant::now();
                let elapsed = started.elapsed().as_secs_f64();
                eprintln!(
                    "quadload-fuzz: {}: {:.0} s, {executions} executions ({:.0}/s), corpus {}, {} classes, {accepted} accepted, {} crashes",
                    target.name,
                    elapsed,
                    executions as f64 / elapsed.max(1e-9),
                    corpus.len(),
                    classes.len(),
                    crashes.len()
                );
            }
        }
    }
    FuzzReport {
        target: target.name,
        executions,
        elapsed: started.elapsed(),
        seeds: seed_count,
        corpus: corpus.len(),
        classes: classes.len(),
        accepted,
        crashes,
    }
}
