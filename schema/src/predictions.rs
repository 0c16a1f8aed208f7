//! The FROSS predictions file (`replica-ssg fross --out predictions.json`): the 3D scene graph of
//! every scene of a split, as `replica-ssg eval` reads it.
//!
//! One JSON object, written compactly and deterministically (fields in the order below, scenes
//! in run order, nodes in slot order, edges by subject then object slot, floats as the shortest
//! decimal that reads back to the same `f64`):
//!
//! ```text
//! {
//!   "format": "replica-ssg-fross-predictions", "version": 1,
//!   "split": "test",
//!   "input": "gt-2dsg" | "predictions",      // ground-truth or predicted 2D scene graphs
//!   "poses": "gt" | "slam",                  // pose.txt or slam.pose.txt
//!   "options": {"hellinger_threshold": 0.85, "jacobian": "published" | "exact",
//!               "weights": "points" | "detections", "sample_count": "real" | "published",
//!               "lone_slot_zero": "published" | "fixed",
//!               "object_threshold": 0.7, "top_k_relationships": 10,
//!               "merger": "gaussian" | "kim", "predicted_filter": "published" | "triplets",
//!               "keyframes": {"strategy": "none" | "periodic" | "spatial" | "dynamic",
//!                             "interval": 1, "translation": 0.01, "rotation": 0.017,
//!                             "iou_threshold": 0.2, "mode": "published" | "fixed"}},
//!   "frame_count": 160, "keyframe_count": 40,      // frames seen, frames merged
//!   "num_object_classes": 150, "num_predicates": 50,
//!   "object_classes": [...], "predicates": [...],  // the names, VisualGenome_list / _rel
//!   "scenes": [{
//!     "scene": "room_0", "frames": 3600,
//!     "nodes": [{"id": 0, "class": 27, "mean": [x, y, z], "covariance": [[..], [..], [..]],
//!                "weight": 12.0, "detections": 40, "points": [[x, y, z], ...],
//!                "class_scores": [...]}],          // only with the Kim merger
//!     "edges": [{"subject": 0, "object": 3, "counts": [0, ..., 5, ...]}]
//!   }]
//! }
//! ```
//!
//! Units are metres in the Replica world frame (z up). `id` is stable for a node's lifetime and
//! unique within a scene (creation order); `class` indexes `object_classes`; `covariance` is
//! row-major (`covariance[r][c]`); `weight` is the node's merge weight under `options.weights`
//! (its number of sample points, or of detections); `points` are the sample points used for
//! evaluation, in order. `subject` and `object` are node ids; `counts` has `num_predicates`
//! votes and at least one is non-zero. `class_scores` (Kim's merger only): the node's summed
//! class probabilities, `num_object_classes` of them; `class` is then the class the published
//! evaluation ranks first (the largest score, ties to the higher index). Fields added after
//! version 1 was first written (`merger`, `predicted_filter`, `keyframes`, `frame_count`,
//! `keyframe_count`, `class_scores`) may be absent; they then take the values of a run without
//! them (gaussian, published, no keyframe selection, 0, 0, none). The predicted predicate of an edge is its majority vote
//! (ties to the higher predicate index, as the published evaluation ranks them).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// The value of the `format` field.
pub const FORMAT: &str = "replica-ssg-fross-predictions";

/// The version written.
pub const VERSION: u32 = 1;

/// Errors reading or writing a predictions file.
#[derive(Debug, thiserror::Error)]
pub enum PredictionsError {
    /// The file could not be read or written.
    #[error("{path}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The file is not valid JSON of this format.
    #[error(transparent)]
    Json(#[from] crate::error::JsonError),
    /// The JSON is well formed but inconsistent.
    #[error("{path}: {place}: expected {expected}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// JSON path of the offending value.
        place: String,
        /// What was expected there.
        expected: String,
    },
}

/// The run options recorded in the file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PredictionOptions {
    /// Hellinger distance threshold of merging.
    pub hellinger_threshold: f64,
    /// `"published"` or `"exact"`.
    pub jacobian: String,
    /// `"points"` or `"detections"`.
    pub weights: String,
    /// `"real"` or `"published"`.
    pub sample_count: String,
    /// `"published"` or `"fixed"` (a lone merge candidate in slot 0).
    pub lone_slot_zero: String,
    /// Smallest object score kept, for predicted 2D scene graphs.
    pub object_threshold: f64,
    /// Relationships kept per frame, for predicted 2D scene graphs.
    pub top_k_relationships: usize,
    /// `"gaussian"` (FROSS) or `"kim"` (Kim et al. 2019).
    #[serde(default = "default_merger")]
    pub merger: String,
    /// `"published"` or `"triplets"`: the filter of predicted 2D scene graphs.
    #[serde(default = "default_filter")]
    pub predicted_filter: String,
    /// The keyframe selection.
    #[serde(default)]
    pub keyframes: KeyframeRecord,
}

fn default_merger() -> String {
    "gaussian".into()
}

fn default_filter() -> String {
    "published".into()
}

/// The keyframe selection of a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KeyframeRecord {
    /// `"none"`, `"periodic"`, `"spatial"` or `"dynamic"`.
    pub strategy: String,
    /// Periodic interval.
    pub interval: usize,
    /// Translation threshold, metres.
    pub translation: f64,
    /// Rotation threshold, radians.
    pub rotation: f64,
    /// Class-histogram IoU threshold.
    pub iou_threshold: f64,
    /// `"published"` or `"fixed"`.
    pub mode: String,
}

impl Default for KeyframeRecord {
    fn default() -> Self {
        Self {
            strategy: "none".into(),
            interval: 1,
            translation: 0.01,
            rotation: 0.017,
            iou_threshold: 0.2,
            mode: "published".into(),
        }
    }
}

/// One node of a predicted 3D scene graph.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PredictedNode {
    /// Stable id, unique within the scene.
    pub id: u64,
    /// Class index into `object_classes`.
    pub class: u32,
    /// Mean, in metres.
    pub mean: [f64; 3],
    /// Covariance, row-major, in square metres.
    pub covariance: [[f64; 3]; 3],
    /// Merge weight under the run's weight mode.
    pub weight: f64,
    /// Number of detections merged into the node.
    pub detections: u64,
    /// Sample points, in metres.
    pub points: Vec<[f64; 3]>,
    /// Summed class probabilities (Kim's merger only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub class_scores: Option<Vec<f64>>,
}

/// One edge: an ordered pair of nodes with its votes per predicate.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct PredictedEdge {
    /// Id of the subject node.
    pub subject: u64,
    /// Id of the object node.
    pub object: u64,
    /// Votes per predicate (`num_predicates` of them).
    pub counts: Vec<u32>,
}

impl PredictedEdge {
    /// The majority vote, ties to the higher predicate index; `None` if every count is 0.
    #[must_use]
    pub fn top_predicate(&self) -> Option<u32> {
        majority_vote(&self.counts).map(|(index, _)| index)
    }
}

/// The winning predicate of a vote vector and its count: the most votes, ties to the higher
/// predicate index (the rank order of the published evaluation); `None` when every count is 0.
#[must_use]
pub fn majority_vote(counts: &[u32]) -> Option<(u32, u32)> {
    let mut best: Option<(usize, u32)> = None;
    for (index, &count) in counts.iter().enumerate() {
        if count > 0 && best.is_none_or(|(_, c)| count >= c) {
            best = Some((index, count));
        }
    }
    best.and_then(|(index, count)| Some((u32::try_from(index).ok()?, count)))
}

/// The predicted 3D scene graph of one scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScenePredictions {
    /// Scene name.
    pub scene: String,
    /// Frames processed.
    pub frames: u64,
    /// Nodes, in slot order.
    pub nodes: Vec<PredictedNode>,
    /// Edges, by subject then object slot.
    pub edges: Vec<PredictedEdge>,
}

/// A whole predictions file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Predictions {
    /// Always [`FORMAT`].
    pub format: String,
    /// Format version ([`VERSION`]).
    pub version: u32,
    /// The split.
    pub split: String,
    /// `"gt-2dsg"` or `"predictions"`.
    pub input: String,
    /// `"gt"` or `"slam"`.
    pub poses: String,
    /// The run options.
    pub options: PredictionOptions,
    /// Length of `object_classes`.
    pub num_object_classes: usize,
    /// Length of `predicates`.
    pub num_predicates: usize,
    /// Object class names.
    pub object_classes: Vec<String>,
    /// Predicate names.
    pub predicates: Vec<String>,
    /// Frames seen (every frame given to the keyframe selection).
    #[serde(default)]
    pub frame_count: u64,
    /// Frames merged (keyframes).
    #[serde(default)]
    pub keyframe_count: u64,
    /// Scenes in run order.
    pub scenes: Vec<ScenePredictions>,
}

impl Predictions {
    /// Checks the invariants documented in the module doc: format, class and predicate indices,
    /// count vector lengths, edge ends naming nodes of the scene, unique ids.
    ///
    /// # Errors
    /// [`PredictionsError::Invalid`] naming the first offending value.
    pub fn validate(&self, path: &Path) -> Result<(), PredictionsError> {
        let invalid = |place: String, expected: String| PredictionsError::Invalid {
            path: path.to_path_buf(),
            place,
            expected,
        };
        if self.format != FORMAT {
            return Err(invalid("format".into(), format!("\"{FORMAT}\"")));
        }
        if self.version != VERSION {
            return Err(invalid(
                "version".into(),
                format!(
                    "{VERSION} (the version this toolkit reads), found {}",
                    self.version
                ),
            ));
        }
        if crate::Split::from_name(&self.split).is_none() {
            return Err(invalid(
                "split".into(),
                format!("\"train\", \"val\" or \"test\", found {:?}", self.split),
            ));
        }
        for (field, value) in [
            (
                "options.hellinger_threshold",
                self.options.hellinger_threshold,
            ),
            ("options.object_threshold", self.options.object_threshold),
        ] {
            if !value.is_finite() {
                return Err(invalid(field.into(), "a finite number".into()));
            }
        }
        if self.object_classes.len() != self.num_object_classes {
            return Err(invalid(
                "object_classes".into(),
                format!("{} names (num_object_classes)", self.num_object_classes),
            ));
        }
        if self.predicates.len() != self.num_predicates {
            return Err(invalid(
                "predicates".into(),
                format!("{} names (num_predicates)", self.num_predicates),
            ));
        }
        for (s, scene) in self.scenes.iter().enumerate() {
            let mut ids = std::collections::HashSet::with_capacity(scene.nodes.len());
            for (n, node) in scene.nodes.iter().enumerate() {
                if node.class as usize >= self.num_object_classes {
                    return Err(invalid(
                        format!("scenes[{s}].nodes[{n}].class"),
                        format!("an index below {}", self.num_object_classes),
                    ));
                }
                let finite = node
                    .mean
                    .iter()
                    .chain(node.covariance.iter().flatten())
                    .chain(std::iter::once(&node.weight))
                    .chain(node.points.iter().flatten())
                    .all(|v| v.is_finite());
                if !finite {
                    return Err(invalid(
                        format!("scenes[{s}].nodes[{n}]"),
                        "finite numbers in mean, covariance, weight and points".into(),
                    ));
                }
                if let Some(scores) = &node.class_scores
                    && scores.len() != self.num_object_classes
                {
                    return Err(invalid(
                        format!("scenes[{s}].nodes[{n}].class_scores"),
                        format!("{} scores (num_object_classes)", self.num_object_classes),
                    ));
                }
                if !ids.insert(node.id) {
                    return Err(invalid(
                        format!("scenes[{s}].nodes[{n}].id"),
                        "an id unique within the scene".into(),
                    ));
                }
            }
            for (e, edge) in scene.edges.iter().enumerate() {
                if edge.counts.len() != self.num_predicates {
                    return Err(invalid(
                        format!("scenes[{s}].edges[{e}].counts"),
                        format!("{} counts (num_predicates)", self.num_predicates),
                    ));
                }
                for (field, id) in [("subject", edge.subject), ("object", edge.object)] {
                    if !ids.contains(&id) {
                        return Err(invalid(
                            format!("scenes[{s}].edges[{e}].{field}"),
                            "the id of a node of the scene".into(),
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// Reads and validates a predictions file.
    ///
    /// # Errors
    /// [`PredictionsError`] naming the file and the place.
    pub fn read(path: &Path) -> Result<Self, PredictionsError> {
        let bytes = std::fs::read(path).map_err(|source| PredictionsError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let predictions: Self =
            serde_json::from_slice(&bytes).map_err(|e| crate::error::JsonError::new(path, &e))?;
        predictions.validate(path)?;
        Ok(predictions)
    }

    /// Checks that the file was made for the split a command runs on.
    ///
    /// # Errors
    /// [`PredictionsError::Invalid`] at `split` when it names another split.
    pub fn check_split(&self, split: crate::Split, path: &Path) -> Result<(), PredictionsError> {
        if crate::Split::from_name(&self.split) == Some(split) {
            return Ok(());
        }
        Err(PredictionsError::Invalid {
            path: path.to_path_buf(),
            place: "split".into(),
            expected: format!(
                "{:?} (the split asked for), found {:?}",
                split.short_name(),
                self.split
            ),
        })
    }

    /// The file's bytes (compact JSON, deterministic). Does not validate: a NaN becomes `null`
    /// (use [`Self::write`], which refuses it).
    ///
    /// # Errors
    /// Only if serialisation fails.
    pub fn to_json_bytes(&self) -> Result<Vec<u8>, serde_json::Error> {
        let mut bytes = serde_json::to_vec(self)?;
        bytes.push(b'\n');
        Ok(bytes)
    }

    /// Writes the file atomically (a temporary file in the same folder, then renamed).
    ///
    /// # Errors
    /// [`PredictionsError`] naming the file.
    pub fn write(&self, path: &Path) -> Result<(), PredictionsError> {
        let io = |source: std::io::Error| PredictionsError::Io {
            path: path.to_path_buf(),
            source,
        };
        // What is written here is always what `read` accepts: serde would write a NaN as
        // `null`, which no reader takes.
        self.validate(path)?;
        let bytes = self
            .to_json_bytes()
            .map_err(|e| PredictionsError::Invalid {
                path: path.to_path_buf(),
                place: "(serialisation)".into(),
                expected: format!("serialisable values ({e})"),
            })?;
        crate::io::write_durable_with(path, |out| out.write_all(&bytes)).map_err(io)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Predictions {
        Predictions {
            format: FORMAT.into(),
            version: VERSION,
            split: "test".into(),
            input: "gt-2dsg".into(),
            poses: "gt".into(),
            options: PredictionOptions {
                hellinger_threshold: 0.85,
                jacobian: "published".into(),
                weights: "points".into(),
                sample_count: "real".into(),
                lone_slot_zero: "published".into(),
                object_threshold: 0.7,
                top_k_relationships: 10,
                merger: "gaussian".into(),
                predicted_filter: "published".into(),
                keyframes: KeyframeRecord::default(),
            },
            frame_count: 2,
            keyframe_count: 2,
            num_object_classes: 2,
            num_predicates: 3,
            object_classes: vec!["chair".into(), "table".into()],
            predicates: vec!["near".into(), "on".into(), "under".into()],
            scenes: vec![ScenePredictions {
                scene: "room_0".into(),
                frames: 2,
                nodes: vec![
                    PredictedNode {
                        id: 4,
                        class: 0,
                        mean: [0.1, 0.2, 0.30000000000000004],
                        covariance: [[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 3.0]],
                        weight: 1.0,
                        detections: 1,
                        points: vec![[0.1, 0.2, 0.3]],
                        class_scores: Some(vec![0.75, 0.25]),
                    },
                    PredictedNode {
                        id: 7,
                        class: 1,
                        mean: [1.0, 2.0, 3.0],
                        covariance: [[1.0, 0.5, 0.0], [0.5, 2.0, 0.0], [0.0, 0.0, 3.0]],
                        weight: 0.0,
                        detections: 2,
                        points: Vec::new(),
                        class_scores: None,
                    },
                ],
                edges: vec![PredictedEdge {
                    subject: 4,
                    object: 7,
                    counts: vec![2, 2, 1],
                }],
            }],
        }
    }

    #[test]
    fn round_trip_is_exact_and_deterministic() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("predictions.json");
        let p = sample();
        p.write(&path).expect("write");
        let back = Predictions::read(&path).expect("read");
        assert_eq!(back, p);
        assert_eq!(
            std::fs::read(&path).expect("bytes"),
            p.to_json_bytes().expect("json")
        );
        // Majority vote ties to the higher predicate.
        assert_eq!(p.scenes[0].edges[0].top_predicate(), Some(1));
    }

    #[test]
    fn the_writer_refuses_what_the_reader_would_refuse() {
        // serde writes a NaN as `null`: `fross` wrote such files and `eval` refused them.
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("p.json");
        let mut p = sample();
        p.scenes[0].nodes[1].points.push([0.0, f64::NAN, 0.0]);
        let message = p.write(&path).expect_err("nan").to_string();
        assert!(message.contains("scenes[0].nodes[1]"), "{message}");
        assert!(!path.exists(), "nothing may be written");
        let mut p = sample();
        p.scenes[0].nodes[0].class = 2;
        assert!(p.write(&path).is_err());
        let mut p = sample();
        p.scenes[0].nodes[0].covariance[1][2] = f64::INFINITY;
        assert!(p.write(&path).is_err());
        // And a file of another version or an unknown split is refused with the field named.
        let mut p = sample();
        p.version = 2;
        std::fs::write(&path, p.to_json_bytes().expect("json")).expect("write");
        let message = Predictions::read(&path).expect_err("version").to_string();
        assert!(message.contains("version"), "{message}");
        let mut p = sample();
        p.split = "dev".into();
        std::fs::write(&path, p.to_json_bytes().expect("json")).expect("write");
        let message = Predictions::read(&path).expect_err("split").to_string();
        assert!(message.contains("split"), "{message}");
        let p = sample();
        assert!(p.check_split(crate::Split::Test, &path).is_ok());
        assert!(p.check_split(crate::Split::Validation, &path).is_err());
    }

    #[test]
    fn invalid_files_name_the_place() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("p.json");
        let mut p = sample();
        p.scenes[0].edges[0].object = 99;
        std::fs::write(&path, p.to_json_bytes().expect("json")).expect("write");
        let message = Predictions::read(&path).expect_err("bad edge").to_string();
        assert!(message.contains("scenes[0].edges[0].object"), "{message}");
        assert!(message.contains("p.json"), "{message}");

        let mut p = sample();
        p.scenes[0].nodes[1].class = 2;
        std::fs::write(&path, p.to_json_bytes().expect("json")).expect("write");
        let message = Predictions::read(&path).expect_err("bad class").to_string();
        assert!(message.contains("scenes[0].nodes[1].class"), "{message}");

        std::fs::write(&path, b"{\"format\": 3}").expect("write");
        let message = Predictions::read(&path).expect_err("bad json").to_string();
        assert!(message.contains("line 1"), "{message}");
    }
}
