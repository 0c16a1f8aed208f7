//! A JSON printer byte-compatible with Python's `json.dump` (the published files were written by
//! Python): `ensure_ascii` strings, floats as `repr`, keys in map order, and the two layouts of
//! [`JsonStyle`]. It is a `serde_json` formatter, so any `Serialize` value streams through it
//! without an intermediate `Value`.

use std::io::{self, Write};
use std::path::Path;

use serde::Serialize;
use serde_json::ser::Formatter;

use super::FloatFormatter;
use crate::error::{Result, SchemaError};

/// How a JSON document is laid out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JsonStyle {
    /// `json.dump(obj, f)`: one line, `", "` and `": "` separators.
    Compact,
    /// `json.dump(obj, f, indent=n)`: `n` spaces per level, `","` at line ends and `": "`.
    Indent(usize),
}

/// A `serde_json` formatter that writes what Python's `json.dump(obj, f, indent=...)` writes with
/// its other arguments at their defaults: every character outside printable ASCII escaped as
/// `\uXXXX` (surrogate pairs above U+FFFF), floats as Python's `repr`, empty containers as `[]`
/// and `{}`.
#[derive(Debug)]
pub struct PythonFormatter {
    style: JsonStyle,
    level: usize,
    has_value: bool,
    floats: FloatFormatter,
    scratch: String,
}

impl PythonFormatter {
    /// A formatter for `style`.
    #[must_use]
    pub fn new(style: JsonStyle) -> Self {
        Self {
            style,
            level: 0,
            has_value: false,
            floats: FloatFormatter::new(),
            scratch: String::new(),
        }
    }

    fn separator<W: ?Sized + Write>(&self, writer: &mut W, first: bool) -> io::Result<()> {
        match self.style {
            JsonStyle::Compact if first => Ok(()),
            JsonStyle::Compact => writer.write_all(b", "),
            JsonStyle::Indent(width) => {
                if !first {
                    writer.write_all(b",")?;
                }
                newline_indent(writer, width * self.level)
            }
        }
    }

    fn close<W: ?Sized + Write>(&mut self, writer: &mut W, bracket: &[u8]) -> io::Result<()> {
        self.level -= 1;
        if let JsonStyle::Indent(width) = self.style
            && self.has_value
        {
            newline_indent(writer, width * self.level)?;
        }
        writer.write_all(bracket)
    }
}

fn newline_indent<W: ?Sized + Write>(writer: &mut W, spaces: usize) -> io::Result<()> {
    writer.write_all(b"\n")?;
    for _ in 0..spaces {
        writer.write_all(b" ")?;
    }
    Ok(())
}

impl Formatter for PythonFormatter {
    fn write_f32<W: ?Sized + Write>(&mut self, writer: &mut W, value: f32) -> io::Result<()> {
        // Python holds doubles only: a float32 prints as its widened value.
        self.write_f64(writer, f64::from(value))
    }

    fn write_f64<W: ?Sized + Write>(&mut self, writer: &mut W, value: f64) -> io::Result<()> {
        self.scratch.clear();
        self.floats.push_python_repr(&mut self.scratch, value);
        writer.write_all(self.scratch.as_bytes())
    }

    fn begin_array<W: ?Sized + Write>(&mut self, writer: &mut W) -> io::Result<()> {
        self.level += 1;
        self.has_value = false;
        writer.write_all(b"[")
    }

    fn end_array<W: ?Sized + Write>(&mut self, writer: &mut W) -> io::Result<()> {
        self.close(writer, b"]")
    }

    fn begin_array_value<W: ?Sized + Write>(
        &mut self,
        writer: &mut W,
        first: bool,
    ) -> io::Result<()> {
        self.separator(writer, first)
    }

    fn end_array_value<W: ?Sized + Write>(&mut self, _writer: &mut W) -> io::Result<()> {
        self.has_value = true;
        Ok(())
    }

    fn begin_object<W: ?Sized + Write>(&mut self, writer: &mut W) -> io::Result<()> {
        self.level += 1;
        self.has_value = false;
        writer.write_all(b"{")
    }

    fn end_object<W: ?Sized + Write>(&mut self, writer: &mut W) -> io::Result<()> {
        self.close(writer, b"}")
    }

    fn begin_object_key<W: ?Sized + Write>(
        &mut self,
        writer: &mut W,
        first: bool,
    ) -> io::Result<()> {
        self.separator(writer, first)
    }

    fn begin_object_value<W: ?Sized + Write>(&mut self, writer: &mut W) -> io::Result<()> {
        writer.write_all(b": ")
    }

    fn end_object_value<W: ?Sized + Write>(&mut self, _writer: &mut W) -> io::Result<()> {
        self.has_value = true;
        Ok(())
    }

    fn write_string_fragment<W: ?Sized + Write>(
        &mut self,
        writer: &mut W,
        fragment: &str,
    ) -> io::Result<()> {
        // serde_json has already escaped `"`, `\` and the control characters below U+0020 as
        // Python does; what remains for `ensure_ascii` is DEL and everything outside ASCII.
        if fragment.bytes().all(|byte| byte < 0x7f) {
            return writer.write_all(fragment.as_bytes());
        }
        let mut units = [0_u16; 2];
        for character in fragment.chars() {
            if u32::from(character) < 0x7f {
                let mut buffer = [0_u8; 4];
                writer.write_all(character.encode_utf8(&mut buffer).as_bytes())?;
            } else {
                for unit in character.encode_utf16(&mut units) {
                    write!(writer, "\\u{unit:04x}")?;
                }
            }
        }
        Ok(())
    }
}

/// Streams `value` into `writer` exactly as Python's `json.dump(value, f, indent=...)` does with
/// its defaults. Adds no trailing newline.
///
/// # Errors
/// Any write error of `writer`, or a value serde_json cannot represent (a map with non-string
/// keys).
pub fn to_python_json_writer<W: Write, T: Serialize + ?Sized>(
    writer: W,
    value: &T,
    style: JsonStyle,
) -> serde_json::Result<()> {
    let mut serializer =
        serde_json::Serializer::with_formatter(writer, PythonFormatter::new(style));
    value.serialize(&mut serializer)
}

/// [`to_python_json_writer`] into a string.
#[must_use]
pub fn to_python_json<T: Serialize + ?Sized>(value: &T, style: JsonStyle) -> String {
    let mut out = Vec::new();
    // Writing into memory cannot fail, and the output is ASCII.
    let _ = to_python_json_writer(&mut out, value, style);
    String::from_utf8_lossy(&out).into_owned()
}

/// Writes `value` to `path` with [`to_python_json_writer`], atomically and durably
/// ([`super::write_durable_with`]), optionally ending with `\n`.
///
/// # Errors
/// [`SchemaError::Write`].
pub fn write_python_json<T: Serialize + ?Sized>(
    path: &Path,
    value: &T,
    style: JsonStyle,
    trailing_newline: bool,
) -> Result<()> {
    write_python_json_with(path, value, style, trailing_newline, true)
}

/// As [`write_python_json`] but streamed without syncing to disk ([`super::write_atomic_with`]),
/// for large outputs that can be made again (the 2D scene graphs).
///
/// # Errors
/// [`SchemaError::Write`].
pub fn write_python_json_fast<T: Serialize + ?Sized>(
    path: &Path,
    value: &T,
    style: JsonStyle,
) -> Result<()> {
    write_python_json_with(path, value, style, false, false)
}

fn write_python_json_with<T: Serialize + ?Sized>(
    path: &Path,
    value: &T,
    style: JsonStyle,
    trailing_newline: bool,
    durable: bool,
) -> Result<()> {
    let write = |out: &mut dyn Write| {
        to_python_json_writer(&mut *out, value, style).map_err(io::Error::other)?;
        if trailing_newline {
            out.write_all(b"\n")?;
        }
        Ok(())
    };
    let written = if durable {
        super::write_durable_with(path, write)
    } else {
        super::write_atomic_with(path, write)
    };
    written.map_err(|source| SchemaError::Write {
        path: path.to_path_buf(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use serde_json::Value;

    use super::*;

    #[test]
    fn python_json_layouts() {
        let value: Value = serde_json::from_str(
            r#"{"a": [1, 2.5, "é\n"], "b": {}, "c": [], "d": {"x": null}, "e": [[], [{}]]}"#,
        )
        .unwrap();
        // Expected strings written by python3: json.dumps(value) and json.dumps(value, indent=4).
        assert_eq!(
            to_python_json(&value, JsonStyle::Compact),
            r#"{"a": [1, 2.5, "\u00e9\n"], "b": {}, "c": [], "d": {"x": null}, "e": [[], [{}]]}"#
        );
        assert_eq!(
            to_python_json(&value, JsonStyle::Indent(4)),
            "{\n    \"a\": [\n        1,\n        2.5,\n        \"\\u00e9\\n\"\n    ],\n    \"b\": {},\n    \"c\": [],\n    \"d\": {\n        \"x\": null\n    },\n    \"e\": [\n        [],\n        [\n            {}\n        ]\n    ]\n}"
        );
        // Expected: python3 json.dumps("\U0001F600\x7f\x01\b").
        let emoji = Value::String("\u{1F600}\u{7f}\u{1}\u{8}".to_owned());
        assert_eq!(
            to_python_json(&emoji, JsonStyle::Compact),
            r#""\ud83d\ude00\u007f\u0001\b""#
        );
    }

    #[test]
    fn structs_stream_like_values() {
        #[derive(Serialize)]
        struct Entry<'a> {
            id: u64,
            name: &'a str,
            score: f64,
            widened: f32,
        }
        let entry = Entry {
            id: 3,
            name: "é",
            score: 1e-5,
            widened: 0.1,
        };
        // Expected: python3 json.dumps({"id": 3, "name": "é", "score": 1e-05,
        // "widened": float(numpy.float32(0.1))}).
        assert_eq!(
            to_python_json(&entry, JsonStyle::Compact),
            r#"{"id": 3, "name": "\u00e9", "score": 1e-05, "widened": 0.10000000149011612}"#
        );
    }
}
