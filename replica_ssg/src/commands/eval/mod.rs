//! `replica-ssg eval`: evaluates FROSS predictions against a split's ground truth
//! (docs/fross-spec.md section 4): one-to-one matching of predicted nodes to ground-truth objects
//! through their sample points, then relationship, object and predicate recall, their per-class
//! means, and the per-class tables laid out as in the paper.
//!
//! Ground truth per scene: the objects of `ReplicaSSG/objects.json` whose label maps through
//! `Replica2VisualGenome` to a class of `VisualGenome_list` (unmapped and `unknown` labels are
//! left out), the relationships of `ReplicaSSG/relationships.json` (predicate by name in
//! `VisualGenome_rel`) and the points of `data/<scene>/labels.instances.annotated.v2.ply` whose
//! `objectId` is one of those objects.

pub mod report;

use std::io::Write as _;
use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use fross::eval::GtScene;
use schema::predictions::Predictions;

pub use report::{
    Evaluation, SplitNames, evaluate_split, explain_all, json_report, missed_report, short_name,
    text_report,
};

use super::fross::inputs;
use crate::config::LabelCategoriesArg;
use crate::config::{ConfigError, SplitArg};
use schema::LabelCategories;
use schema::{ClassMapping, DatasetLayout, ObjectsFile, RelationshipsFile, Split};

/// Arguments of `replica-ssg eval`.
#[derive(Debug, Clone, clap::Args)]
pub struct EvalArgs {
    /// Dataset root (holds `data/`, `ReplicaSSG/`).
    #[arg(long)]
    pub dataset: PathBuf,
    /// The split to evaluate.
    #[arg(long, value_enum)]
    pub split: SplitArg,
    /// The predictions file written by `replica-ssg fross`.
    #[arg(long)]
    pub predictions: PathBuf,
    /// Print the results as JSON (the published `evaluate.py` fields) instead of tables.
    #[arg(long)]
    pub json: bool,
    /// Also list every missed relationship with the reason (subject or object unmatched, both
    /// merged into one node, edge missing, predicate outvoted with the votes, wrong class).
    #[arg(long)]
    pub explain: bool,
    /// `replica` (a ReplicaSSG root) or `scannet` (a 3RScan root: 3DSSG with the 20 ScanNet
    /// classes; docs/3rscan.md section 7).
    #[arg(long, value_enum, default_value_t = LabelCategoriesArg::Replica)]
    pub label_categories: LabelCategoriesArg,
}

/// What `replica-ssg eval` evaluates.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EvalConfig {
    /// Dataset root (holds `data/`, `ReplicaSSG/`).
    pub dataset: PathBuf,
    /// The split to evaluate.
    pub split: Split,
    /// The predictions file written by `replica-ssg fross`.
    pub predictions: PathBuf,
    /// Print the results as JSON instead of tables.
    pub json: bool,
    /// List the missed relationships with their reasons.
    pub explain: bool,
    /// ReplicaSSG or 3DSSG with the 20 ScanNet classes.
    pub label_categories: LabelCategories,
}

impl EvalConfig {
    /// Evaluates `predictions` on the test split of `dataset`, printing tables.
    #[must_use]
    pub fn new(dataset: impl Into<PathBuf>, predictions: impl Into<PathBuf>) -> Self {
        Self {
            dataset: dataset.into(),
            split: Split::Test,
            predictions: predictions.into(),
            json: false,
            explain: false,
            label_categories: LabelCategories::Replica,
        }
    }
}

impl TryFrom<EvalArgs> for EvalConfig {
    type Error = ConfigError;

    fn try_from(args: EvalArgs) -> Result<Self, ConfigError> {
        Ok(Self {
            dataset: args.dataset,
            split: args.split.into(),
            predictions: args.predictions,
            json: args.json,
            explain: args.explain,
            label_categories: args.label_categories.into(),
        })
    }
}

/// The ground truth of one scene.
fn gt_scene(
    layout: &DatasetLayout,
    scene: &str,
    mapping: &ClassMapping,
    objects: &ObjectsFile,
    relationships: &RelationshipsFile,
) -> Result<GtScene> {
    let Some(scene_objects) = objects.scan(scene) else {
        bail!(
            "{}: expected a scan {scene:?} (it is in the split)",
            layout.objects_json().display()
        );
    };
    let (points, ids) = inputs::read_instance_cloud(layout, scene)?;
    Ok(GtScene::from_annotations(
        scene,
        mapping,
        scene_objects,
        relationships.relationships_of(scene),
        &points,
        &ids,
    ))
}

/// Evaluates the predictions (without printing): ReplicaSSG here, 3DSSG with
/// `LabelCategories::Scannet` ([`super::rscan::evaluate`]).
///
/// # Errors
/// Unreadable or inconsistent files, named with their place.
pub fn compute(args: &EvalConfig) -> Result<Evaluation> {
    if args.label_categories == LabelCategories::Scannet {
        return super::rscan::evaluate::compute(
            &args.dataset,
            args.split,
            &args.predictions,
            args.explain,
        );
    }
    let layout = DatasetLayout::new(&args.dataset);
    let scenes = inputs::read_split(&layout, args.split)?;
    let mapping = inputs::read_mapping(&layout)?;
    let objects = inputs::read_objects(&layout)?;
    let relationships = inputs::read_relationships(&layout)?;
    let predictions = Predictions::read(&args.predictions)?;
    predictions.check_split(args.split, &args.predictions)?;
    if predictions.object_classes != mapping.vg_classes() {
        tracing::warn!(
            "{}: object classes differ from ReplicaSSG/replica_to_visual_genome.json",
            args.predictions.display()
        );
    }
    let outside: Vec<&str> = predictions
        .scenes
        .iter()
        .map(|s| s.scene.as_str())
        .filter(|name| !scenes.iter().any(|scene| scene == name))
        .collect();
    if !outside.is_empty() {
        tracing::warn!(
            "{}: {} scenes are not in the {} split and are not evaluated ({})",
            args.predictions.display(),
            outside.len(),
            args.split.short_name(),
            outside.join(", ")
        );
    }
    let ground_truth = scenes.iter().map(|scene| {
        gt_scene(&layout, scene, &mapping, &objects, &relationships)
            .with_context(|| format!("ground truth of scene {scene}"))
    });
    let names = SplitNames {
        scenes: scenes.clone(),
        classes: mapping.vg_classes().to_vec(),
        predicates: mapping.vg_predicates().to_vec(),
        unit: "scene",
    };
    evaluate_split(
        names,
        ground_truth,
        &predictions,
        &args.predictions,
        args.explain,
    )
}

/// Runs the command: evaluates and prints the tables (or JSON with `--json`).
///
/// # Errors
/// Unreadable or inconsistent files.
pub fn run(args: &EvalConfig) -> Result<()> {
    let evaluation = compute(args)?;
    let mut out = crate::config::stdout();
    if args.json {
        writeln!(
            out,
            "{}",
            serde_json::to_string_pretty(&json_report(&evaluation))?
        )?;
    } else {
        write!(out, "{}", text_report(&evaluation))?;
        if args.explain {
            writeln!(out)?;
            write!(out, "{}", missed_report(&evaluation))?;
        }
    }
    out.flush()?;
    Ok(())
}
