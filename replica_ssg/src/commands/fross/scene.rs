//! One scene of a run: the frame loop in the published `main.py` order (objects, keyframe
//! decision, relationships, merge), with either merger, and the scene's predictions.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use fross::keyframe::{KeyframeMode, KeyframeSelector, KeyframeStrategy};
use fross::kim::{self, ColorImage, KimFrame, KimGraph, KimOptions};
use fross::predicted::{self, FilterOptions};
use fross::{
    DepthImage, Frame, FrameObject, FrameRelationship, FrossOptions, GlobalGraph, LiftedFrame,
    SceneGraph,
};
use rayon::prelude::*;
use schema::predicted_2dsg::PredictedFrame;
use schema::predictions::ScenePredictions;
use schema::rscan::RscanLayout;
use schema::{DatasetLayout, Intrinsics, Pose};

use super::inputs;
use super::report::RunSummary;
use crate::commands::rscan::fross_inputs;

/// Frames whose files are read in parallel before they are processed in order.
const READ_BATCH: usize = 32;

/// One frame's input 2D scene graph.
pub enum FrameInput<'a> {
    /// Ground truth: boxes and relationships as FROSS takes them.
    Gt {
        /// Objects.
        objects: Vec<FrameObject>,
        /// Relationships.
        relationships: Vec<FrameRelationship>,
    },
    /// A predicted line, filtered when the frame is processed.
    Predicted(&'a PredictedFrame),
}

/// The merger of a scene.
#[derive(Clone, Debug)]
pub enum Merger {
    /// FROSS's Gaussian merging.
    Gaussian(Box<SceneGraph>),
    /// Kim et al. 2019.
    Kim(KimGraph),
}

impl Merger {
    /// Nodes.
    #[must_use]
    pub fn node_count(&self) -> usize {
        match self {
            Self::Gaussian(g) => g.node_count(),
            Self::Kim(g) => g.node_count(),
        }
    }

    /// Edges.
    #[must_use]
    pub fn edge_count(&self) -> usize {
        match self {
            Self::Gaussian(g) => g.edge_count(),
            Self::Kim(g) => g.edge_count(),
        }
    }
}

/// What every scene of a run shares.
pub struct RunContext<'a> {
    /// The dataset.
    pub layout: &'a DatasetLayout,
    /// A 3RScan root (`--label-categories scannet`): frames are read from it instead.
    pub rscan: Option<RscanLayout>,
    /// FROSS options.
    pub options: FrossOptions,
    /// Kim's options, when Kim's merger runs.
    pub kim: Option<KimOptions>,
    /// Predicted 2D scene graph filter.
    pub filter: FilterOptions,
    /// Keyframe selection.
    pub keyframes: (KeyframeStrategy, KeyframeMode),
    /// Read `slam.pose.txt`.
    pub slam_poses: bool,
    /// Number of object classes (for one-hot class scores).
    pub num_classes: usize,
    /// Progress bar.
    pub progress: indicatif::ProgressBar,
}

/// A keyframe ready to merge (before its images are read); a ground-truth frame's objects and
/// relationships are borrowed from the input.
struct Keyframe<'a> {
    frame: u32,
    objects: Cow<'a, [FrameObject]>,
    relationships: Cow<'a, [FrameRelationship]>,
    class_scores: Vec<Vec<f64>>,
    pose: Pose,
}

fn one_hot(class: u32, n: usize) -> Vec<f64> {
    let mut v = vec![0.0; n];
    if let Some(x) = v.get_mut(class as usize) {
        *x = 1.0;
    }
    v
}

fn micros(from: Instant, to: Instant) -> f64 {
    (to - from).as_secs_f64() * 1e6
}

/// Runs one scene.
///
/// # Errors
/// Unreadable frame files, named with their place.
pub fn run_scene(
    run: &RunContext<'_>,
    scene: &str,
    frames: &BTreeMap<u32, FrameInput<'_>>,
    summary: &mut RunSummary,
    on_frame: &mut dyn FnMut(&str, u32, &SceneGraph),
) -> Result<Merger> {
    let mut merger = match run.kim {
        Some(k) => Merger::Kim(KimGraph::new(k)),
        None => Merger::Gaussian(Box::new(SceneGraph::new(run.options))),
    };
    let (strategy, mode) = run.keyframes;
    if frames.is_empty() {
        return Ok(merger);
    }
    let layout = run.layout;
    let info = match &run.rscan {
        Some(rscan) => fross_inputs::read_info(rscan, scene)?,
        None => inputs::read_info(layout, scene)?,
    };
    // Every frame of the sequence goes through the keyframe decision (as the published loader
    // iterates the sequence); without selection, frames without a 2D scene graph are no-ops.
    let mut indices: Vec<u32> = frames.keys().copied().collect();
    if strategy != KeyframeStrategy::None {
        let n = u32::try_from(info.num_frames).unwrap_or(u32::MAX);
        indices.extend(0..n);
        indices.sort_unstable();
        indices.dedup();
    }
    // With SLAM poses, a frame `slam import --lost skip` gave no pose is not fused
    // (docs/slam.md section 5).
    if run.slam_poses {
        let lost = crate::commands::slam::lost::lost_frames(layout, scene)?;
        let before = indices.len();
        indices.retain(|&f| !lost.is_skipped(f as usize));
        *summary.slam_skipped.get_or_insert(0) += before - indices.len();
        summary.slam_held += indices
            .iter()
            .filter(|&&f| lost.is_lost(f as usize))
            .count();
    }
    run.progress
        .inc_length((indices.len() - frames.len().min(indices.len())) as u64);
    let mut selector = KeyframeSelector::new(strategy, mode);
    let (color_w, color_h) = (info.color.width, info.color.height);
    let mut classes: Vec<u32> = Vec::new();
    for batch in indices.chunks(READ_BATCH) {
        let poses: Vec<Pose> = batch
            .par_iter()
            .map(|&f| match &run.rscan {
                Some(rscan) => fross_inputs::read_pose(rscan, scene, f),
                None => inputs::read_pose(layout, scene, f, run.slam_poses),
            })
            .collect::<Result<_>>()?;
        let mut keyframes = Vec::new();
        for (&f, pose) in batch.iter().zip(poses) {
            summary.frames += 1;
            let start = Instant::now();
            let input = frames.get(&f);
            let detections = match input {
                Some(FrameInput::Predicted(p)) => {
                    Some(predicted::detect(p, color_w, color_h, &run.filter))
                }
                _ => None,
            };
            let detected = Instant::now();
            if detections.is_some() {
                summary.object_us.push(micros(start, detected));
            }
            let objects: Cow<'_, [FrameObject]> = match (input, &detections) {
                (Some(FrameInput::Gt { objects, .. }), _) => Cow::Borrowed(objects),
                (_, Some(d)) => Cow::Owned(d.objects.clone()),
                _ => Cow::Borrowed(&[]),
            };
            classes.clear();
            classes.extend(objects.iter().map(|o| o.class));
            let keep = selector.is_keyframe(&pose, &classes);
            let decided = Instant::now();
            if !keep {
                summary.processing_us += micros(start, decided);
                continue;
            }
            summary.keyframes += 1;
            let (relationships, class_scores) = match (input, &detections) {
                (Some(FrameInput::Predicted(p)), Some(d)) => {
                    let r = Cow::Owned(predicted::relations(p, d, &run.filter));
                    let scores = if run.kim.is_some() {
                        predicted::class_probabilities(p, d)
                    } else {
                        Vec::new()
                    };
                    (r, scores)
                }
                (Some(FrameInput::Gt { relationships, .. }), _) => {
                    let scores = if run.kim.is_some() {
                        objects
                            .iter()
                            .map(|o| one_hot(o.class, run.num_classes))
                            .collect()
                    } else {
                        Vec::new()
                    };
                    (Cow::Borrowed(relationships.as_slice()), scores)
                }
                _ => (Cow::Borrowed(&[][..]), Vec::new()),
            };
            let related = Instant::now();
            if detections.is_some() {
                summary.relation_us.push(micros(decided, related));
            }
            summary.processing_us += micros(start, related);
            if input.is_some() {
                keyframes.push(Keyframe {
                    frame: f,
                    objects,
                    relationships,
                    class_scores,
                    pose,
                });
            }
        }
        merge_batch(
            run,
            scene,
            &info,
            &keyframes,
            &mut merger,
            summary,
            on_frame,
        )?;
        run.progress.inc(batch.len() as u64);
    }
    Ok(merger)
}

/// Images of one keyframe (Kim's merger: depth and colour).
struct Images {
    depth: Vec<f64>,
    intrinsics: Intrinsics,
    color: (u32, u32, Vec<u8>),
}

/// Reads keyframe `frame`'s depth into `depth` (metres) and returns the intrinsics to lift it
/// with: the depth camera's, or the colour camera's at the depth size for Kim's merger
/// (`color_camera`), which reads the colour image too.
fn read_depth(
    run: &RunContext<'_>,
    scene: &str,
    info: &schema::sequence::SequenceInfo,
    frame: u32,
    color_camera: bool,
    depth: &mut Vec<f64>,
) -> Result<Intrinsics> {
    if let Some(rscan) = &run.rscan {
        return fross_inputs::read_depth(rscan, scene, frame, info, depth);
    }
    inputs::read_depth(run.layout, scene, frame, info, depth)?;
    let mut intrinsics = if color_camera { info.color } else { info.depth };
    intrinsics.width = info.depth.width;
    intrinsics.height = info.depth.height;
    Ok(intrinsics)
}

/// Reads keyframe `frame`'s colour image for Kim's merger, of the depth image's size.
fn read_color(
    run: &RunContext<'_>,
    scene: &str,
    frame: u32,
    intrinsics: &Intrinsics,
) -> Result<(u32, u32, Vec<u8>)> {
    let (width, height) = (intrinsics.width, intrinsics.height);
    if let Some(rscan) = &run.rscan {
        // Kim reads the raw colour frame, turned like the depth (docs/3rscan.md section 7).
        return fross_inputs::read_color(rscan, scene, frame, (width, height));
    }
    let c = inputs::read_color(run.layout, scene, frame)?;
    if (c.0, c.1) != (width, height) {
        bail!(
            "scene {scene}, frame {frame}: the colour image is {} x {} but the depth image is {width} x {height}; Kim's merger needs them equal",
            c.0,
            c.1
        );
    }
    Ok(c)
}

fn merge_batch(
    run: &RunContext<'_>,
    scene: &str,
    info: &schema::sequence::SequenceInfo,
    keyframes: &[Keyframe<'_>],
    merger: &mut Merger,
    summary: &mut RunSummary,
    on_frame: &mut dyn FnMut(&str, u32, &SceneGraph),
) -> Result<()> {
    match merger {
        Merger::Gaussian(graph) => {
            merge_gaussian_batch(run, scene, info, keyframes, graph, summary, on_frame)
        }
        Merger::Kim(graph) => merge_kim_batch(run, scene, info, keyframes, graph, summary),
    }
}

/// FROSS's merger: each keyframe is lifted on the thread that read its depth, right after
/// reading it (while the image is still in that core's cache, as it is for a camera feeding
/// FROSS online), the keyframes in parallel; then the lifted frames are merged in order. Lifting
/// is a pure function of the frame and the options, so the graph is that of lifting and merging
/// frame by frame. `lift_us` is still each keyframe's own lifting time (file reading excluded)
/// and `processing_us` the sum of the stages' times (docs/fross-variants.md section 4).
fn merge_gaussian_batch(
    run: &RunContext<'_>,
    scene: &str,
    info: &schema::sequence::SequenceInfo,
    keyframes: &[Keyframe<'_>],
    graph: &mut SceneGraph,
    summary: &mut RunSummary,
    on_frame: &mut dyn FnMut(&str, u32, &SceneGraph),
) -> Result<()> {
    let lifter: &SceneGraph = graph;
    let lifted: Vec<(LiftedFrame, f64)> = keyframes
        .par_iter()
        // One depth buffer per worker, reused frame after frame.
        .map_init(Vec::new, |depth, k| -> Result<(LiftedFrame, f64)> {
            let intrinsics = read_depth(run, scene, info, k.frame, false, depth)?;
            let frame = Frame {
                objects: &k.objects,
                relationships: &k.relationships,
                depth: DepthImage {
                    width: intrinsics.width,
                    height: intrinsics.height,
                    depth_meters: depth,
                },
                pose: k.pose,
                intrinsics,
            };
            let start = Instant::now();
            let lifted = lifter.lift(&frame);
            Ok((lifted, micros(start, Instant::now())))
        })
        .collect::<Result<_>>()?;
    for (k, (lifted, lift_us)) in keyframes.iter().zip(lifted) {
        let start = Instant::now();
        graph
            .insert(lifted)
            .with_context(|| format!("scene {scene}, frame {}", k.frame))?;
        let merge_us = micros(start, Instant::now());
        summary.lift_us.push(lift_us);
        summary.merge_us.push(merge_us);
        summary.processing_us += lift_us + merge_us;
        on_frame(scene, k.frame, graph);
    }
    Ok(())
}

/// Kim et al.'s merger: the batch's depth and colour images are read in parallel, then merged
/// in order.
fn merge_kim_batch(
    run: &RunContext<'_>,
    scene: &str,
    info: &schema::sequence::SequenceInfo,
    keyframes: &[Keyframe<'_>],
    graph: &mut KimGraph,
    summary: &mut RunSummary,
) -> Result<()> {
    let loaded: Vec<Images> = keyframes
        .par_iter()
        .map(|k| -> Result<Images> {
            let mut depth = Vec::new();
            let intrinsics = read_depth(run, scene, info, k.frame, true, &mut depth)?;
            let color = read_color(run, scene, k.frame, &intrinsics)?;
            Ok(Images {
                depth,
                intrinsics,
                color,
            })
        })
        .collect::<Result<_>>()?;
    for (k, images) in keyframes.iter().zip(&loaded) {
        let (w, h, rgb) = &images.color;
        let frame = KimFrame {
            objects: &k.objects,
            class_scores: &k.class_scores,
            relationships: &k.relationships,
            depth: DepthImage {
                width: images.intrinsics.width,
                height: images.intrinsics.height,
                depth_meters: &images.depth,
            },
            color: ColorImage {
                width: *w,
                height: *h,
                rgb,
            },
            pose: k.pose,
            intrinsics: images.intrinsics,
        };
        let start = Instant::now();
        graph
            .update(&frame)
            .with_context(|| format!("scene {scene}, frame {}", k.frame))?;
        let merged_at = Instant::now();
        summary.merge_us.push(micros(start, merged_at));
        summary.processing_us += micros(start, merged_at);
    }
    Ok(())
}

/// The predictions of one scene's graph; Kim nodes keep every `kim_point_stride`-th point.
#[must_use]
pub fn scene_predictions(
    scene: &str,
    merger: &Merger,
    kim_point_stride: usize,
) -> ScenePredictions {
    match merger {
        Merger::Gaussian(graph) => fross::output::gaussian_predictions(scene, graph),
        Merger::Kim(graph) => fross::output::kim_predictions(scene, graph, kim_point_stride),
    }
}

/// `main.py`'s point subsampling of Kim nodes (`[::2500]`).
pub const KIM_OUTPUT_POINT_STRIDE: usize = kim::OUTPUT_POINT_STRIDE;
