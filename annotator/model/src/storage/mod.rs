//! Saving the three published files the annotator writes, without knowing the rest of the
//! state: [`Documents`] holds them (written with `schema`'s writers, through `schema::io`'s
//! atomic, durable write), [`Storage`] tracks each file with the bytes last read or written, so
//! that a change by another program is detected instead of overwritten (`conflicts.rs`: reload,
//! merge, overwrite; [`merge`]: the three-way merges). The state's methods that save after an
//! edit, truncate the journal and report in the status bar are `crate::state`'s (`saving.rs`).

mod conflicts;
pub mod merge;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use schema::{ClassMapping, RelationshipsFile, SchemaError, Trajectories};

/// The three published files the annotator writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum FileKind {
    /// `relationships.json`.
    Relationships,
    /// `replica_to_visual_genome.json`.
    Mapping,
    /// `trajectories.json`.
    Trajectories,
}

impl FileKind {
    /// All of them.
    pub const ALL: [Self; 3] = [Self::Relationships, Self::Mapping, Self::Trajectories];
    /// The file name.
    #[must_use]
    pub fn file_name(self) -> &'static str {
        match self {
            Self::Relationships => RelationshipsFile::FILE_NAME,
            Self::Mapping => ClassMapping::FILE_NAME,
            Self::Trajectories => Trajectories::FILE_NAME,
        }
    }
}

/// Save state of one file.
#[derive(Clone, Debug, PartialEq)]
pub enum SaveStatus {
    /// On disk as shown.
    Saved,
    /// Changes not on disk yet (in the journal).
    Unsaved,
    /// The last write failed; changes are in the journal.
    Failed(String),
    /// The file changed on disk since it was read: waiting for reload or merge.
    Conflict,
}

/// One file the annotator writes: what it last read or wrote there, to detect other writers.
#[derive(Clone, Debug)]
pub struct TrackedFile {
    /// The file.
    pub path: PathBuf,
    /// The bytes last read from or written to the file (`None`: the file did not exist).
    pub known: Option<Vec<u8>>,
    /// Save state.
    pub status: SaveStatus,
}

/// A file changed on disk by someone else.
#[derive(Clone, Debug)]
pub struct Conflict {
    /// Which file.
    pub kind: FileKind,
    /// What is on disk now.
    pub disk: Option<Vec<u8>>,
}

/// How to resolve a [`Conflict`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Resolution {
    /// Take the disk version, drop our changes to that file.
    Reload,
    /// Three-way merge: the disk version plus our changes since we last read it.
    Merge,
    /// Write ours over it.
    Overwrite,
}

/// The published files the annotator edits, as `schema` reads them.
#[derive(Clone, Debug)]
pub struct Documents {
    /// `relationships.json`.
    pub relationships: RelationshipsFile,
    /// `replica_to_visual_genome.json`.
    pub mapping: ClassMapping,
    /// `trajectories.json`.
    pub trajectories: Trajectories,
}

impl Documents {
    /// The text schema's writer gives the file (the published layout, Python's `indent=4`).
    #[must_use]
    pub fn text(&self, kind: FileKind) -> String {
        match kind {
            FileKind::Relationships => self.relationships.to_json_string(),
            FileKind::Mapping => self.mapping.to_json_string(),
            FileKind::Trajectories => self.trajectories.to_json_string(),
        }
    }
}

/// The tracked files and the pending conflict.
#[derive(Clone, Debug)]
pub struct Storage {
    /// Tracking per written file.
    pub files: BTreeMap<FileKind, TrackedFile>,
    /// A pending changed-on-disk conflict.
    pub conflict: Option<Conflict>,
}

impl Storage {
    /// Tracks the files as just read, all saved.
    #[must_use]
    pub fn new(files: impl IntoIterator<Item = (FileKind, PathBuf, Option<Vec<u8>>)>) -> Self {
        let files = files
            .into_iter()
            .map(|(kind, path, known)| {
                let status = SaveStatus::Saved;
                (
                    kind,
                    TrackedFile {
                        path,
                        known,
                        status,
                    },
                )
            })
            .collect();
        Self {
            files,
            conflict: None,
        }
    }

    /// The bytes a document is written as: [`Documents::text`], keeping the final newline of
    /// the file as it was read (the published mapping has one, the other files do not).
    #[must_use]
    pub fn bytes(&self, kind: FileKind, docs: &Documents) -> Vec<u8> {
        let text = docs.text(kind);
        let mut bytes = text.strip_suffix('\n').unwrap_or(&text).as_bytes().to_vec();
        let newline = self
            .files
            .get(&kind)
            .and_then(|f| f.known.as_ref())
            .is_some_and(|k| k.ends_with(b"\n"));
        if newline {
            bytes.push(b'\n');
        }
        bytes
    }

    /// Marks a saved file as having changes not on disk yet.
    pub fn mark_unsaved(&mut self, kind: FileKind) {
        if let Some(f) = self.files.get_mut(&kind)
            && f.status == SaveStatus::Saved
        {
            f.status = SaveStatus::Unsaved;
        }
    }

    /// Sets a file's save state.
    pub fn set_status(&mut self, kind: FileKind, status: SaveStatus) {
        if let Some(f) = self.files.get_mut(&kind) {
            f.status = status;
        }
    }

    /// The status of a file (`None`: not tracked).
    #[must_use]
    pub fn status(&self, kind: FileKind) -> Option<&SaveStatus> {
        self.files.get(&kind).map(|f| &f.status)
    }

    /// Saves one file: refuses (and records a conflict) when the file changed on disk since it
    /// was last read or written; otherwise writes it atomically and durably. Returns the
    /// message of a failed write (the file is then `Failed` and the changes stay journaled).
    pub fn save(&mut self, kind: FileKind, docs: &Documents) -> Option<String> {
        let bytes = self.bytes(kind, docs);
        let file = self.files.get(&kind)?;
        let path = file.path.clone();
        let disk = match disk_bytes(&path) {
            Ok(d) => d,
            Err(e) => {
                self.set_status(
                    kind,
                    SaveStatus::Failed(format!(
                        "cannot read {path:?} before writing: {}",
                        crate::error_chain(&e)
                    )),
                );
                return None;
            }
        };
        if disk != file.known {
            if disk.as_deref() == Some(bytes.as_slice()) {
                // Someone wrote exactly what we have.
                if let Some(f) = self.files.get_mut(&kind) {
                    f.known = disk;
                    f.status = SaveStatus::Saved;
                }
                return None;
            }
            self.set_status(kind, SaveStatus::Conflict);
            if self.conflict.is_none() {
                self.conflict = Some(Conflict { kind, disk });
            }
            return None;
        }
        if disk.as_deref() == Some(bytes.as_slice()) {
            self.set_status(kind, SaveStatus::Saved);
            return None;
        }
        match schema::io::write_atomic(&path, &bytes) {
            Ok(()) => {
                if let Some(f) = self.files.get_mut(&kind) {
                    f.known = Some(bytes);
                    f.status = SaveStatus::Saved;
                }
                None
            }
            Err(e) => {
                let text = crate::error_chain(&e);
                self.set_status(kind, SaveStatus::Failed(text.clone()));
                Some(text)
            }
        }
    }

    /// Whether every file is on disk as shown.
    #[must_use]
    pub fn all_saved(&self) -> bool {
        self.files.values().all(|f| f.status == SaveStatus::Saved)
    }

    /// A one-line summary of what is saved, for the status bar.
    #[must_use]
    pub fn summary(&self) -> String {
        let mut parts = Vec::new();
        for (kind, f) in &self.files {
            let s = match &f.status {
                SaveStatus::Saved => continue,
                SaveStatus::Unsaved => "unsaved (in journal)".to_owned(),
                SaveStatus::Failed(e) => format!("save failed (in journal): {e}"),
                SaveStatus::Conflict => "changed on disk: reload or merge".to_owned(),
            };
            parts.push(format!("{}: {s}", kind.file_name()));
        }
        if parts.is_empty() {
            "All changes saved".to_owned()
        } else {
            parts.join("; ")
        }
    }
}

/// Reads a file the annotator may create: the parsed document and its bytes, or the empty
/// document and `None` when the file does not exist.
///
/// # Errors
/// When it exists but cannot be read or parsed.
pub fn read_optional<T: Default>(
    path: &Path,
    parse: impl FnOnce(&str, &Path) -> schema::Result<T>,
) -> Result<(T, Option<Vec<u8>>), SchemaError> {
    if !path.exists() {
        return Ok((T::default(), None));
    }
    let text = schema::io::read_text(path)?;
    let value = parse(&text, path)?;
    Ok((value, Some(text.into_bytes())))
}

/// The bytes on disk, `None` when the file does not exist.
fn disk_bytes(path: &Path) -> Result<Option<Vec<u8>>, std::io::Error> {
    match std::fs::read(path) {
        Ok(b) => Ok(Some(b)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(e),
    }
}
