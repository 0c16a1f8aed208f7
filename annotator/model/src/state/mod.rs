//! Everything the annotator knows and does, without egui: the dataset's files (read and written
//! through `schema`), the open scene, the edit rules, undo/redo and the journal. The methods are
//! split by responsibility: the open scene and its queries (`scene.rs`), edits and undo/redo
//! (`edits.rs`), the camera path (`keyframes.rs`), review marks and coverage (`review.rs`), the
//! suggestion queue (`suggest.rs`), saving after each change and resolving conflicts
//! (`saving.rs`, over [`crate::storage`], which knows nothing of this state). The UI only calls
//! these methods.

mod edits;
mod keyframes;
mod review;
mod saving;
mod scene;
mod suggest;
#[cfg(test)]
mod tests;

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use schema::info_semantic::WorldBox;
use schema::{
    ClassMapping, DatasetLayout, ObjectsFile, RelationshipsFile, SchemaError, Trajectories,
};

use crate::files::{self, ReviewDoc};
use crate::history::History;
use crate::journal::Journal;
use crate::rules::RuleSet;
use crate::storage::{self, Documents, FileKind, Storage};
use crate::suggestions::{self, Suggestion, Thresholds};

pub use review::Coverage;
pub use scene::scene_labels;
pub use suggest::evaluate_suggestions;

/// Why a dataset or scene could not be opened.
#[derive(Debug, thiserror::Error)]
pub enum OpenError {
    /// The dataset root has no `ReplicaSSG/` folder.
    #[error("{0:?} is not a ReplicaSSG dataset root (no ReplicaSSG/ folder in it)")]
    NotADataset(PathBuf),
    /// A file is missing or malformed.
    #[error(transparent)]
    File(#[from] SchemaError),
    /// The class mapping has no predicates.
    #[error(
        "{0:?} lists no predicate in VisualGenome_rel: expected the 50 Visual Genome predicates"
    )]
    NoPredicates(PathBuf),
    /// The scene is not in the dataset.
    #[error("scene {scene:?} is not in the dataset (scenes: {known})")]
    UnknownScene {
        /// The scene asked for.
        scene: String,
        /// The scenes there are.
        known: String,
    },
}

/// One object of the open scene, for the objects panel.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectRow {
    /// Instance id.
    pub id: u32,
    /// Replica class.
    pub replica_class: String,
    /// Visual Genome class (`None`: unknown).
    pub vg_class: Option<String>,
    /// Number of relationships it is part of.
    pub num_relationships: usize,
}

/// The open scene.
#[derive(Clone, Debug)]
pub struct SceneData {
    /// Scene name.
    pub name: String,
    /// Replica class per instance id.
    pub labels: BTreeMap<u32, String>,
    /// Number of instance ids (`0..num_ids`).
    pub num_ids: usize,
    /// Box per instance id (from `info_semantic.json`, or mesh extents).
    pub boxes: BTreeMap<u32, WorldBox>,
    /// Whether `boxes` came from the mesh.
    pub boxes_from_mesh: bool,
    /// Horizontal mesh surfaces per instance (empty without a mesh).
    pub surfaces: suggestions::MeshSurfaces,
    /// A problem reading `info_semantic.json` (the scene still opens).
    pub info_warning: Option<String>,
}

/// The relationship being composed in the editor.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Draft {
    /// Subject id.
    pub subject: Option<u32>,
    /// Predicate.
    pub predicate: Option<String>,
    /// Object id.
    pub object: Option<u32>,
    /// The triplet being edited (replaced when the draft is applied).
    pub editing: Option<schema::Relationship>,
}

/// The whole annotator state.
pub struct AnnotatorState {
    /// Where the dataset's files are.
    pub layout: DatasetLayout,
    /// Scenes of the dataset.
    pub scenes: Vec<String>,
    /// `objects.json` (when present).
    pub objects: Option<ObjectsFile>,
    /// The published files it edits: relationships, mapping, trajectories.
    pub docs: Documents,
    /// Their tracking on disk and the pending changed-on-disk conflict.
    pub storage: Storage,
    /// Review sidecars, per scene.
    pub reviews: BTreeMap<String, ReviewDoc>,
    /// The open scene.
    pub scene: Option<SceneData>,
    /// Inverse rules.
    pub rules: RuleSet,
    /// Undo/redo.
    pub history: History,
    /// Write-ahead journal.
    pub journal: Journal,
    /// The relationship being composed.
    pub draft: Draft,
    /// Selected object (highlighted in 3D).
    pub selected: Option<u32>,
    /// Suggestion thresholds.
    pub thresholds: Thresholds,
    /// Current suggestions (refreshed after every change).
    pub suggestions: Vec<Suggestion>,
    /// Last message for the status bar (`Err` = a refusal or failure).
    pub message: Option<Result<String, String>>,
    /// What was recovered from the journal at start.
    pub recovered: Option<String>,
    /// Geometric suggestions before filtering (they depend only on geometry, mapping and
    /// thresholds, not on the relationships): recomputed when one of those changes.
    pub(crate) raw_suggestions_cache: Option<Vec<Suggestion>>,
    /// Nearby eligible pairs, computed with the suggestions.
    pub(crate) nearby_pairs_cache: Vec<[u32; 2]>,
}

impl AnnotatorState {
    /// Opens a dataset root: reads the class mapping (required), `objects.json`,
    /// `relationships.json` and `trajectories.json` (created on first save when missing), then
    /// replays the journal left by a previous run and saves what it recovered.
    ///
    /// # Errors
    /// When the root is not a dataset or a file is malformed.
    pub fn open(root: &Path) -> Result<Self, OpenError> {
        let layout = DatasetLayout::new(root);
        if !layout.annotations_dir().is_dir() {
            return Err(OpenError::NotADataset(root.to_owned()));
        }
        let mapping_path = layout.mapping_json();
        let mapping_text = schema::io::read_text(&mapping_path)?;
        let mapping = ClassMapping::from_json_str(&mapping_text, &mapping_path)?;
        if mapping.vg_predicates().is_empty() {
            return Err(OpenError::NoPredicates(mapping_path));
        }
        let objects = if layout.objects_json().exists() {
            Some(ObjectsFile::read(&layout.objects_json())?)
        } else {
            None
        };
        let (relationships, rel_bytes) = storage::read_optional(
            &layout.relationships_json(),
            RelationshipsFile::from_json_str,
        )?;
        let (trajectories, traj_bytes) =
            storage::read_optional(&layout.trajectories_json(), Trajectories::from_json_str)?;
        let storage = Storage::new([
            (
                FileKind::Relationships,
                layout.relationships_json(),
                rel_bytes,
            ),
            (
                FileKind::Mapping,
                mapping_path,
                Some(mapping_text.into_bytes()),
            ),
            (
                FileKind::Trajectories,
                layout.trajectories_json(),
                traj_bytes,
            ),
        ]);
        // Every scene of the dataset: the scans of `objects.json` and the folders of `data/`.
        let mut scenes: Vec<String> = objects
            .iter()
            .flat_map(|o| o.scans.iter().map(|s| s.scan.clone()))
            .collect();
        scenes.extend(layout.scenes_on_disk()?);
        scenes.sort();
        scenes.dedup();
        let journal = Journal::for_instance(&files::annotator_dir(root));
        let mut state = Self {
            layout,
            scenes,
            objects,
            docs: Documents {
                relationships,
                mapping,
                trajectories,
            },
            storage,
            reviews: BTreeMap::new(),
            scene: None,
            rules: RuleSet::default(),
            history: History::default(),
            journal,
            draft: Draft::default(),
            selected: None,
            thresholds: Thresholds::default(),
            suggestions: Vec::new(),
            message: None,
            recovered: None,
            raw_suggestions_cache: None,
            nearby_pairs_cache: Vec::new(),
        };
        state.recover();
        Ok(state)
    }

    /// The dataset root.
    #[must_use]
    pub fn root(&self) -> &Path {
        self.layout.root()
    }

    /// Replays the journals of dead instances (see [`Journal::adopt_dead`]): every edit is
    /// re-applied (edits have set semantics, so the ones already in the files change nothing),
    /// the changed files are saved, and `recovered` says what happened.
    fn recover(&mut self) {
        let adopted = self.journal.adopt_dead();
        let notes = adopted.errors;
        let replay = adopted.replay;
        if replay.edits.is_empty() && replay.skipped_lines.is_empty() {
            // Nothing to replay (empty journals of killed instances were removed).
            if !notes.is_empty() {
                self.recovered = Some(format!("could not read a journal: {}", notes.join("; ")));
            }
            return;
        }
        let mut changed = 0;
        let mut kinds = BTreeSet::new();
        for edit in &replay.edits {
            if self.apply_to_docs(edit) {
                changed += 1;
                if let Some(k) = Self::file_of(edit) {
                    kinds.insert(k);
                }
            }
        }
        let mut text = format!(
            "Recovered from {} journal(s): {} edit(s) read, {changed} were not in the saved files",
            adopted.num_journals,
            replay.edits.len()
        );
        if !replay.skipped_lines.is_empty() {
            text.push_str(&format!(
                " ({} torn line(s) skipped)",
                replay.skipped_lines.len()
            ));
        }
        if changed > 0 {
            text.push_str(" and are saved now");
        }
        text.push('.');
        if !notes.is_empty() {
            text.push_str(&format!(" Could not read a journal: {}.", notes.join("; ")));
        }
        self.recovered = Some(text);
        // The journals taken over keep the replayed edits (`adopt_dead` counted them as
        // pending) until they are saved. A torn last line is an edit that was never applied
        // (the journal is written first), so it is dropped with the rest once the files are
        // saved.
        for k in kinds {
            self.mark_unsaved(k);
        }
        self.save_all_review();
        self.save_pending();
    }
}
