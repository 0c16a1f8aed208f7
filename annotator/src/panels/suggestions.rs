//! The suggestions queue: geometric proposals with their reasons; accept (Y), reject (N), or
//! mark the pair "considered: no relationship" (C).

use super::action::Action;
use super::ui_state::UiState;
use annotator_model::AnnotatorState;

/// The suggestions panel.
pub fn suggestions_ui(
    ui: &mut egui::Ui,
    state: &mut AnnotatorState,
    ui_state: &mut UiState,
) -> Action {
    let mut action = Action::None;
    let boxes_from = match &state.scene {
        Some(s) if s.boxes_from_mesh => "oriented boxes and mesh extents",
        _ => "oriented boxes of info_semantic.json",
    };
    ui.label(format!(
        "{} suggestions from the {boxes_from}.",
        state.suggestions.len()
    ));
    ui.label("Y accept · N reject · C no relationship between the pair");
    if let Some(w) = state.scene.as_ref().and_then(|s| s.info_warning.clone()) {
        ui.colored_label(egui::Color32::from_rgb(255, 200, 80), w);
    }
    let n = state.suggestions.len();
    if n == 0 {
        ui.weak("Nothing to suggest.");
        return action;
    }
    ui_state.suggestion_cursor = ui_state.suggestion_cursor.min(n - 1);
    let mut accept = None;
    let mut reject = None;
    let mut none = None;
    let mut show_pair = None;
    egui::ScrollArea::vertical()
        .id_salt("suggestions")
        .show(ui, |ui| {
            for (i, s) in state.suggestions.iter().enumerate() {
                let current = i == ui_state.suggestion_cursor;
                let title = format!(
                    "{} {} {}",
                    state.object_label(s.subject),
                    s.predicate,
                    state.object_label(s.object)
                );
                let r = ui.selectable_label(current, egui::RichText::new(title).strong());
                if r.clicked() {
                    ui_state.suggestion_cursor = i;
                    show_pair = Some((s.subject, s.object));
                }
                if r.double_clicked() {
                    action = Action::LookAt(s.subject);
                }
                ui.label(&s.reason);
                if current {
                    ui.horizontal(|ui| {
                        if ui.button("Accept (Y)").clicked() {
                            accept = Some(i);
                        }
                        if ui.button("Reject (N)").clicked() {
                            reject = Some(i);
                        }
                        if ui.button("No relationship (C)").clicked() {
                            none = Some((s.subject, s.object));
                        }
                    });
                }
                ui.separator();
            }
        });
    if let Some(i) = accept {
        let _refusal_shown_in_status = state.accept_suggestion(i);
    }
    if let Some(i) = reject {
        state.reject_suggestion(i);
    }
    if let Some((a, b)) = none {
        state.mark_considered(a, b, true);
    }
    // Clicking a suggestion shows its pair as subject and object (highlighted in 3D).
    if let Some((a, b)) = show_pair {
        state.selected = Some(a);
        state.draft.subject = Some(a);
        state.draft.object = Some(b);
    }
    action
}
