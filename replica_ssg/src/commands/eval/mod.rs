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

use std::collections::HashMap;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use fross::eval::{
    Diagnosis, EvalReport, GtScene, MatchOptions, PredictedScene, UNMATCHED_RANK, evaluate,
    explain_scene,
};
use schema::predictions::Predictions;
use serde_json::{Value, json};

use super::fross::inputs;
use super::rscan::LabelCategories;
use crate::config::{ConfigError, SplitArg};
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
    #[arg(long, value_enum, default_value_t = LabelCategories::Replica)]
    pub label_categories: LabelCategories,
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
            label_categories: args.label_categories,
        })
    }
}

/// An evaluation with the names to print it.
#[derive(Clone, Debug)]
pub struct Evaluation {
    /// The scenes, in split order.
    pub scenes: Vec<String>,
    /// The results.
    pub report: EvalReport,
    /// Object class names.
    pub classes: Vec<String>,
    /// Predicate names.
    pub predicates: Vec<String>,
    /// The matching parameters.
    pub options: MatchOptions,
    /// With `explain`: why each triplet of `report.triplets` is missed (or that it is not).
    pub diagnoses: Vec<Diagnosis>,
    /// With `explain`: per scene, the predictions' node ids by node index (to name nodes).
    pub node_ids: Vec<Vec<u64>>,
}

/// The diagnosis of every triplet of every scene (in `report.triplets` order) and each scene's
/// node ids, for `--explain`.
#[must_use]
pub fn explain_all(
    pairs: &[(GtScene, PredictedScene)],
    node_ids: Vec<Vec<u64>>,
    options: &MatchOptions,
) -> (Vec<Diagnosis>, Vec<Vec<u64>>) {
    let diagnoses = pairs
        .iter()
        .flat_map(|(gt, predicted)| explain_scene(gt, predicted, options).1)
        .collect();
    (diagnoses, node_ids)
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

/// Evaluates the predictions (without printing).
///
/// # Errors
/// Unreadable or inconsistent files, named with their place.
pub fn compute(args: &EvalConfig) -> Result<Evaluation> {
    if args.label_categories == LabelCategories::Scannet {
        return super::rscan::evaluate::compute(args);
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
    let by_name: HashMap<&str, &schema::predictions::ScenePredictions> = predictions
        .scenes
        .iter()
        .map(|s| (s.scene.as_str(), s))
        .collect();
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
    let mut pairs = Vec::with_capacity(scenes.len());
    let mut node_ids = Vec::with_capacity(scenes.len());
    for scene in &scenes {
        let gt = gt_scene(&layout, scene, &mapping, &objects, &relationships)
            .with_context(|| format!("ground truth of scene {scene}"))?;
        let predicted = match by_name.get(scene.as_str()) {
            Some(s) => PredictedScene::from_predictions(s),
            None => {
                tracing::warn!(
                    "{}: no scene {scene}: all its objects count as unmatched",
                    args.predictions.display()
                );
                PredictedScene::default()
            }
        };
        node_ids.push(
            by_name
                .get(scene.as_str())
                .map_or_else(Vec::new, |s| s.nodes.iter().map(|n| n.id).collect()),
        );
        pairs.push((gt, predicted));
    }
    let options = MatchOptions::default();
    let report = evaluate(&pairs, &options, mapping.vg_classes().len() as u32);
    let (diagnoses, node_ids) = if args.explain {
        explain_all(&pairs, node_ids, &options)
    } else {
        (Vec::new(), Vec::new())
    };
    Ok(Evaluation {
        scenes,
        report,
        classes: mapping.vg_classes().to_vec(),
        predicates: mapping.vg_predicates().to_vec(),
        options,
        diagnoses,
        node_ids,
    })
}

/// The paper's short names of ReplicaSSG classes (supplement table), the name itself otherwise.
#[must_use]
pub fn short_name(name: &str) -> &str {
    match name {
        "basket" => "bskt.",
        "bottle" => "botl.",
        "cabinet" => "cab.",
        "counter" => "cntr.",
        "curtain" => "curt.",
        "pillow" => "pil.",
        "railing" => "rail.",
        "screen" => "scrn.",
        "shelf" => "shlf.",
        "toilet" => "toil.",
        "umbrella" => "umb.",
        "window" => "wind.",
        other => other,
    }
}

fn name(names: &[String], index: u32) -> &str {
    names.get(index as usize).map_or("?", String::as_str)
}

/// A per-class table in rows of at most 17 columns (as the paper's supplement lays them out),
/// values in percent with one decimal, the mean last.
fn class_table(out: &mut String, title: &str, cells: &[(String, f64)], mean: f64) {
    const PER_ROW: usize = 17;
    let _ = writeln!(out, "{title}");
    let width = cells
        .iter()
        .map(|(n, _)| n.len())
        .chain(std::iter::once(4))
        .max()
        .unwrap_or(4)
        .max(5)
        + 1;
    let mut rows: Vec<Vec<(String, String)>> = cells
        .chunks(PER_ROW)
        .map(|chunk| {
            chunk
                .iter()
                .map(|(n, v)| (n.clone(), format!("{:.1}", v * 100.0)))
                .collect()
        })
        .collect();
    if rows.is_empty() {
        rows.push(Vec::new());
    }
    if let Some(last) = rows.last_mut() {
        last.push(("mean".to_owned(), format!("{:.1}", mean * 100.0)));
    }
    for row in rows {
        let header: String = row.iter().map(|(n, _)| format!("{n:<width$}")).collect();
        let values: String = row.iter().map(|(_, v)| format!("{v:<width$}")).collect();
        let _ = writeln!(out, "{}", header.trim_end());
        let _ = writeln!(out, "{}", values.trim_end());
    }
}

/// The tables: the paper's main table layout (Rel., Obj., Pred. recall and mObj., mPred.), the
/// exact fractions, and the per-class tables (classes sorted by name).
#[must_use]
pub fn text_report(e: &Evaluation) -> String {
    let r = &e.report;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Evaluation threshold: {} m ({} scenes, {} objects, {} relationships)",
        e.options.radius_meters,
        e.scenes.len(),
        r.objects.len(),
        r.triplets.len()
    );
    let _ = writeln!(out, "{:<24}mRecall (%)", "Recall (%)");
    let _ = writeln!(
        out,
        "{:<8}{:<8}{:<8}{:<8}Pred.",
        "Rel.", "Obj.", "Pred.", "Obj."
    );
    let _ = writeln!(
        out,
        "{:<8.1}{:<8.1}{:<8.1}{:<8.1}{:.1}",
        r.relationship_recall() * 100.0,
        r.object_recall() * 100.0,
        r.predicate_recall() * 100.0,
        r.mean_object_recall() * 100.0,
        r.mean_predicate_recall() * 100.0
    );
    let hits = |f: &dyn Fn(&fross::eval::TripletResult) -> bool| {
        r.triplets.iter().filter(|t| f(t)).count()
    };
    let _ = writeln!(
        out,
        "relationship recall {} / {} = {}",
        hits(&|t| t.relationship_hit()),
        r.triplets.len(),
        r.relationship_recall()
    );
    let _ = writeln!(
        out,
        "object recall       {} / {} = {}",
        r.objects.iter().filter(|o| o.hit()).count(),
        r.objects.len(),
        r.object_recall()
    );
    let _ = writeln!(
        out,
        "predicate recall    {} / {} = {}",
        hits(&|t| t.predicate_hit()),
        r.triplets.len(),
        r.predicate_recall()
    );
    let _ = writeln!(
        out,
        "mean object recall {}, mean predicate recall {}",
        r.mean_object_recall(),
        r.mean_predicate_recall()
    );
    let mut objects: Vec<(String, f64)> = r
        .object_per_class
        .iter()
        .map(|c| (name(&e.classes, c.class).to_owned(), c.recall()))
        .collect();
    objects.sort_by(|a, b| a.0.cmp(&b.0));
    let objects: Vec<(String, f64)> = objects
        .into_iter()
        .map(|(n, v)| (short_name(&n).to_owned(), v))
        .collect();
    let mut predicates: Vec<(String, f64)> = r
        .predicate_per_class
        .iter()
        .map(|c| (name(&e.predicates, c.class).to_owned(), c.recall()))
        .collect();
    predicates.sort_by(|a, b| a.0.cmp(&b.0));
    let _ = writeln!(out);
    class_table(
        &mut out,
        "Object recall per class (%)",
        &objects,
        r.mean_object_recall(),
    );
    let _ = writeln!(out);
    class_table(
        &mut out,
        "Predicate recall per class (%)",
        &predicates,
        r.mean_predicate_recall(),
    );
    out
}

/// `--explain`: every missed relationship of [`Evaluation::diagnoses`], one line each:
/// `scene: subject (class) predicate object (class): reason`, nodes named by their ids.
#[must_use]
pub fn missed_report(e: &Evaluation) -> String {
    let mut out = String::new();
    let class_of: HashMap<(usize, u32), u32> = e
        .report
        .objects
        .iter()
        .map(|o| ((o.scene, o.id), o.class))
        .collect();
    let missed: Vec<_> = e
        .report
        .triplets
        .iter()
        .zip(&e.diagnoses)
        .filter(|(_, d)| !d.is_recalled())
        .collect();
    let _ = writeln!(
        out,
        "Missed relationships: {} of {}",
        missed.len(),
        e.report.triplets.len()
    );
    for (t, d) in missed {
        let ids = e.node_ids.get(t.scene).map_or(&[][..], Vec::as_slice);
        let node_name = |n: usize| ids.get(n).map_or_else(|| format!("#{n}"), u64::to_string);
        let object = |id: u32| {
            class_of.get(&(t.scene, id)).map_or_else(
                || id.to_string(),
                |&c| format!("{id} ({})", name(&e.classes, c)),
            )
        };
        let _ = writeln!(
            out,
            "{}: {} {} {}: {}",
            e.scenes.get(t.scene).map_or("?", String::as_str),
            object(t.subject_id),
            name(&e.predicates, t.predicate),
            object(t.object_id),
            d.describe(&node_name, &e.classes, &e.predicates)
        );
    }
    out
}

/// The JSON report, with the published `evaluate.py` field names (per-class values unrounded).
#[must_use]
pub fn json_report(e: &Evaluation) -> Value {
    let r = &e.report;
    let per_class = |values: &[fross::eval::ClassRecall], names: &[String]| {
        let mut entries: Vec<(String, f64, usize)> = values
            .iter()
            .map(|c| (name(names, c.class).to_owned(), c.recall(), c.total))
            .collect();
        entries.sort_by(|a, b| a.0.cmp(&b.0));
        let recalls: serde_json::Map<String, Value> = entries
            .iter()
            .map(|(n, v, _)| (n.clone(), json!(v)))
            .collect();
        let counts: serde_json::Map<String, Value> = entries
            .iter()
            .map(|(n, _, t)| (n.clone(), json!(t)))
            .collect();
        (Value::Object(recalls), Value::Object(counts))
    };
    let (object_per_class, object_counts) = per_class(&r.object_per_class, &e.classes);
    let (predicate_per_class, predicate_counts) = per_class(&r.predicate_per_class, &e.predicates);
    let scene = |i: usize| e.scenes.get(i).cloned().unwrap_or_default();
    let objects: Vec<Value> = r
        .objects
        .iter()
        .map(|o| {
            json!({"scan": scene(o.scene), "id": o.id, "class": name(&e.classes, o.class),
                   "node": o.node, "rank": o.rank})
        })
        .collect();
    let triplets: Vec<Value> = r
        .triplets
        .iter()
        .map(|t| {
            json!({"scan": scene(t.scene), "subject_id": t.subject_id, "object_id": t.object_id,
                   "predicate": name(&e.predicates, t.predicate),
                   "predicate_rank": t.predicate_rank,
                   "relationship_hit": t.relationship_hit()})
        })
        .collect();
    json!({
        "eval_overlap_threshold": e.options.radius_meters,
        "object_recall_at_1": r.object_recall(),
        "predicate_recall_at_1": r.predicate_recall(),
        "relationship_recall_at_1": r.relationship_recall(),
        "object_per_class": object_per_class,
        "object_mean_per_class": r.mean_object_recall(),
        "predicate_per_class": predicate_per_class,
        "predicate_mean_per_class": r.mean_predicate_recall(),
        "gt_counts": {"objects": object_counts, "predicates": predicate_counts},
        "ranks": {
            "note": format!("0-based rank of the ground-truth label in the sorted scores (ties: higher index first); {UNMATCHED_RANK} = unmatched object or no predicted edge"),
            "objects": objects,
            "relationships": triplets,
        },
    })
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
