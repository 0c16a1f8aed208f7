//! Relationship editing: subject, predicate (searchable, most used first, keyboard only
//! possible), object; a command line like the published labeller's; the table of the scene's
//! relationships with edit and delete.

use egui::Key;

use super::action::Action;
use super::ui_state::UiState;
use annotator_model::rules;
use annotator_model::state::{AnnotatorState, Draft};

/// The predicates matching `search`, most used first: exact match, then prefix matches, then
/// substring matches.
#[must_use]
pub fn matching_predicates(state: &AnnotatorState, search: &str) -> Vec<(String, usize)> {
    let all_triplets = state
        .docs
        .relationships
        .scans
        .iter()
        .flat_map(|s| s.relationships.iter());
    let ordered = rules::predicates_by_use(&state.docs.mapping, all_triplets);
    let search = search.trim().to_lowercase();
    if search.is_empty() {
        return ordered
            .into_iter()
            .map(|(p, n)| (p.to_owned(), n))
            .collect();
    }
    let rank = |p: &str| {
        if p == search {
            Some(0)
        } else if p.starts_with(&search) {
            Some(1)
        } else if p.contains(&search) {
            Some(2)
        } else {
            None
        }
    };
    let mut out: Vec<(u8, String, usize)> = ordered
        .into_iter()
        .filter_map(|(p, n)| rank(p).map(|r| (r, p.to_owned(), n)))
        .collect();
    out.sort_by_key(|(r, _, _)| *r);
    out.into_iter().map(|(_, p, n)| (p, n)).collect()
}

fn end_ui(ui: &mut egui::Ui, state: &AnnotatorState, what: &str, value: Option<u32>) -> bool {
    let mut clear = false;
    ui.horizontal(|ui| {
        ui.strong(what);
        match value {
            Some(id) => {
                ui.label(state.object_label(id));
                clear = ui
                    .small_button(format!("Clear {}", what.to_lowercase()))
                    .clicked();
            }
            None => {
                ui.weak("click an object in the view or the list");
            }
        }
    });
    clear
}

/// The relationship editor and table.
pub fn relationships_ui(
    ui: &mut egui::Ui,
    state: &mut AnnotatorState,
    ui_state: &mut UiState,
) -> Action {
    let mut action = Action::None;
    ui.heading(if state.draft.editing.is_some() {
        "Edit relationship"
    } else {
        "New relationship"
    });
    if end_ui(ui, state, "Subject", state.draft.subject) {
        state.draft.subject = None;
    }
    // Predicate: a search field; Up/Down move in the list, Enter picks (and adds when complete).
    let label = ui.label("Predicate");
    let response = ui
        .add(
            egui::TextEdit::singleline(&mut ui_state.predicate_search)
                .hint_text("type to search (E)")
                .desired_width(f32::INFINITY),
        )
        .labelled_by(label.id);
    if ui_state.focus_predicate {
        response.request_focus();
        ui_state.focus_predicate = false;
    }
    if response.changed() {
        ui_state.predicate_cursor = 0;
    }
    let matches = matching_predicates(state, &ui_state.predicate_search);
    if response.has_focus() {
        let (down, up) = ui.input_mut(|i| {
            (
                i.consume_key(egui::Modifiers::NONE, Key::ArrowDown),
                i.consume_key(egui::Modifiers::NONE, Key::ArrowUp),
            )
        });
        if down {
            ui_state.predicate_cursor =
                (ui_state.predicate_cursor + 1).min(matches.len().saturating_sub(1));
        }
        if up {
            ui_state.predicate_cursor = ui_state.predicate_cursor.saturating_sub(1);
        }
    }
    let cursor = ui_state
        .predicate_cursor
        .min(matches.len().saturating_sub(1));
    if response.lost_focus() && ui.input(|i| i.key_pressed(Key::Enter)) {
        if let Some((p, _)) = matches.get(cursor) {
            state.draft.predicate = Some(p.clone());
            ui_state.predicate_search = p.clone();
            if state.draft.subject.is_some()
                && state.draft.object.is_some()
                && state.apply_draft().is_ok()
            {
                ui_state.predicate_search.clear();
            }
        } else {
            state.message = Some(Err(format!(
                "no predicate matches {:?}",
                ui_state.predicate_search
            )));
        }
    }
    egui::ScrollArea::vertical()
        .id_salt("predicates")
        .max_height(110.0)
        .show(ui, |ui| {
            for (i, (p, n)) in matches.iter().enumerate() {
                let chosen = state.draft.predicate.as_deref() == Some(p.as_str());
                let text = if *n > 0 {
                    format!("{p}  ({n})")
                } else {
                    p.clone()
                };
                let r = ui.selectable_label(chosen || i == cursor && response.has_focus(), text);
                if r.clicked() {
                    state.draft.predicate = Some(p.clone());
                    ui_state.predicate_search = p.clone();
                }
            }
        });
    if end_ui(ui, state, "Object", state.draft.object) {
        state.draft.object = None;
    }
    ui.horizontal(|ui| {
        let complete = state.draft.subject.is_some()
            && state.draft.predicate.is_some()
            && state.draft.object.is_some();
        let text = if state.draft.editing.is_some() {
            "Apply edit"
        } else {
            "Add relation"
        };
        let preview = match (
            &state.draft.subject,
            &state.draft.predicate,
            &state.draft.object,
        ) {
            (Some(s), Some(p), Some(o)) => format!("{s} {p} {o}"),
            _ => "choose subject, predicate and object".to_owned(),
        };
        if ui
            .add_enabled(complete, egui::Button::new(text))
            .on_hover_text(preview)
            .clicked()
        {
            let _refusal_shown_in_status = state.apply_draft();
        }
        if ui.button("Swap").clicked() {
            std::mem::swap(&mut state.draft.subject, &mut state.draft.object);
        }
        if state.draft.editing.is_some() && ui.button("Cancel edit").clicked() {
            state.draft = Draft::default();
        }
    });
    if let Some(Ok(m) | Err(m)) = &state.message {
        ui.small(m.as_str());
    }
    ui.separator();
    ui.horizontal(|ui| {
        let label = ui.label("Command");
        let r = ui
            .add(
                egui::TextEdit::singleline(&mut ui_state.command)
                    .hint_text("12 on 7 · undo · redo"),
            )
            .labelled_by(label.id);
        if r.lost_focus()
            && ui.input(|i| i.key_pressed(Key::Enter))
            && !ui_state.command.trim().is_empty()
        {
            if state.run_command(&ui_state.command).is_ok() {
                ui_state.command.clear();
            }
            r.request_focus();
        }
    });
    ui.separator();
    table_ui(ui, state, ui_state, &mut action);
    action
}

fn table_ui(
    ui: &mut egui::Ui,
    state: &mut AnnotatorState,
    ui_state: &mut UiState,
    action: &mut Action,
) {
    let rels = state.scene_relationships().to_vec();
    ui.horizontal(|ui| {
        ui.strong(format!("Relationships of this scene: {}", rels.len()));
    });
    ui.horizontal(|ui| {
        let label = ui.label("Filter");
        ui.add(egui::TextEdit::singleline(&mut ui_state.relationship_filter).desired_width(120.0))
            .labelled_by(label.id);
        ui.checkbox(
            &mut ui_state.only_selected_relationships,
            "Only the selected object",
        );
    });
    let filter = ui_state.relationship_filter.trim().to_lowercase();
    let mut delete = None;
    let mut edit = None;
    egui::ScrollArea::vertical()
        .id_salt("relationships")
        .show(ui, |ui| {
            egui::Grid::new("relationship_table")
                .striped(true)
                .num_columns(3)
                .show(ui, |ui| {
                    for t in &rels {
                        if ui_state.only_selected_relationships
                            && let Some(sel) = state.selected
                            && t.subject.0 != sel
                            && t.object.0 != sel
                        {
                            continue;
                        }
                        let words = format!(
                            "{} {} {}",
                            state.vg_class(t.subject.0).unwrap_or("?"),
                            t.predicate,
                            state.vg_class(t.object.0).unwrap_or("?")
                        );
                        if !filter.is_empty()
                            && !t.text().contains(&filter)
                            && !words.contains(&filter)
                        {
                            continue;
                        }
                        let r = ui.selectable_label(false, t.text()).on_hover_text(&words);
                        if r.clicked() {
                            state.selected = Some(t.subject.0);
                            state.draft.subject = Some(t.subject.0);
                            state.draft.object = Some(t.object.0);
                        }
                        if r.double_clicked() {
                            *action = Action::LookAt(t.subject.0);
                        }
                        ui.weak(words);
                        ui.horizontal(|ui| {
                            if ui.small_button("Edit").clicked() {
                                edit = Some(t.clone());
                            }
                            if ui.small_button("Delete").clicked() {
                                delete = Some(t.clone());
                            }
                        });
                        ui.end_row();
                    }
                });
        });
    if let Some(t) = delete {
        state.delete_relationship(&t);
    }
    if let Some(t) = edit {
        ui_state.predicate_search.clone_from(&t.predicate);
        state.draft = Draft {
            subject: Some(t.subject.0),
            predicate: Some(t.predicate.clone()),
            object: Some(t.object.0),
            editing: Some(t),
        };
    }
}
