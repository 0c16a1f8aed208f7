//! UI tests with egui_kittest: the annotator driven through its real widgets (labels, keys),
//! checked through its state and the files it writes. No GPU needed (the 3D view has no
//! renderer here; `gpu.rs` tests the view on lavapipe).

#![expect(clippy::unwrap_used, reason = "test helpers fail loudly")]

use std::fs;
use std::path::{Path, PathBuf};

use annotator::AnnotatorApp;
use annotator::model::rules::vg_class_of;
use egui::{Key, Modifiers};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use schema::{ClassMapping, Relationship, RelationshipsFile, Trajectories};

fn mapping_bytes() -> Vec<u8> {
    annotator::model::testing::published_mapping_json().unwrap()
}

fn tiny() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    annotator::model::testing::write_tiny_dataset(dir.path(), &mapping_bytes()).unwrap();
    dir
}

fn harness(root: &Path, scene: Option<&str>) -> Harness<'static, AnnotatorApp> {
    let app = AnnotatorApp::new(root, scene, None, 320);
    Harness::builder()
        .with_size(egui::vec2(1400.0, 900.0))
        .build_ui_state(|ui, app: &mut AnnotatorApp| app.show(ui), app)
}

fn saved(root: &Path) -> Vec<String> {
    let doc = RelationshipsFile::read(&root.join("ReplicaSSG/relationships.json")).unwrap();
    doc.relationships_of("tiny")
        .iter()
        .map(Relationship::text)
        .collect()
}

/// A relationship from its four file fields.
fn triplet(subject: u32, object: u32, index: usize, predicate: &str) -> Relationship {
    Relationship {
        subject: schema::InstanceId(subject),
        object: schema::InstanceId(object),
        predicate_index: schema::PredicateIndex(index),
        predicate: predicate.to_owned(),
    }
}

/// Whether some widget's label contains `text`.
fn shows(h: &Harness<'_, AnnotatorApp>, text: &str) -> bool {
    h.get_all_by_label_contains(text).next().is_some()
}

fn rels(h: &Harness<'_, AnnotatorApp>) -> Vec<String> {
    h.state()
        .state
        .as_ref()
        .unwrap()
        .scene_relationships()
        .iter()
        .map(Relationship::text)
        .collect()
}

/// Clicks the object row of `id` in the objects panel.
fn click_object(h: &mut Harness<'_, AnnotatorApp>, id: u32) {
    let prefix = format!("{id}: ");
    h.get_by(|n| {
        n.label()
            .is_some_and(|l| l.starts_with(&prefix) && l.contains(" rel"))
    })
    .click();
    h.run();
}

/// Subject by list, predicate typed (keyboard only) and Enter.
fn add_through_ui(h: &mut Harness<'_, AnnotatorApp>, subject: u32, predicate: &str, object: u32) {
    click_object(h, subject);
    click_object(h, object);
    h.get_by_label("Predicate").click();
    h.run();
    h.get_by_label("Predicate").type_text(predicate);
    h.run();
    h.key_press(Key::Enter);
    h.run();
}

#[test]
fn add_relationship_through_the_ui_saves_it_with_its_inverse() {
    let dir = tiny();
    let mut h = harness(dir.path(), None);
    h.run();
    // Scene picker first.
    h.get_by(|n| n.label().is_some_and(|l| l.starts_with("tiny")))
        .click();
    h.run();
    add_through_ui(&mut h, 2, "near", 3);
    assert_eq!(rels(&h), vec!["2 near 3", "3 near 2"]);
    assert_eq!(saved(dir.path()), vec!["2 near 3", "3 near 2"]);
    // The saved file is the published layout: [subject, object, predicate index, name].
    let text = fs::read_to_string(dir.path().join("ReplicaSSG/relationships.json")).unwrap();
    assert!(text.contains("                [\n                    2,\n                    3,\n                    28,\n                    \"near\"\n                ]"));
    // The status bar says it is saved.
    h.get_by_label("All changes saved");
    // The table shows both rows.
    h.get_by_label("2 near 3");
    h.get_by_label("3 near 2");
}

#[test]
fn undo_and_redo_with_the_keyboard_take_the_inverse_along() {
    let dir = tiny();
    let mut h = harness(dir.path(), Some("tiny"));
    h.run();
    add_through_ui(&mut h, 2, "above", 1);
    assert_eq!(saved(dir.path()), vec!["2 above 1", "1 under 2"]);
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run();
    assert!(saved(dir.path()).is_empty());
    h.key_press_modifiers(Modifiers::COMMAND | Modifiers::SHIFT, Key::Z);
    h.run();
    assert_eq!(saved(dir.path()), vec!["2 above 1", "1 under 2"]);
    // Undo button too.
    h.get_by_label("Undo").click();
    h.run();
    assert!(rels(&h).is_empty());
}

#[test]
fn inverse_rule_can_be_switched_off() {
    let dir = tiny();
    let mut h = harness(dir.path(), Some("tiny"));
    h.run();
    h.get_by_label("Rules").click();
    h.run();
    h.get_by_label("near adds inverse near").click();
    h.run();
    h.get_by_label("Relationships").click();
    h.run();
    add_through_ui(&mut h, 2, "near", 3);
    assert_eq!(saved(dir.path()), vec!["2 near 3"]);
}

#[test]
fn duplicate_and_invalid_triplets_are_refused() {
    let dir = tiny();
    let mut h = harness(dir.path(), Some("tiny"));
    h.run();
    let command = |h: &mut Harness<'_, AnnotatorApp>, text: &str| {
        h.get_by_label("Command").click();
        h.run();
        // Select what a refused line left in the field, then type over it.
        h.key_press_modifiers(Modifiers::COMMAND, Key::A);
        h.run();
        h.get_by_label("Command").type_text(text);
        h.run();
        h.key_press(Key::Enter);
        h.run();
    };
    command(&mut h, "2 on 1");
    assert_eq!(saved(dir.path()), vec!["2 on 1"]);
    let before = fs::read(dir.path().join("ReplicaSSG/relationships.json")).unwrap();
    command(&mut h, "2 on 1");
    assert!(shows(&h, "refused: 2 on 1 exists already"));
    command(&mut h, "4 on 1");
    assert!(shows(&h, "has no Visual Genome class"));
    command(&mut h, "2 sits on 1");
    assert!(shows(&h, "unknown predicate"));
    command(&mut h, "-1 on 1");
    assert!(shows(&h, "outside the scene"));
    assert_eq!(
        fs::read(dir.path().join("ReplicaSSG/relationships.json")).unwrap(),
        before
    );
    // The typed undo of the published labeller works too.
    command(&mut h, "undo");
    assert!(saved(dir.path()).is_empty());
}

#[test]
fn delete_and_edit_from_the_table() {
    let dir = tiny();
    let mut h = harness(dir.path(), Some("tiny"));
    h.run();
    add_through_ui(&mut h, 2, "near", 1);
    assert_eq!(saved(dir.path()).len(), 2);
    // Edit the first row: change the predicate to "on"; the inverse goes with the old one.
    h.get_all_by_label("Edit").next().unwrap().click();
    h.run();
    h.get_by_label("Predicate").click();
    h.run();
    for _ in 0..4 {
        h.key_press(Key::Backspace);
        h.run();
    }
    // Type "on" and Enter: the edit is applied at once (subject and object are set).
    h.get_by_label("Predicate").type_text("on");
    h.run();
    h.key_press(Key::Enter);
    h.run();
    let s = h.state().state.as_ref().unwrap();
    assert_eq!(
        saved(dir.path()),
        vec!["2 on 1"],
        "{:?} {:?}",
        s.message,
        s.draft
    );
    h.get_all_by_label("Delete").next().unwrap().click();
    h.run();
    assert!(saved(dir.path()).is_empty());
}

#[test]
fn mapping_edit_is_saved() {
    let dir = tiny();
    let mut h = harness(dir.path(), Some("tiny"));
    h.run();
    h.get_by_label("Class mapping").click();
    h.run();
    // bathtub -> unknown in the published map; choose "sink" among the 150.
    h.get_by_label("unknown").click();
    h.run();
    h.get_by_label("Search Visual Genome classes")
        .type_text("sin");
    h.run();
    h.get_by(|n| n.label().is_some_and(|l| l == "sink")).click();
    h.run();
    let m =
        ClassMapping::read(&dir.path().join("ReplicaSSG/replica_to_visual_genome.json")).unwrap();
    assert_eq!(vg_class_of(&m, "bathtub"), Some("sink"));
    assert_eq!(m.vg_classes().len(), 150);
    // Object 4 (bathtub) can now take part in relationships.
    assert_eq!(h.state().state.as_ref().unwrap().vg_class(4), Some("sink"));
}

#[test]
fn keyframes_are_added_with_k_and_saved_in_the_habitat_convention() {
    let dir = tiny();
    let mut h = harness(dir.path(), Some("tiny"));
    h.run();
    let pose = h.state().camera.pose();
    h.key_press(Key::K);
    h.run();
    h.key_down(Key::W);
    h.run_steps(5);
    h.key_up(Key::W);
    h.run();
    h.key_press(Key::K);
    h.run();
    let doc = Trajectories::read(&dir.path().join("ReplicaSSG/trajectories.json")).unwrap();
    let k = doc.keyframes_of("tiny");
    assert_eq!(k.len(), 2);
    // Habitat frame: p_h = (x, z, -y) of the Replica camera centre.
    assert!((k[0].translation.x - pose.translation.x).abs() < 1e-9);
    assert!((k[0].translation.y - pose.translation.z).abs() < 1e-9);
    assert!((k[0].translation.z + pose.translation.y).abs() < 1e-9);
    let [w, x, y, z] = k[0].rotation_wxyz();
    assert!((w * w + x * x + y * y + z * z - 1.0).abs() < 1e-9);
    assert_ne!(k[0].translation, k[1].translation, "W moved the camera");
    // Reorder, jump and delete from the panel.
    h.get_by_label("Camera path").click();
    h.run();
    // Preview plays the interpolated path (renderer::trajectory) through the camera.
    h.get_by_label("Preview path").click();
    h.run_steps(3);
    assert!(h.state().ui.preview.is_some(), "preview playing");
    assert_ne!(h.state().camera.pose(), pose);
    h.state_mut().ui.preview = None;
    h.get_all_by_label("Down").next().unwrap().click();
    h.run();
    let k2 = h.state().state.as_ref().unwrap().keyframes();
    assert_eq!(k2[0], k[1]);
    h.get_all_by_label("Remove").next().unwrap().click();
    h.run();
    assert_eq!(h.state().state.as_ref().unwrap().keyframes(), vec![k[0]]);
}

#[test]
fn file_changed_on_disk_is_not_overwritten_and_can_be_merged() {
    let dir = tiny();
    let mut h = harness(dir.path(), Some("tiny"));
    h.run();
    add_through_ui(&mut h, 2, "on", 1);
    // Another annotator writes the file.
    let path: PathBuf = dir.path().join("ReplicaSSG/relationships.json");
    let mut other = RelationshipsFile::read(&path).unwrap();
    other.scan_mut("tiny").push(triplet(3, 1, 28, "near"));
    fs::write(&path, other.to_json_string()).unwrap();
    add_through_ui(&mut h, 2, "near", 3);
    h.get_by_label("relationships.json changed on disk");
    assert_eq!(
        RelationshipsFile::read(&path).unwrap(),
        other,
        "not overwritten"
    );
    h.get_by_label("Merge").click();
    h.run();
    assert_eq!(
        saved(dir.path()),
        vec!["2 on 1", "3 near 1", "2 near 3", "3 near 2"]
    );
    h.get_by_label("All changes saved");
}

#[test]
fn suggestions_are_accepted_and_rejected_with_one_key() {
    let dir = tiny();
    let mut h = harness(dir.path(), Some("tiny"));
    h.run();
    h.get_by_label("Suggestions").click();
    h.run();
    h.get_by_label("book's bottom 1 cm above the table top, inside its outline");
    // First suggestion: 1 near 3 (table, chair); reject it, then accept 2 on 1.
    h.key_press(Key::N);
    h.run();
    h.key_press(Key::Y);
    h.run();
    assert_eq!(saved(dir.path()), vec!["2 on 1"]);
    let review = fs::read_to_string(dir.path().join("annotator/review/tiny.json")).unwrap();
    assert!(review.contains("1 near 3"));
    // The published files are untouched by the review.
    assert!(!dir.path().join("ReplicaSSG/review").exists());
}

#[test]
fn start_says_what_it_recovered_from_the_journal() {
    let dir = tiny();
    // A crash after the journal line, before the save.
    let edit = annotator::model::history::Edit::Relationships {
        scan: "tiny".into(),
        added: vec![triplet(2, 1, 30, "on")],
        removed: vec![],
    };
    let mut journal = annotator::model::journal::Journal::new(
        dir.path()
            .join("annotator/journal-4242-1700000000000-0.jsonl"),
    );
    journal.append(&edit).unwrap();
    // Its writer is dead: the lock is released.
    drop(journal);
    let mut h = harness(dir.path(), Some("tiny"));
    h.run();
    h.get_by_label("Recovered work");
    assert!(shows(
        &h,
        "1 edit(s) read, 1 were not in the saved files and are saved now"
    ));
    assert_eq!(saved(dir.path()), vec!["2 on 1"]);
    h.get_by_label("OK").click();
    h.run();
    assert!(h.query_by_label("Recovered work").is_none());
}

#[test]
fn help_overlay_and_error_screen() {
    let dir = tiny();
    let mut h = harness(dir.path(), Some("tiny"));
    h.run();
    h.key_press(Key::F1);
    h.run();
    h.get_by_label("Keyboard and mouse shortcuts");
    h.get_by_label("add the current view as a camera path keyframe");
    let missing = dir.path().join("nope");
    let mut h = harness(&missing, None);
    h.run();
    h.get_by_label("Cannot open the dataset");
    fs::write(
        dir.path().join("ReplicaSSG/relationships.json"),
        b"{\"scans\": [}",
    )
    .unwrap();
    let mut h = harness(dir.path(), None);
    h.run();
    h.get_by_label_contains("invalid JSON at line 1");
}

#[test]
fn mapping_choice_can_be_made_with_the_keyboard() {
    let dir = tiny();
    let mut h = harness(dir.path(), Some("tiny"));
    h.run();
    h.get_by_label("Class mapping").click();
    h.run();
    h.get_by_label("unknown").click();
    h.run();
    // Typing goes to the search field; Enter takes the first match ("sink" for "sin").
    h.get_by_label("Search Visual Genome classes")
        .type_text("sin");
    h.run();
    h.key_press(Key::Enter);
    h.run();
    let m =
        ClassMapping::read(&dir.path().join("ReplicaSSG/replica_to_visual_genome.json")).unwrap();
    assert_eq!(vg_class_of(&m, "bathtub"), Some("sink"));
    assert!(h.query_by_label("Search Visual Genome classes").is_none());
}

#[test]
fn y_and_n_act_on_suggestions_only_in_their_tab() {
    let dir = tiny();
    let mut h = harness(dir.path(), Some("tiny"));
    h.run();
    // The Relationships tab is shown: the suggestions' highlight is not visible.
    h.key_press(Key::Y);
    h.run();
    h.key_press(Key::N);
    h.run();
    assert!(saved(dir.path()).is_empty(), "Y added an unseen suggestion");
    let review = dir.path().join("annotator/review/tiny.json");
    assert!(
        !review.exists() || !fs::read_to_string(&review).unwrap().contains(" near "),
        "N rejected an unseen suggestion"
    );
}

#[test]
fn enter_with_an_incomplete_draft_says_what_is_missing() {
    let dir = tiny();
    let mut h = harness(dir.path(), Some("tiny"));
    h.run();
    click_object(&mut h, 2);
    h.key_press(Key::Enter);
    h.run();
    let message = h.state().state.as_ref().unwrap().message.clone();
    let Some(Err(text)) = message else {
        panic!("no refusal shown: {message:?}")
    };
    assert!(
        text.contains("choose a subject, a predicate and an object"),
        "{text}"
    );
    assert!(!text.contains("expected `subject_id"), "{text}");
}

/// Waits (up to 20 s) for the FROSS layer's background run to finish.
fn wait_for_fross(h: &mut Harness<'_, AnnotatorApp>) {
    // While it runs the tab repaints (its progress bar): step, not run.
    for _ in 0..400 {
        if h.state().fross.run.is_none() {
            h.run();
            return;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
        h.step();
    }
    panic!("the FROSS run did not finish");
}

#[test]
fn fross_tab_runs_fross_and_says_why_relationships_are_missed() {
    // The tiny sequence (testing::write_tiny_sequence): three frames boxing the table and the
    // chair with `table near chair`; the book is in no frame.
    let dir = tiny();
    annotator::model::testing::write_tiny_sequence(dir.path()).unwrap();
    let mut h = harness(dir.path(), Some("tiny"));
    h.run();
    {
        let state = h.state_mut().state.as_mut().unwrap();
        // `near` adds `3 near 1` too.
        state.add_relationship(1, "near", 3).unwrap();
        state.add_relationship(2, "on", 1).unwrap();
    }
    h.get_by_label("FROSS").click();
    h.run();
    h.get_by_label("Run FROSS on the rendered sequence").click();
    h.step();
    wait_for_fross(&mut h);
    assert!(
        h.state().fross.error.is_none(),
        "{:?}",
        h.state().fross.error
    );
    assert!(
        shows(&h, "Graph: 2 nodes, 1 edges"),
        "the graph is summarised"
    );
    // Table and chair matched, the book not (the bathtub has no Visual Genome class).
    let evaluated = h.state().fross.evaluation.clone().unwrap().unwrap();
    let total = evaluated.report.objects.len();
    assert!(shows(
        &h,
        &format!("Objects matched: 2 / {total}   Relationships recalled: 1 / 3")
    ));
    h.get_by_label("recalled: 1 near 3");
    // The reverse `near` has no edge of its own; the book has no node.
    h.get_by_label("missed: 3 near 1").click();
    h.run();
    assert!(shows(&h, "Why: edge missing: no votes from node"));
    assert!(shows(&h, "(the edge the other way has votes)"));
    h.get_by_label("missed: 2 on 1").click();
    h.run();
    assert!(shows(
        &h,
        "Why: subject unmatched (no node has points on it)"
    ));
    assert_eq!(h.state().fross.selected_triplet, Some(2));
    assert_eq!(h.state().state.as_ref().unwrap().selected, Some(2));
    // Fixing the annotation re-evaluates at once: delete `2 on 1`.
    h.state_mut()
        .state
        .as_mut()
        .unwrap()
        .delete_relationship(&triplet(2, 1, 30, "on"));
    h.run();
    assert!(shows(&h, "Relationships recalled: 1 / 2"));
}

#[test]
fn fross_tab_names_a_bad_predictions_file() {
    let dir = tiny();
    let mut h = harness(dir.path(), Some("tiny"));
    h.run();
    h.get_by_label("FROSS").click();
    h.run();
    h.get_by_label("Predictions file").click();
    h.run();
    h.get_by_label("Predictions file")
        .type_text(&dir.path().join("missing.json").display().to_string());
    h.run();
    h.get_by_label("Load").click();
    h.run();
    assert!(shows(&h, "FROSS layer: "), "an error line");
    assert!(shows(&h, "missing.json"), "naming the file");
    // Without a rendered sequence, a run says what is missing.
    h.get_by_label("Run FROSS on the rendered sequence").click();
    h.step();
    wait_for_fross(&mut h);
    assert!(
        shows(&h, "is in no split file"),
        "{:?}",
        h.state().fross.error
    );
}
