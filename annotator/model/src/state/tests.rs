use std::fs;
use std::path::Path;

use schema::{ClassMapping, Relationship, RelationshipsFile, Trajectories};

use super::*;
use crate::files::ReviewDoc;
use crate::history::Edit;
use crate::rules::tests::rel;
use crate::rules::{self, RuleError};
use crate::storage::{Resolution, SaveStatus};
use crate::suggestions::Suggestion;

fn mapping_bytes() -> Vec<u8> {
    crate::testing::published_mapping_json().unwrap()
}

fn open_tiny() -> (tempfile::TempDir, AnnotatorState) {
    let dir = tempfile::tempdir().unwrap();
    crate::testing::write_tiny_dataset(dir.path(), &mapping_bytes()).unwrap();
    let mut s = AnnotatorState::open(dir.path()).unwrap();
    s.open_scene("tiny").unwrap();
    (dir, s)
}

/// The journal files in `ROOT/annotator/`.
fn journal_files(root: &Path) -> Vec<String> {
    let Ok(entries) = fs::read_dir(root.join("annotator")) else {
        return Vec::new();
    };
    let mut out: Vec<String> = entries
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.starts_with("journal"))
        .collect();
    out.sort();
    out
}

fn near(a: u32, b: u32) -> Edit {
    Edit::Relationships {
        scan: "tiny".into(),
        added: vec![rel(a, b, 28, "near")],
        removed: vec![],
    }
}

#[test]
fn instance_saving_cleanly_keeps_another_instances_unsaved_journal() {
    // Found by an audit: with one shared journal, B emptied it once its own edits were
    // saved, throwing away A's journaled edits waiting on the reload/merge choice.
    let (dir, mut a) = open_tiny();
    a.add_relationship(2, "on", 1).unwrap();
    // Someone else writes the file: A's next edit is journaled but not saved.
    let path = dir.path().join("ReplicaSSG/relationships.json");
    let mut other = saved_rels(dir.path());
    other.scan_mut("tiny").push(rel(3, 1, 28, "near"));
    fs::write(&path, other.to_json_string()).unwrap();
    a.add_relationship(2, "near", 3).unwrap();
    assert!(a.storage.conflict.is_some());
    let a_journal = a.journal.path().to_owned();
    let a_edits = a.journal.replay().unwrap().edits;
    assert_eq!(a_edits.len(), 1, "A's unsaved edit is in its journal");
    // B starts on the same dataset: A's journal is locked, so B replays nothing of it.
    let mut b = AnnotatorState::open(dir.path()).unwrap();
    b.open_scene("tiny").unwrap();
    assert_eq!(b.recovered, None);
    assert_ne!(b.journal.path(), a_journal.as_path());
    // B saves cleanly and empties its journal.
    b.add_relationship(1, "near", 3).unwrap();
    assert!(b.all_saved());
    assert!(!b.journal.path().exists());
    assert_eq!(a.journal.replay().unwrap().edits, a_edits);
    // A crashes while waiting: the next start recovers A's edit.
    drop(a);
    let c = AnnotatorState::open(dir.path()).unwrap();
    let text = c.recovered.clone().unwrap();
    assert!(
        text.contains("Recovered from 1 journal(s): 1 edit(s) read, 1 were not in the saved files"),
        "{text}"
    );
    let texts: Vec<String> = saved_rels(dir.path())
        .relationships_of("tiny")
        .iter()
        .map(Relationship::text)
        .collect();
    for t in ["2 on 1", "3 near 1", "1 near 3", "2 near 3", "3 near 2"] {
        assert!(texts.contains(&t.to_owned()), "{t} missing from {texts:?}");
    }
    assert!(!a_journal.exists());
    assert!(journal_files(dir.path()).is_empty());
}

#[test]
fn dead_journals_are_recovered_and_live_ones_left_alone() {
    let (dir, s) = open_tiny();
    drop(s);
    let jdir = dir.path().join("annotator");
    // Two dead instances (their journals are not locked) and a live one (locked).
    let dead = [
        jdir.join("journal-4242-1700000000000-0.jsonl"),
        jdir.join("journal.jsonl"),
    ];
    for (path, edit) in dead.iter().zip([near(1, 2), near(2, 3)]) {
        let mut j = Journal::new(path.clone());
        j.append(&edit).unwrap();
    }
    let live_path = jdir.join("journal-4343-1700000000001-0.jsonl");
    let mut live = Journal::new(live_path.clone());
    live.append(&near(1, 3)).unwrap();
    let live_bytes = fs::read(&live_path).unwrap();
    let s = AnnotatorState::open(dir.path()).unwrap();
    let text = s.recovered.clone().unwrap();
    assert!(
        text.contains("Recovered from 2 journal(s): 2 edit(s) read, 2 were not in the saved files and are saved now"),
        "{text}"
    );
    let texts: Vec<String> = saved_rels(dir.path())
        .relationships_of("tiny")
        .iter()
        .map(Relationship::text)
        .collect();
    // The legacy journal is replayed first, then by start time.
    assert_eq!(texts, vec!["2 near 3", "1 near 2"]);
    for path in &dead {
        assert!(!path.exists(), "{path:?} recovered and removed");
    }
    assert_eq!(
        fs::read(&live_path).unwrap(),
        live_bytes,
        "live journal untouched"
    );
    assert_eq!(
        journal_files(dir.path()),
        vec!["journal-4343-1700000000001-0.jsonl".to_owned()]
    );
    drop(s);
    // Once its writer is gone, the next start recovers it.
    drop(live);
    let s = AnnotatorState::open(dir.path()).unwrap();
    assert!(
        s.recovered
            .unwrap()
            .contains("Recovered from 1 journal(s): 1 edit(s) read, 1 were not")
    );
    assert!(journal_files(dir.path()).is_empty());
    let texts: Vec<String> = saved_rels(dir.path())
        .relationships_of("tiny")
        .iter()
        .map(Relationship::text)
        .collect();
    assert_eq!(texts, vec!["2 near 3", "1 near 2", "1 near 3"]);
}

fn saved_rels(dir: &Path) -> RelationshipsFile {
    RelationshipsFile::read(&dir.join("ReplicaSSG/relationships.json")).unwrap()
}

#[test]
fn add_saves_with_inverse_and_undo_removes_both() {
    let (dir, mut s) = open_tiny();
    s.add_relationship(2, "near", 3).unwrap();
    let doc = saved_rels(dir.path());
    assert_eq!(
        doc.relationships_of("tiny"),
        &[rel(2, 3, 28, "near"), rel(3, 2, 28, "near")]
    );
    // The untouched scan is still there.
    assert!(doc.scans.iter().any(|x| x.scan == "other"));
    assert!(s.undo());
    assert!(saved_rels(dir.path()).relationships_of("tiny").is_empty());
    assert!(s.redo());
    assert_eq!(saved_rels(dir.path()).relationships_of("tiny").len(), 2);
    assert!(!s.redo());
    // Journal is empty once everything is saved.
    assert!(!s.journal.path().exists());
    assert!(journal_files(dir.path()).is_empty());
    assert_eq!(s.save_summary(), "All changes saved");
}

#[test]
fn refusals_leave_the_file_alone() {
    let (dir, mut s) = open_tiny();
    assert!(matches!(
        s.add_relationship(4, "on", 1),
        Err(RuleError::NoVgClass { id: 4, .. })
    ));
    assert!(matches!(
        s.add_relationship(9, "on", 1),
        Err(RuleError::IdOutsideScene { id: 9, num_ids: 5 })
    ));
    s.add_relationship(2, "on", 1).unwrap();
    assert!(matches!(
        s.add_relationship(2, "on", 1),
        Err(RuleError::Duplicate(_))
    ));
    assert_eq!(saved_rels(dir.path()).relationships_of("tiny").len(), 1);
    assert!(matches!(s.message, Some(Err(_))));
}

#[test]
fn crash_between_journal_and_save_is_recovered() {
    let (dir, mut s) = open_tiny();
    s.add_relationship(2, "on", 1).unwrap();
    // Simulate a crash after the journal line and before the save: append an edit to the
    // journal by hand and never apply it.
    let lost = Edit::Relationships {
        scan: "tiny".into(),
        added: vec![rel(3, 1, 28, "near")],
        removed: vec![],
    };
    // The shared journal of earlier versions is recovered too.
    let mut j = Journal::new(dir.path().join("annotator/journal.jsonl"));
    j.append(&lost).unwrap();
    // The writer dies: its lock is released.
    drop(j);
    drop(s);
    let s = AnnotatorState::open(dir.path()).unwrap();
    let text = s.recovered.clone().unwrap();
    assert!(
        text.contains("1 edit(s) read, 1 were not in the saved files"),
        "{text}"
    );
    assert_eq!(saved_rels(dir.path()).relationships_of("tiny").len(), 2);
    assert!(!dir.path().join("annotator/journal.jsonl").exists());
    assert!(journal_files(dir.path()).is_empty());
}

#[test]
fn suggestion_evaluation_counts() {
    // Ground truth: book on table and book near chair (both ways). Suggestions on the tiny
    // boxes (see suggestions_and_coverage): 1 near 3 (+ 3 near 1) and 2 on 1. Recovered:
    // 2 on 1; false: 1 near 3, 3 near 1; missed: 2 near 3, 3 near 2.
    let (_dir, mut s) = open_tiny();
    s.add_relationship(2, "on", 1).unwrap();
    s.add_relationship(2, "near", 3).unwrap();
    let e = s.suggestion_evaluation();
    assert_eq!((e.num_ground_truth, e.num_ground_truth_suggestible), (3, 3));
    assert_eq!((e.num_suggested, e.num_recovered, e.num_false), (3, 1, 2));
    assert_eq!(e.per_predicate["near"], (2, 0, 2));
    assert_eq!(e.per_predicate["on"], (1, 1, 0));
    assert!(e.to_string().contains("recall 33.3% of all"));
}

#[test]
fn empty_or_torn_journal_is_dropped_on_start() {
    // Found by tests/kill.rs: a kill between creating the journal and writing its first
    // line, or in the middle of a line.
    let (dir, s) = open_tiny();
    drop(s);
    // The journal of an instance killed before it wrote anything.
    let journal = dir
        .path()
        .join("annotator/journal-4242-1700000000000-0.jsonl");
    fs::create_dir_all(journal.parent().unwrap()).unwrap();
    fs::write(&journal, b"").unwrap();
    AnnotatorState::open(dir.path()).unwrap();
    assert!(!journal.exists());
    fs::write(&journal, b"{\"t\":1,\"edit\":{\"ki").unwrap();
    let s = AnnotatorState::open(dir.path()).unwrap();
    assert!(!journal.exists());
    assert!(s.recovered.unwrap().contains("1 torn line(s) skipped"));
}

#[test]
fn changed_on_disk_is_not_overwritten_then_merged() {
    let (dir, mut s) = open_tiny();
    s.add_relationship(2, "on", 1).unwrap();
    // Another annotator adds a relationship to the file.
    let path = dir.path().join("ReplicaSSG/relationships.json");
    let mut other = saved_rels(dir.path());
    other.scan_mut("tiny").push(rel(3, 1, 28, "near"));
    fs::write(&path, other.to_json_string()).unwrap();
    s.add_relationship(2, "near", 3).unwrap();
    assert_eq!(
        s.storage.files[&FileKind::Relationships].status,
        SaveStatus::Conflict
    );
    assert!(s.storage.conflict.is_some());
    // The file still holds the other annotator's version.
    assert_eq!(saved_rels(dir.path()), other);
    s.resolve(Resolution::Merge).unwrap();
    let merged = saved_rels(dir.path());
    let texts: Vec<String> = merged
        .relationships_of("tiny")
        .iter()
        .map(Relationship::text)
        .collect();
    assert_eq!(texts, vec!["2 on 1", "3 near 1", "2 near 3", "3 near 2"]);
    assert!(s.all_saved());
}

#[test]
fn changed_on_disk_reload_takes_theirs() {
    let (dir, mut s) = open_tiny();
    s.add_relationship(2, "on", 1).unwrap();
    let path = dir.path().join("ReplicaSSG/relationships.json");
    fs::write(&path, br#"{"scans": []}"#).unwrap();
    s.check_disk();
    assert!(s.storage.conflict.is_some());
    s.resolve(Resolution::Reload).unwrap();
    assert!(s.scene_relationships().is_empty());
    assert_eq!(fs::read(&path).unwrap(), br#"{"scans": []}"#);
    assert!(s.all_saved());
}

#[test]
fn mapping_edit_is_saved_and_undoable() {
    let (dir, mut s) = open_tiny();
    assert_eq!(s.vg_class(4), None);
    s.set_mapping("bathtub", Some("sink"));
    let mapping_path = dir.path().join("ReplicaSSG/replica_to_visual_genome.json");
    let m = ClassMapping::read(&mapping_path).unwrap();
    assert_eq!(rules::vg_class_of(&m, "bathtub"), Some("sink"));
    assert_eq!(s.vg_class(4), Some("sink"));
    s.set_mapping("bathtub", Some("spaceship"));
    assert!(matches!(s.message, Some(Err(_))));
    s.undo();
    let m = ClassMapping::read(&mapping_path).unwrap();
    let bytes = fs::read(&mapping_path).unwrap();
    assert_eq!(rules::vg_class_of(&m, "bathtub"), None);
    // Back to the published file byte for byte.
    assert!(
        bytes == mapping_bytes(),
        "mapping file differs from the published one"
    );
    let classes = s.scene_classes();
    assert!(classes.contains(&("table".to_owned(), Some("table".to_owned()), 1)));
}

#[test]
fn keyframes_add_move_delete() {
    let (dir, mut s) = open_tiny();
    let mut cam = crate::camera::FlyCamera::default();
    s.add_keyframe(&cam.pose());
    cam.translate(1.0, 0.0, 0.0);
    s.add_keyframe(&cam.pose());
    s.move_keyframe(1, true);
    let doc = Trajectories::read(&dir.path().join("ReplicaSSG/trajectories.json")).unwrap();
    let k = doc.keyframes_of("tiny");
    assert_eq!(k.len(), 2);
    // Default camera at Replica (0, -3, 1.5) is habitat (0, 1.5, 3); moved 1 m along its
    // heading (Replica +y) it is habitat (0, 1.5, 2); after the move it comes first.
    assert!((k[0].translation.z - 2.0).abs() < 1e-12);
    assert!((k[1].translation.z - 3.0).abs() < 1e-12);
    s.delete_keyframe(0);
    assert_eq!(s.keyframes().len(), 1);
    s.undo();
    assert_eq!(s.keyframes().len(), 2);
}

#[test]
fn suggestions_and_coverage() {
    let (dir, mut s) = open_tiny();
    let texts: Vec<String> = s.suggestions.iter().map(Suggestion::text).collect();
    // book on table, table near chair; the bathtub has no VG class.
    assert_eq!(texts, vec!["1 near 3", "2 on 1"]);
    let cov = s.coverage();
    assert_eq!(cov.unvisited_objects, vec![1, 2, 3]);
    assert_eq!(cov.unvisited_pairs, vec![[1, 2], [1, 3]]);
    s.accept_suggestion(1).unwrap();
    assert_eq!(
        saved_rels(dir.path()).relationships_of("tiny")[0].text(),
        "2 on 1"
    );
    s.reject_suggestion(0);
    assert!(s.suggestions.is_empty());
    s.mark_considered(1, 3, true);
    let cov = s.coverage();
    assert!(cov.unvisited_objects.is_empty());
    assert!(cov.unvisited_pairs.is_empty());
    let review = ReviewDoc::read(&dir.path().join("annotator/review/tiny.json")).unwrap();
    assert_eq!(review.considered_pairs, vec![[1, 3]]);
    assert_eq!(review.rejected_suggestions, vec!["1 near 3".to_owned()]);
    s.undo();
    assert!(!s.is_considered(1, 3));
}

#[test]
fn opens_the_published_annotations_without_meshes() {
    // The published ReplicaSSG folder alone (no data/<scene>): 18 scenes from objects.json;
    // room_0 has 25 relationships and 95 instance ids (python3 json counts).
    let dir = tempfile::tempdir().unwrap();
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../replica_ssg/data");
    fs::create_dir_all(dir.path().join("ReplicaSSG")).unwrap();
    for f in [
        "objects.json",
        "relationships.json",
        "replica_to_visual_genome.json",
        "trajectories.json",
    ] {
        fs::copy(data.join(f), dir.path().join("ReplicaSSG").join(f)).unwrap();
    }
    let mut s = AnnotatorState::open(dir.path()).unwrap();
    assert_eq!(s.scenes.len(), 18);
    s.open_scene("room_0").unwrap();
    assert_eq!(s.scene_relationships().len(), 25);
    assert_eq!(s.scene.as_ref().unwrap().num_ids, 95);
    assert!(
        s.scene.as_ref().unwrap().info_warning.is_some(),
        "no info_semantic.json"
    );
    assert_eq!(s.keyframes().len(), 20);
    // A duplicate of a published triplet is refused; nothing is written.
    let t = s.scene_relationships()[0].clone();
    let before = fs::read(dir.path().join("ReplicaSSG/relationships.json")).unwrap();
    assert!(matches!(
        s.add_relationship(i64::from(t.subject.0), &t.predicate, i64::from(t.object.0)),
        Err(RuleError::Duplicate(_))
    ));
    assert_eq!(
        fs::read(dir.path().join("ReplicaSSG/relationships.json")).unwrap(),
        before
    );
    // Add and undo: the file is back to the published bytes.
    s.undo();
    let (a, b) = (t.subject.0, t.object.0);
    s.add_relationship(i64::from(b), "with", i64::from(a))
        .unwrap();
    s.undo();
    assert!(fs::read(dir.path().join("ReplicaSSG/relationships.json")).unwrap() == before);
}

#[test]
fn missing_and_malformed_files_are_errors_not_panics() {
    let dir = tempfile::tempdir().unwrap();
    assert!(matches!(
        AnnotatorState::open(dir.path()),
        Err(OpenError::NotADataset(_))
    ));
    crate::testing::write_tiny_dataset(dir.path(), &mapping_bytes()).unwrap();
    fs::write(
        dir.path().join("ReplicaSSG/relationships.json"),
        b"{\"scans\": [",
    )
    .unwrap();
    let Err(e) = AnnotatorState::open(dir.path()) else {
        panic!("expected an error")
    };
    let text = e.to_string();
    assert!(
        text.contains("relationships.json") && text.contains("line 1"),
        "{text}"
    );
    fs::remove_file(dir.path().join("ReplicaSSG/replica_to_visual_genome.json")).unwrap();
    assert!(AnnotatorState::open(dir.path()).is_err());
}

#[test]
fn saves_of_the_vendored_published_files_are_byte_identical() {
    // replica_ssg/data holds the published relationships.json, the mapping (ending with a
    // newline) and trajectories.json. Every file is written through schema by an edit and its
    // undo; each must come back byte for byte, and what the annotator would write for the
    // untouched documents is the published bytes too.
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../replica_ssg/data");
    let dir = tempfile::tempdir().unwrap();
    let ssg = dir.path().join("ReplicaSSG");
    fs::create_dir_all(&ssg).unwrap();
    let names = [
        "objects.json",
        "relationships.json",
        "replica_to_visual_genome.json",
        "trajectories.json",
    ];
    for f in names {
        fs::copy(data.join(f), ssg.join(f)).unwrap();
    }
    let published = |f: &str| fs::read(data.join(f)).unwrap();
    let mut s = AnnotatorState::open(dir.path()).unwrap();
    for kind in crate::storage::FileKind::ALL {
        assert!(
            s.doc_bytes(kind) == published(kind.file_name()),
            "{} would not be written as published",
            kind.file_name()
        );
    }
    s.open_scene("room_0").unwrap();
    let t = s.scene_relationships()[0].clone();
    s.add_relationship(i64::from(t.object.0), "with", i64::from(t.subject.0))
        .unwrap();
    s.set_mapping("bathtub", Some("sink"));
    s.add_keyframe(&crate::camera::FlyCamera::default().pose());
    for f in &names[1..] {
        assert!(
            fs::read(ssg.join(f)).unwrap() != published(f),
            "{f} was written"
        );
    }
    s.undo();
    s.undo();
    s.undo();
    assert!(s.all_saved());
    for f in names {
        assert!(
            fs::read(ssg.join(f)).unwrap() == published(f),
            "{f} differs from the published file"
        );
    }
}

#[test]
fn zero_box_quaternion_is_the_identity_rotation() {
    // habitat-sim v0.2.2 builds the box from Eigen's normalized() quaternion, which leaves
    // (0, 0, 0, 0) as it is, and whose rotation matrix is then the identity: the box is kept,
    // axis-aligned (schema::info_semantic::OrientedBbox::world_box).
    let dir = tempfile::tempdir().unwrap();
    crate::testing::write_tiny_dataset(dir.path(), &mapping_bytes()).unwrap();
    let info = dir.path().join("data/tiny/habitat/info_semantic.json");
    let text = fs::read_to_string(&info).unwrap();
    let zeroed = text.replacen(
        r#""rotation": [0, 0, 0, 1], "translation": [0, 0, 0]}}},
        {"id": 2"#,
        r#""rotation": [0, 0, 0, 0], "translation": [0, 0, 0]}}},
        {"id": 2"#,
        1,
    );
    assert_ne!(zeroed, text, "the table's quaternion is zeroed");
    fs::write(&info, zeroed).unwrap();
    let mut s = AnnotatorState::open(dir.path()).unwrap();
    s.open_scene("tiny").unwrap();
    let table = s.scene.as_ref().unwrap().boxes[&1];
    assert_eq!(table.world_from_box, glam::DMat3::IDENTITY);
    // The tiny table spans (0, 0, 0) to (1.2, 0.8, 0.75).
    assert!((table.center - glam::DVec3::new(0.6, 0.4, 0.375)).length() < 1e-12);
    let texts: Vec<String> = s.suggestions.iter().map(Suggestion::text).collect();
    assert_eq!(texts, vec!["1 near 3", "2 on 1"]);
}
