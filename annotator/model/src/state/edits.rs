//! Edits: applying one (journal first, then memory and the file), undo/redo, and the edits the
//! panels make (relationships under the published rules, the draft, picking, the mapping).

use schema::Relationship;

use super::{AnnotatorState, Draft};
use crate::history::Edit;
use crate::rules::{self, RuleError, SceneFacts};
use crate::storage::FileKind;

impl AnnotatorState {
    pub(crate) fn file_of(edit: &Edit) -> Option<FileKind> {
        match edit {
            Edit::Relationships { .. } => Some(FileKind::Relationships),
            Edit::Mapping { .. } => Some(FileKind::Mapping),
            Edit::Keyframes { .. } => Some(FileKind::Trajectories),
            Edit::Review { .. } | Edit::RejectSuggestion { .. } => None,
        }
    }

    /// Applies an edit to the in-memory documents; returns whether anything changed.
    pub(crate) fn apply_to_docs(&mut self, edit: &Edit) -> bool {
        match edit {
            Edit::Relationships {
                scan,
                added,
                removed,
            } => {
                let list = self.docs.relationships.scan_mut(scan);
                let before = list.len();
                list.retain(|t| !removed.iter().any(|r| r.same(t)));
                let mut changed = list.len() != before;
                for t in added {
                    if !list.iter().any(|x| x.same(t)) {
                        list.push(t.clone());
                        changed = true;
                    }
                }
                changed
            }
            Edit::Mapping {
                replica_class,
                after,
                ..
            } => {
                if self.docs.mapping.vg_value(replica_class) == after.as_deref() {
                    return false;
                }
                match after {
                    Some(vg_class) => self.docs.mapping.set_vg_class(replica_class, vg_class),
                    None => {
                        self.docs.mapping.remove_replica_class(replica_class);
                    }
                }
                true
            }
            Edit::Keyframes { scan, after, .. } => {
                if self.docs.trajectories.keyframes_of(scan) == after.as_slice() {
                    return false;
                }
                if after.is_empty() {
                    self.docs.trajectories.remove_scene(scan);
                } else {
                    self.docs.trajectories.set_scene(scan, after.clone());
                }
                true
            }
            Edit::Review {
                scan,
                pair,
                considered,
            } => {
                let review = self.reviews.entry(scan.clone()).or_default();
                if pair[0] == pair[1] {
                    set_member(&mut review.done_objects, pair[0], *considered)
                } else {
                    set_member(&mut review.considered_pairs, *pair, *considered)
                }
            }
            Edit::RejectSuggestion {
                scan,
                text,
                rejected,
            } => {
                let review = self.reviews.entry(scan.clone()).or_default();
                set_member(&mut review.rejected_suggestions, text.clone(), *rejected)
            }
        }
    }

    /// Applies a new user edit: journal first, then memory, history and the file.
    pub fn apply(&mut self, edit: Edit) {
        self.commit(edit.clone());
        self.history.record(edit);
    }

    pub(crate) fn commit(&mut self, edit: Edit) {
        if let Err(e) = self.journal.append(&edit) {
            self.message = Some(Err(format!(
                "journal write failed ({}); saving directly",
                crate::error_chain(&e)
            )));
        }
        self.apply_to_docs(&edit);
        let text = edit.describe();
        match Self::file_of(&edit) {
            Some(kind) => {
                self.mark_unsaved(kind);
                self.save(kind);
            }
            None => {
                if let Edit::Review { scan, .. } | Edit::RejectSuggestion { scan, .. } = &edit {
                    let scan = scan.clone();
                    self.save_review(&scan);
                }
            }
        }
        self.truncate_journal_if_clean();
        if !matches!(self.message, Some(Err(_))) || self.all_saved() {
            self.message = Some(Ok(text));
        }
        if matches!(edit, Edit::Mapping { .. }) {
            self.raw_suggestions_cache = None;
        }
        self.refresh_suggestions();
    }

    /// Undoes the last edit (with everything it derived). Returns false when there is none.
    pub fn undo(&mut self) -> bool {
        let Some(edit) = self.history.undo() else {
            self.message = Some(Err("nothing to undo".into()));
            return false;
        };
        let text = format!("undid: {}", edit.inverse().describe());
        self.commit(edit);
        self.message = Some(Ok(text));
        true
    }

    /// Redoes the last undone edit. Returns false when there is none.
    pub fn redo(&mut self) -> bool {
        let Some(edit) = self.history.redo() else {
            self.message = Some(Err("nothing to redo".into()));
            return false;
        };
        let text = format!("redid: {}", edit.describe());
        self.commit(edit);
        self.message = Some(Ok(text));
        true
    }

    pub(crate) fn facts(&self) -> Option<SceneFacts<'_>> {
        let scene = self.scene.as_ref()?;
        Some(SceneFacts {
            labels: &scene.labels,
            num_ids: scene.num_ids,
            mapping: &self.docs.mapping,
        })
    }

    /// Adds `subject predicate object` (with its inverse) to the open scene, under the published
    /// rules. On refusal, the status message says why.
    ///
    /// # Errors
    /// The rule that refused it.
    pub fn add_relationship(
        &mut self,
        subject: i64,
        predicate: &str,
        object: i64,
    ) -> Result<Vec<Relationship>, RuleError> {
        let Some(scan) = self.scene_name().map(str::to_owned) else {
            return Err(RuleError::Incomplete("no scene open".into()));
        };
        let result = match self.facts() {
            Some(f) => rules::new_relationship(
                &f,
                &self.rules,
                self.docs.relationships.relationships_of(&scan),
                subject,
                predicate,
                object,
            ),
            None => Err(RuleError::Incomplete("no scene open".into())),
        };
        match result {
            Ok(added) => {
                self.apply(Edit::Relationships {
                    scan,
                    added: added.clone(),
                    removed: Vec::new(),
                });
                Ok(added)
            }
            Err(e) => {
                self.message = Some(Err(format!("refused: {e}")));
                Err(e)
            }
        }
    }

    /// Parses and adds a `subject predicate object` line (`undo` and `redo` work too, as in the
    /// published labeller's terminal).
    ///
    /// # Errors
    /// The rule that refused it.
    pub fn run_command(&mut self, line: &str) -> Result<(), RuleError> {
        match line.trim() {
            "undo" => {
                self.undo();
                Ok(())
            }
            "redo" => {
                self.redo();
                Ok(())
            }
            text => {
                let parsed = rules::parse_triplet_text(text);
                let (s, p, o) = match parsed {
                    Ok(x) => x,
                    Err(e) => {
                        self.message = Some(Err(format!("refused: {e}")));
                        return Err(e);
                    }
                };
                self.add_relationship(s, &p, o).map(|_| ())
            }
        }
    }

    /// Deletes a triplet of the open scene (and its inverse partner).
    pub fn delete_relationship(&mut self, target: &Relationship) {
        let Some(scan) = self.scene_name().map(str::to_owned) else {
            return;
        };
        let existing = self.docs.relationships.relationships_of(&scan);
        if !existing.iter().any(|t| t.same(target)) {
            return;
        }
        let removed = rules::deletion(&self.rules, existing, target);
        self.apply(Edit::Relationships {
            scan,
            added: Vec::new(),
            removed,
        });
    }

    /// Replaces a triplet (and its inverse partner) by a new one (and its inverse), as one edit.
    ///
    /// # Errors
    /// The rule that refused the new triplet; nothing changes then.
    pub fn replace_relationship(
        &mut self,
        old: &Relationship,
        subject: i64,
        predicate: &str,
        object: i64,
    ) -> Result<(), RuleError> {
        let Some(scan) = self.scene_name().map(str::to_owned) else {
            return Err(RuleError::Incomplete("no scene open".into()));
        };
        let existing = self.docs.relationships.relationships_of(&scan);
        let removed = rules::deletion(&self.rules, existing, old);
        let remaining: Vec<Relationship> = existing
            .iter()
            .filter(|t| !removed.iter().any(|r| r.same(t)))
            .cloned()
            .collect();
        let result = match self.facts() {
            Some(f) => {
                rules::new_relationship(&f, &self.rules, &remaining, subject, predicate, object)
            }
            None => Err(RuleError::Incomplete("no scene open".into())),
        };
        match result {
            Ok(added) => {
                self.apply(Edit::Relationships {
                    scan,
                    added,
                    removed,
                });
                Ok(())
            }
            Err(e) => {
                self.message = Some(Err(format!("refused: {e}")));
                Err(e)
            }
        }
    }

    /// Applies the draft (add, or replace the triplet being edited); clears it on success.
    ///
    /// # Errors
    /// When a part is missing or a rule refuses it.
    pub fn apply_draft(&mut self) -> Result<(), RuleError> {
        let (Some(s), Some(p), Some(o)) = (
            self.draft.subject,
            self.draft.predicate.clone(),
            self.draft.object,
        ) else {
            let e =
                RuleError::Incomplete("choose a subject, a predicate and an object first".into());
            self.message = Some(Err(e.to_string()));
            return Err(e);
        };
        let result = match self.draft.editing.clone() {
            Some(old) => self.replace_relationship(&old, i64::from(s), &p, i64::from(o)),
            None => self
                .add_relationship(i64::from(s), &p, i64::from(o))
                .map(|_| ()),
        };
        if result.is_ok() {
            self.draft = Draft {
                predicate: self.draft.predicate.take(),
                ..Draft::default()
            };
        }
        result
    }

    /// A pick in the 3D view (or the list): the first pick sets the subject, the second the
    /// object; picking again starts a new pair. Background (0) clears the selection; an object
    /// without a Visual Genome class is only selected.
    pub fn pick(&mut self, id: u32) {
        if id == 0 {
            self.selected = None;
            return;
        }
        self.selected = Some(id);
        if self.vg_class(id).is_none() {
            // Selected (highlighted), but it cannot take part in a relationship.
            self.message = Some(Err(format!(
                "{id} ({}) has no Visual Genome class: map its class in Class mapping to use it",
                self.replica_class(id)
            )));
            return;
        }
        if self.draft.subject.is_none() || self.draft.object.is_some() {
            self.draft.subject = Some(id);
            self.draft.object = None;
        } else {
            self.draft.object = Some(id);
        }
    }

    /// Sets the Visual Genome class of a Replica class (`"unknown"` allowed; `None` removes it).
    pub fn set_mapping(&mut self, replica_class: &str, vg_class: Option<&str>) {
        let before = self.docs.mapping.vg_value(replica_class).map(str::to_owned);
        let after = vg_class.map(str::to_owned);
        if before == after {
            return;
        }
        if let Some(v) = &after
            && v != "unknown"
            && self.docs.mapping.class_index(v).is_none()
        {
            self.message = Some(Err(format!(
                "refused: {v:?} is not one of the 150 Visual Genome classes"
            )));
            return;
        }
        self.apply(Edit::Mapping {
            replica_class: replica_class.to_owned(),
            before,
            after,
        });
    }
}

/// Makes `value` present in (or absent from) the sorted `list`; returns whether it changed.
fn set_member<T: Ord>(list: &mut Vec<T>, value: T, present: bool) -> bool {
    match (list.binary_search(&value), present) {
        (Ok(_), true) | (Err(_), false) => false,
        (Err(i), true) => {
            list.insert(i, value);
            true
        }
        (Ok(i), false) => {
            list.remove(i);
            true
        }
    }
}
