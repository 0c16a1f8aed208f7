//! The objects panel: searchable list, filter for objects without relationships, review
//! coverage (objects and nearby pairs nobody has looked at).

use super::action::Action;
use super::ui_state::UiState;
use annotator_model::AnnotatorState;

/// Whether an object row matches the search text (id, Replica or Visual Genome class).
#[must_use]
pub fn row_matches(row: &annotator_model::state::ObjectRow, search: &str) -> bool {
    let search = search.trim().to_lowercase();
    search.is_empty()
        || row.id.to_string() == search
        || row.replica_class.to_lowercase().contains(&search)
        || row
            .vg_class
            .as_deref()
            .is_some_and(|v| v.to_lowercase().contains(&search))
}

/// The objects panel.
pub fn objects_ui(ui: &mut egui::Ui, state: &mut AnnotatorState, ui_state: &mut UiState) -> Action {
    let mut action = Action::None;
    ui.heading("Objects");
    let label = ui.label("Search objects");
    let search = ui.add(
        egui::TextEdit::singleline(&mut ui_state.object_search)
            .hint_text("id or class  (/)")
            .desired_width(f32::INFINITY),
    );
    let search = search.labelled_by(label.id);
    if ui_state.focus_object_search {
        search.request_focus();
        ui_state.focus_object_search = false;
    }
    ui.checkbox(
        &mut ui_state.only_unrelated,
        "Only objects without relationships",
    );
    ui.horizontal(|ui| {
        let selected = state.selected;
        if ui
            .add_enabled(
                selected.is_some(),
                egui::Button::new("Look at selected (F)"),
            )
            .clicked()
            && let Some(id) = selected
        {
            action = Action::LookAt(id);
        }
        if ui
            .add_enabled(selected.is_some(), egui::Button::new("Mark object done"))
            .clicked()
            && let Some(id) = selected
        {
            state.mark_considered(id, id, true);
        }
    });
    let coverage = state.coverage();
    ui.label(format!(
        "Not looked at yet: {} of {} objects, {} of {} nearby pairs",
        coverage.unvisited_objects.len(),
        coverage.num_objects,
        coverage.unvisited_pairs.len(),
        coverage.num_pairs
    ));
    egui::CollapsingHeader::new("Nearby pairs nobody looked at")
        .default_open(false)
        .show(ui, |ui| {
            egui::ScrollArea::vertical()
                .max_height(140.0)
                .id_salt("pairs")
                .show(ui, |ui| {
                    for [a, b] in coverage.unvisited_pairs.iter().take(200) {
                        let text =
                            format!("{} - {}", state.object_label(*a), state.object_label(*b));
                        if ui.selectable_label(false, text).clicked() {
                            state.draft.subject = Some(*a);
                            state.draft.object = Some(*b);
                            state.selected = Some(*a);
                        }
                    }
                });
        });
    ui.separator();
    let unvisited: std::collections::BTreeSet<u32> =
        coverage.unvisited_objects.iter().copied().collect();
    let rows: Vec<_> = state
        .object_rows()
        .into_iter()
        .filter(|r| row_matches(r, &ui_state.object_search))
        .filter(|r| !ui_state.only_unrelated || r.num_relationships == 0)
        .collect();
    ui.label(format!("{} objects", rows.len()));
    let row_height = ui.spacing().interact_size.y;
    egui::ScrollArea::vertical().id_salt("objects").show_rows(
        ui,
        row_height,
        rows.len(),
        |ui, range| {
            for row in &rows[range] {
                let mut text = format!(
                    "{}: {} ({}) · {} rel",
                    row.id,
                    row.vg_class.as_deref().unwrap_or("unknown"),
                    row.replica_class,
                    row.num_relationships
                );
                if unvisited.contains(&row.id) {
                    text.push_str(" · new");
                }
                let role = if state.draft.subject == Some(row.id) {
                    " [subject]"
                } else if state.draft.object == Some(row.id) {
                    " [object]"
                } else {
                    ""
                };
                text.push_str(role);
                let mut rich = egui::RichText::new(text);
                if row.vg_class.is_none() {
                    rich = rich.weak();
                }
                let response = ui.selectable_label(state.selected == Some(row.id), rich);
                if response.clicked() {
                    state.pick(row.id);
                }
                if response.double_clicked() {
                    action = Action::LookAt(row.id);
                }
            }
        },
    );
    action
}
