//! A typed walker over parsed JSON that names the file and the JSON path of every mismatch.

use std::path::Path;

use serde_json::{Map, Value};

use super::json_path::locate_error;
use super::parse_json;
use crate::error::{Result, SchemaError};

/// Parses `text` and decodes it with `decode`; shape errors get the line and column of their
/// JSON path.
///
/// # Errors
/// Syntax errors, and whatever `decode` returns (located).
pub fn decode_json_str<T>(
    text: &str,
    path: &Path,
    decode: impl FnOnce(&Value, &Path) -> Result<T>,
) -> Result<T> {
    let value = parse_json(text, path)?;
    decode(&value, path).map_err(|error| locate_error(error, text))
}

/// Describes a JSON value for error messages: `number 7`, `string "x"`, `array of 3`, ...
#[must_use]
pub fn describe_json(value: &Value) -> String {
    match value {
        Value::Null => "null".to_owned(),
        Value::Bool(flag) => format!("boolean {flag}"),
        Value::Number(number) => format!("number {number}"),
        Value::String(text) => {
            let mut shown: String = text.chars().take(40).collect();
            if shown.len() < text.len() {
                shown.push_str("...");
            }
            format!("string {shown:?}")
        }
        Value::Array(items) => format!("an array of {} elements", items.len()),
        Value::Object(map) => format!("an object with {} keys", map.len()),
    }
}

/// A value inside a parsed JSON document, with the file and the JSON path that lead to it, so
/// every type mismatch becomes a [`SchemaError::JsonShape`] naming both.
#[derive(Clone, Debug)]
pub struct JsonNode<'a> {
    value: &'a Value,
    file: &'a Path,
    json_path: String,
}

impl<'a> JsonNode<'a> {
    /// The root (`$`) of a document read from `file`.
    #[must_use]
    pub fn root(value: &'a Value, file: &'a Path) -> Self {
        Self {
            value,
            file,
            json_path: "$".to_owned(),
        }
    }

    /// The JSON value.
    #[must_use]
    pub fn value(&self) -> &'a Value {
        self.value
    }

    /// The JSON path, e.g. `$.scans[2].objects`.
    #[must_use]
    pub fn json_path(&self) -> &str {
        &self.json_path
    }

    /// The file.
    #[must_use]
    pub fn file(&self) -> &'a Path {
        self.file
    }

    /// A shape error at this node.
    #[must_use]
    pub fn error(&self, expected: impl Into<String>) -> SchemaError {
        SchemaError::JsonShape {
            line_column: None,
            json_path: self.json_path.clone(),
            expected: expected.into(),
            found: describe_json(self.value),
            path: self.file.to_path_buf(),
        }
    }

    /// A rule error at this node ([`SchemaError::Invalid`]).
    #[must_use]
    pub fn invalid(&self, message: impl Into<String>) -> SchemaError {
        SchemaError::Invalid {
            line_column: None,
            place: self.json_path.clone(),
            message: message.into(),
            path: self.file.to_path_buf(),
        }
    }

    /// The value as an object.
    ///
    /// # Errors
    /// When it is not an object.
    pub fn object(&self) -> Result<&'a Map<String, Value>> {
        self.value
            .as_object()
            .ok_or_else(|| self.error("an object"))
    }

    /// The member `key` of this object.
    ///
    /// # Errors
    /// When this is not an object or has no member `key`.
    pub fn field(&self, key: &str) -> Result<JsonNode<'a>> {
        let map = self.object()?;
        let json_path = format!("{}.{key}", self.json_path);
        match map.get(key) {
            Some(value) => Ok(JsonNode {
                value,
                file: self.file,
                json_path,
            }),
            None => Err(SchemaError::JsonShape {
                line_column: None,
                json_path,
                expected: format!("a member {key:?}"),
                found: "nothing".to_owned(),
                path: self.file.to_path_buf(),
            }),
        }
    }

    /// The members of this object, in file order.
    ///
    /// # Errors
    /// When this is not an object.
    pub fn entries(&self) -> Result<Vec<(&'a str, JsonNode<'a>)>> {
        let map = self.object()?;
        Ok(map
            .iter()
            .map(|(key, value)| {
                (
                    key.as_str(),
                    JsonNode {
                        value,
                        file: self.file,
                        json_path: format!("{}[{key:?}]", self.json_path),
                    },
                )
            })
            .collect())
    }

    /// The elements of this array.
    ///
    /// # Errors
    /// When this is not an array.
    pub fn elements(&self) -> Result<Vec<JsonNode<'a>>> {
        let items = self
            .value
            .as_array()
            .ok_or_else(|| self.error("an array"))?;
        Ok(items
            .iter()
            .enumerate()
            .map(|(index, value)| JsonNode {
                value,
                file: self.file,
                json_path: format!("{}[{index}]", self.json_path),
            })
            .collect())
    }

    /// The elements of this array, which must have exactly `N` of them.
    ///
    /// # Errors
    /// When this is not an array of `N` elements.
    pub fn elements_exact<const N: usize>(&self) -> Result<[JsonNode<'a>; N]> {
        let elements = self.elements()?;
        <[JsonNode<'a>; N]>::try_from(elements)
            .map_err(|_| self.error(format!("an array of {N} elements")))
    }

    /// The value as a string.
    ///
    /// # Errors
    /// When it is not a string.
    pub fn str(&self) -> Result<&'a str> {
        self.value.as_str().ok_or_else(|| self.error("a string"))
    }

    /// The value as a number.
    ///
    /// # Errors
    /// When it is not a number.
    pub fn f64(&self) -> Result<f64> {
        self.value.as_f64().ok_or_else(|| self.error("a number"))
    }

    /// The value as an integer.
    ///
    /// # Errors
    /// When it is not an integer that fits an `i64`.
    pub fn i64(&self) -> Result<i64> {
        self.value.as_i64().ok_or_else(|| self.error("an integer"))
    }

    /// The value as a non-negative integer that fits a `u32`.
    ///
    /// # Errors
    /// When it is not one.
    pub fn u32(&self) -> Result<u32> {
        self.value
            .as_u64()
            .and_then(|v| u32::try_from(v).ok())
            .ok_or_else(|| self.error("a non-negative integer below 2^32"))
    }

    /// The value as an integer that fits an `i32`.
    ///
    /// # Errors
    /// When it is not one.
    pub fn i32(&self) -> Result<i32> {
        self.value
            .as_i64()
            .and_then(|v| i32::try_from(v).ok())
            .ok_or_else(|| self.error("an integer that fits 32 bits"))
    }

    /// The value as a non-negative integer index.
    ///
    /// # Errors
    /// When it is not one.
    pub fn usize(&self) -> Result<usize> {
        self.value
            .as_u64()
            .and_then(|v| usize::try_from(v).ok())
            .ok_or_else(|| self.error("a non-negative integer"))
    }

    /// The value as an array of exactly `N` numbers.
    ///
    /// # Errors
    /// When it is not one.
    pub fn f64_array<const N: usize>(&self) -> Result<[f64; N]> {
        let mut out = [0.0; N];
        for (slot, node) in out.iter_mut().zip(self.elements_exact::<N>()?) {
            *slot = node.f64()?;
        }
        Ok(out)
    }
}

/// A JSON number for a float, or `null` for NaN and infinities (which JSON cannot hold).
#[must_use]
pub fn float_value(value: f64) -> Value {
    serde_json::Number::from_f64(value).map_or(Value::Null, Value::Number)
}
