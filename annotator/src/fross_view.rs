//! The FROSS layer in the 3D view: each node's Gaussian as its 2-sigma ellipsoid outline
//! (exact projection, `renderer::overlay`) in its class colour, labelled `id class` at the
//! projected mean; edges as arrows from subject to object labelled with the top predicate; and,
//! with an evaluation, the ground truth coloured: a ring at each evaluated object's box centre
//! (green matched, red not) and a dashed line per annotated relationship (green recalled, red
//! missed; the selected one thick and yellow with its reason).

use egui::{Color32, Painter, Pos2, Rect, Shape, Stroke, Vec2};
use glam::{DVec2, DVec3};
use renderer::overlay::{DEFAULT_SIGMA, GraphView, class_color, predicate_color, text_color_on};
use schema::{Intrinsics, Pose};

use annotator_model::AnnotatorState;
use annotator_model::fross_layer::FrossLayer;

/// Green of matched objects and recalled relationships.
pub const MATCHED: Color32 = Color32::from_rgb(40, 200, 70);
/// Red of unmatched objects and missed relationships.
pub const MISSED: Color32 = Color32::from_rgb(235, 50, 50);
/// The selected relationship.
pub const SELECTED: Color32 = Color32::from_rgb(255, 230, 0);
/// Radius of the dot at each node's projected mean (points).
pub const MEAN_DOT_RADIUS: f32 = 3.5;

/// How camera pixels map onto the view rectangle: the camera (pose, intrinsics at the rendered
/// resolution) and the rectangle the rendered image is stretched over.
#[derive(Clone, Copy, Debug)]
pub struct ViewMapping {
    /// Camera-to-world pose.
    pub pose: Pose,
    /// Intrinsics of the rendered image.
    pub intrinsics: Intrinsics,
    /// The view rectangle on screen.
    pub rect: Rect,
}

impl ViewMapping {
    /// A camera pixel position on screen.
    #[must_use]
    pub fn to_screen(&self, px: DVec2) -> Pos2 {
        let k = &self.intrinsics;
        Pos2::new(
            self.rect.min.x + (px.x / f64::from(k.width.max(1))) as f32 * self.rect.width(),
            self.rect.min.y + (px.y / f64::from(k.height.max(1))) as f32 * self.rect.height(),
        )
    }

    /// A world point on screen (`None` behind the camera).
    #[must_use]
    pub fn world_to_screen(&self, point: DVec3) -> Option<Pos2> {
        annotator_model::camera::project(&self.pose, &self.intrinsics, point)
            .map(|px| self.to_screen(px))
    }
}

/// Where a node was drawn (for tests and picking).
#[derive(Clone, Debug, PartialEq)]
pub struct NodeMark {
    /// The node's id in the predictions.
    pub id: u64,
    /// Its projected mean on screen.
    pub mean: Pos2,
    /// The centre of its ellipse outline on screen, when the ellipsoid is wholly in front.
    pub ellipse_center: Option<Pos2>,
}

fn color(rgb: [u8; 3]) -> Color32 {
    Color32::from_rgb(rgb[0], rgb[1], rgb[2])
}

/// A label with a filled background in `background`, its left-top corner at `at`.
fn label(painter: &Painter, at: Pos2, text: String, background: Color32) {
    let text_rgb = text_color_on([background.r(), background.g(), background.b()]);
    let galley = painter.layout_no_wrap(text, egui::FontId::proportional(11.0), color(text_rgb));
    let rect = Rect::from_min_size(at, galley.size()).expand(1.5);
    painter.rect_filled(rect, 2.0, background.gamma_multiply(0.85));
    painter.galley(at, galley, Color32::WHITE);
}

/// Draws the layer over the view; returns where the nodes went.
pub fn paint_fross(
    painter: &Painter,
    view: &ViewMapping,
    layer: &FrossLayer,
    state: &AnnotatorState,
) -> Vec<NodeMark> {
    let Some(graph) = &layer.graph else {
        return Vec::new();
    };
    let projected = GraphView::project(
        &graph.predictions,
        DEFAULT_SIGMA,
        &view.pose,
        &view.intrinsics,
    );
    if layer.show_truth
        && let Some(Ok(evaluation)) = &layer.evaluation
    {
        paint_truth(painter, view, layer, state, evaluation);
    }
    if layer.show_edges {
        for edge in &projected.edges {
            let (from, to) = (view.to_screen(edge.from), view.to_screen(edge.to));
            let c = color(predicate_color(edge.predicate));
            painter.arrow(from, to - from, Stroke::new(2.0, c));
            let mid = from + (to - from) * 0.5;
            label(
                painter,
                mid + Vec2::new(3.0, -14.0),
                graph.predicate_name(edge.predicate).to_owned(),
                c,
            );
        }
    }
    let mut marks = Vec::new();
    for node in &projected.nodes {
        let Some(mean) = node.mean else {
            continue;
        };
        let mean = view.to_screen(mean);
        let c = color(class_color(node.class));
        let ellipse_center = node.ellipse.map(|e| {
            if layer.show_nodes {
                let outline: Vec<Pos2> = e
                    .outline(64)
                    .into_iter()
                    .map(|p| view.to_screen(p))
                    .collect();
                painter.add(Shape::closed_line(outline, Stroke::new(2.0, c)));
            }
            view.to_screen(e.center)
        });
        if layer.show_nodes {
            label(
                painter,
                mean + Vec2::new(6.0, 2.0),
                format!("{} {}", node.id, graph.class_name(node.class)),
                c,
            );
        }
        marks.push(NodeMark {
            id: node.id,
            mean,
            ellipse_center,
        });
    }
    // The dots last, so that nothing covers a projected mean.
    if layer.show_nodes {
        for (mark, node) in marks
            .iter()
            .zip(projected.nodes.iter().filter(|n| n.mean.is_some()))
        {
            painter.circle(
                mark.mean,
                MEAN_DOT_RADIUS,
                color(class_color(node.class)),
                Stroke::new(1.0, Color32::BLACK),
            );
        }
    }
    marks
}

fn paint_truth(
    painter: &Painter,
    view: &ViewMapping,
    layer: &FrossLayer,
    state: &AnnotatorState,
    evaluation: &annotator_model::fross_layer::LayerEvaluation,
) {
    let Some(scene) = &state.scene else {
        return;
    };
    let centre = |id: u32| {
        scene
            .boxes
            .get(&id)
            .and_then(|b| view.world_to_screen(b.center))
    };
    for (index, (t, d)) in evaluation
        .report
        .triplets
        .iter()
        .zip(&evaluation.diagnoses)
        .enumerate()
    {
        let (Some(a), Some(b)) = (centre(t.subject_id), centre(t.object_id)) else {
            continue;
        };
        let selected = layer.selected_triplet == Some(index);
        let (c, width) = match (selected, d.is_recalled()) {
            (true, _) => (SELECTED, 4.0),
            (false, true) => (MATCHED, 1.5),
            (false, false) => (MISSED, 1.5),
        };
        painter.extend(Shape::dashed_line(&[a, b], Stroke::new(width, c), 7.0, 4.0));
    }
    for o in &evaluation.report.objects {
        let Some(at) = centre(o.id) else {
            continue;
        };
        let c = if o.node.is_some() { MATCHED } else { MISSED };
        painter.circle_stroke(at, 7.0, Stroke::new(2.5, c));
    }
}

/// The tint of each evaluated object's pixels: green matched, red unmatched.
#[must_use]
pub fn truth_tints(layer: &FrossLayer) -> std::collections::BTreeMap<u32, [u8; 3]> {
    let mut tints = std::collections::BTreeMap::new();
    if !layer.show_truth {
        return tints;
    }
    if let Some(Ok(e)) = &layer.evaluation {
        for o in &e.report.objects {
            let c = if o.node.is_some() { MATCHED } else { MISSED };
            tints.insert(o.id, [c.r(), c.g(), c.b()]);
        }
    }
    tints
}

#[cfg(test)]
mod tests {
    use super::*;
    use annotator_model::fross_layer::LayerGraph;
    use schema::predictions::{PredictedNode, ScenePredictions};

    #[test]
    fn a_node_is_drawn_where_its_mean_projects() {
        // A camera at the origin looking along +x, 960 x 540 at 90 degrees (fx = 480), stretched
        // over a 480 x 270 rectangle at (100, 50): the mean (4, -1, 0.5) is at camera
        // (1, -0.5, 4), pixel (480 + 480 / 4, 270 - 480 * 0.5 / 4) = (600, 210), on screen
        // (100 + 300, 50 + 105).
        let view = ViewMapping {
            pose: Pose::from_yaw_pitch(DVec3::ZERO, 0.0, 0.0),
            intrinsics: Intrinsics::from_hfov(960, 540, 90.0),
            rect: Rect::from_min_size(Pos2::new(100.0, 50.0), Vec2::new(480.0, 270.0)),
        };
        let mean = DVec3::new(4.0, -1.0, 0.5);
        assert_eq!(view.world_to_screen(mean), Some(Pos2::new(400.0, 155.0)));
        let mut layer = FrossLayer::new();
        layer.set_graph(LayerGraph {
            predictions: ScenePredictions {
                scene: "s".into(),
                frames: 1,
                nodes: vec![PredictedNode {
                    id: 7,
                    class: 3,
                    mean: mean.to_array(),
                    covariance: [[0.01, 0.0, 0.0], [0.0, 0.01, 0.0], [0.0, 0.0, 0.01]],
                    weight: 1.0,
                    detections: 1,
                    points: Vec::new(),
                    class_scores: None,
                }],
                edges: Vec::new(),
            },
            classes: vec!["a".into(); 4],
            predicates: Vec::new(),
            source: "test".into(),
        });
        let dir = tempfile::tempdir().expect("dir");
        let mapping = annotator_model::testing::published_mapping_json().expect("mapping");
        annotator_model::testing::write_tiny_dataset(dir.path(), &mapping).expect("tiny");
        let state = AnnotatorState::open(dir.path()).expect("opens");
        let ctx = egui::Context::default();
        let mut marks = Vec::new();
        let mut output = ctx.run_ui(egui::RawInput::default(), |ui| {
            marks = paint_fross(ui.painter(), &view, &layer, &state);
        });
        output.textures_delta.clear();
        assert_eq!(marks.len(), 1);
        assert_eq!(marks[0].id, 7);
        assert!((marks[0].mean - Pos2::new(400.0, 155.0)).length() < 1e-3);
        // An isotropic ellipsoid off the axis: its outline's centre is near (not at) the mean.
        let centre = marks[0].ellipse_center.expect("in front");
        assert!((centre - marks[0].mean).length() < 2.0, "{centre:?}");
    }
}
