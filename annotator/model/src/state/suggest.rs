//! The suggestion queue of the open scene: the geometric proposals of [`crate::suggestions`]
//! not yet present, considered or rejected; accepting goes through the labeller's rules.

use std::path::Path;

use super::{AnnotatorState, OpenError};
use crate::history::Edit;
use crate::rules::RuleError;
use crate::suggestions::{self, Suggestion, SuggestionEvaluation};

impl AnnotatorState {
    /// Accepts suggestion `index`: it goes through the same rules as a typed relationship.
    ///
    /// # Errors
    /// The rule that refused it.
    pub fn accept_suggestion(&mut self, index: usize) -> Result<(), RuleError> {
        let Some(s) = self.suggestions.get(index).cloned() else {
            return Err(RuleError::Incomplete("no such suggestion".into()));
        };
        self.add_relationship(i64::from(s.subject), s.predicate, i64::from(s.object))
            .map(|_| ())
    }

    /// Rejects suggestion `index` (remembered in the sidecar, so it is not proposed again).
    pub fn reject_suggestion(&mut self, index: usize) {
        let Some(s) = self.suggestions.get(index).cloned() else {
            return;
        };
        let Some(scan) = self.scene_name().map(str::to_owned) else {
            return;
        };
        self.apply(Edit::RejectSuggestion {
            scan,
            text: s.text(),
            rejected: true,
        });
    }

    /// All geometric suggestions of the open scene, before filtering existing and rejected ones.
    #[must_use]
    pub fn raw_suggestions(&self) -> Vec<Suggestion> {
        let Some(scene) = &self.scene else {
            return Vec::new();
        };
        let eligible = self.eligible_ids();
        let name = |id: u32| {
            self.vg_class(id)
                .map_or_else(|| self.replica_class(id).to_owned(), str::to_owned)
        };
        suggestions::suggest(
            &scene.boxes,
            &scene.surfaces,
            &eligible,
            &name,
            &self.thresholds,
        )
    }

    /// Recomputes the geometric suggestions (after a change of geometry, mapping or
    /// thresholds) and the queue.
    pub fn invalidate_suggestions(&mut self) {
        self.raw_suggestions_cache = None;
        self.refresh_suggestions();
    }

    /// Recomputes the suggestion queue: geometric proposals not yet present and not rejected.
    pub fn refresh_suggestions(&mut self) {
        let raw = if let Some(cached) = &self.raw_suggestions_cache {
            cached.clone()
        } else {
            let raw = self.raw_suggestions();
            self.raw_suggestions_cache = Some(raw.clone());
            self.nearby_pairs_cache = self.scene.as_ref().map_or_else(Vec::new, |scene| {
                suggestions::nearby_pairs(
                    &scene.boxes,
                    &self.eligible_ids(),
                    self.thresholds.near_m,
                )
            });
            raw
        };
        let existing = self.scene_relationships();
        let rejected = self
            .review()
            .map(|r| r.rejected_suggestions.clone())
            .unwrap_or_default();
        let list: Vec<Suggestion> = raw
            .into_iter()
            .filter(|s| {
                !existing.iter().any(|t| {
                    t.subject.0 == s.subject && t.object.0 == s.object && t.predicate == s.predicate
                }) && !self.is_considered(s.subject, s.object)
                    && rejected.binary_search(&s.text()).is_err()
            })
            .collect();
        self.suggestions = list;
    }

    /// How well the open scene's geometric suggestions recover its relationships
    /// ([`suggestions::evaluate()`] with the current inverse rules).
    #[must_use]
    pub fn suggestion_evaluation(&self) -> SuggestionEvaluation {
        suggestions::evaluate(
            self.scene_relationships(),
            &self.raw_suggestions(),
            &self.rules,
        )
    }
}

/// Compares the suggestions of a scene (with the default inverse rules, as accepting each
/// would add them) against the scene's relationships in `relationships.json`. Boxes come from
/// `info_semantic.json` and, for objects without one, from the semantic mesh when present.
///
/// # Errors
/// When the dataset or scene cannot be opened.
pub fn evaluate_suggestions(root: &Path, scene: &str) -> Result<SuggestionEvaluation, OpenError> {
    let mut state = AnnotatorState::open(root)?;
    state.open_scene(scene)?;
    let mesh_path = state.layout.mesh_semantic_ply(scene);
    if mesh_path.exists()
        && let Ok(mesh) = renderer::mesh::load_replica_ply(&mesh_path)
    {
        state.add_mesh_geometry(
            suggestions::mesh_instance_boxes(&mesh),
            suggestions::mesh_surfaces(&mesh),
        );
    }
    Ok(state.suggestion_evaluation())
}
