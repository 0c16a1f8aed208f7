//! The files only the annotator owns, under `ROOT/annotator/`: the per-scene review sidecars
//! (this module) and the write-ahead journals ([`crate::journal`]). The published files
//! (`relationships.json`, the mapping, `trajectories.json`, `objects.json`,
//! `info_semantic.json`) are read and written through `schema`; nothing here touches them.

use std::path::{Path, PathBuf};

use schema::SchemaError;
use serde::{Deserialize, Serialize};

/// An error reading or writing one of the annotator's own files.
#[derive(Debug, thiserror::Error)]
pub enum SidecarError {
    /// The folder could not be created or the file written.
    #[error("cannot write {path:?}")]
    Write {
        /// The file.
        path: PathBuf,
        /// The IO error.
        #[source]
        source: std::io::Error,
    },
    /// The file could not be read, or is not the JSON expected.
    #[error(transparent)]
    Schema(#[from] SchemaError),
    /// The file is JSON but not a review sidecar.
    #[error(
        "{path:?} is not a review sidecar (expected {{considered_pairs, done_objects, rejected_suggestions}})"
    )]
    Shape {
        /// The file.
        path: PathBuf,
        /// What serde found.
        #[source]
        source: serde_json::Error,
    },
}

/// `ROOT/annotator/`: the annotator's own folder (journals, review sidecars).
#[must_use]
pub fn annotator_dir(root: &Path) -> PathBuf {
    root.join("annotator")
}

/// `ROOT/annotator/review/<scene>.json`.
#[must_use]
pub fn review_path(root: &Path, scene: &str) -> PathBuf {
    annotator_dir(root)
        .join("review")
        .join(format!("{scene}.json"))
}

/// The annotator's per-scene review sidecar (`ROOT/annotator/review/<scene>.json`): pairs marked
/// "considered: no relationship", objects marked done, and rejected suggestions.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ReviewDoc {
    /// Unordered pairs `[a, b]` with `a < b`, sorted.
    #[serde(default)]
    pub considered_pairs: Vec<[u32; 2]>,
    /// Objects marked as looked at, sorted.
    #[serde(default)]
    pub done_objects: Vec<u32>,
    /// Rejected suggestions `subject predicate object`, sorted.
    #[serde(default)]
    pub rejected_suggestions: Vec<String>,
}

impl ReviewDoc {
    /// Reads a sidecar.
    ///
    /// # Errors
    /// When it cannot be read or is not a sidecar.
    pub fn read(path: &Path) -> Result<Self, SidecarError> {
        let value = schema::io::read_json(path)?;
        serde_json::from_value(value).map_err(|source| SidecarError::Shape {
            path: path.to_owned(),
            source,
        })
    }

    /// The sidecar's text: indent 4, Python's float and escape rules (`schema::io`'s printer).
    #[must_use]
    pub fn to_json_string(&self) -> String {
        let value = serde_json::json!({
            "considered_pairs": self.considered_pairs,
            "done_objects": self.done_objects,
            "rejected_suggestions": self.rejected_suggestions,
        });
        schema::io::to_python_json(&value, schema::io::JsonStyle::Indent(4))
    }

    /// Writes the sidecar atomically and durably (`schema::io::write_atomic`), creating its
    /// folder.
    ///
    /// # Errors
    /// When the folder cannot be made or the file written.
    pub fn write(&self, path: &Path) -> Result<(), SidecarError> {
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(|source| SidecarError::Write {
                path: path.to_owned(),
                source,
            })?;
        }
        schema::io::write_atomic(path, self.to_json_string().as_bytes())?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sidecar_round_trip_and_layout() {
        let dir = tempfile::tempdir().unwrap();
        let path = review_path(dir.path(), "room_0");
        let doc = ReviewDoc {
            considered_pairs: vec![[1, 3]],
            done_objects: vec![],
            rejected_suggestions: vec!["1 near 3".into()],
        };
        doc.write(&path).unwrap();
        assert_eq!(ReviewDoc::read(&path).unwrap(), doc);
        // Python: json.dumps({...}, indent=4) gives this text.
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(
            text,
            "{\n    \"considered_pairs\": [\n        [\n            1,\n            3\n        ]\n    ],\n    \"done_objects\": [],\n    \"rejected_suggestions\": [\n        \"1 near 3\"\n    ]\n}"
        );
        assert_eq!(
            std::fs::read_dir(path.parent().unwrap()).unwrap().count(),
            1
        );
        std::fs::write(&path, "[1]").unwrap();
        let message = ReviewDoc::read(&path).unwrap_err().to_string();
        assert!(message.contains("room_0.json"), "{message}");
    }
}
