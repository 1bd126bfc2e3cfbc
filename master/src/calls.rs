//! Thin wrappers over the FMI 2.0 calls of the `fmi` crate: a failed call as a [`CallError`]
//! (the function's name and the status it returned), setting one typed value, the FMI names of
//! statuses and of the getter and setter of each type.
//!
//! Nothing here turns a failure into a [`crate::MasterError`]: that needs the component name,
//! the time and the rows so far, which [`crate::instance`] has.

use fmi::fmi2::instance::Common;
use fmi::fmi2::Fmi2Error;

use crate::value::Value;
use crate::variable::VarType;

/// A failed FMI call: its name and the status it returned.
pub(crate) type CallError = (&'static str, Fmi2Error);

/// Sets one variable of any type.
pub(crate) fn set_value<I: Common>(inst: &mut I, vr: u32, value: &Value) -> Result<(), CallError> {
    let vr = [vr];
    match value {
        Value::Real(x) => inst
            .set_real(&vr, &[*x])
            .map(|_| ())
            .map_err(|e| ("fmi2SetReal", e)),
        Value::Integer(i) => inst
            .set_integer(&vr, &[*i])
            .map(|_| ())
            .map_err(|e| ("fmi2SetInteger", e)),
        Value::Boolean(b) => inst
            .set_boolean(&vr, &[*b as i32])
            .map(|_| ())
            .map_err(|e| ("fmi2SetBoolean", e)),
        Value::String(s) => {
            let c = std::ffi::CString::new(s.as_str())
                .map_err(|_| ("fmi2SetString", Fmi2Error::Error))?;
            inst.set_string(&vr, &[c]).map_err(|e| ("fmi2SetString", e))
        }
    }
}

/// The FMI name of a failure status.
pub(crate) fn status_name(e: &Fmi2Error) -> String {
    match e {
        Fmi2Error::Discard => "fmi2Discard".into(),
        Fmi2Error::Error => "fmi2Error".into(),
        Fmi2Error::Fatal => "fmi2Fatal".into(),
        other => other.to_string(),
    }
}

/// The FMI function that reads (`set` false) or writes (`set` true) a variable of type `ty`.
pub(crate) fn accessor_name(ty: VarType, set: bool) -> &'static str {
    match (ty, set) {
        (VarType::Real, false) => "fmi2GetReal",
        (VarType::Integer | VarType::Enumeration, false) => "fmi2GetInteger",
        (VarType::Boolean, false) => "fmi2GetBoolean",
        (VarType::String, false) => "fmi2GetString",
        (VarType::Real, true) => "fmi2SetReal",
        (VarType::Integer | VarType::Enumeration, true) => "fmi2SetInteger",
        (VarType::Boolean, true) => "fmi2SetBoolean",
        (VarType::String, true) => "fmi2SetString",
    }
}
