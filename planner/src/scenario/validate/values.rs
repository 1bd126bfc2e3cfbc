//! The checks of single values: a required table or value, a string, a number (integers
//! accepted) within a range, an integer; and the errors they make, each naming the field's
//! full path and quoting the value as written.

use toml::Value;

use super::super::error::ScenarioError;
use super::{Checker, Result};

impl Checker<'_> {
    pub(super) fn unknown(&self, path: &str, expected: &str) -> ScenarioError {
        ScenarioError::Unknown {
            origin: self.origin.to_string(),
            path: path.to_string(),
            expected: expected.to_string(),
        }
    }

    pub(super) fn missing(&self, path: &str) -> ScenarioError {
        ScenarioError::Missing {
            origin: self.origin.to_string(),
            path: path.to_string(),
        }
    }

    pub(super) fn invalid(
        &self,
        path: &str,
        value: impl ToString,
        expected: impl ToString,
    ) -> ScenarioError {
        ScenarioError::Invalid {
            origin: self.origin.to_string(),
            path: path.to_string(),
            value: value.to_string(),
            expected: expected.to_string(),
        }
    }

    pub(super) fn rejected(&self, path: &str, message: impl ToString) -> ScenarioError {
        ScenarioError::Rejected {
            origin: self.origin.to_string(),
            path: path.to_string(),
            message: message.to_string(),
        }
    }

    /// A required table.
    pub(super) fn section<'s, T>(&self, path: &str, section: &'s Option<T>) -> Result<&'s T> {
        section.as_ref().ok_or_else(|| self.missing(path))
    }

    /// A required value.
    pub(super) fn required<'v>(&self, path: &str, value: Option<&'v Value>) -> Result<&'v Value> {
        value.ok_or_else(|| self.missing(path))
    }

    pub(super) fn string<'v>(
        &self,
        path: &str,
        value: Option<&'v Value>,
    ) -> Result<Option<&'v str>> {
        match value {
            None => Ok(None),
            Some(Value::String(text)) => Ok(Some(text)),
            Some(other) => Err(self.invalid(path, other, "a string")),
        }
    }

    /// An optional number (integers are accepted), any value including NaN and infinities.
    pub(super) fn number(&self, path: &str, value: Option<&Value>) -> Result<Option<f64>> {
        match value {
            None => Ok(None),
            Some(raw) => as_number(raw)
                .map(Some)
                .ok_or_else(|| self.invalid(path, raw, "a number")),
        }
    }

    /// An optional number that must satisfy `ok` (described by `expected`).
    pub(super) fn number_where(
        &self,
        path: &str,
        value: Option<&Value>,
        expected: &str,
        ok: impl Fn(f64) -> bool,
    ) -> Result<Option<f64>> {
        match (self.number(path, value)?, value) {
            (Some(number), Some(raw)) if !ok(number) => Err(self.invalid(path, raw, expected)),
            (number, _) => Ok(number),
        }
    }

    pub(super) fn require_number_where(
        &self,
        path: &str,
        value: Option<&Value>,
        expected: &str,
        ok: impl Fn(f64) -> bool,
    ) -> Result<f64> {
        let raw = self.required(path, value)?;
        let number = as_number(raw).ok_or_else(|| self.invalid(path, raw, "a number"))?;
        if ok(number) {
            Ok(number)
        } else {
            Err(self.invalid(path, raw, expected))
        }
    }

    pub(super) fn integer_where(
        &self,
        path: &str,
        value: Option<&Value>,
        expected: &str,
        ok: impl Fn(i64) -> bool,
    ) -> Result<Option<i64>> {
        match value {
            None => Ok(None),
            Some(Value::Integer(integer)) if ok(*integer) => Ok(Some(*integer)),
            Some(other) => Err(self.invalid(path, other, expected)),
        }
    }
}

pub(super) fn as_number(value: &Value) -> Option<f64> {
    match value {
        Value::Float(number) => Some(*number),
        Value::Integer(integer) => Some(*integer as f64),
        _ => None,
    }
}

/// `[a, b]` of two finite numbers.
pub(super) fn as_pair(value: &Value) -> Option<[f64; 2]> {
    match value {
        Value::Array(items) if items.len() == 2 => {
            let (first, second) = (as_number(&items[0])?, as_number(&items[1])?);
            (first.is_finite() && second.is_finite()).then_some([first, second])
        }
        _ => None,
    }
}

pub(super) fn positive(x: f64) -> bool {
    x.is_finite() && x > 0.0
}

pub(super) fn non_negative(x: f64) -> bool {
    x.is_finite() && x >= 0.0
}
