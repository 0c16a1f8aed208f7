//! `replica-ssg fross`: runs FROSS online over every frame of a split's scenes and writes the 3D
//! scene graph predictions (`schema::predictions`).
//!
//! Input: ground-truth 2D scene graphs (`2DSG/<split>.json` + `rel.json`, with `--gt-2dsg`) or
//! predicted ones (a JSON Lines file, `schema::predicted_2dsg`, with `--predictions FILE`), plus
//! each frame's depth (`frame-XXXXXX.depth.pgm`) and pose (`frame-XXXXXX.pose.txt`, or
//! `frame-XXXXXX.slam.pose.txt` with `--slam-poses`). Scenes run in the split file's order,
//! frames in index order.

pub mod inputs;

use std::collections::HashMap;
use std::io::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use fross::{
    DepthImage, Frame, FrameObject, FrameRelationship, FrossOptions, JacobianMode, LoneSlotZero,
    SampleCountMode, SceneGraph, WeightMode,
};
use rayon::prelude::*;
use schema::predicted_2dsg::{self, Predicted2dsgFrame};
use schema::predictions::{
    self, PredictedEdge, PredictedNode, PredictionOptions, Predictions, ScenePredictions,
};
use schema::{DatasetLayout, Intrinsics, Pose, Split};

use crate::config::{ConfigError, SplitArg};

/// Frames whose files are read in parallel before they are processed in order.
const READ_BATCH: usize = 32;

/// `--jacobian`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum JacobianArg {
    /// The published implementation's `-x fx / z^2` with normalised `x`.
    #[value(name = "published")]
    Published,
    /// The exact derivative `-x fx / z`.
    #[value(name = "exact")]
    Exact,
}

impl From<JacobianArg> for JacobianMode {
    fn from(arg: JacobianArg) -> Self {
        match arg {
            JacobianArg::Published => Self::Published,
            JacobianArg::Exact => Self::Exact,
        }
    }
}

/// `--weights`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum WeightsArg {
    /// Number of sample points (the published code).
    #[value(name = "points")]
    Points,
    /// Number of detections (the paper).
    #[value(name = "detections")]
    Detections,
}

impl From<WeightsArg> for WeightMode {
    fn from(arg: WeightsArg) -> Self {
        match arg {
            WeightsArg::Points => Self::Points,
            WeightsArg::Detections => Self::Detections,
        }
    }
}

/// `--sample-count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SampleCountArg {
    /// The points each object actually produced.
    #[value(name = "real")]
    Real,
    /// The published code's predicted counts (reproduces its known bug; matches its outputs).
    #[value(name = "published")]
    Published,
}

impl From<SampleCountArg> for SampleCountMode {
    fn from(arg: SampleCountArg) -> Self {
        match arg {
            SampleCountArg::Real => Self::Real,
            SampleCountArg::Published => Self::Published,
        }
    }
}

/// `--lone-slot-zero`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum LoneSlotZeroArg {
    /// A node whose only candidate is in slot 0 does not merge (the published code's quirk).
    #[value(name = "published")]
    Published,
    /// That candidate is compared like any other.
    #[value(name = "fixed")]
    Fixed,
}

impl From<LoneSlotZeroArg> for LoneSlotZero {
    fn from(arg: LoneSlotZeroArg) -> Self {
        match arg {
            LoneSlotZeroArg::Published => Self::Published,
            LoneSlotZeroArg::Fixed => Self::Fixed,
        }
    }
}

/// Default of `--hellinger` (the paper's threshold).
pub const DEFAULT_HELLINGER: f64 = fross::graph::DEFAULT_HELLINGER_THRESHOLD;
/// Default of `--object-threshold` (the published code's detection threshold).
pub const DEFAULT_OBJECT_THRESHOLD: f64 = 0.7;
/// Default of `--top-k-relationships` (the published code's per-frame relationship count).
pub const DEFAULT_TOP_K_RELATIONSHIPS: usize = 10;

/// Arguments of `replica-ssg fross`.
#[derive(Debug, Clone, clap::Args)]
#[command(group(clap::ArgGroup::new("input").required(true).args(["gt_2dsg", "predictions"])))]
pub struct FrossArgs {
    /// Dataset root (holds `data/`, `ReplicaSSG/`, `2DSG/`).
    #[arg(long)]
    pub dataset: PathBuf,
    /// The split to run.
    #[arg(long, value_enum)]
    pub split: SplitArg,
    /// Use the ground-truth 2D scene graphs `2DSG/<split>.json` and `2DSG/rel.json`.
    #[arg(long)]
    pub gt_2dsg: bool,
    /// Use predicted 2D scene graphs from this JSON Lines file (one line per frame).
    #[arg(long)]
    pub predictions: Option<PathBuf>,
    /// Read poses from `frame-XXXXXX.slam.pose.txt` instead of `frame-XXXXXX.pose.txt`.
    #[arg(long)]
    pub slam_poses: bool,
    /// Hellinger distance threshold below which nodes merge.
    #[arg(long, default_value_t = DEFAULT_HELLINGER)]
    pub hellinger: f64,
    /// Jacobian of the covariance lifting.
    #[arg(long, value_enum, default_value_t = JacobianArg::Published)]
    pub jacobian: JacobianArg,
    /// Merge weights.
    #[arg(long, value_enum, default_value_t = WeightsArg::Points)]
    pub weights: WeightsArg,
    /// Sample point counts: `published` reproduces the published code's known bug, so that its
    /// outputs can be matched.
    #[arg(long, value_enum, default_value_t = SampleCountArg::Real)]
    pub sample_count: SampleCountArg,
    /// A node whose only merge candidate sits in slot 0: `published` skips the merge as the
    /// published code does (it tests the candidate index array `[0]` for truth), `fixed` does not.
    #[arg(long, value_enum, default_value_t = LoneSlotZeroArg::Published)]
    pub lone_slot_zero: LoneSlotZeroArg,
    /// Smallest class score of a predicted box that is kept (predicted input only).
    #[arg(long, default_value_t = DEFAULT_OBJECT_THRESHOLD)]
    pub object_threshold: f64,
    /// Relationships kept per predicted frame, best first (predicted input only).
    #[arg(long, default_value_t = DEFAULT_TOP_K_RELATIONSHIPS)]
    pub top_k_relationships: usize,
    /// The predictions file to write.
    #[arg(long)]
    pub out: PathBuf,
}

/// Where the 2D scene graphs of a FROSS run come from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum FrossInput {
    /// The ground-truth 2D scene graphs `2DSG/<split>.json` and `2DSG/rel.json`.
    Gt2dsg,
    /// Predicted 2D scene graphs, a JSON Lines file (`schema::predicted_2dsg`).
    Predictions(PathBuf),
}

/// What `replica-ssg fross` runs: the input, the split, the algorithm's options.
#[derive(Clone, Debug, PartialEq)]
pub struct FrossConfig {
    /// Dataset root (holds `data/`, `ReplicaSSG/`, `2DSG/`).
    pub dataset: PathBuf,
    /// The split to run.
    pub split: Split,
    /// The 2D scene graphs.
    pub input: FrossInput,
    /// Read poses from `frame-XXXXXX.slam.pose.txt` instead of `frame-XXXXXX.pose.txt`.
    pub slam_poses: bool,
    /// Hellinger distance threshold below which nodes merge (positive).
    pub hellinger: f64,
    /// Jacobian of the covariance lifting.
    pub jacobian: JacobianMode,
    /// Merge weights.
    pub weights: WeightMode,
    /// Sample point counts.
    pub sample_count: SampleCountMode,
    /// Whether a lone merge candidate in slot 0 counts.
    pub lone_slot_zero: LoneSlotZero,
    /// Smallest class score of a predicted box that is kept (predicted input only).
    pub object_threshold: f64,
    /// Relationships kept per predicted frame, best first (predicted input only).
    pub top_k_relationships: usize,
    /// The predictions file to write.
    pub out: PathBuf,
}

impl FrossConfig {
    /// The published settings on the ground-truth 2D scene graphs of the test split of
    /// `dataset`, writing `out`.
    #[must_use]
    pub fn new(dataset: impl Into<PathBuf>, out: impl Into<PathBuf>) -> Self {
        Self {
            dataset: dataset.into(),
            split: Split::Test,
            input: FrossInput::Gt2dsg,
            slam_poses: false,
            hellinger: DEFAULT_HELLINGER,
            jacobian: JacobianMode::Published,
            weights: WeightMode::Points,
            sample_count: SampleCountMode::Real,
            lone_slot_zero: LoneSlotZero::Published,
            object_threshold: DEFAULT_OBJECT_THRESHOLD,
            top_k_relationships: DEFAULT_TOP_K_RELATIONSHIPS,
            out: out.into(),
        }
    }

    /// Checks the Hellinger threshold.
    ///
    /// # Errors
    /// A threshold that is not a positive number.
    pub fn check(&self) -> Result<(), ConfigError> {
        if self.hellinger.is_finite() && self.hellinger > 0.0 {
            Ok(())
        } else {
            Err(ConfigError::new(
                "--hellinger",
                format!("a positive number, found {}", self.hellinger),
            ))
        }
    }

    /// The FROSS options this configuration selects, with `num_predicates` votes per edge.
    #[must_use]
    pub fn options(&self, num_predicates: usize) -> FrossOptions {
        FrossOptions {
            hellinger_threshold: self.hellinger,
            jacobian: self.jacobian,
            weights: self.weights,
            sample_count: self.sample_count,
            num_predicates,
            lone_slot_zero: self.lone_slot_zero,
        }
    }
}

impl TryFrom<FrossArgs> for FrossConfig {
    type Error = ConfigError;

    fn try_from(args: FrossArgs) -> Result<Self, ConfigError> {
        let input = match (args.gt_2dsg, args.predictions) {
            (false, Some(path)) => FrossInput::Predictions(path),
            (true, None) => FrossInput::Gt2dsg,
            _ => {
                return Err(ConfigError::new(
                    "--gt-2dsg / --predictions",
                    "exactly one of them",
                ));
            }
        };
        let config = Self {
            dataset: args.dataset,
            split: args.split.into(),
            input,
            slam_poses: args.slam_poses,
            hellinger: args.hellinger,
            jacobian: args.jacobian.into(),
            weights: args.weights.into(),
            sample_count: args.sample_count.into(),
            lone_slot_zero: args.lone_slot_zero.into(),
            object_threshold: args.object_threshold,
            top_k_relationships: args.top_k_relationships,
            out: args.out,
        };
        config.check()?;
        Ok(config)
    }
}

/// Per-frame timings and counts of a run.
#[derive(Clone, Debug, Default)]
pub struct RunSummary {
    /// Frames processed.
    pub frames: usize,
    /// Lifting time per frame, microseconds.
    pub lift_us: Vec<f64>,
    /// Merging time per frame, microseconds.
    pub merge_us: Vec<f64>,
    /// Nodes over all scenes at the end.
    pub nodes: usize,
    /// Edges over all scenes at the end.
    pub edges: usize,
    /// With `--slam-poses`: frames ORB-SLAM3 lost that `slam import --lost skip` left without a
    /// pose, so they were not fused (docs/slam.md section 5).
    pub slam_skipped: Option<usize>,
    /// With `--slam-poses`: lost frames fused with a held pose (`slam import --lost hold`).
    pub slam_held: usize,
}

/// One frame's 2D scene graph, as FROSS takes it.
struct InputFrame {
    frame: u32,
    objects: Vec<FrameObject>,
    relationships: Vec<FrameRelationship>,
}

/// Converts a predicted frame: boxes kept by score, triplets ranked by
/// `predicate score x subject score x object score`, the best `top_k` with a positive score kept.
fn predicted_frame(frame: &Predicted2dsgFrame, threshold: f64, top_k: usize) -> InputFrame {
    let mut index = vec![None; frame.boxes.len()];
    let mut objects = Vec::new();
    let mut scores = Vec::new();
    for (i, b) in frame.boxes.iter().enumerate() {
        let Some((class, score)) = b.best_class() else {
            continue;
        };
        if score < threshold {
            continue;
        }
        index[i] = Some(objects.len() as u32);
        objects.push(FrameObject::from_corners(class, b.corners));
        scores.push(score);
    }
    let mut triplets: Vec<(f64, FrameRelationship)> = Vec::new();
    for r in &frame.relationships {
        let (Some(Some(s)), Some(Some(o))) =
            (index.get(r.subject as usize), index.get(r.object as usize))
        else {
            continue;
        };
        let pair = scores[*s as usize] * scores[*o as usize];
        for (p, &score) in r.scores.iter().enumerate() {
            if score.is_nan() || score <= 0.0 {
                continue; // a zero (or NaN) score never votes
            }
            triplets.push((
                score * pair,
                FrameRelationship {
                    subject: *s,
                    object: *o,
                    predicate: p as u32,
                },
            ));
        }
    }
    // Stable: ties keep line order, then predicate order.
    triplets.sort_by(|a, b| b.0.total_cmp(&a.0));
    triplets.truncate(top_k);
    InputFrame {
        frame: frame.frame,
        objects,
        relationships: triplets.into_iter().map(|(_, r)| r).collect(),
    }
}

fn gt_frames(frames: &[inputs::GtFrame]) -> Vec<InputFrame> {
    frames
        .iter()
        .map(|f| {
            let mut index = Vec::with_capacity(f.boxes.len());
            let mut objects = Vec::with_capacity(f.boxes.len());
            for &(category, [x, y, w, h]) in &f.boxes {
                match FrameObject::from_coco(category, x, y, w, h) {
                    Some(o) => {
                        index.push(Some(objects.len() as u32));
                        objects.push(o);
                    }
                    None => index.push(None),
                }
            }
            let relationships = f
                .relationships
                .iter()
                .filter_map(|&[s, o, p]| {
                    Some(FrameRelationship {
                        subject: (*index.get(s as usize)?)?,
                        object: (*index.get(o as usize)?)?,
                        predicate: p,
                    })
                })
                .collect();
            InputFrame {
                frame: f.frame,
                objects,
                relationships,
            }
        })
        .collect()
}

/// Checks that every ground-truth relationship names a predicate of the mapping, so that a bad
/// `rel.json` is reported with its file, split, scene and frame (not as a FROSS error).
fn check_gt_predicates(
    layout: &DatasetLayout,
    split: Split,
    scene: &str,
    frames: &[inputs::GtFrame],
    num_predicates: usize,
) -> Result<()> {
    for f in frames {
        if let Some(r) = f
            .relationships
            .iter()
            .find(|r| r[2] as usize >= num_predicates)
        {
            bail!(
                "{}: {}: relationship {r:?} of {scene} frame {}: expected a predicate index below {num_predicates} (the predicates of {})",
                layout.rel_json().display(),
                split.short_name(),
                f.frame,
                layout.mapping_json().display()
            );
        }
    }
    Ok(())
}

/// Checks that every ground-truth box names a class of the mapping (`category_id` in
/// `1..=num_classes`), so that a bad `2DSG/<split>.json` is an error naming the file, scene and
/// frame instead of a node of a class that `eval` refuses.
fn check_gt_classes(
    layout: &DatasetLayout,
    split: Split,
    scene: &str,
    frames: &[inputs::GtFrame],
    num_classes: usize,
) -> Result<()> {
    for f in frames {
        if let Some((category, _)) = f
            .boxes
            .iter()
            .find(|(category, _)| *category == 0 || *category as usize > num_classes)
        {
            bail!(
                "{}: annotation of {scene} frame {}: expected a category_id in 1..={num_classes} (the classes of {}), found {category}",
                layout.coco_json(split).display(),
                f.frame,
                layout.mapping_json().display()
            );
        }
    }
    Ok(())
}

/// What every scene of a run shares.
struct RunContext<'a> {
    layout: &'a DatasetLayout,
    options: FrossOptions,
    slam_poses: bool,
    progress: indicatif::ProgressBar,
}

/// Runs FROSS on one scene.
fn run_scene(
    run: &RunContext<'_>,
    scene: &str,
    frames: &[InputFrame],
    summary: &mut RunSummary,
    on_frame: &mut dyn FnMut(&str, u32, &SceneGraph),
) -> Result<SceneGraph> {
    let layout = run.layout;
    let mut graph = SceneGraph::new(run.options);
    if frames.is_empty() {
        return Ok(graph);
    }
    let info = inputs::read_info(layout, scene)?;
    // With SLAM poses, a frame `slam import --lost skip` gave no pose is not fused
    // (docs/slam.md section 5).
    let lost = if run.slam_poses {
        Some(crate::commands::slam::lost::lost_frames(layout, scene)?)
    } else {
        None
    };
    let kept: Vec<&InputFrame> = frames
        .iter()
        .filter(|f| {
            !lost
                .as_ref()
                .is_some_and(|l| l.is_skipped(f.frame as usize))
        })
        .collect();
    if let Some(lost) = &lost {
        *summary.slam_skipped.get_or_insert(0) += frames.len() - kept.len();
        summary.slam_held += kept
            .iter()
            .filter(|f| lost.is_lost(f.frame as usize))
            .count();
    }
    let frames = kept;
    for batch in frames.chunks(READ_BATCH) {
        let loaded: Vec<(Vec<f64>, Intrinsics, Pose)> = batch
            .par_iter()
            .map(|f| -> Result<(Vec<f64>, Intrinsics, Pose)> {
                let mut depth = Vec::new();
                inputs::read_depth(layout, scene, f.frame, &info, &mut depth)?;
                let intrinsics = info.depth;
                let pose = inputs::read_pose(layout, scene, f.frame, run.slam_poses)?;
                Ok((depth, intrinsics, pose))
            })
            .collect::<Result<_>>()?;
        for (f, (depth, intrinsics, pose)) in batch.iter().zip(&loaded) {
            let frame = Frame {
                objects: &f.objects,
                relationships: &f.relationships,
                depth: DepthImage {
                    width: intrinsics.width,
                    height: intrinsics.height,
                    depth_meters: depth,
                },
                pose: *pose,
                intrinsics: *intrinsics,
            };
            let start = Instant::now();
            let lifted = graph.lift(&frame);
            let lifted_at = Instant::now();
            graph
                .insert(lifted)
                .with_context(|| format!("scene {scene}, frame {}", f.frame))?;
            let merged_at = Instant::now();
            summary
                .lift_us
                .push((lifted_at - start).as_secs_f64() * 1e6);
            summary
                .merge_us
                .push((merged_at - lifted_at).as_secs_f64() * 1e6);
            summary.frames += 1;
            run.progress.inc(1);
            on_frame(scene, f.frame, &graph);
        }
    }
    Ok(graph)
}

/// The predictions of one scene's graph.
#[must_use]
pub fn scene_predictions(scene: &str, graph: &SceneGraph) -> ScenePredictions {
    let weights = graph.options().weights;
    let mut id_of_slot: HashMap<u32, u64> = HashMap::new();
    let nodes = graph
        .nodes()
        .map(|n| {
            id_of_slot.insert(n.slot, n.id);
            PredictedNode {
                id: n.id,
                class: n.class,
                mean: n.gaussian.mean.to_array(),
                covariance: fross::gaussian::to_rows(&n.gaussian.covariance),
                weight: match weights {
                    WeightMode::Points => n.points.len() as f64,
                    WeightMode::Detections => n.detections as f64,
                },
                detections: n.detections,
                points: n.points.iter().map(|p| p.to_array()).collect(),
            }
        })
        .collect();
    let edges = graph
        .edges()
        .into_iter()
        .filter_map(|e| {
            Some(PredictedEdge {
                subject: *id_of_slot.get(&e.subject)?,
                object: *id_of_slot.get(&e.object)?,
                counts: e.counts.to_vec(),
            })
        })
        .collect();
    ScenePredictions {
        scene: scene.to_owned(),
        frames: graph.frame_count(),
        nodes,
        edges,
    }
}

/// Runs FROSS over the split and returns the predictions (without writing them).
///
/// # Errors
/// Unreadable or inconsistent input files, named with their place.
pub fn compute(args: &FrossConfig) -> Result<(Predictions, RunSummary)> {
    compute_with(args, &mut |_, _, _| {})
}

/// As [`compute`], calling `on_frame(scene, frame index, graph)` after every frame's update (to
/// trace the online state).
///
/// # Errors
/// Unreadable or inconsistent input files, named with their place.
pub fn compute_with(
    args: &FrossConfig,
    on_frame: &mut dyn FnMut(&str, u32, &SceneGraph),
) -> Result<(Predictions, RunSummary)> {
    let layout = DatasetLayout::new(&args.dataset);
    let split = args.split.short_name();
    args.check()?;
    let scenes = inputs::read_split(&layout, args.split)?;
    let mapping = inputs::read_mapping(&layout)?;
    let (num_classes, num_predicates) = (mapping.vg_classes().len(), mapping.vg_predicates().len());
    let mut by_scene: HashMap<String, Vec<InputFrame>> = HashMap::new();
    let input = if let FrossInput::Predictions(path) = &args.input {
        let frames = predicted_2dsg::read(path, num_classes, num_predicates)?;
        for f in &frames {
            by_scene
                .entry(f.scene.clone())
                .or_default()
                .push(predicted_frame(
                    f,
                    args.object_threshold,
                    args.top_k_relationships,
                ));
        }
        for frames in by_scene.values_mut() {
            frames.sort_by_key(|f| f.frame);
        }
        "predictions"
    } else {
        for (scene, frames) in inputs::read_gt_2dsg(&layout, args.split)? {
            check_gt_predicates(&layout, args.split, &scene, &frames, num_predicates)?;
            check_gt_classes(&layout, args.split, &scene, &frames, num_classes)?;
            by_scene.insert(scene, gt_frames(&frames));
        }
        "gt-2dsg"
    };
    let total: usize = scenes
        .iter()
        .map(|s| by_scene.get(s).map_or(0, Vec::len))
        .sum();
    let progress = indicatif::ProgressBar::new(total as u64);
    progress.set_style(
        indicatif::ProgressStyle::with_template(
            "{msg:>16} [{bar:40}] {pos}/{len} frames, {elapsed} (eta {eta})",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    let run = RunContext {
        layout: &layout,
        options: args.options(num_predicates),
        slam_poses: args.slam_poses,
        progress,
    };
    let mut summary = RunSummary::default();
    let mut out_scenes = Vec::with_capacity(scenes.len());
    let empty = Vec::new();
    for scene in &scenes {
        run.progress.set_message(scene.clone());
        let frames = by_scene.get(scene).unwrap_or(&empty);
        if frames.is_empty() {
            tracing::warn!("scene {scene}: no 2D scene graphs in the input");
        }
        let graph = run_scene(&run, scene, frames, &mut summary, on_frame)?;
        summary.nodes += graph.node_count();
        summary.edges += graph.edge_count();
        out_scenes.push(scene_predictions(scene, &graph));
    }
    run.progress.finish_and_clear();
    let predictions = Predictions {
        format: predictions::FORMAT.to_owned(),
        version: predictions::VERSION,
        split: split.to_owned(),
        input: input.to_owned(),
        poses: if args.slam_poses { "slam" } else { "gt" }.to_owned(),
        options: PredictionOptions {
            hellinger_threshold: args.hellinger,
            jacobian: args.jacobian.name().to_owned(),
            weights: args.weights.name().to_owned(),
            sample_count: args.sample_count.name().to_owned(),
            lone_slot_zero: args.lone_slot_zero.name().to_owned(),
            object_threshold: args.object_threshold,
            top_k_relationships: args.top_k_relationships,
        },
        num_object_classes: num_classes,
        num_predicates,
        object_classes: mapping.vg_classes().to_vec(),
        predicates: mapping.vg_predicates().to_vec(),
        scenes: out_scenes,
    };
    Ok((predictions, summary))
}

fn stats(values: &[f64]) -> (f64, f64, f64) {
    if values.is_empty() {
        return (0.0, 0.0, 0.0);
    }
    let mean = values.iter().sum::<f64>() / values.len() as f64;
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len();
    let median = if n % 2 == 1 {
        sorted[n / 2]
    } else {
        (sorted[n / 2 - 1] + sorted[n / 2]) / 2.0
    };
    (mean, median, sorted[n - 1])
}

/// The end-of-run report: per-frame times and counts.
#[must_use]
pub fn summary_text(summary: &RunSummary) -> String {
    let (lm, lmed, lmax) = stats(&summary.lift_us);
    let (mm, mmed, mmax) = stats(&summary.merge_us);
    format!(
        "frames: {}\nnodes: {}\nedges: {}\nper-frame time (ms)   mean     median   max\n  lifting           {:>8.4} {:>8.4} {:>8.4}\n  merging           {:>8.4} {:>8.4} {:>8.4}\n",
        summary.frames,
        summary.nodes,
        summary.edges,
        lm / 1e3,
        lmed / 1e3,
        lmax / 1e3,
        mm / 1e3,
        mmed / 1e3,
        mmax / 1e3
    ) + &summary.slam_skipped.map_or_else(String::new, |skipped| {
        format!(
            "slam poses: {skipped} lost frames not fused (slam import --lost skip), {} fused with a held pose\n",
            summary.slam_held
        )
    })
}

/// Runs the command: computes the predictions, writes them, prints the summary.
///
/// # Errors
/// Unreadable or inconsistent input files, or an unwritable output.
pub fn run(args: &FrossConfig) -> Result<()> {
    let (predictions, summary) = compute(args)?;
    predictions.write(&args.out)?;
    let mut out = crate::config::stdout();
    write!(out, "{}", summary_text(&summary))?;
    writeln!(out, "wrote {}", args.out.display())?;
    out.flush()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use clap::ValueEnum;

    use super::*;

    fn name<T: ValueEnum>(value: &T) -> String {
        value
            .to_possible_value()
            .map(|v| v.get_name().to_owned())
            .unwrap_or_default()
    }

    /// The command line's spellings are the ones `predictions.json` records.
    #[test]
    fn option_names_agree_with_the_predictions_file() {
        for arg in JacobianArg::value_variants() {
            assert_eq!(name(arg), JacobianMode::from(*arg).name());
        }
        for arg in WeightsArg::value_variants() {
            assert_eq!(name(arg), WeightMode::from(*arg).name());
        }
        for arg in SampleCountArg::value_variants() {
            assert_eq!(name(arg), SampleCountMode::from(*arg).name());
        }
        for arg in LoneSlotZeroArg::value_variants() {
            assert_eq!(name(arg), LoneSlotZero::from(*arg).name());
        }
    }
}
