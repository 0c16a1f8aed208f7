//! Evaluation of predicted 3D scene graphs against ground truth (paper 4.1.3-4.1.4, supplement
//! A; docs/fross-spec.md section 4): one-to-one matching of predicted nodes to ground-truth objects
//! through their sample points ([`matching`]), then object, predicate and relationship recall
//! and their per-class means ([`recall`]).

pub mod matching;
pub mod recall;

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
