//! The status queries of `fmi2GetStatus` and its typed siblings: steps are never
//! asynchronous, so only the last successful time and whether the instance terminated are
//! reported.
#![allow(clippy::missing_safety_doc)]

use super::with_instance;
use crate::ffi::*;
use crate::instance::Phase;
use crate::model::Model;

pub unsafe fn get_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    with_instance::<M>(c, "fmi2GetStatus", |_inst| {
        if value.is_null() {
            return Err("value pointer is NULL".into());
        }
        match kind {
            FMI2_DO_STEP_STATUS => {
                *value = fmi2Status::fmi2OK;
                Ok(fmi2Status::fmi2OK)
            }
            _ => Err(format!("status kind {kind} is not provided by fmi2GetStatus").into()),
        }
    })
}

pub unsafe fn get_real_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    with_instance::<M>(c, "fmi2GetRealStatus", |inst| {
        if value.is_null() {
            return Err("value pointer is NULL".into());
        }
        match kind {
            FMI2_LAST_SUCCESSFUL_TIME => {
                *value = inst.time;
                Ok(fmi2Status::fmi2OK)
            }
            _ => Err(format!("status kind {kind} is not a Real status").into()),
        }
    })
}

pub unsafe fn get_integer_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    with_instance::<M>(c, "fmi2GetIntegerStatus", |_| {
        Err(format!("status kind {kind} is not an Integer status").into())
    })
}

pub unsafe fn get_boolean_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    with_instance::<M>(c, "fmi2GetBooleanStatus", |inst| {
        if value.is_null() {
            return Err("value pointer is NULL".into());
        }
        match kind {
            FMI2_TERMINATED => {
                *value = if inst.phase == Phase::Terminated {
                    FMI2_TRUE
                } else {
                    FMI2_FALSE
                };
                Ok(fmi2Status::fmi2OK)
            }
            _ => Err(format!("status kind {kind} is not a Boolean status").into()),
        }
    })
}

pub unsafe fn get_string_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    _value: *mut fmi2String,
) -> fmi2Status {
    with_instance::<M>(c, "fmi2GetStringStatus", |_| {
        Err(format!(
            "status kind {kind}: steps are never asynchronous, so there is no pending status"
        )
        .into())
    })
}
