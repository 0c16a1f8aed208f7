//! Object, predicate and relationship recall and their per-class means (docs/fross-spec.md section 4).
//!
//! Recalls are summed over all scenes, then divided. A predicted node's class scores are one-hot
//! and an edge's predicate scores are its votes; ranks sort scores in descending order with ties
//! putting the *higher* index first (the published evaluation's order), and recall counts rank 0.

use std::collections::{BTreeMap, HashMap};

use super::matching::{MatchOptions, match_scene};
use super::{GtScene, PredictedScene};

/// Rank given to an unmatched object, or a triplet without a predicted edge.
pub const UNMATCHED_RANK: usize = 99_999;

/// The evaluation of one ground-truth object.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ObjectResult {
    /// Index of the scene.
    pub scene: usize,
    /// Instance id.
    pub id: u32,
    /// Ground-truth class.
    pub class: u32,
    /// The matched node (index into the scene's predicted nodes).
    pub node: Option<usize>,
    /// Rank of the ground-truth class in the node's class scores ([`UNMATCHED_RANK`] if none).
    pub rank: usize,
}

impl ObjectResult {
    /// Whether the object counts for object recall.
    #[must_use]
    pub fn hit(&self) -> bool {
        self.rank == 0
    }
}

/// The evaluation of one ground-truth triplet.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TripletResult {
    /// Index of the scene.
    pub scene: usize,
    /// Subject instance id.
    pub subject_id: u32,
    /// Object instance id.
    pub object_id: u32,
    /// Ground-truth predicate.
    pub predicate: u32,
    /// Rank of the predicate in the edge's votes ([`UNMATCHED_RANK`] without an edge).
    pub predicate_rank: usize,
    /// Whether both matched nodes also have the ground-truth classes.
    pub classes_match: bool,
}

impl TripletResult {
    /// Whether the triplet counts for predicate recall.
    #[must_use]
    pub fn predicate_hit(&self) -> bool {
        self.predicate_rank == 0
    }

    /// Whether the triplet counts for relationship recall.
    #[must_use]
    pub fn relationship_hit(&self) -> bool {
        self.predicate_rank == 0 && self.classes_match
    }
}

/// Recall of one class.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ClassRecall {
    /// Class (object class or predicate) index.
    pub class: u32,
    /// Hits.
    pub hits: usize,
    /// Ground-truth instances.
    pub total: usize,
}

/// Counts one ground-truth instance of `class` in `classes`, a hit when `hit`.
fn count_class(classes: &mut BTreeMap<u32, ClassRecall>, class: u32, hit: bool) {
    let entry = classes.entry(class).or_insert(ClassRecall {
        class,
        hits: 0,
        total: 0,
    });
    entry.total += 1;
    entry.hits += usize::from(hit);
}

impl ClassRecall {
    /// `hits / total`.
    #[must_use]
    pub fn recall(&self) -> f64 {
        self.hits as f64 / self.total as f64
    }
}

/// The evaluation of a split.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EvalReport {
    /// Per ground-truth object, scene by scene in `objects` order.
    pub objects: Vec<ObjectResult>,
    /// Per ground-truth triplet, scene by scene in annotation order.
    pub triplets: Vec<TripletResult>,
    /// Object recall per ground-truth class, ascending class index.
    pub object_per_class: Vec<ClassRecall>,
    /// Predicate recall per ground-truth predicate, ascending predicate index.
    pub predicate_per_class: Vec<ClassRecall>,
}

fn ratio(hits: usize, total: usize) -> f64 {
    if total == 0 {
        0.0
    } else {
        hits as f64 / total as f64
    }
}

fn mean(values: &[ClassRecall]) -> f64 {
    if values.is_empty() {
        0.0
    } else {
        values.iter().map(ClassRecall::recall).sum::<f64>() / values.len() as f64
    }
}

impl EvalReport {
    /// Share of ground-truth objects whose matched node has their class.
    #[must_use]
    pub fn object_recall(&self) -> f64 {
        ratio(
            self.objects.iter().filter(|o| o.hit()).count(),
            self.objects.len(),
        )
    }

    /// Share of ground-truth triplets whose matched nodes have an edge voting their predicate.
    #[must_use]
    pub fn predicate_recall(&self) -> f64 {
        ratio(
            self.triplets.iter().filter(|t| t.predicate_hit()).count(),
            self.triplets.len(),
        )
    }

    /// As predicate recall, with both nodes' classes right too.
    #[must_use]
    pub fn relationship_recall(&self) -> f64 {
        ratio(
            self.triplets
                .iter()
                .filter(|t| t.relationship_hit())
                .count(),
            self.triplets.len(),
        )
    }

    /// Object recall averaged over the classes of the ground truth.
    #[must_use]
    pub fn mean_object_recall(&self) -> f64 {
        mean(&self.object_per_class)
    }

    /// Predicate recall averaged over the predicates of the ground truth.
    #[must_use]
    pub fn mean_predicate_recall(&self) -> f64 {
        mean(&self.predicate_per_class)
    }
}

/// Rank of `target` in a one-hot score vector over `num_classes` classes with `predicted` at 1:
/// descending scores, ties the higher index first.
fn one_hot_rank(predicted: u32, target: u32, num_classes: u32) -> usize {
    if predicted == target {
        return 0;
    }
    // After `predicted`: the zeros from the highest index down.
    let above = num_classes.saturating_sub(target + 1) as usize;
    1 + above - usize::from(predicted > target)
}

/// Rank of `target` in a vote vector: descending counts, ties the higher index first.
fn vote_rank(counts: &[u32], target: u32) -> usize {
    let Some(&own) = counts.get(target as usize) else {
        return UNMATCHED_RANK;
    };
    counts
        .iter()
        .enumerate()
        .filter(|&(index, &c)| c > own || (c == own && index > target as usize))
        .count()
}

/// Evaluates the predictions of every scene against its ground truth; `num_classes` is the
/// length of the object class list (for ranks).
#[must_use]
pub fn evaluate(
    scenes: &[(GtScene, PredictedScene)],
    options: &MatchOptions,
    num_classes: u32,
) -> EvalReport {
    let mut report = EvalReport::default();
    let mut object_classes: BTreeMap<u32, ClassRecall> = BTreeMap::new();
    let mut predicate_classes: BTreeMap<u32, ClassRecall> = BTreeMap::new();
    for (scene_index, (gt, predicted)) in scenes.iter().enumerate() {
        let matching = match_scene(gt, &predicted.nodes, options);
        let mut node_of_id: HashMap<u32, (usize, u32)> = HashMap::new();
        for (object, node) in gt.objects.iter().zip(&matching.object_to_node) {
            let rank = match node {
                Some(n) => {
                    let class = predicted.nodes[*n].class;
                    node_of_id.insert(object.id, (*n, class));
                    one_hot_rank(class, object.class, num_classes)
                }
                None => UNMATCHED_RANK,
            };
            count_class(&mut object_classes, object.class, rank == 0);
            report.objects.push(ObjectResult {
                scene: scene_index,
                id: object.id,
                class: object.class,
                node: *node,
                rank,
            });
        }
        let class_of_id: HashMap<u32, u32> = gt.objects.iter().map(|o| (o.id, o.class)).collect();
        let mut edge_of: HashMap<(usize, usize), &[u32]> = HashMap::new();
        for edge in &predicted.edges {
            if edge.counts.iter().any(|&c| c > 0) {
                edge_of.insert((edge.subject, edge.object), &edge.counts);
            }
        }
        for triplet in &gt.triplets {
            let s = node_of_id.get(&triplet.subject_id);
            let o = node_of_id.get(&triplet.object_id);
            let (predicate_rank, classes_match) = match (s, o) {
                (Some(&(s_node, s_class)), Some(&(o_node, o_class))) => {
                    let rank = edge_of
                        .get(&(s_node, o_node))
                        .map_or(UNMATCHED_RANK, |counts| {
                            vote_rank(counts, triplet.predicate)
                        });
                    let classes = class_of_id.get(&triplet.subject_id) == Some(&s_class)
                        && class_of_id.get(&triplet.object_id) == Some(&o_class);
                    (rank, classes)
                }
                _ => (UNMATCHED_RANK, false),
            };
            count_class(
                &mut predicate_classes,
                triplet.predicate,
                predicate_rank == 0,
            );
            report.triplets.push(TripletResult {
                scene: scene_index,
                subject_id: triplet.subject_id,
                object_id: triplet.object_id,
                predicate: triplet.predicate,
                predicate_rank,
                classes_match,
            });
        }
    }
    report.object_per_class = object_classes.into_values().collect();
    report.predicate_per_class = predicate_classes.into_values().collect();
    report
}
