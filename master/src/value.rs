//! Typed values of model variables and their conversion from text (start values given as
//! `NAME=VALUE`, SSP parameter values) and back to text.
//!
//! What must hold: a value converts exactly as fmpy converts it (a Real is parsed to the
//! nearest f64, an Integer must fit 32 bits, a Boolean is `true`/`false`/`1`/`0` in any case),
//! and [`Value::to_text`] reads back to the same value. An FMI 3.0 variable's value is
//! [`Value::Fmi3`]: as many elements as the variable holds (an array's start value lists them
//! separated by spaces, as modelDescription.xml writes them), each in its type's range (an
//! Int8 in -128..=127, a UInt64 up to 2^64 - 1 exactly), a Binary as hexadecimal text.

use crate::error::MasterError;
use crate::variable::{Fmi3Type, VarType, Variable};

/// A value converted to its variable's type.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
    /// An FMI 3.0 variable's value (every element of an array).
    Fmi3(Fmi3Value),
}

/// The elements of an FMI 3.0 value, by the kind of C type they are passed as.
#[derive(Clone, Debug, PartialEq)]
pub enum Fmi3Value {
    /// Float64 and Float32 (rounded to f32 when set).
    Floats(Vec<f64>),
    /// Int8 .. Int64 and Enumeration, in the variable type's range.
    Ints(Vec<i64>),
    /// UInt8 .. UInt64, in the variable type's range.
    UInts(Vec<u64>),
    Booleans(Vec<bool>),
    Strings(Vec<String>),
    Binaries(Vec<Vec<u8>>),
}

impl Fmi3Value {
    /// The text [`convert_value`] reads back to this value.
    pub fn to_text(&self) -> String {
        fn join<T>(items: &[T], f: impl Fn(&T) -> String) -> String {
            items.iter().map(f).collect::<Vec<_>>().join(" ")
        }
        match self {
            Fmi3Value::Floats(v) => join(v, |x| format!("{x:?}")),
            Fmi3Value::Ints(v) => join(v, i64::to_string),
            Fmi3Value::UInts(v) => join(v, u64::to_string),
            Fmi3Value::Booleans(v) => join(v, bool::to_string),
            // A String variable is set from the whole text (arrays of Strings are refused).
            Fmi3Value::Strings(v) => v.join(" "),
            Fmi3Value::Binaries(v) => join(v, |b| b.iter().map(|x| format!("{x:02x}")).collect()),
        }
    }

    /// How many elements it holds.
    pub fn len(&self) -> usize {
        match self {
            Fmi3Value::Floats(v) => v.len(),
            Fmi3Value::Ints(v) => v.len(),
            Fmi3Value::UInts(v) => v.len(),
            Fmi3Value::Booleans(v) => v.len(),
            Fmi3Value::Strings(v) => v.len(),
            Fmi3Value::Binaries(v) => v.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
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
            Value::Fmi3(v) => v.to_text(),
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
        type_name: var.type_name(),
        detail: detail.to_string(),
    };
    if let Some(detail) = &var.fmi3 {
        if detail.structural {
            return Err(bad(
                " (a structural parameter: the master keeps the array sizes of the model \
                 description)",
            ));
        }
        return convert_fmi3(detail.ty, var.count(), text).map_err(|d| bad(&d));
    }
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

/// An FMI 3.0 value of `count` elements of type `ty` from its text; the error is the detail
/// of the message.
fn convert_fmi3(ty: Fmi3Type, count: usize, text: &str) -> Result<Value, String> {
    let items: Vec<&str> = match ty {
        // A String's text is its value, spaces and all.
        Fmi3Type::String => vec![text],
        _ => text.split_whitespace().collect(),
    };
    if ty == Fmi3Type::String && count != 1 {
        return Err(" (arrays of Strings cannot be set)".into());
    }
    if items.len() != count {
        return Err(format!(
            " (expected {count} value{} separated by spaces, got {})",
            if count == 1 { "" } else { "s" },
            items.len()
        ));
    }
    let value = match ty {
        Fmi3Type::Float64 | Fmi3Type::Float32 => Fmi3Value::Floats(
            items
                .iter()
                .map(|s| s.parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| " (expected numbers)".to_string())?,
        ),
        Fmi3Type::Boolean => Fmi3Value::Booleans(
            items
                .iter()
                .map(|s| match s.to_ascii_lowercase().as_str() {
                    "true" | "1" => Ok(true),
                    "false" | "0" => Ok(false),
                    _ => Err(" (expected true, false, 1 or 0)".to_string()),
                })
                .collect::<Result<_, _>>()?,
        ),
        Fmi3Type::String => Fmi3Value::Strings(vec![text.to_string()]),
        Fmi3Type::Binary => Fmi3Value::Binaries(
            items
                .iter()
                .map(|s| parse_hex(s).ok_or(" (expected hexadecimal bytes, e.g. 0a1b)".to_string()))
                .collect::<Result<_, _>>()?,
        ),
        _ => {
            let (lo, hi) = ty.integer_range().unwrap_or((0, 0));
            let mut parsed = Vec::with_capacity(items.len());
            for s in &items {
                match s.parse::<i128>() {
                    Ok(i) if (lo..=hi).contains(&i) => parsed.push(i),
                    _ => return Err(format!(" (expected an integer in {lo}..={hi})")),
                }
            }
            if lo < 0 {
                Fmi3Value::Ints(parsed.into_iter().map(|i| i as i64).collect())
            } else {
                Fmi3Value::UInts(parsed.into_iter().map(|i| i as u64).collect())
            }
        }
    };
    Ok(Value::Fmi3(value))
}

/// Bytes from hexadecimal text (an even number of digits).
pub fn parse_hex(s: &str) -> Option<Vec<u8>> {
    if !s.len().is_multiple_of(2) || !s.is_ascii() {
        return None;
    }
    (0..s.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&s[i..i + 2], 16).ok())
        .collect()
}
