//! `fmi2Get*` and `fmi2Set*` (the value references and when a variable may be set checked
//! against the model description, Real values against their declared ranges) and
//! `fmi2GetDirectionalDerivative`.
#![allow(clippy::missing_safety_doc)]

use std::ffi::CString;

use quadload_model_description::ValueType;

use super::{c_str, slice, slice_mut, with_instance};
use crate::error::CallError;
use crate::ffi::*;
use crate::instance::{Instance, Phase};
use crate::model::{Interface, Model};
use crate::registry;

/// Where a variable may be read (FMI 3.0's getters share it).
pub(crate) const READABLE: &[Phase] = &[
    Phase::Instantiated,
    Phase::InitializationMode,
    Phase::StepComplete,
    Phase::StepFailed,
    Phase::Terminated,
    Phase::Error,
    Phase::EventMode,
    Phase::ContinuousTimeMode,
];

/// Where a variable may be written (FMI 3.0's setters share it).
pub(crate) const WRITABLE: &[Phase] = &[
    Phase::Instantiated,
    Phase::InitializationMode,
    Phase::StepComplete,
    Phase::EventMode,
    Phase::ContinuousTimeMode,
];

/// The shared body of the `fmi2Get*` functions.
unsafe fn get_values<M: Model, T>(
    c: fmi2Component,
    function: &str,
    value_type: ValueType,
    vr: *const fmi2ValueReference,
    n: usize,
    values: *mut T,
    mut read: impl FnMut(&mut Instance<M>, u32) -> Result<T, CallError>,
) -> fmi2Status {
    with_instance::<M>(c, function, |inst| {
        inst.require(function, READABLE)?;
        let vrs = slice(vr, n, "vr")?;
        let out = slice_mut(values, n, "value")?;
        for (i, &r) in vrs.iter().enumerate() {
            Instance::<M>::variable(value_type, r)?;
            out[i] = read(inst, r)?;
        }
        Ok(fmi2Status::fmi2OK)
    })
}

/// The shared body of the `fmi2Set*` functions.
unsafe fn set_values<M: Model, T: Copy>(
    c: fmi2Component,
    function: &str,
    value_type: ValueType,
    vr: *const fmi2ValueReference,
    n: usize,
    values: *const T,
    mut write: impl FnMut(
        &mut Instance<M>,
        &quadload_model_description::Variable,
        T,
    ) -> Result<(), CallError>,
) -> fmi2Status {
    with_instance::<M>(c, function, |inst| {
        inst.require(function, WRITABLE)?;
        let vrs = slice(vr, n, "vr")?;
        let vals = slice(values, n, "value")?;
        for (&r, &v) in vrs.iter().zip(vals) {
            let var = Instance::<M>::variable(value_type, r)?;
            inst.check_settable(function, var)?;
            write(inst, var, v)?;
        }
        Ok(fmi2Status::fmi2OK)
    })
}

pub unsafe fn get_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *mut fmi2Real,
) -> fmi2Status {
    get_values::<M, f64>(c, "fmi2GetReal", ValueType::Real, vr, n, v, |inst, r| {
        Ok(inst.model.get_real(r)?)
    })
}

pub unsafe fn get_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *mut fmi2Integer,
) -> fmi2Status {
    get_values::<M, i32>(
        c,
        "fmi2GetInteger",
        ValueType::Integer,
        vr,
        n,
        v,
        |inst, r| Ok(inst.model.get_integer(r)?),
    )
}

pub unsafe fn get_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *mut fmi2Boolean,
) -> fmi2Status {
    get_values::<M, fmi2Boolean>(
        c,
        "fmi2GetBoolean",
        ValueType::Boolean,
        vr,
        n,
        v,
        |inst, r| {
            Ok(if inst.model.get_boolean(r)? {
                FMI2_TRUE
            } else {
                FMI2_FALSE
            })
        },
    )
}

pub unsafe fn get_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *mut fmi2String,
) -> fmi2Status {
    let _ = registry::with::<Instance<M>, _>(c as usize, |inst| inst.strings.clear());
    get_values::<M, fmi2String>(
        c,
        "fmi2GetString",
        ValueType::String,
        vr,
        n,
        v,
        |inst, r| {
            let s = CString::new(inst.model.get_string(r)?.replace('\0', " "))
                .map_err(|e| e.to_string())?;
            let p = s.as_ptr();
            inst.strings.push(s);
            Ok(p)
        },
    )
}

fn check_real(var: &quadload_model_description::Variable, value: f64) -> Result<(), CallError> {
    match crate::instance::range_violation(var, value) {
        Some(message) => Err(message.into()),
        None => Ok(()),
    }
}

pub unsafe fn set_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *const fmi2Real,
) -> fmi2Status {
    set_values::<M, f64>(
        c,
        "fmi2SetReal",
        ValueType::Real,
        vr,
        n,
        v,
        |inst, var, x| {
            check_real(var, x)?;
            Ok(inst.model.set_real(var.value_reference, x)?)
        },
    )
}

pub unsafe fn set_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *const fmi2Integer,
) -> fmi2Status {
    set_values::<M, i32>(
        c,
        "fmi2SetInteger",
        ValueType::Integer,
        vr,
        n,
        v,
        |inst, var, x| {
            if var.min.is_some_and(|m| (x as f64) < m) || var.max.is_some_and(|m| (x as f64) > m) {
                let bound = |b: Option<f64>| b.map_or("unbounded".to_string(), |v| v.to_string());
                return Err(format!(
                    "{} = {x} is outside its range [{}, {}]",
                    var.name,
                    bound(var.min),
                    bound(var.max)
                )
                .into());
            }
            Ok(inst.model.set_integer(var.value_reference, x)?)
        },
    )
}

pub unsafe fn set_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *const fmi2Boolean,
) -> fmi2Status {
    set_values::<M, fmi2Boolean>(
        c,
        "fmi2SetBoolean",
        ValueType::Boolean,
        vr,
        n,
        v,
        |inst, var, x| {
            Ok(inst
                .model
                .set_boolean(var.value_reference, x != FMI2_FALSE)?)
        },
    )
}

pub unsafe fn set_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *const fmi2String,
) -> fmi2Status {
    set_values::<M, fmi2String>(
        c,
        "fmi2SetString",
        ValueType::String,
        vr,
        n,
        v,
        |inst, var, p| {
            let s = c_str(p).ok_or_else(|| format!("{}: the string is NULL", var.name))?;
            Ok(inst.model.set_string(var.value_reference, &s)?)
        },
    )
}

/// The phases and the interface's declaration (`attribute`, as the standard in use spells it)
/// that allow a directional derivative: shared by FMI 2.0 and FMI 3.0 so both refuse alike.
pub(crate) fn require_derivatives<M: Model>(
    inst: &Instance<M>,
    function: &str,
    attribute: &str,
) -> Result<(), CallError> {
    inst.require(
        function,
        &[
            Phase::InitializationMode,
            Phase::StepComplete,
            Phase::StepFailed,
            Phase::EventMode,
            Phase::ContinuousTimeMode,
            Phase::Terminated,
        ],
    )?;
    let info = M::info();
    let provided = match inst.env.interface {
        Interface::CoSimulation => info.provides_directional_derivative,
        Interface::ModelExchange => info
            .model_exchange
            .as_ref()
            .is_some_and(|me| me.provides_directional_derivative),
    };
    if provided {
        Ok(())
    } else {
        Err(format!("not supported: {attribute} is false").into())
    }
}

/// A seed with a NaN or an infinity is refused, naming the argument and the index.
pub(crate) fn check_finite_seed(seed: &[f64], name: &str) -> Result<(), CallError> {
    match seed.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        Some((i, v)) => Err(format!("{name}[{i}] = {v} is not a finite number").into()),
        None => Ok(()),
    }
}

/// `fmi2GetDirectionalDerivative`, when the interface in use declares
/// `providesDirectionalDerivative`: every reference must name a Real variable, the seed
/// finite; the model computes.
pub unsafe fn get_directional_derivative<M: Model>(
    c: fmi2Component,
    unknown: *const fmi2ValueReference,
    n_unknown: usize,
    known: *const fmi2ValueReference,
    n_known: usize,
    seed: *const fmi2Real,
    sensitivity: *mut fmi2Real,
) -> fmi2Status {
    const FUNCTION: &str = "fmi2GetDirectionalDerivative";
    with_instance::<M>(c, FUNCTION, |inst| {
        require_derivatives(inst, FUNCTION, "providesDirectionalDerivative")?;
        let unknowns = slice(unknown, n_unknown, "vUnknown_ref")?;
        let knowns = slice(known, n_known, "vKnown_ref")?;
        let seed = slice(seed, n_known, "dvKnown")?;
        let out = slice_mut(sensitivity, n_unknown, "dvUnknown")?;
        // The value references are the model's to check (see Model::directional_derivative).
        check_finite_seed(seed, "dvKnown")?;
        inst.model
            .directional_derivative(unknowns, knowns, seed, out)?;
        Ok(fmi2Status::fmi2OK)
    })
}
