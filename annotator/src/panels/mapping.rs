//! The class mapping editor: every Replica class of the scene, its Visual Genome class (a
//! searchable choice among the 150, or unknown) and how many objects it covers.

use super::ui_state::UiState;
use annotator_model::AnnotatorState;

/// The mapping panel.
pub fn mapping_ui(ui: &mut egui::Ui, state: &mut AnnotatorState, ui_state: &mut UiState) {
    ui.label("Replica classes of this scene; changes are saved to replica_to_visual_genome.json.");
    let label = ui.label("Search classes");
    ui.add(egui::TextEdit::singleline(&mut ui_state.mapping_search).desired_width(f32::INFINITY))
        .labelled_by(label.id);
    let search = ui_state.mapping_search.trim().to_lowercase();
    if let Some(class) = ui_state.mapping_editing.clone() {
        ui.separator();
        ui.strong(format!("Visual Genome class for {class}"));
        let label = ui.label("Search Visual Genome classes");
        let r = ui
            .add(egui::TextEdit::singleline(&mut ui_state.vg_search).desired_width(f32::INFINITY))
            .labelled_by(label.id);
        // Enter surrenders the field's focus: read it before taking focus back for typing.
        let entered = r.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
        if !entered {
            r.request_focus();
        }
        let vg_search = ui_state.vg_search.trim().to_lowercase();
        let mut choices: Vec<String> = std::iter::once("unknown".to_owned())
            .chain(state.docs.mapping.vg_classes().iter().cloned())
            .filter(|c| vg_search.is_empty() || c.contains(&vg_search))
            .collect();
        choices.sort_by_key(|c| !c.starts_with(&vg_search));
        let mut chosen = None;
        if entered {
            chosen = choices.first().cloned();
        }
        egui::ScrollArea::vertical()
            .id_salt("vg_classes")
            .max_height(180.0)
            .show(ui, |ui| {
                for c in &choices {
                    if ui.selectable_label(false, c).clicked() {
                        chosen = Some(c.clone());
                    }
                }
            });
        if ui.button("Cancel").clicked() || ui.input(|i| i.key_pressed(egui::Key::Escape)) {
            ui_state.mapping_editing = None;
        }
        if let Some(c) = chosen {
            state.set_mapping(&class, Some(&c));
            ui_state.mapping_editing = None;
        }
        ui.separator();
    }
    egui::ScrollArea::vertical()
        .id_salt("mapping")
        .show(ui, |ui| {
            egui::Grid::new("mapping_table")
                .striped(true)
                .num_columns(3)
                .show(ui, |ui| {
                    ui.strong("Replica class");
                    ui.strong("Visual Genome class");
                    ui.strong("objects");
                    ui.end_row();
                    for (class, vg, count) in state.scene_classes() {
                        if !search.is_empty()
                            && !class.contains(&search)
                            && !vg.as_deref().is_some_and(|v| v.contains(&search))
                        {
                            continue;
                        }
                        ui.label(&class);
                        let text = vg.unwrap_or_else(|| "(not mapped)".to_owned());
                        if ui
                            .button(text)
                            .on_hover_text(format!("choose the Visual Genome class of {class}"))
                            .clicked()
                        {
                            ui_state.mapping_editing = Some(class.clone());
                            ui_state.vg_search.clear();
                        }
                        ui.label(count.to_string());
                        ui.end_row();
                    }
                });
        });
}
