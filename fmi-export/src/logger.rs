//! Messages to the host's logger callback.

use std::ffi::CString;

use crate::ffi::{fmi2CallbackLogger, fmi2ComponentEnvironment, fmi2Status};

use crate::error::LogCategoryError;

/// Categories the FMUs declare in their `LogCategories`.
pub const CATEGORY_EVENTS: &str = "logEvents";
pub const CATEGORY_WARNING: &str = "logStatusWarning";
pub const CATEGORY_ERROR: &str = "logStatusError";

/// The host's callback, of the FMI version it instantiated.
#[derive(Clone, Copy)]
enum Sink {
    /// A printf-style logger with the instance name.
    Fmi2(fmi2CallbackLogger),
    /// `fmi3LogMessageCallback`: the message as it is.
    Fmi3(fmi_sys::fmi3::fmi3LogMessageCallback),
}

/// The host's logger and what the host asked to see.
pub struct Logger {
    callback: Sink,
    environment: fmi2ComponentEnvironment,
    instance_name: CString,
    /// Debug logging per category, in the order of the model's `LogCategories`.
    enabled: Vec<(String, bool)>,
}

fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).unwrap_or_default()
}

impl Logger {
    pub fn new(
        callback: fmi2CallbackLogger,
        environment: fmi2ComponentEnvironment,
        instance_name: &str,
        categories: &[impl AsRef<str>],
        logging_on: bool,
    ) -> Self {
        Self {
            callback: Sink::Fmi2(callback),
            environment,
            instance_name: c_string(instance_name),
            enabled: categories
                .iter()
                .map(|c| (c.as_ref().to_string(), logging_on))
                .collect(),
        }
    }

    /// The logger of an FMI 3.0 instance (`logMessage` of `fmi3Instantiate*`, and its
    /// `instanceEnvironment`).
    pub fn new_fmi3(
        callback: fmi_sys::fmi3::fmi3LogMessageCallback,
        environment: fmi_sys::fmi3::fmi3InstanceEnvironment,
        instance_name: &str,
        categories: &[impl AsRef<str>],
        logging_on: bool,
    ) -> Self {
        let mut logger = Self::new(None, environment, instance_name, categories, logging_on);
        logger.callback = Sink::Fmi3(callback);
        logger
    }

    /// A logger that drops everything (for tests of models without a host).
    pub fn silent() -> Self {
        Self::new(None, std::ptr::null_mut(), "", &[] as &[&str], false)
    }

    fn emit(&self, status: fmi2Status, category: &str, message: &str) {
        let category = c_string(category);
        let message = c_string(message);
        match self.callback {
            // SAFETY: the host's logger takes a printf format; "%s" with one C string
            // argument keeps any '%' in the message from being interpreted.
            Sink::Fmi2(Some(cb)) => unsafe {
                cb(
                    self.environment,
                    self.instance_name.as_ptr(),
                    status,
                    category.as_ptr(),
                    c"%s".as_ptr(),
                    message.as_ptr(),
                )
            },
            // SAFETY: FMI 3.0 passes the message as it is; the statuses share their numbers.
            Sink::Fmi3(Some(cb)) => unsafe {
                cb(
                    self.environment,
                    status as fmi_sys::fmi3::fmi3Status,
                    category.as_ptr(),
                    message.as_ptr(),
                )
            },
            Sink::Fmi2(None) | Sink::Fmi3(None) => {}
        }
    }

    fn is_enabled(&self, category: &str) -> bool {
        self.enabled.iter().any(|(c, on)| c == category && *on)
    }

    /// Errors are always reported, whatever the debug-logging settings.
    pub fn error(&self, message: &str) {
        self.emit(fmi2Status::fmi2Error, CATEGORY_ERROR, message);
    }

    /// Warnings are always reported.
    pub fn warning(&self, message: &str) {
        self.emit(fmi2Status::fmi2Warning, CATEGORY_WARNING, message);
    }

    /// An event (e.g. a cable switch), reported when the host enabled `logEvents`.
    pub fn event(&self, message: &str) {
        if self.is_enabled(CATEGORY_EVENTS) {
            self.emit(fmi2Status::fmi2OK, CATEGORY_EVENTS, message);
        }
    }

    /// Is event logging on? (lets a model skip formatting messages nobody reads)
    pub fn events_enabled(&self) -> bool {
        self.is_enabled(CATEGORY_EVENTS)
    }

    /// `fmi2SetDebugLogging`: an empty list sets every category.
    pub fn set_debug_logging(
        &mut self,
        on: bool,
        categories: &[String],
    ) -> Result<(), LogCategoryError> {
        if categories.is_empty() {
            self.enabled.iter_mut().for_each(|(_, e)| *e = on);
            return Ok(());
        }
        for c in categories {
            match self.enabled.iter_mut().find(|(name, _)| name == c) {
                Some((_, e)) => *e = on,
                None => {
                    let known: Vec<&str> = self.enabled.iter().map(|(n, _)| n.as_str()).collect();
                    return Err(LogCategoryError {
                        category: c.clone(),
                        known: known.join(", "),
                    });
                }
            }
        }
        Ok(())
    }
}
