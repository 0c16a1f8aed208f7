//! The error screen and the scene picker.

use annotator_model::AnnotatorState;

/// The error screen: what went wrong, and a field to open another dataset root. Returns the
/// path to open when the user asks.
pub fn error_ui(ui: &mut egui::Ui, message: &str, path: &mut String) -> Option<String> {
    let mut open = None;
    egui::CentralPanel::default().show(ui, |ui| {
        ui.heading("Cannot open the dataset");
        ui.add_space(8.0);
        ui.colored_label(egui::Color32::from_rgb(255, 120, 120), message);
        ui.add_space(16.0);
        ui.horizontal(|ui| {
            let label = ui.label("Dataset root:");
            ui.add(egui::TextEdit::singleline(path).desired_width(400.0))
                .labelled_by(label.id);
            if ui.button("Open").clicked() {
                open = Some(path.clone());
            }
        });
    });
    open
}

/// The scene picker: every scene with its number of relationships. Returns the chosen one.
pub fn scene_picker_ui(ui: &mut egui::Ui, state: &AnnotatorState) -> Option<String> {
    let mut chosen = None;
    egui::CentralPanel::default().show(ui, |ui| {
        ui.heading("Choose a scene");
        ui.label(format!("Dataset: {}", state.root().display()));
        if let Some(r) = &state.recovered {
            ui.colored_label(egui::Color32::from_rgb(255, 200, 80), r);
        }
        ui.add_space(8.0);
        if state.scenes.is_empty() {
            ui.label(
                "This dataset has no scenes (no data/<scene> folder and no scan in objects.json).",
            );
        }
        egui::ScrollArea::vertical().show(ui, |ui| {
            for scene in &state.scenes {
                let n = state.docs.relationships.relationships_of(scene).len();
                let k = state.docs.trajectories.keyframes_of(scene).len();
                if ui
                    .button(format!("{scene}  ({n} relationships, {k} keyframes)"))
                    .clicked()
                {
                    chosen = Some(scene.clone());
                }
            }
        });
    });
    chosen
}
