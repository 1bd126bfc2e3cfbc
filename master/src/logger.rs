//! Forwards FMU log messages to stderr, prefixed with the component (instance) name.
//!
//! The `fmi` crate hands every message an FMU sends through its logger callback to the `log`
//! crate, with the instance name as the record's target and module path `logger`. This logger
//! prints those, and warnings and errors of other crates; it is installed once per process and
//! leaves an application's own logger alone if one is installed already.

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
        } else if self.enabled(record.metadata()) {
            eprintln!("quadload-master: {}: {}", record.target(), record.args());
        }
    }

    fn flush(&self) {}
}

/// Installs the logger unless the process already has one (then FMU messages go there).
pub fn install() {
    if log::set_logger(&LOGGER).is_ok() {
        log::set_max_level(LevelFilter::Warn);
    }
}
