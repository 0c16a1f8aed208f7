//! Everything the annotator knows and does, without egui: the dataset's files, the open scene,
//! the edit rules, undo/redo, the journal, saving with change detection, merging, suggestions
//! and review coverage. The UI only calls these methods.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

use crate::files::{
    self, DatasetPaths, FileError, InfoSemantic, Keyframe, MappingDoc, Obb, ObjectsDoc,
    RelationshipsDoc, ReviewDoc, TrajectoriesDoc, Triplet,
};
use crate::history::{Edit, History};
use crate::journal::Journal;
use crate::rules::{self, RuleError, RuleSet, SceneFacts};
use crate::suggestions::{self, Suggestion, Thresholds};

/// Why a dataset or scene could not be opened.
#[derive(Debug, thiserror::Error)]
pub enum OpenError {
    /// The dataset root has no `ReplicaSSG/` folder.
    #[error("{0:?} is not a ReplicaSSG dataset root (no ReplicaSSG/ folder in it)")]
    NotADataset(PathBuf),
    /// A file is missing or malformed.
    #[error(transparent)]
    File(#[from] FileError),
    /// The scene is not in the dataset.
    #[error("scene {scene:?} is not in the dataset (scenes: {known})")]
    UnknownScene {
        /// The scene asked for.
        scene: String,
        /// The scenes there are.
        known: String,
    },
}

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
            Self::Relationships => "relationships.json",
            Self::Mapping => "replica_to_visual_genome.json",
            Self::Trajectories => "trajectories.json",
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
    pub boxes: BTreeMap<u32, Obb>,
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
    pub editing: Option<Triplet>,
}

/// Review coverage of the open scene.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Coverage {
    /// Eligible objects (with a Visual Genome class) nobody looked at: no relationship, no
    /// considered pair, not marked done.
    pub unvisited_objects: Vec<u32>,
    /// Nearby eligible pairs without a relationship either way and not marked considered.
    pub unvisited_pairs: Vec<[u32; 2]>,
    /// Number of eligible objects.
    pub num_objects: usize,
    /// Number of nearby pairs.
    pub num_pairs: usize,
}

/// The whole annotator state.
pub struct AnnotatorState {
    /// Dataset paths.
    pub paths: DatasetPaths,
    /// Scenes of the dataset.
    pub scenes: Vec<String>,
    /// `objects.json` (when present).
    pub objects: Option<ObjectsDoc>,
    /// `replica_to_visual_genome.json`.
    pub mapping: MappingDoc,
    /// `relationships.json`.
    pub relationships: RelationshipsDoc,
    /// `trajectories.json`.
    pub trajectories: TrajectoriesDoc,
    /// Tracking per written file.
    pub files: BTreeMap<FileKind, TrackedFile>,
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
    /// A pending changed-on-disk conflict.
    pub conflict: Option<Conflict>,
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
    raw_suggestions_cache: Option<Vec<Suggestion>>,
    /// Nearby eligible pairs, computed with the suggestions.
    nearby_pairs_cache: Vec<[u32; 2]>,
}

fn read_optional<T: for<'de> serde::Deserialize<'de> + Default>(
    path: &Path,
) -> Result<(T, Option<Vec<u8>>), FileError> {
    if !path.exists() {
        return Ok((T::default(), None));
    }
    let (v, bytes) = files::read_json(path)?;
    Ok((v, Some(bytes)))
}

fn disk_bytes(path: &Path) -> Result<Option<Vec<u8>>, std::io::Error> {
    match fs::read(path) {
        Ok(b) => Ok(Some(b)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(e),
    }
}

/// Three-way merge of relationships: per scan, theirs plus what we added minus what we removed
/// since `base`.
#[must_use]
pub fn merge_relationships(
    base: &RelationshipsDoc,
    ours: &RelationshipsDoc,
    theirs: &RelationshipsDoc,
) -> RelationshipsDoc {
    let mut out = theirs.clone();
    let mut scans: Vec<&str> = ours.scans.iter().map(|s| s.scan.as_str()).collect();
    scans.extend(base.scans.iter().map(|s| s.scan.as_str()));
    scans.sort_unstable();
    scans.dedup();
    for scan in scans {
        let b = base.scan(scan);
        let o = ours.scan(scan);
        let added: Vec<&Triplet> = o.iter().filter(|t| !b.iter().any(|x| x.same(t))).collect();
        let removed: Vec<&Triplet> = b.iter().filter(|t| !o.iter().any(|x| x.same(t))).collect();
        if added.is_empty() && removed.is_empty() {
            continue;
        }
        let list = out.scan_mut(scan);
        list.retain(|t| !removed.iter().any(|r| r.same(t)));
        for t in added {
            if !list.iter().any(|x| x.same(t)) {
                list.push(t.clone());
            }
        }
    }
    out.scans
        .retain(|s| !s.relationships.is_empty() || theirs.scans.iter().any(|t| t.scan == s.scan));
    out
}

fn merge_maps(
    base: &serde_json::Map<String, serde_json::Value>,
    ours: &serde_json::Map<String, serde_json::Value>,
    theirs: &serde_json::Map<String, serde_json::Value>,
) -> serde_json::Map<String, serde_json::Value> {
    let mut out = theirs.clone();
    let keys: BTreeSet<&String> = base.keys().chain(ours.keys()).collect();
    for k in keys {
        let (b, o) = (base.get(k), ours.get(k));
        if b != o {
            match o {
                Some(v) => {
                    out.insert(k.clone(), v.clone());
                }
                None => {
                    out.shift_remove(k);
                }
            }
        }
    }
    out
}

impl AnnotatorState {
    /// Opens a dataset root: reads the class mapping (required), `objects.json`,
    /// `relationships.json` and `trajectories.json` (created on first save when missing), then
    /// replays the journal left by a previous run and saves what it recovered.
    ///
    /// # Errors
    /// When the root is not a dataset or a file is malformed.
    pub fn open(root: &Path) -> Result<Self, OpenError> {
        let paths = DatasetPaths {
            root: root.to_owned(),
        };
        if !root.join("ReplicaSSG").is_dir() {
            return Err(OpenError::NotADataset(root.to_owned()));
        }
        let (mapping, mapping_bytes): (MappingDoc, _) = files::read_json(&paths.mapping())?;
        if mapping.vg_predicates.is_empty() {
            return Err(FileError::Invalid {
                path: paths.mapping(),
                place: "$.VisualGenome_rel".into(),
                message: "expected the list of Visual Genome predicates".into(),
            }
            .into());
        }
        let objects = if paths.objects().exists() {
            Some(files::read_json::<ObjectsDoc>(&paths.objects())?.0)
        } else {
            None
        };
        let (relationships, rel_bytes) = read_optional::<RelationshipsDoc>(&paths.relationships())?;
        let (trajectories, traj_bytes) = read_optional::<TrajectoriesDoc>(&paths.trajectories())?;
        let tracked = |path: PathBuf, known| TrackedFile {
            path,
            known,
            status: SaveStatus::Saved,
        };
        let files = BTreeMap::from([
            (
                FileKind::Relationships,
                tracked(paths.relationships(), rel_bytes),
            ),
            (
                FileKind::Mapping,
                tracked(paths.mapping(), Some(mapping_bytes)),
            ),
            (
                FileKind::Trajectories,
                tracked(paths.trajectories(), traj_bytes),
            ),
        ]);
        let scenes = paths.scene_names(objects.as_ref());
        let journal = Journal::for_instance(&paths.annotator_dir());
        let mut state = Self {
            paths,
            scenes,
            objects,
            mapping,
            relationships,
            trajectories,
            files,
            reviews: BTreeMap::new(),
            scene: None,
            rules: RuleSet::default(),
            history: History::default(),
            journal,
            conflict: None,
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

    /// Replays the journals of dead instances (see [`Journal::adopt_dead`]): every edit is re-applied (edits have set semantics, so the ones
    /// already in the files change nothing), the changed files are saved, and `recovered` says
    /// what happened.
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

    fn mark_unsaved(&mut self, kind: FileKind) {
        if let Some(f) = self.files.get_mut(&kind)
            && f.status == SaveStatus::Saved
        {
            f.status = SaveStatus::Unsaved;
        }
    }

    /// Opens a scene: labels from `objects.json` (or `info_semantic.json`), boxes from
    /// `info_semantic.json` (a missing or malformed one is a warning: boxes can come from the
    /// mesh), its review sidecar.
    ///
    /// # Errors
    /// When the scene is unknown.
    pub fn open_scene(&mut self, name: &str) -> Result<(), OpenError> {
        if !self.scenes.iter().any(|s| s == name) {
            return Err(OpenError::UnknownScene {
                scene: name.to_owned(),
                known: self.scenes.join(", "),
            });
        }
        let info_path = self.paths.info_semantic(name);
        let (info, info_warning) = match files::read_json::<InfoSemantic>(&info_path) {
            Ok((info, _)) => (Some(info), None),
            Err(e) => (None, Some(e.to_string())),
        };
        let labels = files::scene_labels(self.objects.as_ref(), info.as_ref(), name);
        let num_ids = labels
            .keys()
            .next_back()
            .map_or(0, |m| *m as usize + 1)
            .max(info.as_ref().map_or(0, |i| i.id_to_label.len()));
        let boxes: BTreeMap<u32, Obb> = info
            .as_ref()
            .map(|i| {
                i.objects
                    .iter()
                    .filter_map(|o| o.oriented_bbox.as_ref().map(|b| (o.id, Obb::from_info(b))))
                    .collect()
            })
            .unwrap_or_default();
        let review_path = self.paths.review(name);
        let review = if review_path.exists() {
            match files::read_json::<ReviewDoc>(&review_path) {
                Ok((r, _)) => r,
                Err(e) => {
                    self.message = Some(Err(format!("review sidecar ignored: {e}")));
                    ReviewDoc::default()
                }
            }
        } else {
            ReviewDoc::default()
        };
        // Journal replay may already have put review marks in memory: keep them.
        self.reviews.entry(name.to_owned()).or_insert(review);
        self.scene = Some(SceneData {
            name: name.to_owned(),
            labels,
            num_ids,
            boxes,
            boxes_from_mesh: false,
            surfaces: suggestions::MeshSurfaces::new(),
            info_warning,
        });
        self.draft = Draft::default();
        self.selected = None;
        self.invalidate_suggestions();
        Ok(())
    }

    /// Uses the scene mesh: its horizontal surfaces (for `on`/`in` suggestions) and its
    /// per-instance extents for the objects `info_semantic.json` gave no box.
    pub fn add_mesh_geometry(
        &mut self,
        mesh_boxes: BTreeMap<u32, Obb>,
        surfaces: suggestions::MeshSurfaces,
    ) {
        let Some(scene) = self.scene.as_mut() else {
            return;
        };
        let mut added = !surfaces.is_empty();
        scene.surfaces = surfaces;
        for (id, b) in mesh_boxes {
            if id != 0 && !scene.boxes.contains_key(&id) {
                scene.boxes.insert(id, b);
                added = true;
            }
        }
        if added {
            scene.boxes_from_mesh = scene.boxes_from_mesh || !scene.surfaces.is_empty();
            self.invalidate_suggestions();
        }
    }

    /// The open scene's name.
    #[must_use]
    pub fn scene_name(&self) -> Option<&str> {
        self.scene.as_ref().map(|s| s.name.as_str())
    }

    /// The open scene's triplets.
    #[must_use]
    pub fn scene_relationships(&self) -> &[Triplet] {
        self.scene_name()
            .map_or(&[], |s| self.relationships.scan(s))
    }

    /// Replica class of an id of the open scene.
    #[must_use]
    pub fn replica_class(&self, id: u32) -> &str {
        self.scene
            .as_ref()
            .and_then(|s| s.labels.get(&id))
            .map_or("unknown", String::as_str)
    }

    /// Visual Genome class of an id of the open scene.
    #[must_use]
    pub fn vg_class(&self, id: u32) -> Option<&str> {
        self.mapping.vg_class(self.replica_class(id))
    }

    /// `12 cup (cup)`-style label: id, Visual Genome class, Replica class.
    #[must_use]
    pub fn object_label(&self, id: u32) -> String {
        let replica = self.replica_class(id);
        format!(
            "{id}: {} ({replica})",
            self.vg_class(id).unwrap_or("unknown")
        )
    }

    /// Rows of the objects panel: every instance with a box or a label, except 0.
    #[must_use]
    pub fn object_rows(&self) -> Vec<ObjectRow> {
        let Some(scene) = &self.scene else {
            return Vec::new();
        };
        let mut counts: BTreeMap<u32, usize> = BTreeMap::new();
        for t in self.relationships.scan(&scene.name) {
            *counts.entry(t.subject).or_default() += 1;
            if t.object != t.subject {
                *counts.entry(t.object).or_default() += 1;
            }
        }
        let ids: BTreeSet<u32> = scene
            .labels
            .keys()
            .chain(scene.boxes.keys())
            .copied()
            .filter(|i| *i != 0)
            .collect();
        ids.into_iter()
            .map(|id| {
                let replica_class = self.replica_class(id).to_owned();
                ObjectRow {
                    id,
                    vg_class: self.mapping.vg_class(&replica_class).map(str::to_owned),
                    replica_class,
                    num_relationships: counts.get(&id).copied().unwrap_or(0),
                }
            })
            .collect()
    }

    /// Ids that can take part in a relationship (their class has a Visual Genome class).
    #[must_use]
    pub fn eligible_ids(&self) -> BTreeSet<u32> {
        let Some(scene) = &self.scene else {
            return BTreeSet::new();
        };
        (0..u32::try_from(scene.num_ids).unwrap_or(u32::MAX))
            .filter(|id| self.vg_class(*id).is_some())
            .collect()
    }

    fn file_of(edit: &Edit) -> Option<FileKind> {
        match edit {
            Edit::Relationships { .. } => Some(FileKind::Relationships),
            Edit::Mapping { .. } => Some(FileKind::Mapping),
            Edit::Keyframes { .. } => Some(FileKind::Trajectories),
            Edit::Review { .. } | Edit::RejectSuggestion { .. } => None,
        }
    }

    /// Applies an edit to the in-memory documents; returns whether anything changed.
    fn apply_to_docs(&mut self, edit: &Edit) -> bool {
        match edit {
            Edit::Relationships {
                scan,
                added,
                removed,
            } => {
                let list = self.relationships.scan_mut(scan);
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
                if self.mapping.raw(replica_class) == *after {
                    return false;
                }
                self.mapping.set(replica_class, after.as_deref());
                true
            }
            Edit::Keyframes { scan, after, .. } => {
                let path = self.paths.trajectories();
                if files::keyframes_of(&self.trajectories, scan, &path)
                    .ok()
                    .as_ref()
                    == Some(after)
                {
                    return false;
                }
                files::set_keyframes(&mut self.trajectories, scan, after);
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

    fn commit(&mut self, edit: Edit) {
        if let Err(e) = self.journal.append(&edit) {
            self.message = Some(Err(format!("journal write failed ({e}); saving directly")));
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

    fn facts(&self) -> Option<SceneFacts<'_>> {
        let scene = self.scene.as_ref()?;
        Some(SceneFacts {
            labels: &scene.labels,
            num_ids: scene.num_ids,
            mapping: &self.mapping,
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
    ) -> Result<Vec<Triplet>, RuleError> {
        let Some(scan) = self.scene_name().map(str::to_owned) else {
            return Err(RuleError::Incomplete("no scene open".into()));
        };
        let result = match self.facts() {
            Some(f) => rules::new_relationship(
                &f,
                &self.rules,
                self.relationships.scan(&scan),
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
    pub fn delete_relationship(&mut self, target: &Triplet) {
        let Some(scan) = self.scene_name().map(str::to_owned) else {
            return;
        };
        let existing = self.relationships.scan(&scan);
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
        old: &Triplet,
        subject: i64,
        predicate: &str,
        object: i64,
    ) -> Result<(), RuleError> {
        let Some(scan) = self.scene_name().map(str::to_owned) else {
            return Err(RuleError::Incomplete("no scene open".into()));
        };
        let existing = self.relationships.scan(&scan);
        let removed = rules::deletion(&self.rules, existing, old);
        let remaining: Vec<Triplet> = existing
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
        let before = self.mapping.raw(replica_class);
        let after = vg_class.map(str::to_owned);
        if before == after {
            return;
        }
        if let Some(v) = &after
            && v != "unknown"
            && !self.mapping.vg_classes.contains(v)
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

    /// Replica classes present in the open scene, with their mapping and object counts.
    #[must_use]
    pub fn scene_classes(&self) -> Vec<(String, Option<String>, usize)> {
        let Some(scene) = &self.scene else {
            return Vec::new();
        };
        let mut counts: BTreeMap<&str, usize> = BTreeMap::new();
        for (id, label) in &scene.labels {
            if *id != 0 {
                *counts.entry(label.as_str()).or_default() += 1;
            }
        }
        counts
            .into_iter()
            .map(|(c, n)| (c.to_owned(), self.mapping.raw(c), n))
            .collect()
    }

    /// Keyframes of the open scene.
    #[must_use]
    pub fn keyframes(&self) -> Vec<Keyframe> {
        let Some(scan) = self.scene_name() else {
            return Vec::new();
        };
        files::keyframes_of(&self.trajectories, scan, &self.paths.trajectories())
            .unwrap_or_default()
    }

    /// Replaces the keyframes of the open scene (one undoable edit).
    pub fn set_keyframes(&mut self, after: Vec<Keyframe>) {
        let Some(scan) = self.scene_name().map(str::to_owned) else {
            return;
        };
        let before = self.keyframes();
        if before == after {
            return;
        }
        self.apply(Edit::Keyframes {
            scan,
            before,
            after,
        });
    }

    /// Appends the camera pose as a keyframe (habitat frame).
    pub fn add_keyframe(&mut self, pose: &schema::Pose) {
        let mut k = self.keyframes();
        k.push(Keyframe::from_pose(pose));
        self.set_keyframes(k);
    }

    /// Deletes keyframe `index`.
    pub fn delete_keyframe(&mut self, index: usize) {
        let mut k = self.keyframes();
        if index < k.len() {
            k.remove(index);
            self.set_keyframes(k);
        }
    }

    /// Moves keyframe `index` one place up (`up`) or down.
    pub fn move_keyframe(&mut self, index: usize, up: bool) {
        let mut k = self.keyframes();
        let other = if up {
            index.checked_sub(1)
        } else {
            Some(index + 1)
        };
        if let Some(j) = other
            && index < k.len()
            && j < k.len()
        {
            k.swap(index, j);
            self.set_keyframes(k);
        }
    }

    /// The open scene's review sidecar.
    #[must_use]
    pub fn review(&self) -> Option<&ReviewDoc> {
        self.reviews.get(self.scene_name()?)
    }

    /// Marks a pair "considered: no relationship" (or an object as done when `a == b`), or
    /// removes the mark.
    pub fn mark_considered(&mut self, a: u32, b: u32, considered: bool) {
        let Some(scan) = self.scene_name().map(str::to_owned) else {
            return;
        };
        let pair = [a.min(b), a.max(b)];
        let present = self.reviews.get(&scan).is_some_and(|r| {
            if a == b {
                r.done_objects.contains(&a)
            } else {
                r.considered_pairs.contains(&pair)
            }
        });
        if present != considered {
            self.apply(Edit::Review {
                scan,
                pair,
                considered,
            });
        }
    }

    /// Whether a pair is marked considered.
    #[must_use]
    pub fn is_considered(&self, a: u32, b: u32) -> bool {
        self.review()
            .is_some_and(|r| r.considered_pairs.contains(&[a.min(b), a.max(b)]))
    }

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
                    t.subject == s.subject && t.object == s.object && t.predicate == s.predicate
                }) && !self.is_considered(s.subject, s.object)
                    && rejected.binary_search(&s.text()).is_err()
            })
            .collect();
        self.suggestions = list;
    }

    /// Review coverage of the open scene.
    #[must_use]
    pub fn coverage(&self) -> Coverage {
        let Some(scene) = &self.scene else {
            return Coverage::default();
        };
        let eligible = self.eligible_ids();
        let rels = self.scene_relationships();
        let review = self.review();
        let mut seen: BTreeSet<u32> = BTreeSet::new();
        let mut related: BTreeSet<[u32; 2]> = BTreeSet::new();
        for t in rels {
            seen.insert(t.subject);
            seen.insert(t.object);
            related.insert([t.subject.min(t.object), t.subject.max(t.object)]);
        }
        if let Some(r) = review {
            for p in &r.considered_pairs {
                seen.insert(p[0]);
                seen.insert(p[1]);
            }
            seen.extend(r.done_objects.iter().copied());
        }
        let with_box: BTreeSet<u32> = eligible
            .iter()
            .copied()
            .filter(|i| scene.boxes.contains_key(i) || scene.labels.contains_key(i))
            .collect();
        let pairs = &self.nearby_pairs_cache;
        Coverage {
            unvisited_objects: with_box
                .iter()
                .copied()
                .filter(|i| !seen.contains(i))
                .collect(),
            unvisited_pairs: pairs
                .iter()
                .copied()
                .filter(|p| {
                    !related.contains(p) && !review.is_some_and(|r| r.considered_pairs.contains(p))
                })
                .collect(),
            num_objects: with_box.len(),
            num_pairs: pairs.len(),
        }
    }

    /// The bytes a document is written as (Python `indent=4` layout, keeping the final newline
    /// of the file as it was read: the published mapping has one, the other files do not).
    fn doc_bytes(&self, kind: FileKind) -> Vec<u8> {
        let mut bytes = match kind {
            FileKind::Relationships => files::to_python_json(&self.relationships),
            FileKind::Mapping => files::to_python_json(&self.mapping),
            FileKind::Trajectories => files::to_python_json(&self.trajectories),
        };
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

    /// Saves one file: refuses (and records a conflict) when the file changed on disk since it
    /// was last read or written; otherwise writes it atomically.
    pub fn save(&mut self, kind: FileKind) {
        let bytes = self.doc_bytes(kind);
        let Some(file) = self.files.get(&kind) else {
            return;
        };
        let path = file.path.clone();
        let disk = match disk_bytes(&path) {
            Ok(d) => d,
            Err(e) => {
                self.set_status(
                    kind,
                    SaveStatus::Failed(format!("cannot read {path:?} before writing: {e}")),
                );
                return;
            }
        };
        if disk != file.known {
            if disk.as_deref() == Some(bytes.as_slice()) {
                // Someone wrote exactly what we have.
                if let Some(f) = self.files.get_mut(&kind) {
                    f.known = disk;
                    f.status = SaveStatus::Saved;
                }
                return;
            }
            self.set_status(kind, SaveStatus::Conflict);
            if self.conflict.is_none() {
                self.conflict = Some(Conflict { kind, disk });
            }
            return;
        }
        if disk.as_deref() == Some(bytes.as_slice()) {
            self.set_status(kind, SaveStatus::Saved);
            return;
        }
        match files::write_atomic(&path, &bytes) {
            Ok(()) => {
                if let Some(f) = self.files.get_mut(&kind) {
                    f.known = Some(bytes);
                    f.status = SaveStatus::Saved;
                }
            }
            Err(e) => {
                self.message = Some(Err(e.to_string()));
                self.set_status(kind, SaveStatus::Failed(e.to_string()));
            }
        }
    }

    fn set_status(&mut self, kind: FileKind, status: SaveStatus) {
        if let Some(f) = self.files.get_mut(&kind) {
            f.status = status;
        }
    }

    /// Retries every file that is not saved (and not in conflict).
    pub fn save_pending(&mut self) {
        for kind in FileKind::ALL {
            let status = self.files.get(&kind).map(|f| f.status.clone());
            if matches!(status, Some(SaveStatus::Unsaved | SaveStatus::Failed(_))) {
                self.save(kind);
            }
        }
        self.truncate_journal_if_clean();
    }

    fn save_review(&mut self, scan: &str) {
        let Some(review) = self.reviews.get(scan) else {
            return;
        };
        let bytes = files::to_python_json(review);
        if let Err(e) = files::write_atomic(&self.paths.review(scan), &bytes) {
            self.message = Some(Err(e.to_string()));
        }
    }

    fn save_all_review(&mut self) {
        let scans: Vec<String> = self.reviews.keys().cloned().collect();
        for s in scans {
            self.save_review(&s);
        }
    }

    /// Whether every file is on disk as shown.
    #[must_use]
    pub fn all_saved(&self) -> bool {
        self.files.values().all(|f| f.status == SaveStatus::Saved)
    }

    fn truncate_journal_if_clean(&mut self) {
        if self.all_saved()
            && self.journal.pending > 0
            && let Err(e) = self.journal.truncate()
        {
            self.message = Some(Err(e.to_string()));
        }
    }

    /// Compares the files on disk with what was last read or written; records a conflict for
    /// the first one that changed (called periodically and before saving).
    pub fn check_disk(&mut self) {
        if self.conflict.is_some() {
            return;
        }
        for kind in FileKind::ALL {
            let Some(f) = self.files.get(&kind) else {
                continue;
            };
            let Ok(disk) = disk_bytes(&f.path) else {
                continue;
            };
            if disk != f.known {
                let same_as_ours = disk.as_deref() == Some(self.doc_bytes(kind).as_slice());
                if same_as_ours {
                    if let Some(f) = self.files.get_mut(&kind) {
                        f.known = disk;
                    }
                    continue;
                }
                self.conflict = Some(Conflict { kind, disk });
                self.set_status(kind, SaveStatus::Conflict);
                return;
            }
        }
    }

    /// Resolves the pending conflict.
    ///
    /// # Errors
    /// When the disk version does not parse (it then stays in conflict).
    pub fn resolve(&mut self, resolution: Resolution) -> Result<(), FileError> {
        let Some(conflict) = self.conflict.take() else {
            return Ok(());
        };
        let kind = conflict.kind;
        let Some(path) = self.files.get(&kind).map(|f| f.path.clone()) else {
            return Ok(());
        };
        let base_bytes = self.files.get(&kind).and_then(|f| f.known.clone());
        let result = self.resolve_inner(
            kind,
            &path,
            conflict.disk.as_deref(),
            base_bytes.as_deref(),
            resolution,
        );
        match result {
            Ok(()) => {
                if let Some(f) = self.files.get_mut(&kind) {
                    f.known.clone_from(&conflict.disk);
                    f.status = SaveStatus::Unsaved;
                }
                if resolution == Resolution::Reload {
                    self.history.clear();
                    self.set_status(kind, SaveStatus::Saved);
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
                self.conflict = Some(conflict);
                self.message = Some(Err(e.to_string()));
                Err(e)
            }
        }
    }

    fn resolve_inner(
        &mut self,
        kind: FileKind,
        path: &Path,
        disk: Option<&[u8]>,
        base: Option<&[u8]>,
        resolution: Resolution,
    ) -> Result<(), FileError> {
        if resolution == Resolution::Overwrite {
            return Ok(());
        }
        match kind {
            FileKind::Relationships => {
                let theirs: RelationshipsDoc = disk
                    .map_or(Ok(RelationshipsDoc::default()), |d| {
                        files::parse_json(path, d)
                    })?;
                self.relationships = if resolution == Resolution::Reload {
                    theirs
                } else {
                    let base: RelationshipsDoc = base
                        .map_or(Ok(RelationshipsDoc::default()), |b| {
                            files::parse_json(path, b)
                        })?;
                    merge_relationships(&base, &self.relationships, &theirs)
                };
            }
            FileKind::Mapping => {
                let Some(d) = disk else {
                    return Err(FileError::Invalid {
                        path: path.to_owned(),
                        place: "$".into(),
                        message: "the class mapping was deleted on disk".into(),
                    });
                };
                let theirs: MappingDoc = files::parse_json(path, d)?;
                self.mapping = if resolution == Resolution::Reload {
                    theirs
                } else {
                    let base: MappingDoc =
                        base.map_or(Ok(MappingDoc::default()), |b| files::parse_json(path, b))?;
                    MappingDoc {
                        replica_to_vg: merge_maps(
                            &base.replica_to_vg,
                            &self.mapping.replica_to_vg,
                            &theirs.replica_to_vg,
                        ),
                        ..theirs
                    }
                };
            }
            FileKind::Trajectories => {
                let theirs: TrajectoriesDoc = disk.map_or(Ok(TrajectoriesDoc::default()), |d| {
                    files::parse_json(path, d)
                })?;
                self.trajectories = if resolution == Resolution::Reload {
                    theirs
                } else {
                    let base: TrajectoriesDoc = base
                        .map_or(Ok(TrajectoriesDoc::default()), |b| {
                            files::parse_json(path, b)
                        })?;
                    merge_maps(&base, &self.trajectories, &theirs)
                };
            }
        }
        Ok(())
    }

    /// A one-line summary of what is saved, for the status bar.
    #[must_use]
    pub fn save_summary(&self) -> String {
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

/// How well the geometric suggestions recover a scene's relationships.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SuggestionEvaluation {
    /// Ground-truth triplets (the scene's `relationships.json` entries).
    pub num_ground_truth: usize,
    /// Ground-truth triplets whose predicate the suggestions can produce (on, above, under,
    /// near, in).
    pub num_ground_truth_suggestible: usize,
    /// Triplets accepting every suggestion would add (inverses included).
    pub num_suggested: usize,
    /// Suggested triplets in the ground truth.
    pub num_recovered: usize,
    /// Suggested triplets not in the ground truth.
    pub num_false: usize,
    /// Per predicate: (ground truth, recovered, false).
    pub per_predicate: BTreeMap<String, (usize, usize, usize)>,
}

impl std::fmt::Display for SuggestionEvaluation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let pct = |a: usize, b: usize| {
            if b == 0 {
                0.0
            } else {
                100.0 * a as f64 / b as f64
            }
        };
        writeln!(
            f,
            "ground truth {}, of which {} with a suggestible predicate (on/above/under/near/in)",
            self.num_ground_truth, self.num_ground_truth_suggestible
        )?;
        writeln!(
            f,
            "suggested {} triplets (inverses included): recovered {} = recall {:.1}% of all, {:.1}% of suggestible; {} false additions",
            self.num_suggested,
            self.num_recovered,
            pct(self.num_recovered, self.num_ground_truth),
            pct(self.num_recovered, self.num_ground_truth_suggestible),
            self.num_false
        )?;
        writeln!(f, "predicate  ground-truth  recovered  false")?;
        for (p, (g, r, x)) in &self.per_predicate {
            writeln!(f, "{p:<10} {g:>12} {r:>10} {x:>6}")?;
        }
        Ok(())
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
    let mesh_path = state.paths.mesh_semantic(scene);
    if mesh_path.exists()
        && let Ok(mesh) = renderer::mesh::load_replica_ply(&mesh_path)
    {
        state.add_mesh_geometry(
            crate::viewport::mesh_instance_boxes(&mesh),
            crate::viewport::mesh_surfaces(&mesh),
        );
    }
    Ok(evaluate_state(&state))
}

/// [`evaluate_suggestions`] on an open state.
#[must_use]
pub fn evaluate_state(state: &AnnotatorState) -> SuggestionEvaluation {
    let gt: BTreeSet<(u32, u32, String)> = state
        .scene_relationships()
        .iter()
        .map(|t| (t.subject, t.object, t.predicate.clone()))
        .collect();
    let mut predicted: BTreeSet<(u32, u32, String)> = BTreeSet::new();
    for s in state.raw_suggestions() {
        predicted.insert((s.subject, s.object, s.predicate.to_owned()));
        if let Some(inv) = state.rules.inverse_of(s.predicate) {
            predicted.insert((s.object, s.subject, inv.to_owned()));
        }
    }
    let suggestible = ["on", "above", "under", "near", "in"];
    let mut out = SuggestionEvaluation {
        num_ground_truth: gt.len(),
        num_ground_truth_suggestible: gt
            .iter()
            .filter(|t| suggestible.contains(&t.2.as_str()))
            .count(),
        num_suggested: predicted.len(),
        ..SuggestionEvaluation::default()
    };
    for t in &gt {
        out.per_predicate.entry(t.2.clone()).or_default().0 += 1;
    }
    for t in &predicted {
        let e = out.per_predicate.entry(t.2.clone()).or_default();
        if gt.contains(t) {
            out.num_recovered += 1;
            e.1 += 1;
        } else {
            out.num_false += 1;
            e.2 += 1;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mapping_bytes() -> Vec<u8> {
        fs::read(
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../replica_ssg/data/replica_to_visual_genome.json"),
        )
        .unwrap()
    }

    fn open_tiny() -> (tempfile::TempDir, AnnotatorState) {
        let dir = tempfile::tempdir().unwrap();
        crate::testing::write_tiny_dataset(dir.path(), &mapping_bytes()).unwrap();
        let mut s = AnnotatorState::open(dir.path()).unwrap();
        s.open_scene("tiny").unwrap();
        (dir, s)
    }

    /// The journal files in `ROOT/annotator/`.
    fn journal_files(root: &Path) -> Vec<String> {
        let Ok(entries) = fs::read_dir(root.join("annotator")) else {
            return Vec::new();
        };
        let mut out: Vec<String> = entries
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .filter(|n| n.starts_with("journal"))
            .collect();
        out.sort();
        out
    }

    fn near(a: u32, b: u32) -> Edit {
        Edit::Relationships {
            scan: "tiny".into(),
            added: vec![Triplet::from((a, b, 28, "near".to_owned()))],
            removed: vec![],
        }
    }

    #[test]
    fn instance_saving_cleanly_keeps_another_instances_unsaved_journal() {
        // Found by an audit: with one shared journal, B emptied it once its own edits were
        // saved, throwing away A's journaled edits waiting on the reload/merge choice.
        let (dir, mut a) = open_tiny();
        a.add_relationship(2, "on", 1).unwrap();
        // Someone else writes the file: A's next edit is journaled but not saved.
        let path = dir.path().join("ReplicaSSG/relationships.json");
        let mut other = saved_rels(dir.path());
        other
            .scan_mut("tiny")
            .push(Triplet::from((3, 1, 28, "near".to_owned())));
        fs::write(&path, files::to_python_json(&other)).unwrap();
        a.add_relationship(2, "near", 3).unwrap();
        assert!(a.conflict.is_some());
        let a_journal = a.journal.path().to_owned();
        let a_edits = a.journal.replay().unwrap().edits;
        assert_eq!(a_edits.len(), 1, "A's unsaved edit is in its journal");
        // B starts on the same dataset: A's journal is locked, so B replays nothing of it.
        let mut b = AnnotatorState::open(dir.path()).unwrap();
        b.open_scene("tiny").unwrap();
        assert_eq!(b.recovered, None);
        assert_ne!(b.journal.path(), a_journal.as_path());
        // B saves cleanly and empties its journal.
        b.add_relationship(1, "near", 3).unwrap();
        assert!(b.all_saved());
        assert!(!b.journal.path().exists());
        assert_eq!(a.journal.replay().unwrap().edits, a_edits);
        // A crashes while waiting: the next start recovers A's edit.
        drop(a);
        let c = AnnotatorState::open(dir.path()).unwrap();
        let text = c.recovered.clone().unwrap();
        assert!(
            text.contains(
                "Recovered from 1 journal(s): 1 edit(s) read, 1 were not in the saved files"
            ),
            "{text}"
        );
        let texts: Vec<String> = saved_rels(dir.path())
            .scan("tiny")
            .iter()
            .map(Triplet::text)
            .collect();
        for t in ["2 on 1", "3 near 1", "1 near 3", "2 near 3", "3 near 2"] {
            assert!(texts.contains(&t.to_owned()), "{t} missing from {texts:?}");
        }
        assert!(!a_journal.exists());
        assert!(journal_files(dir.path()).is_empty());
    }

    #[test]
    fn dead_journals_are_recovered_and_live_ones_left_alone() {
        let (dir, s) = open_tiny();
        drop(s);
        let jdir = dir.path().join("annotator");
        // Two dead instances (their journals are not locked) and a live one (locked).
        let dead = [
            jdir.join("journal-4242-1700000000000-0.jsonl"),
            jdir.join("journal.jsonl"),
        ];
        for (path, edit) in dead.iter().zip([near(1, 2), near(2, 3)]) {
            let mut j = Journal::new(path.clone());
            j.append(&edit).unwrap();
        }
        let live_path = jdir.join("journal-4343-1700000000001-0.jsonl");
        let mut live = Journal::new(live_path.clone());
        live.append(&near(1, 3)).unwrap();
        let live_bytes = fs::read(&live_path).unwrap();
        let s = AnnotatorState::open(dir.path()).unwrap();
        let text = s.recovered.clone().unwrap();
        assert!(
            text.contains("Recovered from 2 journal(s): 2 edit(s) read, 2 were not in the saved files and are saved now"),
            "{text}"
        );
        let texts: Vec<String> = saved_rels(dir.path())
            .scan("tiny")
            .iter()
            .map(Triplet::text)
            .collect();
        // The legacy journal is replayed first, then by start time.
        assert_eq!(texts, vec!["2 near 3", "1 near 2"]);
        for path in &dead {
            assert!(!path.exists(), "{path:?} recovered and removed");
        }
        assert_eq!(
            fs::read(&live_path).unwrap(),
            live_bytes,
            "live journal untouched"
        );
        assert_eq!(
            journal_files(dir.path()),
            vec!["journal-4343-1700000000001-0.jsonl".to_owned()]
        );
        drop(s);
        // Once its writer is gone, the next start recovers it.
        drop(live);
        let s = AnnotatorState::open(dir.path()).unwrap();
        assert!(
            s.recovered
                .unwrap()
                .contains("Recovered from 1 journal(s): 1 edit(s) read, 1 were not")
        );
        assert!(journal_files(dir.path()).is_empty());
        let texts: Vec<String> = saved_rels(dir.path())
            .scan("tiny")
            .iter()
            .map(Triplet::text)
            .collect();
        assert_eq!(texts, vec!["2 near 3", "1 near 2", "1 near 3"]);
    }

    fn saved_rels(dir: &Path) -> RelationshipsDoc {
        files::read_json(&dir.join("ReplicaSSG/relationships.json"))
            .unwrap()
            .0
    }

    #[test]
    fn add_saves_with_inverse_and_undo_removes_both() {
        let (dir, mut s) = open_tiny();
        s.add_relationship(2, "near", 3).unwrap();
        let doc = saved_rels(dir.path());
        assert_eq!(
            doc.scan("tiny"),
            &[
                Triplet::from((2, 3, 28, "near".to_owned())),
                Triplet::from((3, 2, 28, "near".to_owned()))
            ]
        );
        // The untouched scan is still there.
        assert!(doc.scans.iter().any(|x| x.scan == "other"));
        assert!(s.undo());
        assert!(saved_rels(dir.path()).scan("tiny").is_empty());
        assert!(s.redo());
        assert_eq!(saved_rels(dir.path()).scan("tiny").len(), 2);
        assert!(!s.redo());
        // Journal is empty once everything is saved.
        assert!(!s.journal.path().exists());
        assert!(journal_files(dir.path()).is_empty());
        assert_eq!(s.save_summary(), "All changes saved");
    }

    #[test]
    fn refusals_leave_the_file_alone() {
        let (dir, mut s) = open_tiny();
        assert!(matches!(
            s.add_relationship(4, "on", 1),
            Err(RuleError::NoVgClass { id: 4, .. })
        ));
        assert!(matches!(
            s.add_relationship(9, "on", 1),
            Err(RuleError::IdOutsideScene { id: 9, num_ids: 5 })
        ));
        s.add_relationship(2, "on", 1).unwrap();
        assert!(matches!(
            s.add_relationship(2, "on", 1),
            Err(RuleError::Duplicate(_))
        ));
        assert_eq!(saved_rels(dir.path()).scan("tiny").len(), 1);
        assert!(matches!(s.message, Some(Err(_))));
    }

    #[test]
    fn crash_between_journal_and_save_is_recovered() {
        let (dir, mut s) = open_tiny();
        s.add_relationship(2, "on", 1).unwrap();
        // Simulate a crash after the journal line and before the save: append an edit to the
        // journal by hand and never apply it.
        let lost = Edit::Relationships {
            scan: "tiny".into(),
            added: vec![Triplet::from((3, 1, 28, "near".to_owned()))],
            removed: vec![],
        };
        // The shared journal of earlier versions is recovered too.
        let mut j = Journal::new(dir.path().join("annotator/journal.jsonl"));
        j.append(&lost).unwrap();
        // The writer dies: its lock is released.
        drop(j);
        drop(s);
        let s = AnnotatorState::open(dir.path()).unwrap();
        let text = s.recovered.clone().unwrap();
        assert!(
            text.contains("1 edit(s) read, 1 were not in the saved files"),
            "{text}"
        );
        assert_eq!(saved_rels(dir.path()).scan("tiny").len(), 2);
        assert!(!dir.path().join("annotator/journal.jsonl").exists());
        assert!(journal_files(dir.path()).is_empty());
    }

    #[test]
    fn suggestion_evaluation_counts() {
        // Ground truth: book on table and book near chair (both ways). Suggestions on the tiny
        // boxes (see suggestions_and_coverage): 1 near 3 (+ 3 near 1) and 2 on 1. Recovered:
        // 2 on 1; false: 1 near 3, 3 near 1; missed: 2 near 3, 3 near 2.
        let (_dir, mut s) = open_tiny();
        s.add_relationship(2, "on", 1).unwrap();
        s.add_relationship(2, "near", 3).unwrap();
        let e = evaluate_state(&s);
        assert_eq!((e.num_ground_truth, e.num_ground_truth_suggestible), (3, 3));
        assert_eq!((e.num_suggested, e.num_recovered, e.num_false), (3, 1, 2));
        assert_eq!(e.per_predicate["near"], (2, 0, 2));
        assert_eq!(e.per_predicate["on"], (1, 1, 0));
        assert!(e.to_string().contains("recall 33.3% of all"));
    }

    #[test]
    fn empty_or_torn_journal_is_dropped_on_start() {
        // Found by tests/kill.rs: a kill between creating the journal and writing its first
        // line, or in the middle of a line.
        let (dir, s) = open_tiny();
        drop(s);
        // The journal of an instance killed before it wrote anything.
        let journal = dir
            .path()
            .join("annotator/journal-4242-1700000000000-0.jsonl");
        fs::create_dir_all(journal.parent().unwrap()).unwrap();
        fs::write(&journal, b"").unwrap();
        AnnotatorState::open(dir.path()).unwrap();
        assert!(!journal.exists());
        fs::write(&journal, b"{\"t\":1,\"edit\":{\"ki").unwrap();
        let s = AnnotatorState::open(dir.path()).unwrap();
        assert!(!journal.exists());
        assert!(s.recovered.unwrap().contains("1 torn line(s) skipped"));
    }

    #[test]
    fn changed_on_disk_is_not_overwritten_then_merged() {
        let (dir, mut s) = open_tiny();
        s.add_relationship(2, "on", 1).unwrap();
        // Another annotator adds a relationship to the file.
        let path = dir.path().join("ReplicaSSG/relationships.json");
        let mut other = saved_rels(dir.path());
        other
            .scan_mut("tiny")
            .push(Triplet::from((3, 1, 28, "near".to_owned())));
        fs::write(&path, files::to_python_json(&other)).unwrap();
        s.add_relationship(2, "near", 3).unwrap();
        assert_eq!(
            s.files[&FileKind::Relationships].status,
            SaveStatus::Conflict
        );
        assert!(s.conflict.is_some());
        // The file still holds the other annotator's version.
        assert_eq!(saved_rels(dir.path()), other);
        s.resolve(Resolution::Merge).unwrap();
        let merged = saved_rels(dir.path());
        let texts: Vec<String> = merged.scan("tiny").iter().map(Triplet::text).collect();
        assert_eq!(texts, vec!["2 on 1", "3 near 1", "2 near 3", "3 near 2"]);
        assert!(s.all_saved());
    }

    #[test]
    fn changed_on_disk_reload_takes_theirs() {
        let (dir, mut s) = open_tiny();
        s.add_relationship(2, "on", 1).unwrap();
        let path = dir.path().join("ReplicaSSG/relationships.json");
        fs::write(&path, br#"{"scans": []}"#).unwrap();
        s.check_disk();
        assert!(s.conflict.is_some());
        s.resolve(Resolution::Reload).unwrap();
        assert!(s.scene_relationships().is_empty());
        assert_eq!(fs::read(&path).unwrap(), br#"{"scans": []}"#);
        assert!(s.all_saved());
    }

    #[test]
    fn mapping_edit_is_saved_and_undoable() {
        let (dir, mut s) = open_tiny();
        assert_eq!(s.vg_class(4), None);
        s.set_mapping("bathtub", Some("sink"));
        let (m, _): (MappingDoc, _) =
            files::read_json(&dir.path().join("ReplicaSSG/replica_to_visual_genome.json")).unwrap();
        assert_eq!(m.vg_class("bathtub"), Some("sink"));
        assert_eq!(s.vg_class(4), Some("sink"));
        s.set_mapping("bathtub", Some("spaceship"));
        assert!(matches!(s.message, Some(Err(_))));
        s.undo();
        let (m, bytes): (MappingDoc, Vec<u8>) =
            files::read_json(&dir.path().join("ReplicaSSG/replica_to_visual_genome.json")).unwrap();
        assert_eq!(m.vg_class("bathtub"), None);
        // Back to the published file byte for byte.
        assert!(
            bytes == mapping_bytes(),
            "mapping file differs from the published one"
        );
        let classes = s.scene_classes();
        assert!(classes.contains(&("table".to_owned(), Some("table".to_owned()), 1)));
    }

    #[test]
    fn keyframes_add_move_delete() {
        let (dir, mut s) = open_tiny();
        let mut cam = crate::camera::FlyCamera::default();
        s.add_keyframe(&cam.pose());
        cam.translate(1.0, 0.0, 0.0);
        s.add_keyframe(&cam.pose());
        s.move_keyframe(1, true);
        let doc: TrajectoriesDoc =
            files::read_json(&dir.path().join("ReplicaSSG/trajectories.json"))
                .unwrap()
                .0;
        let k = files::keyframes_of(&doc, "tiny", Path::new("t")).unwrap();
        assert_eq!(k.len(), 2);
        // Default camera at Replica (0, -3, 1.5) is habitat (0, 1.5, 3); moved 1 m along its
        // heading (Replica +y) it is habitat (0, 1.5, 2); after the move it comes first.
        assert!((k[0].translation[2] - 2.0).abs() < 1e-12);
        assert!((k[1].translation[2] - 3.0).abs() < 1e-12);
        s.delete_keyframe(0);
        assert_eq!(s.keyframes().len(), 1);
        s.undo();
        assert_eq!(s.keyframes().len(), 2);
    }

    #[test]
    fn suggestions_and_coverage() {
        let (dir, mut s) = open_tiny();
        let texts: Vec<String> = s.suggestions.iter().map(Suggestion::text).collect();
        // book on table, table near chair; the bathtub has no VG class.
        assert_eq!(texts, vec!["1 near 3", "2 on 1"]);
        let cov = s.coverage();
        assert_eq!(cov.unvisited_objects, vec![1, 2, 3]);
        assert_eq!(cov.unvisited_pairs, vec![[1, 2], [1, 3]]);
        s.accept_suggestion(1).unwrap();
        assert_eq!(saved_rels(dir.path()).scan("tiny")[0].text(), "2 on 1");
        s.reject_suggestion(0);
        assert!(s.suggestions.is_empty());
        s.mark_considered(1, 3, true);
        let cov = s.coverage();
        assert!(cov.unvisited_objects.is_empty());
        assert!(cov.unvisited_pairs.is_empty());
        let review: ReviewDoc = files::read_json(&dir.path().join("annotator/review/tiny.json"))
            .unwrap()
            .0;
        assert_eq!(review.considered_pairs, vec![[1, 3]]);
        assert_eq!(review.rejected_suggestions, vec!["1 near 3".to_owned()]);
        s.undo();
        assert!(!s.is_considered(1, 3));
    }

    #[test]
    fn opens_the_published_annotations_without_meshes() {
        // The published ReplicaSSG folder alone (no data/<scene>): 18 scenes from objects.json;
        // room_0 has 25 relationships and 95 instance ids (python3 json counts).
        let dir = tempfile::tempdir().unwrap();
        let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../replica_ssg/data");
        fs::create_dir_all(dir.path().join("ReplicaSSG")).unwrap();
        for f in [
            "objects.json",
            "relationships.json",
            "replica_to_visual_genome.json",
            "trajectories.json",
        ] {
            fs::copy(data.join(f), dir.path().join("ReplicaSSG").join(f)).unwrap();
        }
        let mut s = AnnotatorState::open(dir.path()).unwrap();
        assert_eq!(s.scenes.len(), 18);
        s.open_scene("room_0").unwrap();
        assert_eq!(s.scene_relationships().len(), 25);
        assert_eq!(s.scene.as_ref().unwrap().num_ids, 95);
        assert!(
            s.scene.as_ref().unwrap().info_warning.is_some(),
            "no info_semantic.json"
        );
        assert_eq!(s.keyframes().len(), 20);
        // A duplicate of a published triplet is refused; nothing is written.
        let t = s.scene_relationships()[0].clone();
        let before = fs::read(dir.path().join("ReplicaSSG/relationships.json")).unwrap();
        assert!(matches!(
            s.add_relationship(i64::from(t.subject), &t.predicate, i64::from(t.object)),
            Err(RuleError::Duplicate(_))
        ));
        assert_eq!(
            fs::read(dir.path().join("ReplicaSSG/relationships.json")).unwrap(),
            before
        );
        // Add and undo: the file is back to the published bytes.
        s.undo();
        let (a, b) = (t.subject, t.object);
        s.add_relationship(i64::from(b), "with", i64::from(a))
            .unwrap();
        s.undo();
        assert!(fs::read(dir.path().join("ReplicaSSG/relationships.json")).unwrap() == before);
    }

    #[test]
    fn missing_and_malformed_files_are_errors_not_panics() {
        let dir = tempfile::tempdir().unwrap();
        assert!(matches!(
            AnnotatorState::open(dir.path()),
            Err(OpenError::NotADataset(_))
        ));
        crate::testing::write_tiny_dataset(dir.path(), &mapping_bytes()).unwrap();
        fs::write(
            dir.path().join("ReplicaSSG/relationships.json"),
            b"{\"scans\": [",
        )
        .unwrap();
        let Err(e) = AnnotatorState::open(dir.path()) else {
            panic!("expected an error")
        };
        let text = e.to_string();
        assert!(
            text.contains("relationships.json") && text.contains("line 1"),
            "{text}"
        );
        fs::remove_file(dir.path().join("ReplicaSSG/replica_to_visual_genome.json")).unwrap();
        assert!(AnnotatorState::open(dir.path()).is_err());
    }
}
