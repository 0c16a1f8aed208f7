//! The UI functions of the annotator's panels (each ends in `_ui`).

mod action;
pub mod fross;
pub mod help;
pub mod keyframes;
pub mod mapping;
pub mod objects;
pub mod picker;
pub mod relations;
pub mod status;
pub mod suggestions;
mod ui_state;

use annotator_model::AnnotatorState;
use annotator_model::camera::FlyCamera;
use annotator_model::fross_layer::FrossLayer;

pub use action::Action;
pub use ui_state::{Preview, Tab, UiState};

/// The right panel: tabs for relationships, suggestions, mapping, keyframes, rules and the
/// FROSS layer.
pub fn tools_ui(
    ui: &mut egui::Ui,
    state: &mut AnnotatorState,
    ui_state: &mut UiState,
    camera: &FlyCamera,
    layer: &mut FrossLayer,
) -> Action {
    ui.horizontal_wrapped(|ui| {
        for (tab, label) in [
            (Tab::Relationships, "Relationships"),
            (Tab::Suggestions, "Suggestions"),
            (Tab::Mapping, "Class mapping"),
            (Tab::Keyframes, "Camera path"),
            (Tab::Rules, "Rules"),
            (Tab::Fross, "FROSS"),
        ] {
            ui.selectable_value(&mut ui_state.tab, tab, label);
        }
    });
    ui.separator();
    match ui_state.tab {
        Tab::Relationships => relations::relationships_ui(ui, state, ui_state),
        Tab::Suggestions => suggestions::suggestions_ui(ui, state, ui_state),
        Tab::Mapping => {
            mapping::mapping_ui(ui, state, ui_state);
            Action::None
        }
        Tab::Keyframes => keyframes::keyframes_ui(ui, state, camera),
        Tab::Rules => {
            rules_ui(ui, state);
            Action::None
        }
        Tab::Fross => fross::fross_ui(ui, state, layer),
    }
}

/// The inverse rules, each with a switch.
pub fn rules_ui(ui: &mut egui::Ui, state: &mut AnnotatorState) {
    ui.label("Adding `s predicate o` also adds `o inverse s` (undone together):");
    for rule in &mut state.rules.inverses {
        ui.checkbox(
            &mut rule.enabled,
            format!("{} adds inverse {}", rule.predicate, rule.inverse),
        );
    }
    ui.separator();
    ui.label("Suggestion distances (metres):");
    let th = &mut state.thresholds;
    let mut changed = false;
    changed |= ui
        .add(egui::Slider::new(&mut th.near_m, 0.05..=1.5).text("near: largest box gap"))
        .changed();
    changed |= ui
        .add(egui::Slider::new(&mut th.on_above_m, 0.0..=0.2).text("on: largest float"))
        .changed();
    changed |= ui
        .add(egui::Slider::new(&mut th.on_below_m, 0.0..=0.2).text("on: deepest sink"))
        .changed();
    changed |= ui
        .add(egui::Slider::new(&mut th.above_max_m, 0.1..=3.0).text("above: largest gap"))
        .changed();
    if changed {
        state.invalidate_suggestions();
    }
}
