//! UI-only state shared by the app and the panels: the right panel's tab, search texts, focus
//! requests, the camera path preview.

use schema::Pose;

/// The right panel's tabs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Tab {
    /// Relationship editor and table.
    #[default]
    Relationships,
    /// Geometric suggestions and coverage.
    Suggestions,
    /// Class mapping.
    Mapping,
    /// Camera path keyframes.
    Keyframes,
    /// Inverse rules.
    Rules,
    /// FROSS's graph of the scene and its evaluation.
    Fross,
}

/// Playback of the interpolated camera path.
#[derive(Clone, Debug)]
pub struct Preview {
    /// Poses, one per frame.
    pub poses: Vec<Pose>,
    /// Next pose to show.
    pub index: usize,
    /// Poses advanced per displayed frame.
    pub step: usize,
}

/// UI-only state (search texts, focus requests, the camera).
#[derive(Debug, Default)]
pub struct UiState {
    /// Objects panel search.
    pub object_search: String,
    /// Show only objects without relationships.
    pub only_unrelated: bool,
    /// Predicate search text.
    pub predicate_search: String,
    /// Highlighted row of the predicate list.
    pub predicate_cursor: usize,
    /// Give the predicate field keyboard focus next frame.
    pub focus_predicate: bool,
    /// Give the object search field focus next frame.
    pub focus_object_search: bool,
    /// The `subject predicate object` command line.
    pub command: String,
    /// Relationship table filter.
    pub relationship_filter: String,
    /// Right panel tab.
    pub tab: Tab,
    /// Mapping panel search.
    pub mapping_search: String,
    /// Replica class whose Visual Genome class is being chosen.
    pub mapping_editing: Option<String>,
    /// Search in the 150 classes.
    pub vg_search: String,
    /// Help overlay shown.
    pub show_help: bool,
    /// Camera path preview.
    pub preview: Option<Preview>,
    /// Selected suggestion row.
    pub suggestion_cursor: usize,
    /// Path typed on the error screen.
    pub dataset_text: String,
    /// Show only relationships of the selected object.
    pub only_selected_relationships: bool,
}
