//! Reading and writing files: JSON parsing with located errors, a typed walker over parsed JSON
//! that names the JSON path of every mismatch, a JSON printer byte-compatible with Python's
//! `json.dump` (the published files were written by Python), Python's float `repr`, C's `%.18g`,
//! and atomic writes (temp file in the same folder, then rename).

use std::fmt::Write as _;
use std::path::Path;

use serde_json::{Map, Value};

use crate::error::{Result, SchemaError};

/// Reads a whole file as bytes.
///
/// # Errors
/// [`SchemaError::Read`] when the file cannot be read.
pub fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(|source| SchemaError::Read {
        path: path.to_path_buf(),
        source,
    })
}

/// Reads a whole file as UTF-8 text.
///
/// # Errors
/// [`SchemaError::Read`] when the file cannot be read or is not UTF-8.
pub fn read_text(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|source| SchemaError::Read {
        path: path.to_path_buf(),
        source,
    })
}

/// Parses JSON text; `path` is only used in error messages.
///
/// # Errors
/// [`SchemaError::JsonSyntax`] with the line and column where parsing stopped.
pub fn parse_json(text: &str, path: &Path) -> Result<Value> {
    serde_json::from_str(text).map_err(|error| {
        let full = error.to_string();
        // serde_json appends " at line L column C"; the line and column get their own fields.
        let message = match full.rfind(" at line ") {
            Some(at) => full[..at].to_owned(),
            None => full,
        };
        SchemaError::JsonSyntax {
            line: error.line(),
            column: error.column(),
            message,
            path: path.to_path_buf(),
        }
    })
}

/// Reads and parses a JSON file.
///
/// # Errors
/// [`SchemaError::Read`] or [`SchemaError::JsonSyntax`].
pub fn read_json(path: &Path) -> Result<Value> {
    parse_json(&read_text(path)?, path)
}

/// Removes the temporary files `.<name>.<random>.partial` that an interrupted
/// [`write_atomic_with`] / [`write_durable_with`] left in `dir`, when not modified for `min_age`
/// (a live writer keeps touching its file, so another process's write in progress is left
/// alone); returns how many were removed.
pub fn remove_stale_partials_in(dir: &Path, min_age: std::time::Duration) -> usize {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return 0;
    };
    let now = std::time::SystemTime::now();
    entries
        .flatten()
        .filter(|entry| {
            let file = entry.file_name();
            let file = file.to_string_lossy();
            let stale = entry
                .metadata()
                .and_then(|m| m.modified())
                .is_ok_and(|modified| now.duration_since(modified).is_ok_and(|age| age >= min_age));
            file.starts_with('.')
                && file.ends_with(".partial")
                && stale
                && std::fs::remove_file(entry.path()).is_ok()
        })
        .count()
}

/// Writes `bytes` to `path` atomically and durably ([`write_durable_with`]): a reader never sees
/// a half-written file, and once this returns the new content survives a crash. The folder must
/// exist.
///
/// # Errors
/// [`SchemaError::Write`].
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_durable_with(path, |out| out.write_all(bytes)).map_err(|source| SchemaError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// Streams a file to `path` atomically: `write` fills a buffered temp file
/// `.<name>.<random>.partial` in the same folder, which is then renamed over `path`. On any error
/// the temp file is removed and `path` is left as it was. The file gets the usual permissions of a
/// new file (`0o666` less the umask), not the temp file's `0o600`. Nothing is synced to disk: use
/// it for outputs that can be made again (rendered frames); see [`write_durable_with`] for
/// annotations.
///
/// # Errors
/// The first IO error of creating, writing or renaming.
pub fn write_atomic_with(
    path: &Path,
    write: impl FnOnce(&mut dyn std::io::Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    write_temp_then_rename(path, false, write)
}

/// [`write_atomic_with`], and durable: the temp file is synced before the rename and the folder
/// after it, so a crash or power loss leaves either the old or the new file, never a torn one.
///
/// # Errors
/// The first IO error of creating, writing, syncing or renaming.
pub fn write_durable_with(
    path: &Path,
    write: impl FnOnce(&mut dyn std::io::Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    write_temp_then_rename(path, true, write)
}

fn write_temp_then_rename(
    path: &Path,
    durable: bool,
    write: impl FnOnce(&mut dyn std::io::Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent,
        _ => Path::new("."),
    };
    let name = path
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let mut builder = tempfile::Builder::new();
    let prefix = format!(".{name}.");
    builder.prefix(&prefix).suffix(".partial");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    let temp = builder.tempfile_in(dir)?;
    let mut out = std::io::BufWriter::with_capacity(1 << 16, temp);
    write(&mut out)?;
    let temp = out
        .into_inner()
        .map_err(std::io::IntoInnerError::into_error)?;
    if durable {
        temp.as_file().sync_all()?;
    }
    temp.persist(path).map_err(|error| error.error)?;
    // Make the rename itself durable.
    #[cfg(unix)]
    if durable {
        std::fs::File::open(dir)?.sync_all()?;
    }
    Ok(())
}

/// How a JSON document is laid out by [`to_python_json`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JsonStyle {
    /// `json.dump(obj, f)`: one line, `", "` and `": "` separators.
    Compact,
    /// `json.dump(obj, f, indent=n)`: `n` spaces per level, `","` at line ends and `": "`.
    Indent(usize),
}

/// Prints `value` exactly as Python's `json.dumps(value, indent=...)` does with its defaults
/// (`ensure_ascii=True`, floats as `repr`, keys in map order). Adds no trailing newline.
#[must_use]
pub fn to_python_json(value: &Value, style: JsonStyle) -> String {
    let mut out = String::new();
    write_value(&mut out, value, style, 0, &mut FloatFormatter::new());
    out
}

/// Writes `value` to `path` with [`to_python_json`], atomically, optionally ending with `\n`.
///
/// # Errors
/// [`SchemaError::Write`].
pub fn write_python_json(
    path: &Path,
    value: &Value,
    style: JsonStyle,
    trailing_newline: bool,
) -> Result<()> {
    let mut text = to_python_json(value, style);
    if trailing_newline {
        text.push('\n');
    }
    write_atomic(path, text.as_bytes())
}

fn write_newline_indent(out: &mut String, width: usize, level: usize) {
    out.push('\n');
    for _ in 0..width * level {
        out.push(' ');
    }
}

fn write_value(
    out: &mut String,
    value: &Value,
    style: JsonStyle,
    level: usize,
    floats: &mut FloatFormatter,
) {
    match value {
        Value::Null => out.push_str("null"),
        Value::Bool(true) => out.push_str("true"),
        Value::Bool(false) => out.push_str("false"),
        Value::Number(number) => {
            if let Some(integer) = number.as_i64() {
                let _ = write!(out, "{integer}");
            } else if let Some(integer) = number.as_u64() {
                let _ = write!(out, "{integer}");
            } else if let Some(float) = number.as_f64() {
                floats.push_python_repr(out, float);
            }
        }
        Value::String(text) => write_python_string(out, text),
        Value::Array(items) => {
            if items.is_empty() {
                out.push_str("[]");
                return;
            }
            out.push('[');
            for (index, item) in items.iter().enumerate() {
                separator(out, style, level, index == 0);
                write_value(out, item, style, level + 1, floats);
            }
            close(out, style, level, ']');
        }
        Value::Object(map) => {
            if map.is_empty() {
                out.push_str("{}");
                return;
            }
            out.push('{');
            for (index, (key, item)) in map.iter().enumerate() {
                separator(out, style, level, index == 0);
                write_python_string(out, key);
                out.push_str(": ");
                write_value(out, item, style, level + 1, floats);
            }
            close(out, style, level, '}');
        }
    }
}

fn separator(out: &mut String, style: JsonStyle, level: usize, first: bool) {
    match style {
        JsonStyle::Compact => {
            if !first {
                out.push_str(", ");
            }
        }
        JsonStyle::Indent(width) => {
            if !first {
                out.push(',');
            }
            write_newline_indent(out, width, level + 1);
        }
    }
}

fn close(out: &mut String, style: JsonStyle, level: usize, bracket: char) {
    if let JsonStyle::Indent(width) = style {
        write_newline_indent(out, width, level);
    }
    out.push(bracket);
}

/// Writes a JSON string as Python's `json` module does with `ensure_ascii=True`.
fn write_python_string(out: &mut String, text: &str) {
    out.push('"');
    for ch in text.chars() {
        match ch {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            '\u{8}' => out.push_str("\\b"),
            '\u{c}' => out.push_str("\\f"),
            ' '..='~' => out.push(ch),
            _ => {
                let mut units = [0_u16; 2];
                for unit in ch.encode_utf16(&mut units) {
                    let _ = write!(out, "\\u{unit:04x}");
                }
            }
        }
    }
    out.push('"');
}

/// Splits `{:e}`-style text of a finite, non-zero `f64` into its sign, its digits (no point,
/// appended to `digits`) and the decimal exponent of the first digit.
fn split_exponential(text: &str, digits: &mut String) -> (bool, i32) {
    let (negative, text) = match text.strip_prefix('-') {
        Some(rest) => (true, rest),
        None => (false, text),
    };
    let (mantissa, exponent) = text.split_once('e').unwrap_or((text, "0"));
    digits.clear();
    digits.extend(mantissa.chars().filter(char::is_ascii_digit));
    (negative, exponent.parse().unwrap_or(0))
}

fn push_exponent(out: &mut String, exponent: i32) {
    let sign = if exponent < 0 { '-' } else { '+' };
    let _ = write!(out, "e{sign}{:02}", exponent.unsigned_abs());
}

/// Formats floats like Python and C into a caller's buffer, reusing its scratch space: no
/// allocation per number once warm (for writers of millions of numbers).
#[derive(Debug, Default)]
pub struct FloatFormatter {
    text: String,
    digits: String,
}

impl FloatFormatter {
    /// A formatter with empty scratch buffers.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends [`python_float_repr`] of `value` to `out`.
    pub fn push_python_repr(&mut self, out: &mut String, value: f64) {
        if value.is_nan() {
            out.push_str("NaN");
            return;
        }
        if value.is_infinite() {
            out.push_str(if value > 0.0 { "Infinity" } else { "-Infinity" });
            return;
        }
        if value == 0.0 {
            out.push_str(if value.is_sign_negative() {
                "-0.0"
            } else {
                "0.0"
            });
            return;
        }
        // `{:e}` gives the shortest round-tripping digit count, but when two strings of that
        // length round-trip it may pick either; Python picks the one nearest the exact value
        // (ties to even), which is the correctly rounded string of that length.
        self.text.clear();
        let _ = write!(self.text, "{value:e}");
        split_exponential(&self.text, &mut self.digits);
        let precision = self.digits.len().saturating_sub(1);
        self.text.clear();
        let _ = write!(self.text, "{value:.precision$e}");
        let (negative, exponent) = split_exponential(&self.text, &mut self.digits);
        if negative {
            out.push('-');
        }
        if (-4..16).contains(&exponent) {
            push_fixed(out, &self.digits, exponent, true);
        } else {
            push_scientific(out, &self.digits, exponent);
        }
    }

    /// Appends [`c_format_g`] of `value` to `out`.
    pub fn push_c_format_g(&mut self, out: &mut String, value: f64, significant: usize) {
        if value.is_nan() {
            out.push_str("nan");
            return;
        }
        if value.is_infinite() {
            out.push_str(if value > 0.0 { "inf" } else { "-inf" });
            return;
        }
        let significant = significant.max(1);
        if value == 0.0 {
            out.push_str(if value.is_sign_negative() { "-0" } else { "0" });
            return;
        }
        let (negative, exponent) = match exact_rounded_digits(value, significant, &mut self.digits)
        {
            Some(found) => found,
            None => {
                self.text.clear();
                let _ = write!(
                    self.text,
                    "{value:.precision$e}",
                    precision = significant - 1
                );
                split_exponential(&self.text, &mut self.digits)
            }
        };
        let trimmed = self.digits.trim_end_matches('0').len().max(1);
        self.digits.truncate(trimmed);
        if negative {
            out.push('-');
        }
        let limit = i32::try_from(significant).unwrap_or(i32::MAX);
        if exponent < -4 || exponent >= limit {
            push_scientific(out, &self.digits, exponent);
        } else {
            push_fixed(out, &self.digits, exponent, false);
        }
    }
}

/// The first `significant` digits of `value` correctly rounded (half to even, as glibc's
/// `printf`), computed exactly in 128-bit integers: `value = m * 2^e` is `m * 5^-e / 10^-e`.
/// Returns the sign and the decimal exponent of the first digit, with the digits in `digits`;
/// `None` when the exact value does not fit 128 bits (then the caller formats it with `std`).
/// This is the fast path for float32 values (at most 24 significant bits).
fn exact_rounded_digits(
    value: f64,
    significant: usize,
    digits: &mut String,
) -> Option<(bool, i32)> {
    const MANTISSA_BITS: u32 = 52;
    let bits = value.to_bits();
    let negative = bits >> 63 == 1;
    let biased = i32::try_from((bits >> MANTISSA_BITS) & 0x7ff).ok()?;
    let fraction = bits & ((1 << MANTISSA_BITS) - 1);
    let (mut mantissa, mut exponent) = if biased == 0 {
        (fraction, -1074)
    } else {
        (fraction | (1 << MANTISSA_BITS), biased - 1075)
    };
    if mantissa == 0 || significant == 0 {
        return None;
    }
    let zeros = mantissa.trailing_zeros();
    mantissa >>= zeros;
    exponent += i32::try_from(zeros).ok()?;
    // The exact value is `integer * 10^-scale`.
    let (integer, scale): (u128, i32) = if exponent >= 0 {
        let shift = u32::try_from(exponent).ok()?;
        if 64 - mantissa.leading_zeros() + shift > 127 {
            return None;
        }
        (u128::from(mantissa) << shift, 0)
    } else {
        let power = u32::try_from(-exponent).ok()?;
        let five = 5_u128.checked_pow(power)?;
        (u128::from(mantissa).checked_mul(five)?, -exponent)
    };
    digits.clear();
    let _ = write!(digits, "{integer}");
    let length = i32::try_from(digits.len()).ok()?;
    let mut first_exponent = length - 1 - scale;
    if digits.len() > significant {
        let bytes = digits.as_bytes();
        let first_dropped = bytes[significant];
        let rest_nonzero = bytes[significant + 1..].iter().any(|&b| b != b'0');
        let last_kept_odd = (bytes[significant - 1] - b'0') % 2 == 1;
        let round_up =
            first_dropped > b'5' || (first_dropped == b'5' && (rest_nonzero || last_kept_odd));
        digits.truncate(significant);
        if round_up {
            // Propagate the carry; all nines become 1 followed by zeros, one exponent up.
            let mut kept = std::mem::take(digits).into_bytes();
            let mut position = kept.len();
            loop {
                if position == 0 {
                    kept.insert(0, b'1');
                    kept.pop();
                    first_exponent += 1;
                    break;
                }
                position -= 1;
                if kept[position] == b'9' {
                    kept[position] = b'0';
                } else {
                    kept[position] += 1;
                    break;
                }
            }
            *digits = String::from_utf8(kept).ok()?;
        }
    } else {
        // Pad to `significant` digits like `{:.N$e}` does.
        while digits.len() < significant {
            digits.push('0');
        }
    }
    Some((negative, first_exponent))
}

/// Python's `repr(float)`: the shortest digits that round-trip, in fixed notation when the
/// decimal exponent is in `-4..16` (`0.0001`, `1000000000000000.0`), else scientific with at
/// least two exponent digits (`1e-05`, `1.5e+16`). `nan`, `inf` and `-inf` as Python's `json`
/// writes them (`NaN`, `Infinity`, `-Infinity`).
#[must_use]
pub fn python_float_repr(value: f64) -> String {
    let mut out = String::with_capacity(24);
    FloatFormatter::new().push_python_repr(&mut out, value);
    out
}

/// Fixed notation of `digits` x 10^(exponent - len + 1); with `force_point` an integer gets `.0`.
fn push_fixed(out: &mut String, digits: &str, exponent: i32, force_point: bool) {
    if exponent < 0 {
        out.push_str("0.");
        for _ in 0..(-exponent - 1) {
            out.push('0');
        }
        out.push_str(digits);
        return;
    }
    let integer_len = usize::try_from(exponent).unwrap_or(0) + 1;
    if digits.len() <= integer_len {
        out.push_str(digits);
        for _ in digits.len()..integer_len {
            out.push('0');
        }
        if force_point {
            out.push_str(".0");
        }
    } else {
        out.push_str(&digits[..integer_len]);
        out.push('.');
        out.push_str(&digits[integer_len..]);
    }
}

fn push_scientific(out: &mut String, digits: &str, exponent: i32) {
    out.push_str(&digits[..1]);
    if digits.len() > 1 {
        out.push('.');
        out.push_str(&digits[1..]);
    }
    push_exponent(out, exponent);
}

/// C's `printf("%.*g", significant, value)`: `significant` significant digits, trailing zeros
/// removed, scientific when the exponent is below -4 or at least `significant`. Numpy and
/// plyfile write ascii PLY floats with `%.18g`.
#[must_use]
pub fn c_format_g(value: f64, significant: usize) -> String {
    let mut out = String::with_capacity(significant + 8);
    FloatFormatter::new().push_c_format_g(&mut out, value, significant);
    out
}

/// One step of a JSON path as [`JsonNode`] writes them: `.key`, `["key"]` or `[index]`.
enum PathStep {
    Key(String),
    Index(usize),
}

/// Splits `$.scans[3]["a b"].id` into steps; `None` when it is not such a path.
fn parse_json_path(json_path: &str) -> Option<Vec<PathStep>> {
    let mut rest = json_path.strip_prefix('$')?;
    let mut steps = Vec::new();
    while !rest.is_empty() {
        if let Some(after) = rest.strip_prefix('.') {
            let end = after.find(['.', '[']).unwrap_or(after.len());
            steps.push(PathStep::Key(after[..end].to_owned()));
            rest = &after[end..];
        } else if let Some(after) = rest.strip_prefix("[\"") {
            // A Rust-debug-quoted key: find the closing quote that is not escaped.
            let mut key = String::new();
            let mut chars = after.char_indices();
            let mut end = None;
            while let Some((index, ch)) = chars.next() {
                match ch {
                    '\\' => match chars.next() {
                        Some((_, 'n')) => key.push('\n'),
                        Some((_, 't')) => key.push('\t'),
                        Some((_, 'r')) => key.push('\r'),
                        Some((_, other)) => key.push(other),
                        None => return None,
                    },
                    '"' => {
                        end = Some(index);
                        break;
                    }
                    _ => key.push(ch),
                }
            }
            let end = end?;
            rest = after[end + 1..].strip_prefix(']')?;
            steps.push(PathStep::Key(key));
        } else if let Some(after) = rest.strip_prefix('[') {
            let end = after.find(']')?;
            steps.push(PathStep::Index(after[..end].parse().ok()?));
            rest = &after[end + 1..];
        } else {
            return None;
        }
    }
    Some(steps)
}

/// A minimal scanner over JSON text, used only to locate values for error messages.
struct Scanner<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Scanner<'_> {
    fn skip_whitespace(&mut self) {
        while self.bytes.get(self.at).is_some_and(u8::is_ascii_whitespace) {
            self.at += 1;
        }
    }

    fn peek(&mut self) -> Option<u8> {
        self.skip_whitespace();
        self.bytes.get(self.at).copied()
    }

    fn eat(&mut self, byte: u8) -> Option<()> {
        (self.peek()? == byte).then(|| self.at += 1)
    }

    /// Reads a string at the cursor and returns its decoded text.
    fn string(&mut self) -> Option<String> {
        self.eat(b'"')?;
        let start = self.at;
        let mut escaped = false;
        loop {
            let byte = *self.bytes.get(self.at)?;
            self.at += 1;
            match (escaped, byte) {
                (true, _) => escaped = false,
                (false, b'\\') => escaped = true,
                (false, b'"') => break,
                _ => {}
            }
        }
        let raw = std::str::from_utf8(&self.bytes[start - 1..self.at]).ok()?;
        serde_json::from_str(raw).ok()
    }

    /// Skips the value at the cursor.
    fn skip_value(&mut self) -> Option<()> {
        match self.peek()? {
            b'"' => self.string().map(|_| ()),
            open @ (b'[' | b'{') => {
                let close = if open == b'[' { b']' } else { b'}' };
                self.at += 1;
                if self.eat(close).is_some() {
                    return Some(());
                }
                loop {
                    if open == b'{' {
                        self.string()?;
                        self.eat(b':')?;
                    }
                    self.skip_value()?;
                    match self.peek()? {
                        b',' => self.at += 1,
                        byte if byte == close => {
                            self.at += 1;
                            return Some(());
                        }
                        _ => return None,
                    }
                }
            }
            _ => {
                while self
                    .bytes
                    .get(self.at)
                    .is_some_and(|&b| !matches!(b, b',' | b']' | b'}') && !b.is_ascii_whitespace())
                {
                    self.at += 1;
                }
                Some(())
            }
        }
    }

    /// Moves to the value of `step` inside the container at the cursor.
    fn descend(&mut self, step: &PathStep) -> Option<()> {
        match step {
            PathStep::Key(key) => {
                self.eat(b'{')?;
                loop {
                    let member = self.string()?;
                    self.eat(b':')?;
                    if member == *key {
                        self.skip_whitespace();
                        return Some(());
                    }
                    self.skip_value()?;
                    self.eat(b',')?;
                }
            }
            PathStep::Index(index) => {
                self.eat(b'[')?;
                for _ in 0..*index {
                    self.skip_value()?;
                    self.eat(b',')?;
                }
                self.skip_whitespace();
                Some(())
            }
        }
    }
}

/// The line and column (1-based; columns count characters) of the value at `json_path` in
/// `text`, or of the deepest existing container on the way when the value is missing; `None`
/// when the path is not of the form [`JsonNode`] writes or the text is not valid JSON there.
#[must_use]
pub fn locate_json_path(text: &str, json_path: &str) -> Option<(usize, usize)> {
    let steps = parse_json_path(json_path)?;
    let mut scanner = Scanner {
        bytes: text.as_bytes(),
        at: 0,
    };
    scanner.skip_whitespace();
    let mut found = scanner.at;
    for step in &steps {
        let before = scanner.at;
        if scanner.descend(step).is_none() {
            found = before;
            break;
        }
        found = scanner.at;
    }
    let prefix = text.get(..found)?;
    let line = prefix.matches('\n').count() + 1;
    let line_start = prefix.rfind('\n').map_or(0, |index| index + 1);
    Some((line, prefix[line_start..].chars().count() + 1))
}

/// Adds the line and column of its JSON path to a [`SchemaError::JsonShape`] or a
/// [`SchemaError::Invalid`] raised while decoding `text`; other errors pass unchanged.
#[must_use]
pub fn locate_error(error: SchemaError, text: &str) -> SchemaError {
    match error {
        SchemaError::JsonShape {
            json_path,
            line_column: None,
            expected,
            found,
            path,
        } => SchemaError::JsonShape {
            line_column: locate_json_path(text, &json_path),
            json_path,
            expected,
            found,
            path,
        },
        SchemaError::Invalid {
            place,
            line_column: None,
            message,
            path,
        } if place.starts_with('$') => SchemaError::Invalid {
            line_column: locate_json_path(text, &place),
            place,
            message,
            path,
        },
        other => other,
    }
}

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn float_repr_matches_python() {
        // Expected strings are Python 3 `repr(float(x))`.
        let cases = [
            (0.1, "0.1"),
            (1.0, "1.0"),
            (-0.0, "-0.0"),
            (100.0, "100.0"),
            (1e15, "1000000000000000.0"),
            (1e16, "1e+16"),
            (1.5e16, "1.5e+16"),
            (0.0001, "0.0001"),
            (0.00001, "1e-05"),
            (1.9637338866118625e-08, "1.9637338866118625e-08"),
            (-0.5351434350013733, "-0.5351434350013733"),
            (123456.789, "123456.789"),
            // Two 16-digit strings round-trip; Python takes the nearer (tie: even) one.
            // 0.95877838134765625 = 125669 / 2^17 and 0.75028228759765625 = 98341 / 2^17 (exact).
            (125_669.0 / 131_072.0, "0.9587783813476562"),
            (98_341.0 / 131_072.0, "0.7502822875976562"),
            (1e-310, "1e-310"),
            (1.7976931348623157e308, "1.7976931348623157e+308"),
        ];
        for (value, expected) in cases {
            assert_eq!(python_float_repr(value), expected, "{value:e}");
        }
    }

    #[test]
    fn c_format_g_matches_printf() {
        // Expected strings are Python `'%.18g' % x` (C printf).
        let cases = [
            (f64::from(0.158_333_33_f32), "0.158333331346511841"),
            (0.0, "0"),
            (1.0, "1"),
            (1.5, "1.5"),
            (1e-5, "1.00000000000000008e-05"),
            (1e18, "1e+18"),
            (123_456_789_012_345_680.0, "123456789012345680"),
            (-2.5, "-2.5"),
        ];
        for (value, expected) in cases {
            assert_eq!(c_format_g(value, 18), expected, "{value:e}");
        }
    }

    #[test]
    fn fast_exact_digits_agree_with_std() {
        // Compare the 128-bit fast path with std's exact formatting (the reference) on float32
        // values over many magnitudes and on a few f64 ones, at several precisions.
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut digits = String::new();
        let mut num_fast = 0;
        for round in 0..20_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let single = f32::from_bits((state >> 32) as u32);
            let value = if round % 10 == 0 {
                f64::from_bits(state)
            } else {
                f64::from(single)
            };
            if !value.is_finite() || value == 0.0 {
                continue;
            }
            for significant in [1_usize, 6, 17, 18] {
                if let Some((negative, exponent)) =
                    exact_rounded_digits(value, significant, &mut digits)
                {
                    num_fast += 1;
                    let reference = format!("{value:.precision$e}", precision = significant - 1);
                    let mut expected = String::new();
                    let (expected_negative, expected_exponent) =
                        split_exponential(&reference, &mut expected);
                    assert_eq!(
                        (negative, exponent, digits.as_str()),
                        (expected_negative, expected_exponent, expected.as_str()),
                        "{value:e} at {significant} digits"
                    );
                }
            }
        }
        assert!(num_fast > 10_000, "{num_fast}");
        // Expected strings are Python `'%.2g' % 0.125` etc.: ties round to even.
        assert_eq!(c_format_g(0.125, 2), "0.12");
        assert_eq!(c_format_g(0.375, 2), "0.38");
        assert_eq!(c_format_g(9.5, 1), "1e+01");
        assert_eq!(c_format_g(99.96, 3), "100");
    }

    #[test]
    fn python_json_layouts() {
        let value: Value =
            serde_json::from_str(r#"{"a": [1, 2.5, "é\n"], "b": {}, "c": [], "d": {"x": null}}"#)
                .unwrap();
        assert_eq!(
            to_python_json(&value, JsonStyle::Compact),
            r#"{"a": [1, 2.5, "\u00e9\n"], "b": {}, "c": [], "d": {"x": null}}"#
        );
        assert_eq!(
            to_python_json(&value, JsonStyle::Indent(4)),
            "{\n    \"a\": [\n        1,\n        2.5,\n        \"\\u00e9\\n\"\n    ],\n    \"b\": {},\n    \"c\": [],\n    \"d\": {\n        \"x\": null\n    }\n}"
        );
        let emoji = Value::String("\u{1F600}\u{7f}".to_owned());
        assert_eq!(
            to_python_json(&emoji, JsonStyle::Compact),
            r#""\ud83d\ude00\u007f""#
        );
    }

    #[test]
    fn syntax_error_has_line_and_column() {
        let error = parse_json("{\n  \"a\": [1,\n", Path::new("x.json")).unwrap_err();
        let message = error.to_string();
        assert!(message.contains("line 3 column 0"), "{message}");
        assert!(message.contains("x.json"), "{message}");
    }

    #[test]
    fn json_paths_are_located() {
        let text = "{\n  \"scans\": [\n    {\"scan\": \"a\", \"objects\": [1, {\"id\": 7}]},\n    {\"x y\": [true]}\n  ]\n}";
        // Lines and columns counted by hand on the text above.
        assert_eq!(locate_json_path(text, "$"), Some((1, 1)));
        assert_eq!(locate_json_path(text, "$.scans"), Some((2, 12)));
        assert_eq!(
            locate_json_path(text, "$.scans[0].objects[1].id"),
            Some((3, 41))
        );
        assert_eq!(
            locate_json_path(text, "$.scans[1][\"x y\"][0]"),
            Some((4, 14))
        );
        // A missing member: the object that lacks it.
        assert_eq!(locate_json_path(text, "$.scans[1].nope"), Some((4, 5)));
    }

    #[test]
    fn atomic_write_replaces_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.txt");
        write_atomic(&path, b"one").unwrap();
        write_atomic(&path, b"two").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"two");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}

#[cfg(test)]
mod atomic_write_tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_and_leaves_no_temp_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.json");
        write_atomic(&path, b"first").unwrap();
        write_atomic(&path, b"second").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"second");
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(names.len(), 1, "only the target remains");
    }

    #[test]
    fn failed_stream_keeps_the_old_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("b.txt");
        write_atomic(&path, b"kept").unwrap();
        let result = write_atomic_with(&path, |out| {
            out.write_all(b"half")?;
            Err(std::io::Error::other("interrupted"))
        });
        assert!(result.is_err());
        assert_eq!(std::fs::read(&path).unwrap(), b"kept");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[cfg(unix)]
    #[test]
    fn written_files_are_readable_by_others() {
        use std::os::unix::fs::PermissionsExt as _;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("c.txt");
        write_atomic(&path, b"x").unwrap();
        let mode = std::fs::metadata(&path).unwrap().permissions().mode() & 0o777;
        // 0o666 less a umask that never removes the owner's read bit; group/other read are
        // kept under the usual umasks 022 and 002.
        assert_eq!(mode & 0o600, 0o600);
        assert_ne!(mode, 0o600, "not the temp file's private mode");
    }
}
