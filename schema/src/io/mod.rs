//! Reading and writing files: JSON parsing with located errors, a typed walker over parsed JSON
//! that names the JSON path of every mismatch ([`JsonNode`]), a JSON printer byte-compatible
//! with Python's `json.dump` (the published files were written by Python), Python's float
//! `repr`, C's `%.18g`, and atomic writes (temp file in the same folder, then rename).

mod floats;
mod json_node;
mod json_path;
mod python_json;
mod scans;

use std::path::Path;

use serde_json::Value;

use crate::error::{Result, SchemaError};

pub use floats::{FloatFormatter, c_format_g, python_float_repr};
pub use json_node::{JsonNode, decode_json_str, describe_json, float_value};
pub use json_path::{locate_error, locate_json_path};
pub use python_json::{
    JsonStyle, PythonFormatter, to_python_json, to_python_json_writer, write_python_json,
    write_python_json_fast,
};
pub(crate) use scans::impl_scan_items;
pub use scans::{ScanItems, ScansFile};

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn syntax_error_has_line_and_column() {
        let error = parse_json("{\n  \"a\": [1,\n", Path::new("x.json")).unwrap_err();
        let message = error.to_string();
        assert!(message.contains("line 3 column 0"), "{message}");
        assert!(message.contains("x.json"), "{message}");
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
