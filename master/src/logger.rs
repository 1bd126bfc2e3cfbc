//! Forwards FMU log messages to stderr, prefixed with the component (instance) name.
//!
//! The `fmi` crate hands every message an FMU sends through its logger callback to the `log`
//! crate, with the instance name as the record's target and module path `logger`. This logger
//! prints those, and warnings and errors of other crates; it is installed once per process and
//! leaves an application's own logger alone if one is installed already.
//!
//! It also keeps, per thread, the last error or warning an FMU logged, so that a failed call's
//! [`crate::MasterError::Fmi`] can say why (the FMU calls back on the calling thread).

use log::{Level, LevelFilter, Log, Metadata, Record};

struct FmuLogger;

static LOGGER: FmuLogger = FmuLogger;

impl Log for FmuLogger {
    fn enabled(&self, metadata: &Metadata) -> bool {
        metadata.level() <= Level::Warn
    }

    fn log(&self, record: &Record) {
        if record.module_path() == Some("logger") {
            // fmi2OK -> Info, fmi2Warning -> Warn, fmi2Discard -> Trace, fmi2Error/Fatal -> Error
            let status = match record.level() {
                Level::Error => "error",
                Level::Warn => "warning",
                Level::Info => "info",
                Level::Debug => "debug",
                Level::Trace => "discard",
            };
            eprintln!("[{}] {}: {}", record.target(), status, record.args());
            if record.level() <= Level::Warn {
                LAST_MESSAGE.with(|last| {
                    *last.borrow_mut() =
                        Some((record.target().to_string(), record.args().to_string()));
                });
            }
        } else if self.enabled(record.metadata()) {
            eprintln!("quadload-master: {}: {}", record.target(), record.args());
        }
    }

    fn flush(&self) {}
}

thread_local! {
    /// The last error or warning logged on this thread: (instance name, message).
    static LAST_MESSAGE: std::cell::RefCell<Option<(String, String)>> = const { std::cell::RefCell::new(None) };
}

/// The last error or warning instance `name` logged on this thread (taken: a second call
/// returns `None`); messages of other instances are left.
pub(crate) fn take_last_message(name: &str) -> Option<String> {
    LAST_MESSAGE.with(|last| {
        let mut last = last.borrow_mut();
        match last.as_ref() {
            Some((instance, _)) if instance == name => last.take().map(|(_, m)| m),
            _ => None,
        }
    })
}

/// Installs the logger unless the process already has one (then FMU messages go there).
pub fn install() {
    if log::set_logger(&LOGGER).is_ok() {
        log::set_max_level(LevelFilter::Warn);
    }
}
