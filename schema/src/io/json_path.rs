//! Locating a JSON path (`$.scans[3].objects`) in the text it was parsed from, so that shape
//! errors found on a parsed value name the line and column.

use crate::error::SchemaError;

/// One step of a JSON path as [`JsonNode`](super::JsonNode) writes them: `.key`, `["key"]` or `[index]`.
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
/// when the path is not of the form [`JsonNode`](super::JsonNode) writes or the text is not valid JSON there.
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
