//! `fmi3Get*`/`fmi3Set*` over the FMI 3.0 value references of
//! `quadload_model_description::fmi3` (each type's FMI 2.0 references in a range of its own,
//! `time`, the event indicators), and the directional and adjoint derivatives.
//!
//! What must hold: a reference is decoded by its range and then checked against the model
//! description exactly as FMI 2.0's is (type, existence, settable now, finite and in range),
//! so both versions refuse the same misuse; `nValues` equals `nValueReferences` (every
//! variable is a scalar); only the types the FMUs have (Float64, Int32, Boolean, String)
//! have variables, a reference given to any other type's function is refused.
#![allow(clippy::missing_safety_doc)]

use std::ffi::CString;

use fmi_sys::fmi3::*;
use quadload_model_description::fmi3::{decode, Reference};
use quadload_model_description::{ValueType, Variable};

use super::status;
use crate::api::values::{check_finite_seed, require_derivatives, READABLE, WRITABLE};
use crate::api::{c_str, slice, slice_mut, with_instance};
use crate::error::{CallError, ModelError};
use crate::ffi::fmi2Status;
use crate::instance::{range_violation, Instance};
use crate::model::Model;
use crate::registry;

/// How an FMU computes its event indicators for `fmi3GetFloat64` of one (a Model Exchange
/// model's `event_indicators`), or `None` for an FMU without them.
pub type Indicators<M> = Option<fn(&mut M, &mut [f64]) -> Result<(), ModelError>>;

fn type_name(value_type: ValueType) -> &'static str {
    match value_type {
        ValueType::Real => "Float64",
        ValueType::Integer => "Int32",
        ValueType::Boolean => "Boolean",
        ValueType::String => "String",
    }
}

fn unknown<M: Model>(type_name: &str, vr: u32) -> CallError {
    format!(
        "unknown value reference {vr} for type {type_name} in {}",
        M::info().model_identifier
    )
    .into()
}

/// The variable of `value_type` that the FMI 3.0 reference `vr` names.
fn variable<M: Model>(value_type: ValueType, vr: u32) -> Result<&'static Variable, CallError> {
    match decode(vr) {
        Some(Reference::Variable(t, vr2)) if t == value_type => M::info()
            .variable(t, vr2)
            .ok_or_else(|| unknown::<M>(type_name(value_type), vr)),
        _ => Err(unknown::<M>(type_name(value_type), vr)),
    }
}

fn check_counts(n_refs: usize, n_values: usize) -> Result<(), CallError> {
    if n_refs == n_values {
        Ok(())
    } else {
        Err(format!(
            "nValues = {n_values} but nValueReferences = {n_refs}: every variable is a scalar"
        )
        .into())
    }
}

/// The shared body of the getters of one type's model variables.
unsafe fn get_values<M: Model, T>(
    c: fmi3Instance,
    function: &str,
    value_type: ValueType,
    (vr, n, values, n_values): (*const fmi3ValueReference, usize, *mut T, usize),
    mut read: impl FnMut(&mut Instance<M>, &'static Variable) -> Result<T, CallError>,
) -> fmi3Status {
    status(with_instance::<M>(c, function, |inst| {
        inst.require(function, READABLE)?;
        check_counts(n, n_values)?;
        let vrs = slice(vr, n, "valueReferences")?;
        let out = slice_mut(values, n, "values")?;
        for (o, &r) in out.iter_mut().zip(vrs) {
            *o = read(inst, variable::<M>(value_type, r)?)?;
        }
        Ok(fmi2Status::fmi2OK)
    }))
}

/// The shared body of the setters of one type's model variables.
unsafe fn set_values<M: Model, T: Copy>(
    c: fmi3Instance,
    function: &str,
    value_type: ValueType,
    (vr, n, values, n_values): (*const fmi3ValueReference, usize, *const T, usize),
    mut write: impl FnMut(&mut Instance<M>, &'static Variable, T) -> Result<(), CallError>,
) -> fmi3Status {
    status(with_instance::<M>(c, function, |inst| {
        inst.require(function, WRITABLE)?;
        check_counts(n, n_values)?;
        let vrs = slice(vr, n, "valueReferences")?;
        let vals = slice(values, n, "values")?;
        for (&r, &v) in vrs.iter().zip(vals) {
            let var = variable::<M>(value_type, r)?;
            inst.check_settable(function, var)?;
            write(inst, var, v)?;
        }
        Ok(fmi2Status::fmi2OK)
    }))
}

/// `fmi3GetFloat64`: the model's Real variables, `time`, and the event indicators.
pub unsafe fn get_float64<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    n: usize,
    values: *mut fmi3Float64,
    n_values: usize,
    indicators: Indicators<M>,
) -> fmi3Status {
    const FUNCTION: &str = "fmi3GetFloat64";
    status(with_instance::<M>(c, FUNCTION, |inst| {
        inst.require(FUNCTION, READABLE)?;
        check_counts(n, n_values)?;
        let vrs = slice(vr, n, "valueReferences")?;
        let out = slice_mut(values, n, "values")?;
        let n_indicators = M::info().number_of_event_indicators;
        let mut z = Vec::new();
        for (o, &r) in out.iter_mut().zip(vrs) {
            *o = match (decode(r), indicators) {
                (Some(Reference::Time), _) => inst.time,
                (Some(Reference::EventIndicator(i)), Some(compute)) if i < n_indicators => {
                    if z.is_empty() {
                        z = vec![0.0; n_indicators];
                        compute(&mut inst.model, &mut z)?;
                    }
                    z[i]
                }
                _ => {
                    let var = variable::<M>(ValueType::Real, r)?;
                    inst.model.get_real(var.value_reference)?
                }
            };
        }
        Ok(fmi2Status::fmi2OK)
    }))
}

pub unsafe fn set_float64<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    n: usize,
    values: *const fmi3Float64,
    n_values: usize,
) -> fmi3Status {
    set_values::<M, f64>(
        c,
        "fmi3SetFloat64",
        ValueType::Real,
        (vr, n, values, n_values),
        |inst, var, x| {
            if let Some(message) = range_violation(var, x) {
                return Err(message.into());
            }
            Ok(inst.model.set_real(var.value_reference, x)?)
        },
    )
}

pub unsafe fn get_int32<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    n: usize,
    values: *mut fmi3Int32,
    n_values: usize,
) -> fmi3Status {
    get_values::<M, i32>(
        c,
        "fmi3GetInt32",
        ValueType::Integer,
        (vr, n, values, n_values),
        |inst, var| Ok(inst.model.get_integer(var.value_reference)?),
    )
}

pub unsafe fn set_int32<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    n: usize,
    values: *const fmi3Int32,
    n_values: usize,
) -> fmi3Status {
    set_values::<M, i32>(
        c,
        "fmi3SetInt32",
        ValueType::Integer,
        (vr, n, values, n_values),
        |inst, var, x| {
            if let Some(message) = range_violation(var, f64::from(x)) {
                return Err(message.into());
            }
            Ok(inst.model.set_integer(var.value_reference, x)?)
        },
    )
}

/// `fmi3GetBoolean`; the values are written as bytes 0 and 1.
pub unsafe fn get_boolean<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    n: usize,
    values: *mut fmi3Boolean,
    n_values: usize,
) -> fmi3Status {
    get_values::<M, u8>(
        c,
        "fmi3GetBoolean",
        ValueType::Boolean,
        (vr, n, values.cast::<u8>(), n_values),
        |inst, var| Ok(u8::from(inst.model.get_boolean(var.value_reference)?)),
    )
}

/// `fmi3SetBoolean`; each value is read as a byte, any nonzero one true.
pub unsafe fn set_boolean<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    n: usize,
    values: *const fmi3Boolean,
    n_values: usize,
) -> fmi3Status {
    set_values::<M, u8>(
        c,
        "fmi3SetBoolean",
        ValueType::Boolean,
        (vr, n, values.cast::<u8>(), n_values),
        |inst, var, x| Ok(inst.model.set_boolean(var.value_reference, x != 0)?),
    )
}

/// `fmi3GetString`: the strings live until the next `fmi3GetString` on the instance.
pub unsafe fn get_string<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    n: usize,
    values: *mut fmi3String,
    n_values: usize,
) -> fmi3Status {
    let _ = registry::with::<Instance<M>, _>(c as usize, |inst| inst.strings.clear());
    get_values::<M, fmi3String>(
        c,
        "fmi3GetString",
        ValueType::String,
        (vr, n, values, n_values),
        |inst, var| {
            let s = CString::new(
                inst.model
                    .get_string(var.value_reference)?
                    .replace('\0', " "),
            )
            .map_err(|e| e.to_string())?;
            let p = s.as_ptr();
            inst.strings.push(s);
            Ok(p)
        },
    )
}

pub unsafe fn set_string<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    n: usize,
    values: *const fmi3String,
    n_values: usize,
) -> fmi3Status {
    set_values::<M, fmi3String>(
        c,
        "fmi3SetString",
        ValueType::String,
        (vr, n, values, n_values),
        |inst, var, p| {
            let s = c_str(p).ok_or_else(|| format!("{}: the string is NULL", var.name))?;
            Ok(inst.model.set_string(var.value_reference, &s)?)
        },
    )
}

/// The getters and setters of a type no FMU here has (Float32, the other integers, Binary,
/// Clock): no reference names a variable of it, so any is refused; none given is a call that
/// does nothing.
pub unsafe fn no_variables_of_type<M: Model>(
    c: fmi3Instance,
    function: &str,
    type_name: &str,
    vr: *const fmi3ValueReference,
    n: usize,
) -> fmi3Status {
    status(with_instance::<M>(c, function, |_| {
        let vrs = slice(vr, n, "valueReferences")?;
        match vrs.first() {
            Some(&r) => Err(format!(
                "unknown value reference {r} for type {type_name} in {}: it has no {type_name} variables",
                M::info().model_identifier
            )
            .into()),
            None => Ok(fmi2Status::fmi2OK),
        }
    }))
}

/// The FMI 2.0 references of Real variables given as FMI 3.0 ones (the model checks that
/// they are unknowns and knowns of its own, as for FMI 2.0).
fn real_references<M: Model>(vrs: &[u32], what: &str) -> Result<Vec<u32>, CallError> {
    vrs.iter()
        .map(|&r| match decode(r) {
            Some(Reference::Variable(ValueType::Real, vr2)) => Ok(vr2),
            _ => Err(format!(
                "{what}: value reference {r} names no Float64 variable of {} with derivatives",
                M::info().model_identifier
            )
            .into()),
        })
        .collect()
}

/// The arguments of a derivative call: the references and their count, the seed and the
/// sensitivity with their counts.
type DerivativeArgs = (
    (*const fmi3ValueReference, usize),
    (*const fmi3ValueReference, usize),
    (*const fmi3Float64, usize),
    (*mut fmi3Float64, usize),
);

/// The shared body of the directional and adjoint derivatives: checks the declaration, the
/// phase, the counts (`seed` as long as `seed_over`'s references, `sensitivity` as the
/// other's: `"nKnowns"` or `"nUnknowns"`), the references and the seed, then `compute`s.
unsafe fn derivative<M: Model>(
    c: fmi3Instance,
    function: &str,
    adjoint: bool,
    (unknowns, knowns, seed, sensitivity): DerivativeArgs,
    compute: impl FnOnce(&mut M, &[u32], &[u32], &[f64], &mut [f64]) -> Result<(), CallError>,
) -> fmi3Status {
    status(with_instance::<M>(c, function, |inst| {
        require_derivatives(inst, function, "providesDirectionalDerivatives")?;
        let ((seed_over, n_seed_over), (sens_over, n_sens_over)) = if adjoint {
            (("nUnknowns", unknowns.1), ("nKnowns", knowns.1))
        } else {
            (("nKnowns", knowns.1), ("nUnknowns", unknowns.1))
        };
        if seed.1 != n_seed_over {
            return Err(format!("nSeed = {} but {seed_over} = {n_seed_over}", seed.1).into());
        }
        if sensitivity.1 != n_sens_over {
            return Err(format!(
                "nSensitivity = {} but {sens_over} = {n_sens_over}",
                sensitivity.1
            )
            .into());
        }
        let unknown_refs =
            real_references::<M>(slice(unknowns.0, unknowns.1, "unknowns")?, "unknowns")?;
        let known_refs = real_references::<M>(slice(knowns.0, knowns.1, "knowns")?, "knowns")?;
        let seed = slice(seed.0, seed.1, "seed")?;
        let out = slice_mut(sensitivity.0, sensitivity.1, "sensitivity")?;
        check_finite_seed(seed, "seed")?;
        compute(&mut inst.model, &unknown_refs, &known_refs, seed, out)?;
        Ok(fmi2Status::fmi2OK)
    }))
}

/// `fmi3GetDirectionalDerivative`: `sensitivity = J seed`, `J = d unknowns / d knowns`.
#[allow(clippy::too_many_arguments)]
pub unsafe fn get_directional_derivative<M: Model>(
    c: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    n_unknowns: usize,
    knowns: *const fmi3ValueReference,
    n_knowns: usize,
    seed: *const fmi3Float64,
    n_seed: usize,
    sensitivity: *mut fmi3Float64,
    n_sensitivity: usize,
) -> fmi3Status {
    derivative::<M>(
        c,
        "fmi3GetDirectionalDerivative",
        false,
        (
            (unknowns, n_unknowns),
            (knowns, n_knowns),
            (seed, n_seed),
            (sensitivity, n_sensitivity),
        ),
        |model, unknowns, knowns, seed, out| {
            Ok(model.directional_derivative(unknowns, knowns, seed, out)?)
        },
    )
}

/// `fmi3GetAdjointDerivative`: `sensitivity = Jᵀ seed` (`seed` over the unknowns,
/// `sensitivity` over the knowns), column by column of the model's exact directional
/// derivatives: `sensitivity[j] = seed · (J e_j)`.
#[allow(clippy::too_many_arguments)]
pub unsafe fn get_adjoint_derivative<M: Model>(
    c: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    n_unknowns: usize,
    knowns: *const fmi3ValueReference,
    n_knowns: usize,
    seed: *const fmi3Float64,
    n_seed: usize,
    sensitivity: *mut fmi3Float64,
    n_sensitivity: usize,
) -> fmi3Status {
    derivative::<M>(
        c,
        "fmi3GetAdjointDerivative",
        true,
        (
            (unknowns, n_unknowns),
            (knowns, n_knowns),
            (seed, n_seed),
            (sensitivity, n_sensitivity),
        ),
        |model, unknowns, knowns, seed, out| {
            let mut column = vec![0.0; unknowns.len()];
            for (o, &known) in out.iter_mut().zip(knowns) {
                model.directional_derivative(unknowns, &[known], &[1.0], &mut column)?;
                *o = seed.iter().zip(&column).map(|(s, d)| s * d).sum();
            }
            Ok(())
        },
    )
}
