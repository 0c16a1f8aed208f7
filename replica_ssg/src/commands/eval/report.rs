//! What `eval` computes and prints, whatever the dataset: the [`Evaluation`] of a split (its
//! predictions matched to the ground truth, [`evaluate_split`]) and its text, `--explain` and
//! JSON reports. `eval` builds the ground truth of ReplicaSSG, `rscan::evaluate` that of 3DSSG.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;
use fross::eval::{
    Diagnosis, EvalReport, GtScene, MatchOptions, PredictedScene, UNMATCHED_RANK, evaluate,
    explain_scene,
};
use schema::predictions::{Predictions, ScenePredictions};
use serde_json::{Value, json};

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

/// The names of a split's evaluation: its scenes in split order, the object classes and the
/// predicates, and what a scene is called in messages (`scene`, or `scan` for 3RScan).
#[derive(Clone, Debug)]
pub struct SplitNames {
    /// The scenes, in split order.
    pub scenes: Vec<String>,
    /// Object class names.
    pub classes: Vec<String>,
    /// Predicate names.
    pub predicates: Vec<String>,
    /// `scene` or `scan`.
    pub unit: &'static str,
}

/// Matches the predictions of every scene of a split to its ground truth (`ground_truth`, one
/// per scene of `names.scenes`, in that order) with the published options; a scene without
/// predictions counts all its objects as unmatched (with a warning).
///
/// # Errors
/// The first ground truth that is an error.
pub fn evaluate_split(
    names: SplitNames,
    ground_truth: impl IntoIterator<Item = Result<GtScene>>,
    predictions: &Predictions,
    predictions_path: &Path,
    explain: bool,
) -> Result<Evaluation> {
    let by_name: HashMap<&str, &ScenePredictions> = predictions
        .scenes
        .iter()
        .map(|s| (s.scene.as_str(), s))
        .collect();
    let mut pairs = Vec::with_capacity(names.scenes.len());
    let mut node_ids = Vec::with_capacity(names.scenes.len());
    for (scene, gt) in names.scenes.iter().zip(ground_truth) {
        let gt = gt?;
        let predicted = match by_name.get(scene.as_str()) {
            Some(s) => PredictedScene::from_predictions(s),
            None => {
                tracing::warn!(
                    "{}: no {} {scene}: all its objects count as unmatched",
                    predictions_path.display(),
                    names.unit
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
    let report = evaluate(&pairs, &options, names.classes.len() as u32);
    let (diagnoses, node_ids) = if explain {
        explain_all(&pairs, node_ids, &options)
    } else {
        (Vec::new(), Vec::new())
    };
    Ok(Evaluation {
        scenes: names.scenes,
        report,
        classes: names.classes,
        predicates: names.predicates,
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
