//! The error type of every reader and writer in this crate.
//!
//! Every message names the place (a JSON path, a line and column, a line number or a byte offset),
//! what was expected and what was found, and ends with the file.

use std::path::{Path, PathBuf};

/// A file (or one line of a JSON Lines file) that is not valid JSON of its format, as serde
/// reports it: the `Json` variant of the errors of the formats serde reads whole (predictions,
/// node-link graphs, predicted 2D scene graphs).
#[derive(Debug, thiserror::Error)]
#[error("{path}: line {line}, column {column}: {message}")]
pub struct JsonError {
    /// The file.
    pub path: PathBuf,
    /// 1-based line.
    pub line: usize,
    /// 1-based column (within the line).
    pub column: usize,
    /// What serde expected.
    pub message: String,
}

impl JsonError {
    /// The error serde reports reading `path`, at serde's line and column, with serde's whole
    /// message.
    #[must_use]
    pub fn new(path: &Path, error: &serde_json::Error) -> Self {
        Self {
            path: path.to_path_buf(),
            line: error.line(),
            column: error.column(),
            message: error.to_string(),
        }
    }
}

/// An error reading, parsing, checking or writing a dataset file.
#[derive(Debug, thiserror::Error)]
pub enum SchemaError {
    /// The file could not be read.
    #[error("cannot read {path:?}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The IO error.
        source: std::io::Error,
    },
    /// The file could not be written.
    #[error("cannot write {path:?}")]
    Write {
        /// The file.
        path: PathBuf,
        /// The IO error.
        source: std::io::Error,
    },
    /// The file is not valid JSON.
    #[error("invalid JSON at line {line} column {column}: {message} in {path:?}")]
    JsonSyntax {
        /// Line (1-based) where parsing stopped.
        line: usize,
        /// Column (1-based) where parsing stopped.
        column: usize,
        /// What the parser expected or found.
        message: String,
        /// The file.
        path: PathBuf,
    },
    /// A JSON value has the wrong type or is missing.
    #[error("at {json_path}{}: expected {expected}, found {found} in {path:?}", format_location(*.line_column))]
    JsonShape {
        /// Where in the document, e.g. `$.scans[3].objects[7].id`.
        json_path: String,
        /// Line and column (1-based) of the value, or of its parent when it is missing; `None`
        /// when the error was raised on a parsed value without its text.
        line_column: Option<(usize, usize)>,
        /// What was expected there.
        expected: String,
        /// What was found there.
        found: String,
        /// The file.
        path: PathBuf,
    },
    /// A line of a text file does not parse.
    #[error("line {line}: expected {expected}, found {found:?} in {path:?}")]
    TextLine {
        /// Line number (1-based).
        line: usize,
        /// What the line should hold.
        expected: String,
        /// What the line (or the offending part of it) holds.
        found: String,
        /// The file.
        path: PathBuf,
    },
    /// A binary file does not have the expected content.
    #[error("at byte {offset}: expected {expected}, found {found} in {path:?}")]
    Binary {
        /// Byte offset in the file.
        offset: usize,
        /// What was expected there.
        expected: String,
        /// What was found there.
        found: String,
        /// The file.
        path: PathBuf,
    },
    /// An image file does not decode (or is larger than the size limit).
    #[error("{path:?}: expected {expected}")]
    Image {
        /// What the file should be, e.g. "a JPEG image".
        expected: String,
        /// The file.
        path: PathBuf,
        /// The decoder's error.
        source: image::ImageError,
    },
    /// The content parses but breaks a rule of the format (e.g. an unknown predicate).
    #[error("at {place}{}: {message} in {path:?}", format_location(*.line_column))]
    Invalid {
        /// Where (a JSON path, a line number, an element index).
        place: String,
        /// Line and column (1-based) in the file when `place` is a JSON path located in the
        /// text.
        line_column: Option<(usize, usize)>,
        /// What is wrong and what was expected.
        message: String,
        /// The file.
        path: PathBuf,
    },
}

fn format_location(location: Option<(usize, usize)>) -> String {
    location.map_or_else(String::new, |(line, column)| {
        format!(" (line {line} column {column})")
    })
}

/// Result type of this crate.
pub type Result<T, E = SchemaError> = std::result::Result<T, E>;

impl SchemaError {
    /// [`SchemaError::TextLine`]: line `line` (1-based) of `path` should hold `expected` and
    /// holds `found`.
    #[must_use]
    pub fn text_line(line: usize, expected: &str, found: &str, path: &Path) -> Self {
        Self::TextLine {
            line,
            expected: expected.to_owned(),
            found: found.to_owned(),
            path: path.to_path_buf(),
        }
    }

    /// [`SchemaError::Invalid`] at the end of a `key = value` file that lacks the key `key`.
    #[must_use]
    pub fn missing_key(key: &str, path: &Path) -> Self {
        Self::Invalid {
            place: "end of file".to_owned(),
            line_column: None,
            message: format!("missing key {key}"),
            path: path.to_path_buf(),
        }
    }
}

/// An error and its causes (`source()`, recursively) joined by `": "`, each printed once: the
/// one-line form the command line and the annotator show. Messages in this workspace never
/// embed their own source, so nothing repeats.
#[must_use]
pub fn display_chain(error: &(dyn std::error::Error + 'static)) -> String {
    let mut text = error.to_string();
    let mut cause = error.source();
    while let Some(next) = cause {
        text.push_str(": ");
        text.push_str(&next.to_string());
        cause = next.source();
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chain_prints_every_cause_once() {
        let error = SchemaError::Read {
            path: PathBuf::from("a.json"),
            source: std::io::Error::new(std::io::ErrorKind::NotFound, "gone"),
        };
        assert_eq!(error.to_string(), "cannot read \"a.json\"");
        assert_eq!(display_chain(&error), "cannot read \"a.json\": gone");
    }
}
