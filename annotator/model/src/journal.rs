//! The write-ahead journal of edits: one JSON line per edit, appended and synced *before* the
//! edit is applied and the files are saved, removed once every file holding those edits has
//! been saved. After a crash between the two, the next start replays it.
//!
//! Every running instance has its own journal, `ROOT/annotator/journal-<pid>-<unix_millis>-<n>.jsonl`,
//! held with an exclusive advisory lock while it exists, so that an instance whose edits are
//! all saved never removes the unsaved edits of another one. At start, an instance takes over
//! the journals whose lock it can take (their writer is dead), including the legacy
//! `journal.jsonl`, and leaves the locked ones alone ([`Journal::adopt_dead`]).

use std::fs::{self, File, OpenOptions};
use std::io::{Read as _, Write as _};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use serde::{Deserialize, Serialize};

use crate::history::Edit;

/// A journal error; names the file.
#[derive(Debug, thiserror::Error)]
pub enum JournalError {
    /// Reading, appending or truncating failed.
    #[error("journal {path:?}")]
    Io {
        /// The journal file.
        path: PathBuf,
        /// The IO error.
        #[source]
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

/// What [`Journal::adopt_dead`] took over.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Adopted {
    /// The edits of every journal taken over, journal after journal.
    pub replay: Replay,
    /// Journals with at least one line (kept, locked, until their edits are saved).
    pub num_journals: usize,
    /// Empty journals removed at once.
    pub num_empty: usize,
    /// Journals that could not be read or removed, with the reason.
    pub errors: Vec<String>,
}

/// The journal file of one instance.
#[derive(Debug)]
pub struct Journal {
    path: PathBuf,
    /// Open and locked while the file exists.
    file: Option<File>,
    /// Journals of dead instances taken over at start: locked, removed with ours.
    adopted: Vec<(PathBuf, File)>,
    /// Number of entries appended (or taken over) since the last truncation.
    pub pending: usize,
}

/// The journals of earlier versions, shared by every instance.
pub const LEGACY_NAME: &str = "journal.jsonl";

/// Whether `name` is a journal file name (`journal.jsonl` or `journal-*.jsonl`).
#[must_use]
pub fn is_journal_name(name: &str) -> bool {
    name == LEGACY_NAME || (name.starts_with("journal-") && name.ends_with(".jsonl"))
}

/// Order of replay: the legacy journal first, then by start time (`journal-<pid>-<ms>-<n>`).
fn replay_key(name: &str) -> (u64, u64, u64, String) {
    let nums: Vec<u64> = name
        .trim_start_matches("journal-")
        .trim_end_matches(".jsonl")
        .split('-')
        .map(|x| x.parse().unwrap_or(0))
        .collect();
    let at = |i: usize| nums.get(i).copied().unwrap_or(0);
    if name == LEGACY_NAME {
        (0, 0, 0, String::new())
    } else {
        (at(1), at(0), at(2), name.to_owned())
    }
}

/// Whether the open `file` is still the file at `path` (not removed or replaced since).
fn is_same_file(file: &File, path: &Path) -> bool {
    let (Ok(a), Ok(b)) = (file.metadata(), fs::metadata(path)) else {
        return false;
    };
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt as _;
        a.dev() == b.dev() && a.ino() == b.ino()
    }
    #[cfg(not(unix))]
    {
        a.len() == b.len()
    }
}

fn parse(bytes: &[u8]) -> Replay {
    let text = String::from_utf8_lossy(bytes);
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
    out
}

impl Journal {
    /// A journal at `path` (the file is created, and locked, on the first append).
    #[must_use]
    pub fn new(path: PathBuf) -> Self {
        Self {
            path,
            file: None,
            adopted: Vec::new(),
            pending: 0,
        }
    }

    /// A journal of its own for this instance in `dir`:
    /// `journal-<pid>-<unix_millis>-<n>.jsonl` (`n` tells apart instances of one process).
    #[must_use]
    pub fn for_instance(dir: &Path) -> Self {
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let millis = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_millis());
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let name = format!("journal-{}-{millis}-{n}.jsonl", std::process::id());
        Self::new(dir.join(name))
    }

    /// Takes over the journals in this journal's folder whose writer is dead (their lock can be
    /// taken), the legacy `journal.jsonl` included: reads their edits and keeps them locked
    /// until [`Self::truncate`] removes them with ours. Empty ones are removed at once.
    /// Journals locked by a live instance are not touched.
    pub fn adopt_dead(&mut self) -> Adopted {
        let mut out = Adopted::default();
        let Some(dir) = self.path.parent() else {
            return out;
        };
        let Ok(entries) = fs::read_dir(dir) else {
            return out;
        };
        let mut names: Vec<String> = entries
            .filter_map(Result::ok)
            .filter_map(|e| e.file_name().into_string().ok())
            .filter(|n| {
                let base = n.strip_suffix(".new").unwrap_or(n);
                is_journal_name(base)
                    && Some(base) != self.path.file_name().and_then(|x| x.to_str())
            })
            .collect();
        names.sort_by_key(|n| replay_key(n));
        for name in names {
            let path = dir.join(&name);
            let Ok(mut file) = File::open(&path) else {
                continue;
            };
            if file.try_lock().is_err() {
                // Locked by a live instance (or locks are unsupported here): not ours.
                continue;
            }
            if !is_same_file(&file, &path) {
                // Removed (or replaced) by its owner or another instance since we opened it.
                continue;
            }
            let mut bytes = Vec::new();
            if let Err(e) = file.read_to_end(&mut bytes) {
                out.errors.push(format!("journal {path:?}: {e}"));
                continue;
            }
            let replay = parse(&bytes);
            if replay.edits.is_empty() && replay.skipped_lines.is_empty() {
                // An empty journal (a kill between creating it and writing the first line), or
                // the temporary file of one (a kill before its rename; nothing is written to it
                // before).
                match fs::remove_file(&path) {
                    Ok(()) => out.num_empty += 1,
                    Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                    Err(e) => out.errors.push(format!("journal {path:?}: {e}")),
                }
                continue;
            }
            out.num_journals += 1;
            self.pending += replay.edits.len() + replay.skipped_lines.len();
            out.replay.edits.extend(replay.edits);
            out.replay.skipped_lines.extend(replay.skipped_lines);
            self.adopted.push((path, file));
        }
        out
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
        match fs::read(&self.path) {
            Ok(bytes) => Ok(parse(&bytes)),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Replay::default()),
            Err(e) => Err(self.io(e)),
        }
    }

    /// Creates the file already locked: a temporary file is created and locked, then renamed
    /// to the journal's name, so that no other instance ever sees it unlocked.
    fn create_locked(&self) -> Result<File, std::io::Error> {
        let dir = self.path.parent().unwrap_or_else(|| Path::new("."));
        fs::create_dir_all(dir)?;
        let mut tmp = self.path.clone().into_os_string();
        tmp.push(".new");
        let tmp = PathBuf::from(tmp);
        // Another instance's start may remove the temporary file between its creation and its
        // lock (it is empty and unlocked then): the rename then fails, and we try again.
        let mut attempts = 0;
        let file = loop {
            let file = OpenOptions::new()
                .create(true)
                .truncate(true)
                .write(true)
                .open(&tmp)?;
            // The name is ours alone: a lock held elsewhere is a starting instance that is
            // looking at it, for a moment.
            match file.try_lock() {
                Ok(()) => {}
                Err(fs::TryLockError::WouldBlock) if attempts < 3 => {
                    attempts += 1;
                    std::thread::sleep(std::time::Duration::from_millis(20));
                    continue;
                }
                Err(fs::TryLockError::WouldBlock) => {
                    return Err(std::io::Error::other("locked by another instance"));
                }
                Err(fs::TryLockError::Error(e)) => return Err(e),
            }
            match fs::rename(&tmp, &self.path) {
                Ok(()) => break file,
                Err(e) if e.kind() == std::io::ErrorKind::NotFound && attempts < 3 => {
                    attempts += 1;
                }
                Err(e) => return Err(e),
            }
        };
        // The new name is durable before any edit relies on it.
        if let Ok(d) = File::open(dir) {
            let _ = d.sync_all();
        }
        Ok(file)
    }

    /// Appends one edit and syncs it to disk.
    ///
    /// # Errors
    /// When the journal cannot be opened, written or synced.
    pub fn append(&mut self, edit: &Edit) -> Result<(), JournalError> {
        if self.file.is_none() {
            let file = self.create_locked().map_err(|e| self.io(e))?;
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

    /// Empties the journal (every edit in it is in the saved files): removes our file and the
    /// journals taken over at start, each while still holding its lock. Never touches a journal
    /// of another live instance.
    ///
    /// # Errors
    /// When a file cannot be removed (it is kept, with its lock, for the next try).
    pub fn truncate(&mut self) -> Result<(), JournalError> {
        match fs::remove_file(&self.path) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(self.io(e)),
        }
        self.file = None;
        while let Some((path, file)) = self.adopted.pop() {
            match fs::remove_file(&path) {
                Ok(()) => {}
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(source) => {
                    self.adopted.push((path.clone(), file));
                    return Err(JournalError::Io { path, source });
                }
            }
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
