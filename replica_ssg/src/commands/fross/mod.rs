//! `replica-ssg fross`: runs FROSS (or the Kim et al. 2019 baseline, `--merger kim`) online over
//! every frame of a split's scenes and writes the 3D scene graph predictions
//! (`schema::predictions`).
//!
//! Input: ground-truth 2D scene graphs (`2DSG/<split>.json` + `rel.json`, with `--gt-2dsg`) or
//! predicted ones (a JSON Lines file, `schema::predicted_2dsg`, with `--predictions FILE`), plus
//! each frame's depth (`frame-XXXXXX.depth.pgm`), pose (`frame-XXXXXX.pose.txt`, or
//! `frame-XXXXXX.slam.pose.txt` with `--slam-poses`) and, for Kim, colour
//! (`frame-XXXXXX.color.jpg`). Scenes run in the split file's order, frames in index order; per
//! frame the published `main.py` order: objects, keyframe decision (`--kf-strategy`,
//! docs/fross-variants.md section 1), relationships, merge. The report gives per-stage times
//! and frames per second (`--json` for JSON).

pub mod inputs;
pub mod report;
pub mod scene;
pub mod values;

use std::collections::{BTreeMap, HashMap};
use std::io::Write as _;
use std::path::PathBuf;

use anyhow::{Result, bail};
use fross::keyframe::{
    DEFAULT_KF_INTERVAL, DEFAULT_KF_IOU_THRESHOLD, DEFAULT_KF_ROTATION, DEFAULT_KF_TRANSLATION,
    KeyframeMode, KeyframeStrategy,
};
use fross::kim::KimOptions;
use fross::kim::similarity::ClassTopMode;
use fross::predicted::{
    DEFAULT_OBJECT_THRESHOLD, DEFAULT_REL_TOP_K, FilterOptions, PredictedFilter,
};
use fross::{
    FrameObject, FrameRelationship, FrossOptions, JacobianMode, LoneSlotZero, SampleCountMode,
    SceneGraph, WeightMode,
};
use schema::predicted_2dsg;
use schema::predictions::{self, KeyframeRecord, PredictionOptions, Predictions};
use schema::rscan::RscanLayout;
use schema::{DatasetLayout, Split};

use super::rscan::fross_inputs;
use crate::config::LabelCategoriesArg;
use crate::config::{ConfigError, SplitArg};
use schema::LabelCategories;

pub use fross::output::gaussian_predictions;
pub use report::{RunSummary, summary_json, summary_text};
pub use scene::{KIM_OUTPUT_POINT_STRIDE, Merger};
pub use values::{
    JacobianArg, KfModeArg, KfStrategyArg, KimClassesArg, LoneSlotZeroArg, MergerArg,
    PredictedFilterArg, SampleCountArg, WeightsArg,
};

/// Default of `--hellinger` (the paper's threshold).
pub const DEFAULT_HELLINGER: f64 = fross::graph::DEFAULT_HELLINGER_THRESHOLD;

/// Default of `--kim-point-stride`: `main.py` keeps every 2,500th point of a Kim node.
pub const DEFAULT_KIM_POINT_STRIDE: usize = KIM_OUTPUT_POINT_STRIDE;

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
    /// Use predicted 2D scene graphs from this JSON Lines file (one line per frame; version 1
    /// or 2, see the README).
    #[arg(long)]
    pub predictions: Option<PathBuf>,
    /// Read poses from `frame-XXXXXX.slam.pose.txt` instead of `frame-XXXXXX.pose.txt`.
    #[arg(long)]
    pub slam_poses: bool,
    /// Hellinger distance threshold below which nodes merge (with `--merger kim`: the
    /// similarity threshold above which nodes merge, as the published `main.py` passes it).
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
    /// Class probability threshold of a predicted box (predicted input only): kept when above
    /// it (`published` filter) or at least it (`triplets`).
    #[arg(long, visible_alias = "obj-thresh", default_value_t = DEFAULT_OBJECT_THRESHOLD)]
    pub object_threshold: f64,
    /// Relationships kept per predicted frame: pairs (`published` filter) or triplets.
    #[arg(long, visible_alias = "rel-topk", default_value_t = DEFAULT_REL_TOP_K)]
    pub top_k_relationships: usize,
    /// How predicted 2D scene graphs are filtered (docs/fross-variants.md section 2).
    #[arg(long, value_enum, default_value_t = PredictedFilterArg::Published)]
    pub predicted_filter: PredictedFilterArg,
    /// Keyframe selection strategy.
    #[arg(long, value_enum, default_value_t = KfStrategyArg::None)]
    pub kf_strategy: KfStrategyArg,
    /// Periodic keyframe interval (frames).
    #[arg(long, default_value_t = DEFAULT_KF_INTERVAL)]
    pub kf_interval: usize,
    /// Spatial / dynamic keyframes: translation threshold in metres.
    #[arg(long, default_value_t = DEFAULT_KF_TRANSLATION)]
    pub kf_translation: f64,
    /// Spatial / dynamic keyframes: rotation threshold in radians.
    #[arg(long, default_value_t = DEFAULT_KF_ROTATION)]
    pub kf_rotation: f64,
    /// Dynamic keyframes: class-histogram IoU threshold.
    #[arg(long, default_value_t = DEFAULT_KF_IOU_THRESHOLD)]
    pub kf_iou_threshold: f64,
    /// Keyframe selector quirks: `published` or `fixed` (docs/fross-variants.md section 1).
    #[arg(long, value_enum, default_value_t = KfModeArg::Published)]
    pub kf_mode: KfModeArg,
    /// The merger: FROSS's Gaussians or the Kim et al. 2019 baseline (reads `color.jpg`).
    #[arg(long, value_enum, default_value_t = MergerArg::Gaussian)]
    pub merger: MergerArg,
    /// Kim's top-3 classes: `published` (zeros included) or `positive`.
    #[arg(long, value_enum, default_value_t = KimClassesArg::Published)]
    pub kim_classes: KimClassesArg,
    /// Kim nodes keep every N-th point in the output (`main.py`: 2500).
    #[arg(long, default_value_t = DEFAULT_KIM_POINT_STRIDE)]
    pub kim_point_stride: usize,
    /// Print the run report (per-stage timing, frames per second) as JSON.
    #[arg(long)]
    pub json: bool,
    /// Hide the progress bar.
    #[arg(long)]
    pub no_progress: bool,
    /// The predictions file to write.
    #[arg(long)]
    pub out: PathBuf,
    /// `replica` (a ReplicaSSG root) or `scannet` (a 3RScan root: `2DSG20/`, rendered depth,
    /// the loader's quarter turn; docs/3rscan.md section 7).
    #[arg(long, value_enum, default_value_t = LabelCategoriesArg::Replica)]
    pub label_categories: LabelCategoriesArg,
}

/// Where the 2D scene graphs of a FROSS run come from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum FrossInput {
    /// The ground-truth 2D scene graphs `2DSG/<split>.json` and `2DSG/rel.json`.
    Gt2dsg,
    /// Predicted 2D scene graphs, a JSON Lines file (`schema::predicted_2dsg`).
    Predictions(PathBuf),
}

/// The merger of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MergerKind {
    /// FROSS: 3D Gaussians merged by Hellinger distance.
    Gaussian,
    /// Kim et al. 2019, with its top-3 class rule.
    Kim(ClassTopMode),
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
    /// Hellinger distance threshold below which nodes merge (positive); with Kim, the
    /// similarity threshold above which nodes merge.
    pub hellinger: f64,
    /// Jacobian of the covariance lifting.
    pub jacobian: JacobianMode,
    /// Merge weights.
    pub weights: WeightMode,
    /// Sample point counts.
    pub sample_count: SampleCountMode,
    /// Whether a lone merge candidate in slot 0 counts.
    pub lone_slot_zero: LoneSlotZero,
    /// Class probability threshold of a predicted box (predicted input only).
    pub object_threshold: f64,
    /// Relationships (pairs or triplets, by filter) kept per predicted frame.
    pub top_k_relationships: usize,
    /// How predicted 2D scene graphs are filtered.
    pub predicted_filter: PredictedFilter,
    /// Keyframe selection, with its parameters.
    pub keyframes: KeyframeStrategy,
    /// Keyframe selector quirks.
    pub kf_mode: KeyframeMode,
    /// The merger.
    pub merger: MergerKind,
    /// Kim nodes keep every N-th point in the output (at least 1).
    pub kim_point_stride: usize,
    /// Print the run report as JSON.
    pub json: bool,
    /// Hide the progress bar.
    pub no_progress: bool,
    /// The predictions file to write.
    pub out: PathBuf,
    /// ReplicaSSG or 3DSSG with the 20 ScanNet classes.
    pub label_categories: LabelCategories,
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
            top_k_relationships: DEFAULT_REL_TOP_K,
            predicted_filter: PredictedFilter::Published,
            keyframes: KeyframeStrategy::None,
            kf_mode: KeyframeMode::Published,
            merger: MergerKind::Gaussian,
            kim_point_stride: DEFAULT_KIM_POINT_STRIDE,
            json: false,
            no_progress: false,
            out: out.into(),
            label_categories: LabelCategories::Replica,
        }
    }

    /// Checks the numeric options.
    ///
    /// # Errors
    /// The first option out of its range, named.
    pub fn check(&self) -> Result<(), ConfigError> {
        if !(self.hellinger.is_finite() && self.hellinger > 0.0) {
            return Err(ConfigError::new(
                "--hellinger",
                format!("a positive number, found {}", self.hellinger),
            ));
        }
        let (interval, translation, rotation, iou) = self.keyframe_parameters();
        if interval == 0 {
            return Err(ConfigError::new("--kf-interval", "at least 1, found 0"));
        }
        for (name, v) in [
            ("--kf-translation", translation),
            ("--kf-rotation", rotation),
            ("--kf-iou-threshold", iou),
            ("--object-threshold", self.object_threshold),
        ] {
            if !v.is_finite() {
                return Err(ConfigError::new(
                    name,
                    format!("a finite number, found {v}"),
                ));
            }
        }
        if self.kim_point_stride == 0 {
            return Err(ConfigError::new(
                "--kim-point-stride",
                "at least 1, found 0",
            ));
        }
        Ok(())
    }

    /// The keyframe parameters (interval, translation, rotation, IoU threshold) of the chosen
    /// strategy; the published defaults for those it does not use.
    #[must_use]
    pub fn keyframe_parameters(&self) -> (usize, f64, f64, f64) {
        let mut p = (
            DEFAULT_KF_INTERVAL,
            DEFAULT_KF_TRANSLATION,
            DEFAULT_KF_ROTATION,
            DEFAULT_KF_IOU_THRESHOLD,
        );
        match self.keyframes {
            KeyframeStrategy::None => {}
            KeyframeStrategy::Periodic { interval } => p.0 = interval,
            KeyframeStrategy::Spatial {
                translation,
                rotation,
            } => (p.1, p.2) = (translation, rotation),
            KeyframeStrategy::Dynamic {
                translation,
                rotation,
                iou_threshold,
            } => (p.1, p.2, p.3) = (translation, rotation, iou_threshold),
        }
        p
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

    /// Kim's options, when the merger is Kim.
    #[must_use]
    pub fn kim_options(&self, num_predicates: usize) -> Option<KimOptions> {
        match self.merger {
            MergerKind::Gaussian => None,
            MergerKind::Kim(class_top) => Some(KimOptions {
                threshold: self.hellinger,
                class_top,
                num_predicates,
            }),
        }
    }

    /// The predicted 2D scene graph filter.
    #[must_use]
    pub fn filter_options(&self) -> FilterOptions {
        FilterOptions {
            filter: self.predicted_filter,
            object_threshold: self.object_threshold,
            top_k: self.top_k_relationships,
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
        let keyframes = match args.kf_strategy {
            KfStrategyArg::None => KeyframeStrategy::None,
            KfStrategyArg::Periodic => KeyframeStrategy::Periodic {
                interval: args.kf_interval,
            },
            KfStrategyArg::Spatial => KeyframeStrategy::Spatial {
                translation: args.kf_translation,
                rotation: args.kf_rotation,
            },
            KfStrategyArg::Dynamic => KeyframeStrategy::Dynamic {
                translation: args.kf_translation,
                rotation: args.kf_rotation,
                iou_threshold: args.kf_iou_threshold,
            },
        };
        if args.kf_interval == 0 {
            return Err(ConfigError::new("--kf-interval 0", "at least 1"));
        }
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
            predicted_filter: args.predicted_filter.into(),
            keyframes,
            kf_mode: args.kf_mode.into(),
            merger: match args.merger {
                MergerArg::Gaussian => MergerKind::Gaussian,
                MergerArg::Kim => MergerKind::Kim(args.kim_classes.into()),
            },
            kim_point_stride: args.kim_point_stride,
            json: args.json,
            no_progress: args.no_progress,
            out: args.out,
            label_categories: args.label_categories.into(),
        };
        config.check()?;
        Ok(config)
    }
}

/// One frame's 2D scene graph, as FROSS takes it.
struct InputFrame {
    frame: u32,
    objects: Vec<FrameObject>,
    relationships: Vec<FrameRelationship>,
}

fn gt_frames(frames: &[inputs::GtFrame]) -> Vec<InputFrame> {
    frames
        .iter()
        .map(|f| {
            let (objects, relationships) = fross::lift::gt_frame_input(f);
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

/// The predictions of one scene's FROSS graph (for traces and tests).
#[must_use]
pub fn scene_predictions(scene: &str, graph: &SceneGraph) -> schema::predictions::ScenePredictions {
    gaussian_predictions(scene, graph)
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
    let rscan = (args.label_categories == LabelCategories::Scannet)
        .then(|| RscanLayout::new(&args.dataset));
    let (scenes, classes, predicates) = match &rscan {
        Some(rscan) => {
            let (classes, predicates) = fross_inputs::read_labels(rscan)?;
            (
                fross_inputs::read_split(rscan, args.split)?,
                classes,
                predicates,
            )
        }
        None => {
            let mapping = inputs::read_mapping(&layout)?;
            (
                inputs::read_split(&layout, args.split)?,
                mapping.vg_classes().to_vec(),
                mapping.vg_predicates().to_vec(),
            )
        }
    };
    let (num_classes, num_predicates) = (classes.len(), predicates.len());
    let predicted_lines;
    let mut gt_by_scene: HashMap<String, Vec<InputFrame>> = HashMap::new();
    let mut by_scene: HashMap<String, BTreeMap<u32, scene::FrameInput<'_>>> = HashMap::new();
    let input = if let FrossInput::Predictions(path) = &args.input {
        predicted_lines = predicted_2dsg::read(path, num_classes, num_predicates)?;
        for f in &predicted_lines {
            by_scene
                .entry(f.scene().to_owned())
                .or_default()
                .insert(f.frame(), scene::FrameInput::Predicted(f));
        }
        "predictions"
    } else {
        let gt = match &rscan {
            Some(rscan) => fross_inputs::read_gt_2dsg(rscan, args.split)?,
            None => inputs::read_gt_2dsg(&layout, args.split)?,
        };
        for (scene, frames) in gt {
            check_gt_predicates(&layout, args.split, &scene, &frames, num_predicates)?;
            check_gt_classes(&layout, args.split, &scene, &frames, num_classes)?;
            gt_by_scene.insert(scene, gt_frames(&frames));
        }
        for (scene, frames) in gt_by_scene {
            let map = by_scene.entry(scene).or_default();
            for f in frames {
                map.insert(
                    f.frame,
                    scene::FrameInput::Gt {
                        objects: f.objects,
                        relationships: f.relationships,
                    },
                );
            }
        }
        "gt-2dsg"
    };
    let outside_split = inputs::warn_frames_outside_split(&by_scene, &scenes, input, split);
    let total: usize = scenes
        .iter()
        .map(|s| by_scene.get(s).map_or(0, BTreeMap::len))
        .sum();
    let progress = if args.no_progress {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(total as u64)
    };
    progress.set_style(
        indicatif::ProgressStyle::with_template(
            "{msg:>16} [{bar:40}] {pos}/{len} frames, {elapsed} (eta {eta})",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    let run = scene::RunContext {
        layout: &layout,
        rscan,
        options: args.options(num_predicates),
        kim: args.kim_options(num_predicates),
        filter: args.filter_options(),
        keyframes: (args.keyframes, args.kf_mode),
        slam_poses: args.slam_poses,
        num_classes,
        progress,
    };
    let mut summary = RunSummary {
        merger: match args.merger {
            MergerKind::Gaussian => "gaussian",
            MergerKind::Kim(_) => "kim",
        },
        strategy: run.keyframes.0.name(),
        outside_split,
        ..RunSummary::default()
    };
    let mut out_scenes = Vec::with_capacity(scenes.len());
    let empty = BTreeMap::new();
    for scene in &scenes {
        run.progress.set_message(scene.clone());
        let frames = by_scene.get(scene).unwrap_or(&empty);
        if frames.is_empty() {
            tracing::warn!("scene {scene}: no 2D scene graphs in the input");
        }
        let merger = scene::run_scene(&run, scene, frames, &mut summary, on_frame)?;
        summary.nodes += merger.node_count();
        summary.edges += merger.edge_count();
        out_scenes.push(scene::scene_predictions(
            scene,
            &merger,
            args.kim_point_stride,
        ));
    }
    run.progress.finish_and_clear();
    let name = |v: &dyn std::fmt::Debug| format!("{v:?}").to_lowercase();
    let (kf_interval, kf_translation, kf_rotation, kf_iou_threshold) = args.keyframe_parameters();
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
            merger: summary.merger.to_owned(),
            predicted_filter: name(&args.predicted_filter),
            keyframes: KeyframeRecord {
                strategy: summary.strategy.to_owned(),
                interval: kf_interval,
                translation: kf_translation,
                rotation: kf_rotation,
                iou_threshold: kf_iou_threshold,
                mode: name(&args.kf_mode),
            },
        },
        num_object_classes: num_classes,
        num_predicates,
        object_classes: classes,
        predicates,
        frame_count: summary.frames as u64,
        keyframe_count: summary.keyframes as u64,
        scenes: out_scenes,
    };
    Ok((predictions, summary))
}

/// Runs the command: computes the predictions, writes them, prints the summary.
///
/// # Errors
/// Unreadable or inconsistent input files, or an unwritable output.
pub fn run(args: &FrossConfig) -> Result<()> {
    let (predictions, summary) = compute(args)?;
    predictions.write(&args.out)?;
    let mut out = crate::config::stdout();
    if args.json {
        writeln!(
            out,
            "{}",
            serde_json::to_string_pretty(&summary_json(&summary))?
        )?;
    } else {
        write!(out, "{}", summary_text(&summary))?;
        writeln!(out, "wrote {}", args.out.display())?;
    }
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
