//! Reading a scenario: the file's bytes, TOML syntax, the file's shape (serde, unknown fields
//! refused), then the validation pass. Errors of the first three steps are turned into
//! [`ScenarioError`]s that name the file and the field the same way the validation does.

use std::fmt::Write;
use std::path::Path;

use serde_path_to_error::{Path as FieldPath, Segment};
use toml::{Table, Value};

use super::error::ScenarioError;
use super::file::ScenarioFile;
use super::model::{AnyScenario, Scenario};
use super::validate;

/// 64-bit FNV-1a hash of `bytes` as 16 lowercase hex digits (the scenario hash).
pub fn fnv1a64(bytes: &[u8]) -> String {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for &byte in bytes {
        hash ^= u64::from(byte);
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{hash:016x}")
}

impl Scenario {
    /// Reads and validates a scenario file of the quadrotor with a load; errors are
    /// prefixed with `path` as given. ([`AnyScenario::load`] reads any vehicle's.)
    pub fn load(path: impl AsRef<Path>) -> Result<Scenario, ScenarioError> {
        let origin = path.as_ref().display().to_string();
        AnyScenario::load(path).and_then(|scenario| scenario.into_load(&origin))
    }

    /// Parses and validates scenario text of the quadrotor with a load; `origin` names it in
    /// error messages.
    #[allow(clippy::should_implement_trait)]
    pub fn from_str(text: &str, origin: &str) -> Result<Scenario, ScenarioError> {
        AnyScenario::from_str(text, origin).and_then(|scenario| scenario.into_load(origin))
    }
}

impl AnyScenario {
    /// Reads and validates a scenario file of any vehicle; errors are prefixed with `path`
    /// as given.
    pub fn load(path: impl AsRef<Path>) -> Result<AnyScenario, ScenarioError> {
        let path = path.as_ref();
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
            origin: origin.clone(),
            source,
        })?;
        Self::from_str(&text, &origin)
    }

    /// The scenario of the quadrotor with a load, or an error naming `vehicle.kind`.
    fn into_load(self, origin: &str) -> Result<Scenario, ScenarioError> {
        match self {
            AnyScenario::Load(scenario) => Ok(scenario),
            AnyScenario::Quadrotor(_) => Err(ScenarioError::Invalid {
                origin: origin.to_string(),
                path: "vehicle.kind".into(),
                value: "\"quadrotor\"".into(),
                expected: "\"load\" here (this caller plans the quadrotor with a load only)".into(),
            }),
        }
    }

    /// Parses and validates scenario text of any vehicle; `origin` names it in error
    /// messages.
    #[allow(clippy::should_implement_trait)]
    pub fn from_str(text: &str, origin: &str) -> Result<AnyScenario, ScenarioError> {
        let table: Table = text
            .parse()
            .map_err(|error| syntax_error(origin, text, &error))?;
        let root = Value::Table(table);
        // The shape is read from the text rather than from `root`: deserializing a parsed
        // value turns TOML dates into strings, and the messages quote values as written.
        let deserializer =
            toml::Deserializer::parse(text).map_err(|error| syntax_error(origin, text, &error))?;
        let file: ScenarioFile = serde_path_to_error::deserialize(deserializer)
            .map_err(|error| shape_error(origin, &root, error))?;
        validate::scenario(&file, origin, fnv1a64(text.as_bytes()))
    }
}

fn syntax_error(origin: &str, text: &str, error: &toml::de::Error) -> ScenarioError {
    let (line, column) = line_column(text, error.span().map_or(0, |span| span.start));
    ScenarioError::Syntax {
        origin: origin.to_string(),
        line,
        column,
        message: error.message().trim().to_string(),
    }
}

/// An unknown key, or a table or array where the file has something else.
fn shape_error(
    origin: &str,
    root: &Value,
    error: serde_path_to_error::Error<toml::de::Error>,
) -> ScenarioError {
    let message = error.inner().message().to_string();
    let segments: Vec<&Segment> = error.path().iter().collect();
    if message.starts_with("unknown field") {
        // serde's message quotes the key and then the expected keys in backticks.
        let mut quoted = message.split('`').skip(1).step_by(2);
        let key = quoted.next().unwrap_or_default().to_string();
        let expected: Vec<&str> = quoted.collect();
        // The error's path may or may not end at the unknown key itself.
        let mut path = field_path(error.path());
        let ends_at_key =
            matches!(segments.last(), Some(Segment::Map { key: last }) if *last == key);
        if !ends_at_key {
            path = join(&path, &key);
        }
        return ScenarioError::Unknown {
            origin: origin.to_string(),
            path,
            expected: expected.join(", "),
        };
    }
    let path = field_path(error.path());
    let value = value_at(root, &segments).map_or_else(|| "?".to_string(), Value::to_string);
    let expected = match segments.as_slice() {
        [Segment::Map { key }] if key == "obstacles" => {
            "an array of tables ([[obstacles]] sections)"
        }
        [Segment::Map { key }, Segment::Seq { .. }] if key == "obstacles" => {
            "a table with name and vertices"
        }
        _ => "a table",
    };
    ScenarioError::Invalid {
        origin: origin.to_string(),
        path,
        value,
        expected: expected.to_string(),
    }
}

/// The path as the error messages write it: `bounds.world.y`, `obstacles[1].vertices`.
fn field_path(path: &FieldPath) -> String {
    let mut text = String::new();
    for segment in path.iter() {
        match segment {
            Segment::Seq { index } => {
                let _ = write!(text, "[{index}]");
            }
            Segment::Map { key } | Segment::Enum { variant: key } => text = join(&text, key),
            Segment::Unknown => text = join(&text, "?"),
        }
    }
    text
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

/// The raw value at `segments` below `root`, to quote it in a message.
fn value_at<'v>(root: &'v Value, segments: &[&Segment]) -> Option<&'v Value> {
    segments
        .iter()
        .try_fold(root, |value, segment| match (segment, value) {
            (Segment::Map { key }, Value::Table(table)) => table.get(key.as_str()),
            (Segment::Seq { index }, Value::Array(items)) => items.get(*index),
            _ => None,
        })
}

/// 1-based line and column of a byte offset.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}
