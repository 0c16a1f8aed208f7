//! Saving after every change: the published files through [`crate::storage`], the review
//! sidecars, the journal truncated once everything is on disk, and conflicts resolved.

use schema::SchemaError;

use super::AnnotatorState;
use crate::files;
use crate::storage::{FileKind, Resolution, SaveStatus};

impl AnnotatorState {
    pub(crate) fn mark_unsaved(&mut self, kind: FileKind) {
        self.storage.mark_unsaved(kind);
    }

    /// The bytes `kind` would be written as now.
    #[cfg(test)]
    pub(crate) fn doc_bytes(&self, kind: FileKind) -> Vec<u8> {
        self.storage.bytes(kind, &self.docs)
    }

    /// Saves one file: refuses (and records a conflict) when the file changed on disk since it
    /// was last read or written; otherwise writes it atomically.
    pub fn save(&mut self, kind: FileKind) {
        if let Some(text) = self.storage.save(kind, &self.docs) {
            self.message = Some(Err(text));
        }
    }

    /// Retries every file that is not saved (and not in conflict).
    pub fn save_pending(&mut self) {
        for kind in FileKind::ALL {
            let status = self.storage.status(kind).cloned();
            if matches!(status, Some(SaveStatus::Unsaved | SaveStatus::Failed(_))) {
                self.save(kind);
            }
        }
        self.truncate_journal_if_clean();
    }

    pub(crate) fn save_review(&mut self, scan: &str) {
        let Some(review) = self.reviews.get(scan) else {
            return;
        };
        if let Err(e) = review.write(&files::review_path(self.root(), scan)) {
            self.message = Some(Err(crate::error_chain(&e)));
        }
    }

    pub(crate) fn save_all_review(&mut self) {
        let scans: Vec<String> = self.reviews.keys().cloned().collect();
        for s in scans {
            self.save_review(&s);
        }
    }

    /// Whether every file is on disk as shown.
    #[must_use]
    pub fn all_saved(&self) -> bool {
        self.storage.all_saved()
    }

    pub(crate) fn truncate_journal_if_clean(&mut self) {
        if self.all_saved()
            && self.journal.pending > 0
            && let Err(e) = self.journal.truncate()
        {
            self.message = Some(Err(crate::error_chain(&e)));
        }
    }

    /// Compares the files on disk with what was last read or written; records a conflict for
    /// the first one that changed (called periodically and before saving).
    pub fn check_disk(&mut self) {
        self.storage.check_disk(&self.docs);
    }

    /// Resolves the pending conflict.
    ///
    /// # Errors
    /// When the disk version does not parse (it then stays in conflict).
    pub fn resolve(&mut self, resolution: Resolution) -> Result<(), SchemaError> {
        let Some(conflict) = self.storage.conflict.take() else {
            return Ok(());
        };
        let kind = conflict.kind;
        let Some(file) = self.storage.files.get(&kind) else {
            return Ok(());
        };
        let path = file.path.clone();
        let base_bytes = file.known.clone();
        let result = self.docs.take_from_disk(
            kind,
            &path,
            conflict.disk.as_deref(),
            base_bytes.as_deref(),
            resolution,
        );
        match result {
            Ok(()) => {
                if let Some(f) = self.storage.files.get_mut(&kind) {
                    f.known.clone_from(&conflict.disk);
                    f.status = SaveStatus::Unsaved;
                }
                if resolution == Resolution::Reload {
                    self.history.clear();
                    self.storage.set_status(kind, SaveStatus::Saved);
                } else {
                    self.save(kind);
                }
                self.truncate_journal_if_clean();
                self.invalidate_suggestions();
                let verb = match resolution {
                    Resolution::Reload => "reloaded",
                    Resolution::Merge => "merged with",
                    Resolution::Overwrite => "overwrote",
                };
                self.message = Some(Ok(format!("{verb} {} from disk", kind.file_name())));
                // Another file may be in conflict too.
                self.check_disk();
                Ok(())
            }
            Err(e) => {
                self.storage.conflict = Some(conflict);
                self.message = Some(Err(crate::error_chain(&e)));
                Err(e)
            }
        }
    }

    /// A one-line summary of what is saved, for the status bar.
    #[must_use]
    pub fn save_summary(&self) -> String {
        self.storage.summary()
    }
}
