//! The open scene: opening it (labels, boxes, review sidecar) and what the panels ask about it.

use std::collections::{BTreeMap, BTreeSet};

use schema::info_semantic::{InfoSemantic, WorldBox};
use schema::{ObjectsFile, Relationship};

use super::{AnnotatorState, Draft, ObjectRow, OpenError, SceneData};
use crate::files::{self, ReviewDoc};
use crate::{rules, suggestions};

impl AnnotatorState {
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
        let info_path = self.layout.info_semantic_json(name);
        let (info, info_warning) = match InfoSemantic::read(&info_path) {
            Ok(info) => (Some(info), None),
            Err(e) => (None, Some(crate::error_chain(&e))),
        };
        let labels = scene_labels(self.objects.as_ref(), info.as_ref(), name);
        let num_ids = labels
            .keys()
            .next_back()
            .map_or(0, |m| *m as usize + 1)
            .max(info.as_ref().map_or(0, |i| i.id_to_label.len()));
        // schema's habitat reading of the boxes (a zero quaternion is the identity rotation).
        let boxes: BTreeMap<u32, WorldBox> = info
            .as_ref()
            .map(|i| {
                i.objects
                    .iter()
                    .filter_map(|o| o.oriented_bbox.world_box().map(|b| (o.id, b)))
                    .collect()
            })
            .unwrap_or_default();
        let review_path = files::review_path(self.root(), name);
        let review = if review_path.exists() {
            match ReviewDoc::read(&review_path) {
                Ok(r) => r,
                Err(e) => {
                    self.message = Some(Err(format!(
                        "review sidecar ignored: {}",
                        crate::error_chain(&e)
                    )));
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
        mesh_boxes: BTreeMap<u32, WorldBox>,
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
    pub fn scene_relationships(&self) -> &[Relationship] {
        self.scene_name()
            .map_or(&[], |s| self.docs.relationships.relationships_of(s))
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
        rules::vg_class_of(&self.docs.mapping, self.replica_class(id))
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
        for t in self.docs.relationships.relationships_of(&scene.name) {
            *counts.entry(t.subject.0).or_default() += 1;
            if t.object != t.subject {
                *counts.entry(t.object.0).or_default() += 1;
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
                    vg_class: rules::vg_class_of(&self.docs.mapping, &replica_class)
                        .map(str::to_owned),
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
            .map(|(c, n)| {
                (
                    c.to_owned(),
                    self.docs.mapping.vg_value(c).map(str::to_owned),
                    n,
                )
            })
            .collect()
    }
}

/// The Replica class of every instance id of one scan, from `objects.json` or, when the scan is
/// not there, from `info_semantic.json`: the class name of `id_to_label` (`"unknown"` for class
/// ids <= 0 or not among `classes`), then the `class_name` of objects beyond `id_to_label`.
#[must_use]
pub fn scene_labels(
    objects: Option<&ObjectsFile>,
    info: Option<&InfoSemantic>,
    scene: &str,
) -> BTreeMap<u32, String> {
    let mut labels = BTreeMap::new();
    if let Some(scan) = objects.and_then(|o| o.scan(scene)) {
        for o in &scan.objects {
            labels.insert(o.id.0, o.label.clone());
        }
        return labels;
    }
    if let Some(info) = info {
        let names: BTreeMap<i32, &str> = info
            .classes
            .iter()
            .map(|c| (c.id, c.name.as_str()))
            .collect();
        for (id, class) in info.id_to_label.iter().enumerate() {
            let Ok(id) = u32::try_from(id) else { continue };
            let label = names
                .get(class)
                .copied()
                .filter(|_| *class > 0)
                .unwrap_or(schema::mapping::UNKNOWN_CLASS);
            labels.insert(id, label.to_owned());
        }
        for o in &info.objects {
            labels.entry(o.id).or_insert_with(|| o.class_name.clone());
        }
    }
    labels
}
