//! A `serde_json` formatter that writes what Python's `json.dump(obj, f)` writes with its default
//! arguments: `", "` between items, `": "` after keys, no newlines, and `ensure_ascii` (every
//! character outside printable ASCII escaped as `\uXXXX`, surrogate pairs above U+FFFF).
//!
//! Private until `schema::io` offers the same writer.

use std::io::{self, Write};

use serde_json::ser::Formatter;

/// Python's `json.dump` default layout (see the module documentation).
#[derive(Clone, Copy, Debug, Default)]
pub struct PythonCompactFormatter;

impl Formatter for PythonCompactFormatter {
    fn begin_array_value<W: ?Sized + Write>(
        &mut self,
        writer: &mut W,
        first: bool,
    ) -> io::Result<()> {
        if first {
            Ok(())
        } else {
            writer.write_all(b", ")
        }
    }

    fn begin_object_key<W: ?Sized + Write>(
        &mut self,
        writer: &mut W,
        first: bool,
    ) -> io::Result<()> {
        if first {
            Ok(())
        } else {
            writer.write_all(b", ")
        }
    }

    fn begin_object_value<W: ?Sized + Write>(&mut self, writer: &mut W) -> io::Result<()> {
        writer.write_all(b": ")
    }

    fn write_string_fragment<W: ?Sized + Write>(
        &mut self,
        writer: &mut W,
        fragment: &str,
    ) -> io::Result<()> {
        // serde_json has already escaped `"`, `\` and the control characters below U+0020; what
        // remains for `ensure_ascii` is DEL and everything outside ASCII.
        if fragment.bytes().all(|byte| byte < 0x7f) {
            return writer.write_all(fragment.as_bytes());
        }
        let mut units = [0_u16; 2];
        for character in fragment.chars() {
            if (character as u32) < 0x7f {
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

/// Serialises `value` into `writer` as Python's `json.dump(value, f)` would.
///
/// # Errors
/// Any write error of `writer`, or a value serde_json cannot represent.
pub fn to_writer<W: Write, T: serde::Serialize + ?Sized>(
    writer: W,
    value: &T,
) -> serde_json::Result<()> {
    let mut serializer = serde_json::Serializer::with_formatter(writer, PythonCompactFormatter);
    value.serialize(&mut serializer)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_python_json_dump_layout() {
        // Expected strings written by python3: json.dumps({"a": [1, 2, {}], "b": [], "c": "é\x7f😀\n"})
        let value = serde_json::json!({"a": [1, 2, {}], "b": [], "c": "é\u{7f}😀\n"});
        let mut out = Vec::new();
        to_writer(&mut out, &value).expect("in-memory write");
        assert_eq!(
            String::from_utf8(out).expect("ascii"),
            r#"{"a": [1, 2, {}], "b": [], "c": "\u00e9\u007f\ud83d\ude00\n"}"#
        );
    }
}
