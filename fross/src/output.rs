//! A scene's graph as predictions (`schema::predictions`): what `replica-ssg fross` writes and
//! the annotator's FROSS layer draws. Nodes in slot order with their ids, edges by node id.

use std::collections::HashMap;

use schema::predictions::{PredictedEdge, PredictedNode, ScenePredictions};

use crate::graph::{GlobalGraph, SceneGraph, WeightMode};
use crate::kim::KimGraph;

/// The predictions of a global graph: `node(view)` gives each live node's slot and prediction;
/// the edges (slots translated to node ids) and the frame count come from the graph.
fn predictions_of<G: GlobalGraph>(
    scene: &str,
    graph: &G,
    mut node: impl FnMut(G::Node<'_>) -> (u32, PredictedNode),
) -> ScenePredictions {
    let mut id_of_slot: HashMap<u32, u64> = HashMap::new();
    let nodes = graph
        .nodes()
        .map(|view| {
            let (slot, predicted) = node(view);
            id_of_slot.insert(slot, predicted.id);
            predicted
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

/// The predictions of one FROSS graph; a node's weight follows the graph's [`WeightMode`].
#[must_use]
pub fn gaussian_predictions(scene: &str, graph: &SceneGraph) -> ScenePredictions {
    let weights = graph.options().weights;
    predictions_of(scene, graph, |n| {
        let node = PredictedNode {
            id: n.id,
            class: n.class,
            mean: n.gaussian.mean.to_array(),
            covariance: crate::gaussian::to_rows(&n.gaussian.covariance),
            weight: match weights {
                WeightMode::Points => n.points.len() as f64,
                WeightMode::Detections => n.detections as f64,
            },
            detections: n.detections,
            points: n.points.iter().map(glam::DVec3::to_array).collect(),
            class_scores: None,
        };
        (n.slot, node)
    })
}

/// The predictions of one Kim et al. graph; nodes keep every `stride`-th point (`main.py`:
/// [`crate::kim::OUTPUT_POINT_STRIDE`]) and their class scores.
#[must_use]
pub fn kim_predictions(scene: &str, graph: &KimGraph, stride: usize) -> ScenePredictions {
    predictions_of(scene, graph, |n| {
        let node = PredictedNode {
            id: n.id,
            class: n.top_class(),
            mean: n.gaussian.mean.to_array(),
            covariance: crate::gaussian::to_rows(&n.gaussian.covariance),
            weight: n.points.len() as f64,
            detections: n.detections,
            points: n
                .points
                .iter()
                .step_by(stride.max(1))
                .map(glam::DVec3::to_array)
                .collect(),
            class_scores: Some(n.class_scores.to_vec()),
        };
        (n.slot, node)
    })
}
