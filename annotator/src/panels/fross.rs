//! The FROSS tab: run FROSS on the open scene's rendered sequence (in the background, with
//! progress) or load a predictions file; choose what the 3D view draws; the evaluation against
//! the annotation (objects matched, relationships recalled) and, for a selected missed
//! relationship, why it is missed.

use std::path::Path;

use annotator_model::AnnotatorState;
use annotator_model::fross_layer::{BackgroundRun, FrossLayer, load_predictions};

use super::Action;
use crate::fross_view::{MATCHED, MISSED};

/// The tab's UI.
pub fn fross_ui(ui: &mut egui::Ui, state: &AnnotatorState, layer: &mut FrossLayer) -> Action {
    let mut action = Action::None;
    let Some(scene) = state.scene_name().map(str::to_owned) else {
        ui.label("No scene open.");
        return action;
    };
    ui.label("FROSS's 3D scene graph of this scene, evaluated against its annotation.");
    if let Some(run) = &layer.run {
        let (done, total) = run.counts();
        let fraction = if total == 0 {
            0.0
        } else {
            done as f32 / total as f32
        };
        ui.add(
            egui::ProgressBar::new(fraction).text(format!("FROSS: {done} / {total} frames")),
        );
        if ui.button("Cancel").clicked() {
            run.cancel();
        }
        ui.ctx().request_repaint();
    } else if ui
        .button("Run FROSS on the rendered sequence")
        .on_hover_text(
            "FROSS with the published settings on data/<scene>/sequence and the ground-truth 2D scene graphs of 2DSG/<split>.json",
        )
        .clicked()
    {
        layer.error = None;
        layer.run = Some(BackgroundRun::start(
            state.root(),
            &scene,
            state.docs.mapping.clone(),
        ));
        ui.ctx().request_repaint();
    }
    ui.horizontal(|ui| {
        let label = ui.label("Predictions file");
        ui.add(
            egui::TextEdit::singleline(&mut layer.predictions_path)
                .hint_text("predictions.json (replica-ssg fross --out)")
                .desired_width(220.0),
        )
        .labelled_by(label.id);
        if ui.button("Load").clicked() {
            match load_predictions(Path::new(layer.predictions_path.trim()), &scene) {
                Ok(graph) => layer.set_graph(graph),
                Err(e) => layer.error = Some(annotator_model::error_chain(&e)),
            }
        }
    });
    if let Some(e) = &layer.error {
        ui.colored_label(MISSED, format!("FROSS layer: {e}"));
    }
    let Some(graph) = &layer.graph else {
        return action;
    };
    ui.separator();
    ui.label(format!(
        "Graph: {} nodes, {} edges ({})",
        graph.predictions.nodes.len(),
        graph.predictions.edges.len(),
        graph.source
    ));
    ui.horizontal_wrapped(|ui| {
        ui.checkbox(&mut layer.show_nodes, "Ellipsoids (2 sigma)");
        ui.checkbox(&mut layer.show_edges, "Edges");
        ui.checkbox(&mut layer.show_truth, "Ground truth colouring");
    });
    let evaluation = match &layer.evaluation {
        None => return action,
        Some(Err(e)) => {
            ui.colored_label(MISSED, format!("No evaluation: {e}"));
            return action;
        }
        Some(Ok(e)) => e,
    };
    let report = &evaluation.report;
    let matched = report.objects.iter().filter(|o| o.node.is_some()).count();
    let recalled = evaluation
        .diagnoses
        .iter()
        .filter(|d| d.is_recalled())
        .count();
    ui.label(format!(
        "Objects matched: {matched} / {}   Relationships recalled: {recalled} / {}",
        report.objects.len(),
        report.triplets.len()
    ));
    ui.label("Select a relationship to see why it is missed:");
    let node_name = |n: usize| {
        graph
            .predictions
            .nodes
            .get(n)
            .map_or_else(|| format!("#{n}"), |node| node.id.to_string())
    };
    egui::ScrollArea::vertical()
        .max_height(260.0)
        .id_salt("fross_triplets")
        .show(ui, |ui| {
            for (index, (t, d)) in report
                .triplets
                .iter()
                .zip(&evaluation.diagnoses)
                .enumerate()
            {
                let text = format!(
                    "{} {} {} {}",
                    if d.is_recalled() {
                        "recalled:"
                    } else {
                        "missed:"
                    },
                    t.subject_id,
                    graph.predicate_name(t.predicate),
                    t.object_id
                );
                let color = if d.is_recalled() { MATCHED } else { MISSED };
                let selected = layer.selected_triplet == Some(index);
                let response =
                    ui.selectable_label(selected, egui::RichText::new(text).color(color));
                if response.clicked() {
                    layer.selected_triplet = (!selected).then_some(index);
                    if !selected {
                        action = Action::Select(t.subject_id);
                    }
                }
            }
        });
    if let Some(index) = layer.selected_triplet
        && let (Some(t), Some(d)) = (report.triplets.get(index), evaluation.diagnoses.get(index))
    {
        ui.separator();
        ui.label(format!(
            "{} ({}) {} {} ({})",
            t.subject_id,
            state.vg_class(t.subject_id).unwrap_or("?"),
            graph.predicate_name(t.predicate),
            t.object_id,
            state.vg_class(t.object_id).unwrap_or("?")
        ));
        ui.label(format!(
            "Why: {}",
            d.describe(&node_name, &graph.classes, &graph.predicates)
        ));
    }
    action
}
