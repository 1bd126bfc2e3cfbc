//! Typed values of model variables and their conversion from text (start values given as
//! `NAME=VALUE`, SSP parameter values) and back to text.
//!
//! What must hold: a value converts exactly as fmpy converts it (a Real is parsed to the
//! nearest f64, an Integer must fit 32 bits, a Boolean is `true`/`false`/`1`/`0` in any case),
//! and [`Value::to_text`] reads back to the same value.

use crate::error::MasterError;
use crate::variable::{VarType, Variable};

/// A value converted to its variable's type.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

impl Value {
    /// The text that [`convert_value`] reads back to this value (Reals in the shortest
    /// round-trip form).
    pub fn to_text(&self) -> String {
        match self {
            Value::Real(x) => format!("{x:?}"),
            Value::Integer(i) => i.to_string(),
            Value::Boolean(b) => b.to_string(),
            Value::String(s) => s.clone(),
        }
    }
}

/// Splits `NAME=VALUE` (the value may contain `=`).
pub fn parse_start_value(s: &str) -> Result<(String, String), MasterError> {
    match s.split_once('=') {
        Some((n, v)) if !n.trim().is_empty() => Ok((n.trim().to_string(), v.trim().to_string())),
        _ => Err(MasterError::BadStartSyntax(s.to_string())),
    }
}

/// Converts `text` to `var`'s type: Real, Integer (and Enumeration), Boolean (`true`,
/// `false`, `1`, `0`, any case), String.
pub fn convert_value(var: &Variable, text: &str) -> Result<Value, MasterError> {
    let bad = |detail: &str| MasterError::BadValue {
        name: var.name.clone(),
        value: text.to_string(),
        type_name: var.ty.name(),
        detail: detail.to_string(),
    };
    let trimmed = text.trim();
    Ok(match var.ty {
        VarType::Real => Value::Real(trimmed.parse().map_err(|_| bad(""))?),
        VarType::Integer | VarType::Enumeration => Value::Integer(
            trimmed
                .parse()
                .map_err(|_| bad(" (expected a 32-bit integer)"))?,
        ),
        VarType::Boolean => match trimmed.to_ascii_lowercase().as_str() {
            "true" | "1" => Value::Boolean(true),
            "false" | "0" => Value::Boolean(false),
            _ => return Err(bad(" (expected true, false, 1 or 0)")),
        },
        VarType::String => Value::String(text.to_string()),
    })
}
