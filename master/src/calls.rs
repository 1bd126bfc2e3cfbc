//! What every FMI call wrapper shares, whichever the version: a failed call as a
//! [`CallError`] (the function's name and the status it returned), the FMI names of statuses,
//! and the getter and setter of each variable's type.
//!
//! Nothing here turns a failure into a [`crate::MasterError`]: that needs the component name,
//! the time and the rows so far, which [`crate::unit`] has.
//!
//! What must hold: every call name starts with its version's prefix (`fmi2`, `fmi3`), so that
//! [`status_name`] names the status as that version does (`fmi2Discard`, `fmi3Error`).

use crate::variable::{Variable, Wire};

/// A failure status an FMU returned (or the master assigns to a refused call).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Status {
    Discard,
    Error,
    Fatal,
}

/// A failed FMI call: its name and the status it returned.
pub(crate) type CallError = (&'static str, Status);

impl From<fmi::fmi2::Fmi2Error> for Status {
    fn from(e: fmi::fmi2::Fmi2Error) -> Status {
        use fmi::fmi2::Fmi2Error;
        match e {
            Fmi2Error::Discard => Status::Discard,
            Fmi2Error::Fatal => Status::Fatal,
            // Error, and whatever else the crate reports (a bad status code).
            _ => Status::Error,
        }
    }
}

/// The FMI name of a failure status of `call` (`fmi2Error`, `fmi3Discard`, ...).
pub(crate) fn status_name(call: &str, status: Status) -> String {
    let prefix = if call.starts_with("fmi3") {
        "fmi3"
    } else {
        "fmi2"
    };
    let name = match status {
        Status::Discard => "Discard",
        Status::Error => "Error",
        Status::Fatal => "Fatal",
    };
    format!("{prefix}{name}")
}

/// The FMI function that reads (`set` false) or writes (`set` true) `variable`.
pub(crate) fn accessor_name(variable: &Variable, set: bool) -> &'static str {
    use crate::variable::Fmi3Type as T;
    macro_rules! pick {
        ($get:literal, $set:literal) => {
            if set {
                $set
            } else {
                $get
            }
        };
    }
    match variable.wire() {
        Wire::Fmi2Real => pick!("fmi2GetReal", "fmi2SetReal"),
        Wire::Fmi2Integer => pick!("fmi2GetInteger", "fmi2SetInteger"),
        Wire::Fmi2Boolean => pick!("fmi2GetBoolean", "fmi2SetBoolean"),
        Wire::Fmi2String => pick!("fmi2GetString", "fmi2SetString"),
        Wire::Fmi3(T::Float64) => pick!("fmi3GetFloat64", "fmi3SetFloat64"),
        Wire::Fmi3(T::Float32) => pick!("fmi3GetFloat32", "fmi3SetFloat32"),
        Wire::Fmi3(T::Int8) => pick!("fmi3GetInt8", "fmi3SetInt8"),
        Wire::Fmi3(T::UInt8) => pick!("fmi3GetUInt8", "fmi3SetUInt8"),
        Wire::Fmi3(T::Int16) => pick!("fmi3GetInt16", "fmi3SetInt16"),
        Wire::Fmi3(T::UInt16) => pick!("fmi3GetUInt16", "fmi3SetUInt16"),
        Wire::Fmi3(T::Int32) => pick!("fmi3GetInt32", "fmi3SetInt32"),
        Wire::Fmi3(T::UInt32) => pick!("fmi3GetUInt32", "fmi3SetUInt32"),
        Wire::Fmi3(T::Int64 | T::Enumeration) => pick!("fmi3GetInt64", "fmi3SetInt64"),
        Wire::Fmi3(T::UInt64) => pick!("fmi3GetUInt64", "fmi3SetUInt64"),
        Wire::Fmi3(T::Boolean) => pick!("fmi3GetBoolean", "fmi3SetBoolean"),
        Wire::Fmi3(T::String) => pick!("fmi3GetString", "fmi3SetString"),
        Wire::Fmi3(T::Binary) => pick!("fmi3GetBinary", "fmi3SetBinary"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statuses_are_named_by_the_calls_version() {
        assert_eq!(status_name("fmi2DoStep", Status::Discard), "fmi2Discard");
        assert_eq!(status_name("fmi3DoStep", Status::Error), "fmi3Error");
        assert_eq!(status_name("fmi3GetFloat64", Status::Fatal), "fmi3Fatal");
    }
}
