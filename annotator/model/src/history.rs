//! Edits as data (what the journal stores and undo/redo replays) and the undo/redo stacks.
//!
//! Every edit has *set* semantics (a triplet becomes present or absent, a mapping entry or a
//! keyframe list takes a value), so applying a sequence of edits to any state reached by a
//! prefix of that sequence ends in the same state: this is what makes journal replay safe.

use serde::{Deserialize, Serialize};

use schema::{Keyframe, Relationship};

/// One user-level change, applied and undone as a whole (a relationship with its inverse, a
/// deletion with its partner, an edit replacing one triplet by another).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Edit {
    /// Triplets of one scan added and removed.
    Relationships {
        /// Scene name.
        scan: String,
        /// Triplets that become present.
        added: Vec<Relationship>,
        /// Triplets that become absent.
        removed: Vec<Relationship>,
    },
    /// One class mapping entry changed (`None` = not in the map).
    Mapping {
        /// Replica class.
        replica_class: String,
        /// Value before.
        before: Option<String>,
        /// Value after.
        after: Option<String>,
    },
    /// The keyframe list of one scene replaced.
    Keyframes {
        /// Scene name.
        scan: String,
        /// Keyframes before.
        before: Vec<Keyframe>,
        /// Keyframes after.
        after: Vec<Keyframe>,
    },
    /// A pair marked (or unmarked) "considered: no relationship", or an object marked done
    /// (`pair[0] == pair[1]`).
    Review {
        /// Scene name.
        scan: String,
        /// The pair, smaller id first.
        pair: [u32; 2],
        /// Mark after the edit.
        considered: bool,
    },
    /// A suggestion rejected (or un-rejected).
    RejectSuggestion {
        /// Scene name.
        scan: String,
        /// `subject predicate object`.
        text: String,
        /// Rejected after the edit.
        rejected: bool,
    },
}

impl Edit {
    /// The edit that undoes this one.
    #[must_use]
    pub fn inverse(&self) -> Self {
        match self {
            Self::Relationships {
                scan,
                added,
                removed,
            } => Self::Relationships {
                scan: scan.clone(),
                added: removed.clone(),
                removed: added.clone(),
            },
            Self::Mapping {
                replica_class,
                before,
                after,
            } => Self::Mapping {
                replica_class: replica_class.clone(),
                before: after.clone(),
                after: before.clone(),
            },
            Self::Keyframes {
                scan,
                before,
                after,
            } => Self::Keyframes {
                scan: scan.clone(),
                before: after.clone(),
                after: before.clone(),
            },
            Self::Review {
                scan,
                pair,
                considered,
            } => Self::Review {
                scan: scan.clone(),
                pair: *pair,
                considered: !considered,
            },
            Self::RejectSuggestion {
                scan,
                text,
                rejected,
            } => Self::RejectSuggestion {
                scan: scan.clone(),
                text: text.clone(),
                rejected: !rejected,
            },
        }
    }

    /// A one-line description for the status bar and the history list.
    #[must_use]
    pub fn describe(&self) -> String {
        let list = |ts: &[Relationship]| {
            ts.iter()
                .map(Relationship::text)
                .collect::<Vec<_>>()
                .join(", ")
        };
        match self {
            Self::Relationships { added, removed, .. } => {
                match (added.is_empty(), removed.is_empty()) {
                    (false, true) => format!("added {}", list(added)),
                    (true, false) => format!("deleted {}", list(removed)),
                    _ => format!("replaced {} by {}", list(removed), list(added)),
                }
            }
            Self::Mapping {
                replica_class,
                after,
                ..
            } => {
                format!(
                    "mapped {replica_class} to {}",
                    after.as_deref().unwrap_or("(nothing)")
                )
            }
            Self::Keyframes { before, after, .. } => {
                format!("keyframes {} -> {}", before.len(), after.len())
            }
            Self::Review {
                pair, considered, ..
            } => {
                let what = if pair[0] == pair[1] {
                    format!("object {}", pair[0])
                } else {
                    format!("pair {}-{}", pair[0], pair[1])
                };
                if *considered {
                    format!("marked {what} as considered")
                } else {
                    format!("unmarked {what}")
                }
            }
            Self::RejectSuggestion { text, rejected, .. } => {
                if *rejected {
                    format!("rejected suggestion {text}")
                } else {
                    format!("restored suggestion {text}")
                }
            }
        }
    }
}

/// Undo and redo stacks of edits.
#[derive(Clone, Debug, Default)]
pub struct History {
    undo: Vec<Edit>,
    redo: Vec<Edit>,
}

impl History {
    /// Records a new edit (clears the redo stack).
    pub fn record(&mut self, edit: Edit) {
        self.undo.push(edit);
        self.redo.clear();
    }
    /// The edit to apply to undo the last one; moves it to the redo stack.
    pub fn undo(&mut self) -> Option<Edit> {
        let edit = self.undo.pop()?;
        let inverse = edit.inverse();
        self.redo.push(edit);
        Some(inverse)
    }
    /// The edit to apply to redo the last undone one; moves it back to the undo stack.
    pub fn redo(&mut self) -> Option<Edit> {
        let edit = self.redo.pop()?;
        self.undo.push(edit.clone());
        Some(edit)
    }
    /// Number of edits that can be undone.
    #[must_use]
    pub fn num_undo(&self) -> usize {
        self.undo.len()
    }
    /// Number of edits that can be redone.
    #[must_use]
    pub fn num_redo(&self) -> usize {
        self.redo.len()
    }
    /// The last edit that can be undone.
    #[must_use]
    pub fn last(&self) -> Option<&Edit> {
        self.undo.last()
    }
    /// Forgets everything (after a reload from disk).
    pub fn clear(&mut self) {
        self.undo.clear();
        self.redo.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn undo_redo_stacks() {
        let mut h = History::default();
        let a = Edit::Review {
            scan: "s".into(),
            pair: [1, 2],
            considered: true,
        };
        h.record(a.clone());
        assert_eq!(h.undo(), Some(a.inverse()));
        assert_eq!(h.undo(), None);
        assert_eq!(h.redo(), Some(a.clone()));
        assert_eq!(h.redo(), None);
        h.undo();
        h.record(a.inverse());
        assert_eq!(h.num_redo(), 0);
        assert_eq!(h.num_undo(), 1);
    }

    #[test]
    fn inverse_swaps_added_and_removed() {
        let t = crate::rules::tests::rel(1, 2, 28, "near");
        let e = Edit::Relationships {
            scan: "s".into(),
            added: vec![t.clone()],
            removed: vec![],
        };
        assert_eq!(
            e.inverse(),
            Edit::Relationships {
                scan: "s".into(),
                added: vec![],
                removed: vec![t]
            }
        );
        assert_eq!(e.inverse().inverse(), e);
    }
}
