//! Top bar, status bar (what is saved), the changed-on-disk dialog and the recovery notice.

use super::action::Action;
use super::ui_state::UiState;
use crate::viewport::{ViewMode, Viewport};
use annotator_model::AnnotatorState;
use annotator_model::camera::FlyCamera;
use annotator_model::storage::Resolution;

/// The top bar: scene switcher, view mode, undo/redo, help.
pub fn top_bar_ui(
    ui: &mut egui::Ui,
    state: &mut AnnotatorState,
    mode: &mut ViewMode,
    ui_state: &mut UiState,
) -> Action {
    let mut action = Action::None;
    ui.horizontal(|ui| {
        let current = state.scene_name().unwrap_or("(none)").to_owned();
        egui::ComboBox::from_label("Scene")
            .selected_text(&current)
            .show_ui(ui, |ui| {
                for s in &state.scenes {
                    if ui.selectable_label(*s == current, s).clicked() && *s != current {
                        action = Action::OpenScene(s.clone());
                    }
                }
            });
        if ui.button("All scenes").clicked() {
            action = Action::ShowPicker;
        }
        ui.separator();
        egui::ComboBox::from_label("View (P)")
            .selected_text(mode.label())
            .show_ui(ui, |ui| {
                for m in ViewMode::ALL {
                    ui.selectable_value(mode, m, m.label());
                }
            });
        ui.separator();
        if ui
            .add_enabled(state.history.num_undo() > 0, egui::Button::new("Undo"))
            .on_hover_text("Ctrl+Z")
            .clicked()
        {
            state.undo();
        }
        if ui
            .add_enabled(state.history.num_redo() > 0, egui::Button::new("Redo"))
            .on_hover_text("Ctrl+Shift+Z")
            .clicked()
        {
            state.redo();
        }
        ui.separator();
        if ui.button("Help (F1)").clicked() {
            ui_state.show_help = !ui_state.show_help;
        }
    });
    action
}

/// The status bar: save state of every file, last message, renderer, frames drawn in the last
/// second, camera.
pub fn status_bar_ui(
    ui: &mut egui::Ui,
    state: &AnnotatorState,
    viewport: &Viewport,
    camera: &FlyCamera,
    frames_last_second: usize,
) {
    ui.horizontal(|ui| {
        let summary = state.save_summary();
        let color = if state.all_saved() {
            egui::Color32::from_rgb(110, 200, 110)
        } else {
            egui::Color32::from_rgb(255, 140, 90)
        };
        ui.colored_label(color, summary);
        ui.separator();
        match &state.message {
            Some(Ok(m)) => {
                ui.label(m);
            }
            Some(Err(m)) => {
                ui.colored_label(egui::Color32::from_rgb(255, 120, 120), m);
            }
            None => {}
        }
        ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
            let p = camera.position;
            ui.weak(format!("camera ({:.2}, {:.2}, {:.2})", p.x, p.y, p.z));
            if let Some(fps) = viewport.render_fps() {
                ui.weak(format!(
                    "render {fps:.1} fps · ui {frames_last_second} frames/s"
                ));
            }
            if let Some(source) = &viewport.source {
                ui.weak(source.describe());
            }
        });
    });
}

/// The changed-on-disk dialog: reload, merge, or overwrite explicitly.
pub fn conflict_ui(ctx: &egui::Context, state: &mut AnnotatorState) {
    let Some(conflict) = &state.storage.conflict else {
        return;
    };
    let name = conflict.kind.file_name();
    let mut choice = None;
    egui::Modal::new(egui::Id::unique("conflict")).show(ctx, |ui| {
        ui.heading(format!("{name} changed on disk"));
        ui.label(
            "Another program (or annotator) wrote this file since it was read here. \
             Nothing was overwritten; your edits are kept in the journal.",
        );
        ui.label("Merge keeps their changes and adds yours; Reload drops yours for this file.");
        ui.horizontal(|ui| {
            if ui.button("Merge").clicked() {
                choice = Some(Resolution::Merge);
            }
            if ui.button("Reload from disk").clicked() {
                choice = Some(Resolution::Reload);
            }
            if ui.button("Overwrite with mine").clicked() {
                choice = Some(Resolution::Overwrite);
            }
        });
    });
    if let Some(c) = choice {
        let _error_shown_in_status = state.resolve(c);
    }
}

/// The notice of what was recovered from the journal at start.
pub fn recovered_ui(ctx: &egui::Context, state: &mut AnnotatorState) {
    let Some(text) = state.recovered.clone() else {
        return;
    };
    let mut close = false;
    egui::Window::new("Recovered work")
        .collapsible(false)
        .anchor(egui::Align2::CENTER_TOP, egui::vec2(0.0, 40.0))
        .show(ctx, |ui| {
            ui.label(&text);
            close = ui.button("OK").clicked();
        });
    if close {
        state.recovered = None;
    }
}
