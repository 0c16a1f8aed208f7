//! The FROSS layer: FROSS's 3D scene graph of the open scene and its evaluation against the
//! scene's annotation, so that the labeller sees where FROSS fails.
//!
//! The graph comes from a run of FROSS on the scene's rendered sequence with its ground-truth 2D
//! scene graphs (the published settings, every frame with a 2D scene graph merged, as
//! `replica-ssg fross --gt-2dsg` does by default), in a background thread with progress, or from
//! a predictions file. The run uses the same pieces as the command: `schema::frames` (the
//! `2DSG/` join and the checked depth), `fross::lift::gt_frame_input`, `SceneGraph::update`,
//! `fross::output::gaussian_predictions`. The evaluation is `fross::eval` (the `eval` command's
//! matching and recalls) on the annotation as it is now (edits included), with the reason of
//! every missed relationship (`fross::eval::explain`).

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::thread::JoinHandle;

pub use fross::eval::{Diagnosis, EvalReport, ObjectResult, TripletResult};

use fross::eval::{GtScene, MatchOptions, PredictedScene};
use fross::graph::FrossError;
use fross::{DepthImage, Frame, FrossOptions, SceneGraph};
use schema::predictions::{Predictions, PredictionsError, ScenePredictions};
use schema::sequence::{SequenceInfo, read_pose_txt};
use schema::{
    ClassMapping, DatasetLayout, FrameFile, ObjectsFile, Relationship, SceneList, SchemaError,
    Split,
};

/// Why the layer has no graph or no evaluation.
#[derive(Debug, thiserror::Error)]
pub enum LayerError {
    /// A dataset file is missing or malformed.
    #[error(transparent)]
    File(#[from] SchemaError),
    /// No split file lists the scene, so there is no `2DSG/<split>.json` for it.
    #[error(
        "scene {scene:?} is in no split file of {root:?} (ReplicaSSG/*_scans.txt): its 2D scene graphs are in 2DSG/<split>.json"
    )]
    NotInSplit {
        /// The scene.
        scene: String,
        /// The dataset root.
        root: PathBuf,
    },
    /// The split's 2D scene graphs have no frame of the scene.
    #[error("{path:?} has no frame of scene {scene:?}: render it and run export-2dsg first")]
    NoFrames {
        /// The scene.
        scene: String,
        /// The COCO file.
        path: PathBuf,
    },
    /// The predictions file is unreadable or malformed.
    #[error(transparent)]
    Predictions(#[from] PredictionsError),
    /// FROSS refused a frame.
    #[error("FROSS on frame {frame} of {scene:?}")]
    Fross {
        /// The scene.
        scene: String,
        /// The frame.
        frame: u32,
        /// What FROSS said.
        source: FrossError,
    },
    /// The predictions file has no graph of the scene.
    #[error("{path:?} has no scene {scene:?} (its scenes: {known})")]
    NotInPredictions {
        /// The scene.
        scene: String,
        /// The file.
        path: PathBuf,
        /// The scenes it has.
        known: String,
    },
    /// The scene is not in `objects.json`.
    #[error("objects.json has no scan {0:?}: nothing to evaluate against")]
    NoObjects(String),
    /// The run was cancelled.
    #[error("cancelled")]
    Cancelled,
    /// The background thread died.
    #[error("the FROSS thread panicked")]
    Panicked,
}

/// A scene graph shown by the layer.
#[derive(Clone, Debug, PartialEq)]
pub struct LayerGraph {
    /// The scene's nodes (Gaussians) and edges (votes).
    pub predictions: ScenePredictions,
    /// Object class names (the predictions' classes).
    pub classes: Vec<String>,
    /// Predicate names.
    pub predicates: Vec<String>,
    /// Where it comes from, for the panel.
    pub source: String,
}

impl LayerGraph {
    /// The name of a class index.
    #[must_use]
    pub fn class_name(&self, class: u32) -> &str {
        self.classes.get(class as usize).map_or("?", String::as_str)
    }

    /// The name of a predicate index.
    #[must_use]
    pub fn predicate_name(&self, predicate: u32) -> &str {
        self.predicates
            .get(predicate as usize)
            .map_or("?", String::as_str)
    }
}

/// Progress of a run, shared with its thread.
#[derive(Debug, Default)]
pub struct Progress {
    /// Frames merged.
    pub done: AtomicUsize,
    /// Frames to merge (0 until the inputs are read).
    pub total: AtomicUsize,
    /// Set to stop the run after the current frame.
    pub cancel: AtomicBool,
}

/// The split whose split file lists `scene` (test, then validation, then train).
///
/// # Errors
/// A malformed split file, or [`LayerError::NotInSplit`].
pub fn split_of(layout: &DatasetLayout, scene: &str) -> Result<Split, LayerError> {
    for split in [Split::Test, Split::Validation, Split::Train] {
        let path = layout.split_file(split);
        if !path.exists() {
            continue;
        }
        if SceneList::read(&path)?.scenes.iter().any(|s| s == scene) {
            return Ok(split);
        }
    }
    Err(LayerError::NotInSplit {
        scene: scene.to_owned(),
        root: layout.root().to_owned(),
    })
}

/// Runs FROSS (the published settings) on the rendered sequence of `scene` with its ground-truth
/// 2D scene graphs, frame by frame in index order, counting frames in `progress`.
///
/// # Errors
/// Missing or malformed files (named), a frame FROSS refuses, or a cancel.
pub fn run_gt_fross(
    layout: &DatasetLayout,
    scene: &str,
    mapping: &ClassMapping,
    progress: &Progress,
) -> Result<LayerGraph, LayerError> {
    let split = split_of(layout, scene)?;
    let coco = layout.coco_json(split);
    let mut by_scene = schema::frames::read_gt_frames(&coco, &layout.rel_json(), split)?;
    let frames = by_scene
        .remove(scene)
        .filter(|f| !f.is_empty())
        .ok_or_else(|| LayerError::NoFrames {
            scene: scene.to_owned(),
            path: coco.clone(),
        })?;
    progress.total.store(frames.len(), Ordering::Relaxed);
    let info_path = layout.info_txt(scene);
    let info = SequenceInfo::read(&info_path)?;
    let intrinsics = info.depth;
    let mut graph = SceneGraph::new(FrossOptions {
        num_predicates: mapping.vg_predicates().len(),
        ..FrossOptions::default()
    });
    let mut depth = Vec::new();
    for f in &frames {
        if progress.cancel.load(Ordering::Relaxed) {
            return Err(LayerError::Cancelled);
        }
        let index = f.frame as usize;
        let pose = read_pose_txt(&layout.frame_file(scene, index, FrameFile::Pose))?;
        let depth_path = layout.frame_file(scene, index, FrameFile::DepthPgm);
        schema::frames::read_depth_meters(&depth_path, &info, &info_path, &mut depth)?;
        let (objects, relationships) = fross::lift::gt_frame_input(f);
        let frame = Frame {
            objects: &objects,
            relationships: &relationships,
            depth: DepthImage {
                width: intrinsics.width,
                height: intrinsics.height,
                depth_meters: &depth,
            },
            pose,
            intrinsics,
        };
        graph.update(&frame).map_err(|source| LayerError::Fross {
            scene: scene.to_owned(),
            frame: f.frame,
            source,
        })?;
        progress.done.fetch_add(1, Ordering::Relaxed);
    }
    Ok(LayerGraph {
        predictions: fross::output::gaussian_predictions(scene, &graph),
        classes: mapping.vg_classes().to_vec(),
        predicates: mapping.vg_predicates().to_vec(),
        source: format!(
            "FROSS on {} frames ({}, ground-truth 2D scene graphs)",
            frames.len(),
            split.short_name()
        ),
    })
}

/// The graph of `scene` in a predictions file (`replica-ssg fross --out`).
///
/// # Errors
/// An unreadable or malformed file, or one without the scene.
pub fn load_predictions(path: &Path, scene: &str) -> Result<LayerGraph, LayerError> {
    let predictions = Predictions::read(path)?;
    let known = predictions
        .scenes
        .iter()
        .map(|s| s.scene.as_str())
        .collect::<Vec<_>>()
        .join(", ");
    let Some(found) = predictions.scenes.iter().find(|s| s.scene == scene) else {
        return Err(LayerError::NotInPredictions {
            scene: scene.to_owned(),
            path: path.to_owned(),
            known,
        });
    };
    Ok(LayerGraph {
        predictions: found.clone(),
        classes: predictions.object_classes.clone(),
        predicates: predictions.predicates.clone(),
        source: format!("{}", path.display()),
    })
}

/// A run in a background thread.
#[derive(Debug)]
pub struct BackgroundRun {
    /// Its progress.
    pub progress: Arc<Progress>,
    handle: Option<JoinHandle<Result<LayerGraph, LayerError>>>,
}

impl BackgroundRun {
    /// Starts [`run_gt_fross`] on `scene` of `root` in a thread.
    #[must_use]
    pub fn start(root: &Path, scene: &str, mapping: ClassMapping) -> Self {
        let progress = Arc::new(Progress::default());
        let (layout, scene) = (DatasetLayout::new(root), scene.to_owned());
        let shared = Arc::clone(&progress);
        let handle = std::thread::spawn(move || run_gt_fross(&layout, &scene, &mapping, &shared));
        Self {
            progress,
            handle: Some(handle),
        }
    }

    /// Frames done and to do.
    #[must_use]
    pub fn counts(&self) -> (usize, usize) {
        (
            self.progress.done.load(Ordering::Relaxed),
            self.progress.total.load(Ordering::Relaxed),
        )
    }

    /// Asks the thread to stop after its current frame.
    pub fn cancel(&self) {
        self.progress.cancel.store(true, Ordering::Relaxed);
    }

    /// The result once the thread has finished (once).
    pub fn poll(&mut self) -> Option<Result<LayerGraph, LayerError>> {
        if !self.handle.as_ref()?.is_finished() {
            return None;
        }
        let handle = self.handle.take()?;
        Some(handle.join().unwrap_or(Err(LayerError::Panicked)))
    }

    /// Waits for the result.
    pub fn wait(&mut self) -> Option<Result<LayerGraph, LayerError>> {
        let handle = self.handle.take()?;
        Some(handle.join().unwrap_or(Err(LayerError::Panicked)))
    }
}

/// The evaluation of the layer's graph against the scene's annotation.
#[derive(Clone, Debug, PartialEq)]
pub struct LayerEvaluation {
    /// Per ground-truth object and triplet (`report.triplets` in annotation order).
    pub report: EvalReport,
    /// Why each triplet of `report.triplets` is missed (or [`Diagnosis::Recalled`]).
    pub diagnoses: Vec<Diagnosis>,
}

impl LayerEvaluation {
    /// The matched node (index into the predictions' nodes) of a ground-truth object.
    #[must_use]
    pub fn node_of(&self, id: u32) -> Option<usize> {
        self.report.objects.iter().find(|o| o.id == id)?.node
    }

    /// Whether instance `id` is an evaluated ground-truth object, and matched.
    #[must_use]
    pub fn matched(&self, id: u32) -> Option<bool> {
        let o = self.report.objects.iter().find(|o| o.id == id)?;
        Some(o.node.is_some())
    }
}

/// Evaluates `graph` against `scene`'s annotation: `objects.json`'s objects mapped through
/// `mapping`, `relationships`, and the points of the scene's instance cloud (`points`,
/// `point_ids`) as `eval` does (docs/fross-spec.md section 4).
///
/// # Errors
/// [`LayerError::NoObjects`] when `objects.json` lacks the scene.
pub fn evaluate(
    scene: &str,
    mapping: &ClassMapping,
    objects: &ObjectsFile,
    relationships: &[Relationship],
    cloud: &(Vec<[f64; 3]>, Vec<u32>),
    graph: &LayerGraph,
) -> Result<LayerEvaluation, LayerError> {
    let scan = objects
        .scan(scene)
        .ok_or_else(|| LayerError::NoObjects(scene.to_owned()))?;
    let gt = GtScene::from_annotations(scene, mapping, scan, relationships, &cloud.0, &cloud.1);
    let predicted = PredictedScene::from_predictions(&graph.predictions);
    let options = MatchOptions::default();
    let (_, diagnoses) = fross::eval::explain_scene(&gt, &predicted, &options);
    let pairs = [(gt, predicted)];
    let report = fross::eval::evaluate(&pairs, &options, mapping.vg_classes().len() as u32);
    Ok(LayerEvaluation { report, diagnoses })
}

/// Reads a scene's instance cloud (`data/<scene>/labels.instances.annotated.v2.ply`): points
/// widened to f64 and their `objectId`s.
///
/// # Errors
/// A missing or malformed file.
pub fn read_cloud(
    layout: &DatasetLayout,
    scene: &str,
) -> Result<(Vec<[f64; 3]>, Vec<u32>), LayerError> {
    let cloud = schema::instance_cloud::InstanceCloud::read(&layout.instance_cloud_ply(scene))?;
    Ok(cloud
        .points
        .iter()
        .map(|p| (p.position.as_dvec3().to_array(), u32::from(p.object_id)))
        .unzip())
}

/// Everything the layer shows and remembers for the open scene.
#[derive(Debug, Default)]
pub struct FrossLayer {
    /// A run under way.
    pub run: Option<BackgroundRun>,
    /// The graph shown.
    pub graph: Option<LayerGraph>,
    /// Its evaluation (or why there is none).
    pub evaluation: Option<Result<LayerEvaluation, String>>,
    /// The relationships the evaluation was computed for (re-evaluated when they change).
    evaluated_for: Option<Vec<Relationship>>,
    /// The instance cloud, read once per scene.
    cloud: Option<(Vec<[f64; 3]>, Vec<u32>)>,
    /// The last error (run or load).
    pub error: Option<String>,
    /// Path typed in the panel.
    pub predictions_path: String,
    /// Draw the ellipsoids.
    pub show_nodes: bool,
    /// Draw the edges.
    pub show_edges: bool,
    /// Colour the ground truth by the evaluation.
    pub show_truth: bool,
    /// The selected ground-truth triplet (index into the evaluation's triplets).
    pub selected_triplet: Option<usize>,
}

impl FrossLayer {
    /// A layer with everything drawn.
    #[must_use]
    pub fn new() -> Self {
        Self {
            show_nodes: true,
            show_edges: true,
            show_truth: true,
            ..Self::default()
        }
    }

    /// Shows `graph` (dropping the old evaluation).
    pub fn set_graph(&mut self, graph: LayerGraph) {
        self.graph = Some(graph);
        self.evaluation = None;
        self.evaluated_for = None;
        self.selected_triplet = None;
        self.error = None;
    }

    /// Collects a finished run; returns whether something changed.
    pub fn poll(&mut self) -> bool {
        let Some(result) = self.run.as_mut().and_then(BackgroundRun::poll) else {
            return false;
        };
        self.run = None;
        match result {
            Ok(graph) => self.set_graph(graph),
            Err(e) => self.error = Some(crate::error_chain(&e)),
        }
        true
    }

    /// Re-evaluates when there is a graph and the relationships changed since the last
    /// evaluation (or there is none yet).
    pub fn refresh_evaluation(
        &mut self,
        layout: &DatasetLayout,
        scene: &str,
        mapping: &ClassMapping,
        objects: Option<&ObjectsFile>,
        relationships: &[Relationship],
    ) {
        let Some(graph) = &self.graph else {
            return;
        };
        if self.evaluated_for.as_deref() == Some(relationships) {
            return;
        }
        self.evaluated_for = Some(relationships.to_vec());
        let result = (|| -> Result<LayerEvaluation, LayerError> {
            let objects = objects.ok_or_else(|| LayerError::NoObjects(scene.to_owned()))?;
            if self.cloud.is_none() {
                self.cloud = Some(read_cloud(layout, scene)?);
            }
            let cloud = self.cloud.as_ref().ok_or(LayerError::Panicked)?;
            evaluate(scene, mapping, objects, relationships, cloud, graph)
        })();
        if self
            .selected_triplet
            .is_some_and(|i| result.as_ref().map_or(true, |e| i >= e.diagnoses.len()))
        {
            self.selected_triplet = None;
        }
        self.evaluation = Some(result.map_err(|e| crate::error_chain(&e)));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use schema::{InstanceId, PredicateIndex};

    fn dataset() -> tempfile::TempDir {
        let dir = tempfile::tempdir().expect("temp dir");
        let mapping = crate::testing::published_mapping_json().expect("the published mapping");
        crate::testing::write_tiny_dataset(dir.path(), &mapping).expect("tiny dataset");
        crate::testing::write_tiny_sequence(dir.path()).expect("tiny sequence");
        dir
    }

    fn relationship(s: u32, predicate: &str, o: u32, mapping: &ClassMapping) -> Relationship {
        Relationship {
            subject: InstanceId(s),
            object: InstanceId(o),
            predicate_index: mapping
                .predicate_index(predicate)
                .unwrap_or(PredicateIndex(0)),
            predicate: predicate.to_owned(),
        }
    }

    #[test]
    fn a_background_run_lifts_the_boxes_and_the_evaluation_says_why_relationships_are_missed() {
        let dir = dataset();
        let layout = DatasetLayout::new(dir.path());
        let mapping = ClassMapping::read(&layout.mapping_json()).expect("mapping");
        let mut run = BackgroundRun::start(dir.path(), "tiny", mapping.clone());
        let graph = run.wait().expect("a result").expect("FROSS runs");
        assert_eq!(run.counts(), (3, 3));
        let p = &graph.predictions;
        // Three identical frames: two nodes (table, chair), one edge with three `near` votes.
        assert_eq!(p.nodes.len(), 2, "{p:?}");
        assert_eq!(p.edges.len(), 1);
        let near = mapping.predicate_index("near").map(|i| i.0).unwrap_or(0);
        assert_eq!(p.edges[0].counts[near], 3);
        // The table's box centre (16, 24) at 2 m: camera (-1, 0, 2), world (2, 1, 0) for a
        // camera at the origin looking along +x (right = -y, down = -z).
        let table = p
            .nodes
            .iter()
            .find(|n| graph.class_name(n.class) == "table")
            .expect("a table node");
        let mean = glam::DVec3::from_array(table.mean);
        assert!(
            (mean - glam::DVec3::new(2.0, 1.0, 0.0)).length() < 0.1,
            "{mean}"
        );

        let objects = ObjectsFile::read(&layout.objects_json()).expect("objects");
        let relationships = [
            relationship(1, "near", 3, &mapping),
            relationship(3, "near", 1, &mapping),
            relationship(2, "on", 1, &mapping),
        ];
        let cloud = read_cloud(&layout, "tiny").expect("cloud");
        let e = evaluate("tiny", &mapping, &objects, &relationships, &cloud, &graph)
            .expect("evaluates");
        assert_eq!(e.matched(1), Some(true));
        assert_eq!(e.matched(3), Some(true));
        assert_eq!(e.matched(2), Some(false));
        assert!(e.diagnoses[0].is_recalled());
        assert!(matches!(
            e.diagnoses[1],
            Diagnosis::EdgeMissing {
                reverse_exists: true,
                ..
            }
        ));
        assert_eq!(
            e.diagnoses[2],
            Diagnosis::SubjectUnmatched { dominant: None }
        );
    }

    #[test]
    fn missing_inputs_are_named() {
        let dir = dataset();
        let layout = DatasetLayout::new(dir.path());
        let mapping = ClassMapping::read(&layout.mapping_json()).expect("mapping");
        let e = run_gt_fross(&layout, "other", &mapping, &Progress::default())
            .expect_err("other is in no split");
        assert!(
            e.to_string().contains("\"other\" is in no split file"),
            "{e}"
        );
        let path = dir.path().join("nothing.json");
        let e = load_predictions(&path, "tiny").expect_err("no file");
        assert!(crate::error_chain(&e).contains("nothing.json"), "{e}");
    }
}
