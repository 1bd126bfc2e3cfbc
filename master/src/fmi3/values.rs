//! Typed values of an FMI 3.0 instance: every `fmi3Get/Set<Type>` between the master's f64
//! buffers and the FMU's own element types, and start values of every type (Strings,
//! Binaries, arrays) from their converted [`Value`].
//!
//! What must hold: a buffer passed holds exactly the batch's element count (arrays count
//! their elements); Booleans are read as bytes, never as Rust `bool`; integers set from f64
//! are truncated and saturated as Rust's `as` does (a table's values, as numpy casts them).

use std::ffi::{c_char, CString};

use crate::calls::{CallError, Status};
use crate::fmi3::library::{check, missing, Handle};
use crate::unit::Batch;
use crate::value::{Fmi3Value, Value};
use crate::variable::{Fmi3Type, Variable, Wire};

/// Reads `batch.count` values of element type `$t` with `$f` into `$out` as f64.
macro_rules! get_as {
    ($this:ident, $batch:ident, $out:ident, $field:ident, $name:literal, $t:ty) => {{
        let f = $this.library.$field.ok_or(missing($name))?;
        let mut buf: Vec<$t> = vec![<$t>::default(); $batch.count];
        // SAFETY: `buf` holds the batch's `count` values.
        check($name, unsafe {
            f(
                $this.ptr,
                $batch.vrs.as_ptr(),
                $batch.vrs.len(),
                buf.as_mut_ptr(),
                buf.len(),
            )
        })?;
        for (o, v) in $out.iter_mut().zip(&buf) {
            *o = *v as f64;
        }
        Ok(())
    }};
}

/// Writes `$values` (f64) as element type `$t` with `$f`.
macro_rules! set_as {
    ($this:ident, $vrs:expr, $values:expr, $field:ident, $name:literal, $t:ty) => {{
        let f = $this.library.$field.ok_or(missing($name))?;
        let buf: Vec<$t> = $values;
        let vrs: &[u32] = $vrs;
        // SAFETY: `buf` holds the values of `vrs`.
        check($name, unsafe {
            f($this.ptr, vrs.as_ptr(), vrs.len(), buf.as_ptr(), buf.len())
        })
    }};
}

pub(super) fn set_value(
    this: &Handle<'_>,
    variable: &Variable,
    value: &Value,
) -> Result<(), CallError> {
    use Fmi3Type as T;
    let Value::Fmi3(value) = value else {
        return Err(("fmi3Set* (an FMI 2.0 value)", Status::Error));
    };
    let ty = variable.fmi3.as_ref().map(|d| d.ty);
    let vrs = std::slice::from_ref(&variable.vr);
    match (ty, value) {
        (Some(T::Float64), Fmi3Value::Floats(v)) => {
            set_as!(this, vrs, v.clone(), set_float64, "fmi3SetFloat64", f64)
        }
        (Some(T::Float32), Fmi3Value::Floats(v)) => set_as!(
            this,
            vrs,
            v.iter().map(|&x| x as f32).collect(),
            set_float32,
            "fmi3SetFloat32",
            f32
        ),
        (Some(T::Int8), Fmi3Value::Ints(v)) => {
            set_as!(
                this,
                vrs,
                v.iter().map(|&x| x as i8).collect(),
                set_int8,
                "fmi3SetInt8",
                i8
            )
        }
        (Some(T::Int16), Fmi3Value::Ints(v)) => set_as!(
            this,
            vrs,
            v.iter().map(|&x| x as i16).collect(),
            set_int16,
            "fmi3SetInt16",
            i16
        ),
        (Some(T::Int32), Fmi3Value::Ints(v)) => set_as!(
            this,
            vrs,
            v.iter().map(|&x| x as i32).collect(),
            set_int32,
            "fmi3SetInt32",
            i32
        ),
        (Some(T::Int64 | T::Enumeration), Fmi3Value::Ints(v)) => {
            set_as!(this, vrs, v.clone(), set_int64, "fmi3SetInt64", i64)
        }
        (Some(T::UInt8), Fmi3Value::UInts(v)) => set_as!(
            this,
            vrs,
            v.iter().map(|&x| x as u8).collect(),
            set_uint8,
            "fmi3SetUInt8",
            u8
        ),
        (Some(T::UInt16), Fmi3Value::UInts(v)) => set_as!(
            this,
            vrs,
            v.iter().map(|&x| x as u16).collect(),
            set_uint16,
            "fmi3SetUInt16",
            u16
        ),
        (Some(T::UInt32), Fmi3Value::UInts(v)) => set_as!(
            this,
            vrs,
            v.iter().map(|&x| x as u32).collect(),
            set_uint32,
            "fmi3SetUInt32",
            u32
        ),
        (Some(T::UInt64), Fmi3Value::UInts(v)) => {
            set_as!(this, vrs, v.clone(), set_uint64, "fmi3SetUInt64", u64)
        }
        (Some(T::Boolean), Fmi3Value::Booleans(v)) => {
            set_as!(this, vrs, v.clone(), set_boolean, "fmi3SetBoolean", bool)
        }
        (Some(T::String), Fmi3Value::Strings(v)) => {
            let f = this.library.set_string.ok_or(missing("fmi3SetString"))?;
            let owned: Vec<CString> = v
                .iter()
                .map(|s| CString::new(s.as_str()))
                .collect::<Result<_, _>>()
                .map_err(|_| ("fmi3SetString (a NUL character)", Status::Error))?;
            let ptrs: Vec<*const c_char> = owned.iter().map(|s| s.as_ptr()).collect();
            // SAFETY: the strings live until the call returns.
            check("fmi3SetString", unsafe {
                f(this.ptr, vrs.as_ptr(), 1, ptrs.as_ptr(), ptrs.len())
            })
        }
        (Some(T::Binary), Fmi3Value::Binaries(v)) => {
            let f = this.library.set_binary.ok_or(missing("fmi3SetBinary"))?;
            let sizes: Vec<usize> = v.iter().map(Vec::len).collect();
            let ptrs: Vec<*const u8> = v.iter().map(|b| b.as_ptr()).collect();
            // SAFETY: each pointer holds its size's bytes until the call returns.
            check("fmi3SetBinary", unsafe {
                f(
                    this.ptr,
                    vrs.as_ptr(),
                    1,
                    sizes.as_ptr(),
                    ptrs.as_ptr(),
                    ptrs.len(),
                )
            })
        }
        _ => Err(("fmi3Set* (a value of another type)", Status::Error)),
    }
}

pub(super) fn get_values(
    this: &Handle<'_>,
    batch: &Batch,
    out: &mut [f64],
) -> Result<(), CallError> {
    use Fmi3Type as T;
    match batch.wire {
        Wire::Fmi3(T::Float64) => {
            let f = this.library.get_float64.ok_or(missing("fmi3GetFloat64"))?;
            // SAFETY: `out` holds the batch's `count` values.
            check("fmi3GetFloat64", unsafe {
                f(
                    this.ptr,
                    batch.vrs.as_ptr(),
                    batch.vrs.len(),
                    out.as_mut_ptr(),
                    out.len(),
                )
            })
        }
        Wire::Fmi3(T::Float32) => get_as!(this, batch, out, get_float32, "fmi3GetFloat32", f32),
        Wire::Fmi3(T::Int8) => get_as!(this, batch, out, get_int8, "fmi3GetInt8", i8),
        Wire::Fmi3(T::UInt8) => get_as!(this, batch, out, get_uint8, "fmi3GetUInt8", u8),
        Wire::Fmi3(T::Int16) => get_as!(this, batch, out, get_int16, "fmi3GetInt16", i16),
        Wire::Fmi3(T::UInt16) => get_as!(this, batch, out, get_uint16, "fmi3GetUInt16", u16),
        Wire::Fmi3(T::Int32) => get_as!(this, batch, out, get_int32, "fmi3GetInt32", i32),
        Wire::Fmi3(T::UInt32) => get_as!(this, batch, out, get_uint32, "fmi3GetUInt32", u32),
        Wire::Fmi3(T::Int64 | T::Enumeration) => {
            get_as!(this, batch, out, get_int64, "fmi3GetInt64", i64)
        }
        Wire::Fmi3(T::UInt64) => get_as!(this, batch, out, get_uint64, "fmi3GetUInt64", u64),
        Wire::Fmi3(T::Boolean) => {
            let f = this.library.get_boolean.ok_or(missing("fmi3GetBoolean"))?;
            let mut bytes = vec![0u8; batch.count];
            // SAFETY: one byte per value; read as bytes, never as bool (see the module
            // documentation).
            check("fmi3GetBoolean", unsafe {
                f(
                    this.ptr,
                    batch.vrs.as_ptr(),
                    batch.vrs.len(),
                    bytes.as_mut_ptr() as *mut bool,
                    bytes.len(),
                )
            })?;
            for (o, &b) in out.iter_mut().zip(&bytes) {
                *o = if b != 0 { 1.0 } else { 0.0 };
            }
            Ok(())
        }
        _ => Err(("fmi3Get* (not a numeric FMI 3.0 type)", Status::Error)),
    }
}

pub(super) fn set_values(
    this: &Handle<'_>,
    batch: &Batch,
    values: &[f64],
) -> Result<(), CallError> {
    use Fmi3Type as T;
    let vrs = &batch.vrs[..];
    // Integers as numpy casts floats to them (the inputs' convention): truncation,
    // saturating at the type's range.
    match batch.wire {
        Wire::Fmi3(T::Float64) => {
            let f = this.library.set_float64.ok_or(missing("fmi3SetFloat64"))?;
            // SAFETY: `values` holds the batch's values.
            check("fmi3SetFloat64", unsafe {
                f(
                    this.ptr,
                    vrs.as_ptr(),
                    vrs.len(),
                    values.as_ptr(),
                    values.len(),
                )
            })
        }
        Wire::Fmi3(T::Float32) => set_as!(
            this,
            vrs,
            values.iter().map(|&x| x as f32).collect(),
            set_float32,
            "fmi3SetFloat32",
            f32
        ),
        Wire::Fmi3(T::Int8) => set_as!(
            this,
            vrs,
            values.iter().map(|&x| x as i8).collect(),
            set_int8,
            "fmi3SetInt8",
            i8
        ),
        Wire::Fmi3(T::UInt8) => set_as!(
            this,
            vrs,
            values.iter().map(|&x| x as u8).collect(),
            set_uint8,
            "fmi3SetUInt8",
            u8
        ),
        Wire::Fmi3(T::Int16) => set_as!(
            this,
            vrs,
            values.iter().map(|&x| x as i16).collect(),
            set_int16,
            "fmi3SetInt16",
            i16
        ),
        Wire::Fmi3(T::UInt16) => set_as!(
            this,
            vrs,
            values.iter().map(|&x| x as u16).collect(),
            set_uint16,
            "fmi3SetUInt16",
            u16
        ),
        Wire::Fmi3(T::Int32) => set_as!(
            this,
            vrs,
            values.iter().map(|&x| x as i32).collect(),
            set_int32,
            "fmi3SetInt32",
            i32
        ),
        Wire::Fmi3(T::UInt32) => set_as!(
            this,
            vrs,
            values.iter().map(|&x| x as u32).collect(),
            set_uint32,
            "fmi3SetUInt32",
            u32
        ),
        Wire::Fmi3(T::Int64 | T::Enumeration) => set_as!(
            this,
            vrs,
            values.iter().map(|&x| x as i64).collect(),
            set_int64,
            "fmi3SetInt64",
            i64
        ),
        Wire::Fmi3(T::UInt64) => set_as!(
            this,
            vrs,
            values.iter().map(|&x| x as u64).collect(),
            set_uint64,
            "fmi3SetUInt64",
            u64
        ),
        Wire::Fmi3(T::Boolean) => set_as!(
            this,
            vrs,
            values.iter().map(|&x| x != 0.0).collect(),
            set_boolean,
            "fmi3SetBoolean",
            bool
        ),
        _ => Err(("fmi3Set* (not a numeric FMI 3.0 type)", Status::Error)),
    }
}
