//! The shortcut overlay (F1, H or ?).

/// Every shortcut, as (keys, what).
pub const SHORTCUTS: &[(&str, &str)] = &[
    ("W / S", "move forward / back"),
    ("A / D", "move left / right"),
    ("Z / X", "move up / down"),
    ("Left / Right arrow", "turn left / right"),
    ("Up / Down arrow", "look up / down"),
    ("Shift + move", "three times faster"),
    ("Left drag", "look around"),
    ("Right or middle drag", "orbit around the selected object"),
    ("Wheel", "move forward / back"),
    (
        "Click",
        "pick the object under the cursor: 1st = subject, 2nd = object",
    ),
    ("P", "next view: colour, depth, instances, colour + boxes"),
    ("F", "look at the selected object"),
    ("E", "type the predicate (Up/Down choose, Enter adds)"),
    ("Enter", "add the relationship subject predicate object"),
    (
        "Esc",
        "clear subject, object and selection / close this help",
    ),
    ("/", "search the objects"),
    (
        "Y / N",
        "accept / reject the highlighted suggestion (Suggestions tab)",
    ),
    (
        "C",
        "mark the suggestion's pair (or subject-object) as considered: no relationship",
    ),
    ("K", "add the current view as a camera path keyframe"),
    ("Ctrl+Z", "undo (a relationship and its inverse together)"),
    ("Ctrl+Shift+Z / Ctrl+Y", "redo"),
    ("F1 / H / ?", "show or hide this help"),
];

/// Shows the help window.
pub fn help_ui(ctx: &egui::Context, open: &mut bool) {
    egui::Window::new("Keyboard and mouse shortcuts")
        .open(open)
        .collapsible(false)
        .resizable(false)
        .anchor(egui::Align2::CENTER_CENTER, egui::Vec2::ZERO)
        .show(ctx, |ui| {
            egui::Grid::new("shortcuts").striped(true).show(ui, |ui| {
                for (keys, what) in SHORTCUTS {
                    ui.strong(*keys);
                    ui.label(*what);
                    ui.end_row();
                }
            });
        });
}
