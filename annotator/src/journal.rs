//! The write-ahead journal of edits (`ROOT/annotator/journal.jsonl`): one JSON line per edit,
//! appended and synced *before* the edit is applied and the files are saved, truncated once
//! every file holding those edits has been saved. After a crash between the two, the next start
//! replays it.

use std::fs::{self, File, OpenOptions};
use std::io::Write as _;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::history::Edit;

/// A journal error; names the file.
#[derive(Debug, thiserror::Error)]
pub enum JournalError {
    /// Reading, appending or truncating failed.
    #[error("journal {path:?}: {source}")]
    Io {
        /// The journal file.
        path: PathBuf,
        /// The IO error.
        source: std::io::Error,
    },
}

/// One journal line.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JournalEntry {
    /// Seconds since the Unix epoch.
    pub t: u64,
    /// The edit.
    pub edit: Edit,
}

/// What replaying found.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Replay {
    /// Edits read, in order.
    pub edits: Vec<Edit>,
    /// Lines that could not be parsed (a torn last line after a kill), with their line numbers.
    pub skipped_lines: Vec<usize>,
}

/// The journal file.
#[derive(Debug)]
pub struct Journal {
    path: PathBuf,
    file: Option<File>,
    /// Number of entries appended since the last truncation.
    pub pending: usize,
}

impl Journal {
    /// A journal at `path` (the file is created on the first append).
    #[must_use]
    pub fn new(path: PathBuf) -> Self {
        Self {
            path,
            file: None,
            pending: 0,
        }
    }

    /// The journal file.
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn io(&self, source: std::io::Error) -> JournalError {
        JournalError::Io {
            path: self.path.clone(),
            source,
        }
    }

    /// Reads the edits of an existing journal; a missing file is an empty journal.
    ///
    /// # Errors
    /// When the file exists but cannot be read.
    pub fn replay(&self) -> Result<Replay, JournalError> {
        let text = match fs::read(&self.path) {
            Ok(bytes) => String::from_utf8_lossy(&bytes).into_owned(),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Replay::default()),
            Err(e) => return Err(self.io(e)),
        };
        let mut out = Replay::default();
        for (i, line) in text.lines().enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            match serde_json::from_str::<JournalEntry>(line) {
                Ok(entry) => out.edits.push(entry.edit),
                Err(_) => out.skipped_lines.push(i + 1),
            }
        }
        Ok(out)
    }

    /// Appends one edit and syncs it to disk.
    ///
    /// # Errors
    /// When the journal cannot be opened, written or synced.
    pub fn append(&mut self, edit: &Edit) -> Result<(), JournalError> {
        if self.file.is_none() {
            if let Some(dir) = self.path.parent() {
                fs::create_dir_all(dir).map_err(|e| self.io(e))?;
            }
            let file = OpenOptions::new()
                .create(true)
                .append(true)
                .open(&self.path)
                .map_err(|e| self.io(e))?;
            self.file = Some(file);
        }
        let t = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        let mut line = serde_json::to_vec(&JournalEntry {
            t,
            edit: edit.clone(),
        })
        .unwrap_or_default();
        line.push(b'\n');
        let result = match self.file.as_mut() {
            Some(f) => f.write_all(&line).and_then(|()| f.sync_data()),
            None => Ok(()),
        };
        result.map_err(|e| self.io(e))?;
        self.pending += 1;
        Ok(())
    }

    /// Empties the journal (every edit in it is in the saved files).
    ///
    /// # Errors
    /// When the file cannot be truncated.
    pub fn truncate(&mut self) -> Result<(), JournalError> {
        self.file = None;
        match fs::remove_file(&self.path) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(self.io(e)),
        }
        self.pending = 0;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn append_replay_truncate_and_torn_line() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("annotator").join("journal.jsonl");
        let mut j = Journal::new(path.clone());
        assert_eq!(j.replay().unwrap(), Replay::default());
        let a = Edit::Review {
            scan: "s".into(),
            pair: [1, 2],
            considered: true,
        };
        let b = Edit::Mapping {
            replica_class: "cup".into(),
            before: None,
            after: Some("cup".into()),
        };
        j.append(&a).unwrap();
        j.append(&b).unwrap();
        // A kill in the middle of a write leaves a torn last line.
        let mut f = OpenOptions::new().append(true).open(&path).unwrap();
        f.write_all(b"{\"t\":1,\"edit\":{\"kind\":\"rev").unwrap();
        let r = j.replay().unwrap();
        assert_eq!(r.edits, vec![a, b]);
        assert_eq!(r.skipped_lines, vec![3]);
        j.truncate().unwrap();
        assert!(!path.exists());
        assert!(j.replay().unwrap().edits.is_empty());
    }
}
