//! Evaluation of predicted 3D scene graphs against ground truth (paper 4.1.3-4.1.4, supplement
//! A; docs/fross-spec.md section 4): one-to-one matching of predicted nodes to ground-truth objects
//! through their sample points ([`matching`]), then object, predicate and relationship recall
//! and their per-class means ([`recall`]), and why a relationship was missed ([`explain`]).

pub mod explain;
pub mod matching;
pub mod recall;

use std::collections::HashMap;

pub use explain::{Diagnosis, diagnose, explain_scene};
pub use matching::{MatchOptions, SceneMatch, match_scene};
pub use recall::{ClassRecall, EvalReport, ObjectResult, TripletResult, UNMATCHED_RANK, evaluate};

/// A ground-truth object of a scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GtObject {
    /// Instance id (`objects.json` id, `objectId` of the point cloud).
    pub id: u32,
    /// Class index (into `VisualGenome_list`).
    pub class: u32,
}

/// A ground-truth relationship triplet, by instance ids.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GtTriplet {
    /// Subject instance id.
    pub subject_id: u32,
    /// Object instance id.
    pub object_id: u32,
    /// Predicate index (into `VisualGenome_rel`).
    pub predicate: u32,
}

/// The ground truth of one scene.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GtScene {
    /// Scene name (for reports).
    pub name: String,
    /// The evaluated objects, in `objects.json` order (this order breaks matching ties).
    pub objects: Vec<GtObject>,
    /// The points of the instance cloud that belong to one of `objects`, in metres.
    pub points: Vec<[f64; 3]>,
    /// For each point, the index into `objects` of its object.
    pub point_objects: Vec<u32>,
    /// The relationships.
    pub triplets: Vec<GtTriplet>,
}

/// A predicted node: its class and sample points.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PredictedNode {
    /// Class index.
    pub class: u32,
    /// Sample points, in metres.
    pub points: Vec<[f64; 3]>,
}

/// A predicted edge between two nodes (indices into the scene's nodes) with its votes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PredictedEdge {
    /// Index of the subject node.
    pub subject: usize,
    /// Index of the object node.
    pub object: usize,
    /// Votes per predicate.
    pub counts: Vec<u32>,
}

/// The predictions of one scene.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PredictedScene {
    /// The nodes, in the order that breaks matching ties (the first node wins).
    pub nodes: Vec<PredictedNode>,
    /// The edges.
    pub edges: Vec<PredictedEdge>,
}

impl GtScene {
    /// The ground truth of scene `name` from its annotations: the objects of `objects` whose
    /// label maps through `mapping` to a Visual Genome class (unmapped and `unknown` labels are
    /// left out), the `relationships` (predicate by name in `VisualGenome_rel`, else its index),
    /// and the instance-cloud points (`points[i]` with `objectId` `point_ids[i]`) of those
    /// objects.
    #[must_use]
    pub fn from_annotations(
        name: &str,
        mapping: &schema::ClassMapping,
        objects: &schema::objects::ScanObjects,
        relationships: &[schema::Relationship],
        points: &[[f64; 3]],
        point_ids: &[u32],
    ) -> Self {
        let mut gt = Self {
            name: name.to_owned(),
            ..Self::default()
        };
        let mut index_of_id: HashMap<u32, u32> = HashMap::new();
        for entry in &objects.objects {
            let Some((class, _)) = mapping.vg_class_of(&entry.label) else {
                continue;
            };
            index_of_id.insert(entry.id.0, gt.objects.len() as u32);
            gt.objects.push(GtObject {
                id: entry.id.0,
                class: class.0 as u32,
            });
        }
        for r in relationships {
            let predicate = mapping
                .predicate_index(&r.predicate)
                .unwrap_or(r.predicate_index);
            gt.triplets.push(GtTriplet {
                subject_id: r.subject.0,
                object_id: r.object.0,
                predicate: predicate.0 as u32,
            });
        }
        for (point, id) in points.iter().zip(point_ids) {
            if let Some(&object) = index_of_id.get(id) {
                gt.points.push(*point);
                gt.point_objects.push(object);
            }
        }
        gt
    }
}

impl PredictedScene {
    /// The predictions of one scene (`schema::predictions`), as the evaluation takes them:
    /// nodes in file order, edges by node index (edges naming an unknown node are dropped).
    #[must_use]
    pub fn from_predictions(scene: &schema::predictions::ScenePredictions) -> Self {
        let index_of_id: HashMap<u64, usize> = scene
            .nodes
            .iter()
            .enumerate()
            .map(|(i, n)| (n.id, i))
            .collect();
        Self {
            nodes: scene
                .nodes
                .iter()
                .map(|n| PredictedNode {
                    class: n.class,
                    points: n.points.clone(),
                })
                .collect(),
            edges: scene
                .edges
                .iter()
                .filter_map(|e| {
                    Some(PredictedEdge {
                        subject: *index_of_id.get(&e.subject)?,
                        object: *index_of_id.get(&e.object)?,
                        counts: e.counts.clone(),
                    })
                })
                .collect(),
        }
    }
}
